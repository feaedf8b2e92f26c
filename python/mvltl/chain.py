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
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .monitor import TraceMonitor, plan_violation_for_laps
from .training.tasks import SegmentJob, make_eval_env, segment_reward

__all__ = ["ChainedPolicy", "Episode", "evaluate_chain", "summary_line"]

MANIFEST = "train.json"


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

    @property
    def success(self) -> bool:
        return (not self.collided) and self.violation <= self.plan_minimum

    def to_dict(self) -> dict:
        d = asdict(self)
        d["success"] = self.success
        d["violation"] = None if not np.isfinite(self.violation) else float(self.violation)
        return d

    def save(self, path: str | Path) -> Path:
        from .training.checkpoint import atomic_write_text

        return atomic_write_text(path, json.dumps(self.to_dict(), indent=1) + "\n")


class ChainedPolicy:
    """Policies of one trained plan, composed as in eq. 9.

    ``jobs`` are the ``SegmentJob`` of every segment (or the one lasso job), ``models`` their SB3
    policies (same order). ``laps``: suffix rounds per episode.
    """

    def __init__(self, jobs: list[SegmentJob], models: list, laps: int = 1):
        if not jobs or len(jobs) != len(models):
            raise ValueError("ChainedPolicy needs one model per job")
        if int(laps) < 0:
            raise ValueError(f"laps must be >= 0, got {laps}")
        self.jobs = jobs
        self.models = models
        self.laps = int(laps)
        self.plan = jobs[0].plan
        self.whole_task = jobs[0].index < 0
        self.by_key = {j.key: (j, m) for j, m in zip(jobs, models)}
        if not self.whole_task:
            missing = sorted({s.index for s in self.plan.segments} - {j.index for j in jobs})
            if missing:
                raise ValueError(f"no trained policy for segment(s) {missing}")

    @classmethod
    def load(cls, train_dir: str | Path, laps: int | None = None) -> "ChainedPolicy":
        """The policies ``mvltl train`` wrote to ``train_dir`` (``train.json`` names them)."""
        from stable_baselines3 import SAC

        train_dir = Path(train_dir)
        manifest_file = train_dir / MANIFEST
        if not manifest_file.exists():
            raise FileNotFoundError(f"{manifest_file}: not found (is {train_dir} a folder written by mvltl train?)")
        manifest = json.loads(manifest_file.read_text())
        jobs, models = [], []
        for entry in manifest["jobs"]:
            job = SegmentJob(**entry["job"])
            model_file = Path(job.out_dir) / "model.zip"
            if not model_file.is_absolute() and not model_file.exists():
                model_file = train_dir / Path(job.out_dir).name / "model.zip"
            if not model_file.exists():
                raise FileNotFoundError(f"{model_file}: the model of {job.name} is missing "
                                        f"(did its training fail? see {train_dir / Path(job.out_dir).name / 'result.json'})")
            jobs.append(job)
            models.append(SAC.load(str(model_file), device="cpu"))
        return cls(jobs, models, laps=manifest.get("laps", 1) if laps is None else laps)

    def order(self) -> list[tuple[int, int]]:
        """Job keys (segment index, piece) in execution order: prefix, then ``laps`` rounds of the suffix."""
        if self.whole_task:
            return [self.jobs[0].key]
        part = {s.index: s.part for s in self.plan.segments}
        keys = sorted(self.by_key)
        prefix = [k for k in keys if part[k[0]] == "prefix"]
        suffix = [k for k in keys if part[k[0]] == "suffix"]
        return prefix + suffix * self.laps

    def visits_needed(self) -> int:
        has_suffix = any(s.part == "suffix" for s in self.plan.segments)
        laps = self.jobs[0].laps if self.whole_task else self.laps
        return 1 + (laps if has_suffix else 0)

    def plan_minimum(self) -> int:
        laps = self.jobs[0].laps if self.whole_task else self.laps
        has_suffix = any(s.part == "suffix" for s in self.plan.segments)
        return plan_violation_for_laps(self.plan, laps if has_suffix else 0)

    def run(self, seed: int = 0, render: bool = False, frame_every: int = 5) -> tuple[Episode, list]:
        """One episode from the spec's start (random initial heading and velocities from ``seed``).
        Returns the episode and, with ``render``, RGB frames (every ``frame_every`` steps)."""
        from .rewards import labeler_from_spec

        t0 = time.monotonic()
        order = self.order()
        first_job = self.by_key[order[0]][0]
        env = make_eval_env(first_job, render_mode="rgb_array" if render else None)
        frames: list = []
        try:
            start = np.asarray(json.loads(first_job.spec_json)["start"], float)
            obs, info = env.reset(seed=seed, options={"x0": start})
            monitor = TraceMonitor(self.plan.automaton, labeler_from_spec(first_job.spec_json), self.visits_needed())
            positions = [info["x"].tolist()]
            monitor.observe(info["x"])
            segments, goals, timeouts, collided, steps = [], [], 0, False, 0
            suffix = [key for key in order if self.plan.segments[key[0]].part == "suffix"] if not self.whole_task else []
            last_suffix = suffix[-1] if suffix else None
            laps_done = 0
            for k, key in enumerate(order):
                job, model = self.by_key[key]
                if k > 0:
                    obs = env.set_segment(job.segment, segment_reward(job, env.step_limit(job.segment.length)))
                first = steps
                outcome = "timeout"
                while True:
                    action, _ = model.predict(obs, deterministic=True)
                    obs, _r, terminated, truncated, info = env.step(action)
                    steps += 1
                    positions.append(info["x"].tolist())
                    monitor.observe(info["x"])
                    if render and steps % frame_every == 0:
                        frames.append(env.render())
                    if info["collided"]:
                        outcome, collided = "collision", True
                        break
                    if info["reached"]:
                        outcome = "reached"
                        break
                    if terminated or truncated:
                        break
                timeouts += outcome == "timeout"
                if outcome == "reached" and job.index >= 0 and job.final_piece:
                    goals.append(self.plan.segments[job.index].goal)
                segments.append(dict(index=job.index, piece=job.piece, first_step=first, last_step=steps,
                                     outcome=outcome))
                laps_done += key == last_suffix and outcome == "reached"
                if collided:
                    break
            episode = Episode(seed=seed, laps=self.laps, positions=positions,
                              labels=[sorted(l) for l in monitor.labels], segments=segments,
                              violation=monitor.violation, plan_minimum=self.plan_minimum(), collided=collided,
                              goals_visited=goals, laps_completed=laps_done, timeouts=timeouts, steps=steps,
                              wall_s=round(time.monotonic() - t0, 3))
        finally:
            env.close()
        return episode, frames


def evaluate_chain(policy: ChainedPolicy, episodes: int, seed: int = 0, progress: bool = True) -> dict:
    """``episodes`` runs from seeds ``seed .. seed + episodes - 1``: success rate, mean violation,
    collisions, timeouts, wall time; ``episodes`` lists each run's verdict (no positions)."""
    from tqdm import tqdm

    t0 = time.monotonic()
    runs = []
    for k in tqdm(range(episodes), desc="eval", unit="episode", disable=not progress):
        ep, _ = policy.run(seed=seed + k)
        runs.append(ep)
    finite = [e.violation for e in runs if np.isfinite(e.violation)]
    return dict(
        episodes=episodes,
        successes=sum(e.success for e in runs),
        success_rate=sum(e.success for e in runs) / max(1, episodes),
        mean_violation=float(np.mean(finite)) if finite else None,
        plan_minimum=policy.plan_minimum(),
        collisions=sum(e.collided for e in runs),
        timeouts=sum(e.timeouts for e in runs),
        wall_s=round(time.monotonic() - t0, 3),
        runs=[dict(seed=e.seed, success=e.success, violation=e.to_dict()["violation"], collided=e.collided,
                   timeouts=e.timeouts, laps_completed=e.laps_completed, steps=e.steps) for e in runs],
    )


def summary_line(result: dict, wall_s: float | None = None) -> str:
    """The one line scripts parse (issue contract):
    ``summary: success N/M episodes; mean violation V (plan minimum P); collisions C; wall T s``."""
    v = result["mean_violation"]
    v_text = "inf" if v is None else f"{v:.2f}"
    wall = result["wall_s"] if wall_s is None else wall_s
    return (f"summary: success {result['successes']}/{result['episodes']} episodes; mean violation {v_text} "
            f"(plan minimum {result['plan_minimum']}); collisions {result['collisions']}; wall {wall:.1f} s")
