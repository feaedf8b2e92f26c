"""PNG drawings: automata (``draw_automaton``) and plans over their workspace (``plot_plan``).

matplotlib only (no Graphviz needed). Automata: states on a circle, edges as arcs with their
guards. Plans: obstacles grey, regions coloured and named, the prefix solid, the suffix
dashed, segment ends numbered, executed trajectories over them; 3D specs as a 3D view with
wireframe shapes. Learning curves from training logs (``plot_learning_curve``).
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["draw_automaton", "plot_learning_curve", "plot_plan"]


def draw_automaton(nba, path: str | Path, title: str | None = None) -> Path:
    """Draw a Büchi automaton to a PNG file; accepting edges are thick and green,
    accepting states (state-based automata) have a double circle. Returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, FancyArrowPatch

    n = nba.num_states
    radius = 0.0 if n == 1 else 1.0
    pos = {q: (radius * math.cos(2 * math.pi * q / n + math.pi / 2), radius * math.sin(2 * math.pi * q / n + math.pi / 2)) for q in range(n)}
    fig, ax = plt.subplots(figsize=(5 + 0.4 * n, 5 + 0.4 * n))
    accepting_states = set(nba.accepting) if nba.is_state_based else set()
    node_r = 0.12
    # Group edges per (src, dst) so parallel edges share one arc and one stacked label.
    arcs: dict[tuple[int, int], list] = {}
    for e in nba.edges:
        arcs.setdefault((e.src, e.dst), []).append(e)
    for (src, dst), edges in arcs.items():
        label = "\n".join(("★ " if e.accepting and not nba.is_state_based else "") + e.guard for e in edges)
        accepting = any(e.accepting for e in edges) and not nba.is_state_based
        style = dict(color="#1a7f37" if accepting else "#444444", lw=2.2 if accepting else 1.0)
        x0, y0 = pos[src]
        if src == dst:
            ang = math.atan2(y0, x0) if (x0, y0) != (0.0, 0.0) else math.pi / 2
            cx, cy = x0 + 1.8 * node_r * math.cos(ang), y0 + 1.8 * node_r * math.sin(ang)
            ax.add_patch(Circle((cx, cy), node_r * 0.9, fill=False, **style))
            ax.text(cx + 1.6 * node_r * math.cos(ang), cy + 1.6 * node_r * math.sin(ang), label, fontsize=7, ha="center", va="center")
            continue
        x1, y1 = pos[dst]
        ax.add_patch(FancyArrowPatch((x0, y0), (x1, y1), connectionstyle="arc3,rad=0.15", arrowstyle="-|>",
                                     mutation_scale=12, shrinkA=14, shrinkB=14, **style))
        mx, my = (x0 + x1) / 2, (y0 + y1) / 2
        nx, ny = -(y1 - y0), x1 - x0  # offset the label toward the arc's bulge
        ax.text(mx - 0.08 * nx, my - 0.08 * ny, label, fontsize=7, ha="center", va="center",
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
    for q, (x, y) in pos.items():
        ax.add_patch(Circle((x, y), node_r, fc="#e8f0fe", ec="black", lw=1.2, zorder=3))
        if q in accepting_states:
            ax.add_patch(Circle((x, y), node_r * 0.8, fill=False, ec="black", lw=1.0, zorder=4))
        ax.text(x, y, str(q), ha="center", va="center", fontsize=10, zorder=5)
    ix, iy = pos[nba.initial]
    ax.add_patch(FancyArrowPatch((ix - 0.45, iy + 0.25), (ix, iy), arrowstyle="-|>", mutation_scale=12, shrinkB=14, color="black"))
    ax.set_xlim(-1.7, 1.7)
    ax.set_ylim(-1.7, 1.7)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(title if title is not None else nba.name, fontsize=9)
    return save_figure(fig, path, dpi=110)


# ---------------------------------------------------------------- plans

_REGION_COLOURS = ["#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#d62728"]
_OBSTACLE = "#8a8a8a"
_PREFIX = "#d62728"
_SUFFIX = "#1f3fbf"
_EXECUTED = "#2ca02c"


def _shape_centre(shape: dict[str, Any]) -> list[float]:
    kind = shape["type"]
    if kind == "box":
        return [(a + b) / 2 for a, b in zip(shape["min"], shape["max"])]
    if kind in ("sphere", "cylinder"):
        c = list(shape["center"])
        if kind == "cylinder" or ("height" in shape):
            c = c[:2] + [sum(shape["height"]) / 2]
        return c
    vs = shape["vertices"]
    c = [sum(v[0] for v in vs) / len(vs), sum(v[1] for v in vs) / len(vs)]
    if "height" in shape:
        c.append(sum(shape["height"]) / 2)
    return c


def _patch_2d(shape: dict[str, Any], **style):
    from matplotlib.patches import Circle, Polygon, Rectangle

    kind = shape["type"]
    if kind == "box":
        (x0, y0), (x1, y1) = shape["min"][:2], shape["max"][:2]
        return Rectangle((x0, y0), x1 - x0, y1 - y0, **style)
    if kind == "sphere":
        return Circle(tuple(shape["center"][:2]), shape["radius"], **style)
    if kind == "polygon":
        return Polygon([tuple(v) for v in shape["vertices"]], closed=True, **style)
    raise ValueError(f"cannot draw a {kind!r} in 2D")


def _wireframe_3d(ax, shape: dict[str, Any], colour: str, lw: float = 0.8, alpha: float = 0.8) -> None:
    import numpy as np

    kind = shape["type"]
    style = dict(color=colour, lw=lw, alpha=alpha)
    if kind == "box":
        lo, hi = shape["min"], shape["max"]
        corners = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        for i, a in enumerate(corners):
            for b in corners[i + 1:]:
                if sum(u != v for u, v in zip(a, b)) == 1:  # the 12 edges
                    ax.plot(*zip(a, b), **style)
        return
    if kind == "sphere":
        (cx, cy, cz), r = shape["center"], shape["radius"]
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 13), np.linspace(0, np.pi, 7))
        ax.plot_wireframe(cx + r * np.cos(u) * np.sin(v), cy + r * np.sin(u) * np.sin(v), cz + r * np.cos(v), **style)
        return
    if kind == "cylinder":
        (cx, cy), r = shape["center"], shape["radius"]
        ring = [(cx + r * math.cos(t), cy + r * math.sin(t)) for t in np.linspace(0, 2 * np.pi, 25)]
    elif kind == "polygon":
        ring = [tuple(v) for v in shape["vertices"]] + [tuple(shape["vertices"][0])]
    else:
        raise ValueError(f"cannot draw a {kind!r}")
    z0, z1 = shape["height"]
    xs, ys = zip(*ring)
    for z in (z0, z1):
        ax.plot(xs, ys, [z] * len(xs), **style)
    step = max(1, len(ring) // 6)
    for x, y in ring[:-1:step]:
        ax.plot([x, x], [y, y], [z0, z1], **style)


def plot_plan(plan, spec, path: str | Path, trees: bool = False, title: str | None = None,
              trajectories: list | None = None) -> Path:
    """Draw ``plan`` (a ``Plan`` or a plan JSON file) over the workspace of ``spec`` (a ``Spec`` or
    a spec file) to a PNG file; returns the path.

    Obstacles are grey, regions coloured and named, the start label dotted; the prefix is a solid
    line, the suffix (repeated forever) dashed; each segment's destination is numbered. 3D specs
    get a 3D view with wireframe shapes. ``trees=True`` also draws the planner's trees, which a
    plan carries only when its JSON has a ``"trees"`` entry ({"prefix": [[a, b], ...], "suffix":
    [...]}); otherwise it raises ValueError. ``trajectories``: executed paths ((n, dim) arrays,
    e.g. from ``mvltl run``) drawn over the plan in thin green, a red cross where one collided
    (pass ``(points, collided)`` pairs to mark that).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .planning import Plan, load_spec

    if not isinstance(plan, Plan):
        plan = Plan.load(plan)
    if isinstance(spec, (str, Path)):
        spec = load_spec(spec)
    ws = json.loads(spec.to_json())
    dim = int(ws["dimension"])
    if plan.found and plan.dimension != dim:
        raise ValueError(f"the plan is {plan.dimension}D but the spec {spec.source} is {dim}D")
    tree_edges = plan.data.get("trees")
    if trees and not tree_edges:
        raise ValueError("this plan carries no trees (its JSON has no 'trees' entry)")

    regions = list(ws.get("regions", {}).items())
    colours = {name: _REGION_COLOURS[i % len(_REGION_COLOURS)] for i, (name, _) in enumerate(regions)}
    start = ws["start"] if isinstance(ws["start"], list) else spec.start
    start_label = ws.get("start_label")
    bounds = ws["bounds"]
    prefix = plan.points("prefix") if plan.found else None
    suffix = plan.points("suffix") if plan.found else None

    if dim == 2:
        fig, ax = plt.subplots(figsize=(7, 7 * (bounds[1][1] - bounds[1][0]) / max(bounds[0][1] - bounds[0][0], 1e-9)))
        from matplotlib.patches import Circle, Rectangle

        ax.add_patch(Rectangle((bounds[0][0], bounds[1][0]), bounds[0][1] - bounds[0][0], bounds[1][1] - bounds[1][0],
                               fill=False, ec="black", lw=1.5))
        for ob in ws.get("obstacles", []):
            ax.add_patch(_patch_2d(ob, fc=_OBSTACLE, ec="#555555", lw=0.6, alpha=0.9, zorder=2))
        for name, shape in regions:
            ax.add_patch(_patch_2d(shape, fc=colours[name], ec=colours[name], lw=1.2, alpha=0.35, zorder=1))
            cx, cy = _shape_centre(shape)[:2]
            ax.text(cx, cy, name, ha="center", va="center", fontsize=10, weight="bold", color="black", zorder=6)
        if start_label:
            ax.add_patch(Circle(tuple(start[:2]), start_label["radius"], fill=False, ls=":", ec="black", lw=1.0, zorder=3))
            ax.text(start[0], start[1] - start_label["radius"] * 1.25, start_label["name"], ha="center", va="top", fontsize=8)
        if tree_edges and trees:
            for part, colour in (("prefix", "#f4a6a6"), ("suffix", "#a6b8f4")):
                for a, b in tree_edges.get(part, []):
                    ax.plot([a[0], b[0]], [a[1], b[1]], color=colour, lw=0.4, zorder=2.5)
        if plan.found:
            ax.plot(prefix[:, 0], prefix[:, 1], "-", color=_PREFIX, lw=2.0, zorder=4, label="prefix")
            if len(suffix) > 1:
                ax.plot(suffix[:, 0], suffix[:, 1], "--", color=_SUFFIX, lw=2.0, zorder=4, label="suffix (repeats)")
            for seg in plan.segments:
                end = seg.waypoints[-1]
                colour = _PREFIX if seg.part == "prefix" else _SUFFIX
                ax.plot(end[0], end[1], "o", ms=6, mfc="white", mec=colour, mew=1.5, zorder=5)
                ax.annotate(str(seg.index), (end[0], end[1]), xytext=(4, 4), textcoords="offset points", fontsize=8,
                            color=colour, zorder=6)
        for k, (pts, hit) in enumerate(_trajectories(trajectories)):
            ax.plot(pts[:, 0], pts[:, 1], "-", color=_EXECUTED, lw=0.9, alpha=0.8, zorder=4.5,
                    label="executed" if k == 0 else None)
            if hit:
                ax.plot(pts[-1, 0], pts[-1, 1], "x", color="red", ms=8, mew=2, zorder=6)
        ax.plot(start[0], start[1], marker="*", ms=14, color="gold", mec="black", zorder=7, ls="none", label="start")
        ax.set_xlim(bounds[0][0], bounds[0][1])
        ax.set_ylim(bounds[1][0], bounds[1][1])
        ax.set_aspect("equal")
        ax.legend(loc="upper right", fontsize=8, framealpha=0.85)
    else:
        fig = plt.figure(figsize=(8, 7))
        ax = fig.add_subplot(projection="3d")
        for ob in ws.get("obstacles", []):
            _wireframe_3d(ax, ob, _OBSTACLE, lw=0.6, alpha=0.6)
        for name, shape in regions:
            _wireframe_3d(ax, shape, colours[name], lw=1.2, alpha=0.9)
            ax.text(*_shape_centre(shape), name, color="black", fontsize=10, weight="bold")
        if tree_edges and trees:
            for part, colour in (("prefix", "#f4a6a6"), ("suffix", "#a6b8f4")):
                for a, b in tree_edges.get(part, []):
                    ax.plot(*zip(a, b), color=colour, lw=0.4)
        if plan.found:
            ax.plot(prefix[:, 0], prefix[:, 1], prefix[:, 2], "-", color=_PREFIX, lw=2.0, label="prefix")
            if len(suffix) > 1:
                ax.plot(suffix[:, 0], suffix[:, 1], suffix[:, 2], "--", color=_SUFFIX, lw=2.0, label="suffix (repeats)")
            for seg in plan.segments:
                end = seg.waypoints[-1]
                colour = _PREFIX if seg.part == "prefix" else _SUFFIX
                ax.scatter([end[0]], [end[1]], [end[2]], s=25, facecolors="white", edgecolors=colour)
                ax.text(end[0], end[1], end[2], f" {seg.index}", color=colour, fontsize=8)
        for k, (pts, hit) in enumerate(_trajectories(trajectories)):
            ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-", color=_EXECUTED, lw=0.9, alpha=0.8,
                    label="executed" if k == 0 else None)
            if hit:
                ax.scatter([pts[-1, 0]], [pts[-1, 1]], [pts[-1, 2]], marker="x", s=60, color="red")
        ax.scatter([start[0]], [start[1]], [start[2]], marker="*", s=150, color="gold", edgecolors="black", label="start")
        ax.set_xlim(*bounds[0])
        ax.set_ylim(*bounds[1])
        ax.set_zlim(*bounds[2])
        ax.set_box_aspect([b[1] - b[0] for b in bounds])
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
        ax.legend(loc="upper right", fontsize=8)

    if title is None:
        if plan.found:
            v, c = plan.violation, plan.cost
            title = (f"{plan.formula}\nviolation {v['total']} (prefix {v['prefix']}, suffix {v['suffix']}), "
                     f"length {c['prefix_length']:.2f} + {c['suffix_length']:.2f}, {len(plan.segments)} segments")
        else:
            title = f"{plan.formula}\nno plan"
    ax.set_title(title, fontsize=9)
    return save_figure(fig, path, dpi=110)


def save_figure(fig, path: str | Path, dpi: int = 110) -> Path:
    """Write ``fig`` to ``path`` atomically (a killed process never leaves half a PNG), in the
    format of its extension, and close it."""
    import matplotlib.pyplot as plt

    from .atomic import atomic_write

    path = Path(path)
    try:
        return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, bbox_inches="tight",
                                                           format=path.suffix.lstrip(".") or "png"))
    finally:
        plt.close(fig)


def _trajectories(items) -> list[tuple[np.ndarray, bool]]:
    out = []
    for item in items or []:
        if isinstance(item, tuple) and len(item) == 2 and isinstance(item[1], (bool, np.bool_)):
            pts, hit = item
        else:
            pts, hit = item, False
        pts = np.asarray(pts, float)
        if pts.ndim == 2 and len(pts):
            out.append((pts, bool(hit)))
    return out


def plot_learning_curve(logs, path: str | Path, title: str | None = None, labels: list[str] | None = None) -> Path:
    """Learning curves from training logs (``log.csv`` of ``mvltl train``, columns ``steps``,
    ``eval_success``, ``eval_return``): success rate and evaluation return vs environment steps,
    one line per log (``logs``: a path or a list of paths). Returns the PNG path."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if isinstance(logs, (str, Path)):
        logs = [logs]
    labels = labels or [Path(f).parent.name for f in logs]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    for f, label in zip(logs, labels):
        with open(f) as fh:
            rows = list(csv.DictReader(fh))
        if not rows:
            continue
        steps = [int(r["steps"]) for r in rows]
        a1.plot(steps, [float(r["eval_success"]) for r in rows], "-o", ms=3, label=label)
        a2.plot(steps, [float(r["eval_return"]) for r in rows], "-o", ms=3, label=label)
    a1.set_ylim(-0.03, 1.03)
    a1.set_ylabel("success rate (deterministic evaluation)")
    a2.set_ylabel("evaluation return")
    for a in (a1, a2):
        a.set_xlabel("environment steps")
        a.grid(alpha=0.3)
    if len(logs) > 1:
        a1.legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, path, dpi=100)
