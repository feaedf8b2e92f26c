"""``train.json``: what a training folder holds, written by ``mvltl train`` (and the experiments'
runs) and read by ``ChainedPolicy.load``: the jobs (``SegmentJob`` fields), their results, the
config and how they were trained."""
from __future__ import annotations

import json
from pathlib import Path

__all__ = ["MANIFEST", "model_path", "write_manifest"]

MANIFEST = "train.json"


def write_manifest(out_dir: str | Path, entries: list[dict], results: list[dict], *, robot: str, reward: str,
                   laps: int, backend: str, workers: int, wall_s: float, config: dict, **extra) -> dict:
    """Write ``<out_dir>/train.json`` atomically and return its content. ``entries``: one
    ``{"job": asdict(job)}`` per job, ``results`` their result records (same order); ``extra``
    keys are added at the end."""
    from mvltl.atomic import atomic_write_text

    manifest = dict(robot=robot, reward=reward, laps=laps, backend=backend, workers=workers,
                    wall_s=round(float(wall_s), 3), config=config, jobs=entries, results=results, **extra)
    atomic_write_text(Path(out_dir) / MANIFEST, json.dumps(manifest, indent=1) + "\n")
    return manifest


def model_path(train_dir: str | Path, job) -> Path:
    """Where ``job``'s ``model.zip`` is: in its ``out_dir``, or next to ``train.json`` when the
    folder was moved since training."""
    model_file = Path(job.out_dir) / "model.zip"
    return model_file if model_file.exists() else Path(train_dir) / Path(job.out_dir).name / "model.zip"
