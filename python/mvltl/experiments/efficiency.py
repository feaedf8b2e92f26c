"""Experiment 4, training efficiency (the paper's Fig. 6b): wall time for each reach-avoid
segment to reach 90 % success, D-RRT* (tube reward) against D-NED (negative Euclidean distance,
trained on the same pieces with the same settings), on the finite-horizon tasks.

A segment's time is the sum over its pieces of the wall time until the piece's periodic
evaluation first reached 90 % (the compute it took, whatever the parallelism); a segment with a
piece that never got there within the budget counts as "not reached". Runs shared with the
learning curves are reused.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .base import Experiment
from .feasibility import eval_points
from .report import save_result, section_header, timing, write_section
from .runs import Run
from .scenarios import Budget, Protocol, Scenario, scenarios_for
from .schedule import train_counted

__all__ = ["efficiency", "runs_for", "SECTION", "phi3_scenario"]

SECTION = "Training efficiency (Fig. 6b)"
METHODS = ("D-RRT*", "NED")
LABELS = {"D-RRT*": "D-RRT* (ours)", "NED": "D-NED"}


def phi3_scenario(goals: int, root: Path) -> Scenario:
    """φ3,fin (visit ``goals`` random goals in order) for the car in trial 0 of the infeasibility
    study's random cluttered world, with no goal sealed (its spec is written under ``root``)."""
    from mvltl.atomic import atomic_write_text

    from .infeasibility import make_trial, phi3_fin

    world = make_trial(0, goals=goals, seed=0, seal_probability=0.0)
    spec = dict(world.spec, task=phi3_fin(goals))
    path = root / "worlds" / f"phi3_fin_{goals}.json"
    atomic_write_text(path, json.dumps(spec, indent=1) + "\n")
    return Scenario(f"car_phi3_fin_{goals}", f"car, φ3,fin ({goals} goals)", "car", str(path), str(path), phi3_fin(goals))


def _chosen(budget: Budget, every: dict[str, Scenario], root: Path) -> dict[str, Scenario]:
    chosen = {n: every[n] for n in budget.efficiency}
    if budget.phi3_goals:
        s3 = phi3_scenario(budget.phi3_goals, root)
        chosen[s3.name] = s3
    return chosen


def runs_for(budget: Budget, scenarios: dict[str, Scenario], protocol: Protocol, root: Path) -> list[Run]:
    """D-RRT* and D-NED on ``budget.efficiency`` (the learning-curve runs where they are shared)
    and on φ3,fin (``phi3_goals``; its world is written under ``root``)."""
    return _runs(budget, _chosen(budget, scenarios, Path(root)), protocol)


def _runs(budget: Budget, scenarios: dict[str, Scenario], protocol: Protocol) -> list[Run]:
    runs = []
    for name, scen in scenarios.items():
        for method in METHODS:
            if name in budget.learning:       # the learning-curve runs (same folder: trained once)
                runs += [Run.for_budget(scen, "sealed", method, seed, budget, protocol) for seed in range(budget.seeds)]
            else:
                runs += [Run(scen, "sealed", method, seed, budget.efficiency_steps,
                             eval_points(budget.efficiency_steps), budget.eval_episodes, budget.learning_starts,
                             protocol=protocol)
                         for seed in range(budget.efficiency_seeds)]
    return runs


def _segments(manifest: dict) -> list[dict]:
    """Per reach-avoid segment of one run: pieces, wall and steps to 90 % (None: not reached)."""
    by_seg: dict[int, list[dict]] = {}
    for entry, res in zip(manifest["jobs"], manifest["results"]):
        by_seg.setdefault(entry["job"]["index"], []).append(res)
    out = []
    for index, pieces in sorted(by_seg.items()):
        reached = all(p.get("wall_to_90") is not None for p in pieces)
        out.append(dict(index=index, pieces=len(pieces), reached=reached,
                        wall_to_90=sum(p["wall_to_90"] for p in pieces) if reached else None,
                        steps_to_90=sum(p["steps_to_90"] for p in pieces) if reached else None,
                        wall_s=sum(p["wall_s"] for p in pieces)))
    return out


def efficiency(budget: Budget, root: str | Path = "out/experiments", results_md: str | Path | None = "docs/results.md",
               figures: str | Path = "docs/figures", workers: int = 2, progress: bool = True,
               scenarios: dict[str, Scenario] | None = None, protocol: Protocol = Protocol(), overall=None) -> dict:
    t0 = time.monotonic()
    root, figures = Path(root), Path(figures)
    chosen = _chosen(budget, scenarios or scenarios_for(budget.world), root)
    runs = _runs(budget, chosen, protocol)
    manifests, total, before = train_counted(runs, root, workers, progress, overall)
    records = []
    for run, m in zip(runs, manifests):
        for seg in _segments(m):
            records.append(dict(scenario=run.scenario.name, method=run.method, seed=run.seed, steps=run.steps, **seg))
    summary = {}
    for name in chosen:
        for method in METHODS:
            mine = [r for r in records if r["scenario"] == name and r["method"] == method]
            walls = [r["wall_to_90"] for r in mine if r["reached"]]
            summary[f"{name}/{method}"] = dict(
                segments=len(mine), reached=len(walls), median_wall=float(np.median(walls)) if walls else None,
                mean_wall=float(np.mean(walls)) if walls else None,
                median_steps=float(np.median([r["steps_to_90"] for r in mine if r["reached"]])) if walls else None,
                budget_steps=mine[0]["steps"] if mine else None)
    fig = figures / f"training_efficiency{protocol.file_suffix}.png"
    _chart(summary, chosen, fig)
    result = dict(budget=budget.name, protocol=protocol.tag, section=protocol.section(SECTION), records=records,
                  summary=summary, claims=_claims(summary, chosen), rule=RULE, figure=str(fig), timing=timing(t0, total, before))
    save_result(root, f"efficiency{protocol.file_suffix}", result)
    if results_md is not None:
        _report(result, budget, chosen, Path(results_md), fig, protocol)
    return result


RULE = ("at least as many segments reach 90 % with D-RRT* as with D-NED, and D-RRT*'s median wall time to 90 % "
        "among them is lower")


def _claims(summary: dict, scenarios: dict[str, Scenario]) -> list[dict]:
    out = []
    for n in scenarios:
        ours, ned = summary[f"{n}/D-RRT*"], summary[f"{n}/NED"]
        holds = (ours["reached"] >= ned["reached"] and ours["median_wall"] is not None
                 and (ned["median_wall"] is None or ours["median_wall"] < ned["median_wall"]))
        out.append(dict(scenario=n, holds=bool(holds), ours_reached=ours["reached"], ned_reached=ned["reached"],
                        segments=ours["segments"], ours_median_wall=ours["median_wall"],
                        ned_median_wall=ned["median_wall"]))
    return out


def _chart(summary: dict, scenarios: dict[str, Scenario], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mvltl.plotting import save_figure

    names = list(scenarios)
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(1.8 + 2.2 * len(names), 3.6))
    for k, (method, color) in enumerate(zip(METHODS, ("#1f77b4", "#2ca02c"))):
        vals = [summary[f"{n}/{method}"]["median_wall"] or 0.0 for n in names]
        bars = ax.bar(x + (k - 0.5) * 0.38, vals, 0.38, color=color, label=LABELS[method])
        ax.bar_label(bars, labels=[f"{summary[f'{n}/{method}']['reached']}/{summary[f'{n}/{method}']['segments']}"
                                   for n in names], fontsize=8)
    ax.set_xticks(x, [scenarios[n].title for n in names], fontsize=8)
    ax.set_ylabel("median wall time to 90 % per segment (s)")
    ax.set_title("training time per reach-avoid segment (bar labels: segments that reached 90 %)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)


def _report(result: dict, budget: Budget, scenarios: dict[str, Scenario], md: Path, fig: Path,
            protocol: Protocol) -> None:
    s = result["summary"]
    lines = [
        *section_header(f"mvltl experiment efficiency {budget.cli_args()} {protocol.cli_args()}", result["timing"]),
        f"Protocol: {protocol.describe()}.",
        "",
        "Wall time of each reach-avoid segment of the plan to reach 90 % success in its periodic "
        "evaluations (sum over the segment's pieces; one worker process per piece, 2 at a time, so times "
        "include the shared machine's contention), D-RRT* against D-NED (the same pieces, the same SAC "
        "settings, the reward replaced by minus the distance to the segment's goal region; with a split, to "
        "the piece's last waypoint on the pieces inside a segment). Budget per piece: "
        + ", ".join(f"{scenarios[n].title}: {s[f'{n}/D-RRT*']['budget_steps']:,} steps" for n in scenarios) + ".",
        "",
        "| task | method | segments reaching 90 % | median wall to 90 % per segment | mean | median steps to 90 % |",
        "|---|---|---|---|---|---|",
    ]
    def fmt(x, unit="s"):
        return "-" if x is None else f"{x:,.0f} {unit}".strip()

    for n in scenarios:
        for method in METHODS:
            v = s[f"{n}/{method}"]
            lines.append(f"| {scenarios[n].title} | {LABELS[method]} | {v['reached']}/{v['segments']} | "
                         f"{fmt(v['median_wall'])} | {fmt(v['mean_wall'])} | {fmt(v['median_steps'], '')} |")
    lines += ["", f"Claim: D-RRT* trains each reach-avoid segment faster than D-NED. Rule: {RULE}.", ""]
    for c in result["claims"]:
        lines.append(f"- {scenarios[c['scenario']].title}: {'**holds**' if c['holds'] else '**does not hold**'} "
                     f"({c['ours_reached']} vs {c['ned_reached']} segments reached 90 %; median wall "
                     f"{fmt(c['ours_median_wall'])} vs {fmt(c['ned_median_wall'])})")
    write_section(md, protocol.section(SECTION), lines, [("training efficiency", fig)])


class Efficiency(Experiment):
    name = "efficiency"
    help = "Fig. 6b: wall time per reach-avoid segment to 90 %% success, D-RRT* vs D-NED"
    measure = staticmethod(efficiency)
    runs_for = staticmethod(runs_for)

    def summary(self, result):
        lines = []
        for key, v in result["summary"].items():
            wall = "-" if v["median_wall"] is None else f"{v['median_wall']:.0f} s"
            lines.append(f"{key:<28} segments at 90 %: {v['reached']}/{v['segments']}; median wall per segment {wall}")
        return lines
