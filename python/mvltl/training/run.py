"""One attempt at one piece, whichever trainer learns it: ``PieceRun`` owns the sequence and the
files, a ``PieceTrainer`` fills in the learner (``worker.py``: one SB3 ``SAC``; ``group.py``: one
slot of the batched SAC).

After every environment step (``PieceRun.after_step``): an evaluation when due, a snapshot when
due, the restart rule, a checkpoint when due, progress. At the end (``PieceRun.finish``): a final
evaluation unless the last one was at the last step, a final checkpoint and snapshot, the
held-out choice between the best and the final policy, progress, the curve and the result
record. Files in a piece's folder:

* ``log.csv``     one row per evaluation: ``steps, wall_s, episodes, train_return,
  eval_success, eval_return, eval_collisions`` (``episodes``: training episodes so far;
  ``train_return``: mean of the last ``RETURN_WINDOW`` training episodes in the scaled reward
  SAC sees; ``eval_*``: deterministic episodes, unscaled reward);
* ``curve.png``   the learning curve (success rate and return vs steps);
* ``model.zip``   the policy of the best evaluation so far (ties: the later one);
* ``checkpoint.json`` + ``ckpt_<steps>_*``  the last checkpoint (``checkpoint.py``);
* ``snapshots/model_<steps>.zip`` the policy every ``snapshot_every`` steps and at an early
  stop (only when ``snapshot_every`` > 0; for learning curves of a whole chain);
* ``progress.json`` steps done, for the parent's progress bars; ``result.json`` the outcome.

A resumed run continues from the last checkpoint's record: the log up to that step (rows
written after it are dropped, as that work is redone).
"""
from __future__ import annotations

import abc
import csv
import enum
import io
import json
import time
import traceback
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from mvltl.atomic import atomic_write, atomic_write_text

from .board import open_board
from .checkpoint import load_checkpoint
from .tasks import SegmentJob, make_eval_env

__all__ = ["EVAL_SEED", "HELDOUT_SEED", "LOG_COLUMNS", "PieceRun", "PieceTrainer", "StepOutcome", "ZeroActor",
           "evaluate_policy", "failure_record", "resume_record", "result_record", "warmup_action",
           "write_result"]

LOG_COLUMNS = ["steps", "wall_s", "episodes", "train_return", "eval_success", "eval_return", "eval_collisions"]
#: First reset seed of the periodic evaluations, and of the held-out episodes that choose the
#: kept policy at the end (``PieceRun.heldout_choice``): the two sets of starts never meet.
EVAL_SEED = 10_000
HELDOUT_SEED = 20_000
PROGRESS_EVERY = 500
#: Training episodes whose mean return is ``log.csv``'s ``train_return``.
RETURN_WINDOW = 20
#: Seed offset of each new attempt (a restart after ``restart_after`` steps without success).
RESTART_SEED_STEP = 100_003


# ---------------------------------------------------------------- what both trainers share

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


def mean_recent_return(returns: Iterable[float]) -> float | str:
    """``log.csv``'s ``train_return``: the mean of the last ``RETURN_WINDOW`` episodes' returns
    ("" before the first episode ends)."""
    recent = list(returns)[-RETURN_WINDOW:]
    return round(float(np.mean(recent)), 6) if recent else ""


def resume_record(out: Path, trainer: str) -> dict | None:
    """The last checkpoint's record in ``out`` (None: none), refused when another trainer wrote
    it: the two trainers' checkpoint files hold different things."""
    record = load_checkpoint(out)
    written_by = record.get("trainer", "sb3") if record is not None else trainer
    if written_by != trainer:
        raise ValueError(f"{out}: the checkpoint was written by the {written_by} trainer; "
                         f"resume with --trainer {written_by}")
    return record


def result_record(job: SegmentJob, **fields: Any) -> dict:
    """``result.json``: the job's names, then ``fields``."""
    out = dict(name=job.name, index=job.index, robot=job.robot, reward=job.reward, out_dir=job.out_dir)
    out.update(fields)
    return out


def failure_record(job: SegmentJob, error: BaseException, wall_s: float) -> dict:
    """The ``failed`` result record of ``error`` (call it where the error is handled: it reads
    the traceback being handled)."""
    return result_record(job, status="failed", error=f"{type(error).__name__}: {error}",
                         traceback=traceback.format_exc(), wall_s=wall_s)


def write_result(out: Path, result: dict) -> None:
    atomic_write_text(out / "result.json", json.dumps(result, indent=2) + "\n")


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


# ---------------------------------------------------------------- the trainer's side

class PieceTrainer(abc.ABC):
    """What ``PieceRun`` asks of the learner of its piece, always at the run's current step."""

    #: ``checkpoint.json``'s and ``result.json``'s ``trainer``.
    name: str
    #: The env of the deterministic evaluations, periodic and held-out.
    eval_env: Any

    @abc.abstractmethod
    def actor(self):
        """The current deterministic policy (``predict(obs, deterministic=True)``)."""

    @abc.abstractmethod
    def episodes(self) -> int:
        """Training episodes finished so far."""

    @abc.abstractmethod
    def episode_returns(self) -> Iterable[float]:
        """Returns of the last training episodes, oldest first (at least ``RETURN_WINDOW``)."""

    @abc.abstractmethod
    def learner_scalars(self) -> dict[str, float]:
        """Entropy coefficient and losses of the last gradient step, under SB3's names ({}: none yet)."""

    @abc.abstractmethod
    def save_model(self, path: str) -> None:
        """The current policy as an SB3 ``SAC`` file at exactly ``path``."""

    @abc.abstractmethod
    def save_checkpoint(self, state: dict) -> None:
        """A checkpoint of the learner (``checkpoint.py``), ``state`` into ``checkpoint.json``."""


class StepOutcome(enum.Enum):
    """What ``PieceRun.after_step`` tells the trainer's loop."""

    GO_ON = "go on"
    #: No success after ``restart_after`` steps: the attempt gives up (``restart_summary``).
    RESTART = "restart"
    #: ``target_success`` or a plateau reached: finish now.
    STOP_EARLY = "stop early"
    #: The step budget is spent: finish once the trainer's own loop has ended.
    BUDGET_SPENT = "budget spent"


# ---------------------------------------------------------------- the run

class PieceRun:
    """One attempt of one piece: the sequence of its steps and its end, and the bookkeeping
    (log rows, the best evaluation in ``model.zip``, progress, snapshots, the restart rule, the
    wall clock and the result record).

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

    # ------------------------------------------------------------ the sequence
    def begin(self, steps: int) -> bool:
        """Whether steps are left to train from ``steps`` (a resumed run may have stopped early
        or spent its budget: then only ``finish`` is left); first progress when there are."""
        if self.stopped or steps >= self.cfg.steps:
            return False
        self.progress(steps)
        return True

    def after_step(self, steps: int, trainer: PieceTrainer) -> StepOutcome:
        """Everything due at the trainer's new step count ``steps``, in this order: evaluation,
        snapshot, the restart rule (nothing else happens on a restart), checkpoint, progress."""
        if self._eval_due(steps):
            self.evaluate(steps, trainer, mean_recent_return(trainer.episode_returns()))
        self.snapshot(steps, trainer)
        if self._restart_due(steps):
            return StepOutcome.RESTART
        if self._checkpoint_due(steps):
            self.checkpoint(steps, trainer)
        if steps % PROGRESS_EVERY == 0 or self.stopped:
            self.progress(steps)
        if self.stopped:
            return StepOutcome.STOP_EARLY
        return StepOutcome.BUDGET_SPENT if steps >= self.cfg.steps else StepOutcome.GO_ON

    def finish(self, steps: int, start_steps: int, trainer: PieceTrainer) -> dict:
        """The end of a run that was not restarted: a final evaluation and checkpoint unless
        they are at ``steps`` already, the final snapshot, the held-out choice, progress, the
        curve; returns the ``ok`` result record."""
        if not self.rows or int(self.rows[-1]["steps"]) != steps:   # always end with an evaluation
            self.evaluate(steps, trainer, "")
        if self.saved_at != steps:
            self.checkpoint(steps, trainer)
        self.snapshot(steps, trainer, final=True)
        heldout = self.heldout_choice(trainer)
        self.progress(steps)
        return self.result(steps, start_steps, trainer=trainer.name, **heldout)

    def release(self, steps: int, trainer: PieceTrainer) -> None:
        """Hand the piece over to another process: a checkpoint at ``steps`` (unless the last
        one is there) to resume from, progress, the TensorBoard run closed."""
        if self.saved_at != steps:
            self.checkpoint(steps, trainer)
        self.progress(steps)
        self.close()

    # ------------------------------------------------------------ its steps
    def evaluate(self, steps: int, trainer: PieceTrainer, train_return: float | str) -> None:
        """Deterministic episodes of the trainer's current policy, logged (``evaluated``)."""
        ev = evaluate_policy(trainer.actor(), trainer.eval_env, self.cfg.eval_episodes)
        self.evaluated(steps, trainer.episodes(), train_return, ev, trainer.save_model,
                       learner=trainer.learner_scalars())

    def evaluated(self, steps: int, episodes: int, train_return, ev: dict, save_model,
                  learner: dict[str, float] | None = None) -> None:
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

    def snapshot(self, steps: int, trainer: PieceTrainer, final: bool = False) -> None:
        """The policy into ``snapshots/`` when one is due (the final one: unless it is there)."""
        path = self._snapshot_path(steps, final)
        if path is not None and not (final and path.exists()):
            atomic_write(path, trainer.save_model)

    def checkpoint(self, steps: int, trainer: PieceTrainer) -> None:
        trainer.save_checkpoint(dict(self._checkpoint_state(), trainer=trainer.name))
        self.saved_at = steps

    def heldout_choice(self, trainer: PieceTrainer) -> dict:
        """Model selection on held-out starts: the best-evaluated policy (``model.zip``) and the
        final one each run ``heldout_episodes`` episodes from seeds ``HELDOUT_SEED..`` (starts no
        periodic evaluation used); the final one replaces ``model.zip`` when it does at least as
        well there. The prior alone runs the same starts. Returns the result fields (none when
        ``heldout_episodes`` is 0)."""
        from stable_baselines3 import SAC

        from .batched import NumpyActor

        n = self.cfg.heldout_episodes
        if not n or not (self.out / "model.zip").exists():
            return {}
        env = trainer.eval_env
        final = evaluate_policy(trainer.actor(), env, n, seed=HELDOUT_SEED)
        best_step = self.best_step()
        if best_step is not None and best_step == int(self.rows[-1]["steps"]):
            best, kept = final, "final"                # the best evaluation was the last one
        else:
            best = evaluate_policy(NumpyActor.from_sb3(SAC.load(str(self.out / "model.zip"), device="cpu")), env, n,
                                   seed=HELDOUT_SEED)
            kept = "final" if final["success"] >= best["success"] else "best"
            if kept == "final":
                atomic_write(self.out / "model.zip", trainer.save_model)
        prior = self._prior_heldout(n)
        chosen = final if kept == "final" else best
        return dict(heldout=dict(episodes=n, seed=HELDOUT_SEED, kept=kept, success=chosen["success"],
                                 collisions=chosen["collisions"], best_success=best["success"],
                                 final_success=final["success"], prior_success=prior["success"],
                                 prior_collisions=prior["collisions"]))

    def _prior_heldout(self, episodes: int) -> dict:
        """The prior alone on the held-out starts."""
        prior_env = make_eval_env(self.job, prior=True)
        try:
            return evaluate_policy(ZeroActor(prior_env.action_space.shape[0]), prior_env, episodes, seed=HELDOUT_SEED)
        finally:
            prior_env.close()

    # ------------------------------------------------------------ bookkeeping
    def wall(self) -> float:
        return self.wall_before + time.monotonic() - self.clock0

    def last_success(self) -> float | None:
        # (a resumed run's rows come from log.csv as text: progress.json holds a number either way)
        return float(self.rows[-1]["eval_success"]) if self.rows else None

    def progress(self, steps: int) -> None:
        """``progress.json``: the parent's bars show each piece's own rate from its ``wall_s``."""
        atomic_write_text(self.out / "progress.json", json.dumps(
            dict(steps=steps, total=self.cfg.steps, success=self.last_success(), wall_s=self.wall())) + "\n")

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

    def _eval_due(self, steps: int) -> bool:
        return steps % self.cfg.eval_every == 0 or steps == self.cfg.steps

    def _snapshot_path(self, steps: int, final: bool = False) -> Path | None:
        """Where the snapshot at ``steps`` goes when one is due (None: not due); the final
        policy always gets one (when snapshots are on)."""
        if not self.cfg.snapshot_every or not (steps % self.cfg.snapshot_every == 0 or self.stopped or final):
            return None
        path = self.out / "snapshots" / f"model_{steps}.zip"
        path.parent.mkdir(exist_ok=True)
        return path

    def _restart_due(self, steps: int) -> bool:
        """No successful evaluation after ``restart_after`` steps, and attempts left."""
        cfg = self.cfg
        return bool(cfg.restart_after and steps == cfg.restart_after and self.best <= 0
                    and self.attempt + 1 < cfg.attempts)

    def _checkpoint_due(self, steps: int) -> bool:
        return steps % self.cfg.checkpoint_every == 0 or self.stopped

    def _checkpoint_state(self) -> dict:
        return dict(best_success=self.best, wall_s=self.wall(), stopped=self.stopped, attempt=self.attempt,
                    earlier_attempts=self.earlier)

    def close(self) -> None:
        """The attempt is over (done, restarted or released): close its TensorBoard run."""
        if self.board is not None:
            self.board.close()
            self.board = None

    def restart_summary(self, steps: int) -> dict:
        """The attempt gives up at ``steps`` (``StepOutcome.RESTART``): its entry in the next
        attempt's ``earlier_attempts``."""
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
        return result_record(job, status="ok", steps=int(steps), resumed_from=start_steps if self.resumed else None,
                             attempt=self.attempt, seed=self.seed, earlier_attempts=self.earlier,
                             total_steps=int(steps) + sum(int(e["steps"]) for e in self.earlier),
                             wall_s=round(self.wall(), 3), best_success=self.best,
                             final_success=float(rows[-1]["eval_success"]), steps_to_90=steps_to_90,
                             wall_to_90=wall_to_90, model=str(self.out / "model.zip"), log=str(self.log_path),
                             curve=str(self.out / "curve.png"), **extra)
