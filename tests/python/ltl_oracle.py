"""A small, independent LTL evaluator on lasso words, used as the tests' oracle.

Nothing here imports mvltl: the point is to check the C++ translator against code simple
enough to be read and believed.

Formulas are tuples:

    ("ap", name)  ("true",)  ("false",)
    (op, f)       op in  "!" "X" "F" "G"
    (op, f, g)    op in  "U" "R" "W" "M" "&" "|" "->" "<->" "xor"

A lasso word is ``(prefix, cycle)``: two lists of letters, each letter a set of AP names
(the APs that hold), ``cycle`` non-empty; the word is ``prefix cycle cycle cycle ...``.

Semantics: the word has ``n = len(prefix) + len(cycle)`` distinct suffixes, one per position
``0..n-1``; the successor of the last position wraps to ``len(prefix)``. Every subformula
gets a truth vector over these positions, bottom-up. ``U``/``F``/``M`` are least fixpoints
of their one-step unfolding, ``R``/``G``/``W`` greatest fixpoints, each computed by plain
iteration from all-False resp. all-True (at most n+1 rounds on n positions).
"""

from __future__ import annotations

import random
from typing import Iterable, Sequence

__all__ = [
    "APS",
    "UNARY",
    "BINARY",
    "evaluate",
    "holds",
    "to_str",
    "parse",
    "aps_of",
    "size",
    "random_formula",
    "random_lasso",
    "random_formulas",
    "random_lassos",
    "is_nnf",
    "is_boolean",
    "bool_eval",
    "lasso_to_spot_word",
    "OracleSyntaxError",
]

APS = ("a", "b", "c")
UNARY = ("!", "X", "F", "G")
BINARY = ("U", "R", "W", "M", "&", "|", "->", "<->", "xor")

Word = tuple[Sequence[set], Sequence[set]]


# --------------------------------------------------------------------------- evaluation


def _positions(prefix: Sequence[Iterable[str]], cycle: Sequence[Iterable[str]]):
    if len(cycle) == 0:
        raise ValueError("the cycle of a lasso must be non-empty")
    letters = [frozenset(x) for x in prefix] + [frozenset(x) for x in cycle]
    n = len(letters)
    succ = [i + 1 for i in range(n)]
    succ[-1] = len(prefix)
    return letters, succ


def _lfp(n, step):
    cur = [False] * n
    while True:
        new = [step(i, cur) for i in range(n)]
        if new == cur:
            return cur
        cur = new


def _gfp(n, step):
    cur = [True] * n
    while True:
        new = [step(i, cur) for i in range(n)]
        if new == cur:
            return cur
        cur = new


def evaluate(f, prefix, cycle) -> list[bool]:
    """Truth vector of ``f`` over the positions ``0..len(prefix)+len(cycle)-1`` of the lasso."""
    letters, succ = _positions(prefix, cycle)
    n = len(letters)
    memo: dict = {}

    def ev(g):
        if g in memo:
            return memo[g]
        op = g[0]
        if op == "ap":
            r = [g[1] in letters[i] for i in range(n)]
        elif op == "true":
            r = [True] * n
        elif op == "false":
            r = [False] * n
        elif op == "!":
            x = ev(g[1])
            r = [not x[i] for i in range(n)]
        elif op == "X":
            x = ev(g[1])
            r = [x[succ[i]] for i in range(n)]
        elif op == "F":  # mu Z. x | X Z
            x = ev(g[1])
            r = _lfp(n, lambda i, z: x[i] or z[succ[i]])
        elif op == "G":  # nu Z. x & X Z
            x = ev(g[1])
            r = _gfp(n, lambda i, z: x[i] and z[succ[i]])
        else:
            x, y = ev(g[1]), ev(g[2])
            if op == "&":
                r = [x[i] and y[i] for i in range(n)]
            elif op == "|":
                r = [x[i] or y[i] for i in range(n)]
            elif op == "->":
                r = [(not x[i]) or y[i] for i in range(n)]
            elif op == "<->":
                r = [x[i] == y[i] for i in range(n)]
            elif op == "xor":
                r = [x[i] != y[i] for i in range(n)]
            elif op == "U":  # mu Z. y | (x & X Z)
                r = _lfp(n, lambda i, z: y[i] or (x[i] and z[succ[i]]))
            elif op == "W":  # nu Z. y | (x & X Z)
                r = _gfp(n, lambda i, z: y[i] or (x[i] and z[succ[i]]))
            elif op == "R":  # nu Z. y & (x | X Z)
                r = _gfp(n, lambda i, z: y[i] and (x[i] or z[succ[i]]))
            elif op == "M":  # mu Z. y & (x | X Z)
                r = _lfp(n, lambda i, z: y[i] and (x[i] or z[succ[i]]))
            else:
                raise ValueError(f"unknown operator {op!r}")
        memo[g] = r
        return r

    return ev(f)


def holds(f, prefix, cycle) -> bool:
    """True iff the lasso word ``prefix cycle^omega`` satisfies ``f`` (a tuple or a string)."""
    if isinstance(f, str):
        f = parse(f)
    return evaluate(f, prefix, cycle)[0]


def bool_eval(f, letter) -> bool:
    """Value of a Boolean (temporal-operator-free) formula on one letter (a set of APs)."""
    if isinstance(f, str):
        f = parse(f)
    return evaluate(f, [], [letter])[0]


# --------------------------------------------------------------------------- printing


def to_str(f) -> str:
    """Fully parenthesised Spot-syntax string: every binary operation in parentheses."""
    op = f[0]
    if op == "ap":
        return f[1]
    if op in ("true", "false"):
        return op
    if op in UNARY:
        return f"{op}({to_str(f[1])})"
    return f"({to_str(f[1])}) {op} ({to_str(f[2])})"


def aps_of(f) -> set[str]:
    if f[0] == "ap":
        return {f[1]}
    out: set[str] = set()
    for g in f[1:]:
        out |= aps_of(g)
    return out


def size(f) -> int:
    """Number of nodes of the syntax tree."""
    if f[0] in ("ap", "true", "false"):
        return 1
    return 1 + sum(size(g) for g in f[1:])


def is_boolean(f) -> bool:
    """No temporal operator anywhere."""
    if f[0] in ("X", "F", "G", "U", "R", "W", "M"):
        return False
    return all(is_boolean(g) for g in f[1:] if isinstance(g, tuple))


def is_nnf(f) -> bool:
    """Negations only on APs, no ``->`` (``<->``/``xor`` are tolerated)."""
    op = f[0]
    if op == "!":
        return f[1][0] == "ap"
    if op == "->":
        return False
    if op in ("ap", "true", "false"):
        return True
    return all(is_nnf(g) for g in f[1:])


# --------------------------------------------------------------------------- parsing
#
# The grammar of the project's contract (low -> high):
#   '->' '<->' (right-assoc) ; '|' '||' (left) ; 'xor' (left) ; '&' '&&' (left) ;
#   'U' 'R' 'W' 'M' 'V' (right-assoc) ; unary '!' 'X' 'F' 'G' '[]' '<>'.
# APs are [a-z_][A-Za-z0-9_]* (except true/false/xor) or "double-quoted".


class OracleSyntaxError(ValueError):
    pass


_SYMBOLS = ["<->", "->", "&&", "||", "[]", "<>", "&", "|", "!", "(", ")"]


def _tokens(text: str):
    i, n = 0, len(text)
    out = []
    while i < n:
        ch = text[i]
        if ch.isspace():
            i += 1
            continue
        for s in _SYMBOLS:
            if text.startswith(s, i):
                out.append(s)
                i += len(s)
                break
        else:
            if ch == '"':
                j = text.find('"', i + 1)
                if j < 0:
                    raise OracleSyntaxError(f"unterminated quote at {i + 1}")
                out.append(("ap", text[i + 1 : j]))
                i = j + 1
            elif ch in "XFGURWMV":
                out.append(ch)
                i += 1
            elif ch in "01":
                out.append(ch)
                i += 1
            elif ch == "_" or ("a" <= ch <= "z"):
                j = i + 1
                while j < n and (text[j] == "_" or text[j].isascii() and text[j].isalnum()):
                    j += 1
                word = text[i:j]
                out.append(word if word in ("true", "false", "xor") else ("ap", word))
                i = j
            else:
                raise OracleSyntaxError(f"unexpected character {ch!r} at {i + 1}")
    return out


def parse(text: str):
    """Parse a formula in the contract's syntax into the tuple AST."""
    toks = _tokens(text)
    pos = 0

    def peek():
        return toks[pos] if pos < len(toks) else None

    def take():
        nonlocal pos
        t = peek()
        if t is None:
            raise OracleSyntaxError("unexpected end of formula")
        pos += 1
        return t

    def imp():
        left = disj()
        if peek() in ("->", "<->"):
            op = take()
            return (op, left, imp())
        return left

    def disj():
        left = xor()
        while peek() in ("|", "||"):
            take()
            left = ("|", left, xor())
        return left

    def xor():  # as Spot: xor binds tighter than | and looser than &
        left = conj()
        while peek() == "xor":
            take()
            left = ("xor", left, conj())
        return left

    def conj():
        left = temporal()
        while peek() in ("&", "&&"):
            take()
            left = ("&", left, temporal())
        return left

    def temporal():
        left = unary()
        if peek() in ("U", "R", "W", "M", "V"):
            op = take()
            return ("R" if op == "V" else op, left, temporal())
        return left

    def unary():
        t = peek()
        if t in ("!", "X", "F", "G", "[]", "<>"):
            take()
            op = {"[]": "G", "<>": "F"}.get(t, t)
            return (op, unary())
        return atom()

    def atom():
        t = take()
        if t == "(":
            f = imp()
            if take() != ")":
                raise OracleSyntaxError("expected ')'")
            return f
        if t in ("true", "1"):
            return ("true",)
        if t in ("false", "0"):
            return ("false",)
        if isinstance(t, tuple):
            return t
        raise OracleSyntaxError(f"unexpected token {t!r}")

    f = imp()
    if pos != len(toks):
        raise OracleSyntaxError(f"trailing input at token {toks[pos]!r}")
    return f


# --------------------------------------------------------------------------- generators


def random_formula(rng: random.Random, n: int, aps: Sequence[str] = APS):
    """A random formula with exactly ``n`` syntax-tree nodes, over ``aps``, all operators."""
    if n <= 1:
        r = rng.random()
        if r < 0.08:
            return ("true",)
        if r < 0.16:
            return ("false",)
        return ("ap", rng.choice(aps))
    if n == 2 or rng.random() < 0.35:
        return (rng.choice(UNARY), random_formula(rng, n - 1, aps))
    k = rng.randint(1, n - 2)
    return (rng.choice(BINARY), random_formula(rng, k, aps), random_formula(rng, n - 1 - k, aps))


def random_lasso(
    rng: random.Random,
    aps: Sequence[str] = APS,
    max_prefix: int = 4,
    max_cycle: int = 4,
    extra: Sequence[str] = ("zz",),
):
    """A random lasso ``(prefix, cycle)``; letters sometimes carry an AP not in ``aps``."""

    def letter():
        s = {p for p in aps if rng.random() < 0.5}
        if extra and rng.random() < 0.1:
            s.add(rng.choice(extra))
        return s

    prefix = [letter() for _ in range(rng.randint(0, max_prefix))]
    cycle = [letter() for _ in range(rng.randint(1, max_cycle))]
    return prefix, cycle


def random_formulas(seed: int, count: int, min_size: int = 2, max_size: int = 12, aps=APS):
    rng = random.Random(seed)
    return [random_formula(rng, rng.randint(min_size, max_size), aps) for _ in range(count)]


def random_lassos(seed: int, count: int, aps=APS, **kw):
    rng = random.Random(seed)
    return [random_lasso(rng, aps, **kw) for _ in range(count)]


def lasso_to_spot_word(prefix, cycle, aps: Sequence[str] = APS) -> str:
    """The lasso in the syntax of ``spot.parse_word`` (each letter a full cube over ``aps``)."""

    def cube(letter):
        if not aps:
            return "1"
        return " & ".join(p if p in letter else f"!{p}" for p in aps)

    body = "cycle{" + "; ".join(cube(x) for x in cycle) + "}"
    if prefix:
        return "; ".join(cube(x) for x in prefix) + "; " + body
    return body
