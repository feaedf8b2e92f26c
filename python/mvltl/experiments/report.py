"""``docs/results.md``: one section per experiment, each replaced in place when it is rerun.

A section starts at its ``## <heading>`` line and ends before the next ``## `` heading. Every
section says the command that made it, the machine and the date, so the report stays honest
when sections come from different runs.
"""
from __future__ import annotations

import os
import platform
import re
import time
from pathlib import Path

__all__ = ["replace_section", "write_section", "machine_line", "section_header", "relative", "mean_std", "timing",
           "timing_line", "save_result", "load_result"]

HEADER = ("# Results\n\nExperiments of the paper reproduced with this project (`mvltl experiment ...`; "
          "`mvltl experiment all --budget small|paper` regenerates every section).\n")


def machine_line() -> str:
    """One line naming the machine and the date (for every section)."""
    try:
        import torch

        torch_v = f"torch {torch.__version__}"
    except ImportError:
        torch_v = "no torch"
    from mvltl.machine import cpu_model

    return (f"Machine: {cpu_model()}, {os.cpu_count()} cores, python {platform.python_version()}, {torch_v}; "
            f"{time.strftime('%Y-%m-%d')}.")


def section_header(command: str, timing_record: dict, records: str | Path | None = None) -> list[str]:
    """The lines every section opens with: the command that made it (and its records file), the
    machine and date, and the measured wall time."""
    where = f" (records: `{records}`)" if records is not None else ""
    return [f"`{command}`{where}. " + machine_line(), "", timing_line(timing_record), ""]


def relative(path: Path, md: Path) -> str:
    """``path`` as a link from ``md``'s folder (absolute when it is elsewhere)."""
    try:
        return Path(os.path.relpath(Path(path).resolve(), Path(md).resolve().parent)).as_posix()
    except ValueError:
        return Path(path).resolve().as_posix()


def replace_section(results_md: str | Path, heading: str, body: str, first: bool = False) -> Path:
    """Write ``## heading`` + ``body`` into ``results_md``, replacing that section if present;
    a new section goes last, or before every other section with ``first``."""
    from mvltl.atomic import atomic_write_text

    md = Path(results_md)
    section = f"## {heading}\n\n{body.strip()}\n"
    text = md.read_text() if md.exists() else HEADER
    pattern = re.compile(rf"^## {re.escape(heading)}\n.*?(?=^## |\Z)", re.S | re.M)
    if pattern.search(text):
        text = pattern.sub(lambda _: section + "\n", text, count=1)
    elif first and re.search(r"^## ", text, re.M):
        at = re.search(r"^## ", text, re.M).start()
        text = text[:at] + section + "\n" + text[at:]
    else:
        text = text.rstrip() + "\n\n" + section
    md.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(md, text.rstrip() + "\n")


def write_section(results_md: str | Path, heading: str, lines: list[str], figures: list[tuple[str, Path]]) -> Path:
    """``replace_section`` with ``lines`` followed by one image link per (caption, PNG) of ``figures``."""
    md = Path(results_md)
    body = list(lines) + [""]
    for caption, path in figures:
        body += [f"![{caption}]({relative(path, md)})", ""]
    return replace_section(md, heading, "\n".join(body))


def mean_std(values) -> str:
    """``m ± s`` of a list of numbers (``-`` when empty)."""
    import numpy as np

    v = [float(x) for x in values if x is not None]
    if not v:
        return "-"
    return f"{np.mean(v):.2f} ± {np.std(v):.2f}"


def timing(t0: float, total: int, before: int) -> dict:
    """A section's timing record: wall time since ``t0`` (``time.monotonic``) and its steps
    (``total``; ``before`` of them were done before this command: cache, checkpoints)."""
    return dict(wall_s=round(time.monotonic() - t0, 1), steps=int(total), trained_steps=int(total - before),
                cached_steps=int(before))


def timing_line(t: dict) -> str:
    """The report's line of a section's measured wall time."""
    from .rate import hms

    return (f"Wall time: {hms(t['wall_s'])} ({t['wall_s']:,.0f} s, measured by this command, training and "
            f"evaluation; {t['steps']:,} environment steps: {t['trained_steps']:,} trained by it, "
            f"{t['cached_steps']:,} from the cache).")


def save_result(root: str | Path, name: str, result: dict) -> Path:
    """``<root>/results_<name>.json``: what an experiment measured (the claims read it)."""
    import json

    from mvltl.atomic import atomic_write_text

    return atomic_write_text(Path(root) / f"results_{name}.json", json.dumps(result, indent=1, default=str) + "\n")


def load_result(root: str | Path, name: str) -> dict | None:
    import json

    try:
        return json.loads((Path(root) / f"results_{name}.json").read_text())
    except (OSError, json.JSONDecodeError):
        return None
