"""The chained policy (paper eq. 9): run the segments' policies in order, watched by the monitor.

``ChainedPolicy.load(train_dir)`` reads what ``mvltl train`` wrote (``train.json`` and each
segment's ``model.zip``). ``run(seed)`` executes one episode in one PyBullet env: the prefix
segments' policies in order, then ``laps`` rounds of the suffix segments' policies. It switches
to the next segment when the current one's goal is reached (the goal ball, with the label that
lets the automaton take the segment's transition) or after the segment's step limit (reported
as a timeout). A collision ends the episode. A whole-task policy (rewards ``g-rrt`` / ``tl``) is
a chain of one.

Every visited position goes to a ``TraceMonitor``; the episode succeeds when nothing collided
and the monitored violation is at most the plan's minimum for those laps
(``plan.violation.prefix + laps * plan.violation.suffix``).
"""
from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .monitor import EVAL_EPISODE_SEED, TraceMonitor, plan_violation_for_laps
from .pieces import hops_after, is_hop
from .training.manifest import MANIFEST, model_path, read_manifest
from .training.tasks import SegmentJob, job_step_limit, make_eval_env, segment_reward

__all__ = ["EVAL_EPISODE_SEED", "ChainedPolicy", "Episode", "drive", "evaluate_chain", "model_path", "summary_line"]


@dataclass
class Episode:
    """One execution of a chained policy. ``positions``: every control step's position (the start
    first); ``segments``: per policy run, its segment index and piece, first and last step and
    outcome ("reached", "timeout" or "collision"); ``goals_visited``: the goals of the segments
    whose last piece reached its goal."""

    seed: int
    laps: int
    positions: list = field(repr=False)
    labels: list = field(repr=False)
    segments: list
    violation: float
    plan_minimum: int
    collided: bool
    goals_visited: list
    laps_completed: int
    timeouts: int
    steps: int
    wall_s: float
    #: per switch to a policy after the first: (job key, the robot's state there, the outcome of
    #: that policy's run); not in to_dict (training.handovers records them).
    handovers: list = field(default_factory=list, repr=False)

    @property
    def success(self) -> bool:
        return (not self.collided) and self.violation <= self.plan_minimum

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("handovers")
        d["success"] = self.success
        d["violation"] = None if not np.isfinite(self.violation) else float(self.violation)
        return d

    def save(self, path: str | Path) -> Path:
        from .atomic import atomic_write_text

        return atomic_write_text(path, json.dumps(self.to_dict(), indent=1) + "\n")


def _fast(model):
    """The model's deterministic policy as NumPy matmuls (``training.batched.NumpyActor``, the
    same actions as ``model.predict(obs, deterministic=True)``, ~50x cheaper at batch 1), or the
    model itself when its actor has another form (gSDE)."""
    from .training.batched import NumpyActor

    try:
        return NumpyActor.from_sb3(model)
    except (AttributeError, ValueError):
        return model


def drive(env, actor, obs, on_step: Callable[[dict], None]) -> tuple[str, object]:
    """Step ``actor``'s deterministic actions in ``env`` from ``obs`` until the robot collides,
    reaches the goal of the env's current segment or the segment's steps run out; ``on_step``
    sees every step's info. Returns the outcome ("collision", "reached" or "timeout") and the
    last observation."""
    while True:
        action, _ = actor.predict(obs, deterministic=True)
        obs, _r, terminated, truncated, info = env.step(action)
        on_step(info)
        if info["collided"]:
            return "collision", obs
        if info["reached"]:
            return "reached", obs
        if terminated or truncated:
            return "timeout", obs


class ChainedPolicy:
    """Policies of one trained plan, composed as in eq. 9.

    ``jobs`` are the ``SegmentJob`` of every segment (or the one lasso job), ``models`` their SB3
    policies (same order). ``laps``: suffix rounds per episode.
    """

    def __init__(self, jobs: list[SegmentJob], models: list, laps: int = 1, prior: bool = False):
        if not jobs or len(jobs) != len(models):
            raise ValueError("ChainedPolicy needs one model per job")
        if int(laps) < 0:
            raise ValueError(f"laps must be >= 0, got {laps}")
        self.jobs = jobs
        self.models = models
        self.laps = int(laps)
        #: the chain of priors: every piece driven by the env's path-following prior alone
        #: (``load(..., prior=True)``: no learned policy), to measure what learning adds
        self.prior = bool(prior)
        self.plan = jobs[0].plan
        self.whole_task = jobs[0].index < 0
        self.by_key = {j.key: (j, _fast(m)) for j, m in zip(jobs, models)}
        if not self.whole_task:
            moves = {s.index for s in self.plan.segments if not is_hop(self.plan, s)}   # hops have no policy
            missing = sorted(moves - {j.index for j in jobs})
            if missing:
                raise ValueError(f"no trained policy for segment(s) {missing}")

    @classmethod
    def load(cls, train_dir: str | Path, laps: int | None = None, prior: bool = False,
             dynamics=None) -> "ChainedPolicy":
        """The policies ``mvltl train`` wrote to ``train_dir`` (``train.json`` names them).
        ``prior``: the chain of the env's path-following priors on the same pieces instead (no
        model is read). ``dynamics``: run under other dynamics than the training's
        (``envs.dynamics``: "nominal", "perturbed" or a mapping)."""
        train_dir = Path(train_dir)
        manifest_file = train_dir / MANIFEST
        if not manifest_file.exists():
            raise FileNotFoundError(f"{manifest_file}: not found (is {train_dir} a folder written by mvltl train?)")
        try:
            manifest = read_manifest(train_dir)
            jobs = [SegmentJob(**entry["job"]) for entry in manifest["jobs"]]
            trained_laps = int(manifest.get("laps", 1))
        except (json.JSONDecodeError, KeyError, TypeError, ValueError) as e:
            raise ValueError(f"{manifest_file}: malformed ({type(e).__name__}: {e}); rerun mvltl train") from None
        if not jobs:
            raise ValueError(f"{manifest_file}: malformed (no jobs); rerun mvltl train")
        if dynamics is not None:
            from .envs.dynamics import dynamics_for

            dynamics_for(jobs[0].robot, dynamics)        # a bad value fails here, with its key
            jobs = [SegmentJob(**dict(_job_fields(j), config=dict(j.config, dynamics=dynamics))) for j in jobs]
        if not manifest.get("plan_check_skipped"):   # trained with --force: the user's choice
            from .planning import check_plan_matches

            check_plan_matches(jobs[0].plan, jobs[0].spec, plan_name=f"{manifest_file} (its plan)")
        if prior:
            from .envs import env_class
            from .training.run import ZeroActor

            zero = ZeroActor(env_class(jobs[0].robot).action_dim)
            return cls(jobs, [zero] * len(jobs), laps=trained_laps if laps is None else laps, prior=True)
        return cls.from_files(jobs, [model_path(train_dir, job) for job in jobs],
                              laps=trained_laps if laps is None else laps)

    @classmethod
    def from_files(cls, jobs: list[SegmentJob], model_files: list[Path], laps: int = 1) -> "ChainedPolicy":
        """The chain of ``jobs`` with each piece's SB3 model read from ``model_files`` (same
        order; the experiments pass snapshots of jobs they have read once)."""
        from stable_baselines3 import SAC

        models = []
        for job, model_file in zip(jobs, model_files):
            model_file = Path(model_file)
            if not model_file.exists():
                raise FileNotFoundError(f"{model_file}: the model of {job.name} is missing "
                                        f"(did its training fail? see {model_file.parent / 'result.json'})")
            try:
                models.append(SAC.load(str(model_file), device="cpu"))
            except Exception as e:  # noqa: BLE001 - a corrupt zip, a model of another SB3
                raise ValueError(f"{model_file}: cannot load the model of {job.name} ({type(e).__name__}: {e})") from None
        return cls(jobs, models, laps=laps)

    def _suffix_keys(self) -> list[tuple[int, int]]:
        part = {s.index: s.part for s in self.plan.segments}
        return [k for k in sorted(self.by_key) if k[0] >= 0 and part[k[0]] == "suffix"]

    def order(self) -> list[tuple[int, int]]:
        """Job keys (segment index, piece) in execution order: prefix, then ``laps`` rounds of the suffix."""
        if self.whole_task:
            return [self.jobs[0].key]
        suffix = self._suffix_keys()
        prefix = [k for k in sorted(self.by_key) if k not in suffix]
        return prefix + suffix * self.laps

    @property
    def executed_laps(self) -> int:
        """Suffix laps an episode makes: ``laps``, or what a whole-task policy was trained for;
        0 when the plan's suffix is trivial (no suffix segments)."""
        if not any(s.part == "suffix" for s in self.plan.segments):
            return 0
        return self.jobs[0].laps if self.whole_task else self.laps

    def visits_needed(self) -> int:
        return 1 + self.executed_laps

    def plan_minimum(self) -> int:
        return plan_violation_for_laps(self.plan, self.executed_laps)

    def run(self, seed: int = 0, render: bool = False, frame_every: int = 5) -> tuple[Episode, list]:
        """One episode from the spec's start (random initial heading and velocities from ``seed``).
        Returns the episode and, with ``render``, RGB frames (every ``frame_every`` steps)."""
        from .rewards import labeler_from_spec

        t0 = time.monotonic()
        order = self.order()
        if not order:
            raise ValueError("nothing to run: the plan has no prefix segments and laps is 0")
        first_job = self.by_key[order[0]][0]
        env = make_eval_env(first_job, render_mode="rgb_array" if render else None, prior=self.prior)
        frames: list = []
        try:
            start = np.asarray(json.loads(first_job.spec_json)["start"], float)
            obs, info = env.reset(seed=seed, options={"x0": start})
            monitor = TraceMonitor(self.plan.automaton, labeler_from_spec(first_job.spec), self.visits_needed())
            positions = [info["x"].tolist()]
            monitor.observe(info["x"])

            def observe(info: dict) -> None:
                positions.append(info["x"].tolist())
                monitor.observe(info["x"])
                if render and (len(positions) - 1) % frame_every == 0:
                    frames.append(env.render())

            segments, goals, timeouts, collided, steps, handovers = [], [], 0, False, 0, []
            suffix = [] if self.whole_task else self._suffix_keys()
            laps_done, lap_clean = 0, True     # a lap counts when every suffix policy reached its goal
            for k, key in enumerate(order):
                job, model = self.by_key[key]
                if k > 0:
                    handovers.append([key, env.handover_state(), None])
                    limit = job_step_limit(job)
                    obs = env.set_segment(job.segment, segment_reward(job, limit), max_steps=limit)
                first = steps
                outcome, obs = drive(env, model, obs, observe)
                steps = len(positions) - 1
                collided = outcome == "collision"
                timeouts += outcome == "timeout"
                if k > 0:
                    handovers[-1][2] = outcome
                if outcome == "reached" and job.index >= 0 and job.final_piece:
                    # (and the hops after it, whose transitions its goal test also took)
                    # (a transition that needs no region, e.g. one taken on any label, names no goal)
                    goals += [s.goal for s in [self.plan.segments[job.index]] + hops_after(self.plan, job.index)
                              if s.goal]
                segments.append(dict(index=job.index, piece=job.piece, first_step=first, last_step=steps,
                                     outcome=outcome))
                if key in suffix:
                    lap_clean &= outcome == "reached"
                    if key == suffix[-1]:
                        laps_done += lap_clean
                        lap_clean = True
                if collided:
                    break
            episode = Episode(seed=seed, laps=self.executed_laps, positions=positions,
                              labels=[sorted(l) for l in monitor.labels], segments=segments,
                              violation=monitor.violation, plan_minimum=self.plan_minimum(), collided=collided,
                              goals_visited=goals, laps_completed=laps_done, timeouts=timeouts, steps=steps,
                              wall_s=round(time.monotonic() - t0, 3), handovers=[tuple(h) for h in handovers])
        finally:
            env.close()
        return episode, frames


def _job_fields(job: SegmentJob) -> dict:
    """A job's plain fields (what ``SegmentJob(**...)`` takes back)."""
    from dataclasses import fields

    return {f.name: getattr(job, f.name) for f in fields(job)}


def evaluate_chain(policy: ChainedPolicy, episodes: int, seed: int = 0, progress: bool = True) -> dict:
    """``episodes`` runs from seeds ``seed .. seed + episodes - 1``: success rate, mean violation
    (over the runs long enough to have one; ``unfinished`` counts the others, e.g. an early
    collision), collisions, timeouts, wall time; ``runs`` lists each run's verdict (no positions)."""
    from tqdm import tqdm

    t0 = time.monotonic()
    runs = []
    for k in tqdm(range(episodes), desc="eval", unit="episode", disable=not progress):
        ep, _ = policy.run(seed=seed + k)
        runs.append(ep)
    finite = [e.violation for e in runs if np.isfinite(e.violation)]
    return dict(
        episodes=episodes,
        policies="prior" if policy.prior else "learned",
        successes=sum(e.success for e in runs),
        success_rate=sum(e.success for e in runs) / max(1, episodes),
        mean_violation=float(np.mean(finite)) if finite else None,
        unfinished=len(runs) - len(finite),
        plan_minimum=policy.plan_minimum(),
        collisions=sum(e.collided for e in runs),
        timeouts=sum(e.timeouts for e in runs),
        wall_s=round(time.monotonic() - t0, 3),
        runs=[dict(seed=e.seed, success=e.success, violation=e.to_dict()["violation"], collided=e.collided,
                   timeouts=e.timeouts, laps_completed=e.laps_completed, steps=e.steps) for e in runs],
    )


def summary_line(result: dict, wall_s: float | None = None) -> str:
    """The one line scripts parse (a stable format):
    ``summary: success N/M episodes; mean violation V (plan minimum P); collisions C; wall T s``."""
    v = result["mean_violation"]
    v_text = "inf" if v is None else f"{v:.2f}"
    wall = result["wall_s"] if wall_s is None else wall_s
    return (f"summary: success {result['successes']}/{result['episodes']} episodes; mean violation {v_text} "
            f"(plan minimum {result['plan_minimum']}); collisions {result['collisions']}; wall {wall:.1f} s")
