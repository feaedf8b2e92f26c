"""The budget sweep: the learning curves' comparison at 1x, 3x and 10x the budget per policy.

At the paper budget every method's chained policy can stay at 0 success on the paper's
segments, and then the learning curves do not separate the methods: the claims were not
tested. The sweep trains each method of ``budget.methods`` on ``budget.sweep``'s scenarios
(the paper's φ1,fin and φ2,fin) to the largest of ``budget.sweep_multiples`` times
``budget.steps`` per policy, in one run per seed with a snapshot at every multiple of
``budget.steps`` (SAC has no schedule, so the policy at k x steps of the long run is the one a
run of k x steps would train; only the periodic evaluations, one per multiple here, are
sparser than the learning curves'). At every multiple the chained policy is evaluated as in
the learning curves and D-RRT* is compared with each baseline by the same rule
(``curves.RULE``). The report says at which multiple each method's curve leaves 0 and at which
the methods separate, if any.
"""
from __future__ import annotations

import csv
import io
import time
from pathlib import Path

import numpy as np

from .base import Experiment
from .curves import COLORS, RULE, compare
from .report import section_header, save_result, timing, write_section
from .runs import Run, evaluate_snapshots
from .scenarios import METHODS, Budget, Protocol, Scenario, scenarios_for
from .schedule import train_counted

__all__ = ["sweep", "runs_for", "SECTION", "summarize"]

SECTION = "Budget sweep"
CSV_COLUMNS = ["scenario", "method", "seed", "multiple", "steps_per_policy", "total_steps", "success_rate",
               "mean_violation", "plan_minimum", "collisions", "protocol"]


def runs_for(budget: Budget, scenarios: dict[str, Scenario], protocol: Protocol, root: Path | None = None) -> list[Run]:
    """One run per scenario, method and seed, to the largest multiple, a snapshot per multiple."""
    top = budget.sweep_multiples[-1]
    return [Run(scenarios[name], "sealed", method, seed, budget.steps * top, top, budget.eval_episodes,
                budget.learning_starts, protocol=protocol)
            for name in budget.sweep for method in budget.methods for seed in range(budget.seeds)]


def summarize(rows: list[dict], multiples: tuple[int, ...]) -> dict:
    """Per scenario: per method and multiple the success (mean, std over seeds, and the mean over
    the curve up to that multiple: ``curves.compare``'s inputs), the multiple where the method's
    mean success first exceeds 0, D-RRT*'s verdict against each baseline at each multiple, and
    the first multiple where any two methods differ by the rule ("separated at")."""
    out: dict = {}
    for scen in dict.fromkeys(r["scenario"] for r in rows):
        methods = [m for m in METHODS if any(r["scenario"] == scen and r["method"] == m for r in rows)]
        by: dict = {}
        for method in methods:
            mine = [r for r in rows if r["scenario"] == scen and r["method"] == method]
            curve = {}
            for k in sorted({r["multiple"] for r in mine}):
                at = [r["success_rate"] for r in mine if r["multiple"] == k]
                upto = [r["success_rate"] for r in mine if r["multiple"] <= k]
                curve[k] = dict(final_mean=float(np.mean(at)), final_std=float(np.std(at)), auc=float(np.mean(upto)),
                                seeds=len(at))
            left = next((k for k in sorted(curve) if curve[k]["final_mean"] > 0), None)
            by[method] = dict(curve={str(k): v for k, v in curve.items()}, left_zero_at=left)
        verdicts = {}
        separated = None
        for k in multiples:
            here = {m: by[m]["curve"].get(str(k)) for m in methods}
            if any(v is None for v in here.values()):
                continue
            if "D-RRT*" in here:
                verdicts[str(k)] = {m: compare(here["D-RRT*"], v) for m, v in here.items() if m != "D-RRT*"}
            if separated is None and any(compare(here[a], here[b]) != "tie"
                                         for i, a in enumerate(methods) for b in methods[i + 1:]):
                separated = k
        out[scen] = dict(methods=by, verdicts=verdicts, separated_at=separated)
    return out


def sweep(budget: Budget, root: str | Path = "out/experiments", results_md: str | Path | None = "docs/results.md",
          figures: str | Path = "docs/figures", workers: int = 2, progress: bool = True,
          scenarios: dict[str, Scenario] | None = None, protocol: Protocol = Protocol(), overall=None) -> dict:
    """Train (or reuse) the sweep's runs, evaluate their chains at every multiple, write
    ``<root>/sweep<suffix>.csv``, one PNG per scenario and the report section."""
    from mvltl.atomic import atomic_write_text

    t0 = time.monotonic()
    root, figures = Path(root), Path(figures)
    scenarios = scenarios or scenarios_for(budget.world)
    runs = runs_for(budget, scenarios, protocol, root)
    _, total, before = train_counted(runs, root, workers, progress, overall)
    curves = evaluate_snapshots(runs, root, budget.episodes, workers=workers, progress=progress)
    rows = [dict(scenario=run.scenario.name, method=run.method, seed=run.seed, multiple=p["point"],
                 steps_per_policy=p["steps_per_policy"], total_steps=p["total_steps"], success_rate=p["success_rate"],
                 mean_violation=p["mean_violation"], plan_minimum=p["plan_minimum"], collisions=p["collisions"],
                 protocol=protocol.tag)
            for run, points in zip(runs, curves) for p in points]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS)
    w.writeheader()
    w.writerows(rows)
    csv_path = root / f"sweep{protocol.file_suffix}.csv"
    atomic_write_text(csv_path, buf.getvalue())
    figs = {name: figures / f"sweep_{name}{protocol.file_suffix}.png" for name in budget.sweep}
    for name, path in figs.items():
        _plot(scenarios[name].title, [r for r in rows if r["scenario"] == name], budget, path)
    summary = summarize(rows, budget.sweep_multiples)
    result = dict(budget=budget.name, protocol=protocol.tag, section=protocol.section(SECTION), rows=rows,
                  summary=summary, multiples=list(budget.sweep_multiples), steps=budget.steps, rule=RULE,
                  csv=str(csv_path), figures={k: str(v) for k, v in figs.items()}, timing=timing(t0, total, before))
    save_result(root, f"sweep{protocol.file_suffix}", result)
    if results_md is not None:
        _report(result, budget, scenarios, Path(results_md), figs, csv_path, protocol)
    return result


def _plot(title: str, rows: list[dict], budget: Budget, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mvltl.plotting import save_figure

    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    for method in METHODS:
        mine = [r for r in rows if r["method"] == method]
        if not mine:
            continue
        ks = sorted({r["multiple"] for r in mine})
        vals = [[r["success_rate"] for r in mine if r["multiple"] == k] for k in ks]
        m, sd = np.array([np.mean(v) for v in vals]), np.array([np.std(v) for v in vals])
        ax.plot(ks, m, "-o", ms=3, color=COLORS[method], label=method)
        ax.fill_between(ks, m - sd, m + sd, color=COLORS[method], alpha=0.25, lw=0)
    for k in budget.sweep_multiples:
        ax.axvline(k, color="0.8", lw=0.8, zorder=0)
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel(f"budget per policy, multiples of {budget.steps:,} steps (whole-task methods: x pieces)")
    ax.set_ylabel("task success rate (monitored)")
    ax.set_title(f"{title}: budget sweep (mean over seeds ± std)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)


def _report(result: dict, budget: Budget, scenarios: dict[str, Scenario], md: Path, figs: dict, csv_path: Path,
            protocol: Protocol) -> None:
    ks = budget.sweep_multiples
    lines = [
        *section_header(f"mvltl experiment sweep {budget.cli_args()} {protocol.cli_args()}", result["timing"], csv_path),
        f"Protocol: {protocol.describe()}. Each method trains to {ks[-1]} x {budget.steps:,} steps per policy "
        f"(whole-task methods: x the plan's pieces), one run per seed ({budget.seeds} seeds), with a snapshot and "
        f"an own evaluation ({budget.eval_episodes} episodes) at every {budget.steps:,} steps; the chained policy "
        f"(each policy its best snapshot so far) runs {budget.episodes} monitored episodes at every multiple. "
        f"The 1x point equals the learning curves' end except for their denser own evaluations (which choose "
        f"the snapshot and stop a policy at 100 %). Rule of \"beats\": {RULE}.",
        "",
        "| task | method | " + " | ".join(f"success at {k}x (mean ± std)" for k in ks) + " | curve leaves 0 at |",
        "|---|---|" + "---|" * len(ks) + "---|",
    ]
    s = result["summary"]
    for name in budget.sweep:
        if name not in s:
            continue
        for method, v in s[name]["methods"].items():
            cells = []
            for k in ks:
                c = v["curve"].get(str(k))
                cells.append("-" if c is None else f"{c['final_mean']:.2f} ± {c['final_std']:.2f}")
            left = "never (up to the largest multiple)" if v["left_zero_at"] is None else f"{v['left_zero_at']}x"
            lines.append(f"| {scenarios[name].title} | {method} | " + " | ".join(cells) + f" | {left} |")
    lines.append("")
    for name in budget.sweep:
        if name not in s:
            continue
        sep = s[name]["separated_at"]
        verdicts = "; ".join(f"{k}x: " + ", ".join(f"vs {m} {v}" for m, v in vs.items())
                             for k, vs in s[name]["verdicts"].items())
        lines.append(f"- {scenarios[name].title}: the methods "
                     + ("do not separate at any multiple up to " f"{ks[-1]}x" if sep is None else f"separate at {sep}x")
                     + f" (D-RRT* against each baseline, better / worse / tie: {verdicts}).")
    write_section(md, protocol.section(SECTION), lines, [(f"budget sweep, {scenarios[n].title}", f) for n, f in figs.items()])


class Sweep(Experiment):
    name = "sweep"
    help = ("the learning curves' comparison at 1x, 3x and 10x the budget per policy (car phi1,fin and quadrotor "
            "phi2,fin at --budget paper; one run per seed to the largest multiple, the chain evaluated at every "
            "multiple); not part of 'all'")
    in_all = False
    measure = staticmethod(sweep)
    runs_for = staticmethod(runs_for)

    def episodes(self, budget, runs):
        return len(runs) * budget.sweep_multiples[-1] * budget.episodes

    def summary(self, result):
        lines = []
        for scen, v in result["summary"].items():
            for method, m in v["methods"].items():
                cells = "  ".join(f"{k}x {c['final_mean']:.2f}" for k, c in m["curve"].items()
                                  if int(k) in result["multiples"])
                lines.append(f"{scen + '/' + method:<28} {cells}")
            sep = v["separated_at"]
            lines.append(f"{scen}: methods " + ("not separated" if sep is None else f"separate at {sep}x"))
        return lines
