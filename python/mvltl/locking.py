"""An exclusive lock on an output folder, so two commands never write one folder at once.

``mvltl train``, ``finetune``, ``demo`` and the experiments' run cache write many files into
their folder (``train.json``, ``plan.json``, one sub-folder per policy); two of them in the same
folder overwrite each other's files without an error. ``folder_lock(folder, what)``
takes an exclusive ``flock`` on ``<folder>/.mvltl.lock`` for the duration of a ``with`` block and
raises ``FolderLockedError`` at once when another process holds it, naming that process.

The lock belongs to the open file: the kernel releases it when the process ends in any way
(``kill -9`` included), so a stale lock file never blocks a later run. Worker processes do not
inherit it (they are spawned). Within one process the lock is re-entrant: ``mvltl demo`` locks its
folder and calls ``train_plan``, which locks the same folder again.
"""
from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path
from typing import Iterator

__all__ = ["LOCK_FILE", "FolderLockedError", "folder_lock"]

LOCK_FILE = ".mvltl.lock"

#: folder (resolved) -> [open lock file descriptor, depth] of the locks this process holds
_held: dict[Path, list[int]] = {}


class FolderLockedError(RuntimeError):
    """Another process is writing the folder."""


@contextlib.contextmanager
def folder_lock(folder: str | os.PathLike[str], what: str) -> Iterator[Path]:
    """Hold the exclusive lock of ``folder`` (created if needed) inside the block; ``what``
    (e.g. "mvltl train") is recorded in the lock file for the message another process shows."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    key = folder.resolve()
    if key in _held:
        _held[key][1] += 1
        try:
            yield folder
        finally:
            _held[key][1] -= 1
        return
    lock_path = key / LOCK_FILE
    fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = _read_holder(fd)
        os.close(fd)
        raise FolderLockedError(
            f"{folder}: another process is writing this folder ({holder}); wait for it to finish "
            f"or choose another output folder") from None
    except BaseException:
        os.close(fd)
        raise
    os.ftruncate(fd, 0)
    os.write(fd, f"{what} (pid {os.getpid()})\n".encode())
    _held[key] = [fd, 1]
    try:
        yield folder
    finally:
        del _held[key]
        os.close(fd)     # releases the flock; the file stays (removing it would race a waiter)


def _read_holder(fd: int) -> str:
    try:
        text = os.pread(fd, 200, 0).decode(errors="replace").strip()
    except OSError:
        text = ""
    return text or "an mvltl command"
