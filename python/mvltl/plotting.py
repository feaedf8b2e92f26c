"""PNG drawings: automata now; plans and learning curves join as the planner lands.

matplotlib only (no Graphviz needed): states on a circle, edges as arcs with their guards.
"""
from __future__ import annotations

import math
from pathlib import Path

__all__ = ["draw_automaton"]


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
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
