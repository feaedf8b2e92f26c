"""Figures of one executed episode of a trained chained policy over its plan (the paper's Fig. 4/5
show the worlds; these show what the learned policies do in them).

``trajectory_figure(run, root, path)`` loads the run's deployed policies (each ``model.zip``:
its best periodic evaluation, as ``mvltl run`` would), executes the chain once from the spec's
start under the monitor (episode seed ``EPISODE_SEED``, as the learning curves' first episode)
and draws the path over the plan and the world with ``plotting.plot_plan``: a top view for the
car, a 3D view for the quadrotor. The title gives the episode's verdict.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .runs import EPISODE_SEED, Run, plan_world, world_spec

__all__ = ["trajectory_figure", "best_baseline"]


def best_baseline(summary: dict, scenario: str, methods) -> str | None:
    """The baseline with the highest final success on ``scenario`` (ties: the higher mean over
    the curve, then the order of ``methods``)."""
    best, key = None, None
    for m in methods:
        v = summary.get(f"{scenario}/{m}")
        if m == "D-RRT*" or v is None:
            continue
        k = (v["final_mean"], v["auc"])
        if key is None or k > key:
            best, key = m, k
    return best


def trajectory_figure(run: Run, root: Path, path: Path) -> dict:
    """Execute ``run``'s chained policy once and draw it to ``path``; returns the episode's
    verdict (success, violation, plan minimum, collided, goals visited, steps) and the path."""
    from mvltl.chain import ChainedPolicy
    from mvltl.plotting import plot_plan

    policy = ChainedPolicy.load(run.folder(root), laps=1)
    ep, _ = policy.run(seed=EPISODE_SEED)
    outcome = ("collision" if ep.collided else "success" if ep.success else "violation above the plan's minimum")
    violation = "inf" if not np.isfinite(ep.violation) else f"{ep.violation:g}"
    title = (f"{run.scenario.title}, {run.method} (seed {run.seed}, {run.steps:,} steps per policy, "
             f"{len(policy.jobs)} {'policy' if len(policy.jobs) == 1 else 'policies'}): one episode\n"
             f"{outcome}: monitored violation {violation} (plan minimum {ep.plan_minimum}), goals visited "
             f"{', '.join(ep.goals_visited) or 'none'}, {ep.steps} steps, {ep.timeouts} segment timeout(s)")
    plot_plan(plan_world(run.scenario, run.world, root), world_spec(run.scenario, run.world), path,
              trajectories=[(np.asarray(ep.positions), ep.collided)], title=title)
    return dict(method=run.method, seed=run.seed, figure=str(path), success=bool(ep.success),
                violation=None if not np.isfinite(ep.violation) else float(ep.violation),
                plan_minimum=ep.plan_minimum, collided=bool(ep.collided), goals_visited=list(ep.goals_visited),
                steps=ep.steps, timeouts=ep.timeouts, outcome=outcome)
