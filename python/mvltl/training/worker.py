"""Train one segment with SAC: the body of every worker, local or on Ray.

``train_segment(job)`` never raises for a failing run: it returns (and writes to
``<out_dir>/result.json``) a record with ``status`` "ok" or "failed" and the error, so one bad
segment does not take the others down. Files in ``out_dir``:

* ``log.csv``     one row per evaluation: ``steps, wall_s, episodes, train_return,
  eval_success, eval_return, eval_collisions`` (``episodes``: training episodes so far;
  ``train_return``: mean of the last 20 training episodes in the scaled reward SAC sees;
  ``eval_*``: deterministic episodes, unscaled reward);
* ``curve.png``   the learning curve (success rate and return vs steps);
* ``model.zip``   the policy of the best evaluation so far (ties: the later one);
* ``checkpoint.json`` + ``ckpt_<steps>_*``  the last checkpoint (``checkpoint.py``);
* ``snapshots/model_<steps>.zip`` the policy every ``snapshot_every`` steps and at an early
  stop (only when ``snapshot_every`` > 0; for learning curves of a whole chain);
* ``progress.json`` steps done, for the parent's progress bars; ``result.json`` the outcome.

``resume=True`` continues from the last checkpoint: the model, its replay buffer, the step
count and the log up to that step (rows written after it are dropped, as that work is redone).
"""
from __future__ import annotations

import csv
import io
import json
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

from mvltl.atomic import atomic_write, atomic_write_text

from .checkpoint import load_checkpoint, save_checkpoint, save_model
from .tasks import SegmentJob, make_eval_env, make_training_env

__all__ = ["LOG_COLUMNS", "evaluate_policy", "train_segment"]

LOG_COLUMNS = ["steps", "wall_s", "episodes", "train_return", "eval_success", "eval_return", "eval_collisions"]
EVAL_SEED = 10_000
PROGRESS_EVERY = 500


def evaluate_policy(model, env, episodes: int, seed: int = EVAL_SEED) -> dict[str, float]:
    """Deterministic episodes from fixed seeds: success rate (goal reached), mean return, collisions."""
    successes = collisions = 0
    returns = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        total, done, info = 0.0, False, {}
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, r, terminated, truncated, info = env.step(action)
            total += r
            done = terminated or truncated
        successes += bool(info.get("reached"))
        collisions += bool(info.get("collided"))
        returns.append(total)
    return dict(success=successes / episodes, mean_return=float(np.mean(returns)), collisions=collisions)


def _read_log(path: Path, up_to_steps: int | None) -> list[dict]:
    if not path.exists():
        return []
    with path.open() as f:
        rows = [r for r in csv.DictReader(f)]
    if up_to_steps is not None:
        rows = [r for r in rows if int(r["steps"]) <= up_to_steps]
    return rows


def _write_log(path: Path, rows: list[dict]) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=LOG_COLUMNS)
    w.writeheader()
    for r in rows:
        w.writerow({k: r[k] for k in LOG_COLUMNS})
    atomic_write_text(path, buf.getvalue())


def _result(job: SegmentJob, **fields: Any) -> dict:
    out = dict(name=job.name, index=job.index, robot=job.robot, reward=job.reward, out_dir=job.out_dir)
    out.update(fields)
    return out


def train_segment(job: SegmentJob, resume: bool = False) -> dict:
    """Train ``job`` to its step budget (or its target success); returns the result record."""
    out = Path(job.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    try:
        result = _train(job, out, resume, t0)
    except BaseException as e:  # noqa: BLE001 - reported, not raised: the other segments go on
        if isinstance(e, KeyboardInterrupt):
            raise
        result = _result(job, status="failed", error=f"{type(e).__name__}: {e}",
                         traceback=traceback.format_exc(), wall_s=time.monotonic() - t0)
    atomic_write_text(out / "result.json", json.dumps(result, indent=2) + "\n")
    return result


#: Seed offset of each new attempt (a restart after ``restart_after`` steps without success).
RESTART_SEED_STEP = 100_003


def _train(job: SegmentJob, out: Path, resume: bool, t0: float) -> dict:
    """Attempts until one is not restarted: SAC's outcome on a segment depends much on the seed
    (a piece that one seed learns in 10 k steps another does not learn in 30 k), so an attempt
    with no successful evaluation after ``restart_after`` steps starts over with a new seed."""
    record = load_checkpoint(out) if resume else None
    attempt = int(record.get("attempt", 0)) if record else 0
    earlier = list(record.get("earlier_attempts", [])) if record else []
    while True:
        result, restarted = _attempt(job, out, record, attempt, earlier)
        if not restarted:
            return result
        earlier.append(restarted)
        attempt += 1
        record = None


def _sac_class(noise: float):
    """SB3's SAC, or (``noise`` > 0) SAC whose warm-up acts with the env's ``heuristic_action``
    plus Gaussian noise instead of uniform random actions: white noise makes a car dither in
    place, so warm-up transitions never reach a goal and the critic learns nothing to aim for."""
    from stable_baselines3 import SAC

    if noise <= 0:
        return SAC

    class WarmupPriorSAC(SAC):
        def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
            if self.num_timesteps >= learning_starts:
                return super()._sample_action(learning_starts, action_noise, n_envs)
            prior = np.asarray(self.env.env_method("heuristic_action"), dtype=np.float32)
            unscaled = np.clip(prior + np.random.normal(0.0, noise, size=prior.shape), -1.0, 1.0)
            scaled = self.policy.scale_action(unscaled)
            return self.policy.unscale_action(scaled), scaled

    return WarmupPriorSAC


def _attempt(job: SegmentJob, out: Path, record: dict | None, attempt: int, earlier: list):
    """One SAC run; returns (result, None), or (None, summary) when it gives up for a restart."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.monitor import Monitor

    cfg = job.train_config
    SAC = _sac_class(cfg.warmup_prior)
    torch.set_num_threads(cfg.torch_threads)
    env = Monitor(make_training_env(job))
    eval_env = make_eval_env(job)
    log_path = out / "log.csv"
    seed = job.seed + RESTART_SEED_STEP * attempt

    if record is not None:
        model = SAC.load(record["model"], env=env, device="cpu")
        model.load_replay_buffer(record["replay"])
        rows = _read_log(log_path, record["steps"])
        best = float(record.get("best_success", -1.0))
        wall_before = float(record.get("wall_s", 0.0))
    else:
        for stale in list(out.glob("ckpt_*")) + list(out.glob(".*.tmp")) + list(out.glob("snapshots/*")) + [
                out / "checkpoint.json", log_path, out / "model.zip"]:
            stale.unlink(missing_ok=True)
        if job.init_model:  # fine-tuning: the trained policy, an empty buffer, steps from 0
            model = SAC.load(job.init_model, env=env, device="cpu")
            model.set_random_seed(seed)
            model.num_timesteps, model._episode_num = 0, 0
        else:
            model = SAC("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **cfg.sac_kwargs())
        rows, best, wall_before = [], -1.0, 0.0
    start_steps = int(model.num_timesteps)
    clock0 = time.monotonic()

    def wall() -> float:
        return wall_before + time.monotonic() - clock0

    def progress(steps: int, success: float | str | None) -> None:
        # (a resumed run's rows come from log.csv as text: the file holds numbers either way)
        atomic_write_text(out / "progress.json", json.dumps(
            dict(steps=steps, total=cfg.steps, success=None if success is None else float(success),
                 wall_s=wall())) + "\n")

    state = dict(best=best, stopped=bool(record and record.get("stopped")), saved_at=-1, restart=False)

    def evaluate_and_log(model_now, train_return) -> float:
        """One evaluation: a log row, and the model kept when it is the best so far."""
        ev = evaluate_policy(model_now, eval_env, cfg.eval_episodes)
        rows.append(dict(steps=model_now.num_timesteps, wall_s=round(wall(), 3), episodes=model_now._episode_num,
                         train_return=train_return, eval_success=ev["success"],
                         eval_return=round(ev["mean_return"], 6), eval_collisions=ev["collisions"]))
        _write_log(log_path, rows)
        if ev["success"] >= state["best"]:
            state["best"] = ev["success"]
            atomic_write(out / "model.zip", lambda tmp: save_model(model_now, tmp))
        return ev["success"]

    def checkpoint_now(model_now) -> None:
        save_checkpoint(out, model_now, dict(best_success=state["best"], wall_s=wall(), stopped=state["stopped"],
                                             attempt=attempt, earlier_attempts=earlier))
        state["saved_at"] = model_now.num_timesteps

    def snapshot(model_now) -> None:
        path = out / "snapshots" / f"model_{model_now.num_timesteps}.zip"
        path.parent.mkdir(exist_ok=True)
        atomic_write(path, lambda tmp: save_model(model_now, tmp))

    class Hooks(BaseCallback):
        """Evaluations, checkpoints, progress and the early stop, by step count."""

        def _on_step(self) -> bool:
            n = self.model.num_timesteps
            if n % cfg.eval_every == 0 or n == cfg.steps:
                recent = [e["r"] for e in list(self.model.ep_info_buffer)[-20:]]
                success = evaluate_and_log(self.model, round(float(np.mean(recent)), 6) if recent else "")
                if cfg.target_success is not None and success >= cfg.target_success:
                    state["stopped"] = True
            if cfg.snapshot_every and (n % cfg.snapshot_every == 0 or state["stopped"]):
                snapshot(self.model)
            if (cfg.restart_after and n == cfg.restart_after and state["best"] <= 0
                    and attempt + 1 < cfg.attempts):
                state["restart"] = True
                return False
            if n % cfg.checkpoint_every == 0 or state["stopped"]:
                checkpoint_now(self.model)
            if n % PROGRESS_EVERY == 0 or state["stopped"]:
                progress(n, rows[-1]["eval_success"] if rows else None)
            return not state["stopped"]

    remaining = cfg.steps - start_steps
    if remaining > 0 and not state["stopped"]:
        progress(start_steps, rows[-1]["eval_success"] if rows else None)
        model.learn(remaining, callback=Hooks(), reset_num_timesteps=False, progress_bar=False)
    if state["restart"]:
        env.close()
        eval_env.close()
        return None, dict(attempt=attempt, seed=seed, steps=int(model.num_timesteps), wall_s=round(wall(), 3),
                          best_success=state["best"])
    if not rows or int(rows[-1]["steps"]) != model.num_timesteps:   # always end with an evaluation
        evaluate_and_log(model, "")
    if state["saved_at"] != model.num_timesteps:
        checkpoint_now(model)
    if cfg.snapshot_every and not (out / "snapshots" / f"model_{model.num_timesteps}.zip").exists():
        snapshot(model)
    progress(int(model.num_timesteps), rows[-1]["eval_success"])
    env.close()
    eval_env.close()

    from mvltl.plotting import plot_learning_curve

    plot_learning_curve(log_path, out / "curve.png", title=f"{job.name} ({job.robot}, {job.reward})")
    steps_to_90 = next((int(r["steps"]) for r in rows if float(r["eval_success"]) >= 0.9), None)
    wall_to_90 = next((float(r["wall_s"]) for r in rows if float(r["eval_success"]) >= 0.9), None)
    result = _result(job, status="ok", steps=int(model.num_timesteps), resumed_from=start_steps if record else None,
                    attempt=attempt, seed=seed, earlier_attempts=earlier,
                    total_steps=int(model.num_timesteps) + sum(int(e["steps"]) for e in earlier),
                    wall_s=round(wall(), 3), best_success=state["best"],
                    final_success=float(rows[-1]["eval_success"]), steps_to_90=steps_to_90,
                    wall_to_90=wall_to_90, model=str(out / "model.zip"), log=str(log_path),
                    curve=str(out / "curve.png"))
    return result, None


