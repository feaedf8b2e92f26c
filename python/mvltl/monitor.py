"""Runtime monitor: the actual violation of an executed trajectory (paper Sec. IV-C, eq. 9).

The monitor reads the label of every visited position and tracks the relaxed product of the
task automaton with the trace, as the planner does for plans (docs/planner.md): reading the label
``sigma`` of position ``x_t``, a run moves ``q -> q'`` along any automaton edge and pays
``D_V(sigma, q -> q')`` (the Hamming distance to the nearest enabling letter). The monitor keeps,
for every automaton state ``q`` and every count ``k`` of accepting visits (capped at
``visits_needed``), the least violation of a run that is in ``q`` having visited accepting
states ``k`` times: a dynamic programme over ``(q, k)``, exact, linear in the trace length.

A finite trace is judged as the lasso it approximates: the run must visit accepting states
``visits_needed`` times (for a chained policy: once when the prefix ends and once per completed
suffix lap, ``laps + 1``). ``violation`` is the least total violation of such a run: for a trace
that follows a plan with K laps it is at most ``plan.violation.prefix + K * plan.violation.suffix``,
and a policy that skips a region pays for it, since the run must then "pretend" by paying the
distance of the labels it did read. Collisions are reported separately (``G !o`` style safety is
also in the automaton when the task says so).
"""
from __future__ import annotations

import math
from typing import Any, Callable, Iterable

import numpy as np

__all__ = ["EVAL_EPISODE_SEED", "TraceMonitor", "plan_violation_for_laps"]

#: First seed of the episodes a chain is evaluated on by ``mvltl eval`` and the experiments
#: (apart from the seeds of the training runs' own evaluations, ``training.run.EVAL_SEED``).
EVAL_EPISODE_SEED = 1000


def plan_violation_for_laps(plan: Any, laps: int) -> int:
    """The plan's minimum violation for ``laps`` suffix laps: prefix + laps * suffix (the suffix's
    violation is paid once per period, Lemma 2)."""
    v = plan.violation
    if v.get("total") is None:
        raise ValueError("the plan has no path (found is False)")
    return int(v["prefix"]) + int(laps) * int(v["suffix"])


class TraceMonitor:
    """Tracks the task automaton along a trajectory and reports its actual violation.

    ``automaton``: an ``mvltl.Buchi`` (state-based, e.g. ``plan.automaton``); ``labeler``: x ->
    set of AP names (``mvltl.rewards.labeler_from_spec(spec)``); ``visits_needed``: accepting
    visits a run must make (>= 1). Feed positions with ``observe(x)`` (the start first), or
    letters with ``read(label)``; ``violation`` is inf until the trace is long enough for a run
    to make the visits (every edge exists in the relaxed product, at a price).
    """

    def __init__(self, automaton: Any, labeler: Callable[[Any], Iterable[str]], visits_needed: int = 1):
        if int(visits_needed) < 1:
            raise ValueError(f"visits_needed must be >= 1, got {visits_needed}")
        self.automaton = automaton
        self.labeler = labeler
        self.visits_needed = int(visits_needed)
        self.n = int(automaton.num_states)
        accepting = set(int(q) for q in automaton.accepting)
        self._accepting = np.array([q in accepting for q in range(self.n)])
        self._pairs = sorted({(int(e.src), int(e.dst)) for e in automaton.edges})
        self._cache: dict[frozenset, np.ndarray] = {}
        self.reset()

    def reset(self) -> None:
        """Forget the trace: only the initial state, with no visits, at cost 0."""
        self.cost = np.full((self.n, self.visits_needed + 1), math.inf)
        q0 = int(self.automaton.initial)
        self.cost[q0, min(int(self._accepting[q0]), self.visits_needed)] = 0.0
        self.labels: list[frozenset] = []
        self.steps = 0

    def _step_costs(self, label: frozenset) -> np.ndarray:
        """(n, n) matrix of D_V(label, q -> q'); inf where there is no edge. Cached per label."""
        m = self._cache.get(label)
        if m is None:
            m = np.full((self.n, self.n), math.inf)
            names = sorted(label)
            for q, q2 in self._pairs:
                m[q, q2] = float(self.automaton.violation(names, q, q2))
            self._cache[label] = m
        return m

    def read(self, label: Iterable[str]) -> None:
        """Read one letter (a set of AP names)."""
        label = frozenset(label)
        self.labels.append(label)
        d = self._step_costs(label)
        # new[q2, k'] = min over q of cost[q, k] + d[q, q2], with k' = k + [q2 accepting] (capped).
        via = np.min(self.cost[:, None, :] + d[:, :, None], axis=0)   # (q2, k)
        new = np.full_like(self.cost, math.inf)
        acc = self._accepting
        new[~acc] = via[~acc]
        if acc.any():
            shifted = np.full_like(via[acc], math.inf)
            shifted[:, 1:] = via[acc][:, :-1]
            shifted[:, -1] = np.minimum(shifted[:, -1], via[acc][:, -1])   # the cap
            new[acc] = shifted
        self.cost = new
        self.steps += 1

    def observe(self, x: Any) -> frozenset:
        """Read the label at position ``x``; returns it."""
        label = frozenset(self.labeler(np.asarray(x, float)))
        self.read(label)
        return label

    @property
    def violation(self) -> float:
        """Least violation of a run with ``visits_needed`` accepting visits (inf: none yet)."""
        return float(self.cost[:, -1].min())
