"""The training rate a ``--dry-run`` estimates wall time from, and where that rate came from.

The rate is environment steps per second of training, all workers together (the batched
trainer steps many pieces at once, so this is the command's throughput, not one piece's). In
order of preference: ``--rate`` on the command line; the rate the last command measured under
the same ``--out`` (``<out>/throughput.json``, written by every experiment command that trained
something: steps trained / wall time spent in the trainer); else ``DEFAULT``, measured once on
the project's 2-core machine (see its ``source``). Evaluation of the chained policies (learning
curves, feasibility, accepting sets) is not training and not in the estimate; the dry run
counts its episodes separately.
"""
from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

__all__ = ["Rate", "DEFAULT", "FILE", "load_rate", "save_rate", "hms"]

FILE = "throughput.json"


@dataclass(frozen=True)
class Rate:
    steps_per_s: float
    source: str


#: Measured 2026-12-17 17:30 UTC on the project's machine (AMD EPYC, 2 cores shared with other
#: work, ``nice -n 10``, 2 workers, batched trainer): the learning-curve runs of D-RRT* (seed 0) on
#: the 4 paper worlds, 21 pieces x 3,000 steps, learning_starts 300, 20 evaluation episodes per
#: policy: 63,000 steps in 306.5 s of training (car pieces about 350 steps/s, quadrotor slower).
DEFAULT = Rate(steps_per_s=205.6,
               source="the built-in rate: D-RRT* on the 4 paper worlds (21 pieces x 3,000 steps, 2 workers), "
                      "63,000 steps in 306.5 s of training on AMD EPYC, 2 cores shared, 2026-12-17 "
                      "(docs/experiments.md)")


def load_rate(root: str | Path, override: float | None = None) -> Rate:
    """The rate to estimate with (module docstring)."""
    if override is not None:
        if override <= 0:
            raise ValueError(f"--rate must be > 0 steps/s, got {override}")
        return Rate(float(override), "--rate on the command line")
    try:
        d = json.loads((Path(root) / FILE).read_text())
        return Rate(float(d["steps_per_s"]),
                    f"measured by `{d['command']}` on {d['date']} ({d['steps']:,} steps in {d['wall_s']:.0f} s of "
                    f"training; {d['machine']}; {Path(root) / FILE})")
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError):
        return DEFAULT


def save_rate(root: str | Path, steps: int, wall_s: float, command: str) -> Path | None:
    """Record a command's measured training rate under ``root`` (nothing when it trained nothing)."""
    if steps <= 0 or wall_s <= 0:
        return None
    from mvltl.atomic import atomic_write_text
    from mvltl.machine import cpu_model
    import os

    d = dict(steps=int(steps), wall_s=round(float(wall_s), 1), steps_per_s=round(steps / wall_s, 2),
             command=command, date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
             machine=f"{cpu_model()}, {os.cpu_count()} cores")
    return atomic_write_text(Path(root) / FILE, json.dumps(d, indent=1) + "\n")


def hms(seconds: float | None) -> str:
    """``3 h 05 min`` / ``12 min 30 s`` / ``45 s``."""
    if seconds is None:
        return "-"
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600} h {s % 3600 // 60:02d} min"
    if s >= 60:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s} s"


def as_dict(rate: Rate) -> dict:
    return asdict(rate)
