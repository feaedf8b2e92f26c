"""Train one segment with SAC: the body of every worker, local or on Ray (``--trainer sb3``, the
reference).

``train_segment(job)`` never raises for a failing run: it returns (and writes to
``<out_dir>/result.json``) a record with ``status`` "ok" or "failed" and the error, so one bad
segment does not take the others down. SB3's ``learn`` owns the loop; after each of its steps a
callback runs the piece's sequence (``run.PieceRun.after_step``; run.py lists the files it writes).
``resume=True`` continues from the last checkpoint: the model, its replay buffer, the step count
and the log up to that step.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Iterable

import numpy as np

from .checkpoint import save_checkpoint, save_model
from .run import (PieceRun, PieceTrainer, StepOutcome, failure_record, residual_spread, resume_record, warmup_action,
                  write_result)
from .tasks import SegmentJob, make_eval_env, make_training_env

__all__ = ["train_segment"]

TRAINER = "sb3"


def train_segment(job: SegmentJob, resume: bool = False) -> dict:
    """Train ``job`` to its step budget (or its target success); returns the result record."""
    out = Path(job.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    try:
        result = _train(job, out, resume)
    except BaseException as e:  # noqa: BLE001 - reported, not raised: the other segments go on
        if isinstance(e, KeyboardInterrupt):
            raise
        result = failure_record(job, e, time.monotonic() - t0)
    write_result(out, result)
    return result


def _train(job: SegmentJob, out: Path, resume: bool) -> dict:
    """Attempts until one is not restarted: SAC's outcome on a segment depends much on the seed
    (a piece that one seed learns in 10 k steps another does not learn in 30 k), so an attempt
    with no successful evaluation after ``restart_after`` steps starts over with a new seed."""
    record = resume_record(out, TRAINER) if resume else None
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


class SB3Piece(PieceTrainer):
    """One SB3 ``SAC`` as its piece's run sees it."""

    name = TRAINER

    def __init__(self, model, eval_env, out: Path):
        self.model, self.eval_env, self.out = model, eval_env, out

    def actor(self):
        return self.model

    def episodes(self) -> int:
        return self.model._episode_num

    def episode_returns(self) -> Iterable[float]:
        return [e["r"] for e in self.model.ep_info_buffer]

    def learner_scalars(self) -> dict[str, float]:
        return _sb3_learner_scalars(self.model)

    def save_model(self, path: str) -> None:
        save_model(self.model, path)

    def save_checkpoint(self, state: dict) -> None:
        save_checkpoint(self.out, self.model, state)


def _run_hooks(run: PieceRun, trainer: SB3Piece):
    """The callback that runs ``run``'s sequence after each of SB3's steps; ``restart`` tells
    whether it ended SB3's loop for a restart."""
    from stable_baselines3.common.callbacks import BaseCallback

    class RunHooks(BaseCallback):
        restart = False

        def _on_step(self) -> bool:
            outcome = run.after_step(self.model.num_timesteps, trainer)
            self.restart = outcome is StepOutcome.RESTART
            # At the budget SB3's loop ends by itself, after that step's gradient updates.
            return outcome in (StepOutcome.GO_ON, StepOutcome.BUDGET_SPENT)

    return RunHooks()


def _model(job: SegmentJob, env, record: dict | None, seed: int):
    """The SAC to train: the checkpoint's (with its replay buffer), the fine-tuned policy's
    (``job.init_model``: an empty buffer, steps from 0), or a new one."""
    cfg = job.train_config
    SAC = _sac_class(cfg)
    if record is not None:
        model = SAC.load(record["model"], env=env, device="cpu")
        model.load_replay_buffer(record["replay"])
    elif job.init_model:
        model = SAC.load(job.init_model, env=env, device="cpu")
        model.set_random_seed(seed)
        model.num_timesteps, model._episode_num = 0, 0
    else:
        model = SAC("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **cfg.sac_kwargs(job.robot))
        if cfg.residual:
            _residual_init_sb3(model, residual_spread(cfg))
    return model


def _attempt(job: SegmentJob, out: Path, record: dict | None, attempt: int, earlier: list):
    """One SAC run; returns (result, None), or (None, summary) when it gives up for a restart."""
    import torch
    from stable_baselines3.common.monitor import Monitor

    cfg = job.train_config
    if cfg.prior_imitation or cfg.critic_warmup:
        raise ValueError(f"{job.name}: prior_imitation / critic_warmup are features of the batched trainer "
                         f"(use --trainer batched, or set them to 0)")
    torch.set_num_threads(cfg.torch_threads)
    env = Monitor(make_training_env(job))
    eval_env = make_eval_env(job)
    try:
        run = PieceRun(job, out, record, attempt, earlier)
        model = _model(job, env, record, run.seed)
        trainer = SB3Piece(model, eval_env, out)
        start_steps = int(model.num_timesteps)
        hooks = _run_hooks(run, trainer)
        if run.begin(start_steps):
            model.learn(cfg.steps - start_steps, callback=hooks, reset_num_timesteps=False, progress_bar=False)
        if hooks.restart:
            return None, run.restart_summary(model.num_timesteps)
        return run.finish(model.num_timesteps, start_steps, trainer), None
    finally:
        env.close()
        eval_env.close()
