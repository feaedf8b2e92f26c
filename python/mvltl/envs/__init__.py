"""PyBullet environments for one reach-avoid segment of a plan (docs/envs.md).

``make("car" | "drone", spec, segment, reward=None, **kw)`` -> a ``gymnasium.Env``; the default reward
is ``mvltl.rewards.TubeReward(segment)``. ``spec``: a ``mvltl.Spec``, a path, spec JSON text or dict.
Keyword arguments (all optional): ``pos_noise`` (m, std of the start around ``waypoints[0]``),
``vel_scale`` (initial velocities drawn uniformly in ``[-vel_scale, vel_scale]`` times the maxima),
``heading`` (rad, mean initial heading/yaw; default the direction to ``waypoints[1]``),
``heading_noise`` (rad, the spread around it), ``lookahead`` (targets in the observation),
``max_steps`` / ``time_slack`` / ``extra_steps`` (truncation), ``render_mode="rgb_array"``,
``render_size``. ``lasso_segment(plan)`` turns a whole plan into one segment for the
whole-task baselines (TL, G-RRT*).
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from .render import render_world, save_rollout
from .world import SegmentEnv, World


def lasso_segment(plan, laps: int = 1) -> SimpleNamespace:
    """The whole lasso of a plan (prefix, then ``laps`` rounds of the suffix cycle) as one
    segment-like object, for the baselines that learn one policy for the whole task (the TL
    and G-RRT* rewards): ``make(robot, spec, lasso_segment(plan), reward=TlReward(...))``."""
    if not plan.found:
        raise ValueError("lasso_segment: the plan has no path (found is False)")
    if laps < 0:
        raise ValueError(f"lasso_segment: laps must be >= 0, got {laps}")
    nodes = list(plan.prefix) + list(plan.suffix[1:]) * laps
    # Consecutive duplicates (a transition taken in place) add no length and no waypoint; the
    # waypoint keeps the automaton state of the last of them (``qs``: the plan's state at each
    # waypoint, where a start along the lasso resumes the automaton).
    waypoints, qs = [np.asarray(nodes[0]["x"], float)], [int(nodes[0]["q"])]
    for n in nodes[1:]:
        x = np.asarray(n["x"], float)
        if np.linalg.norm(x - waypoints[-1]) > 1e-12:
            waypoints.append(x)
            qs.append(int(n["q"]))
        else:
            qs[-1] = int(n["q"])
    w = np.vstack(waypoints)
    step = np.linalg.norm(np.diff(w, axis=0), axis=1)
    cost_to_go = np.concatenate([np.cumsum(step[::-1])[::-1], [0.0]])
    return SimpleNamespace(index=-1, part="lasso", q=plan.prefix[0]["q"], q_next=plan.suffix[-1]["q"],
                           goal="", goal_label=0, waypoints=w, cost_to_go=cost_to_go, qs=qs,
                           length=float(step.sum()), violation=plan.violation["total"])


def env_class(robot: str) -> type:
    """The env class of ``robot`` ("car" or "drone")."""
    if robot == "car":
        from .car import CarEnv

        return CarEnv
    if robot == "drone":
        from .drone import DroneEnv

        return DroneEnv
    raise ValueError(f"unknown robot {robot!r} (expected 'car' or 'drone')")


def make(robot: str, spec, segment, reward=None, **kw):
    return env_class(robot)(spec, segment, reward, **kw)


__all__ = ["make", "env_class", "lasso_segment", "SegmentEnv", "World", "render_world", "save_rollout"]
