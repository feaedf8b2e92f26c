"""The infeasibility study (``mvltl experiment infeasibility``): Sec. V, "5.5 Infeasibility
Analysis". The paper samples 12 obstacle-free goal regions at random in a cluttered workspace,
plans for

* phi_3,fin = G !o & F(g1 & F(g2 & ... & F g12))      (visit them in order), and
* phi_3,inf = G !o & GF g1 & GF g2 & ... & GF g12     (visit each infinitely often),

repeats this for 50 random trials and reports the success rate of producing a plan, ours
(minimum-violation, relaxed product) against the feasible-only planner ("feasible", its prior
work; here ``relax=False``, standard TL-RRT*). "Due to the random process, the target regions
may be surrounded by obstacles, and the baseline returns no solutions."

Here a trial is a 10 m x 10 m workspace (robot radius 0.1 m) with random clutter (boxes and
discs), 12 random goal discs (radius 0.35 m) kept clear of the clutter, and a random start.
To make the paper's "surrounded by obstacles" happen at a controlled rate, each goal is,
with probability ``seal_probability``, sealed inside a closed square ring of walls (the goal
disc itself stays obstacle-free, as in the paper, but cannot be reached). Each trial's
reachability is checked independently of the planner on a grid (flood fill from the start
over the free space inflated by the robot radius): a goal no free path reaches costs at
least 1 in any plan (its transition must read a label without it), so the number of
unreachable goals is a lower bound of the minimum violation of both tasks, and the trials
with none are feasible.

Every trial is planned four times (two tasks, relaxed and ``relax=False``) with the same seed,
iteration budget and time limit. Recorded: plan found, violation, time per plan (wall time
of the ``mvltl.plan`` call: translation, planning, extraction). ``write_report`` puts the
table into ``docs/results.md`` (section "Infeasibility study") and a bar chart into
``docs/figures/infeasibility.png``.
"""
from __future__ import annotations

import json
import math
import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

__all__ = [
    "TrialWorld",
    "make_trial",
    "phi3_fin",
    "phi3_inf",
    "infeasibility",
    "summarize",
    "write_report",
]


SIZE = 10.0
ROBOT_RADIUS = 0.1
GOAL_RADIUS = 0.35
GOAL_SPACING = 1.8          # between goal centres: a sealing ring never touches another goal
RING_GAP = 0.25             # clearance between a goal disc and its ring
RING_THICKNESS = 0.2
N_CLUTTER = 30
GRID = 0.05                 # resolution of the independent reachability check


def phi3_fin(n: int) -> str:
    """G !o & F(g1 & F(g2 & ... F gn)): visit g1..gn in order."""
    body = f"g{n}"
    for i in range(n - 1, 0, -1):
        body = f"g{i} & F ({body})"
    return f"G !o & F ({body})"


def phi3_inf(n: int) -> str:
    """G !o & GF g1 & ... & GF gn: visit every goal infinitely often."""
    return "G !o & " + " & ".join(f"GF g{i}" for i in range(1, n + 1))


@dataclass
class TrialWorld:
    """One random trial: the spec (as a dict in the spec format) and what the grid check found."""

    index: int
    spec: dict
    sealed: list[str]           # goals put inside a ring of walls
    unreachable: list[str]      # goals the grid flood fill does not reach (sealed ones included)

    @property
    def feasible(self) -> bool:
        return not self.unreachable


def _box_dist(p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Distance from points p (..., 2) to the box [lo, hi] (0 inside)."""
    d = np.maximum(np.maximum(lo - p, 0.0), p - hi)
    return np.sqrt((d ** 2).sum(axis=-1))


def _obstacle_dist(p: np.ndarray, obstacles: list[dict]) -> np.ndarray:
    """Distance from points p (..., 2) to the nearest obstacle (0 inside)."""
    out = np.full(p.shape[:-1], np.inf)
    for o in obstacles:
        if o["type"] == "box":
            d = _box_dist(p, np.asarray(o["min"]), np.asarray(o["max"]))
        else:
            d = np.maximum(np.linalg.norm(p - np.asarray(o["center"]), axis=-1) - o["radius"], 0.0)
        out = np.minimum(out, d)
    return out


def _ring(c: np.ndarray) -> list[dict]:
    """Four boxes forming a closed square ring around a goal centred at c."""
    h = GOAL_RADIUS + RING_GAP
    t = RING_THICKNESS
    x, y = float(c[0]), float(c[1])
    r = lambda v: round(v, 4)  # noqa: E731
    return [
        {"type": "box", "min": [r(x - h - t), r(y - h - t)], "max": [r(x + h + t), r(y - h)]},
        {"type": "box", "min": [r(x - h - t), r(y + h)], "max": [r(x + h + t), r(y + h + t)]},
        {"type": "box", "min": [r(x - h - t), r(y - h)], "max": [r(x - h), r(y + h)]},
        {"type": "box", "min": [r(x + h), r(y - h)], "max": [r(x + h + t), r(y + h)]},
    ]


def _reachable_goals(spec: dict) -> list[str]:
    """Goals reached by a 4-connected flood fill from the start over grid cells whose centre is
    at more than the robot radius from every obstacle (an independent, approximate check)."""
    from collections import deque

    n = int(round(SIZE / GRID)) + 1
    xs = np.linspace(0.0, SIZE, n)
    grid = np.stack(np.meshgrid(xs, xs, indexing="ij"), axis=-1)
    free = _obstacle_dist(grid, spec["obstacles"]) > spec["robot"]["radius"] + 1e-9
    start = tuple(int(round(v / GRID)) for v in spec["start"])
    seen = np.zeros_like(free)
    if free[start]:
        seen[start] = True
        todo = deque([start])
        while todo:
            i, j = todo.popleft()
            for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                if 0 <= a < n and 0 <= b < n and free[a, b] and not seen[a, b]:
                    seen[a, b] = True
                    todo.append((a, b))
    out = []
    for name, g in spec["regions"].items():
        inside = np.linalg.norm(grid - np.asarray(g["center"]), axis=-1) <= g["radius"]
        if (inside & seen).any():
            out.append(name)
    return out


def make_trial(index: int, goals: int = 12, seed: int = 0, seal_probability: float = 0.05) -> TrialWorld:
    """The random workspace of trial `index` (deterministic in seed and index)."""
    rng = np.random.default_rng([seed, index])
    lo, hi = 0.6, SIZE - 0.6
    # Goals: obstacle-free discs, far enough apart for a ring around any of them.
    centres: list[np.ndarray] = []
    while len(centres) < goals:
        c = rng.uniform(lo, hi, 2)
        if all(np.linalg.norm(c - d) >= GOAL_SPACING for d in centres):
            centres.append(c)
    sealed = [i for i in range(goals) if rng.random() < seal_probability]
    # Start: free, away from every goal and ring.
    while True:
        start = rng.uniform(0.3, SIZE - 0.3, 2)
        if all(np.linalg.norm(start - c) >= GOAL_RADIUS + RING_GAP + RING_THICKNESS + 0.5 for c in centres):
            break
    # Clutter: boxes and discs clear of the goals (with room for the robot) and of the start.
    clutter: list[dict] = []
    while len(clutter) < N_CLUTTER:
        if rng.random() < 0.5:
            w, h = rng.uniform(0.3, 1.0, 2)
            c = rng.uniform(0.0, SIZE, 2)
            o = {"type": "box", "min": [round(c[0] - w / 2, 4), round(c[1] - h / 2, 4)],
                 "max": [round(c[0] + w / 2, 4), round(c[1] + h / 2, 4)]}
        else:
            o = {"type": "sphere", "center": [round(v, 4) for v in rng.uniform(0.0, SIZE, 2)],
                 "radius": round(float(rng.uniform(0.2, 0.5)), 4)}
        keep = GOAL_RADIUS + 2 * ROBOT_RADIUS + 0.05
        if (_obstacle_dist(np.asarray(centres), [o]) > keep).all() and _obstacle_dist(start, [o]) > ROBOT_RADIUS + 0.3:
            clutter.append(o)
    obstacles = clutter + [b for i in sealed for b in _ring(centres[i])]
    spec = {
        "description": f"infeasibility study trial {index} (seed {seed}); sealed: "
                       + (", ".join(f"g{i + 1}" for i in sealed) or "none"),
        "dimension": 2,
        "bounds": [[0.0, SIZE], [0.0, SIZE]],
        "robot": {"radius": ROBOT_RADIUS},
        "start": [round(float(v), 4) for v in start],
        "obstacles": obstacles,
        "regions": {f"g{i + 1}": {"type": "sphere", "center": [round(float(v), 4) for v in c], "radius": GOAL_RADIUS}
                    for i, c in enumerate(centres)},
        "task": phi3_fin(goals),
    }
    reach = set(_reachable_goals(spec))
    return TrialWorld(index, spec, [f"g{i + 1}" for i in sealed], [g for g in spec["regions"] if g not in reach])


def _plan_once(spec_obj, task: str, relax: bool, seed: int, iterations: int, time_limit: float | None) -> dict:
    import mvltl

    t0 = time.perf_counter()
    c0 = time.process_time()
    p = mvltl.plan(spec_obj, task=task, seed=seed, iterations=iterations, time_limit=time_limit, relax=relax)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    st = p.stats
    return {
        "found": p.found,
        "violation": p.violation["total"] if p.found else None,
        "prefix_length": p.cost["prefix_length"] if p.found else None,
        "suffix_length": p.cost["suffix_length"] if p.found else None,
        "time_s": wall,
        "cpu_s": cpu,
        "planner_time_s": st.get("time_s"),
        "iterations": st.get("iterations"),
        "prefix_iterations": st.get("prefix_iterations"),
        "suffix_iterations": st.get("suffix_iterations"),
        "nodes": st.get("nodes"),
        "first_solution_s": st.get("first_solution_s"),
        "first_feasible_s": st.get("first_feasible_s"),
        "lower_bound": p.lower_bound,  # the planner's own certificate (docs/planner.md)
        "certified_minimal": p.minimal,
        "no_plan_proven": bool(p.certificate.get("computed")) and p.lower_bound is None,
    }


def infeasibility(
    trials: int = 50,
    goals: int = 12,
    seed: int = 0,
    out_dir: str | Path = "out/infeasibility",
    iterations: int = 2000,
    time_limit: float | None = 0.75,
    seal_probability: float = 0.05,
    progress: bool = True,
    results_md: str | Path | None = "docs/results.md",
    figure: str | Path | None = "docs/figures/infeasibility.png",
    budget: str | None = None,
) -> dict:
    """Run the infeasibility study; returns {"config", "trials", "summary"}.

    ``budget`` names the ``--budget`` this run was made for (recorded, so that the report
    names the command that made it: the small and paper budgets run the same 50 trials).

    Defaults (2000 iterations per tree, 0.75 s limit) keep every plan under 1 s on a 2-core
    shared machine; with them most runs end on the time limit (the planner gives its prefix
    tree a third of the limit), so the plans are in effect time-bounded.

    Writes ``out_dir/results.json`` (every plan's record), ``out_dir/trials/trial_NN.json``
    (each trial's spec, loadable with ``mvltl.load_spec``), and unless None the report
    section in ``results_md`` and the chart ``figure``.
    """
    import mvltl

    out = Path(out_dir)
    (out / "trials").mkdir(parents=True, exist_ok=True)
    tasks = {"phi3_fin": phi3_fin(goals), "phi3_inf": phi3_inf(goals)}
    config = {"trials": trials, "goals": goals, "seed": seed, "iterations": iterations, "time_limit": time_limit,
              "seal_probability": seal_probability, "workspace": f"{SIZE:g} x {SIZE:g}, robot radius {ROBOT_RADIUS}, "
              f"{N_CLUTTER} clutter obstacles, goal radius {GOAL_RADIUS}", "tasks": tasks,
              "bound_factor": {name: bound_factor(task) for name, task in tasks.items()}}
    if budget is not None:
        config["budget"] = budget
    bar = None
    if progress:
        try:
            from tqdm import tqdm

            bar = tqdm(total=trials * len(tasks) * 2, unit="plan", desc="infeasibility", leave=False)
        except ImportError:
            bar = None
    records = []
    started = time.perf_counter()
    try:
        for k in range(trials):
            world = make_trial(k, goals=goals, seed=seed, seal_probability=seal_probability)
            path = out / "trials" / f"trial_{k:02d}.json"
            path.write_text(json.dumps(world.spec, indent=1) + "\n")
            spec_obj = mvltl.parse_spec(json.dumps(world.spec), str(path))
            rec: dict[str, Any] = {"trial": k, "sealed": world.sealed, "unreachable": world.unreachable,
                                   "feasible": world.feasible, "spec": str(path), "plans": {}}
            for name, task in tasks.items():
                for relax in (True, False):
                    r = _plan_once(spec_obj, task, relax, seed + k, iterations, time_limit)
                    rec["plans"][f"{name}/{'relaxed' if relax else 'no_relax'}"] = r
                    if bar is not None:
                        bar.update(1)
                        bar.set_postfix_str(f"trial {k} {name} {'relaxed' if relax else 'no-relax'}", refresh=False)
            records.append(rec)
    finally:
        if bar is not None:
            bar.close()
    result = {"config": config, "trials": records, "wall_s": time.perf_counter() - started}
    result["summary"] = summarize(result)
    (out / "results.json").write_text(json.dumps(result, indent=1) + "\n")
    if results_md is not None or figure is not None:
        write_report(result, results_md=results_md, figure=figure)
    return result


def bound_factor(task: str) -> int:
    """Violation a lasso pays at least per unreachable goal, for the automaton the planner uses:
    1 when the accepting states can be reached (and kept) without reading the goal again;
    2 for a GF conjunction whose initial state is not accepting (the prefix must read every
    goal to reach the accepting state, and every cycle through it must read it again)."""
    import mvltl

    nba = mvltl.translate(task, state_based=True)
    if "GF" not in task.replace(" ", ""):
        return 1
    return 1 if nba.initial in nba.accepting else 2


def summarize(result: dict) -> dict:
    """Per task and mode: success rate, times, violation (and how it compares to the bound)."""
    trials = result["trials"]
    out = {}
    for name in result["config"]["tasks"]:
        factor = result["config"].get("bound_factor", {}).get(name, 1)
        for mode in ("relaxed", "no_relax"):
            rs = [(t, t["plans"][f"{name}/{mode}"]) for t in trials]
            found = [r for _, r in rs if r["found"]]
            feas_trials = [(t, r) for t, r in rs if t["feasible"]]
            times = [r["time_s"] for _, r in rs]
            budget = result["config"]["iterations"]
            cut = [r.get("prefix_iterations") is not None and r["prefix_iterations"] < budget for _, r in rs]
            viol = [r["violation"] for r in found]
            at_bound = [r["violation"] == factor * len(t["unreachable"]) for t, r in rs if r["found"]]
            # The planner's certificate, cross-checked against the independent flood fill: its
            # bound must equal the flood fill's where a lasso exists (relaxed), and it must
            # prove "no plan" exactly on the infeasible trials without relaxation.
            certified = [r.get("lower_bound") == factor * len(t["unreachable"]) for t, r in rs
                         if mode == "relaxed" and "lower_bound" in r]
            proven = [bool(r.get("no_plan_proven")) == (not t["feasible"]) for t, r in rs
                      if mode == "no_relax" and "no_plan_proven" in r]
            out[f"{name}/{mode}"] = {
                "trials": len(rs),
                "success": len(found) / len(rs) if rs else math.nan,
                "success_feasible_trials": (sum(r["found"] for _, r in feas_trials) / len(feas_trials)) if feas_trials else None,
                "feasible_trials": len(feas_trials),
                "median_time_s": statistics.median(times) if times else None,
                "max_time_s": max(times) if times else None,
                "under_1s": sum(t < 1.0 for t in times) / len(times) if times else None,
                "prefix_cut_by_time_limit": sum(cut) / len(cut) if cut else None,
                "mean_violation": statistics.mean(viol) if viol else None,
                "max_violation": max(viol) if viol else None,
                "mean_lower_bound": statistics.mean(factor * len(t["unreachable"]) for t, r in rs if r["found"]) if found else None,
                "at_lower_bound": sum(at_bound) / len(at_bound) if at_bound else None,
                "certificate_agrees": (sum(certified) / len(certified) if certified else
                                       sum(proven) / len(proven) if proven else None),
                "certified_minimal": (sum(bool(r.get("certified_minimal")) for r in found) / len(found)) if found else None,
                "zero_violation_on_feasible": (sum(r["found"] and r["violation"] == 0 for _, r in feas_trials) / len(feas_trials))
                if feas_trials else None,
            }
    return out


SECTION = "Infeasibility study"


def _table(result: dict) -> str:
    s = result["summary"]
    cfg = result["config"]
    n = len(result["trials"])
    infeasible = sum(not t["feasible"] for t in result["trials"])
    sealed = sum(bool(t["sealed"]) for t in result["trials"])
    lines = [
        "| task | planner | success | success on feasible trials | median / max time per plan | plans < 1 s | "
        "prefix tree stopped by the time limit | mean violation (lower bound) | violation = bound | "
        "violation 0 on feasible trials | certificate = flood fill |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name in cfg["tasks"]:
        for mode, label in (("relaxed", "minimum-violation (relaxed)"), ("no_relax", "`relax=False` (standard TL-RRT*)")):
            d = s[f"{name}/{mode}"]
            pct = lambda v: "—" if v is None else f"{100 * v:.0f}%"  # noqa: E731
            mv = "—" if d["mean_violation"] is None else f"{d['mean_violation']:.2f} ({d['mean_lower_bound']:.2f})"
            lines.append(
                f"| {name.replace('phi3_', 'φ3,')} | {label} | {pct(d['success'])} ({round(d['success'] * d['trials'])}/{d['trials']}) | "
                f"{pct(d['success_feasible_trials'])} | {d['median_time_s'] * 1e3:.0f} ms / {d['max_time_s'] * 1e3:.0f} ms | "
                f"{pct(d['under_1s'])} | {pct(d.get('prefix_cut_by_time_limit'))} | {mv} | {pct(d['at_lower_bound'])} | {pct(d['zero_violation_on_feasible'])} | "
                f"{pct(d.get('certificate_agrees'))} |"
            )
    head = (
        f"{n} random trials (seed {cfg['seed']}), {cfg['goals']} goals each; {infeasible} of them infeasible "
        f"({sealed} with at least one goal sealed inside a ring of walls, seal probability {cfg['seal_probability']:g} per goal; "
        f"feasibility by an independent grid flood fill). Planner: `mvltl.plan(spec, task=..., seed=seed + trial, "
        f"iterations={cfg['iterations']}, time_limit={cfg['time_limit']}, relax=...)`; time per plan is the wall time of the call "
        "(the planner gives its prefix tree a third of `time_limit` and the suffix trees the rest, so a run that meets the "
        "limit ends at about time_limit / 3 for φ3,fin, whose suffix is a trivial self-loop, and at time_limit for φ3,inf). "
        "Lower bound of the violation, per plan: k = the number of goals no free path reaches, for φ3,fin "
        "(each of their transitions is violated at least once); 2k for φ3,inf (the automaton's initial state "
        "is not accepting, so the prefix must read every goal once to reach acceptance, and every cycle again). "
        "\"violation = bound\" is the share of relaxed plans that are provably minimal. \"certificate = flood fill\": "
        "the share of trials where the planner's own certificate (its lower bound, or its proof that no plan "
        "exists without relaxation) agrees with this independent flood fill."
    )
    return head + "\n\n" + "\n".join(lines)


def write_report(result: dict, results_md: str | Path | None = "docs/results.md",
                 figure: str | Path | None = "docs/figures/infeasibility.png") -> None:
    """Write (or replace) the "Infeasibility study" section of ``results_md`` and the chart."""
    cfg = result["config"]
    if figure is not None:
        figure = Path(figure)
        figure.parent.mkdir(parents=True, exist_ok=True)
        _chart(result, figure)
    if results_md is None:
        return
    from .report import machine_line, write_section
    from .scenarios import BUDGETS

    # Older records lack "budget": name the budget of that many trials (paper first, the default).
    budget = cfg.get("budget") or next((b.name for b in sorted(BUDGETS.values(), key=lambda b: b.name != "paper")
                                         if b.infeasibility_trials == len(result["trials"])), None)
    cmd = "mvltl experiment infeasibility" + (f" --budget {budget}" if budget else f" --trials {len(result['trials'])}")
    body = [
        "The paper's Sec. V-5.5 (`mvltl.experiments.infeasibility`; run with "
        f"`{cmd}`, {result.get('wall_s', 0):.0f} s). Tasks: φ3,fin = `{cfg['tasks']['phi3_fin']}`, "
        f"φ3,inf = `G !o & GF g1 & ... & GF g{cfg['goals']}`. Workspace: {cfg['workspace']}. "
        + machine_line(),
        "",
        _table(result),
        "",
    ]
    write_section(results_md, SECTION, body, [] if figure is None else [("infeasibility study", figure)])


def _chart(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = result["summary"]
    names = list(result["config"]["tasks"])
    labels = [n.replace("phi3_", "φ3,") for n in names]
    x = np.arange(len(names))
    w = 0.36
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    colors = {"relaxed": "#1f77b4", "no_relax": "#d62728"}
    legend = {"relaxed": "minimum-violation (relaxed)", "no_relax": "relax=False (feasible only)"}
    for k, mode in enumerate(("relaxed", "no_relax")):
        vals = [100 * s[f"{n}/{mode}"]["success"] for n in names]
        bars = axes[0].bar(x + (k - 0.5) * w, vals, w, color=colors[mode], label=legend[mode])
        axes[0].bar_label(bars, fmt="%.0f%%", fontsize=8)
        med = [1e3 * s[f"{n}/{mode}"]["median_time_s"] for n in names]
        mx = [1e3 * s[f"{n}/{mode}"]["max_time_s"] for n in names]
        axes[1].bar(x + (k - 0.5) * w, med, w, color=colors[mode], label=legend[mode])
        axes[1].errorbar(x + (k - 0.5) * w, med, yerr=[[0] * len(med), [m - d for m, d in zip(mx, med)]],
                         fmt="none", ecolor="black", capsize=3, lw=1)
    axes[0].set_ylim(0, 135)
    axes[0].set_ylabel("success rate (%)")
    axes[0].set_title(f"plan found ({len(result['trials'])} trials)")
    axes[1].axhline(1000, color="gray", ls="--", lw=1)
    axes[1].set_ylabel("time per plan (ms): median, bar to max")
    axes[1].set_title("time per plan")
    mv = [s[f"{n}/relaxed"]["mean_violation"] or 0 for n in names]
    lb = [s[f"{n}/relaxed"]["mean_lower_bound"] or 0 for n in names]
    b1 = axes[2].bar(x - w / 2, mv, w, color=colors["relaxed"], label="mean violation (relaxed)")
    b2 = axes[2].bar(x + w / 2, lb, w, color="#7f7f7f", label="lower bound (unreachable goals)")
    axes[2].bar_label(b1, fmt="%.2f", fontsize=8)
    axes[2].bar_label(b2, fmt="%.2f", fontsize=8)
    axes[2].set_title("violation of the relaxed plans")
    axes[2].set_ylim(0, 1.4 * max(mv + lb + [0.1]))
    for ax in axes:
        ax.set_xticks(x, labels)
    axes[0].legend(fontsize=7, loc="upper center")
    axes[2].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    from ..plotting import save_figure

    save_figure(fig, path, dpi=120)


def print_summary(result: dict, echo: Callable[[str], None] = print) -> None:
    echo(_table(result))
