"""Fuzz test of the input handling (issue 16): generated hostile specs, formulas and HOA files
(tests/python/fuzz_inputs.py, fixed seed) through ``mvplan plan``, ``mvltl plan`` and the Python
API. Every case must end with exit 0 / 3 (it planned) or 2 with a message: never a signal, an
internal error (exit 1), a traceback or a hang. Deterministic and about 10-20 s on 2 cores."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
import fuzz_inputs  # noqa: E402

from mvltl._mvplan import find_mvplan  # noqa: E402

SEED = 16
#: cases per kind: specs, formulas, HOA files
COUNTS = (70, 45, 45)
#: seconds one case may take in mvplan (its own time limit is 2 s)
CASE_TIMEOUT = 20


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fuzz")
    out = []
    for case in fuzz_inputs.all_cases(SEED, *COUNTS):
        spec, nba = fuzz_inputs.write_case(case, folder)
        out.append(dict(name=case.name, spec_path=spec, nba_path=nba, task=case.task,
                        out_path=str(folder / f"{case.name}.plan.json")))
    return out


def test_cases_are_deterministic():
    a = fuzz_inputs.all_cases(SEED, *COUNTS)
    b = fuzz_inputs.all_cases(SEED, *COUNTS)
    assert a == b
    assert len({c.name for c in a}) == sum(COUNTS)


def _mvplan_case(case: dict) -> dict:
    argv = [str(find_mvplan()), "plan", case["spec_path"], "--iterations", "30", "--time-limit", "2", "--quiet",
            "--out", case["out_path"] + ".mvplan"]
    if case["task"] is not None:
        argv += ["--task", case["task"]]
    if case["nba_path"]:
        argv += ["--nba", case["nba_path"]]
    t0 = time.monotonic()
    try:
        r = subprocess.run(argv, capture_output=True, text=True, errors="replace", timeout=CASE_TIMEOUT)
    except subprocess.TimeoutExpired:
        return dict(name=case["name"], rc="timeout", stderr="")
    return dict(name=case["name"], rc=r.returncode, stderr=r.stderr, s=time.monotonic() - t0)


def _bad_ending(rc, stderr: str, prog: str) -> str | None:
    if rc == "timeout":
        return "hang"
    if not isinstance(rc, int) or rc < 0:
        return f"signal {-rc}"
    if rc not in (0, 2, 3):
        return f"exit {rc}"
    if "Traceback" in stderr or "terminate called" in stderr:
        return "traceback"
    if rc == 2 and not stderr.startswith(f"{prog}: error: ") or rc == 2 and len(stderr.strip()) < len(prog) + 12:
        return "exit 2 without a message"
    return None


def test_mvplan_survives_hostile_input(cases):
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(_mvplan_case, cases))
    bad = [(r["name"], why, r["stderr"][-300:]) for r in results if (why := _bad_ending(r["rc"], r["stderr"], "mvplan"))]
    assert not bad, bad
    assert sum(r["rc"] == 2 for r in results) > len(results) // 2      # the fuzzer does reach the checks


def test_mvltl_cli_and_python_api_survive_hostile_input(cases, tmp_path):
    cases_file = tmp_path / "cases.json"
    cases_file.write_text(json.dumps(cases))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    try:
        r = subprocess.run([sys.executable, str(Path(fuzz_inputs.__file__)), str(cases_file)], capture_output=True,
                           text=True, errors="replace", timeout=180, env=env)
    except subprocess.TimeoutExpired as e:
        lines = (e.stdout or b"").decode(errors="replace").splitlines() if isinstance(e.stdout, bytes) else (e.stdout or "").splitlines()
        pytest.fail(f"the driver hung; last line: {lines[-1] if lines else None}")
    records = [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]
    started = [x["start"] for x in records if "start" in x]
    done = [x for x in records if "rc" in x]
    assert r.returncode == 0, f"driver ended with {r.returncode} in case {started[-1] if started else None}: {r.stderr[-2000:]}"
    assert len(done) == len(cases)
    bad = [(x["name"], why, x["stderr"][-300:]) for x in done if (why := _bad_ending(x["rc"], x["stderr"], "mvltl"))]
    assert not bad, bad
    slow = [(x["name"], x["cli_s"], x["api_s"]) for x in done if max(x["cli_s"], x["api_s"]) > CASE_TIMEOUT]
    assert not slow, slow
