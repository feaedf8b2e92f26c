#!/usr/bin/env python3
"""The planner on large automata (issue 16, item 5): time to the first iteration, iterations/s
and peak memory for generated HOA automata of 100, 1,000 and 10,000 states.

World: ``examples/unit_square.yaml`` (regions l1..l4, obstacles o). Automaton: a state-based ring
of n states over l1..l4 (``ring_hoa``): q -> q+1 needs l(q mod 4), a jump q -> 3q+1 needs the
next region, self-loops on !o, every 10th state accepting. Each size is planned by ``mvplan plan
--nba`` in a child process (``--no-certify``: the planner alone, unless ``--certify``; seed 0):

* **set-up**: the wall time of a run with ``--iterations 1`` (load, state-based form, product,
  the trees' set-up and one iteration);
* **it/s**: ``(N - 1) / (time_s(N) - time_s(1))`` with ``time_s`` the planner's own time (plan
  JSON ``stats.time_s``) and N = ``--iterations`` (the prefix tree's budget; the suffix trees get
  as many again once the prefix tree has an accepting node, so iterations = stats.iterations);
* **peak RSS** of the N-iteration run (``ru_maxrss`` of the child).

A run can be capped (``--cap-s``, ``--cap-mb``: address-space limit); a capped run is reported as
such. ``--mvplan`` picks the binary (e.g. a build of an older commit, to compare).

    .venv/bin/python benchmarks/automaton_size.py                      # 100, 1k, 10k states
    .venv/bin/python benchmarks/automaton_size.py --sizes 100 1000 --iterations 300
    .venv/bin/python benchmarks/automaton_size.py --mvplan /tmp/old/mvplan --cap-s 120
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SPEC = REPO / "examples" / "unit_square.yaml"


def ring_hoa(n: int) -> str:
    lines = ["HOA: v1", f'name: "ring {n}"', f"States: {n}", "Start: 0", 'AP: 5 "l1" "l2" "l3" "l4" "o"',
             "acc-name: Buchi", "Acceptance: 1 Inf(0)", "properties: trans-labels explicit-labels state-acc",
             "--BODY--"]
    for q in range(n):
        k = q % 4
        lines += [f"State: {q}" + (" {0}" if q % 10 == 9 else ""), f"[!4] {q}", f"[{k}&!4] {(q + 1) % n}",
                  f"[{(k + 1) % 4}&!4] {(3 * q + 1) % n}"]
    return "\n".join(lines + ["--END--"]) + "\n"


def run(mvplan: str, hoa: Path, iterations: int, cap_s: float, cap_mb: int | None, certify: bool = False) -> dict:
    """One child run: wall time, peak RSS (MB), the plan's stats; 'capped' when it hit a cap."""
    out = hoa.with_suffix(f".{iterations}.json")

    def limit():
        if cap_mb:
            resource.setrlimit(resource.RLIMIT_AS, (cap_mb << 20, cap_mb << 20))
    t0 = time.perf_counter()
    proc = subprocess.Popen([mvplan, "plan", str(SPEC), "--nba", str(hoa), "--iterations", str(iterations),
                             "--seed", "0", "--quiet", "--out", str(out)] + ([] if certify else ["--no-certify"]),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, preexec_fn=limit, text=True)
    try:
        _, err = proc.communicate(timeout=cap_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        err = ""
    wall = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024  # max over this process's children (MB)
    row = {"wall_s": wall, "rc": proc.returncode, "maxrss_children_mb": rss}
    if proc.returncode in (0, 3, 4) and out.exists():
        row["stats"] = json.loads(out.read_text())["stats"]
    else:
        row["capped"] = (err or "").strip().splitlines()[-1:] or ["timeout"]
    return row


def peak_rss_mb(mvplan: str, hoa: Path, iterations: int, cap_s: float, cap_mb: int | None,
                certify: bool) -> tuple[dict, float]:
    """A run in a fresh Python child so ru_maxrss is this run's own peak."""
    code = (f"import sys, json; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
            "import automaton_size as a; "
            f"from pathlib import Path; r = a.run({mvplan!r}, Path({str(hoa)!r}), {iterations}, {cap_s}, {cap_mb!r}, {certify}); "
            "print(json.dumps(r))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=cap_s + 60)
    row = json.loads(p.stdout.strip().splitlines()[-1])
    return row, row["maxrss_children_mb"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000])
    ap.add_argument("--iterations", type=int, default=300)
    ap.add_argument("--mvplan", default=str(REPO / "build" / "mvplan"))
    ap.add_argument("--cap-s", type=float, default=300.0, help="wall-clock cap per run (s)")
    ap.add_argument("--cap-mb", type=int, default=None, help="address-space cap per run (MB)")
    ap.add_argument("--certify", action="store_true", help="with the violation certificate (the default of mvplan)")
    ap.add_argument("--json", type=Path, help="also write the rows as JSON")
    args = ap.parse_args()
    print(f"machine: {os.uname().nodename}, {os.cpu_count()} cores; load: {os.getloadavg()}")
    print(f"mvplan: {args.mvplan}; {args.iterations} iterations (prefix budget), "
          f"{'certified' if args.certify else '--no-certify'}, seed 0\n")
    print("| states | set-up (1 iteration) s | iterations | planner s | it/s | peak RSS MB |")
    print("|---:|---:|---:|---:|---:|---:|")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.sizes:
            hoa = Path(tmp) / f"ring{n}.hoa"
            hoa.write_text(ring_hoa(n))
            first, _ = peak_rss_mb(args.mvplan, hoa, 1, args.cap_s, args.cap_mb, args.certify)
            full, rss = peak_rss_mb(args.mvplan, hoa, args.iterations, args.cap_s, args.cap_mb, args.certify)
            row = {"states": n, "setup": first, "run": full, "peak_rss_mb": rss}
            rows.append(row)
            if "stats" not in full or "stats" not in first:
                why = (full.get("capped") or first.get("capped") or ["?"])[0]
                print(f"| {n} | {first['wall_s']:.2f} | capped | {full['wall_s']:.1f} (wall) | - | {rss:.0f} | ({why})")
                continue
            it = full["stats"]["iterations"]
            dt = full["stats"]["time_s"] - first["stats"]["time_s"]
            rate = (it - first["stats"]["iterations"]) / dt if dt > 0 else float("inf")
            print(f"| {n} | {first['wall_s']:.2f} | {it} | {full['stats']['time_s']:.2f} | {rate:.0f} | {rss:.0f} |")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
