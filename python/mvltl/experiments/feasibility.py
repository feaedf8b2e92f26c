"""Experiment 2, feasibility generalisation (Sec. V): the sealing walls removed, the same task is
feasible, the minimally-violating plan has violation 0 and the executed chained policy must
satisfy the task *exactly* (monitored violation 0, no collision), as Theorem 2 promises.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .base import Experiment
from .report import save_result, section_header, timing, write_section
from .runs import EPISODE_SEED, Run, plan_world
from .scenarios import Budget, Protocol, Scenario, scenarios_for
from .schedule import train_counted

__all__ = ["feasibility", "runs_for", "SECTION", "eval_points"]

SECTION = "Feasibility generalisation"
#: Evaluation (and early-stop check) interval of runs that are not learning curves.
EVAL_EVERY = 2_500


def eval_points(steps: int) -> int:
    """Points of a run that only needs its final policy: an evaluation every ``EVAL_EVERY`` steps
    (the early stop needs them)."""
    return max(1, steps // EVAL_EVERY)


def runs_for(budget: Budget, scenarios: dict[str, Scenario], protocol: Protocol, root: Path | None = None) -> list[Run]:
    """D-RRT* (seed 0) in the feasible world of each of ``budget.feasibility``."""
    return [Run(scenarios[n], "feasible", "D-RRT*", 0, budget.feasibility_steps, eval_points(budget.feasibility_steps),
                budget.eval_episodes, budget.learning_starts, protocol=protocol) for n in budget.feasibility]


def feasibility(budget: Budget, root: str | Path = "out/experiments", results_md: str | Path | None = "docs/results.md",
                figures: str | Path = "docs/figures", workers: int = 2, progress: bool = True,
                scenarios: dict[str, Scenario] | None = None, protocol: Protocol = Protocol(), overall=None) -> dict:
    from mvltl.chain import ChainedPolicy, evaluate_chain
    from mvltl.planning import load_spec
    from mvltl.plotting import plot_plan

    t0 = time.monotonic()
    root, figures = Path(root), Path(figures)
    scenarios = scenarios or scenarios_for(budget.world)
    runs = runs_for(budget, scenarios, protocol, root)
    _, total, before = train_counted(runs, root, workers, progress, overall)
    records, figs = [], {}
    for run in runs:
        scen = run.scenario
        sealed, feasible = plan_world(scen, "sealed", root), plan_world(scen, "feasible", root)
        policy = ChainedPolicy.load(run.folder(root), laps=1)
        ev = evaluate_chain(policy, budget.feasibility_episodes, seed=EPISODE_SEED, progress=progress)
        exact = sum(1 for r in ev["runs"] if not r["collided"] and r["violation"] == 0)
        shown = [policy.run(seed=EPISODE_SEED + k)[0] for k in range(min(3, budget.feasibility_episodes))]
        figs[scen.name] = figures / f"feasibility_{scen.name}{protocol.file_suffix}.png"
        plot_plan(feasible, load_spec(scen.feasible_spec), figs[scen.name],
                  trajectories=[(np.asarray(e.positions), e.collided) for e in shown],
                  title=f"{scen.title}, sealing walls removed: plan violation {feasible.violation['total']}; "
                        f"{exact}/{ev['episodes']} episodes satisfy the task exactly")
        records.append(dict(scenario=scen.name, title=scen.title, feasible_spec=scen.feasible_spec,
                            sealed_plan_violation=sealed.violation["total"],
                            feasible_plan_violation=feasible.violation["total"], episodes=ev["episodes"],
                            exact=exact, exact_rate=exact / max(1, ev["episodes"]), collisions=ev["collisions"],
                            timeouts=ev["timeouts"], mean_violation=ev["mean_violation"],
                            policies=len(policy.jobs)))
    result = dict(budget=budget.name, protocol=protocol.tag, section=protocol.section(SECTION), records=records,
                  figures={k: str(v) for k, v in figs.items()}, timing=timing(t0, total, before))
    save_result(root, f"feasibility{protocol.file_suffix}", result)
    if results_md is not None:
        _report(result, budget, Path(results_md), figs, root, protocol)
    return result


def _report(result: dict, budget: Budget, md: Path, figs: dict, root: Path, protocol: Protocol) -> None:
    lines = [
        *section_header(f"mvltl experiment feasibility {budget.cli_args()} {protocol.cli_args()}", result["timing"]),
        f"Protocol: {protocol.describe()}.",
        "",
        f"The same tasks with the sealing walls around g2 removed. Planned with the same minimum-violation "
        f"planner (nothing is told that the task became feasible), D-RRT* trained with at most "
        f"{budget.feasibility_steps:,} steps per policy (early stop at 100 %), then {budget.feasibility_episodes} "
        f"monitored episodes of the chained policy. \"Exactly satisfied\": no collision and monitored violation 0.",
        "",
        "| task | world | plan violation, sealed | plan violation, walls removed | policies | exactly satisfied | "
        "mean monitored violation | collisions | segment timeouts |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in result["records"]:
        mv = "-" if r["mean_violation"] is None else f"{r['mean_violation']:.2f}"
        lines.append(f"| {r['title']} | `{Path(r['feasible_spec']).name}` | {r['sealed_plan_violation']} | "
                     f"{r['feasible_plan_violation']} | {r['policies']} | {r['exact']}/{r['episodes']} "
                     f"({r['exact_rate']:.0%}) | {mv} | {r['collisions']} | {r['timeouts']} |")
    write_section(md, protocol.section(SECTION), lines, [(f"feasibility generalisation, {n}", f) for n, f in figs.items()])


class Feasibility(Experiment):
    name = "feasibility"
    help = "sealing walls removed: plan violation 0 and the chained policy satisfies the task exactly"
    measure = staticmethod(feasibility)
    runs_for = staticmethod(runs_for)

    def episodes(self, budget, runs):
        return len(budget.feasibility) * budget.feasibility_episodes

    def summary(self, result):
        return [f"{r['title']}: plan violation {r['sealed_plan_violation']} sealed -> {r['feasible_plan_violation']} "
                f"without the walls; exactly satisfied {r['exact']}/{r['episodes']}" for r in result["records"]]
