"""The LTL parser and printer (issue 2), the parser fuzz test, and the `mvplan ltl2nba` CLI.

Structure is checked through the printer: ``str(parse_formula(x)) == str(parse_formula(y))``
with ``y`` the explicitly parenthesised reading; meaning is checked independently by the
test oracle (``ltl_oracle``), which has its own parser of the contract's grammar:

    low -> high:  '->' '<->' (right)  |  '|' '||' (left)  |  'xor' (left)  |  '&' '&&' (left)
                  |  'U' 'R' 'W' 'M' 'V' (right)  |  unary '!' 'X' 'F' 'G' '[]' '<>'
"""

from __future__ import annotations

import json
import random
import shutil
import subprocess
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

SEED = 12345
LASSOS = O.random_lassos(99, 60, aps=("a", "b", "c"))


def parse(text: str) -> str:
    return str(mvltl.parse_formula(text))


def equivalent(f, g, lassos=LASSOS) -> bool:
    """Oracle equivalence of two oracle ASTs on the test lassos (over a, b, c)."""
    return all(O.holds(f, u, v) == O.holds(g, u, v) for u, v in lassos)


def assert_reads_as(text: str, explicit: str):
    got = parse(text)
    assert got == parse(explicit), f"{text!r} parsed as {got!r}, expected the reading {explicit!r}"
    assert equivalent(O.parse(got), O.parse(explicit)), f"{text!r} printed as {got!r}"


# --------------------------------------------------------------------------- syntax features


@pytest.mark.parametrize(
    "text",
    ["a", "!a", "X a", "F a", "G a", "a U b", "a R b", "a W b", "a M b", "a & b", "a | b",
     "a -> b", "a <-> b", "a xor b", "true", "false", "a && b", "a || b", "[] a", "<> a",
     "a V b", "G !o & GF g1", "F(g1 & F(g2 & F g3))"],
)
def test_each_operator_parses_prints_and_means_itself(text):
    p = parse(text)
    assert parse(p) == p, f"{text!r} printed as {p!r}, which re-prints as {parse(p)!r}"
    assert equivalent(O.parse(p), O.parse(text)), f"{text!r} printed as {p!r}"


@pytest.mark.parametrize(
    "text, explicit",
    [
        ("a | b & c", "a | (b & c)"),
        ("a & b | c", "(a & b) | c"),
        ("a -> b | c", "a -> (b | c)"),
        ("a | b -> c", "(a | b) -> c"),
        ("a -> b -> c", "a -> (b -> c)"),
        ("a <-> b <-> c", "a <-> (b <-> c)"),
        ("a -> b <-> c", "a -> (b <-> c)"),
        ("a <-> b -> c", "a <-> (b -> c)"),
        ("a xor b | c", "(a xor b) | c"),
        ("a | b xor c", "a | (b xor c)"),
        ("a xor b & c", "a xor (b & c)"),
        ("a & b U c", "a & (b U c)"),
        ("a U b & c", "(a U b) & c"),
        ("a U b U c", "a U (b U c)"),
        ("a R b U c", "a R (b U c)"),
        ("a U b R c", "a U (b R c)"),
        ("a W b M c", "a W (b M c)"),
        ("a M b W c", "a M (b W c)"),
        ("a U b -> c", "(a U b) -> c"),
        ("a | b U c", "a | (b U c)"),
        ("!a U b", "(!a) U b"),
        ("X a U b", "(X a) U b"),
        ("F a U G b", "(F a) U (G b)"),
        ("G a -> F b", "(G a) -> (F b)"),
        ("X a & b", "(X a) & b"),
        ("! a & b", "(!a) & b"),
        ("!X F G a", "!(X(F(G(a))))"),
        ("G F a", "G(F(a))"),
        ("GFa", "G(F(a))"),
        ("XXa", "X(X(a))"),
        ("!!a", "!(!(a))"),
        ("a && b || c", "(a & b) | c"),
        ("a || b && c", "a | (b & c)"),
        ("((a))", "a"),
    ],
)
def test_precedence_and_associativity(text, explicit):
    assert_reads_as(text, explicit)


@pytest.mark.parametrize(
    "text, explicit",
    [
        ("[] a", "G a"),
        ("<> a", "F a"),
        ("[]<>a", "G F a"),
        ("<>[]a", "F G a"),
        ("[](a -> <>b)", "G(a -> F b)"),
        ("a V b", "a R b"),
        ("!a V b U c", "(!a) R (b U c)"),
        ("[] a V b", "(G a) R b"),
        ("a V b V c", "a R (b R c)"),
        ("<>a && []b || c", "((F a) & (G b)) | c"),
    ],
)
def test_spin_syntax(text, explicit):
    assert_reads_as(text, explicit)


@pytest.mark.parametrize("one, other", [("1", "true"), ("0", "false"), ("true", "!false")])
def test_constants(one, other):
    assert O.parse(parse(one)) in (("true",), ("false",))
    assert equivalent(O.parse(parse(one)), O.parse(other))


@pytest.mark.parametrize(
    "text, name",
    [("_x", "_x"), ("a1", "a1"), ("aB_9", "aB_9"), ("trueish", "trueish"), ("falsey", "falsey"),
     ("xorx", "xorx"), ("aUb", "aUb"), ("g12", "g12"), ("ginit", "ginit")],
)
def test_identifier_aps(text, name):
    assert O.parse(parse(text)) == ("ap", name)


@pytest.mark.parametrize(
    "text, expected",
    [
        ('"a b"', ("ap", "a b")),
        ('"true"', ("ap", "true")),
        ('"G"', ("ap", "G")),
        ('"x" & y', ("&", ("ap", "x"), ("ap", "y"))),
        ('"a b" U "c-d"', ("U", ("ap", "a b"), ("ap", "c-d"))),
        ('G "Robot.at(1,2)"', ("G", ("ap", "Robot.at(1,2)"))),
    ],
)
def test_quoted_aps(text, expected):
    p = parse(text)
    assert parse(p) == p, f"{text!r} printed as {p!r}, which re-prints as {parse(p)!r}"
    got = O.parse(p)
    if got != expected:  # & may be printed with its operands in another order
        assert got[0] == expected[0] and sorted(map(str, got[1:])) == sorted(map(str, expected[1:])), p


def test_quoted_identifier_is_the_same_ap():
    assert parse('"a" & b') == parse("a & b")


def test_quoted_ap_reaches_the_automaton():
    nba = mvltl.translate('G !"in obstacle" & F "goal 1"')
    assert sorted(nba.aps) == ["goal 1", "in obstacle"]
    assert nba.accepts_lasso(prefix=[{"goal 1"}], cycle=[set()])
    assert not nba.accepts_lasso(prefix=[{"goal 1", "in obstacle"}], cycle=[set()])


def test_whitespace():
    assert parse("a\n&\tb") == parse("a & b")
    assert parse("  G   F  a  ") == parse("G F a")


def test_size():
    assert mvltl.parse_formula("a").size == 1
    assert mvltl.parse_formula("X a").size == 2
    assert mvltl.parse_formula("a U b").size == 3
    assert mvltl.parse_formula("G F a").size == 3


# --------------------------------------------------------------------------- errors


def _error(text: str) -> mvltl.LtlSyntaxError:
    with pytest.raises(mvltl.LtlSyntaxError) as info:
        mvltl.parse_formula(text)
    return info.value


def test_syntax_error_is_a_value_error():
    assert issubclass(mvltl.LtlSyntaxError, ValueError)
    with pytest.raises(ValueError):
        mvltl.parse_formula("a U")


@pytest.mark.parametrize(
    "text, column, wanted",
    [
        ("a U", 4, "formula"),
        ("a & (b", 7, ")"),
        ("", 1, "formula"),
        ("(a", 3, ")"),
        ("a)", 2, None),
        ("a b", 3, None),
        ("& a", 1, "formula"),
        ("a & & b", 5, "formula"),
        ("a $ b", 3, None),
        ("!", 2, "formula"),
        ("G", 2, "formula"),
        ("X (", 4, "formula"),
        ("a -> ", 6, "formula"),
        ("A", 1, None),
        ("a U U b", 5, "formula"),
        ("2", 1, None),
        ("a & b)", 6, None),
        ("G(a -> F b", 11, ")"),
    ],
)
def test_syntax_error_column_and_message(text, column, wanted):
    e = _error(text)
    assert e.column == column, f"{text!r}: column {e.column}, expected {column}; message {e}"
    msg = str(e).lower()
    assert "expected" in msg, f"{text!r}: message {e!s} does not say what was expected"
    if wanted is not None:
        assert wanted in msg, f"{text!r}: message {e!s} does not mention {wanted!r}"


def test_contract_error_message():
    assert "expected a formula" in str(_error("a U")).lower()


@pytest.mark.parametrize("text", ['"abc', 'a & "b', "   ", "a <- b", "a - > b", "a [ ] b", "< > a"])
def test_other_errors(text):
    e = _error(text)
    assert isinstance(e.column, int) and 1 <= e.column <= len(text) + 1, e.column


# --------------------------------------------------------------------------- fuzzing

GRAMMAR_CHARS = ' \tabc_xyz019()!&|-<>[]XFGURWMV"'
TOKENS = ["a", "b", "c", "_x", "g1", '"q r"', "true", "false", "1", "0", "!", "X", "F", "G",
          "[]", "<>", "U", "R", "W", "M", "V", "&", "&&", "|", "||", "->", "<->", "xor",
          "(", ")", "(", ")"]


def _check_one(s: str, failures: list, differential: bool):
    """Parse or LtlSyntaxError, nothing else; what parses round-trips through str()."""
    try:
        f = mvltl.parse_formula(s)
    except mvltl.LtlSyntaxError as e:
        col = e.column
        if not isinstance(col, int) or col < 1 or (s.isascii() and col > len(s) + 1):
            failures.append((s, f"LtlSyntaxError with column {col!r}"))
        if differential:
            try:
                O.parse(s)
                failures.append((s, f"the oracle's parser accepts it, ours says: {e}"))
            except O.OracleSyntaxError:
                pass
        return
    except Exception as e:  # noqa: BLE001 - any other exception is the finding
        failures.append((s, f"{type(e).__name__}: {e}"))
        return
    p = str(f)
    try:
        again = str(mvltl.parse_formula(p))
    except Exception as e:  # noqa: BLE001
        failures.append((s, f"printed as {p!r}, which does not re-parse: {e}"))
        return
    if again != p:
        failures.append((s, f"printed as {p!r}, re-printed as {again!r}"))
    if differential:
        try:
            ref = O.parse(s)
        except O.OracleSyntaxError as e:
            failures.append((s, f"ours accepts it (as {p!r}), the oracle's parser does not: {e}"))
            return
        if not equivalent(O.parse(p), ref, LASSOS[:20]):
            failures.append((s, f"printed as {p!r}, which means something else"))


def _assert_no_failures(what, failures, n):
    failures.sort(key=lambda x: len(x[0]))
    assert not failures, f"{what}: {len(failures)} of {n} inputs fail (seed {SEED}):\n" + "\n".join(
        f"  {s!r}: {d}" for s, d in failures[:15]
    )


def test_fuzz_random_bytes():
    rng = random.Random(SEED)
    failures = []
    n = 10_000
    for i in range(n):
        k = rng.randint(0, 24)
        if i % 2:  # any byte
            s = bytes(rng.randrange(256) for _ in range(k)).decode("latin-1")
        else:  # bytes of the grammar's alphabet: far more of these parse
            s = "".join(rng.choice(GRAMMAR_CHARS) for _ in range(k))
        _check_one(s, failures, differential=False)
    _assert_no_failures("random bytes", failures, n)


_SPELLINGS = {"&": ["&", "&&"], "|": ["|", "||"], "G": ["G", "[]"], "F": ["F", "<>"],
              "R": ["R", "V"], "true": ["true", "1"], "false": ["false", "0"]}


def _formula_tokens(f, rng) -> list[str]:
    """Tokens of a random formula in random spellings, with random parentheses dropped."""
    op = f[0]
    if op == "ap":
        return [f[1]]
    if op in ("true", "false"):
        return [rng.choice(_SPELLINGS[op])]
    spell = rng.choice(_SPELLINGS.get(op, [op]))
    if op in O.UNARY:
        inner = _formula_tokens(f[1], rng)
        return [spell] + (["(", *inner, ")"] if rng.random() < 0.5 else inner)
    left, right = _formula_tokens(f[1], rng), _formula_tokens(f[2], rng)
    out = left + [spell] + right
    return ["(", *out, ")"] if rng.random() < 0.6 else out


def _mutate(toks, rng) -> list[str]:
    toks = list(toks)
    for _ in range(rng.choice([0, 0, 1, 1, 2])):
        k = rng.randrange(len(toks) + 1)
        r = rng.random()
        if r < 0.4 and toks:
            del toks[min(k, len(toks) - 1)]
        elif r < 0.7:
            toks.insert(k, rng.choice(TOKENS))
        elif toks:
            toks[min(k, len(toks) - 1)] = rng.choice(TOKENS)
    return toks or [rng.choice(TOKENS)]


def test_fuzz_token_soup():
    """Random token sequences (pure soups, and mutated token streams of random formulas):
    ours and the oracle's parser must agree on accept/reject, and on the meaning of what
    both accept."""
    rng = random.Random(SEED + 1)
    failures = []
    n = 10_000
    accepted = 0
    for i in range(n):
        if i % 2:
            toks = [rng.choice(TOKENS) for _ in range(rng.randint(1, 14))]
        else:
            f = O.random_formula(rng, rng.randint(1, 10))
            toks = _mutate(_formula_tokens(f, rng), rng)
        s = "".join(t + rng.choice(["", " ", " ", "  "]) for t in toks)
        _check_one(s, failures, differential=True)
        try:
            O.parse(s)
            accepted += 1
        except O.OracleSyntaxError:
            pass
    _assert_no_failures("token soup", failures, n)
    assert accepted > 2000, f"only {accepted} token soups parse: the generator needs fixing"


def test_fuzz_random_formulas_round_trip():
    """Printed random formulas (fully parenthesised) parse, and print stably."""
    failures = []
    for f in O.random_formulas(SEED, 2000, 1, 20):
        _check_one(O.to_str(f), failures, differential=True)
    _assert_no_failures("random formulas", failures, 2000)


@pytest.mark.parametrize(
    "pattern",
    ['"(" * N + "a" + ")" * N', '"!" * N + "a"', '"X" * N + "a"', '"a U " * N + "b"',
     '"a & " * N + "b"', '"(" * N'],
    ids=["parens", "not", "next", "until", "and", "open"],
)
def test_deep_nesting_does_not_crash(pattern):
    """100k-deep input: parse or LtlSyntaxError, never a stack overflow (run in a child
    process so that a crash is reported instead of killing the test run)."""
    code = (
        "import mvltl\n"
        "N = 100_000\n"
        f"s = {pattern}\n"
        "try:\n"
        "    f = mvltl.parse_formula(s)\n"
        "    print('parsed', len(str(f)))\n"
        "except mvltl.LtlSyntaxError as e:\n"
        "    print('error at column', e.column)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, (
        f"parse_formula({pattern}) with N=100000 exited with {r.returncode}\n{r.stderr[-2000:]}"
    )


# --------------------------------------------------------------------------- mvplan ltl2nba


def _mvplan() -> str:
    exe = Path(sys.executable).parent / "mvplan"
    if exe.exists():
        return str(exe)
    found = shutil.which("mvplan")
    if found:
        return found
    pytest.fail(f"mvplan is not installed: neither {exe} nor on PATH (run `make build`)")


def _run(*args, timeout=60):
    return subprocess.run([_mvplan(), *args], capture_output=True, text=True, timeout=timeout)


CLI_FORMULA = "G !o & F(g1 & F g2) & GF g3"


@pytest.mark.parametrize("fmt", ["hoa", "dot", "json", "never"])
def test_cli_formats(fmt):
    r = _run("ltl2nba", CLI_FORMULA, "--format", fmt)
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert out.strip(), "no output"
    if fmt == "hoa":
        assert out.startswith("HOA: v1")
        assert spot.are_equivalent(spot.automaton(out), spot.formula(CLI_FORMULA))
        assert spot.automaton(out).num_states() == mvltl.translate(CLI_FORMULA).num_states
    elif fmt == "dot":
        assert "digraph" in out
    elif fmt == "json":
        json.loads(out)
    else:
        assert "never" in out
        assert spot.are_equivalent(spot.automaton(out), spot.formula(CLI_FORMULA))


def test_cli_default_format_and_spin_syntax():
    r = _run("ltl2nba", "[]<> a && [] !b")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip()


def test_cli_bad_formula():
    r = _run("ltl2nba", "G (a & ")
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "column" in r.stderr.lower(), r.stderr
    r = _run("ltl2nba", "a U")
    assert r.returncode == 2 and "column" in r.stderr.lower(), r.stderr


def test_cli_bad_usage():
    r = _run("ltl2nba", "a", "--format", "xml")
    assert r.returncode != 0 and r.stderr.strip()
    r = _run("ltl2nba")
    assert r.returncode != 0 and r.stderr.strip()


def test_cli_help():
    r = _run("--help")
    assert r.returncode == 0 and "ltl2nba" in r.stdout, (r.returncode, r.stdout, r.stderr)
    r = _run("ltl2nba", "--help")
    assert r.returncode == 0 and "--format" in r.stdout, (r.returncode, r.stdout, r.stderr)


# The translation budget (issue 16, item 5): `F a0 & ... & F a13` (2^14 states, 3^14 edges) ran
# for over a minute in 3.4 GB. Under a 1 GB address-space limit it must end with exit 2 and a
# message naming the limit, never a signal or MemoryError.
MANY_F = " & ".join(f"F a{i}" for i in range(14))


@pytest.mark.skipif(sys.platform != "linux", reason="ulimit -v is Linux-specific here")
def test_cli_translation_budget_under_ulimit():
    r = subprocess.run(["bash", "-c", f'ulimit -v 1000000; exec "{_mvplan()}" ltl2nba "{MANY_F}"'],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "max_edges = 200000" in r.stderr and "--max-edges" in r.stderr, r.stderr
    r = _run("ltl2nba", "F a & F b & F c", "--max-states", "4")
    assert r.returncode == 2 and "max_states = 4" in r.stderr, (r.returncode, r.stderr)
    r = _run("ltl2nba", "F a & F b & F c", "--max-states=8", "--max-edges", "0", "--time-limit", "30")
    assert r.returncode == 0 and "States: 8" in r.stdout, (r.returncode, r.stderr)
    r = _run("ltl2nba", "F a", "--max-states", "-1")
    assert r.returncode == 2 and "non-negative integer" in r.stderr, r.stderr


def test_python_translation_budget():
    with pytest.raises(mvltl.TranslationLimitError) as info:
        mvltl.translate("F a & F b & F c", max_states=4)
    assert info.value.limit == "max_states" and "max_states = 4" in str(info.value)
    with pytest.raises(mvltl.TranslationLimitError) as info:
        mvltl.translate("F a & F b & F c & F d & F e", time_limit=1e-9)
    assert info.value.limit == "time_limit"
    assert mvltl.translate("F a & F b & F c", max_states=8).num_states == 8
    r = subprocess.run([sys.executable, "-m", "mvltl", "translate", "F a & F b & F c", "--max-edges", "5"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "max_edges = 5" in r.stderr and "--max-edges" in r.stderr, r.stderr


# Determinism (issue 12, item 4): the same formula, the same HOA text, in a fresh interpreter and
# in this one after other translations (the intern table's ids used to leak into the order).
PHI1_INF = "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))"


def test_translation_does_not_depend_on_earlier_translations():
    formulas = [PHI1_INF, "G !o & F (g1 & F (g2 & F (g3 & F ginit)))", "G((p0 & XFp1) -> XF(p1 & Fp2))",
                "GF p -> GF q", "(a U b) W (c R !a) & F(b <-> X c)"]
    code = ("import sys, mvltl\n"
            "for f in sys.argv[1:]:\n"
            "    sys.stdout.write(mvltl.translate(f).to_hoa() + '\\0')\n")
    fresh = subprocess.run([sys.executable, "-c", code, *formulas], capture_output=True, text=True, timeout=120)
    assert fresh.returncode == 0, fresh.stderr
    for f in ["G !o & F g1 & F g2 & F g3", "F(ginit & X g3) | G(g2 U g1)", "!(" + PHI1_INF + ")"]:
        mvltl.translate(f)
    here = [mvltl.translate(f).to_hoa() for f in reversed(formulas)][::-1]
    assert fresh.stdout.split("\0")[:-1] == here
