"""Run training jobs in parallel: local worker processes (default) or Ray (a cluster).

Local backend: one fresh process per job (``spawn``: PyBullet and torch are not fork-safe), at
most ``workers`` at a time. A job that raises is reported by its worker (``status: failed``); a
worker that dies outright (killed, segfault) is reported from its exit code. Either way the other
jobs go on. Ray backend: one task per job (``num_cpus=1``) on ``ray.init(address=...)``, or a
local Ray instance with ``workers`` CPUs; on a cluster ``out_dir`` must be a shared file system
(models and logs are written there).

Progress: each worker writes ``<out_dir>/progress.json``; the parent polls those files and
draws one bar per job (``tqdm``), so the same code serves both backends.
"""
from __future__ import annotations

import json
import multiprocessing as mp
import os
import time
from pathlib import Path
from typing import Sequence

from .tasks import SegmentJob
from .worker import train_segment

__all__ = ["BACKENDS", "train_jobs"]

BACKENDS = ("process", "ray")
POLL_S = 0.5


def _pin_threads() -> None:
    # Before torch loads: two BLAS/OpenMP threads per worker on a 2-core box are far slower.
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")


def _run_in_child(job: SegmentJob, resume: bool) -> None:
    _pin_threads()
    train_segment(job, resume=resume)


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None


class _Bars:
    """One tqdm bar per job, fed from the jobs' progress.json files."""

    def __init__(self, jobs: Sequence[SegmentJob], show: bool):
        self.jobs = list(jobs)
        self.bars = None
        if show:
            from tqdm import tqdm

            self.bars = [tqdm(total=j.train_config.steps, desc=j.name, position=i, unit="step",
                              leave=True, dynamic_ncols=True) for i, j in enumerate(self.jobs)]

    def update(self) -> None:
        if self.bars is None:
            return
        for job, bar in zip(self.jobs, self.bars):
            p = _read_json(Path(job.out_dir) / "progress.json")
            if p:
                bar.n = int(p.get("steps", 0))
                s = p.get("success")
                bar.set_postfix_str("" if s is None else f"success {float(s):.0%}", refresh=False)
                bar.refresh()

    def close(self) -> None:
        self.update()
        for bar in self.bars or []:
            bar.close()


def _fresh(job: SegmentJob, resume: bool) -> None:
    out = Path(job.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name in ("result.json",) + (() if resume else ("progress.json",)):
        (out / name).unlink(missing_ok=True)


def _local(jobs: Sequence[SegmentJob], workers: int, resume: bool, bars: _Bars) -> list[dict]:
    ctx = mp.get_context("spawn")
    pending = list(range(len(jobs)))
    running: dict[int, mp.Process] = {}
    results: list[dict | None] = [None] * len(jobs)
    try:
        while pending or running:
            while pending and len(running) < workers:
                i = pending.pop(0)
                proc = ctx.Process(target=_run_in_child, args=(jobs[i], resume), name=jobs[i].name)
                proc.start()
                running[i] = proc
            time.sleep(POLL_S)
            bars.update()
            for i, proc in list(running.items()):
                if proc.is_alive():
                    continue
                proc.join()
                del running[i]
                results[i] = _read_json(Path(jobs[i].out_dir) / "result.json") or dict(
                    name=jobs[i].name, index=jobs[i].index, status="failed", out_dir=jobs[i].out_dir,
                    error=f"worker process died with exit code {proc.exitcode} (killed or crashed); "
                          f"rerun with --resume to continue from its last checkpoint")
    finally:
        for proc in running.values():      # Ctrl-C: stop the workers, keep their checkpoints
            proc.terminate()
        for proc in running.values():
            proc.join()
    return [r for r in results if r is not None]


def _ray(jobs: Sequence[SegmentJob], workers: int, resume: bool, address: str | None, bars: _Bars) -> list[dict]:
    try:
        import ray
    except ImportError:
        raise RuntimeError("the ray backend needs the 'ray' package: pip install 'mvltl[rl]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    remote = ray.remote(num_cpus=1, max_retries=0)(_run_in_ray)
    refs = [remote.remote(j, resume) for j in jobs]
    results: list[dict | None] = [None] * len(jobs)
    try:
        waiting = list(range(len(jobs)))
        while waiting:
            ready, _ = ray.wait([refs[i] for i in waiting], num_returns=len(waiting), timeout=POLL_S)
            bars.update()
            for i in list(waiting):
                if refs[i] in ready:
                    waiting.remove(i)
                    try:
                        results[i] = ray.get(refs[i])
                    except Exception as e:  # noqa: BLE001 - a dead worker is one failed job
                        results[i] = dict(name=jobs[i].name, index=jobs[i].index, status="failed",
                                          out_dir=jobs[i].out_dir, error=f"ray task failed: {e}")
    except BaseException:
        for r in refs:          # Ctrl-C or an error here: do not leave the tasks running
            ray.cancel(r, force=True)
        raise
    finally:
        if started_here:
            ray.shutdown()
    return [r for r in results if r is not None]


def _run_in_ray(job: SegmentJob, resume: bool) -> dict:
    _pin_threads()
    return train_segment(job, resume=resume)


def train_jobs(jobs: Sequence[SegmentJob], *, workers: int = 2, backend: str = "process",
               address: str | None = None, resume: bool = False, progress: bool = True) -> list[dict]:
    """Train ``jobs`` in parallel; returns their result records in job order (see worker.py)."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r} (expected one of {', '.join(BACKENDS)})")
    if int(workers) < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if address and backend != "ray":
        raise ValueError("--address is for the ray backend")
    for job in jobs:
        _fresh(job, resume)
    bars = _Bars(jobs, progress)
    try:
        if backend == "ray":
            return _ray(jobs, int(workers), resume, address, bars)
        return _local(jobs, int(workers), resume, bars)
    finally:
        bars.close()
