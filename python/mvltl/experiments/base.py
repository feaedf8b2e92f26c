"""``Experiment``: what every experiment of ``mvltl experiment`` is to the command line.

Each experiment module (curves.py, ablation.py, ...) keeps its measurement as a plain function
(``learning_curves(budget, ...)``) and describes itself to the command with one subclass of
``Experiment``: its name and help, the training runs it asks for (``runs``: the schedule, the
overall progress bar and ``--dry-run`` need them before anything trains), how to run it
(``run``), how many monitored chain episodes it evaluates (``episodes``, for ``--dry-run``) and
the lines it prints at the end (``summary``). ``experiments.EXPERIMENTS`` lists them in the
order ``mvltl experiment all`` runs them.
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

if TYPE_CHECKING:
    from .runs import Run
    from .scenarios import Budget, Protocol, Scenario

__all__ = ["Experiment"]


class Experiment:
    """One experiment. Subclasses set ``name``, ``help``, ``measure`` and ``runs_for`` (as
    ``staticmethod`` of the module's functions) and override ``episodes`` and ``summary``."""

    #: Its name on the command line (``mvltl experiment NAME``).
    name: str = ""
    #: One line for ``--help``.
    help: str = ""
    #: Whether ``mvltl experiment all`` runs it.
    in_all: bool = True
    #: The measurement: ``measure(budget, **options)`` (``run``).
    measure: Callable[..., dict] | None = None
    #: The runs it trains: ``runs_for(budget, scenarios, protocol, root)`` (``runs``).
    runs_for: Callable[..., list] | None = None

    def runs(self, budget: "Budget", scenarios: dict[str, "Scenario"], protocol: "Protocol",
             root: Path) -> list["Run"]:
        """The training runs it will ask for (none: it trains nothing)."""
        return [] if self.runs_for is None else self.runs_for(budget, scenarios, protocol, root)

    def run(self, budget: "Budget", **options: Any) -> dict:
        """Measure: train what is not cached, evaluate, write records, figures and the report
        section. ``options``: root, results_md, figures, workers, progress, protocol and
        ``overall`` (the command's overall progress bar, ``progress.Overall``, or None)."""
        if self.measure is None:
            raise NotImplementedError(f"{type(self).__name__} has no measure")
        return self.measure(budget, **options)

    def episodes(self, budget: "Budget", runs: list["Run"]) -> int:
        """Monitored chain episodes it evaluates for ``runs`` (its own, not shared ones)."""
        return 0

    def summary(self, result: dict) -> list[str]:
        """The lines the command prints when it has run."""
        return []
