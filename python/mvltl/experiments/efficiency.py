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
from pathlib import Path

import numpy as np

from .feasibility import eval_points
from .report import machine_line, write_section
from .runs import Run, train_runs
from .scenarios import Budget, Protocol, Scenario, scenarios_for

__all__ = ["efficiency", "SECTION", "phi3_scenario"]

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
               scenarios: dict[str, Scenario] | None = None, protocol: Protocol = Protocol()) -> dict:
    root, figures = Path(root), Path(figures)
    every = scenarios or scenarios_for(budget.world)
    chosen = {n: every[n] for n in budget.efficiency}
    if budget.phi3_goals:
        s3 = phi3_scenario(budget.phi3_goals, root)
        chosen[s3.name] = s3
    runs = _runs(budget, chosen, protocol)
    manifests = train_runs(runs, root, workers=workers, progress=progress)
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
    result = dict(budget=budget.name, records=records, summary=summary, figure=str(fig))
    if results_md is not None:
        _report(result, budget, chosen, Path(results_md), fig, protocol)
    return result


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
        f"`mvltl experiment efficiency --budget {budget.name} {protocol.cli_args()}`. " + machine_line(),
        "",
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
    lines += ["", "Claim: D-RRT* trains each reach-avoid segment faster than D-NED (at least as many segments reach "
              "90 %, and a lower median wall time among them):", ""]
    for n in scenarios:
        ours, ned = s[f"{n}/D-RRT*"], s[f"{n}/NED"]
        holds = (ours["reached"] >= ned["reached"] and ours["median_wall"] is not None
                 and (ned["median_wall"] is None or ours["median_wall"] < ned["median_wall"]))
        lines.append(f"- {scenarios[n].title}: {'**holds**' if holds else '**does not hold**'} "
                     f"({ours['reached']} vs {ned['reached']} segments reached 90 %)")
    write_section(md, protocol.section(SECTION), lines, [("training efficiency", fig)])
