"""The paper's experiments (Sec. V) as functions; ``mvltl experiment ...`` on the command line.

==================  ==============================  =============================================
experiment          module                          paper
==================  ==============================  =============================================
learning curves     ``curves.learning_curves``      Fig. 4, 5: D-RRT* vs G-RRT*, NED, TL
feasibility         ``feasibility.feasibility``     "Feasibility generalization"
infeasibility       ``infeasibility.infeasibility`` Sec. 5.5, Fig. 6a: relaxed vs standard TL-RRT*
efficiency          ``efficiency.efficiency``       Sec. 5.6, Fig. 6b: D-RRT* vs D-NED wall time
accepting sets      ``accepting_sets``              the comparison with Hasanbeig et al.
==================  ==============================  =============================================

Each takes a ``Budget`` (``scenarios.BUDGETS``: ``tiny`` for tests, ``small`` for about half an
hour on 2 cores, ``paper`` for the full scale), writes CSV/JSON records under ``root`` and PNG
figures, and replaces its own section of ``docs/results.md``. Training runs are cached under
``root`` and shared between experiments (``runs.py``).
"""
from __future__ import annotations

from .accepting_sets import accepting_sets, exact_accepting_visits
from .curves import learning_curves
from .efficiency import efficiency
from .feasibility import feasibility
from .infeasibility import (TrialWorld, bound_factor, infeasibility, make_trial, phi3_fin, phi3_inf, print_summary,
                            summarize, write_report)
from .runs import Run, evaluate_snapshots, plan_world, train_runs
from .scenarios import BUDGETS, METHODS, PROTOCOLS, Budget, Protocol, Scenario, budget, protocol, scenarios_for

__all__ = [
    "BUDGETS", "METHODS", "PROTOCOLS", "Budget", "Protocol", "Scenario", "budget", "protocol", "scenarios_for",
    "Run", "plan_world", "train_runs",
    "evaluate_snapshots", "learning_curves", "feasibility", "efficiency", "accepting_sets", "exact_accepting_visits",
    "infeasibility", "TrialWorld", "make_trial", "phi3_fin", "phi3_inf", "bound_factor", "summarize", "write_report",
    "print_summary", "EXPERIMENTS",
]

#: Name on the command line -> function(budget, root=..., results_md=..., figures=..., workers=..., progress=...,
#: protocol=...).
EXPERIMENTS = {
    "learning-curves": learning_curves,
    "feasibility": feasibility,
    "efficiency": efficiency,
    "accepting-sets": accepting_sets,
}
