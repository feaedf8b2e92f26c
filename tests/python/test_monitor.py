"""The runtime monitor (python/mvltl/monitor.py): hand-computed traces and, for random automata
words, agreement with a brute-force minimum over every run."""
from __future__ import annotations

import itertools
import math
import random
import zlib

import pytest

import mvltl
from mvltl.monitor import TraceMonitor, plan_violation_for_laps

AB = "F(a & F b)"


def _monitor(formula: str, visits: int = 1) -> TraceMonitor:
    return TraceMonitor(mvltl.translate(formula, state_based=True), labeler=lambda x: set(), visits_needed=visits)


def _violation(formula: str, word, visits: int = 1) -> float:
    m = _monitor(formula, visits)
    for letter in word:
        m.read(letter)
    return m.violation


@pytest.mark.parametrize("word, expected", [
    ([{"a"}, {"b"}], 0),                # a, then b: satisfied
    ([set(), {"a"}, set(), {"b"}], 0),  # with gaps
    ([{"a", "b"}], 0),                  # both at once
    ([set(), {"b"}], 1),                # a skipped: pay for a once
    ([{"b"}, {"a"}], 1),                # wrong order: one of them is missing in time
    ([set()], 2),                       # nothing: pay for both on the a & b edge
    ([set(), set(), set()], 2),
])
def test_hand_computed_violation(word, expected):
    assert _violation(AB, word) == expected


def test_empty_trace_has_no_accepting_run():
    assert math.isinf(_violation(AB, []))


def test_safety_violations_add_up():
    # Each step inside an obstacle pays 1 (G !o), and the eventualities still count.
    assert _violation("G !o & " + AB, [{"a"}, {"o"}, {"b"}]) == 1
    assert _violation("G !o & " + AB, [{"a", "o"}, {"o"}, {"b", "o"}]) == 3


def test_laps_need_one_accepting_visit_each():
    # GF a with state-based acceptance: every visit to the accepting state reads a.
    # Trace a, a, a: 3 visits free. With only empty letters each visit costs 1.
    assert _violation("G F a", [{"a"}] * 3, visits=3) == 0
    assert _violation("G F a", [set()] * 3, visits=3) == 3
    assert _violation("G F a", [set()] * 3, visits=1) == 1


def _brute_force(nba, word, visits: int) -> float:
    """Min over every run (all state sequences) of the summed D_V, among runs with >= visits
    accepting states after the initial one is counted."""
    acc = set(nba.accepting)
    best = math.inf
    succ = {}
    for e in nba.edges:
        succ.setdefault(e.src, set()).add(e.dst)
    for states in itertools.product(range(nba.num_states), repeat=len(word)):
        q, cost, count = nba.initial, 0.0, int(nba.initial in acc)
        for letter, q2 in zip(word, states):
            if q2 not in succ.get(q, ()):
                cost = math.inf
                break
            cost += nba.violation(sorted(letter), q, q2)
            count += q2 in acc
            q = q2
        if count >= visits:
            best = min(best, cost)
    return best


@pytest.mark.parametrize("formula", ["G F a & G F b", "G !o & G F(a & F b)", "F G a | G F b", "a U b", "G(a -> F b)"])
def test_dynamic_programme_equals_brute_force(formula):
    nba = mvltl.translate(formula, state_based=True)
    aps = ["a", "b", "o"]
    rng = random.Random(zlib.crc32(formula.encode()))
    for _ in range(40):
        length = rng.randint(1, 5 if nba.num_states <= 4 else 4)
        word = [{p for p in aps if rng.random() < 0.4} for _ in range(length)]
        visits = rng.randint(1, 3)
        m = TraceMonitor(nba, labeler=lambda x: set(), visits_needed=visits)
        for letter in word:
            m.read(letter)
        assert m.violation == _brute_force(nba, word, visits), (formula, word, visits)


def test_observe_reads_the_labeler():
    seen = []

    def labeler(x):
        seen.append(tuple(x))
        return {"a"} if x[0] > 1 else set()

    m = TraceMonitor(mvltl.translate("F a", state_based=True), labeler, 1)
    assert m.observe([0.0, 0.0]) == frozenset()
    assert m.observe([2.0, 0.0]) == frozenset({"a"})
    assert m.violation == 0 and seen == [(0.0, 0.0), (2.0, 0.0)]
    assert m.labels == [frozenset(), frozenset({"a"})]


def test_bad_arguments():
    with pytest.raises(ValueError, match="visits_needed"):
        _monitor(AB, visits=0)


def test_plan_minimum_for_laps():
    class P:
        violation = {"prefix": 1, "suffix": 2, "total": 3}

    assert plan_violation_for_laps(P, 0) == 1
    assert plan_violation_for_laps(P, 3) == 7

    class NoPlan:
        violation = {"prefix": None, "suffix": None, "total": None}

    with pytest.raises(ValueError, match="no path"):
        plan_violation_for_laps(NoPlan, 1)
