"""One overall progress bar for an experiment command: environment steps done / total, with ETA.

The trainer (``training/pool.py``) draws one bar per piece, which for the hundreds of pieces of
a paper-budget run is no overview. ``Overall(schedule)`` instead polls the pieces' own
``progress.json`` / ``result.json`` files (``schedule.job_done``) from a thread and draws a
single bar of the whole command: its total is the schedule's (every section, method, seed and
piece), steps trained before (cached runs, an interrupted run's checkpoints) start it as done,
so its rate and ETA come from the steps trained by this command only (tqdm's ``initial``).
Passed to ``runs.train_runs`` (the experiments' ``overall`` argument), it hides the per-piece
bars and counts the training time (``training()``), so the command can state its training rate
(steps trained / wall time spent training), which ``rate.py`` keeps for the next
``--dry-run``'s estimate.
"""
from __future__ import annotations

import contextlib
import sys
import threading
import time

from .schedule import Schedule

__all__ = ["Overall"]


class Overall:
    """Context manager: the bar (``show``) and the step counts of one command's ``schedule``."""

    def __init__(self, schedule: Schedule, show: bool = True, poll_s: float = 2.0, desc: str = "all steps"):
        self.schedule, self.show, self.poll_s, self.desc = schedule, show, poll_s, desc
        self.total = schedule.total()
        self.done_before = 0
        self.done = 0
        self.train_wall_s = 0.0
        self.t0 = time.monotonic()
        self.started = time.time()
        self.bar = None
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None

    # ------------------------------------------------------------------ life cycle
    def __enter__(self) -> "Overall":
        self.started = time.time()
        self.done_before = self.done = self.schedule.done()
        self.t0 = time.monotonic()
        if self.show:
            from tqdm import tqdm

            tty = hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
            self.bar = tqdm(total=self.total, initial=self.done, desc=self.desc, unit="step", unit_scale=True,
                            smoothing=0, dynamic_ncols=True, mininterval=1.0 if tty else 60.0, leave=True)
        self._thread = threading.Thread(target=self._run, name="mvltl-overall-progress", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        self.poll()
        if self.bar is not None:
            self.bar.close()

    def _run(self) -> None:
        while not self._stop.wait(self.poll_s):
            self.poll()

    # ------------------------------------------------------------------ counting
    def poll(self) -> int:
        """Re-read the pieces' files; the count never goes back (a resumed piece rewrites its
        result.json)."""
        with self._lock:
            done = max(self.done, self.schedule.done(since=self.started))
            if self.bar is not None and done > self.bar.n:
                self.bar.update(done - self.bar.n)
            self.done = done
            return done

    def section(self, name: str) -> None:
        """Name the running section on the bar."""
        if self.bar is not None:
            self.bar.set_description(f"{self.desc} ({name})", refresh=True)

    def write(self, text: str) -> None:
        """Print a line without breaking the bar."""
        if self.bar is not None:
            self.bar.write(text)
        else:
            print(text, flush=True)

    @contextlib.contextmanager
    def training(self):
        """Around a call of the trainer: its wall time counts as training time."""
        t = time.monotonic()
        try:
            yield
        finally:
            self.train_wall_s += time.monotonic() - t
            self.poll()

    @property
    def trained(self) -> int:
        """Steps trained by this command (not before it)."""
        return self.done - self.done_before

    @property
    def rate(self) -> float | None:
        """Steps per second of training time in this command (None before any)."""
        return self.trained / self.train_wall_s if self.trained and self.train_wall_s > 0 else None

    @property
    def wall_s(self) -> float:
        return time.monotonic() - self.t0
