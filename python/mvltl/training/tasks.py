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
(``mvltl.pieces``: the plan's segment geometry), each trained as its own reach-avoid task and
chained in order: SAC's time to success grows fast with the length of the path to follow
(docs/training.md). Only the last piece carries the automaton transition. Training starts are
spread around the piece's first waypoint with a standard deviation of half the goal radius of the
piece that hands over (``pieces.start_noises``): the chained policy hands over anywhere in that ball.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cached_property
from mvltl.pieces import (FIRST_SEGMENT_NOISE, arrival_headings, chain_pieces, extend_into_goal, resample_segment,
                          segment_goal_test, split_segment, start_noises)

from .config import TrainConfig

__all__ = [
    "REWARDS",
    "PER_SEGMENT_REWARDS",
    "SegmentJob",
    "jobs_for_plan",
    "make_eval_env",
    "make_training_env",
    "segment_reward",
    "job_step_limit",
    "theorem1_steps",
]

PER_SEGMENT_REWARDS = ("tube", "ned")
WHOLE_TASK_REWARDS = ("g-rrt", "tl")
REWARDS = PER_SEGMENT_REWARDS + WHOLE_TASK_REWARDS
ROBOTS = ("car", "drone")
ROBOT_DIMENSION = {"car": 2, "drone": 3}
#: Piece k of segment i trains with seed ``seed + PIECE_SEED_STRIDE * i + k`` (distinct per piece).
PIECE_SEED_STRIDE = 1000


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

        # (its messages name where it came from, not "<string>")
        return _core.parse_spec(self.spec_json, "the spec recorded in train.json")

    @property
    def tube_spacing(self) -> float:
        """The spacing of the tube's waypoints (m): the config's ``tube_spacing``, else the
        planner's step of the spec (0: the plan's own waypoints)."""
        return tube_spacing(self.train_config, self.spec_json)

    @cached_property
    def segment(self):
        """The path this job trains on (built once: splitting, resampling and the goal extension
        read the plan, the spec and its labels)."""
        from mvltl.envs import lasso_segment

        if self.index < 0:
            return lasso_segment(self.plan, laps=self.laps)
        piece = split_segment(self.plan.segments[self.index], self.pieces)[self.piece]
        if self.reward not in PER_SEGMENT_REWARDS:
            return piece
        piece = resample_segment(piece, self.tube_spacing)
        if self.final_piece:
            from mvltl.rewards import labeler_from_spec

            piece = extend_into_goal(self.plan, piece, labeler_from_spec(self.spec),
                                     json.loads(self.spec_json).get("obstacle_label"))
        return piece


def tube_spacing(config: TrainConfig, spec_json: str) -> float:
    """``config.tube_spacing``, or the spec's ``planner.step`` when that is None (module doc)."""
    if config.tube_spacing is not None:
        return float(config.tube_spacing)
    return float((json.loads(spec_json).get("planner") or {}).get("step") or DEFAULT_TUBE_SPACING)


#: The tube spacing (m) of a spec with no planner step (the planner's own default step).
DEFAULT_TUBE_SPACING = 0.5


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
    from mvltl.envs.dynamics import dynamics_for

    dimension = int(json.loads(spec_json).get("dimension", 2))
    if robot in ROBOT_DIMENSION and ROBOT_DIMENSION[robot] != dimension:
        raise ValueError(f"the {robot} needs a {ROBOT_DIMENSION[robot]}D spec, and this one is {dimension}D "
                         f"(--robot {'car' if dimension == 2 else 'drone'})")
    dynamics_for(robot, config.dynamics)          # a bad dynamics block fails here, not in every job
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
    pieces = chain_pieces(plan, config.split_length)
    hops = sorted(set(wanted) - {i for i, _k, _n in pieces})
    if segments is not None and hops:
        raise ValueError(f"segment {hops[0]} is a hop (no motion: pieces.is_hop): it has no policy of its own, "
                         f"segment {hops[0] - 1}'s policy takes its transition")
    noise = start_noises(plan, pieces, tube_spacing(config, spec_json) if reward in PER_SEGMENT_REWARDS else 0.0)
    headings = arrival_headings(plan, pieces, config.heading_noise)
    jobs = []
    for (i, k, n), sigma, heading in zip(pieces, noise, headings):
        if i not in wanted:
            continue
        name = f"segment_{i:02d}" + (f"_{k}" if n > 1 else "")
        jobs.append(SegmentJob(index=i, piece=k, pieces=n, out_dir=os.path.join(out_dir, name),
                               seed=seed + PIECE_SEED_STRIDE * i + k, start_noise=sigma, start_heading=heading, **common))
    return jobs


def theorem1_steps(job: SegmentJob, env_max_steps: int) -> int:
    """Theorem 1's n-bar for ``job`` (sets the tube's and G-RRT*'s r++): the nominal steps of its
    path, ``L / (v_max dt)`` (``n_bar = "nominal"``, the paper's choice), or the env's step
    limit ``env_max_steps`` (``"step-limit"``)."""
    from mvltl import envs

    if job.train_config.n_bar == "nominal":
        return envs.env_class(job.robot).nominal_steps_for(job.segment.length)
    return int(env_max_steps)


def segment_reward(job: SegmentJob, env_max_steps: int):
    """The job's reward: tube / G-RRT* with n-bar = ``theorem1_steps``; NED toward the segment's
    goal region on the piece that ends the segment (``rewards.goal_regions`` of its goal label;
    the last waypoint when the label names no region) and toward the piece's last waypoint on
    the others (only when ``split_length`` cuts the segment); TL over the automaton, its
    warm-up / lookahead target the next progress region (``TlReward(regions=...)``)."""
    from mvltl import rewards

    segment = job.segment
    gamma = job.train_config.discount(job.robot)
    k = job.train_config.collision_penalty
    if job.reward in PER_SEGMENT_REWARDS:
        labeler = rewards.labeler_from_spec(job.spec)
        test = segment_goal_test(job.plan, segment, labeler) if job.final_piece else None
        # The same goal for both: the segment's goal region on its last piece (rewards.Goal).
        region = (rewards.goal_regions(job.spec_json, segment.goal_label) if job.final_piece else []) or None
        if job.reward == "tube":
            r = rewards.TubeReward(segment, gamma=gamma, n_bar=theorem1_steps(job, env_max_steps), goal_test=test,
                                   goal_region=region)
        else:
            r = rewards.NedReward(segment, gamma=gamma, goal_test=test, goal_region=region)
        r.r_minus *= k          # the rewards' own r- (tube: -N r+; NED: -its r++), scaled
        return r
    if job.reward == "g-rrt":
        r = rewards.GrrtReward(job.plan, gamma=gamma, laps=job.laps, n_bar=theorem1_steps(job, env_max_steps),
                               spacing=job.tube_spacing)
        r.r_minus *= k
        return r
    return rewards.TlReward(job.plan, rewards.labeler_from_spec(job.spec),
                            regions=rewards.region_shapes_from_spec(job.spec_json),
                            path_states=getattr(segment, "qs", None))


def _env(job: SegmentJob, render_mode: str | None = None, training: bool = False, prior: bool = False):
    """The job's env: training (``start_along`` of the config) or evaluation (starts at the
    piece's start); ``prior``: residual on whatever the config says (run with a zero actor, the
    env's prior drives alone)."""
    from mvltl import envs

    cfg = job.train_config
    segment = job.segment
    noise = cfg.pos_noise if cfg.pos_noise is not None else job.start_noise
    lookahead = cfg.lookahead    # every reward has targets (TL: its next progress region)
    max_steps = job_step_limit(job)
    # a piece the chain hands over to starts as the chain hands over: moving along its arrival
    heading_kw = {} if job.start_heading is None else dict(heading=job.start_heading, heading_noise=cfg.heading_noise,
                                                            arriving=cfg.arriving_starts)
    handover_kw = dict(start_states=job.start_states, start_states_share=cfg.handover_share) if job.start_states else {}
    return envs.make(job.robot, job.spec_json, segment, reward=segment_reward(job, max_steps),
                     pos_noise=noise, vel_scale=cfg.vel_scale, time_slack=cfg.time_slack, max_steps=max_steps,
                     lookahead=lookahead, render_mode=render_mode, start_along=cfg.start_along if training else 0.0,
                     dynamics=cfg.dynamics, residual=cfg.residual or prior, residual_scale=cfg.residual_scale,
                     rays=cfg.rays, ray_range=cfg.ray_range, **heading_kw, **handover_kw)


def job_step_limit(job: SegmentJob) -> int:
    """The step limit of ``job``'s segment (training, evaluation and the chain use the same)."""
    from mvltl import envs

    return envs.env_class(job.robot).step_limit_for(job.segment.length, job.train_config.time_slack)


def make_training_env(job: SegmentJob):
    """The env SAC trains in: rewards scaled by ``reward_scale / r_plus_plus`` (when both exist)."""
    import gymnasium as gym

    env = _env(job, training=True)
    scale = job.train_config.reward_scale
    r_pp = getattr(env.reward, "r_plus_plus", None)
    if scale > 0 and r_pp is not None and math.isfinite(r_pp) and r_pp > 0:
        factor = scale / float(r_pp)
        env = gym.wrappers.TransformReward(env, lambda r: r * factor)
    return env


def make_eval_env(job: SegmentJob, render_mode: str | None = None, prior: bool = False):
    """The evaluation env: starts at the piece's start, no reward scaling (evaluations read
    ``reached`` / ``collided``). ``prior``: the residual env whatever the config, for running
    the prior alone (``training.run.ZeroActor``)."""
    return _env(job, render_mode=render_mode, prior=prior)
