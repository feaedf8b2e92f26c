#!/usr/bin/env python3
"""The planner on the infeasibility study's worlds (Sec. V-5.5): 10 x 10 m, 30 clutter obstacles,
12 goals, tasks phi3,fin (a 13-state automaton, 91 edges) and phi3,inf, with a fixed iteration
budget (no time limit), so that every build does the same work and only its speed differs.

Each trial's spec is written by ``mvltl.experiments.make_trial`` (the study's trials, seed 0) and
planned by ``mvplan plan`` in a child process (``--no-certify``: the trees alone; seed = trial
number). The time is the planner's own (plan JSON ``stats.time_s``); each plan is run
``--repeats`` times, the builds interleaved run by run, and the median taken per plan. The table
gives, per task and build, the median over trials of that time, the iterations per second it
makes, the product nodes, and the plan's violation; with ``--baseline`` (the ``mvplan`` of
another build, e.g. an older commit) the ratio baseline / this build, measured in the same run.

    .venv/bin/python benchmarks/planner_trials.py                                  # 10 trials
    .venv/bin/python benchmarks/planner_trials.py --baseline /tmp/old/build/mvplan --trials 10
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "python"))


def default_mvplan() -> str:
    venv = REPO / ".venv" / "bin" / "mvplan"
    return str(venv if venv.exists() else REPO / "build" / "mvplan")


def has_certificate(mvplan: str) -> bool:
    """Builds from before the certificate (2026-12-17) have no ``--no-certify`` (nor a certificate)."""
    return "--no-certify" in subprocess.run([mvplan, "plan", "--help"], capture_output=True, text=True).stdout


def run_plan(mvplan: str, spec: Path, task: str, seed: int, iterations: int, certify_flag: bool) -> dict:
    """One plan in a child process; returns its stats and violation."""
    out = subprocess.run([mvplan, "plan", str(spec), "--task", task, "--seed", str(seed),
                          "--iterations", str(iterations), "--quiet"] + (["--no-certify"] if certify_flag else []),
                         capture_output=True, text=True, check=False)
    if out.returncode not in (0, 4):
        raise SystemExit(f"{mvplan} failed on {spec} (exit {out.returncode}): {out.stderr.strip()[:400]}")
    plan = json.loads(out.stdout)
    return {"time_s": plan["stats"]["time_s"], "iterations": plan["stats"]["iterations"],
            "nodes": plan["stats"]["nodes"], "violation": plan["violation"]["total"]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mvplan", default=default_mvplan(), help="this build's mvplan (default .venv/bin/mvplan)")
    ap.add_argument("--baseline", help="another build's mvplan, measured in the same run")
    ap.add_argument("--trials", type=int, default=10, help="trials of the study, 0..N-1 (default 10)")
    ap.add_argument("--goals", type=int, default=12, help="goals per trial (default 12, the study's)")
    ap.add_argument("--iterations", type=int, default=2000, help="iterations per tree (default 2000, the study's)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per plan and build (median; default 3)")
    args = ap.parse_args(argv)

    from mvltl.experiments import make_trial, phi3_fin, phi3_inf

    builds = {"this build": args.mvplan}
    if args.baseline:
        builds["baseline"] = args.baseline
    flags = {b: has_certificate(binary) for b, binary in builds.items()}
    tasks = {"φ3,fin": phi3_fin(args.goals), "φ3,inf": phi3_inf(args.goals)}
    rows: dict[tuple[str, str], list[dict]] = {(t, b): [] for t in tasks for b in builds}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.trials):
            spec = Path(tmp) / f"trial_{k:02d}.json"
            spec.write_text(json.dumps(make_trial(k, goals=args.goals, seed=0).spec))
            for tname, task in tasks.items():
                runs: dict[str, list[dict]] = {b: [] for b in builds}
                for _ in range(args.repeats):  # interleaved: both builds see the same machine state
                    for b, binary in builds.items():
                        runs[b].append(run_plan(binary, spec, task, k, args.iterations, flags[b]))
                for b, rs in runs.items():
                    rows[(tname, b)].append(dict(rs[0], time_s=statistics.median(r["time_s"] for r in rs)))
            print(f"trial {k + 1}/{args.trials}", file=sys.stderr, flush=True)

    print(f"\nPlanner on the infeasibility study's trials 0-{args.trials - 1} ({args.goals} goals), "
          f"{args.iterations} iterations per tree, no certificate, median of {args.repeats} runs per plan; "
          f"load average at the end {os.getloadavg()[0]:.2f}\n")
    print("| task | build | planner time per plan (median over trials) | it/s (median) | product nodes (median) | violation (sum over trials) | time: baseline / this build |")
    print("|---|---|---|---|---|---|---|")
    for tname in tasks:
        mine = statistics.median(r["time_s"] for r in rows[(tname, "this build")])
        for b in builds:
            rs = rows[(tname, b)]
            med = statistics.median(r["time_s"] for r in rs)
            rate = statistics.median(r["iterations"] / r["time_s"] for r in rs)
            ratio = f"{med / mine:.2f}" if b == "baseline" else "1.00"
            print(f"| {tname} | {b} ({builds[b]}) | {med * 1000:.0f} ms | {rate / 1000:.1f}k | "
                  f"{statistics.median(r['nodes'] for r in rs):,.0f} | {sum(r['violation'] for r in rs)} | {ratio} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
