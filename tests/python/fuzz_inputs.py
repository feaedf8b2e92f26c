"""Generated hostile inputs for tests/python/test_fuzz_inputs.py (issue 16): specs, formulas and
HOA automata, deterministic for a seed. Each generator returns a list of ``Case``: the files
to write and the planning arguments (an optional ``--task`` formula or ``--nba`` file).

Also a driver (``python fuzz_inputs.py CASES.json``) that runs every case in one process through
``mvltl.cli.main`` and the Python API and prints one JSON line per case, so that a case that
crashes the interpreter is a signal of the driver, named by its last "start" line."""
from __future__ import annotations

import contextlib
import io
import json
import math
import random
import sys
import time
from dataclasses import asdict, dataclass, field

BASE = {
    "dimension": 2,
    "bounds": [[0, 4], [0, 4]],
    "robot": {"radius": 0.2},
    "start": [1, 1],
    "obstacles": [{"type": "box", "min": [1.8, 0.2], "max": [2.2, 2.5]},
                  {"type": "sphere", "center": [3, 3.2], "radius": 0.3}],
    "regions": {"a": {"type": "sphere", "center": [3, 1], "radius": 0.4},
                "b": {"type": "polygon", "vertices": [[0.3, 3], [1, 3], [1, 3.7]]}},
    "task": "G !o & F a & F b",
    "planner": {"step": 0.5, "iterations": 30, "seed": 0},
}

#: Values put in place of a number, a list or a mapping of the spec.
HOSTILE_VALUES = [1e155, -1e155, 1.7e308, -1.7e308, 1e9 + 1, 1e-300, -1e-300, 0, -1, 2**64, -(2**63) - 1,
                  ".nan", ".inf", "-.inf", "nan", "1e400", True, None, "", "x" * 5000, "\u2227\u00e9", [], {},
                  [1], [1, 2, 3, 4], [[0, 1]] * 3, {"type": "cube"}, [[1e155, 1e155], [-1e155, 1e155]],
                  [[0, 1e-12], [0, 4]], [[5, 4], [0, 4]]]

FORMULA_TOKENS = ["G", "F", "X", "U", "R", "W", "M", "!", "&", "|", "->", "<->", "(", ")", "a", "b", "o", "zz",
                  "true", "false", "1", "0", "[]", "<>", "&&", "||", "\u2227", "\u25a1", "\u00ac", "#", "\"a\"",
                  "'", "\\", " ", "  ", "\t", "\x7f", "ap_very_long_" + "x" * 300]


@dataclass
class Case:
    name: str
    spec: str                       # spec text (written as bytes: it may be invalid UTF-8 on purpose)
    task: str | None = None
    nba: str | None = None          # HOA text
    raw: bool = field(default=False)  # spec holds "\udcXX" surrogates for raw bytes (latin-1 round trip)


def _set_path(data, path, value):
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def _paths(node, prefix=()):
    """Every key path of ``node`` (mappings and lists), leaves and inner nodes."""
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, prefix + (i,))
    return out


def _scaled(node, factor):
    """Every number of ``node`` (but the dimension and planner counts) times ``factor``: a valid
    world at another scale (1e150: squared distances overflow; 1e-300: they underflow)."""
    if isinstance(node, dict):
        return {k: v if k in ("dimension", "iterations", "seed") else _scaled(v, factor) for k, v in node.items()}
    if isinstance(node, list):
        return [_scaled(v, factor) for v in node]
    return node * factor if isinstance(node, (int, float)) and not isinstance(node, bool) else node


def spec_cases(rng: random.Random, count: int) -> list[Case]:
    # The issue's own inputs first: the world at 1e155 (the SIGSEGV), bounds of +-1.7e308.
    cases = [Case("spec-scaled-1e155", json.dumps(_scaled(BASE, 1e155))),
             Case("spec-bounds-1.7e308", json.dumps(dict(BASE, bounds=[[-1.7e308, 1.7e308], [-1.7e308, 1.7e308]])))]
    for i in range(count - len(cases)):
        data = json.loads(json.dumps(BASE))
        kind = rng.choice(["value", "value", "value", "scale", "polygon", "text", "deep", "bytes"])
        if kind == "scale":
            text = json.dumps(_scaled(data, rng.choice([1e-300, 1e-12, 1e-6, 1e6, 1e12, 1e150, 1e300])))
        elif kind == "value":
            for _ in range(rng.randint(1, 3)):
                path = rng.choice(_paths(data))
                _set_path(data, path, rng.choice(HOSTILE_VALUES))
            text = json.dumps(data, allow_nan=True)
        elif kind == "polygon":
            n = rng.choice([3, 4, 50, 20_001])
            verts = [[rng.uniform(0, 4), rng.uniform(0, 4)] for _ in range(n)]
            if rng.random() < 0.3:
                verts = [[2, 2], [3, 3], [3, 2], [2, 3]]          # bow-tie
            data["obstacles"].append({"type": "polygon", "vertices": verts})
            text = json.dumps(data)
        elif kind == "deep":
            depth = rng.choice([70, 1000, 100_000])
            text = json.dumps(data)[:-1] + ', "description": ' + "[" * depth + "]" * depth + "}"
        elif kind == "bytes":
            text = json.dumps(data)
            at = rng.randrange(len(text))
            junk = "".join(chr(rng.choice([0x00, 0x80, 0xC0, 0xFF, 0xE2, 0x09, 0x0B, 0x1B])) for _ in range(3))
            cases.append(Case(f"spec{i}-bytes", text[:at] + junk + text[at:], raw=True))
            continue
        else:  # text-level damage of the YAML form
            text = json.dumps(data, indent=2)
            op = rng.choice(["truncate", "duplicate", "swap", "tabs"])
            if op == "truncate":
                text = text[: rng.randrange(len(text))]
            elif op == "duplicate":
                lines = text.splitlines()
                k = rng.randrange(len(lines))
                text = "\n".join(lines[:k] + [lines[k]] + lines[k:])
            elif op == "swap":
                a, b = rng.randrange(len(text)), rng.randrange(len(text))
                chars = list(text)
                chars[a], chars[b] = chars[b], chars[a]
                text = "".join(chars)
            else:
                text = text.replace("  ", "\t")
        cases.append(Case(f"spec{i}-{kind}", text))
    return cases


def formula_cases(rng: random.Random, count: int) -> list[Case]:
    base = json.dumps(dict(BASE, planner={"step": 0.5, "iterations": 30}))
    cases = []
    for i in range(count):
        kind = rng.choice(["tokens", "tokens", "tokens", "deep", "long"])
        if kind == "tokens":
            formula = " ".join(rng.choice(FORMULA_TOKENS) for _ in range(rng.randint(1, 25)))
        elif kind == "deep":
            d = rng.choice([100, 700, 5000, 20_000])   # argv: one argument holds at most 128 KiB
            formula = rng.choice(["(" * d + "a" + ")" * d, "!" * d + "a", "F " * d + "a", "a & " * d + "b"])
        else:
            formula = " & ".join(rng.choice(["F a", "G !o", "F b", "G F a", "a U b"]) for _ in range(rng.randint(5, 60)))
        cases.append(Case(f"formula{i}-{kind}", base, task=formula))
    return cases


VALID_HOA = """HOA: v1
name: "G!o & Fa"
States: 2
Start: 0
AP: 2 "a" "o"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc
--BODY--
State: 0
[0&!1] 1
[!1] 0
State: 1 {0}
[!1] 1
--END--
"""


def hoa_cases(rng: random.Random, count: int) -> list[Case]:
    base = json.dumps(BASE)
    lines = VALID_HOA.splitlines()
    replacements = {
        "States: 2": ["States: 1000000000", "States: -1", f"States: {2**70}", "States: 0", "States: x", "States: 1"],
        "Start: 0": ["Start: 7", "Start: -1", "Start: 0 & 1", "Start: 99999999999999999999"],
        'AP: 2 "a" "o"': ['AP: 3 "a" "o"', 'AP: 100 "a"', 'AP: 2 "a" "zz"', 'AP: 2 "a" "a"', 'AP: -2',
                          'AP: 2 "\u2227" "o"', 'AP: 65 ' + " ".join(f'"p{k}"' for k in range(65))],
        "Acceptance: 1 Inf(0)": ["Acceptance: 2 Inf(0)&Inf(1)", "Acceptance: 1 Fin(0)", "Acceptance: 0 t",
                                 "Acceptance: 1 Inf(5)"],
        "[0&!1] 1": ["[0&!1] 5", "[7] 1", "[0&] 1", "[0&!1] -1", "[0&!1] 1 {9}", "[" + "!" * 10000 + "0] 1"],
        "State: 1 {0}": ["State: 7 {0}", "State: 0 {0}", "State: 1 {0 1 2}", "State: -3"],
    }
    cases = []
    for i in range(count):
        out = list(lines)
        kind = rng.choice(["field", "field", "field", "drop", "truncate", "repeat"])
        if kind == "field":
            for _ in range(rng.randint(1, 2)):
                key = rng.choice(list(replacements))
                if key in out:
                    out[out.index(key)] = rng.choice(replacements[key])
        elif kind == "drop":
            del out[rng.randrange(len(out))]
        elif kind == "truncate":
            out = out[: rng.randrange(len(out))]
        else:  # many states, all declared (stays under the size limit)
            n = rng.choice([500, 2000])   # larger: the planner's set-up ignores the time limit (issue 16, item 5)
            body = [f"State: {q} {{0}}\n[0|!0] {(q + 1) % n}" for q in range(n)]
            out = lines[:2] + [f"States: {n}"] + lines[3:9] + body + ["--END--"]
        cases.append(Case(f"hoa{i}-{kind}", base, nba="\n".join(out) + "\n"))
    return cases


def all_cases(seed: int, specs: int, formulas: int, hoas: int) -> list[Case]:
    rng = random.Random(seed)
    return spec_cases(rng, specs) + formula_cases(rng, formulas) + hoa_cases(rng, hoas)


def write_case(case: Case, folder) -> tuple[str, str | None]:
    """Writes the case's files into ``folder``; returns (spec path, HOA path or None)."""
    from pathlib import Path

    folder = Path(folder)
    spec = folder / f"{case.name}.yaml"
    spec.write_bytes(case.spec.encode("latin-1" if case.raw else "utf-8", errors="surrogateescape"))
    nba = None
    if case.nba is not None:
        nba = folder / f"{case.name}.hoa"
        nba.write_text(case.nba)
    return str(spec), None if nba is None else str(nba)


# ----------------------------------------------------------------------------- the in-process driver

def _run_cli(argv: list[str]) -> tuple[int, str]:
    from mvltl.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main(argv)
        except SystemExit as e:          # argparse: usage errors exit 2
            rc = e.code if isinstance(e.code, int) else 2
    return rc, err.getvalue()


def _run_api(spec_path: str, case: dict) -> str:
    """'ok', 'no plan' or the ValueError subclass raised; anything else propagates (a failure)."""
    import mvltl

    try:
        spec = mvltl.load_spec(spec_path)
        nba = open(case["nba_path"], encoding="utf-8").read() if case.get("nba_path") else None
        result = mvltl.plan(spec, task=case.get("task"), nba=nba, iterations=30, time_limit=2.0)
        return "ok" if result.found else "no plan"
    except ValueError as e:                 # SpecError, LtlSyntaxError, a bad HOA file: all ValueError
        if not str(e).strip():
            raise AssertionError(f"{type(e).__name__} without a message") from None
        return type(e).__name__


def drive(cases_file: str) -> int:
    cases = json.loads(open(cases_file).read())
    for case in cases:
        print(json.dumps({"start": case["name"]}), flush=True)
        argv = ["plan", case["spec_path"], "--iterations", "30", "--time-limit", "2", "--quiet", "--out",
                case["out_path"]]
        if case.get("task") is not None:
            argv += ["--task", case["task"]]
        if case.get("nba_path"):
            argv += ["--nba", case["nba_path"]]
        t0 = time.monotonic()
        rc, err = _run_cli(argv)
        cli_s = time.monotonic() - t0
        t0 = time.monotonic()
        api = _run_api(case["spec_path"], case)
        print(json.dumps({"name": case["name"], "rc": rc, "stderr": err[:300] + err[300:][-300:], "api": api,
                          "cli_s": round(cli_s, 3), "api_s": round(time.monotonic() - t0, 3)}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(drive(sys.argv[1]))
