"""TensorBoard scalars of one piece's training, for both trainers (``TrainConfig.tensorboard``).

One TensorBoard run per piece: ``<tensorboard>/<piece folder>`` (``segment_00``,
``segment_00_piece_01``, ...; a restarted attempt writes ``<piece folder>/attempt_<n>``, its
steps start again at 0). Written at every evaluation, the ``log.csv`` row and what the learner
reports at that moment, under SB3's names where SB3 has one::

    rollout/ep_rew_mean   train_return (mean of the last 20 training episodes, scaled reward)
    eval/success_rate     eval/mean_reward   eval/collisions
    train/ent_coef        train/actor_loss   train/critic_loss   (the last gradient step's)
    time/fps              environment steps per second since the previous evaluation

A resumed run continues the same run: the writer purges what was logged after the checkpoint
(``purge_step``), as ``log.csv`` drops those rows, so the curves have no doubled stretch.
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["MISSING", "Board", "available", "open_board"]


MISSING = ("TrainConfig.tensorboard / --tensorboard needs the tensorboard package: .venv/bin/pip install "
           "tensorboard (or the 'tensorboard' extra)")


def available() -> bool:
    """Whether TensorBoard can be written (the CLI asks before any job starts)."""
    import importlib.util

    return importlib.util.find_spec("tensorboard") is not None


class Board:
    """A ``torch.utils.tensorboard.SummaryWriter`` for one attempt of one piece."""

    def __init__(self, folder: Path, purge_step: int | None):
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError as e:     # torch is there (training runs); the tensorboard package may not be
            raise RuntimeError(MISSING) from e
        folder.mkdir(parents=True, exist_ok=True)
        self.folder = folder
        self._writer = SummaryWriter(log_dir=str(folder), purge_step=purge_step)
        self._last: tuple[int, float] | None = None

    def evaluation(self, row: dict, learner: dict[str, float]) -> None:
        """One evaluation: ``row`` is the ``log.csv`` row (run.LOG_COLUMNS), ``learner`` the
        trainer's latest ``ent_coef`` / ``actor_loss`` / ``critic_loss`` (any may be missing)."""
        steps, wall = int(row["steps"]), float(row["wall_s"])
        w = self._writer
        if row.get("train_return") not in ("", None):
            w.add_scalar("rollout/ep_rew_mean", float(row["train_return"]), steps)
        w.add_scalar("eval/success_rate", float(row["eval_success"]), steps)
        w.add_scalar("eval/mean_reward", float(row["eval_return"]), steps)
        w.add_scalar("eval/collisions", float(row["eval_collisions"]), steps)
        for name, value in learner.items():
            w.add_scalar(f"train/{name}", float(value), steps)
        if self._last is not None and wall > self._last[1] and steps > self._last[0]:
            w.add_scalar("time/fps", (steps - self._last[0]) / (wall - self._last[1]), steps)
        self._last = (steps, wall)
        w.flush()

    def close(self) -> None:
        self._writer.close()


def open_board(tensorboard: str | None, out_dir: Path, attempt: int, resume_step: int | None) -> Board | None:
    """The piece's board, or None when ``tensorboard`` is unset. ``resume_step``: the first step
    a resumed attempt does again (events from it on are purged); 0 for a fresh attempt (an earlier
    run's events in that folder are hidden, as a fresh attempt starts ``log.csv`` again)."""
    if not tensorboard:
        return None
    folder = Path(tensorboard) / Path(out_dir).name
    if attempt:
        folder = folder / f"attempt_{attempt}"
    return Board(folder, purge_step=resume_step)
