"""The paper's experiments (Sec. V) as functions; ``mvltl experiment ...`` on the command line.

==================  ==============================  =============================================
experiment          module                          paper
==================  ==============================  =============================================
learning curves     ``curves.learning_curves``      Fig. 4, 5: D-RRT* vs G-RRT*, NED, TL
feasibility         ``feasibility.feasibility``     "Feasibility generalization"
infeasibility       ``infeasibility.infeasibility`` Sec. 5.5, Fig. 6a: relaxed vs standard TL-RRT*
efficiency          ``efficiency.efficiency``       Sec. 5.6, Fig. 6b: D-RRT* vs D-NED wall time
accepting sets      ``accepting_sets``              the comparison with Hasanbeig et al.
ablation            ``ablation.ablation``           tube vs NED, split, n-bar, lookahead
budget sweep        ``sweep.sweep``                 the learning curves at 1x, 3x, 10x the budget
claims              ``claims.write_claims``         every claim of Sec. V with its verdict
==================  ==============================  =============================================

Each module also describes itself to the command line with an ``Experiment`` (``base.py``: its
runs, how to run it, what it prints); ``EXPERIMENTS`` lists them.
``schedule.py`` works out what a command will train (``--dry-run``), ``progress.py`` draws one
overall bar over it (steps done / total, ETA), ``rate.py`` keeps the measured training rate.

Each takes a ``Budget`` (``scenarios.BUDGETS``: ``tiny`` for tests, ``small`` for about half an
hour on 2 cores, ``paper`` for the full scale), writes CSV/JSON records under ``root`` and PNG
figures, and replaces its own section of ``docs/results.md``. Training runs are cached under
``root`` and shared between experiments (``runs.py``).
"""
from __future__ import annotations

from . import ablation as _ablation, accepting_sets as _accepting, curves as _curves, efficiency as _efficiency
from . import feasibility as _feasibility, sweep as _sweep
from .ablation import ablation
from .accepting_sets import accepting_sets, exact_accepting_visits
from .base import Experiment
from .claims import claims, write_claims
from .curves import learning_curves
from .efficiency import efficiency
from .feasibility import feasibility
from .infeasibility import (TrialWorld, bound_factor, infeasibility, make_trial, phi3_fin, phi3_inf, print_summary,
                            summarize, write_report)
from .runs import Run, evaluate_snapshots, plan_world, train_runs
from .scenarios import BUDGETS, DYNAMICS, METHODS, PROTOCOLS, Budget, Protocol, Scenario, budget, protocol, scenarios_for
from .sweep import sweep

__all__ = [
    "BUDGETS", "DYNAMICS", "METHODS", "PROTOCOLS", "Budget", "Protocol", "Scenario", "budget", "protocol", "scenarios_for",
    "Run", "plan_world", "train_runs",
    "evaluate_snapshots", "learning_curves", "feasibility", "efficiency", "accepting_sets", "exact_accepting_visits",
    "infeasibility", "TrialWorld", "make_trial", "phi3_fin", "phi3_inf", "bound_factor", "summarize", "write_report",
    "print_summary", "Experiment", "EXPERIMENTS", "ablation", "claims", "write_claims", "sweep",
]

#: Name on the command line -> ``Experiment`` (``base.py``), in the order ``mvltl experiment
#: all`` runs those it includes (the ablation after the learning curves, whose paper-protocol
#: runs it shares; the sweep is left out of ``all``).
EXPERIMENTS: dict[str, Experiment] = {e.name: e for e in (
    _curves.LearningCurves(), _ablation.Ablation(), _feasibility.Feasibility(), _efficiency.Efficiency(),
    _accepting.AcceptingSets(), _sweep.Sweep())}
