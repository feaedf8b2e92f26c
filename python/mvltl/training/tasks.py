"""What one training run is (``SegmentJob``) and the environment it trains in.

A job is plain data (JSON text of the spec and plan, names, numbers), so it crosses process and
Ray boundaries unchanged. ``make_training_env`` / ``make_eval_env`` turn it into a gymnasium env:

* per-segment rewards (``tube``, ``ned``): the env of ``mvltl.envs.make`` for that segment. The
  goal counts as reached only where the label lets the automaton take the segment's transition
  ``q -> q_next`` at no more than its planned cost (``segment_goal_test``), so a policy that
  reaches its goal ball but not the region does not hand over a wrong label to the next one;
* whole-task rewards (``g-rrt``, ``tl``): one env over the whole lasso (``envs.lasso_segment``,
  ``laps`` suffix laps), the baselines that learn one policy for the task.

Segments longer than ``split_length`` are cut at waypoints into pieces of about equal length
(``split_segment``), each trained as its own reach-avoid task and chained in order: SAC's time to
success grows fast with the length of the path to follow (docs/training.md). Only the last
piece carries the automaton transition. Training starts are spread around the piece's first
waypoint with a standard deviation of half the goal radius of the piece that hands over
(``start_noises``): the chained policy hands over anywhere in that ball.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Callable

import numpy as np

from .config import TrainConfig

__all__ = [
    "REWARDS",
    "PER_SEGMENT_REWARDS",
    "SegmentJob",
    "jobs_for_plan",
    "make_eval_env",
    "make_training_env",
    "segment_goal_test",
    "segment_reward",
    "arrival_headings",
    "chain_units",
    "extend_into_goal",
    "thin_waypoints",
    "job_step_limit",
    "split_segment",
    "start_noises",
]

PER_SEGMENT_REWARDS = ("tube", "ned")
WHOLE_TASK_REWARDS = ("g-rrt", "tl")
REWARDS = PER_SEGMENT_REWARDS + WHOLE_TASK_REWARDS
ROBOTS = ("car", "drone")
#: Start spread (m) of a segment that nothing hands over to (the plan's first segment).
FIRST_SEGMENT_NOISE = 0.05


@dataclass
class SegmentJob:
    """One SAC run. ``index``: the segment (``plan.segments[index]``), or -1 for the whole lasso
    (whole-task rewards). ``out_dir``: where its log, curve, checkpoints and model go."""

    spec_json: str
    plan_json: str
    index: int
    robot: str
    reward: str
    config: dict
    out_dir: str
    seed: int = 0
    laps: int = 1
    piece: int = 0
    pieces: int = 1
    start_noise: float = FIRST_SEGMENT_NOISE
    start_heading: float | None = None
    #: hand-over fine-tuning (training.handovers): the policy to start from, and the states the
    #: chain handed this piece (a share ``handover_share`` of the training starts)
    init_model: str | None = None
    start_states: list | None = None

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise ValueError(f"unknown robot {self.robot!r} (expected one of {', '.join(ROBOTS)})")
        if self.reward not in REWARDS:
            raise ValueError(f"unknown reward {self.reward!r} (expected one of {', '.join(REWARDS)})")

    def __getstate__(self) -> dict:
        # Only the plain fields travel (to worker processes, Ray): the cached plan, spec and
        # config hold C++ objects that do not pickle, and are rebuilt from the JSON on demand.
        d = dict(self.__dict__)
        for cached in ("plan", "spec", "train_config", "segment"):
            d.pop(cached, None)
        return d

    @property
    def name(self) -> str:
        if self.index < 0:
            return "lasso"
        return f"segment_{self.index:02d}" + (f"_{self.piece}" if self.pieces > 1 else "")

    @property
    def key(self) -> tuple[int, int]:
        """(segment index, piece): the job's place in the chain."""
        return (self.index, self.piece)

    @property
    def final_piece(self) -> bool:
        """The piece that ends where the automaton takes the segment's transition."""
        return self.piece == self.pieces - 1

    @cached_property
    def train_config(self) -> TrainConfig:
        return TrainConfig.from_dict(self.config)

    @cached_property
    def plan(self):
        from mvltl.planning import Plan

        return Plan.from_json(self.plan_json)

    @cached_property
    def spec(self):
        from mvltl import _core

        return _core.parse_spec(self.spec_json)

    @cached_property
    def segment(self):
        """The path this job trains on (built once: splitting and the goal extension read the
        plan, the spec and its labels)."""
        from mvltl.envs import lasso_segment

        if self.index < 0:
            return lasso_segment(self.plan, laps=self.laps)
        piece = split_segment(self.plan.segments[self.index], self.pieces)[self.piece]
        if self.reward not in PER_SEGMENT_REWARDS:
            return piece
        piece = thin_waypoints(piece, self.train_config.min_waypoint_spacing)
        if self.final_piece:
            from mvltl.rewards import labeler_from_spec

            piece = extend_into_goal(self.plan, piece, labeler_from_spec(self.spec_json),
                                     json.loads(self.spec_json).get("obstacle_label"))
        return piece


def jobs_for_plan(plan, spec, robot: str, reward: str, config: TrainConfig, out_dir: str,
                  seed: int = 0, laps: int = 1, segments: list[int] | None = None) -> list[SegmentJob]:
    """The jobs that train a policy for ``plan``, in chain order: one per segment piece
    (per-segment rewards; all segments or the listed ``segments``; a segment longer than
    ``config.split_length`` is cut into pieces), or one for the whole lasso (whole-task rewards)."""
    import os

    if not plan.found:
        raise ValueError("the plan has no path (found is False): nothing to train")
    if reward not in REWARDS:
        raise ValueError(f"unknown reward {reward!r} (expected one of {', '.join(REWARDS)})")
    spec_json = spec if isinstance(spec, str) else spec.to_json()
    common = dict(spec_json=spec_json, plan_json=plan.to_json(None), robot=robot, reward=reward,
                  config=config.to_dict(), laps=laps)
    if reward in WHOLE_TASK_REWARDS:
        return [SegmentJob(index=-1, out_dir=os.path.join(out_dir, "lasso"), seed=seed,
                           start_noise=FIRST_SEGMENT_NOISE, **common)]
    if not plan.segments:
        raise ValueError("the plan has no segments (the start already satisfies the task): nothing to train")
    wanted = list(range(len(plan.segments))) if segments is None else list(segments)
    for i in wanted:
        if not 0 <= i < len(plan.segments):
            raise ValueError(f"segment {i} does not exist (the plan has {len(plan.segments)})")
    units = chain_units(plan, config.split_length)
    noise = start_noises(plan, units)
    headings = arrival_headings(plan, units, config.heading_noise)
    jobs = []
    for (i, k, n), sigma, heading in zip(units, noise, headings):
        if i not in wanted:
            continue
        name = f"segment_{i:02d}" + (f"_{k}" if n > 1 else "")
        jobs.append(SegmentJob(index=i, piece=k, pieces=n, out_dir=os.path.join(out_dir, name),
                               seed=seed + 1000 * i + k, start_noise=sigma, start_heading=heading, **common))
    return jobs


def pieces_for(segment, split_length: float) -> int:
    """How many pieces ``segment`` is cut into: ceil(length / split_length), at most one per
    waypoint step; 1 when ``split_length`` is 0 (the paper's decomposition as is)."""
    if split_length <= 0 or segment.length <= split_length:
        return 1
    return max(1, min(len(segment.waypoints) - 1, int(math.ceil(segment.length / split_length))))


def split_segment(segment, pieces: int) -> list:
    """``segment`` cut at waypoints into ``pieces`` parts of about equal path length. Every part
    but the last is a plain reach-avoid task inside automaton state ``q`` (``q_next = q``, no goal
    label, violation 0); the last keeps the segment's transition, goal and violation."""
    from mvltl.planning import Segment

    if pieces <= 1:
        return [segment]
    w, c = np.asarray(segment.waypoints), np.asarray(segment.cost_to_go)
    travelled = c[0] - c
    cuts = [0]
    for k in range(1, pieces):
        j = int(np.argmin(np.abs(travelled - segment.length * k / pieces)))
        j = min(max(j, cuts[-1] + 1), len(w) - 1 - (pieces - k))
        cuts.append(j)
    cuts.append(len(w) - 1)
    parts = []
    for k in range(pieces):
        lo, hi = cuts[k], cuts[k + 1]
        last = k == pieces - 1
        parts.append(Segment(index=segment.index, part=segment.part, q=segment.q,
                             q_next=segment.q_next if last else segment.q,
                             goal=segment.goal if last else "", goal_label=segment.goal_label if last else (),
                             waypoints=w[lo:hi + 1], cost_to_go=c[lo:hi + 1] - c[hi],
                             violation=segment.violation if last else 0))
    return parts


def chain_units(plan, split_length: float) -> list[tuple[int, int, int]]:
    """(segment index, piece, pieces) of every policy of the chain, in execution order."""
    return [(s.index, k, n) for s in plan.segments for n in [pieces_for(s, split_length)] for k in range(n)]


def _default_goal_radius(segment) -> float:
    from mvltl.rewards import TubeReward

    return float(TubeReward(segment).goal_radius)


def start_noises(plan, units: list[tuple[int, int, int]]) -> list[float]:
    """Start spread (std, m) of each chain unit: half the goal radius of every unit that can hand
    over to it (the previous one; for the first suffix unit also the last one, for laps)."""
    radii = [_default_goal_radius(split_segment(plan.segments[i], n)[k]) for i, k, n in units]
    first_suffix = next((u for u, (i, k, _n) in enumerate(units) if plan.segments[i].part == "suffix"), None)
    out = []
    for u in range(len(units)):
        before = [u - 1] if u > 0 else []
        if u == first_suffix:
            before.append(len(units) - 1)
        out.append(max([FIRST_SEGMENT_NOISE] + [0.5 * radii[b] for b in before]))
    return out


def _last_direction(plan, unit) -> np.ndarray | None:
    i, k, n = unit
    w = np.asarray(split_segment(plan.segments[i], n)[k].waypoints, float)
    d = np.diff(w[:, :2], axis=0)
    ok = np.linalg.norm(d, axis=1) > 1e-6
    return d[ok][-1] if ok.any() else None


def arrival_headings(plan, units: list[tuple[int, int, int]], spread: float = math.pi) -> list[float | None]:
    """The heading the chained robot has when each unit takes over: the direction of the last
    non-degenerate path step before the unit's start (None: unknown, start in every direction).
    The first suffix unit is reached from the prefix and, on later laps, from the suffix's end:
    when those two directions differ by more than ``spread`` it gets None."""
    steps = [_last_direction(plan, u) for u in units]

    def before(u: int) -> np.ndarray | None:
        for d in reversed(steps[:u]):
            if d is not None:
                return d
        return None

    first_suffix = next((u for u, (i, _k, _n) in enumerate(units) if plan.segments[i].part == "suffix"), None)
    out: list[float | None] = []
    for u in range(len(units)):
        d = before(u)
        heading = None if d is None else float(math.atan2(d[1], d[0]))
        if u == first_suffix and heading is not None:
            lap = before(len(units))
            lap_heading = float(math.atan2(lap[1], lap[0]))
            gap = abs(math.atan2(math.sin(lap_heading - heading), math.cos(lap_heading - heading)))
            if gap > spread:
                heading = None
            else:   # between the two arrivals
                heading = heading + math.atan2(math.sin(lap_heading - heading), math.cos(lap_heading - heading)) / 2
        out.append(heading)
    return out


def thin_waypoints(segment, min_spacing: float):
    """``segment`` without the waypoints closer than ``min_spacing`` to the previous kept one
    (the first and last are kept; cost_to_go is the plan's at the kept ones). The planner's paths
    bunch up where edges were rewired near a goal (20 waypoints in the last 0.3 m): every one is
    a tube ball, the Theorem-1 r++ grows with their number N, and with the reward scaled to
    r++ each r+ becomes too small to steer by (a piece with N = 21 was never learned)."""
    from mvltl.planning import Segment

    w, c = np.asarray(segment.waypoints, float), np.asarray(segment.cost_to_go, float)
    if min_spacing <= 0 or len(w) <= 2:
        return segment
    keep = [0]
    for j in range(1, len(w) - 1):
        if np.linalg.norm(w[j] - w[keep[-1]]) >= min_spacing and np.linalg.norm(w[-1] - w[j]) >= min_spacing / 2:
            keep.append(j)
    keep.append(len(w) - 1)
    if len(keep) == len(w):
        return segment
    return Segment(index=segment.index, part=segment.part, q=segment.q, q_next=segment.q_next, goal=segment.goal,
                   goal_label=segment.goal_label, waypoints=w[keep], cost_to_go=c[keep], violation=segment.violation)


def extend_into_goal(plan, segment, labeler, obstacle_label: str | None = None):
    """``segment`` with one more waypoint, a little further along its last step, where the goal
    label holds (``segment_goal_test``). The planner's goal node is the first point whose label
    takes the transition, often on the region's boundary; a goal ball around it is half outside
    the region, where the tube reward pays nothing more and the goal does not count, so nothing
    leads the policy inside. Tried at 0.5, 0.75, 1 and 0.25 ball radii (no point inside an
    obstacle); unchanged when none qualifies or the segment has no direction (a hop in place)."""
    from mvltl.planning import Segment
    from mvltl.rewards import TubeReward

    w, c = np.asarray(segment.waypoints, float), np.asarray(segment.cost_to_go, float)
    d = np.diff(w, axis=0)
    ok = np.linalg.norm(d, axis=1) > 1e-6
    if not ok.any():
        return segment
    u = d[ok][-1] / np.linalg.norm(d[ok][-1])
    radius = TubeReward(segment).radius
    test = segment_goal_test(plan, segment, labeler)
    for t in (0.5, 0.75, 1.0, 0.25):
        x = w[-1] + t * radius * u
        if test(x) and (obstacle_label is None or obstacle_label not in labeler(x)):
            return Segment(index=segment.index, part=segment.part, q=segment.q, q_next=segment.q_next,
                           goal=segment.goal, goal_label=segment.goal_label, waypoints=np.vstack([w, x]),
                           cost_to_go=np.append(c + t * radius, 0.0), violation=segment.violation)
    return segment


def segment_goal_test(plan, segment, labeler: Callable[[Any], Any]) -> Callable[[np.ndarray], bool]:
    """x -> whether the label at x lets the automaton take ``segment.q -> segment.q_next`` at no
    more than the cost of the planned label (``segment.goal_label``)."""
    automaton = plan.automaton
    q, q2 = int(segment.q), int(segment.q_next)
    allowed = float(automaton.violation(sorted(segment.goal_label), q, q2))
    cache: dict[frozenset, bool] = {}

    def test(x: np.ndarray) -> bool:
        label = frozenset(labeler(x))
        ok = cache.get(label)
        if ok is None:
            ok = cache[label] = float(automaton.violation(sorted(label), q, q2)) <= allowed
        return ok
    return test


def segment_reward(job: SegmentJob, env_max_steps: int):
    """The job's reward, its Theorem-1 horizon set to the env's step limit ``env_max_steps``."""
    from mvltl import rewards

    segment = job.segment
    gamma = job.train_config.gamma
    if job.reward in PER_SEGMENT_REWARDS:
        labeler = rewards.labeler_from_spec(job.spec_json)
        test = segment_goal_test(job.plan, segment, labeler) if job.final_piece else None
        k = job.train_config.collision_penalty
        if job.reward == "tube":
            r = rewards.TubeReward(segment, gamma=gamma, max_steps=env_max_steps, goal_test=test)
        else:
            r = rewards.NedReward(segment, gamma=gamma, goal_test=test)
        r.r_minus = -k * r.r_plus_plus
        return r
    if job.reward == "g-rrt":
        return rewards.GrrtReward(job.plan, gamma=gamma, laps=job.laps, max_steps=env_max_steps)
    return rewards.TlReward(job.plan, rewards.labeler_from_spec(job.spec_json))


def _env(job: SegmentJob, render_mode: str | None = None):
    from mvltl import envs

    cfg = job.train_config
    segment = job.segment
    noise = cfg.pos_noise if cfg.pos_noise is not None else job.start_noise
    lookahead = 0 if job.reward == "tl" else cfg.lookahead    # TL's reward knows no path
    max_steps = job_step_limit(job)
    heading_kw = {} if job.start_heading is None else dict(heading=job.start_heading,
                                                            heading_noise=cfg.heading_noise)
    handover_kw = dict(start_states=job.start_states, start_states_share=cfg.handover_share) if job.start_states else {}
    return envs.make(job.robot, job.spec_json, segment, reward=segment_reward(job, max_steps),
                     pos_noise=noise, vel_scale=cfg.vel_scale, time_slack=cfg.time_slack, max_steps=max_steps,
                     lookahead=lookahead, render_mode=render_mode, **heading_kw, **handover_kw)


def job_step_limit(job: SegmentJob) -> int:
    """The step limit of ``job``'s segment (training, evaluation and the chain use the same)."""
    from mvltl import envs

    return envs.env_class(job.robot).step_limit_for(job.segment.length, job.train_config.time_slack)


def make_training_env(job: SegmentJob):
    """The env SAC trains in: rewards scaled by ``reward_scale / r_plus_plus`` (when both exist)."""
    import gymnasium as gym

    env = _env(job)
    scale = job.train_config.reward_scale
    r_pp = getattr(env.reward, "r_plus_plus", None)
    if scale > 0 and r_pp is not None and math.isfinite(r_pp) and r_pp > 0:
        factor = scale / float(r_pp)
        env = gym.wrappers.TransformReward(env, lambda r: r * factor)
    return env


def make_eval_env(job: SegmentJob, render_mode: str | None = None):
    """The same env without reward scaling (evaluations read ``reached`` / ``collided``)."""
    return _env(job, render_mode=render_mode)
