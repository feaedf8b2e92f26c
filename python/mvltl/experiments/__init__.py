"""The paper's experiments (Sec. V) as functions; ``mvltl experiment ...`` on the command line.

==================  ==============================  =============================================
experiment          module                          paper
==================  ==============================  =============================================
learning curves     ``curves.learning_curves``      Fig. 4, 5: D-RRT* vs G-RRT*, NED, TL
feasibility         ``feasibility.feasibility``     "Feasibility generalization"
infeasibility       ``infeasibility.infeasibility`` Sec. 5.5, Fig. 6a: relaxed vs standard TL-RRT*
efficiency          ``efficiency.efficiency``       Sec. 5.6, Fig. 6b: D-RRT* vs D-NED wall time
accepting sets      ``accepting_sets``              the comparison with Hasanbeig et al.
ablation            ``ablation.ablation``           issue 14: tube vs NED, split, n-bar, lookahead
budget sweep        ``sweep.sweep``                 the learning curves at 1x, 3x, 10x the budget
claims              ``claims.write_claims``         every claim of Sec. V with its verdict
==================  ==============================  =============================================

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
from .claims import claims, write_claims
from .curves import learning_curves
from .efficiency import efficiency
from .feasibility import feasibility
from .infeasibility import (TrialWorld, bound_factor, infeasibility, make_trial, phi3_fin, phi3_inf, print_summary,
                            summarize, write_report)
from .runs import Run, evaluate_snapshots, plan_world, train_runs
from .sweep import sweep
from .scenarios import BUDGETS, DYNAMICS, METHODS, PROTOCOLS, Budget, Protocol, Scenario, budget, protocol, scenarios_for

__all__ = [
    "BUDGETS", "DYNAMICS", "METHODS", "PROTOCOLS", "Budget", "Protocol", "Scenario", "budget", "protocol", "scenarios_for",
    "Run", "plan_world", "train_runs",
    "evaluate_snapshots", "learning_curves", "feasibility", "efficiency", "accepting_sets", "exact_accepting_visits",
    "infeasibility", "TrialWorld", "make_trial", "phi3_fin", "phi3_inf", "bound_factor", "summarize", "write_report",
    "print_summary", "EXPERIMENTS", "SEPARATE", "RUNS_FOR", "ablation", "claims", "write_claims", "sweep",
]

#: Name on the command line -> function(budget, root=..., results_md=..., figures=..., workers=..., progress=...,
#: protocol=...).
#: In the order ``mvltl experiment all`` runs them (the ablation after the learning curves, whose
#: paper-protocol runs it shares).
EXPERIMENTS = {
    "learning-curves": learning_curves,
    "ablation": ablation,
    "feasibility": feasibility,
    "efficiency": efficiency,
    "accepting-sets": accepting_sets,
}

#: Experiments with the same signature that ``all`` leaves out (the sweep trains 10x the budget).
SEPARATE = {
    "sweep": sweep,
}

#: Name -> runs_for(budget, scenarios, protocol, root): the runs an experiment will train
#: (``schedule.py``: the overall progress bar and ``--dry-run``).
RUNS_FOR = {
    "learning-curves": _curves.runs_for,
    "ablation": _ablation.runs_for,
    "feasibility": _feasibility.runs_for,
    "efficiency": _efficiency.runs_for,
    "accepting-sets": _accepting.runs_for,
    "sweep": _sweep.runs_for,
}
