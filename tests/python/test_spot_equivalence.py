"""Equivalence of our automata with the formulas, decided by Spot 2.13 (issue 2).

spottl (Spot's Python bindings, GPL) is a required *test* dependency: it is only used here
as an oracle, never linked or shipped. A few hundred ``spot.randltl`` formulas, seeded
(``MVLTL_TEST_SEED`` overrides the seed), printed fully parenthesised so that operator
precedence cannot differ between the two parsers.
"""

from __future__ import annotations

import functools
import os
import random
import sys
import warnings
from pathlib import Path

import pytest

with warnings.catch_warnings():
    # spottl's SWIG modules warn (DeprecationWarning) on import; under the project's
    # filterwarnings = ["error"] that aborts the import half-way and crashes the interpreter.
    warnings.simplefilter("ignore", DeprecationWarning)
    import spot

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ltl_oracle as O  # noqa: E402

import mvltl  # noqa: E402

_seed_env = os.environ.get("MVLTL_TEST_SEED", "1")
SEED = random.SystemRandom().randrange(2**31) if _seed_env == "random" else int(_seed_env)
N_FORMULAS = 300
MAX_REPORTED = 10


@functools.lru_cache(maxsize=None)
def formulas() -> list[tuple[str, spot.formula]]:
    """[(fully parenthesised text, spot formula)]: randltl without rewriting, so every
    operator (W, M, xor, <->, ...) reaches our parser as written."""
    out = []
    for f in spot.randltl(["a", "b", "c"], N_FORMULAS, seed=SEED, tree_size=(2, 15), simplify=0):
        out.append((f.to_str("spot", True), f))
    return out


def _counterexample(aut, f) -> str:
    """A word on which ``aut`` and ``f`` (a formula or an automaton) disagree."""
    try:
        ref = spot.translate(f) if isinstance(f, spot.formula) else f
        w = aut.exclusive_word(ref)
        return f"counterexample {w}" if w is not None else "no counterexample found"
    except Exception as e:  # noqa: BLE001 - diagnostics only
        return f"(no counterexample: {e})"


def _report(what: str, failures: list[tuple[str, str]], total: int) -> str:
    failures = sorted(failures, key=lambda x: (len(x[0]), x[0]))
    lines = [f"{what}: {len(failures)} of {total} formulas fail; seed {SEED} "
             f"(rerun: MVLTL_TEST_SEED={SEED} pytest {Path(__file__).name})"]
    lines += [f"  {t!r}: {d}" for t, d in failures[:MAX_REPORTED]]
    return "\n".join(lines)


def _check(text: str, f, hoa: str, failures: list, expect_state_based: bool | None = None):
    try:
        aut = spot.automaton(hoa)
    except Exception as e:  # noqa: BLE001 - our HOA must be readable by Spot
        failures.append((text, f"Spot cannot read our HOA ({e}):\n{hoa}"))
        return None
    if not aut.acc().is_buchi() and not aut.acc().is_t() and not aut.acc().is_f():
        failures.append((text, f"acceptance is {aut.get_acceptance()}, not Büchi"))
    if expect_state_based and not aut.prop_state_acc().is_true():
        failures.append((text, "state_based=True but the HOA is not state-based"))
    if not spot.are_equivalent(aut, f):
        failures.append((text, _counterexample(aut, f)))
    return aut


@pytest.mark.parametrize("state_based", [False, True], ids=["transition_based", "state_based"])
def test_translation_is_equivalent(state_based):
    failures = []
    for text, f in formulas():
        try:
            nba = mvltl.translate(text, state_based=state_based)
        except Exception as e:  # noqa: BLE001
            failures.append((text, f"translate raised {type(e).__name__}: {e}"))
            continue
        hoa = nba.to_hoa()
        if not hoa.startswith("HOA: v1"):
            failures.append((text, "HOA output does not start with 'HOA: v1'"))
            continue
        if "Acceptance: 1 Inf(0)" not in hoa:
            failures.append((text, "HOA output lacks 'Acceptance: 1 Inf(0)'"))
        aut = _check(text, f, hoa, failures, expect_state_based=state_based)
        if aut is not None:
            if aut.num_states() != nba.num_states:
                failures.append((text, f"num_states {nba.num_states}, HOA has {aut.num_states()}"))
            if aut.num_edges() != nba.num_edges:
                failures.append((text, f"num_edges {nba.num_edges}, HOA has {aut.num_edges()}"))
    assert not failures, _report(f"translate(state_based={state_based})", failures, len(formulas()))


@pytest.mark.parametrize("option", ["BA", "sbacc"], ids=["spot_transition_based", "spot_state_based"])
def test_from_hoa_of_spot_automata(option):
    """Buchi.from_hoa reads Spot's Büchi automata faithfully: our HOA of the result is
    equivalent to Spot's automaton. (Compared with the automaton, not with f: Spot 2.13's
    own 'BA', 'sbacc' translation is wrong on a few formulas, e.g. ``(G c U X a) -> a``.)"""
    failures = []
    for text, f in formulas():
        opts = ("BA",) if option == "BA" else ("BA", "sbacc")
        ref = spot.translate(f, *opts)
        src = ref.to_str("hoa")
        try:
            nba = mvltl.Buchi.from_hoa(src)
        except Exception as e:  # noqa: BLE001
            failures.append((text, f"from_hoa raised {type(e).__name__}: {e}\n{src}"))
            continue
        _check(text, ref, nba.to_hoa(), failures)
        if nba.num_states > ref.num_states():
            failures.append((text, f"from_hoa grew {ref.num_states()} states to {nba.num_states}"))
    assert not failures, _report(f"from_hoa(spot {option})", failures, len(formulas()))


def test_our_hoa_round_trips():
    failures = []
    for text, f in formulas()[:150]:
        for sb in (False, True):
            nba = mvltl.translate(text, state_based=sb)
            again = mvltl.Buchi.from_hoa(nba.to_hoa())
            if (again.num_states, again.num_edges) != (nba.num_states, nba.num_edges):
                failures.append((text, f"state_based={sb}: {nba.num_states}/{nba.num_edges} "
                                       f"became {again.num_states}/{again.num_edges}"))
            _check(text, f, again.to_hoa(), failures)
    assert not failures, _report("from_hoa(to_hoa())", failures, 150)


def test_never_claim_is_equivalent():
    """Spot reads Promela never claims too: ours must mean the formula."""
    failures = []
    for text, f in formulas()[:150]:
        for sb in (False, True):
            try:
                never = mvltl.translate(text, state_based=sb).to_never()
            except Exception as e:  # noqa: BLE001
                failures.append((text, f"to_never() raised {type(e).__name__}: {e}"))
                continue
            if "never" not in never:
                failures.append((text, "to_never() has no 'never' block"))
                continue
            try:
                aut = spot.automaton(never)
            except Exception as e:  # noqa: BLE001
                failures.append((text, f"Spot cannot read our never claim ({e}):\n{never}"))
                continue
            if not spot.are_equivalent(aut, f):
                failures.append((text, f"never claim (state_based={sb}): {_counterexample(aut, f)}"))
    assert not failures, _report("to_never()", failures, 150)


def test_oracle_agrees_with_spot():
    """The test oracle itself (ltl_oracle) against Spot on its own random formulas/lassos."""
    rng = random.Random(SEED)
    bad = []
    for f in O.random_formulas(SEED, 200):
        aut = spot.translate(spot.formula(O.to_str(f)))
        for _ in range(6):
            u, v = O.random_lasso(rng)
            w = spot.parse_word(O.lasso_to_spot_word(u, v)).as_automaton()
            if aut.intersects(w) != O.holds(f, u, v):
                bad.append((O.to_str(f), f"{u} {v}"))
    assert not bad, bad[:MAX_REPORTED]


def test_state_count_against_spot(capsys):
    """Total states, ours vs spot.translate(f, "BA"), printed (the bar, 1.10x, is asserted
    in benchmarks/nba.py on the anchors' random set)."""
    ours = theirs = 0
    worse = []
    for text, f in formulas():
        a = mvltl.translate(text).num_states
        b = spot.translate(f, "BA").num_states()
        ours += a
        theirs += b
        if a > b:
            worse.append((a - b, text, a, b))
    worse.sort(reverse=True)
    with capsys.disabled():
        print(f"\n[spot-equivalence] total states over {len(formulas())} randltl formulas: "
              f"ours {ours}, Spot {theirs}, ratio {ours / max(theirs, 1):.3f}; "
              f"{len(worse)} formulas bigger than Spot's")
        for d, text, a, b in worse[:5]:
            print(f"    +{d}: {a} vs {b}  {text}")


def test_obligations_are_no_bigger_than_their_minimal_wdba():
    """For obligation properties (Spot's Manna-Pnueli classes B, G, S, O) the translation is at
    most as big as the minimal weak deterministic automaton (Spot's minimize_wdba): ours builds
    it and keeps it when it is smaller than the tableau's automaton (automata/wdba.hpp)."""
    failures = []
    checked = 0
    for text, f in formulas():
        if spot.mp_class(f) not in "BGSO":
            continue
        checked += 1
        ours = mvltl.translate(text).num_states
        wdba = spot.minimize_wdba(spot.translate(f))
        if ours > wdba.num_states():
            failures.append((text, f"{ours} states, minimal WDBA {wdba.num_states()}"))
    assert checked > 100
    assert not failures, _report("obligations vs minimize_wdba", failures, checked)


def _genltl_families(sizes) -> list[tuple[str, spot.formula]]:
    """(name, formula) for genltl's fixed sets and its parametric families at ``sizes`` (as
    benchmarks/nba.py builds them)."""
    import spot.gen as gen

    out = []
    for p in range(gen.LTL_BEGIN, gen.LTL_END):
        fixed = gen.ltl_pattern_max(p)
        for n in (range(1, fixed + 1) if fixed > 0 else sizes):
            try:
                f = gen.ltl_pattern(p, n, n) if gen.ltl_pattern_argc(p) == 2 else gen.ltl_pattern(p, n)
            except (RuntimeError, ValueError):
                continue
            out.append((gen.ltl_pattern_name(p), f))
    return out


def test_genltl_families_are_equivalent():
    """The published benchmark families (issue 15: the tableau's absorption, X-hoisting in the
    simplifier and the WDBA without a negation for syntactic obligations were tuned on them).
    Sizes 1 and 2. L(ours) ⊆ L(f) is checked on every formula (ours ∩ Spot's automaton of !f);
    L(f) ⊆ L(ours) on automata of at most 20 states (Spot's automaton of f ∩ the complement of
    ours: complementing the bigger ones takes minutes)."""
    failures = []
    fams = _genltl_families([1, 2])
    for name, f in fams:
        text = f.to_str("spot", True).replace("X[!]", "X")
        try:
            nba = mvltl.translate(text)
        except Exception as e:  # noqa: BLE001
            failures.append((text, f"{name}: translate raised {type(e).__name__}: {e}"))
            continue
        aut = spot.automaton(nba.to_hoa())
        # "low": the negations of kr-nlogn etc. take Spot minutes to post-process
        extra = aut.intersecting_run(spot.translate(spot.formula.Not(f), "low", "any"))
        missed = (spot.translate(f).intersecting_run(spot.complement(aut))
                  if nba.num_states <= 20 else None)
        if extra is not None or missed is not None:
            failures.append((text, f"{name}: {_counterexample(aut, f)}"))
    assert len(fams) > 250
    assert not failures, _report("genltl families", failures, len(fams))


def test_gf_guarantee_history_replay():
    """GF(guarantee) (translate.cpp, gf_guarantee; session 9): genltl's gf-equiv-xn sizes 1-4
    (`GF(a <-> X^n a)`) and X-heavy guarantees, equivalent to the formula and as small as Spot's
    automaton (2, 4, 7, 9 states on gf-equiv-xn)."""
    import spot.gen as gen

    cases = [gen.ltl_pattern(gen.LTL_GF_EQUIV_XN, n) for n in range(1, 5)]
    cases += [spot.formula(t) for t in ("GF((a & Xb) | XXc)", "GF(a xor XXb)", "GF((a & XXb) | (!a & Xc))",
                                         "GF(a & X(b <-> XXa))", "GF(a U (b & XXc))", "GF(X(a xor XXb))")]
    failures = []
    for f in cases:
        text = f.to_str("spot", True)
        nba = mvltl.translate(text)
        _check(text, f, nba.to_hoa(), failures)
    sizes = [mvltl.translate(f.to_str("spot", True)).num_states for f in cases[:4]]
    assert sizes == [2, 4, 7, 9]
    assert not failures, _report("GF(guarantee)", failures, len(cases))
