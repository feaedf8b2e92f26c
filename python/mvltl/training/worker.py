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

from .board import open_board
from .checkpoint import load_checkpoint, save_checkpoint, save_model
from .tasks import SegmentJob, make_eval_env, make_training_env

__all__ = ["LOG_COLUMNS", "evaluate_policy", "train_segment"]

LOG_COLUMNS = ["steps", "wall_s", "episodes", "train_return", "eval_success", "eval_return", "eval_collisions"]
#: First reset seed of the periodic evaluations, and of the held-out episodes that choose the
#: kept policy at the end (``heldout_choice``): the two sets of starts never meet.
EVAL_SEED = 10_000
HELDOUT_SEED = 20_000
PROGRESS_EVERY = 500


class ZeroActor:
    """The deterministic policy that adds nothing: in a residual env (``make_eval_env(job,
    prior=True)``) the env's path-following prior drives alone."""

    def __init__(self, act_dim: int):
        self.act_dim = int(act_dim)

    def predict(self, obs, deterministic: bool = True, **_):
        return np.zeros(self.act_dim, np.float32), None


def residual_spread(cfg) -> float:
    """The residual actor's initial spread (std before the tanh): the warm-up's noise."""
    return float(cfg.warmup_prior) if cfg.warmup_prior > 0 else 0.3


def warmup_action(env, cfg, rng: np.random.Generator) -> np.ndarray:
    """A warm-up action (before SAC's first update): around the prior, N(0, warmup_prior^2) per
    component (residual: that noise is the action, the env adds the prior; else the env's
    ``heuristic_action`` plus it), or uniform random with ``warmup_prior`` 0 (SB3's warm-up)."""
    shape = env.action_space.shape
    noise = cfg.warmup_prior
    if noise <= 0:
        return rng.uniform(-1.0, 1.0, size=shape).astype(np.float32)
    base = np.zeros(shape, np.float32) if cfg.residual else np.asarray(env.heuristic_action(), np.float32)
    return np.clip(base + rng.normal(0.0, noise, size=shape), -1.0, 1.0).astype(np.float32)


def heldout_choice(job: SegmentJob, run: "PieceRun", env, final_actor, save_final) -> dict:
    """Model selection on held-out starts: the best-evaluated policy (``model.zip``) and the
    final one each run ``heldout_episodes`` episodes from seeds ``HELDOUT_SEED..`` (starts no
    periodic evaluation used); the final one replaces ``model.zip`` when it does at least as
    well there (``save_final(path)`` writes it). The prior alone runs the same starts. Returns
    the result fields (none when ``heldout_episodes`` is 0)."""
    from stable_baselines3 import SAC

    from .batched import NumpyActor

    n = job.train_config.heldout_episodes
    if not n or not (run.out / "model.zip").exists():
        return {}
    final = evaluate_policy(final_actor, env, n, seed=HELDOUT_SEED)
    best_step = run.best_step()
    if best_step is not None and best_step == int(run.rows[-1]["steps"]):
        best, kept = final, "final"                # the best evaluation was the last one
    else:
        best = evaluate_policy(NumpyActor.from_sb3(SAC.load(str(run.out / "model.zip"), device="cpu")), env, n,
                               seed=HELDOUT_SEED)
        kept = "final" if final["success"] >= best["success"] else "best"
        if kept == "final":
            atomic_write(run.out / "model.zip", save_final)
    prior_env = make_eval_env(job, prior=True)
    try:
        prior = evaluate_policy(ZeroActor(prior_env.action_space.shape[0]), prior_env, n, seed=HELDOUT_SEED)
    finally:
        prior_env.close()
    chosen = final if kept == "final" else best
    return dict(heldout=dict(episodes=n, seed=HELDOUT_SEED, kept=kept, success=chosen["success"],
                             collisions=chosen["collisions"], best_success=best["success"],
                             final_success=final["success"], prior_success=prior["success"],
                             prior_collisions=prior["collisions"]))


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


def _sac_class(cfg):
    """SB3's SAC, or (``warmup_prior`` > 0) SAC whose warm-up acts around the env's prior
    (``warmup_action``) instead of uniformly at random: white noise makes a car dither in
    place, so warm-up transitions never reach a goal and the critic learns nothing to aim for."""
    from stable_baselines3 import SAC

    if cfg.warmup_prior <= 0:
        return SAC

    class WarmupPriorSAC(SAC):
        def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
            if self.num_timesteps >= learning_starts:
                return super()._sample_action(learning_starts, action_noise, n_envs)
            env = self.env.envs[0].unwrapped
            unscaled = warmup_action(env, cfg, np.random.default_rng(np.random.randint(2**31)))[None, :]
            scaled = self.policy.scale_action(unscaled)
            return self.policy.unscale_action(scaled), scaled

    return WarmupPriorSAC


def _residual_init_sb3(model, spread: float) -> None:
    """``BatchedSAC.residual_init`` for an SB3 ``SAC``."""
    import math

    import torch

    with torch.no_grad():
        model.actor.mu.weight.zero_()
        model.actor.mu.bias.zero_()
        model.actor.log_std.weight.zero_()
        model.actor.log_std.bias.fill_(math.log(spread))


def _sb3_learner_scalars(model) -> dict[str, float]:
    """The entropy coefficient and losses SB3 recorded at its last gradient step (its logger
    keeps them until it dumps; none before the first update)."""
    seen = getattr(model.logger, "name_to_value", {}) if getattr(model, "_logger", None) is not None else {}
    return {k.split("/", 1)[1]: float(seen[k]) for k in ("train/ent_coef", "train/actor_loss", "train/critic_loss")
            if k in seen}


class PieceRun:
    """The bookkeeping of one attempt of one piece, shared by both trainers (this module's SB3
    path and ``group.py``'s batched one): the log rows, the best evaluation (``model.zip``),
    progress, snapshots, the restart rule, the wall clock and the final result record.

    ``record``: the checkpoint record to resume from (rows after its step are dropped), or None
    for a fresh attempt (the folder's stale log, model, checkpoint and snapshots are removed).
    """

    def __init__(self, job: SegmentJob, out: Path, record: dict | None, attempt: int, earlier: list):
        self.job, self.out, self.cfg = job, out, job.train_config
        self.attempt, self.earlier = attempt, earlier
        self.seed = job.seed + RESTART_SEED_STEP * attempt
        self.log_path = out / "log.csv"
        if record is not None:
            self.rows = _read_log(self.log_path, record["steps"])
            self.best = float(record.get("best_success", -1.0))
            self.wall_before = float(record.get("wall_s", 0.0))
            self.stopped = bool(record.get("stopped"))
        else:
            for stale in list(out.glob("ckpt_*")) + list(out.glob(".*.tmp")) + list(out.glob("snapshots/*")) + [
                    out / "checkpoint.json", self.log_path, out / "model.zip"]:
                stale.unlink(missing_ok=True)
            self.rows, self.best, self.wall_before, self.stopped = [], -1.0, 0.0, False
        self.resumed = record is not None
        self.saved_at = -1
        self.clock0 = time.monotonic()
        # (the checkpoint at step S follows S's evaluation: events from S + 1 on are redone)
        self.board = open_board(self.cfg.tensorboard, out, attempt, int(record["steps"]) + 1 if record else 0)

    def wall(self) -> float:
        return self.wall_before + time.monotonic() - self.clock0

    def last_success(self) -> float | None:
        # (a resumed run's rows come from log.csv as text: progress.json holds a number either way)
        return float(self.rows[-1]["eval_success"]) if self.rows else None

    def progress(self, steps: int) -> None:
        """``progress.json``: the parent's bars show each piece's own rate from its ``wall_s``."""
        atomic_write_text(self.out / "progress.json", json.dumps(
            dict(steps=steps, total=self.cfg.steps, success=self.last_success(), wall_s=self.wall())) + "\n")

    def evaluated(self, steps: int, episodes: int, train_return, ev: dict, save_model,
                  learner: dict[str, float] | None = None) -> float:
        """Log one evaluation (``log.csv``, and TensorBoard with the trainer's ``learner``
        scalars when on); ``save_model(path)`` writes the policy when it is the best so far
        (ties: the later one). Marks the run stopped at ``target_success``, or on a plateau
        (``_plateaued``)."""
        self.rows.append(dict(steps=steps, wall_s=round(self.wall(), 3), episodes=episodes,
                              train_return=train_return, eval_success=ev["success"],
                              eval_return=round(ev["mean_return"], 6), eval_collisions=ev["collisions"]))
        _write_log(self.log_path, self.rows)
        if self.board is not None:
            self.board.evaluation(self.rows[-1], learner or {})
        if ev["success"] >= self.best:
            self.best = ev["success"]
            atomic_write(self.out / "model.zip", save_model)
        if self.cfg.target_success is not None and (ev["success"] >= self.cfg.target_success or self._plateaued()):
            self.stopped = True
        return ev["success"]

    def best_step(self) -> int | None:
        """The step of the evaluation ``model.zip`` holds (the best; ties: the later)."""
        steps = [int(r["steps"]) for r in self.rows if float(r["eval_success"]) >= self.best]
        return steps[-1] if steps else None

    def _plateaued(self) -> bool:
        """The best evaluation is at least ``plateau_success`` and the last ``plateau_evals``
        evaluations stayed below it (TrainConfig)."""
        cfg = self.cfg
        if not cfg.plateau_evals or self.best < cfg.plateau_success or len(self.rows) <= cfg.plateau_evals:
            return False
        return all(float(r["eval_success"]) < self.best for r in self.rows[-cfg.plateau_evals:])

    def eval_due(self, steps: int) -> bool:
        return steps % self.cfg.eval_every == 0 or steps == self.cfg.steps

    def snapshot_path(self, steps: int, final: bool = False) -> Path | None:
        """Where the snapshot at ``steps`` goes when one is due (None: not due); the final
        policy always gets one (when snapshots are on)."""
        if not self.cfg.snapshot_every or not (steps % self.cfg.snapshot_every == 0 or self.stopped or final):
            return None
        path = self.out / "snapshots" / f"model_{steps}.zip"
        path.parent.mkdir(exist_ok=True)
        return path

    def restart_due(self, steps: int) -> bool:
        """No successful evaluation after ``restart_after`` steps, and attempts left."""
        cfg = self.cfg
        return bool(cfg.restart_after and steps == cfg.restart_after and self.best <= 0
                    and self.attempt + 1 < cfg.attempts)

    def checkpoint_due(self, steps: int) -> bool:
        return steps % self.cfg.checkpoint_every == 0 or self.stopped

    def checkpoint_state(self) -> dict:
        return dict(best_success=self.best, wall_s=self.wall(), stopped=self.stopped, attempt=self.attempt,
                    earlier_attempts=self.earlier)

    def close(self) -> None:
        """The attempt is over (done, restarted or released): close its TensorBoard run."""
        if self.board is not None:
            self.board.close()
            self.board = None

    def restart_summary(self, steps: int) -> dict:
        self.close()
        return dict(attempt=self.attempt, seed=self.seed, steps=int(steps), wall_s=round(self.wall(), 3),
                    best_success=self.best)

    def result(self, steps: int, start_steps: int, **extra: Any) -> dict:
        """The curve and the ``ok`` result record, after the final evaluation and checkpoint."""
        from mvltl.plotting import plot_learning_curve

        job, rows = self.job, self.rows
        self.close()
        plot_learning_curve(self.log_path, self.out / "curve.png", title=f"{job.name} ({job.robot}, {job.reward})")
        steps_to_90 = next((int(r["steps"]) for r in rows if float(r["eval_success"]) >= 0.9), None)
        wall_to_90 = next((float(r["wall_s"]) for r in rows if float(r["eval_success"]) >= 0.9), None)
        return _result(job, status="ok", steps=int(steps), resumed_from=start_steps if self.resumed else None,
                       attempt=self.attempt, seed=self.seed, earlier_attempts=self.earlier,
                       total_steps=int(steps) + sum(int(e["steps"]) for e in self.earlier),
                       wall_s=round(self.wall(), 3), best_success=self.best,
                       final_success=float(rows[-1]["eval_success"]), steps_to_90=steps_to_90,
                       wall_to_90=wall_to_90, model=str(self.out / "model.zip"), log=str(self.log_path),
                       curve=str(self.out / "curve.png"), **extra)


def _attempt(job: SegmentJob, out: Path, record: dict | None, attempt: int, earlier: list):
    """One SAC run; returns (result, None), or (None, summary) when it gives up for a restart."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.monitor import Monitor

    cfg = job.train_config
    if cfg.prior_imitation or cfg.critic_warmup:
        raise ValueError(f"{job.name}: prior_imitation / critic_warmup are features of the batched trainer "
                         f"(use --trainer batched, or set them to 0)")
    SAC = _sac_class(cfg)
    torch.set_num_threads(cfg.torch_threads)
    env = Monitor(make_training_env(job))
    eval_env = make_eval_env(job)
    run = PieceRun(job, out, record, attempt, earlier)
    seed = run.seed

    if record is not None:
        if record.get("trainer", "sb3") != "sb3":
            raise ValueError(f"{out}: the checkpoint was written by the {record['trainer']} trainer; "
                             f"resume with --trainer {record['trainer']}")
        model = SAC.load(record["model"], env=env, device="cpu")
        model.load_replay_buffer(record["replay"])
    elif job.init_model:  # fine-tuning: the trained policy, an empty buffer, steps from 0
        model = SAC.load(job.init_model, env=env, device="cpu")
        model.set_random_seed(seed)
        model.num_timesteps, model._episode_num = 0, 0
    else:
        model = SAC("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **cfg.sac_kwargs(job.robot))
        if cfg.residual:
            _residual_init_sb3(model, residual_spread(cfg))
    start_steps = int(model.num_timesteps)
    state = dict(restart=False)

    def evaluate_and_log(model_now, train_return) -> float:
        ev = evaluate_policy(model_now, eval_env, cfg.eval_episodes)
        return run.evaluated(model_now.num_timesteps, model_now._episode_num, train_return, ev,
                             lambda tmp: save_model(model_now, tmp), learner=_sb3_learner_scalars(model_now))

    def checkpoint_now(model_now) -> None:
        save_checkpoint(out, model_now, dict(run.checkpoint_state(), trainer="sb3"))
        run.saved_at = model_now.num_timesteps

    class Hooks(BaseCallback):
        """Evaluations, checkpoints, progress and the early stop, by step count."""

        def _on_step(self) -> bool:
            n = self.model.num_timesteps
            if run.eval_due(n):
                recent = [e["r"] for e in list(self.model.ep_info_buffer)[-20:]]
                evaluate_and_log(self.model, round(float(np.mean(recent)), 6) if recent else "")
            snap = run.snapshot_path(n)
            if snap is not None:
                atomic_write(snap, lambda tmp: save_model(self.model, tmp))
            if run.restart_due(n):
                state["restart"] = True
                return False
            if run.checkpoint_due(n):
                checkpoint_now(self.model)
            if n % PROGRESS_EVERY == 0 or run.stopped:
                run.progress(n)
            return not run.stopped

    remaining = cfg.steps - start_steps
    if remaining > 0 and not run.stopped:
        run.progress(start_steps)
        model.learn(remaining, callback=Hooks(), reset_num_timesteps=False, progress_bar=False)
    if state["restart"]:
        env.close()
        eval_env.close()
        return None, run.restart_summary(model.num_timesteps)
    if not run.rows or int(run.rows[-1]["steps"]) != model.num_timesteps:   # always end with an evaluation
        evaluate_and_log(model, "")
    if run.saved_at != model.num_timesteps:
        checkpoint_now(model)
    snap = run.snapshot_path(model.num_timesteps, final=True)
    if snap is not None and not snap.exists():
        atomic_write(snap, lambda tmp: save_model(model, tmp))
    heldout = heldout_choice(job, run, eval_env, model, lambda tmp: save_model(model, tmp))
    run.progress(int(model.num_timesteps))
    env.close()
    eval_env.close()
    return run.result(model.num_timesteps, start_steps, trainer="sb3", **heldout), None
