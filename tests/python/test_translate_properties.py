"""Property tests of the LTL -> Büchi translator against the independent oracle (issue 2).

Random formulas (sizes 2-12 over a, b, c, every operator) x random lasso words: the
translated automaton must accept exactly the lassos that satisfy the formula, for the
transition-based (default) and the state-based automaton, and for the simplified formula.
The Python-visible structure (edges, guards, accepting states, violation distances,
distances to acceptance) is re-checked against a direct reading of the edge list.

The seed is fixed so CI is reproducible; ``MVLTL_TEST_SEED=<int>`` reruns another one and
``MVLTL_TEST_SEED=random`` draws a fresh one. Every failure message names the seed.
"""

from __future__ import annotations

import functools
import os
import random
import sys
from collections import deque
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ltl_oracle as O  # noqa: E402

import mvltl  # noqa: E402

_seed_env = os.environ.get("MVLTL_TEST_SEED", "20240611")
SEED = random.SystemRandom().randrange(2**31) if _seed_env == "random" else int(_seed_env)
N_FORMULAS = 600
N_LASSOS = 8
MAX_REPORTED = 12


@functools.lru_cache(maxsize=None)
def cases():
    """[(ast, text, lassos, expected)], the same for every test of this file."""
    out = []
    for i, f in enumerate(O.random_formulas(SEED, N_FORMULAS)):
        rng = random.Random(SEED * 1_000_003 + i)
        lassos = [O.random_lasso(rng) for _ in range(N_LASSOS)]
        expected = [O.holds(f, u, v) for u, v in lassos]
        out.append((f, O.to_str(f), lassos, expected))
    return out


def _report(what: str, failures: list[tuple], total: int) -> str:
    """A failure message: the seed, the count, and the smallest failing formulas first."""
    failures = sorted(failures, key=lambda x: (len(x[0]), x[0]))
    lines = [
        f"{what}: {len(failures)} failure(s) out of {total} checks; "
        f"seed {SEED} (rerun: MVLTL_TEST_SEED={SEED} pytest {Path(__file__).name})"
    ]
    seen = set()
    for text, detail in failures:
        if text in seen:
            continue
        seen.add(text)
        lines.append(f"  {text!r}: {detail}")
        if len(seen) >= MAX_REPORTED:
            break
    return "\n".join(lines)


def _fmt_lasso(u, v) -> str:
    def letter(x):
        return "{" + ",".join(sorted(x)) + "}"

    return f"prefix=[{' '.join(letter(x) for x in u)}] cycle=[{' '.join(letter(x) for x in v)}]"


# --------------------------------------------------------------------------- acceptance


@pytest.mark.parametrize("state_based", [False, True], ids=["transition_based", "state_based"])
def test_accepts_lasso_matches_oracle(state_based):
    failures, total = [], 0
    for _f, text, lassos, expected in cases():
        try:
            nba = mvltl.translate(text, state_based=state_based)
        except Exception as e:  # noqa: BLE001 - a failure to translate is a finding
            failures.append((text, f"translate raised {type(e).__name__}: {e}"))
            continue
        if state_based and not nba.is_state_based:  # (False may still give a state-based one)
            failures.append((text, "translate(state_based=True).is_state_based is False"))
        for (u, v), want in zip(lassos, expected):
            total += 1
            got = nba.accepts_lasso(prefix=u, cycle=v)
            if got != want:
                failures.append((text, f"{_fmt_lasso(u, v)}: oracle {want}, accepts_lasso {got}"))
    assert total > 4000
    assert not failures, _report(f"accepts_lasso (state_based={state_based})", failures, total)


def test_simplified_formula_is_equivalent():
    """simplify_formula(f) is equivalent to f: by the oracle, and by its own translation."""
    failures, total = [], 0
    for _f, text, lassos, expected in cases():
        simp = mvltl.simplify_formula(text)
        try:
            g = O.parse(simp)
        except O.OracleSyntaxError as e:
            failures.append((text, f"simplified {simp!r} does not parse: {e}"))
            continue
        if not O.is_nnf(g):
            failures.append((text, f"simplified {simp!r} is not in NNF"))
        nba = mvltl.translate(simp)
        for (u, v), want in zip(lassos, expected):
            total += 1
            if O.holds(g, u, v) != want:
                failures.append((text, f"simplified to {simp!r}, which differs on {_fmt_lasso(u, v)}"))
            elif nba.accepts_lasso(prefix=u, cycle=v) != want:
                failures.append((text, f"translate({simp!r}) wrong on {_fmt_lasso(u, v)}"))
    assert not failures, _report("simplify_formula", failures, total)


def test_printer_round_trips():
    """str(parse_formula(f)) re-parses to the same string and means the same as f."""
    failures = []
    for f, text, lassos, expected in cases():
        p = str(mvltl.parse_formula(text))
        try:
            again = str(mvltl.parse_formula(p))
        except mvltl.LtlSyntaxError as e:
            failures.append((text, f"printed as {p!r}, which does not re-parse: {e}"))
            continue
        if again != p:
            failures.append((text, f"printed as {p!r}, re-printed as {again!r}"))
        try:
            g = O.parse(p)
        except O.OracleSyntaxError as e:
            failures.append((text, f"printed as {p!r}, which the oracle cannot read: {e}"))
            continue
        for (u, v), want in zip(lassos, expected):
            if O.holds(g, u, v) != want:
                failures.append((text, f"printed as {p!r}, which differs on {_fmt_lasso(u, v)}"))
                break
    assert not failures, _report("printer round trip", failures, len(cases()))


# --------------------------------------------------------------------------- structure


def _letters(aps):
    """All letters over ``aps`` (at most 3 APs here, so 8 letters)."""
    out = [frozenset()]
    for p in aps:
        out += [x | {p} for x in out]
    return out


def _lasso_accepts_by_edges(nba, guard_holds, u, v) -> bool:
    """Büchi acceptance of u v^omega read off ``nba.edges`` alone (product with the lasso)."""
    letters = [frozenset(x) for x in u] + [frozenset(x) for x in v]
    n = len(letters)
    succ = [i + 1 for i in range(n)]
    succ[-1] = len(u)
    out = {}
    for e in nba.edges:
        out.setdefault(e.src, []).append(e)

    def moves(node):
        q, i = node
        for e in out.get(q, ()):
            if guard_holds(e.guard, letters[i]):
                yield (e.dst, succ[i]), e.accepting

    start = (nba.initial, 0)
    reach, todo = {start}, [start]
    acc_edges = []
    while todo:
        s = todo.pop()
        for t, acc in moves(s):
            if acc:
                acc_edges.append((s, t))
            if t not in reach:
                reach.add(t)
                todo.append(t)
    for s, t in acc_edges:  # an accepting product edge on a cycle: t reaches s
        seen, todo = {t}, [t]
        while todo:
            x = todo.pop()
            if x == s:
                return True
            for y, _ in moves(x):
                if y not in seen:
                    seen.add(y)
                    todo.append(y)
    return False


def _distance_to_acceptance(nba) -> list[int]:
    """BFS reading of the contract: fewest transitions to the source of an accepting edge
    that lies on a cycle (0 for such a source), -1 when none is reachable."""
    succs = {q: set() for q in range(nba.num_states)}
    preds = {q: set() for q in range(nba.num_states)}
    for e in nba.edges:
        succs[e.src].add(e.dst)
        preds[e.dst].add(e.src)

    def reaches(a, b):
        seen, todo = {a}, [a]
        while todo:
            x = todo.pop()
            if x == b:
                return True
            for y in succs[x]:
                if y not in seen:
                    seen.add(y)
                    todo.append(y)
        return False

    targets = {e.src for e in nba.edges if e.accepting and reaches(e.dst, e.src)}
    dist = [-1] * nba.num_states
    todo = deque()
    for q in targets:
        dist[q] = 0
        todo.append(q)
    while todo:  # backwards BFS
        x = todo.popleft()
        for p in preds[x]:
            if dist[p] < 0:
                dist[p] = dist[x] + 1
                todo.append(p)
    return dist


@pytest.mark.parametrize("state_based", [False, True], ids=["transition_based", "state_based"])
def test_structure_is_consistent(state_based):
    """Edges, guards, `accepting`, `violation` and `distance_to_acceptance` agree with each
    other and with the oracle (the lasso is re-run on the edge list in Python)."""
    guard_cache: dict = {}

    def guard_holds(guard, letter):
        key = (guard, letter)
        if key not in guard_cache:
            guard_cache[key] = O.bool_eval(guard_ast[guard], letter)
        return guard_cache[key]

    guard_ast: dict = {}
    failures = []
    subset = cases()[::3]  # a third of the formulas is plenty for these checks
    for f, text, lassos, expected in subset:
        nba = mvltl.translate(text, state_based=state_based)

        def fail(msg, text=text):
            failures.append((text, msg))

        n = nba.num_states
        aps = list(nba.aps)
        if not set(aps) <= O.aps_of(f):
            fail(f"aps {aps} not a subset of the formula's APs")
        if n > 0 and not 0 <= nba.initial < n:
            fail(f"initial {nba.initial} out of range 0..{n - 1}")
        edges = list(nba.edges)
        triples = [(e.src, e.dst, e.accepting) for e in edges]
        if len(set(triples)) != len(triples) or nba.num_edges != len(triples):
            fail(f"num_edges {nba.num_edges}, {len(triples)} edges, {len(set(triples))} distinct")
        bad_guard = False
        for e in edges:
            if not (0 <= e.src < n and 0 <= e.dst < n):
                fail(f"edge {e.src}->{e.dst} out of range")
            if e.guard not in guard_ast:
                try:
                    g = O.parse(e.guard)
                except O.OracleSyntaxError as err:
                    fail(f"guard {e.guard!r} does not parse: {err}")
                    bad_guard = True
                    continue
                if not O.is_boolean(g):
                    fail(f"guard {e.guard!r} is not Boolean")
                if not O.aps_of(g) <= set(aps):
                    fail(f"guard {e.guard!r} uses APs outside {aps}")
                guard_ast[e.guard] = g
        if bad_guard:
            continue
        out = {}
        for e in edges:
            out.setdefault(e.src, []).append(e)
        want_acc = sorted(q for q, es in out.items() if all(e.accepting for e in es))
        got_acc = sorted(nba.accepting)
        has_out = set(out)
        if [q for q in got_acc if q in has_out] != want_acc:
            fail(f"accepting {got_acc}, but states whose outgoing edges are all accepting: {want_acc}")
        if nba.is_state_based:
            mixed = [e for e in edges if e.accepting != (e.src in set(got_acc))]
            if mixed:
                fail(f"state-based automaton with edge {mixed[0].src}->{mixed[0].dst} "
                     f"accepting={mixed[0].accepting} against accepting={got_acc}")
        # lasso acceptance re-run on the edge list
        for (u, v), want in zip(lassos, expected):
            got = _lasso_accepts_by_edges(nba, guard_holds, u, v)
            if got != want:
                fail(f"edge list gives {got} on {_fmt_lasso(u, v)}, oracle {want}")
                break
        # violation distance: min over edges q->q2 of the Hamming distance to the guard
        letters = _letters(aps)
        pairs = {}
        for e in edges:
            pairs.setdefault((e.src, e.dst), []).append(e.guard)
        for (q, q2), guards in pairs.items():
            for sigma in letters:
                want = min(
                    (len(sigma ^ s2) for g in guards for s2 in letters if guard_holds(g, s2)),
                    default=None,
                )
                got = nba.violation(set(sigma) | {"zz_not_an_ap"}, q, q2)
                if want is not None and got != want:
                    fail(f"violation({set(sigma)}, {q}, {q2}) = {got}, expected {want} "
                         f"(guards {guards})")
                    break
        non_edges = [(q, q2) for q in range(n) for q2 in range(n) if (q, q2) not in pairs]
        if non_edges:
            q, q2 = non_edges[0]
            try:
                nba.violation(set(), q, q2)
                fail(f"violation(set(), {q}, {q2}) did not raise ValueError for a non-edge")
            except ValueError:
                pass
        dist = list(nba.distance_to_acceptance)
        want_dist = _distance_to_acceptance(nba)
        if dist != want_dist:
            fail(f"distance_to_acceptance {dist}, expected {want_dist}")
    assert not failures, _report(f"structure (state_based={state_based})", failures, len(subset))


# --------------------------------------------------------------------------- the contract's examples


def test_contract_example():
    nba = mvltl.translate("G !o & GF g1")
    assert sorted(nba.aps) == ["g1", "o"]
    assert nba.accepts_lasso(prefix=[{"g1"}], cycle=[set(), {"g1"}])
    assert not nba.accepts_lasso(prefix=[{"g1"}], cycle=[set(), {"g1", "o"}])
    assert not nba.accepts_lasso(prefix=[], cycle=[set()])
    # names outside the formula are ignored
    assert nba.accepts_lasso(prefix=[{"zz"}], cycle=[{"g1", "g2", "zz"}])


def test_empty_cycle_is_an_error():
    nba = mvltl.translate("F a")
    with pytest.raises(ValueError):
        nba.accepts_lasso(prefix=[{"a"}], cycle=[])


def test_constants():
    t = mvltl.translate("true")
    f = mvltl.translate("false")
    assert t.accepts_lasso(prefix=[], cycle=[set()])
    assert not f.accepts_lasso(prefix=[], cycle=[set()])
    assert t.aps == [] and f.aps == []
    for sb in (False, True):
        assert mvltl.translate("true", state_based=sb).accepts_lasso(prefix=[{"a"}], cycle=[{"b"}])
        assert not mvltl.translate("false", state_based=sb).accepts_lasso(prefix=[], cycle=[{"a"}])
