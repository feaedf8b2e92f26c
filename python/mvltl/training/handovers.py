"""Hand-over fine-tuning: train pieces from the states the chained policy really hands them.

A piece is trained from starts spread around its first waypoint, but in the chain it starts
wherever the previous policy enters its goal ball, with that policy's speed and attitude. When
those states are ones the piece rarely saw, the chain fails although every piece succeeds alone
(the quadrotor, docs/benchmarks.md). ``finetune(policy, train_dir, out_dir)`` (``policy``: the
``mvltl.chain.ChainedPolicy`` loaded from ``train_dir``; this module does not import the chain,
which imports the training package):

1. runs the chained policy ``episodes`` times and records, per piece, the robot's full state at
   every switch to it (``SegmentEnv.handover_state``) and how that piece's run ended;
2. trains further every piece that failed from a recorded hand-over (collision or timeout),
   from its current policy, with a share ``handover_share`` of its training and evaluation
   starts drawn from the recorded states (the rest as before); the other pieces are kept;
3. writes a complete training folder at ``out_dir`` (``mvltl eval`` / ``run`` work on it) with
   ``handovers.json``, what was recorded and done per piece.

Run it again on its own output: the pieces further along the chain are reached only once the
earlier ones hold.
"""
from __future__ import annotations

import dataclasses
import json
import shutil
from collections import defaultdict
from pathlib import Path

__all__ = ["HANDOVERS", "finetune", "record_handovers"]

HANDOVERS = "handovers.json"


def record_handovers(policy, episodes: int, seed: int = 0, progress: bool = True) -> dict:
    """{job key: [(state, outcome), ...]} over ``episodes`` runs of ``policy`` (a ChainedPolicy)."""
    from tqdm import tqdm

    out = defaultdict(list)
    for k in tqdm(range(episodes), desc="hand-overs", unit="episode", disable=not progress):
        episode, _ = policy.run(seed=seed + k)
        for key, state, outcome in episode.handovers:
            out[tuple(key)].append((state, outcome))
    return dict(out)


def finetune(policy, train_dir, out_dir, *, episodes: int = 30, steps: int = 20_000, workers: int = 2,
             backend: str = "process", address: str | None = None, seed: int = 10_000,
             progress: bool = True, trainer: str = "batched", slots: int | None = None) -> dict:
    """Steps 1-3 of the module doc; returns the new ``train.json`` as a dict. ``seed``: of the
    recording episodes (distinct from evaluation seeds 0..) and added to the jobs' seeds;
    ``trainer`` / ``slots``: as ``pool.train_jobs``."""
    from mvltl.atomic import atomic_write_text

    from .config import TrainConfig
    from .manifest import MANIFEST, model_path
    from .plans import PlanTraining, train_plans

    if int(episodes) < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if int(steps) < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    train_dir, out = Path(train_dir), Path(out_dir)
    if out.resolve() == train_dir.resolve():
        raise ValueError(f"{out}: the fine-tuned policies need a folder of their own (not {train_dir})")
    if policy.whole_task:
        raise ValueError(f"{train_dir}: a whole-task policy has no hand-overs to fine-tune on")
    old = json.loads((train_dir / MANIFEST).read_text())
    recorded = record_handovers(policy, episodes, seed, progress)
    out.mkdir(parents=True, exist_ok=True)
    old_results = {r.get("name"): r for r in old.get("results", []) if isinstance(r, dict)}
    jobs, kept, summary = [], {}, []
    for job in policy.jobs:
        states = recorded.get(job.key, [])
        failures = sum(outcome != "reached" for _, outcome in states)
        new = dataclasses.replace(job, out_dir=str((out / Path(job.out_dir).name).resolve()))
        if failures:
            new = dataclasses.replace(new, config=dict(job.config, steps=int(steps)), seed=job.seed + seed,
                                      init_model=str(model_path(train_dir, job).resolve()),
                                      start_states=[state for state, _ in states])
        else:  # never handed over, or always succeeded from its hand-overs: kept as it is
            Path(new.out_dir).mkdir(parents=True, exist_ok=True)
            for name in ("model.zip", "log.csv", "curve.png", "result.json"):
                src = model_path(train_dir, job).parent / name
                if src.exists():
                    shutil.copy2(src, Path(new.out_dir) / name)
            kept[new.key] = dict(old_results.get(job.name, {"name": job.name, "status": "ok"}),
                                 out_dir=new.out_dir, model=str(Path(new.out_dir) / "model.zip"))
        jobs.append(new)
        summary.append(dict(name=job.name, handovers=len(states), failures=failures, finetuned=bool(failures)))
    atomic_write_text(out / HANDOVERS, json.dumps(dict(source=str(train_dir.resolve()), episodes=episodes,
                                                       seed=seed, steps=steps, pieces=summary), indent=1) + "\n")
    request = PlanTraining(policy.plan, None, old["robot"], old["reward"], TrainConfig.from_dict(old.get("config", {})),
                           out, laps=old.get("laps", 1), jobs=jobs, kept=kept,
                           extra=dict(finetuned_from=str(train_dir.resolve()),
                                      **{k: old[k] for k in ("plan_check_skipped",) if k in old}))
    return train_plans([request], workers=workers, backend=backend, address=address, progress=progress,
                       trainer=trainer, slots=slots)[0]
