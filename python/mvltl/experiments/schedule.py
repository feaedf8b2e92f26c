"""What an experiment command will train, worked out before it trains anything.

A paper-budget ``mvltl experiment all`` trains for hours; to show one overall progress bar with
an ETA (``progress.py``) and to answer ``--dry-run`` the command needs, up front, every training
job it will run: for each section (experiment) the runs it asks for (each experiment's
``runs_for``), each run's jobs (one per piece, or one for a whole-task method), and each job's
step budget. Runs shared between sections (efficiency and accepting-sets read the learning-curve
runs) are counted once, by the first section that asks for them. Steps already done count as
done: a run whose ``train.json`` matches its configuration (cached), a job with an ``ok``
``result.json`` (finished, possibly by an early stop), or the steps of a job's last checkpoint
(interrupted: it resumes from there).

Making the schedule makes (and caches) the plans of the worlds, as the experiments would.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from mvltl.atomic import read_json

from .runs import Run, train_runs

__all__ = ["Entry", "Schedule", "job_done", "make_schedule", "steps_of", "train_counted"]


def job_done(out_dir: str | Path, steps: int, since: float | None = None) -> int:
    """Steps of one job (of ``steps``) already trained. All of them when its ``result.json``
    says ``ok`` or its checkpoint says it stopped (an early stop leaves the rest unused, not to
    do); else the steps of its last checkpoint (what a resume keeps), or, for the live count of
    a command that started at ``since`` (``time.time()``), the steps of a ``progress.json``
    written since then (steps trained after the last checkpoint of an interrupted run are lost,
    so an older progress.json does not count)."""
    out = Path(out_dir)
    r = read_json(out / "result.json")
    if r is not None and r.get("status") == "ok":
        return steps
    ck = read_json(out / "checkpoint.json")
    if ck is not None and ck.get("stopped"):
        return steps
    done = int(ck.get("steps", 0)) if ck else 0
    if since is not None:
        try:
            fresh = (out / "progress.json").stat().st_mtime >= since
        except OSError:
            fresh = False
        p = read_json(out / "progress.json") if fresh else None
        if p:
            done = max(done, int(p.get("steps", 0)))
    return min(steps, done)


@dataclass
class Entry:
    """One run of one section. ``jobs``: (job directory, steps) per job; ``shared_with``: the
    earlier section that already counts this run (then it adds nothing to the totals)."""

    section: str
    run: Run
    jobs: list[tuple[str, int]]
    cached: bool
    shared_with: str | None = None

    @property
    def steps(self) -> int:
        return sum(s for _, s in self.jobs)

    def done(self, since: float | None = None) -> int:
        if self.cached:
            return self.steps
        return sum(job_done(d, s, since) for d, s in self.jobs)


@dataclass
class Schedule:
    """Every run of the sections of one command, in the order they train."""

    root: Path
    entries: list[Entry] = field(default_factory=list)

    def own(self, section: str | None = None) -> list[Entry]:
        """The entries that count (not shared with an earlier section), of one section or all."""
        return [e for e in self.entries if e.shared_with is None and (section is None or e.section == section)]

    def total(self, section: str | None = None) -> int:
        return sum(e.steps for e in self.own(section))

    def done(self, section: str | None = None, since: float | None = None) -> int:
        """Steps done (``job_done``; ``since``: the live count of a command started then)."""
        return sum(e.done(since) for e in self.own(section))

    def job_dirs(self) -> list[tuple[str, int]]:
        return [j for e in self.own() if not e.cached for j in e.jobs]

    @property
    def sections(self) -> list[str]:
        return list(dict.fromkeys(e.section for e in self.entries))

    def table(self) -> list[str]:
        """The runs as a Markdown table (section, scenario, world, method, protocol, seed,
        pieces, steps, done)."""
        lines = ["| section | scenario | world | method | protocol | seed | policies | steps | done |",
                 "|---|---|---|---|---|---|---|---|---|"]
        for e in self.entries:
            r = e.run
            steps = f"(shared with {e.shared_with})" if e.shared_with else f"{e.steps:,}"
            done = "-" if e.shared_with else ("cached" if e.cached else f"{e.done():,}")
            lines.append(f"| {e.section} | {r.scenario.name} | {r.world} | {r.method} | {r.protocol.tag} | {r.seed} | "
                         f"{len(e.jobs) or '-'} | {steps} | {done} |")
        return lines


def make_schedule(sections: Sequence[tuple[str, Sequence[Run]]], root: str | Path) -> Schedule:
    """The schedule of ``sections`` ((name, runs) in the order the command runs them)."""
    root = Path(root)
    sched = Schedule(root)
    owner: dict[Path, str] = {}
    for name, runs in sections:
        for run in runs:
            folder = run.folder(root).resolve()
            if folder in owner:
                sched.entries.append(Entry(name, run, [], True, shared_with=owner[folder]))
                continue
            owner[folder] = name
            _plan, _spec, jobs = run.jobs(root)
            sched.entries.append(Entry(name, run, [(j.out_dir, j.train_config.steps) for j in jobs],
                                       cached=run.manifest(root) is not None))
    return sched


def steps_of(runs: Sequence[Run], root: str | Path) -> tuple[int, int]:
    """(total, done) environment steps of ``runs`` (each folder once), for a section's timing."""
    s = make_schedule([("", runs)], root)
    return s.total(), s.done()


def train_counted(runs: Sequence[Run], root: str | Path, workers: int, progress: bool,
                  overall=None) -> tuple[list[dict], int, int]:
    """``runs.train_runs`` of ``runs`` with the steps counted first: (their manifests, total
    environment steps, steps done before this call), for a section's timing."""
    total, before = steps_of(runs, root)
    return train_runs(runs, Path(root), workers=workers, progress=progress, overall=overall), total, before

