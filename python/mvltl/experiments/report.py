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

__all__ = ["replace_section", "write_section", "machine_line", "relative", "mean_std"]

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


def relative(path: Path, md: Path) -> str:
    """``path`` as a link from ``md``'s folder (absolute when it is elsewhere)."""
    try:
        return Path(os.path.relpath(Path(path).resolve(), Path(md).resolve().parent)).as_posix()
    except ValueError:
        return Path(path).resolve().as_posix()


def replace_section(results_md: str | Path, heading: str, body: str) -> Path:
    """Write ``## heading`` + ``body`` into ``results_md``, replacing that section if present."""
    from mvltl.atomic import atomic_write_text

    md = Path(results_md)
    section = f"## {heading}\n\n{body.strip()}\n"
    text = md.read_text() if md.exists() else HEADER
    pattern = re.compile(rf"^## {re.escape(heading)}\n.*?(?=^## |\Z)", re.S | re.M)
    if pattern.search(text):
        text = pattern.sub(lambda _: section + "\n", text, count=1)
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
