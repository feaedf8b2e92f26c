"""Experiment 1, learning curves (the paper's Fig. 4 and 5): D-RRT* against G-RRT*, NED and TL.

Every method trains on the same sealed (infeasible) world with the same SAC settings and the
same total number of environment steps: D-RRT* and NED one policy per reach-avoid piece of the
plan (``steps`` each), G-RRT* and TL one policy for the whole task (``steps`` x pieces). At
``points`` equally spaced fractions of the budget the whole chained policy is rebuilt from the
snapshots (each policy: its best so far by its own periodic evaluation, runs.py) and executed
from the start under the runtime monitor; an episode succeeds when it
collides with nothing and its monitored violation is the plan's minimum (the paper's goal:
minimally violating, not merely moving). Curves are the mean ± std over seeds.
"""
from __future__ import annotations

import csv
import io
import time
from pathlib import Path

import numpy as np

from .base import Experiment
from .report import mean_std, save_result, section_header, timing, write_section
from .runs import EPISODE_SEED, Run, evaluate_snapshots, own_evaluation_counts
from .scenarios import METHODS, Budget, Protocol, Scenario, scenarios_for
from .schedule import train_counted
from .trajectories import best_baseline, trajectory_figure

__all__ = ["learning_curves", "runs_for", "SECTION", "compare"]

SECTION = "Learning curves (Fig. 4, 5)"
COLORS = {"D-RRT*": "#1f77b4", "G-RRT*": "#ff7f0e", "NED": "#2ca02c", "TL": "#d62728"}
CSV_COLUMNS = ["scenario", "method", "seed", "point", "total_steps", "steps_per_policy", "success_rate",
               "mean_violation", "plan_minimum", "collisions", "timeouts", "mean_return", "protocol"]


def runs_for(budget: Budget, scenarios: dict[str, Scenario], protocol: Protocol, root: Path | None = None) -> list[Run]:
    """The runs of the learning curves (every scenario, method and seed of ``budget``)."""
    return [Run.for_budget(scenarios[name], "sealed", method, seed, budget, protocol)
            for name in budget.learning for method in budget.methods for seed in range(budget.seeds)]


def _plot(name: str, title: str, rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mvltl.plotting import save_figure

    fig, (ax_s, ax_r) = plt.subplots(1, 2, figsize=(11, 3.8))
    for method in METHODS:
        mine = [r for r in rows if r["method"] == method]
        if not mine:
            continue
        steps = sorted({r["total_steps"] for r in mine})
        for ax, key in ((ax_s, "success_rate"), (ax_r, "mean_return")):
            vals = [[r[key] for r in mine if r["total_steps"] == s and r[key] is not None] for s in steps]
            xs = [s for s, v in zip(steps, vals) if v]
            m = np.array([np.mean(v) for v in vals if v])
            sd = np.array([np.std(v) for v in vals if v])
            lo, hi = np.array([np.min(v) for v in vals if v]), np.array([np.max(v) for v in vals if v])
            if not xs:
                continue
            ax.plot(xs, m, "-o", ms=3, color=COLORS[method], label=method)
            ax.fill_between(xs, m - sd, m + sd, color=COLORS[method], alpha=0.25, lw=0)
            ax.fill_between(xs, lo, hi, color=COLORS[method], alpha=0.08, lw=0)
    ax_s.set_ylim(-0.05, 1.05)
    ax_s.set_xlabel("environment steps (all policies of the method)")
    ax_s.set_ylabel("task success rate (monitored)")
    ax_s.set_title(f"{title}: success (no collision, violation = plan minimum)\n"
                   "line: mean over seeds; dark band: ± std; light band: min-max", fontsize=9)
    ax_r.set_xlabel("environment steps (all policies of the method)")
    ax_r.set_ylabel("evaluation return (each method's own reward)")
    ax_r.set_yscale("symlog", linthresh=1.0)     # the methods' goal rewards differ by orders of magnitude
    ax_r.set_title("return (symlog; scales differ between methods)", fontsize=9)
    ax_s.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)


def _summary(rows: list[dict]) -> dict:
    """Per (scenario, method): final success mean/std over seeds, the mean over all points (area
    under the curve) and the success at every point."""
    out: dict = {}
    for scen in sorted({r["scenario"] for r in rows}):
        for method in METHODS:
            mine = [r for r in rows if r["scenario"] == scen and r["method"] == method]
            if not mine:
                continue
            last = max(r["point"] for r in mine)
            final = [r["success_rate"] for r in mine if r["point"] == last]
            points = sorted({r["point"] for r in mine})
            out[f"{scen}/{method}"] = dict(
                final_mean=float(np.mean(final)), final_std=float(np.std(final)), seeds=len(final),
                auc=float(np.mean([r["success_rate"] for r in mine])),
                by_point=[float(np.mean([r["success_rate"] for r in mine if r["point"] == p])) for p in points],
                total_steps=[int(np.mean([r["total_steps"] for r in mine if r["point"] == p])) for p in points],
                final_violation=mean_std([r["mean_violation"] for r in mine if r["point"] == last]),
                plan_minimum=mine[0]["plan_minimum"],
                final_collisions=float(np.mean([r["collisions"] for r in mine if r["point"] == last])))
    return out


#: The rule of "A beats B" (stated in the report): A's final mean success exceeds B's by more
#: than the larger of the two seed standard deviations, and A's mean over the curve is at least
#: B's; "B beats A" the same way round; anything else is within the seeds' spread.
RULE = ("A beats B when A's final success (mean over seeds) exceeds B's by more than the larger of their two "
        "seed standard deviations and A's mean success over the curve is at least B's")


def compare(a: dict, b: dict) -> str:
    """"better", "worse" or "tie" (within the seeds' spread) of summary ``a`` against ``b`` (``RULE``)."""
    margin = max(a["final_std"], b["final_std"])
    if a["final_mean"] - b["final_mean"] > margin and a["auc"] >= b["auc"]:
        return "better"
    if b["final_mean"] - a["final_mean"] > margin and b["auc"] >= a["auc"]:
        return "worse"
    return "tie"


def _claims(summary: dict, scenarios: list[str]) -> list[dict]:
    """D-RRT* against each baseline (``RULE``): holds only when D-RRT* is better."""
    claims = []
    for scen in scenarios:
        ours = summary.get(f"{scen}/D-RRT*")
        for method in METHODS:
            other = summary.get(f"{scen}/{method}")
            if method == "D-RRT*" or ours is None or other is None:
                continue
            verdict = compare(ours, other)
            claims.append(dict(scenario=scen, baseline=method, holds=verdict == "better", verdict=verdict,
                               ours_final=ours["final_mean"], ours_std=ours["final_std"],
                               baseline_final=other["final_mean"], baseline_std=other["final_std"],
                               ours_auc=ours["auc"], baseline_auc=other["auc"]))
    return claims


def learning_curves(budget: Budget, root: str | Path = "out/experiments", results_md: str | Path | None = "docs/results.md",
                    figures: str | Path = "docs/figures", workers: int = 2, progress: bool = True,
                    scenarios: dict[str, Scenario] | None = None, protocol: Protocol = Protocol(), overall=None) -> dict:
    """Train (or reuse) every run of ``budget.methods`` under ``protocol``, evaluate the chained
    policies at every point, write ``<root>/learning_curves<suffix>.csv``, one PNG per scenario
    and the report section (the protocol's tag in the names unless it is the default)."""
    from mvltl.atomic import atomic_write_text

    t0 = time.monotonic()
    root, figures = Path(root), Path(figures)
    scenarios = scenarios or scenarios_for(budget.world)
    runs = runs_for(budget, scenarios, protocol, root)
    _, total, before = train_counted(runs, root, workers, progress, overall)
    curves = evaluate_snapshots(runs, root, budget.episodes, workers=workers, progress=progress)
    rows = []
    for run, points in zip(runs, curves):
        for p in points:
            rows.append(dict(scenario=run.scenario.name, method=run.method, seed=run.seed,
                             **{k: p[k] for k in CSV_COLUMNS[3:-1]}, protocol=protocol.tag))
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS)
    w.writeheader()
    w.writerows(rows)
    csv_path = root / f"learning_curves{protocol.file_suffix}.csv"
    atomic_write_text(csv_path, buf.getvalue())
    figs = {}
    for name in budget.learning:
        figs[name] = figures / f"learning_{name}{protocol.file_suffix}.png"
        _plot(name, scenarios[name].title, [r for r in rows if r["scenario"] == name], figs[name])
    summary = _summary(rows)
    for key, counts in own_evaluation_counts(runs, root, lambda r: f"{r.scenario.name}/{r.method}").items():
        summary.setdefault(key, {}).update(counts)
    claims = _claims(summary, list(budget.learning))
    episodes = _trajectories(runs, summary, root, figures, protocol)
    result = dict(budget=budget.name, protocol=protocol.tag, section=protocol.section(SECTION), rows=rows,
                  summary=summary, claims=claims, rule=RULE, trajectories=episodes, csv=str(csv_path),
                  figures={k: str(v) for k, v in figs.items()}, timing=timing(t0, total, before))
    save_result(root, f"learning_curves{protocol.file_suffix}", result)
    if results_md is not None:
        _report(result, budget, scenarios, Path(results_md), figs, csv_path, protocol)
    return result


def _trajectories(runs: list[Run], summary: dict, root: Path, figures: Path, protocol: Protocol) -> dict:
    """Per scenario: one executed episode of D-RRT* and of the best baseline (seed 0 of each),
    drawn over the plan (``trajectories.py``)."""
    out: dict = {}
    for name in dict.fromkeys(r.scenario.name for r in runs):
        mine = {r.method: r for r in runs if r.scenario.name == name and r.seed == 0}
        shown = [m for m in ("D-RRT*", best_baseline(summary, name, list(mine))) if m in mine]
        out[name] = [trajectory_figure(mine[m], root, figures / f"trajectory_{name}_{_file(m)}{protocol.file_suffix}.png")
                     for m in shown]
    return out


def _file(method: str) -> str:
    return method.lower().replace("*", "star").replace("-", "_")


def _report(result: dict, budget: Budget, scenarios: dict[str, Scenario], md: Path, figs: dict, csv_path: Path,
            protocol: Protocol) -> None:
    s = result["summary"]
    lines = [
        *section_header(f"mvltl experiment learning-curves {budget.cli_args()} {protocol.cli_args()}", result["timing"],
                        csv_path),
        f"Protocol: {protocol.describe()}. "
        f"Every method gets the same SAC settings (our defaults, docs/training.md; no restarts) and the same "
        f"total environment steps: D-RRT* (ours: tube reward per piece) and NED (the paper's D-NED: minus the "
        f"distance to the segment's goal region; with a split, to the piece's last waypoint on the pieces "
        f"inside a segment) train one policy per piece of the plan with "
        f"{budget.steps:,} steps each; G-RRT* (the tube over the whole lasso) and TL (automaton-based reward, "
        f"Cai et al.) train one policy for the whole task with {budget.steps:,} × (number of pieces) steps. "
        f"At {budget.points} points along the budget the chained policy is rebuilt from snapshots (each "
        f"policy: its best so far by its own periodic evaluation, the same rule for every method) and run "
        f"{budget.episodes} times from the start under the runtime monitor: success = no collision and "
        f"monitored violation = the plan's minimum. {budget.seeds} seeds; mean ± std. The goal g2 is sealed. "
        f"The last column counts each method's policies by their own periodic evaluations during training "
        f"(the piece or, for G-RRT* and TL, the whole task run alone from its training starts): a chain "
        f"succeeds only when all of its policies do.",
        "",
        "| task | world | method | success at the end (mean ± std) | success by point (mean over seeds) | "
        "mean success over the curve | monitored violation at the end (plan minimum) | collisions per "
        f"{budget.episodes} episodes at the end | policies (all seeds): any own evaluation > 0 / ≥ 90 % |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in budget.learning:
        for method in METHODS:
            v = s.get(f"{name}/{method}")
            if v is None:
                continue
            by_point = " ".join(f"{x:.2f}" for x in v["by_point"])
            lines.append(f"| {scenarios[name].title} | `{Path(scenarios[name].spec).name}` | {method} | "
                         f"{v['final_mean']:.2f} ± {v['final_std']:.2f} | {by_point} (at {v['total_steps'][0]:,} … "
                         f"{v['total_steps'][-1]:,} steps) | {v['auc']:.2f} | {v['final_violation']} "
                         f"({v['plan_minimum']}) | {v['final_collisions']:.1f} | "
                         f"{v.get('policies_any', 0)} / {v.get('policies_90', 0)} of {v.get('policies_trained', 0)} |")
    lines += ["", f"Claim: D-RRT* beats each baseline in success rate at equal steps. Rule: {RULE}.", ""]
    for c in result["claims"]:
        how = {"better": "**holds**", "worse": "**does not hold** (the baseline is better)",
               "tie": "**does not hold** (within the seeds' spread)"}[c["verdict"]]
        lines.append(f"- {scenarios[c['scenario']].title} vs {c['baseline']}: {how} (final "
                     f"{c['ours_final']:.2f} ± {c['ours_std']:.2f} vs {c['baseline_final']:.2f} ± "
                     f"{c['baseline_std']:.2f}; curve mean {c['ours_auc']:.2f} vs {c['baseline_auc']:.2f})")
    shown = []
    for name, eps in result["trajectories"].items():
        lines += ["", f"Trajectories, {scenarios[name].title}: one episode (seed {EPISODE_SEED}) of each "
                  "policy deployed at the end (seed-0 runs; each policy its best periodic evaluation), D-RRT* and "
                  "the baseline with the highest final success: "
                  + "; ".join(f"{e['method']}: {e['outcome']} (violation {e['violation']}, plan minimum "
                              f"{e['plan_minimum']})" for e in eps) + "."]
        shown += [(f"trajectory, {scenarios[name].title}, {e['method']}", Path(e["figure"])) for e in eps]
    write_section(md, protocol.section(SECTION), lines,
                  [(f"learning curves, {scenarios[n].title}", f) for n, f in figs.items()] + shown)


class LearningCurves(Experiment):
    name = "learning-curves"
    help = "Fig. 4/5: D-RRT* vs G-RRT*, NED, TL at equal environment steps (chained policy, monitored)"
    measure = staticmethod(learning_curves)
    runs_for = staticmethod(runs_for)

    def episodes(self, budget, runs):
        return len(runs) * budget.points * budget.episodes

    def summary(self, result):
        lines = [f"{'task/method':<28} {'final success':>14} {'curve mean':>11}"]
        lines += [f"{key:<28} {v['final_mean']:>8.2f} ± {v['final_std']:.2f} {v['auc']:>11.2f}"
                  for key, v in result["summary"].items()]
        lines += [f"{'holds' if c['holds'] else 'FAILS'}: D-RRT* beats {c['baseline']} on {c['scenario']}"
                  for c in result["claims"]]
        return lines
