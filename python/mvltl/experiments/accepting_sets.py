"""Experiment 5, the "accepting sets" baseline (Hasanbeig et al. 2019; the paper's Sec. V).

That method rewards a policy for every accepting set of the (LDG)Büchi automaton its trajectory
visits, and handles an infeasible task by visiting as many accepting sets as it can. For
φ1,fin with g2 sealed the automaton has a single accepting set, and no trajectory reaches it
*without violation* (the exact product has no accepting run: standard TL-RRT* returns no plan),
so that reward is zero on every trajectory: every policy is optimal and nothing is learned.

Measured here, on the sealed world: the exact automaton (transitions only where the label
enables them, i.e. zero violation) is tracked along (a) random-action exploration episodes and
(b) the executed D-RRT* chained policy; for each episode we record the accepting-set reward
(accepting visits of an exact run) and the monitored violation of our relaxed product.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .base import Experiment
from .report import save_result, section_header, timing, write_section
from .runs import EPISODE_SEED, Run, plan_world, world_spec
from .scenarios import Budget, Protocol, Scenario, scenarios_for
from .schedule import train_counted

__all__ = ["accepting_sets", "exact_accepting_visits", "runs_for", "SECTION"]

SECTION = "Baseline: visiting accepting sets (Hasanbeig et al.)"


def exact_accepting_visits(automaton, labels, cap: int = 1) -> int:
    """Accepting visits (up to ``cap``) that a run of the *exact* automaton can make on the label
    sequence ``labels``: the most visits reachable at violation 0 in the relaxed-product DP."""
    from mvltl.monitor import TraceMonitor

    mon = TraceMonitor(automaton, lambda x: x, visits_needed=cap)
    for label in labels:
        mon.read(label)
    zero = np.where(np.min(mon.cost, axis=0) == 0.0)[0]
    return int(zero.max()) if zero.size else 0


def _random_episode(job, seed: int, steps: int) -> tuple[list, list, bool]:
    """Uniform random actions from the spec's start for ``steps`` steps (or until a collision)."""
    from mvltl import envs
    from mvltl.rewards import labeler_from_spec
    from mvltl.training.tasks import segment_reward

    env = envs.make(job.robot, job.spec_json, job.segment, reward=segment_reward(job, steps), max_steps=steps,
                    lookahead=job.train_config.lookahead)
    label = labeler_from_spec(job.spec)
    try:
        start = np.asarray(json.loads(job.spec_json)["start"], float)
        _obs, info = env.reset(seed=seed, options={"x0": start})
        rng = np.random.default_rng(seed)
        positions, labels, collided = [info["x"].tolist()], [frozenset(label(info["x"]))], False
        for _ in range(steps):
            _obs, _r, terminated, truncated, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
            positions.append(info["x"].tolist())
            labels.append(frozenset(label(info["x"])))
            if info["collided"]:
                collided = True
                break
            if terminated or truncated:     # the first piece's goal ball, or the horizon
                break
    finally:
        env.close()
    return positions, labels, collided


def runs_for(budget: Budget, scenarios: dict[str, Scenario], protocol: Protocol, root: Path | None = None) -> list[Run]:
    """The D-RRT* run (seed 0) of ``budget.accepting``: the learning-curve run when shared."""
    return [Run.for_budget(scenarios[budget.accepting], "sealed", "D-RRT*", 0, budget, protocol)]


def accepting_sets(budget: Budget, root: str | Path = "out/experiments", results_md: str | Path | None = "docs/results.md",
                   figures: str | Path = "docs/figures", workers: int = 2, progress: bool = True,
                   scenarios: dict[str, Scenario] | None = None, protocol: Protocol = Protocol(), overall=None) -> dict:
    import mvltl
    from mvltl.chain import ChainedPolicy
    from mvltl.monitor import TraceMonitor
    from mvltl.plotting import plot_plan
    from mvltl.training.tasks import job_step_limit

    t0 = time.monotonic()
    root, figures = Path(root), Path(figures)
    scenarios = scenarios or scenarios_for(budget.world)
    scen = scenarios[budget.accepting]
    plan = plan_world(scen, "sealed", root)
    spec = world_spec(scen, "sealed")
    strict = mvltl.plan(spec, seed=0, relax=False)
    nba = plan.automaton
    (run,) = runs_for(budget, scenarios, protocol, root)    # the learning-curve run when shared
    _, total, before = train_counted([run], root, workers, progress, overall)
    policy = ChainedPolicy.load(run.folder(root), laps=1)
    horizon = sum(job_step_limit(j) for j in policy.jobs)
    episodes = {"random actions": [], "D-RRT* (ours)": []}
    trajectories = []
    n = budget.random_episodes
    for k in range(n):
        pos, labels, collided = _random_episode(policy.jobs[0], 2000 + k, horizon)
        mon = TraceMonitor(nba, lambda x: x, policy.visits_needed())
        for label in labels:
            mon.read(label)
        episodes["random actions"].append(dict(reward=exact_accepting_visits(nba, labels), violation=mon.violation,
                                               collided=collided))
        if k < 3:
            trajectories.append((np.asarray(pos), collided))
        ep, _ = policy.run(seed=EPISODE_SEED + k)
        episodes["D-RRT* (ours)"].append(dict(reward=exact_accepting_visits(nba, [frozenset(l) for l in ep.labels]),
                                              violation=ep.violation, collided=ep.collided))
        if k < 3:
            trajectories.append((np.asarray(ep.positions), ep.collided))
    summary = {}
    for name, eps in episodes.items():
        finite = [e["violation"] for e in eps if np.isfinite(e["violation"])]
        summary[name] = dict(episodes=len(eps), reward_max=max(e["reward"] for e in eps),
                             reward_mean=float(np.mean([e["reward"] for e in eps])),
                             collisions=sum(e["collided"] for e in eps),
                             minimally_violating=sum(1 for e in eps if not e["collided"] and e["violation"] <= plan.violation["total"]),
                             mean_violation=float(np.mean(finite)) if finite else None, unfinished=len(eps) - len(finite))
    fig = figures / f"accepting_sets_{scen.name}{protocol.file_suffix}.png"
    plot_plan(plan, spec, fig, trajectories=trajectories,
              title=f"{scen.title}, g2 sealed: 3 random-action and 3 D-RRT* episodes over the plan")
    result = dict(budget=budget.name, scenario=scen.name, title=scen.title, task=scen.task,
                  automaton=dict(states=nba.num_states, accepting=sorted(int(q) for q in nba.accepting)),
                  strict_plan_found=bool(strict.found), plan_violation=plan.violation["total"], summary=summary,
                  figure=str(fig), protocol=protocol.tag, section=protocol.section(SECTION),
                  timing=timing(t0, total, before))
    save_result(root, f"accepting_sets{protocol.file_suffix}", result)
    if results_md is not None:
        _report(result, budget, Path(results_md), fig, protocol)
    return result


def _report(result: dict, budget: Budget, md: Path, fig: Path, protocol: Protocol) -> None:
    a = result["automaton"]
    lines = [
        *section_header(f"mvltl experiment accepting-sets {budget.cli_args()} {protocol.cli_args()}", result["timing"]),
        f"{result['title']} (`{result['task']}`), g2 sealed. Our automaton has {a['states']} states and one "
        f"accepting set ({len(a['accepting'])} accepting state(s): {a['accepting']}), like the paper's LDGBA of "
        f"φ1,fin (its figure of that automaton: F = {{q3}}). Standard (exact) product planning: "
        f"{'a plan' if result['strict_plan_found'] else '**no plan**'}; minimum-violation plan: violation "
        f"{result['plan_violation']}.",
        "",
        "The accepting-sets reward counts the accepting visits of an exact automaton run along the episode "
        "(Hasanbeig et al. reward each accepting set visited). Episodes: random actions from the start (as "
        "long as the whole chain's step limit) and the trained D-RRT* chained policy (the learning-curve run, "
        "seed 0).",
        "",
        "| policy | episodes | accepting-sets reward: max | mean | minimally violating episodes (no collision, "
        "violation = plan minimum) | mean monitored violation | collisions |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, v in result["summary"].items():
        mv = "-" if v["mean_violation"] is None else f"{v['mean_violation']:.2f}"
        lines.append(f"| {name} | {v['episodes']} | {v['reward_max']} | {v['reward_mean']:.2f} | "
                     f"{v['minimally_violating']}/{v['episodes']} | {mv} | {v['collisions']} |")
    zero = all(v["reward_max"] == 0 for v in result["summary"].values())
    lines += ["", ("The accepting-sets reward is 0 on every episode, of any policy: the objective is flat, so "
                   "maximising it gives no behaviour, while the minimum-violation plan still gives the D-RRT* "
                   "policies a task to learn (their episodes are judged by the monitored violation).") if zero else
              "Some episode earned an accepting-sets reward: the accepting set is reachable here (check the world).",
              ]
    write_section(md, protocol.section(SECTION), lines, [("accepting sets", fig)])


class AcceptingSets(Experiment):
    name = "accepting-sets"
    help = "the accepting-sets reward (Hasanbeig et al.) is flat on phi1,fin with g2 sealed; ours is not"
    measure = staticmethod(accepting_sets)
    runs_for = staticmethod(runs_for)

    def episodes(self, budget, runs):
        return 2 * budget.random_episodes

    def summary(self, result):
        lines = [f"{result['title']}: exact plan {'found' if result['strict_plan_found'] else 'none'}; "
                 f"plan violation {result['plan_violation']}"]
        return lines + [f"{name:<16} accepting-sets reward max {v['reward_max']}; minimally violating "
                        f"{v['minimally_violating']}/{v['episodes']}" for name, v in result["summary"].items()]
