"""Run training jobs in parallel: local worker processes (default) or Ray (a cluster).

Work units: with the ``batched`` trainer (default) the jobs are dealt into groups (``groups``:
compatible jobs, round-robin over ``workers`` groups), and a unit is one group trained in one
process by ``group.train_group`` (``slots`` pieces at once, default all of the group up to
``MAX_SLOTS``); with the ``sb3`` trainer (the reference) a unit is one job, ``worker.train_segment``.

Local backend: one fresh process per unit (``spawn``: PyBullet and torch are not fork-safe), at
most ``workers`` at a time; with the batched trainer, once a worker is free and no unit waits,
pieces move from the busiest group to it (``_Balancer``: checkpoint, release, resume). A job
that raises is reported by its worker (``status: failed``); a worker that dies outright (killed, segfault) is reported from its exit code for each of its jobs
without a result. Either way the other jobs go on. Ray backend: one task per unit
(``num_cpus=1``) on ``ray.init(address=...)``, or a local Ray instance with ``workers`` CPUs; on
a cluster ``out_dir`` must be a shared file system (models and logs are written there).

Progress: each piece writes ``<out_dir>/progress.json`` (steps and its own wall time); the parent
polls those files and draws one bar per job (``tqdm``) whose rate is the piece's own (steps over
the piece's wall time, not over the run's), so the same code serves both backends.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import time
from pathlib import Path
from typing import Sequence

from mvltl.atomic import read_json

from .group import RELEASE_REQUEST, RELEASED
from .tasks import SegmentJob

__all__ = ["BACKENDS", "MAX_SLOTS", "TRAINERS", "groups", "train_jobs"]

BACKENDS = ("process", "ray")
TRAINERS = ("batched", "sb3")
#: Default cap on the pieces one batched worker trains at once (more wait for a free slot).
MAX_SLOTS = 16
POLL_S = 0.5


def _group_key(job: SegmentJob) -> tuple:
    """Jobs that can share a batched learner: same robot, reward (observation layout), lookahead,
    net and batch size, and the same observation size: TL observes the one-hot of its automaton's
    state, so TL jobs of tasks whose automata differ in size cannot share one."""
    cfg = job.config
    automaton_states = job.plan.automaton.num_states if job.reward == "tl" else 0
    return (job.robot, job.reward, job.index < 0, cfg.get("lookahead"), tuple(cfg.get("net", ())),
            cfg.get("batch_size"), automaton_states)


def groups(jobs: Sequence[SegmentJob], workers: int) -> list[list[int]]:
    """Job indices per group: compatible jobs (``_group_key``) dealt round-robin to at most
    ``workers`` groups per kind, first pieces of every segment first, then the second pieces,
    and so on (each in chain order), and each group's jobs back in chain order. Pieces at the
    same place in their segment are alike (the first starts where the previous segment handed
    over, with the widest start spread, and takes the most steps), so each group gets its share
    of each kind; dealt in plain chain order, two workers and segments of two pieces would give
    every first piece to one group, which then runs twice as long as the other."""
    by_key: dict[tuple, list[int]] = {}
    for i, job in enumerate(jobs):
        by_key.setdefault(_group_key(job), []).append(i)
    out = []
    for idx in by_key.values():
        n = min(int(workers), len(idx))
        dealt = sorted(idx, key=lambda i: (jobs[i].piece, i))
        out += [sorted(dealt[g::n]) for g in range(n)]
    return out


def _pin_threads() -> None:
    # Before torch loads: two BLAS/OpenMP threads per worker on a 2-core box are far slower.
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")


PR_SET_PDEATHSIG = 1     # linux/prctl.h


def _die_with_parent(parent: int) -> None:
    """Ask the kernel to kill this worker when the process that started it ends, however it ends
    (``kill -9`` of ``mvltl train`` included): an orphaned worker would go on writing the folder
    while a ``--resume`` started at once trains the same pieces. Linux only; elsewhere a no-op."""
    import ctypes
    import signal
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:         # the parent died before the request: go now
        os._exit(1)


def _train_unit(jobs: list[SegmentJob], resume: bool, trainer: str, slots: int | None,
                parent: int | None = None) -> list[dict]:
    """One unit of work (see the module doc); returns its jobs' results. ``parent``: the pid of
    the local pool's process, which this worker does not outlive."""
    if parent is not None:
        _die_with_parent(parent)
    _pin_threads()
    if trainer == "sb3":
        from .worker import train_segment

        return [train_segment(job, resume=resume) for job in jobs]
    from .group import train_group

    return train_group(jobs, resume=resume, slots=slots)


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
            p = read_json(Path(job.out_dir) / "progress.json")
            # The bar's clock is the piece's own: its rate is steps over the piece's wall time.
            bar.start_t = bar._time() - (float(p.get("wall_s", 0.0)) if p else 0.0)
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
    for name in ("result.json", RELEASE_REQUEST) + (() if resume else ("progress.json",)):
        (out / name).unlink(missing_ok=True)


def _died(job: SegmentJob, how: str) -> dict:
    return dict(name=job.name, index=job.index, status="failed", out_dir=job.out_dir,
                error=f"{how}; rerun with --resume to continue from its last checkpoint")


class _Balancer:
    """Keeps both cores busy to the end (batched trainer, local backend): when a worker is free
    and nothing waits, half of the busiest group's live pieces (the least successful first) get
    a release request (``group.RELEASE_REQUEST``); the group checkpoints them and reports them
    ``released``, and they go on, resumed from that checkpoint, in a new unit on the free worker.
    Without it a group whose pieces happen to need more steps runs on alone while the other core
    idles. A piece is moved at most once; none is moved in its last ``2 * eval_every`` steps."""

    def __init__(self, jobs: Sequence[SegmentJob], enabled: bool):
        self.jobs, self.enabled = list(jobs), enabled
        self.moved: set[int] = set()        # ever asked to move
        self.waiting: set[int] = set()      # asked, not yet handed back (or finished first)

    def _status(self, i: int) -> str | None:
        r = read_json(Path(self.jobs[i].out_dir) / "result.json")
        return None if r is None else r.get("status")

    def released(self, idx: Sequence[int]) -> list[int]:
        """The pieces of ``idx`` that their group has handed back (their ``released`` result
        is removed: the unit that takes them over writes the piece's result)."""
        out = []
        for i in [i for i in idx if i in self.waiting]:
            status = self._status(i)
            if status == RELEASED:
                (Path(self.jobs[i].out_dir) / "result.json").unlink(missing_ok=True)
                out.append(i)
            if status is not None:              # handed back, or done before it saw the request
                self.waiting.discard(i)
        return out

    def request(self, live_units: dict[int, list[int]]) -> None:
        """Ask the busiest unit of ``live_units`` (unit -> its pieces) to release half of its
        live pieces, the least successful first."""
        if not self.enabled or self.waiting:
            return
        best: tuple[int, list] = (0, [])
        for idx in live_units.values():
            live, movable = 0, []
            for i in idx:
                if self._status(i) is not None:
                    continue
                live += 1
                job = self.jobs[i]
                prog = read_json(Path(job.out_dir) / "progress.json")
                cfg = job.train_config
                if i not in self.moved and prog is not None and int(prog.get("steps", 0)) < cfg.steps - 2 * cfg.eval_every:
                    movable.append((float(prog.get("success") or 0.0), i))
            if live > best[0]:
                best = (live, sorted(movable))
        live, movable = best
        for _, i in movable[:live // 2]:
            self.moved.add(i)
            self.waiting.add(i)
            (Path(self.jobs[i].out_dir) / RELEASE_REQUEST).write_text("moved to a free worker by the pool\n")


def _local(jobs: Sequence[SegmentJob], units: list[list[int]], workers: int, resume: bool, trainer: str,
           slots: int | None, bars: _Bars) -> list[dict]:
    ctx = mp.get_context("spawn")
    plan = [(list(u), resume) for u in units]          # (its jobs, resume) per unit; moved pieces add units
    owner = {i: u for u, (idx, _) in enumerate(plan) for i in idx}
    balance = _Balancer(jobs, enabled=trainer == "batched")
    pending = list(range(len(plan)))
    running: dict[int, mp.Process] = {}
    results: list[dict | None] = [None] * len(jobs)

    def own(u: int) -> list[int]:
        return [i for i in plan[u][0] if owner[i] == u]

    def move_released(u: int) -> None:
        moved = balance.released(own(u))
        if moved:
            plan.append((moved, True))
            pending.append(len(plan) - 1)
            for i in moved:
                owner[i] = len(plan) - 1

    try:
        while pending or running:
            while pending and len(running) < workers:
                u = pending.pop(0)
                unit = [jobs[i] for i in plan[u][0]]
                proc = ctx.Process(target=_train_unit, args=(unit, plan[u][1], trainer, slots, os.getpid()),
                                   name="+".join(j.name for j in unit))
                proc.start()
                running[u] = proc
            time.sleep(POLL_S)
            bars.update()
            for u, proc in list(running.items()):
                move_released(u)
                if proc.is_alive():
                    continue
                proc.join()
                del running[u]
                move_released(u)                      # released just before it ended
                for i in own(u):
                    results[i] = read_json(Path(jobs[i].out_dir) / "result.json") or _died(
                        jobs[i], f"worker process died with exit code {proc.exitcode} (killed or crashed)")
            if not pending and len(running) < workers and running:
                balance.request({u: own(u) for u in running})
    finally:
        for proc in running.values():      # Ctrl-C: stop the workers, keep their checkpoints
            proc.terminate()
        for proc in running.values():
            proc.join()
    return [r for r in results if r is not None]


def _ray(jobs: Sequence[SegmentJob], units: list[list[int]], workers: int, resume: bool, trainer: str,
         slots: int | None, address: str | None, bars: _Bars) -> list[dict]:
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
    remote = ray.remote(num_cpus=1, max_retries=0)(_train_unit)
    refs = [remote.remote([jobs[i] for i in unit], resume, trainer, slots) for unit in units]
    results: list[dict | None] = [None] * len(jobs)
    try:
        waiting = list(range(len(units)))
        while waiting:
            ready, _ = ray.wait([refs[u] for u in waiting], num_returns=len(waiting), timeout=POLL_S)
            bars.update()
            for u in list(waiting):
                if refs[u] in ready:
                    waiting.remove(u)
                    try:
                        by_dir = {r["out_dir"]: r for r in ray.get(refs[u])}
                    except Exception as e:  # noqa: BLE001 - a dead worker fails its unit's jobs
                        by_dir = {}
                        error = f"ray task failed: {e}"
                    else:
                        error = "the ray task returned no result for it"
                    for i in units[u]:
                        results[i] = by_dir.get(jobs[i].out_dir) or _died(jobs[i], error)
    except BaseException:
        for r in refs:          # Ctrl-C or an error here: do not leave the tasks running
            ray.cancel(r, force=True)
        raise
    finally:
        if started_here:
            ray.shutdown()
    return [r for r in results if r is not None]


def train_jobs(jobs: Sequence[SegmentJob], *, workers: int = 2, backend: str = "process",
               address: str | None = None, resume: bool = False, progress: bool = True,
               trainer: str = "batched", slots: int | None = None) -> list[dict]:
    """Train ``jobs`` in parallel; returns their result records in job order (see worker.py).
    ``trainer``: "batched" (groups of pieces in lockstep, ``group.py``) or "sb3" (one SB3 SAC
    per job, the reference); ``slots``: pieces one batched worker trains at once (default: its
    whole group, at most ``MAX_SLOTS``)."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r} (expected one of {', '.join(BACKENDS)})")
    if trainer not in TRAINERS:
        raise ValueError(f"unknown trainer {trainer!r} (expected one of {', '.join(TRAINERS)})")
    if slots is not None and int(slots) < 1:
        raise ValueError(f"slots must be >= 1, got {slots}")
    if int(workers) < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if address and backend != "ray":
        raise ValueError("--address is for the ray backend")
    for job in jobs:
        _fresh(job, resume)
    units = [[i] for i in range(len(jobs))] if trainer == "sb3" else groups(jobs, int(workers))
    slots = MAX_SLOTS if slots is None and trainer == "batched" else slots
    bars = _Bars(jobs, progress)
    try:
        if backend == "ray":
            return _ray(jobs, units, int(workers), resume, trainer, slots, address, bars)
        return _local(jobs, units, int(workers), resume, trainer, slots, bars)
    finally:
        bars.close()
