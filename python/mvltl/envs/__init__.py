"""PyBullet environments for one reach-avoid segment of a plan (docs/envs.md).

``make("car" | "drone", spec, segment, reward=None, **kw)`` -> a ``gymnasium.Env``; the default reward
is ``mvltl.rewards.TubeReward(segment)``. ``spec``: a ``mvltl.Spec``, a path, spec JSON text or dict.
Keyword arguments (all optional): ``pos_noise`` (m, std of the start around ``waypoints[0]``),
``vel_scale`` (initial velocities drawn uniformly in ``[-vel_scale, vel_scale]`` times the maxima),
``heading_noise`` (rad, initial heading/yaw spread around the direction to ``waypoints[1]``),
``max_steps`` / ``time_slack`` / ``extra_steps`` (truncation), ``render_mode="rgb_array"``,
``render_size``.
"""
from __future__ import annotations

from .render import render_world, save_rollout
from .world import SegmentEnv, World


def make(robot: str, spec, segment, reward=None, **kw):
    if robot == "car":
        from .car import CarEnv

        return CarEnv(spec, segment, reward, **kw)
    if robot == "drone":
        from .drone import DroneEnv

        return DroneEnv(spec, segment, reward, **kw)
    raise ValueError(f"unknown robot {robot!r} (expected 'car' or 'drone')")


__all__ = ["make", "SegmentEnv", "World", "render_world", "save_rollout"]
