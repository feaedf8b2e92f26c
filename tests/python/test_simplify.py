"""The rewriting simplifications of ``mvltl.simplify_formula`` (issue 2), one test per rule.

For each rule ``lhs = rhs`` (Spot's basic rules of ``tl/simplify`` and LTL3BA's suspension
rules) three things are checked, in separate tests so a report says which one broke:

* the rule itself holds (oracle on random lassos; a failure there is a bug of this file);
* ``simplify_formula`` is sound on both sides (oracle);
* ``simplify_formula(lhs) == simplify_formula(rhs)``: the simplifier *normalises* the rule.
  A rule that the simplifier does not apply fails here on purpose.

Where two normal forms are possible (``F(a | b)`` vs ``F a | F b``, ``G(a & b)`` vs
``G a & G b``, ``X(a & b)`` vs ``X a & X b``) either is fine: only equality of the two
simplified strings is asserted.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ltl_oracle as O  # noqa: E402

import mvltl  # noqa: E402

LASSOS = O.random_lassos(4242, 400)


def equivalent(f, g) -> bool:
    return all(O.holds(f, u, v) == O.holds(g, u, v) for u, v in LASSOS)


def differing_lasso(f, g, lassos=LASSOS):
    for u, v in lassos:
        if O.holds(f, u, v) != O.holds(g, u, v):
            return u, v
    return None


# (name, lhs, rhs)
RULES = [
    # Boolean / NNF
    ("double negation", "!!a", "a"),
    ("NNF: not and", "!(a & b)", "!a | !b"),
    ("NNF: not or", "!(a | b)", "!a & !b"),
    ("NNF: not implies", "!(a -> b)", "a & !b"),
    ("implies", "a -> b", "!a | b"),
    ("NNF: not X", "!X a", "X !a"),
    ("NNF: not F", "!F a", "G !a"),
    ("NNF: not G", "!G a", "F !a"),
    ("NNF: not U", "!(a U b)", "!a R !b"),
    ("NNF: not R", "!(a R b)", "!a U !b"),
    ("NNF: not W", "!(a W b)", "!a M !b"),
    ("NNF: not M", "!(a M b)", "!a W !b"),
    ("NNF: not xor", "!(a xor b)", "a <-> b"),
    ("NNF: not equiv", "!(a <-> b)", "a xor b"),
    ("and commutes", "b & a", "a & b"),
    ("or commutes", "b | a", "a | b"),
    ("and associates", "(a & b) & c", "a & (b & c)"),
    ("or associates", "(a | b) | c", "a | (b | c)"),
    ("and idempotent", "a & a", "a"),
    ("or idempotent", "a | a", "a"),
    ("and true", "a & true", "a"),
    ("and false", "a & false", "false"),
    ("or true", "a | true", "true"),
    ("or false", "a | false", "a"),
    # constants under temporal operators
    ("X true", "X true", "true"),
    ("X false", "X false", "false"),
    ("F true", "F true", "true"),
    ("G false", "G false", "false"),
    ("true U a", "true U a", "F a"),
    ("false R a", "false R a", "G a"),
    ("a U true", "a U true", "true"),
    ("a R false", "a R false", "false"),
    ("false U a", "false U a", "a"),
    ("true R a", "true R a", "a"),
    ("a U false", "a U false", "false"),
    ("a W false", "a W false", "G a"),
    ("a M true", "a M true", "F a"),
    ("false W a", "false W a", "a"),
    ("true M a", "true M a", "a"),
    ("a U a", "a U a", "a"),
    ("a R a", "a R a", "a"),
    # idempotence of F/G, suspension (Spot basics, LTL3BA)
    ("F F a", "F F a", "F a"),
    ("G G a", "G G a", "G a"),
    ("F G F a", "F G F a", "G F a"),
    ("G F G a", "G F G a", "F G a"),
    ("X G F a", "X G F a", "G F a"),
    ("X F G a", "X F G a", "F G a"),
    ("F G F a (as F(GF a))", "F(G F a)", "G F a"),
    ("G(F G a)", "G(F G a)", "F G a"),
    ("a U GF b", "a U (G F b)", "G F b"),
    ("a R FG b", "a R (F G b)", "F G b"),
    ("a U F b", "a U F b", "F b"),
    ("a R G b", "a R G b", "G b"),
    ("F(a U b)", "F(a U b)", "F b"),
    ("G(a R b)", "G(a R b)", "G b"),
    ("F(a M b)", "F(a M b)", "F(a & b)"),
    ("G(a W b)", "G(a W b)", "G(a | b)"),
    ("GF(a & F b)", "G F(a & F b)", "G F a & G F b"),
    ("GF(a & F b) (LTL3BA, 3 goals)", "G F(a & F(b & F c))", "G F a & G F b & G F c"),
    ("F(a & GF b)", "F(a & G F b)", "F a & G F b"),
    ("G(a | FG b)", "G(a | F G b)", "G a | F G b"),
    ("GF(a | F b)", "G F(a | F b)", "G F(a | b)"),
    # distribution (normal forms F(a | b) and G(a & b))
    ("F a | F b = F(a | b)", "F a | F b", "F(a | b)"),
    ("G a & G b = G(a & b)", "G a & G b", "G(a & b)"),
    ("GF a | GF b = GF(a | b)", "G F a | G F b", "G F(a | b)"),
    ("FG a & FG b = FG(a & b)", "F G a & F G b", "F G(a & b)"),
    # X pushing
    ("X a & X b", "X a & X b", "X(a & b)"),
    ("X a | X b", "X a | X b", "X(a | b)"),
    ("F X a", "F X a", "X F a"),
    ("G X a", "G X a", "X G a"),
    ("X a U X b", "X a U X b", "X(a U b)"),
    ("X a R X b", "X a R X b", "X(a R b)"),
    # U/R absorption and merging
    ("a U (a U b)", "a U (a U b)", "a U b"),
    ("(a U b) U b", "(a U b) U b", "a U b"),
    ("a R (a R b)", "a R (a R b)", "a R b"),
    ("(a R b) R b", "(a R b) R b", "a R b"),
    ("(a U b) | (a U c)", "(a U b) | (a U c)", "a U (b | c)"),
    ("(a U c) & (b U c)", "(a U c) & (b U c)", "(a & b) U c"),
    ("(a R b) & (a R c)", "(a R b) & (a R c)", "a R (b & c)"),
    ("(a R c) | (b R c)", "(a R c) | (b R c)", "(a | b) R c"),
    ("a U b | b", "(a U b) | b", "a U b"),
    ("a R b & b", "(a R b) & b", "a R b"),
    # classes (session 9): a R e is eventual, a U u universal
    ("F(a R F b)", "F(a R F b)", "a R F b"),
    ("G(a U G b)", "G(a U G b)", "a U G b"),
    ("F(a R (F b & F c))", "F(a R (F b & F c))", "a R (F b & F c)"),
    ("G b | F(!b & e) = b W (!b & e)", "G !a | F(a & F b)", "!a W (a & F b)"),
    ("G b | F(!b & e), two eventuals", "G b | F(!b & F c & (d U F e))", "b W (!b & F c & F e)"),
]

IDS = [r[0] for r in RULES]


@pytest.mark.parametrize("name, lhs, rhs", RULES, ids=IDS)
def test_rule_holds(name, lhs, rhs):
    assert equivalent(O.parse(lhs), O.parse(rhs)), f"{name}: {differing_lasso(O.parse(lhs), O.parse(rhs))}"


@pytest.mark.parametrize("name, lhs, rhs", RULES, ids=IDS)
def test_simplifier_is_sound_on_rule(name, lhs, rhs):
    for side in (lhs, rhs):
        s = mvltl.simplify_formula(side)
        g = O.parse(s)
        assert equivalent(g, O.parse(side)), (
            f"simplify_formula({side!r}) = {s!r}, differs on {differing_lasso(g, O.parse(side))}"
        )
        assert O.is_nnf(g), f"simplify_formula({side!r}) = {s!r} is not in NNF"


@pytest.mark.parametrize("name, lhs, rhs", RULES, ids=IDS)
def test_rule_is_normalised(name, lhs, rhs):
    sl, sr = mvltl.simplify_formula(lhs), mvltl.simplify_formula(rhs)
    assert sl == sr, f"{name}: simplify({lhs!r}) = {sl!r} but simplify({rhs!r}) = {sr!r}"


RANDOM = [O.to_str(f) for f in O.random_formulas(777, 1500, 2, 14)]


def _assert_none(failures):
    failures.sort(key=len)
    assert not failures, f"{len(failures)} of {len(RANDOM)} fail:\n" + "\n".join(failures[:15])


def test_simplify_is_sound_and_nnf_on_random_formulas():
    failures = []
    for text in RANDOM:
        s = mvltl.simplify_formula(text)
        g = O.parse(s)
        if not O.is_nnf(g):
            failures.append(f"{text!r} -> {s!r}: not NNF")
        d = differing_lasso(O.parse(text), g, LASSOS[:100])
        if d is not None:
            failures.append(f"{text!r} -> {s!r}: differs on {d}")
    _assert_none(failures)


def test_simplify_is_idempotent_on_random_formulas():
    """A normal form: simplifying twice changes nothing (else the string comparisons of
    test_rule_is_normalised would depend on the order rules happen to fire in)."""
    failures = []
    for text in RANDOM:
        s = mvltl.simplify_formula(text)
        again = mvltl.simplify_formula(s)
        if again != s:
            failures.append(f"{text!r} -> {s!r} -> {again!r}")
    _assert_none(failures)


def test_simplify_reports_syntax_errors():
    with pytest.raises(mvltl.LtlSyntaxError):
        mvltl.simplify_formula("a U")


def test_simplify_accepts_spin_syntax():
    assert mvltl.simplify_formula("[]<> a && <>[] b") == mvltl.simplify_formula("G F a & F G b")
