"""``train.json``: what a training folder holds, written by ``mvltl train`` (and the experiments'
runs) and read by ``ChainedPolicy.load``: the jobs (``SegmentJob`` fields), their results, the
config and how they were trained.

A training folder is self-contained and relocatable: the paths in ``train.json`` that
point into the folder (each job's ``out_dir``, each result's ``out_dir``, ``model``, ``log`` and
``curve``) are written relative to it, and ``read_manifest`` resolves them against the folder it
reads, so a copied or moved folder runs its own models. Paths outside the folder (a fine-tuned
job's ``init_model``) stay absolute. Folders written before relative paths hold absolute ones;
``read_manifest`` maps those into the folder it reads as well.

The jobs' spec and plan (``spec_json``, ``plan_json``: the same texts for every job of a folder)
are written once, in the top-level lists ``specs`` and ``plans``, each job naming its own by
``spec_ref`` / ``plan_ref`` (a 13-piece demo's train.json was 258 KB of copies before);
``read_manifest`` puts the texts back into the jobs, and reads older files that hold them inline."""
from __future__ import annotations

import json
import os
from pathlib import Path

__all__ = ["MANIFEST", "model_path", "read_manifest", "write_manifest"]

MANIFEST = "train.json"

#: result keys that name files or folders of a job
_RESULT_PATHS = ("out_dir", "model", "log", "curve")


def write_manifest(out_dir: str | Path, entries: list[dict], results: list[dict], *, robot: str, reward: str,
                   laps: int, backend: str, workers: int, wall_s: float, config: dict, **extra) -> dict:
    """Write ``<out_dir>/train.json`` atomically and return its content as ``read_manifest``
    would (paths resolved). ``entries``: one ``{"job": asdict(job)}`` per job, ``results`` their
    result records (same order); ``extra`` keys are added at the end."""
    from mvltl.atomic import atomic_write_text

    folder = Path(out_dir).resolve()
    entries = [dict(e, job=_map_paths(e["job"], ("out_dir", "init_model"), lambda p: _relative(p, folder)))
               for e in entries]
    results = [_map_paths(r, _RESULT_PATHS, lambda p: _relative(p, folder)) if isinstance(r, dict) else r
               for r in results]
    texts: dict[str, list[str]] = {key: [] for key in _SHARED}
    for e in entries:
        e["job"] = _shared_out(e["job"], texts)
    manifest = dict(robot=robot, reward=reward, laps=laps, backend=backend, workers=workers,
                    wall_s=round(float(wall_s), 3), config=config, jobs=entries, results=results,
                    **{_SHARED[key][1]: texts[key] for key in _SHARED}, **extra)
    atomic_write_text(folder / MANIFEST, json.dumps(manifest, indent=1) + "\n")
    return resolve_manifest(manifest, folder)


#: a job's texts written once per train.json: job key -> (its reference key, the top-level list)
_SHARED = {"spec_json": ("spec_ref", "specs"), "plan_json": ("plan_ref", "plans")}


def _shared_out(job: dict, texts: dict[str, list[str]]) -> dict:
    """The job with its spec and plan texts replaced by their index in ``texts`` (added there)."""
    job = dict(job)
    for key, (ref, _) in _SHARED.items():
        if isinstance(job.get(key), str):
            known = texts[key]
            text = job.pop(key)
            if text not in known:
                known.append(text)
            job[ref] = known.index(text)
    return job


def _shared_in(job: dict, manifest: dict) -> dict:
    """The job with its spec and plan texts back (a malformed reference is left for the reader
    of the job to report as a missing field)."""
    job = dict(job)
    for key, (ref, table) in _SHARED.items():
        if ref in job:
            index, known = job.pop(ref), manifest.get(table)
            if isinstance(index, int) and isinstance(known, list) and 0 <= index < len(known):
                job[key] = known[index]
    return job


def read_manifest(folder: str | Path) -> dict:
    """``<folder>/train.json`` with its paths resolved against ``folder`` (the folder's own
    files, wherever it was trained). Raises OSError / ``json.JSONDecodeError`` as reading does,
    ValueError when it is not a JSON object."""
    folder = Path(folder)
    manifest = json.loads((folder / MANIFEST).read_text())
    if not isinstance(manifest, dict):
        raise ValueError(f"{folder / MANIFEST}: expected a JSON object, got {type(manifest).__name__}")
    return resolve_manifest(manifest, folder.resolve())


def resolve_manifest(manifest: dict, folder: Path) -> dict:
    """A copy of ``manifest`` whose folder paths are absolute, under ``folder``."""
    out = {k: v for k, v in manifest.items() if k not in ("specs", "plans")}
    jobs = []
    for e in manifest.get("jobs", []):
        if isinstance(e, dict) and isinstance(e.get("job"), dict):
            e = dict(e, job=_shared_in(e["job"], manifest))
            e["job"] = _map_paths(e["job"], ("out_dir",), lambda p: _job_dir(p, folder))
            e["job"] = _map_paths(e["job"], ("init_model",), lambda p: str(folder / p))
        jobs.append(e)
    out["jobs"] = jobs
    out["results"] = [_map_paths(r, _RESULT_PATHS, lambda p: _result_path(p, folder)) if isinstance(r, dict) else r
                      for r in manifest.get("results", [])]
    return out


def _map_paths(record: dict, keys, change) -> dict:
    out = dict(record)
    for key in keys:
        if isinstance(out.get(key), str) and out[key]:
            out[key] = change(out[key])
    return out


def _relative(path: str, folder: Path) -> str:
    p = Path(path)
    if not p.is_absolute() or not p.resolve().is_relative_to(folder):
        return path
    return Path(os.path.relpath(p.resolve(), folder)).as_posix()


def _job_dir(path: str, folder: Path) -> str:
    # A job's folder is always a child of the training folder: an absolute one (an older
    # train.json) is the child of that name in the folder read.
    p = Path(path)
    return str(folder / (p.name if p.is_absolute() else p))


def _result_path(path: str, folder: Path) -> str:
    p = Path(path)
    if not p.is_absolute():
        return str(folder / p)
    # older train.json: <training folder>/<job>/<file> or <training folder>/<job>
    return str(folder / p.parent.name / p.name) if p.suffix else str(folder / p.name)


def model_path(train_dir: str | Path, job) -> Path:
    """Where ``job``'s ``model.zip`` is: in the job's sub-folder of ``train_dir`` (a training
    folder is self-contained: a copy runs its own models, never the original's)."""
    return Path(train_dir).resolve() / Path(job.out_dir).name / "model.zip"
