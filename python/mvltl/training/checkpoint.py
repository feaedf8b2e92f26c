"""Checkpoints of one SAC run, written atomically (``mvltl.atomic``: temp file + rename, so a
run killed at any instant leaves either the old or the new file, never half of one). A checkpoint
is its files and ``checkpoint.json`` naming them: SB3 trainer ``ckpt_<steps>_model.zip`` and
``ckpt_<steps>_replay.pkl``; batched trainer ``ckpt_<steps>_state.pt`` (one slot's weights, Adam
states, replay contents and random generators, ``group.py``). ``checkpoint.json`` is written
last, so it only ever points at complete files. Older checkpoint files are removed after it.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from mvltl.atomic import atomic_write, atomic_write_text

__all__ = ["load_checkpoint", "save_checkpoint", "save_checkpoint_files", "save_model"]

CHECKPOINT_FILE = "checkpoint.json"
#: Keys of ``checkpoint.json`` that name a file of the checkpoint.
FILE_KEYS = ("model", "replay", "state")


def save_checkpoint_files(folder: str | os.PathLike[str], steps: int, files: dict, state: dict) -> Path:
    """``files``: {key: (suffix, write(tmp_path))}, written as ``ckpt_<steps>_<suffix>``, then
    ``checkpoint.json`` (``state`` plus ``steps`` and the file names), then the older files go."""
    folder = Path(folder)
    names = {}
    for key, (suffix, write) in files.items():
        path = folder / f"ckpt_{steps}_{suffix}"
        atomic_write(path, write)
        names[key] = path.name
    atomic_write_text(folder / CHECKPOINT_FILE, json.dumps(dict(state, steps=int(steps), **names), indent=2) + "\n")
    # Older checkpoints, and temp files of writes a kill interrupted.
    for f in list(folder.glob("ckpt_*")) + list(folder.glob(".ckpt_*.tmp")):
        if f.name not in names.values():
            f.unlink(missing_ok=True)
    return folder / CHECKPOINT_FILE


def save_checkpoint(folder: str | os.PathLike[str], model, state: dict) -> Path:
    """Save ``model`` (an SB3 SAC) and its replay buffer at ``model.num_timesteps``; ``state``
    (JSON-able: best success so far, ...) goes into ``checkpoint.json``."""
    return save_checkpoint_files(folder, int(model.num_timesteps),
                                 dict(model=("model.zip", lambda tmp: save_model(model, tmp)),
                                      replay=("replay.pkl", model.save_replay_buffer)), state)


def save_model(model, path: str) -> None:
    """``model.save`` to exactly ``path`` (a file object: SB3 appends no ".zip")."""
    with open(path, "wb") as f:
        model.save(f)


def load_checkpoint(folder: str | os.PathLike[str]) -> dict | None:
    """The last complete checkpoint's record (with absolute paths of its files), or None."""
    folder = Path(folder)
    f = folder / CHECKPOINT_FILE
    if not f.exists():
        return None
    try:
        record = json.loads(f.read_text())
    except json.JSONDecodeError as e:
        raise ValueError(f"{f}: the checkpoint record is not valid JSON ({e}); delete it to start over") from None
    for key in (k for k in FILE_KEYS if k in record):
        p = folder / record[key]
        if not p.exists():
            raise ValueError(f"{f}: names {record[key]}, which is missing; delete {f} to start over")
        record[key] = str(p)
    return record
