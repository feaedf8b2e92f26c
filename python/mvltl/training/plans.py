"""Train the policies of a plan into a training folder: the one entry point of ``mvltl train``,
``mvltl finetune`` (``handovers.py``) and the experiments (``mvltl.experiments.runs``).

``train_plan(plan, spec, robot, reward, config, out_dir, ...)`` saves the plan, makes the jobs
(``tasks.jobs_for_plan``), trains them (``pool.train_jobs``: the batched trainer by default) and
writes ``train.json`` (``manifest.py``). ``train_plans`` does the same for several folders at
once, all their jobs in one pool (the experiments train many runs together). A ``PlanTraining``
may bring its own jobs (fine-tuning: jobs that start from a trained policy) and results of jobs
that are kept as they are rather than trained.

Each folder is locked for the whole call (``mvltl.locking``: a second process writing it is
refused), and a plan not made for its spec is refused (``check_plan_matches``) unless
the request says ``force`` (``train.json`` then records ``plan_check_skipped``).
"""
from __future__ import annotations

import contextlib
import json
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Sequence

from .config import TrainConfig
from .manifest import MANIFEST, read_manifest, write_manifest
from .tasks import SegmentJob, jobs_for_plan

__all__ = ["PlanTraining", "train_plan", "train_plans"]


@dataclass
class PlanTraining:
    """One training folder to write. ``segments``: train only these segment indices and keep the
    other jobs of an earlier ``train.json`` of the same plan in ``out_dir``. ``jobs``: the jobs,
    instead of ``jobs_for_plan``'s; ``kept``: {job key: result} of those of them not to train
    (their files are already in place). ``extra``: more keys for ``train.json``. ``force``:
    train a plan that ``check_plan_matches`` says was not made for ``spec``; ``plan_name``
    names the plan in its message (e.g. the plan's file)."""

    plan: object
    spec: object
    robot: str
    reward: str
    config: TrainConfig
    out_dir: str | Path
    seed: int = 0
    laps: int = 1
    segments: list[int] | None = None
    jobs: list[SegmentJob] | None = None
    kept: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)
    force: bool = False
    plan_name: str = "the plan"

    def __post_init__(self) -> None:
        from mvltl.planning import load_spec

        if isinstance(self.spec, (str, os.PathLike)):
            self.spec = load_spec(self.spec)

    def check(self) -> None:
        """Refuse (``PlanMismatchError``) a plan made for another spec, unless ``force``. (A
        request with its own jobs and no spec, fine-tuning, was checked when its policy loaded.)"""
        from mvltl.planning import check_plan_matches

        if not self.force and self.spec is not None:
            check_plan_matches(self.plan, self.spec, plan_name=self.plan_name)

    def make_jobs(self) -> list[SegmentJob]:
        if self.jobs is not None:
            return list(self.jobs)
        return jobs_for_plan(self.plan, self.spec, self.robot, self.reward, self.config, str(Path(self.out_dir).resolve()),
                             seed=self.seed, laps=self.laps, segments=self.segments)


def train_plans(requests: Sequence[PlanTraining], *, workers: int = 2, backend: str = "process",
                address: str | None = None, resume: bool = False, progress: bool = True,
                trainer: str = "batched", slots: int | None = None) -> list[dict]:
    """Train every request's jobs in one pool (``pool.train_jobs``'s options) and write each
    folder's ``plan.json`` and ``train.json``; returns the manifests, in order. Raises
    ``PlanMismatchError`` / ``FolderLockedError`` before training anything (module docstring)."""
    from mvltl.locking import folder_lock

    for r in requests:
        r.check()
    with contextlib.ExitStack() as locks:
        for r in requests:
            locks.enter_context(folder_lock(r.out_dir, "mvltl train"))
        if resume:
            for r in requests:
                _check_resumes_its_own_plan(r)
        return _train_locked(requests, workers, backend, address, resume, progress, trainer, slots)


def _check_resumes_its_own_plan(request: PlanTraining) -> None:
    """A resume continues the folder's own run: refuse a plan other than the one its
    ``plan.json`` holds (its checkpoints are policies of that plan's pieces; before, another
    plan's training resumed them and rewrote plan.json)."""
    from mvltl.planning import Plan

    saved = Path(request.out_dir) / "plan.json"
    if not saved.exists():
        return
    try:
        earlier = Plan.load(saved).to_json(None)
    except (OSError, ValueError):
        return
    if earlier != request.plan.to_json(None):
        raise ValueError(f"{request.out_dir}: --resume continues the run of the plan in {saved}, and "
                         f"{request.plan_name} is another plan; resume with that plan, or train into another folder")


def _train_locked(requests, workers, backend, address, resume, progress, trainer, slots) -> list[dict]:
    from .pool import train_jobs

    made = [r.make_jobs() for r in requests]          # a bad request fails here, before any file is written
    for r in requests:
        out = Path(r.out_dir)
        out.mkdir(parents=True, exist_ok=True)
        r.plan.save(out / "plan.json")
    todo = [j for r, jobs in zip(requests, made) for j in jobs if j.key not in r.kept]
    t0 = time.monotonic()
    trained = train_jobs(todo, workers=workers, backend=backend, address=address, resume=resume,
                         progress=progress, trainer=trainer, slots=slots) if todo else []
    by_dir = {r.get("out_dir"): r for r in trained}
    wall = time.monotonic() - t0
    manifests = []
    for r, jobs in zip(requests, made):
        entries = [dict(job=asdict(j)) for j in jobs]
        results = [r.kept[j.key] if j.key in r.kept else
                   by_dir.get(j.out_dir, dict(name=j.name, status="failed", error="no result")) for j in jobs]
        if r.segments is not None:
            entries, results = _merge_with_earlier(Path(r.out_dir) / MANIFEST, r.plan, entries, results)
        manifests.append(write_manifest(r.out_dir, entries, results, robot=r.robot, reward=r.reward, laps=r.laps,
                                        backend=backend, workers=workers, wall_s=wall, config=r.config.to_dict(),
                                        trainer=trainer, **_extra(r)))
    return manifests


def train_plan(plan, spec, robot: str, reward: str, config: TrainConfig, out_dir, *, workers: int = 2,
               backend: str = "process", address: str | None = None, resume: bool = False,
               laps: int = 1, seed: int = 0, segments: list[int] | None = None, progress: bool = True,
               trainer: str = "batched", slots: int | None = None, force: bool = False,
               plan_name: str = "the plan") -> dict:
    """Train the policies of ``plan`` (one per segment piece, or one for the lasso) into
    ``out_dir``; writes ``train.json`` and returns it as a dict (``results``: one record per job).
    ``force``: train a plan not made for ``spec`` (module docstring); ``plan_name``: the plan in
    that message."""
    request = PlanTraining(plan, spec, robot, reward, config, out_dir, seed=seed, laps=laps, segments=segments,
                           force=force, plan_name=plan_name)
    return train_plans([request], workers=workers, backend=backend, address=address, resume=resume,
                       progress=progress, trainer=trainer, slots=slots)[0]


def _extra(request: PlanTraining) -> dict:
    return dict(request.extra, plan_check_skipped=True) if request.force else dict(request.extra)


def _merge_with_earlier(manifest_file: Path, plan, entries: list[dict], results: list[dict]):
    """``--segments`` retrains some jobs: keep the other jobs of an earlier run of the same plan."""
    if not manifest_file.exists():
        return entries, results
    try:
        old = read_manifest(manifest_file.parent)
        old_jobs = old["jobs"]
        same_plan = all(e["job"]["plan_json"] == plan.to_json(None) for e in old_jobs)
    except (json.JSONDecodeError, KeyError, TypeError, ValueError, OSError):
        return entries, results
    if not same_plan:
        return entries, results
    new = {(e["job"]["index"], e["job"]["piece"]) for e in entries}
    kept = [(e, r) for e, r in zip(old_jobs, old.get("results", [{}] * len(old_jobs)))
            if (e["job"]["index"], e["job"].get("piece", 0)) not in new]
    merged = sorted([(e, r) for e, r in zip(entries, results)] + kept,
                    key=lambda er: (er[0]["job"]["index"], er[0]["job"].get("piece", 0)))
    return [e for e, _ in merged], [r for _, r in merged]
