"""Checkpoints of one SAC run, written atomically (``mvltl.atomic``: temp file + rename, so a
run killed at any instant leaves either the old or the new file, never half of one). A checkpoint is three files: ``ckpt_<steps>_model.zip``,
``ckpt_<steps>_replay.pkl`` and ``checkpoint.json`` naming them; ``checkpoint.json`` is written
last, so it only ever points at complete files. Older checkpoint files are removed after it.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from mvltl.atomic import atomic_write, atomic_write_text

__all__ = ["load_checkpoint", "save_checkpoint", "save_model"]

CHECKPOINT_FILE = "checkpoint.json"


def save_checkpoint(folder: str | os.PathLike[str], model, state: dict) -> Path:
    """Save ``model`` (an SB3 SAC) and its replay buffer at ``model.num_timesteps``; ``state``
    (JSON-able: best success so far, ...) goes into ``checkpoint.json``."""
    folder = Path(folder)
    steps = int(model.num_timesteps)
    model_file = folder / f"ckpt_{steps}_model.zip"
    replay_file = folder / f"ckpt_{steps}_replay.pkl"
    # SB3 appends ".zip" when the name lacks it; the temp name must end with it too.
    atomic_write(model_file, lambda tmp: save_model(model, tmp))
    atomic_write(replay_file, model.save_replay_buffer)
    record = dict(state, steps=steps, model=model_file.name, replay=replay_file.name)
    atomic_write_text(folder / CHECKPOINT_FILE, json.dumps(record, indent=2) + "\n")
    # Older checkpoints, and temp files of writes a kill interrupted.
    for f in list(folder.glob("ckpt_*")) + list(folder.glob(".ckpt_*.tmp")):
        if f.name not in (model_file.name, replay_file.name):
            f.unlink(missing_ok=True)
    return folder / CHECKPOINT_FILE


def save_model(model, path: str) -> None:
    """``model.save`` to exactly ``path`` (a file object: SB3 appends no ".zip")."""
    with open(path, "wb") as f:
        model.save(f)


def load_checkpoint(folder: str | os.PathLike[str]) -> dict | None:
    """The last complete checkpoint's record (with absolute ``model`` / ``replay`` paths), or None."""
    folder = Path(folder)
    f = folder / CHECKPOINT_FILE
    if not f.exists():
        return None
    try:
        record = json.loads(f.read_text())
    except json.JSONDecodeError as e:
        raise ValueError(f"{f}: the checkpoint record is not valid JSON ({e}); delete it to start over") from None
    for key in ("model", "replay"):
        p = folder / record[key]
        if not p.exists():
            raise ValueError(f"{f}: names {record[key]}, which is missing; delete {f} to start over")
        record[key] = str(p)
    return record
