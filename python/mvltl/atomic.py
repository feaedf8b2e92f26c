"""Atomic file writes: write to a temporary name in the same folder, then rename it over the
target (``os.replace``, atomic on POSIX), so a process killed at any instant leaves either the
old file or the new one, never half of one. Used for plans, plots, logs and checkpoints.
``read_json`` is the reading side for files another process may be writing or not have written
yet (a training piece's progress, result and checkpoint records)."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable

__all__ = ["atomic_write", "atomic_write_text", "read_json", "writable_target"]


def _umask() -> int:
    """The process's umask, read without changing it where Linux tells it (setting and resetting
    it would race with files other threads create meanwhile)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def writable_target(path: str | os.PathLike[str]) -> Path:
    """The file an atomic write of ``path`` replaces: a symbolic link's target (the link stays a
    link), refused when it exists and is not a regular file (a device, a FIFO, a folder: a rename
    over ``/dev/null`` would replace the device itself)."""
    path = Path(path)
    if path.is_symlink():
        path = path.resolve()
    if path.exists() and not path.is_file():
        raise ValueError(f"{path}: not a regular file (a device, FIFO or folder); choose another output path")
    return path


def atomic_write(path: str | os.PathLike[str], write: Callable[[str], Any]) -> Path:
    """Call ``write(tmp_path)`` to produce the file, then rename it to ``path`` (a symlink's
    target; ``writable_target``). The file gets the mode a plain ``open`` would give it
    (0666 less the umask), not the temporary file's 0600, so results can be shared."""
    path = writable_target(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as e:        # name the file asked for, not the temporary one
        raise OSError(f"{path}: cannot write ({e.strerror})") from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def read_json(path: str | os.PathLike[str]) -> Any:
    """The JSON in ``path``, or None when it is missing or not (yet) valid JSON."""
    try:
        return json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError):
        return None
