#!/usr/bin/env python3
"""TL-RRT* planner benchmark on the reference workspace (issue 3, "Must show").

Workspace: ``examples/unit_square.yaml`` (= ``../shared/reference/tlrrt_unit_square.yaml``),
tasks a ``G !o & F(l1 & F(l2 & F(l3 & F l4)))`` and c ``G !o & GF l1 & GF l2 & GF l3``.
For each task, over ``--seeds`` seeds (median), through the Python API ``mvltl.plan``:

* **first plan.** ``first_solution_s`` / ``_iteration``: the first lasso of any violation
  (in the relaxed product one exists almost at once) from the 1 s run below; and the first
  *feasible* lasso (violation 0, what TLRRT_star returns): the planner is run with budgets
  16, 32, 64, ... (no time limit; a run is deterministic given seed and budget) until a
  run returns a plan of violation 0; reported are that run's ``first_feasible_s`` /
  ``first_feasible_iteration`` (where the plan JSON does not carry them, the same run, same
  seed and budget, is repeated through ``bench_ompl_rrtstar --first-plan`` which reads the C++
  stats; failing that, the run's whole ``time_s`` / ``iterations``, an upper bound, flagged
  ``*``), and its prefix cost.
* **cost after 1 s.** ``time_limit=1``, ``iterations=10**9``: prefix and suffix length and
  violation of the returned plan (and the time the planner actually used).
* **iteration rate** at 1k / 10k / 100k iterations: ``build/bench_ompl_rrtstar`` (C++),
  OMPL 1.5 RRT* on the same spec and collision checker, measured in this run, beside
  ``plan_tlrrt`` with the same budgets (it/s = iterations / planner seconds).

Both sampling variants of the reference are run: "biased" (the spec's default,
``goal_bias`` 0.9) and "unbiased" (``goal_bias`` 0). The targets of the issue are checked
on the default (biased) planner; the unbiased lines are for comparison. Prints a markdown
table with the TLRRT_star figures of ``../shared/reference/anchors.md`` and the ratios,
then PASS/FAIL lines.

Narrow passages (issue 12): the generated worlds of ``mvltl.worlds.narrow_passage_world`` (doors
and a bent corridor 5 cm wider than the robot, one room sealed or not; 2D and 3D, 3 variants)
with both phi2 tasks over ``--narrow-seeds`` seeds: the share of plans at their constructed
minimum and meeting their certified lower bound, the planning time, and the time of the bound
alone and of the whole certificate (bound + witness); plus the bound's time on the paper's
cluttered worlds (car_phi1.yaml 2D, drone_phi2.yaml 3D).

    .venv/bin/python benchmarks/planner.py                  # full run (< 5 min)
    .venv/bin/python benchmarks/planner.py --narrow-only    # the narrow-passage section alone
    .venv/bin/python benchmarks/planner.py --quick          # 3 seeds, budgets 1k/10k, shorter caps
    .venv/bin/python benchmarks/planner.py --json out/planner.json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DEFAULT_SPEC = REPO / "examples" / "unit_square.yaml"
DEFAULT_BENCH = REPO / "build" / "bench_ompl_rrtstar"

TASKS = {
    "a": "G !o & F (l1 & F (l2 & F (l3 & F l4)))",
    "c": "G !o & GF l1 & GF l2 & GF l3",
}

# TLRRT_star (the authors' Python planner), ../shared/reference/anchors.md, "TL-RRT*" table.
# CPU seconds to the first plan are given as ranges; the ratio uses the LOWER end (the
# conservative choice: it makes TLRRT_star look as fast as it was).
REFERENCE = {
    ("a", "biased"): {"iterations": [59, 63, 68], "cpu_s": (0.3, 0.46), "first_prefix": [2.25, 2.24, 2.07], "best_prefix_1500": 1.83},
    ("c", "biased"): {"iterations": [39 + 79, 57 + 60, 49 + 48], "cpu_s": (0.5, 1.0), "first_prefix": [1.86, 1.74, 1.77], "best_prefix_1500": 1.48},
    ("a", "unbiased"): {"iterations": [589, 479, 553], "cpu_s": (3.4, 5.4), "first_prefix": [1.92, 2.06, 1.97], "best_prefix_1500": 1.75},
    ("c", "unbiased"): {"iterations": [345, 499, 668], "cpu_s": (1.4, 5.2), "first_prefix": [1.46, 1.56, 1.46], "best_prefix_1500": 1.39},
}
REF_RATE = "~150 it/CPU-s (small tree), 19-39 it/CPU-s at 1,500 iterations"
REF_OMPL_RATE = 10.7e3  # anchors.md: OMPL RRT* 2D with FCL checker, 1e5 iterations, it/s

# Targets of issue 3.
FIRST_PLAN_TARGET_S = 3e-3
COST_TARGETS = {"a": 1.70, "c": 1.39}
RATE_TARGET_AT = 10_000

VARIANTS = {"biased": None, "unbiased": 0.0}  # goal_bias override (None: the spec's, 0.9)

mvltl = None


def spec_variant(spec_path: Path, goal_bias: float | None):
    """The spec, with planner.goal_bias replaced when given (the file is not changed)."""
    spec = mvltl.load_spec(spec_path)
    if goal_bias is None:
        return spec
    data = json.loads(spec.to_json())
    data.setdefault("planner", {})["goal_bias"] = goal_bias
    return mvltl.parse_spec(json.dumps(data), f"{spec_path.name} (goal_bias {goal_bias})")


def med(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def first_feasible_run(spec, task: str, seed: int, max_budget: int) -> dict:
    """Doubling budgets until a plan of violation 0; the stats of that run. The tree search alone
    (``certify=False``: with it, a budget too small for the trees ends in the witness search); the
    same seed and budget with the certificate gives ``certified_s``, the time to the first
    feasible lasso with the lower bound computed first."""
    budget = 16
    while True:
        t0 = time.process_time()
        p = mvltl.plan(spec, task=task, seed=seed, iterations=budget, certify=False)
        cpu = time.process_time() - t0
        st = p.stats
        if p.found and p.violation["total"] == 0:
            exact = st.get("first_feasible_s") is not None
            certified = mvltl.plan(spec, task=task, seed=seed, iterations=budget).stats.get("first_feasible_s")
            return {
                "seed": seed,
                "budget": budget,
                "time_s": st["first_feasible_s"] if exact else st["time_s"],
                "certified_s": certified,
                "iterations": st["first_feasible_iteration"] if exact else st["iterations"],
                "exact": exact,
                "run_time_s": st["time_s"],
                "run_cpu_s": cpu,
                "run_iterations": st["iterations"],
                "prefix_length": p.cost["prefix_length"],
                "suffix_length": p.cost["suffix_length"],
            }
        if budget >= max_budget:
            return {"seed": seed, "budget": budget, "time_s": None, "iterations": None, "exact": False,
                    "run_time_s": st["time_s"], "run_iterations": st["iterations"], "prefix_length": None,
                    "violation": p.violation["total"] if p.found else None}
        budget *= 2


def exact_from_cpp(bench: Path, spec_path: Path, task: str, goal_bias, ff: list) -> None:
    """The plan JSON lacks first_feasible_s: the same runs (seed, budget) through the bench app,
    which reads the C++ PlanStats. Updates ff in place (time_s / iterations, exact=True)."""
    cmd = [str(bench), str(spec_path), "--skip-ompl", "--skip-ours", "--task", task,
           "--first-plan", str(len(ff)), "--fp-iterations", ",".join(str(r["budget"]) for r in ff)]
    if goal_bias is not None:
        cmd += ["--goal-bias", str(goal_bias)]
    out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=REPO).stdout)
    for r, c in zip(ff, out["first_plan"]):
        same = c["iterations"] == r["run_iterations"] and r["prefix_length"] is not None \
            and abs(c["prefix_length"] - r["prefix_length"]) < 1e-9
        if r["time_s"] is None or c["first_feasible_s"] is None or not same:
            # Not the same run: the bench binary and the Python module were built from different
            # planner sources (rebuild both: make && cmake --build build --target bench_ompl_rrtstar).
            print(f"  warning: bench_ompl_rrtstar's run of seed {r['seed']} differs from mvltl.plan's; "
                  "keeping the upper bound", file=sys.stderr)
            continue
        r.update(time_s=c["first_feasible_s"], iterations=c["first_feasible_iteration"], exact=True, source="bench_ompl_rrtstar")


def timed_run(spec, task: str, seed: int, seconds: float) -> dict:
    t0 = time.process_time()
    p = mvltl.plan(spec, task=task, seed=seed, iterations=10**9, time_limit=seconds)
    cpu = time.process_time() - t0
    st = p.stats
    return {
        "seed": seed,
        "found": p.found,
        "violation": p.violation["total"] if p.found else None,
        "prefix_length": p.cost["prefix_length"] if p.found else None,
        "suffix_length": p.cost["suffix_length"] if p.found else None,
        "time_s": st["time_s"],
        "cpu_s": cpu,
        "iterations": st["iterations"],
        "prefix_iterations": st.get("prefix_iterations"),
        "suffix_iterations": st.get("suffix_iterations"),
        "nodes": st["nodes"],
        "first_solution_s": st.get("first_solution_s"),
        "first_solution_iteration": st.get("first_solution_iteration"),
        "first_feasible_s": st.get("first_feasible_s"),
        "first_feasible_iteration": st.get("first_feasible_iteration"),
    }


def run_bench(bench: Path, spec_path: Path, budgets, cap: float, goal_bias: float | None, skip_ompl: bool) -> dict:
    cmd = [str(bench), str(spec_path), "--budgets", ",".join(map(str, budgets)), "--time-cap", str(cap)]
    if goal_bias is not None:
        cmd += ["--goal-bias", str(goal_bias)]
    if skip_ompl:
        cmd.append("--skip-ompl")
    print("  $ " + " ".join(os.path.relpath(c, REPO) if c.startswith(str(REPO)) else c for c in cmd), file=sys.stderr)
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=REPO)
    return json.loads(out.stdout)


def fmt_s(s):
    if s is None:
        return "—"
    if s < 1e-3:
        return f"{s * 1e6:.0f} µs"
    if s < 1:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def fmt(v, nd=2):
    return "—" if v is None else f"{v:.{nd}f}"


def fmt_rate(r):
    return "—" if r is None else (f"{r / 1e3:.1f}k" if r >= 1e3 else f"{r:.0f}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spec", type=Path, default=DEFAULT_SPEC)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--cost-time", type=float, default=1.0, help="time limit of the cost runs (s)")
    ap.add_argument("--bench", type=Path, default=DEFAULT_BENCH, help="the bench_ompl_rrtstar binary")
    ap.add_argument("--budgets", default="1000,10000,100000")
    ap.add_argument("--cap", type=float, default=40.0, help="time cap (s) of one TL-RRT* rate run")
    ap.add_argument("--quick", action="store_true", help="3 seeds, budgets 1k/10k, cap 20 s")
    ap.add_argument("--json", type=Path, metavar="OUT")
    ap.add_argument("--narrow-seeds", type=int, default=3, help="seeds of the narrow-passage section")
    ap.add_argument("--narrow-only", action="store_true", help="run the narrow-passage section alone")
    args = ap.parse_args()
    if args.quick:
        args.seeds, args.budgets, args.cap = min(args.seeds, 3), "1000,10000", min(args.cap, 20.0)
    budgets = [int(b) for b in args.budgets.split(",") if b]

    global mvltl
    import mvltl as _mvltl

    mvltl = _mvltl
    if args.narrow_only:
        narrow = narrow_section(args.narrow_seeds)
        if args.json:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.write_text(json.dumps(narrow, indent=2) + "\n")
        return 0 if narrow["pass"] else 1
    if not args.bench.exists():
        sys.exit(f"{args.bench} not found: it is built when OMPL is installed (make setup installs libompl-dev; "
                 f"then make, or cmake --build build --target bench_ompl_rrtstar)")
    t_start = time.perf_counter()
    seeds = list(range(args.seeds))
    results: dict = {"spec": str(args.spec), "seeds": seeds, "machine": machine(), "load_start": os.getloadavg(), "tasks": TASKS,
                     "variants": {}, "rates": {}}

    for variant, gb in VARIANTS.items():
        spec = spec_variant(args.spec, gb)
        per_task = {}
        for tid, task in TASKS.items():
            print(f"[{variant} {tid}] first feasible plan, {args.cost_time:g} s runs ...", file=sys.stderr)
            ff = [first_feasible_run(spec, task, s, max_budget=1 << 14) for s in seeds]
            if not all(r["exact"] for r in ff if r["time_s"] is not None):
                exact_from_cpp(args.bench, args.spec, task, gb, ff)
            tr = [timed_run(spec, task, s, args.cost_time) for s in seeds]
            per_task[tid] = {"first_feasible": ff, "timed": tr}
        results["variants"][variant] = per_task

    print("[rates] bench_ompl_rrtstar ...", file=sys.stderr)
    results["rates"]["biased"] = run_bench(args.bench, args.spec, budgets, args.cap, None, skip_ompl=False)
    results["rates"]["unbiased"] = run_bench(args.bench, args.spec, budgets, args.cap, 0.0, skip_ompl=True)
    results["wall_s"] = time.perf_counter() - t_start
    results["load_end"] = os.getloadavg()

    verdicts = report(results, budgets, args.cost_time)
    results["narrow"] = narrow_section(args.narrow_seeds)
    verdicts.append({"target": "narrow passages: every plan at its certified minimum", "pass": results["narrow"]["pass"]})
    results["targets"] = verdicts
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results, indent=2) + "\n")
        print(f"\nwrote {args.json}")
    return 0 if all(v["pass"] for v in verdicts) else 1


def narrow_section(seeds: int) -> dict:
    """Plans on the generated narrow-passage worlds; prints a markdown table and returns the rows."""
    import tempfile

    from mvltl.worlds import PHI_FIN, PHI_INF, narrow_passage_world

    rows, ok = [], True
    with tempfile.TemporaryDirectory() as tmp:
        for dim in (2, 3):
            for sealed in (True, False):
                for task_name, task in (("phi2,fin", PHI_FIN), ("phi2,inf", PHI_INF)):
                    minimum = 0 if not sealed else (1 if task == PHI_FIN else 2)
                    runs = []
                    for variant in range(3):
                        path = Path(tmp) / f"w{dim}{variant}{sealed}.json"
                        path.write_text(json.dumps(narrow_passage_world(dim, variant, sealed)))
                        spec = mvltl.load_spec(path)
                        for seed in range(seeds):
                            t0 = time.perf_counter()
                            plan = mvltl.plan(spec, task=task, seed=seed)
                            runs.append({"wall_s": time.perf_counter() - t0, "violation": plan.violation["total"],
                                         "minimal": plan.minimal, "lower_bound": plan.lower_bound,
                                         "bound_s": plan.certificate["bound_time_s"],
                                         "certificate_s": plan.certificate["time_s"],
                                         "witness": plan.certificate["witness_violation"]})
                    at_min = sum(r["violation"] == minimum for r in runs)
                    certified = sum(bool(r["minimal"]) and r["lower_bound"] == minimum for r in runs)
                    ok = ok and at_min == certified == len(runs)
                    rows.append({"dimension": dim, "world": "sealed" if sealed else "feasible twin", "task": task_name,
                                 "minimum": minimum, "runs": len(runs), "at_minimum": at_min, "certified": certified,
                                 "plan_s": med([r["wall_s"] for r in runs]), "bound_s": med([r["bound_s"] for r in runs]),
                                 "certificate_s": med([r["certificate_s"] for r in runs]),
                                 "witness_used": sum(r["witness"] is not None for r in runs)})
    paper = {}
    for name, task in (("car_phi1.yaml", "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))"),
                       ("drone_phi2.yaml", "G !o & G F g1 & G F g2 & G F g3")):
        spec = mvltl.load_spec(REPO / "examples" / name)
        times = [mvltl.plan(spec, task=task, seed=s, iterations=200).certificate["bound_time_s"] for s in range(3)]
        paper[name] = med(times)
    print("\n### Narrow passages (doors and corridor 5 cm wider than the robot)\n")
    print("| dim | world | task | minimum | plans at minimum | certified minimal | witness used | plan (median) "
          "| bound (median) | certificate (median) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['dimension']}D | {r['world']} | {r['task']} | {r['minimum']} | {r['at_minimum']}/{r['runs']} "
              f"| {r['certified']}/{r['runs']} | {r['witness_used']}/{r['runs']} | {r['plan_s']:.2f} s "
              f"| {r['bound_s'] * 1000:.1f} ms | {r['certificate_s'] * 1000:.0f} ms |")
    print("\nLower bound alone on the paper's worlds (median of 3): "
          + ", ".join(f"{name} {t * 1000:.1f} ms" for name, t in paper.items()))
    print(f"{'PASS' if ok else 'FAIL'}  narrow passages: every plan at its certified minimum")
    return {"rows": rows, "paper_bound_s": paper, "pass": ok}


def machine() -> dict:
    from mvltl.machine import machine_info

    return machine_info()


def report(res: dict, budgets, cost_time: float) -> list:
    seeds = res["seeds"]
    print(f"\n## TL-RRT* on the reference workspace ({Path(res['spec']).name}), median of {len(seeds)} seeds\n")
    print("Ours: stats of `mvltl.plan` (planner wall seconds). TLRRT_star: anchors.md (3 seeds, CPU s; "
          "ratio = TLRRT_star / ours, against the lower end of its CPU range).\n")
    print("| task | variant | first lasso (any violation): s / it | first feasible plan: s / it | "
          "TLRRT_star first plan: CPU s / it | speed-up | prefix cost of that plan (ours / TLRRT_star first) |"
          f" after {cost_time:g} s: prefix / suffix / violation / planner s / it | TLRRT_star best prefix @1500 it |")
    print("|---|---|---|---|---|---|---|---|---|")
    summary = {}
    for variant, per_task in res["variants"].items():
        for tid, d in per_task.items():
            ref = REFERENCE[(tid, variant)]
            ff, tr = d["first_feasible"], d["timed"]
            fs_s, fs_it = med([r["first_solution_s"] for r in tr]), med([r["first_solution_iteration"] for r in tr])
            fe_s, fe_it = med([r["time_s"] for r in ff]), med([r["iterations"] for r in ff])
            exact = all(r["exact"] for r in ff if r["time_s"] is not None)
            n_ff = sum(r["time_s"] is not None for r in ff)
            fe_pre = med([r["prefix_length"] for r in ff])
            pre, suf = med([r["prefix_length"] for r in tr]), med([r["suffix_length"] for r in tr])
            viol = med([r["violation"] for r in tr])
            used, its = med([r["time_s"] for r in tr]), med([r["iterations"] for r in tr])
            speed = ref["cpu_s"][0] / fe_s if fe_s else None
            star = "" if exact else "*"
            miss = "" if n_ff == len(ff) else f" ({n_ff}/{len(ff)} seeds)"
            print(f"| {tid} | {variant} | {fmt_s(fs_s)} / {'—' if fs_it is None else f'{fs_it:,.0f}'} | "
                  f"{fmt_s(fe_s)}{star} / {'—' if fe_it is None else f'{fe_it:,.0f}'}{star}{miss} | "
                  f"{ref['cpu_s'][0]:g}–{ref['cpu_s'][1]:g} / {statistics.median(ref['iterations']):g} | "
                  f"{'—' if speed is None else f'{speed:,.0f}×'} | {fmt(fe_pre)} / {statistics.median(ref['first_prefix']):.2f} | "
                  f"{fmt(pre)} / {fmt(suf)} / {fmt(viol, 0)} / {fmt(used)} / {its:,.0f} | {ref['best_prefix_1500']:.2f} |")
            summary[(tid, variant)] = {"first_solution_s": fs_s, "first_feasible_s": fe_s, "exact": exact,
                                       "n_feasible": n_ff, "prefix_after": pre, "violation_after": viol}
    if any(not all(r["exact"] for r in d["first_feasible"] if r["time_s"] is not None)
           for per in res["variants"].values() for d in per.values()):
        print("\n`*`: no `first_feasible_s` for this run; the whole call's time / iterations (an upper bound).")

    # Rates.
    rb, ru = res["rates"]["biased"], res["rates"]["unbiased"]
    seg = {r["budget"]: r for r in rb.get("ompl_rrtstar_segment", [])}
    dis = {r["budget"]: r for r in rb.get("ompl_rrtstar_discrete", [])}
    ob = {r["budget"]: r for r in rb.get("tlrrt", [])}
    ou = {r["budget"]: r for r in ru.get("tlrrt", [])}
    print(f"\n### Iteration rate (task a, one run per budget; wall it/s = iterations / planner wall s, CPU it/s = "
          f"iterations / CPU s of the call; the ratios use CPU it/s; runs of ours capped at {rb.get('time_cap_s')} s)\n")
    print("| budget | OMPL RRT* (segment_free): wall / CPU it/s, vertices | OMPL RRT* (DiscreteMotionValidator): wall / CPU it/s | "
          "ours biased: wall / CPU it/s, product nodes | ours unbiased: wall / CPU it/s, product nodes | biased / OMPL | "
          "unbiased / OMPL | CPU it/s over the last 10%: OMPL / biased / unbiased |")
    print("|---|---|---|---|---|---|---|---|")

    def rate_cell(r, count_key):
        if not r:
            return "—"
        cap = f" (capped: {r['iterations']:,} it in {r['time_s']:.0f} s)" if r.get("capped") else ""
        count = f", {r[count_key]:,}" if count_key else ""
        return f"{fmt_rate(r['iterations_per_s'])} / {fmt_rate(r.get('iterations_per_cpu_s'))}{count}{cap}"

    def cpu_rate(r):
        return r.get("iterations_per_cpu_s") or r["iterations_per_s"]

    for b in budgets:
        s, d_, o, u = seg.get(b), dis.get(b), ob.get(b), ou.get(b)
        ratio_b = cpu_rate(o) / cpu_rate(s) if o and s else None
        ratio_u = cpu_rate(u) / cpu_rate(s) if u and s else None
        tails = " / ".join(fmt_rate(x.get("tail_iterations_per_cpu_s")) if x else "—" for x in (s, o, u))
        print(f"| {b:,} | {rate_cell(s, 'vertices')} | {rate_cell(d_, None)} | {rate_cell(o, 'nodes')} | "
              f"{rate_cell(u, 'nodes')} | {fmt(ratio_b)} | {fmt(ratio_u)} | {tails} |")
    print(f"\nReference: TLRRT_star {REF_RATE}; OMPL RRT* (anchors.md) {REF_OMPL_RATE / 1e3:.1f}k it/s at 1e5 iterations. "
          "OMPL's goal: the centre of l1; motion validation: the same exact FCL segment test as ours "
          "(segment_free), and OMPL's DiscreteMotionValidator for comparison. Ours plans task a (its suffix is "
          "trivial, so all iterations are prefix-tree iterations).")
    print(f"\nMachine: {res['machine']['cpu']}, {res['machine']['cores']} cores (shared); whole run {res['wall_s']:.0f} s; "
          f"load average (1/5/15 min) at start {'/'.join(f'{x:.2f}' for x in res['load_start'])}, "
          f"at end {'/'.join(f'{x:.2f}' for x in res['load_end'])} (this benchmark alone adds about 1).")

    # Targets (default planner = biased).
    verdicts = []

    def verdict(name, ok, detail):
        verdicts.append({"target": name, "pass": bool(ok), "detail": detail})
        print(f"{'PASS' if ok else 'FAIL'}  {name}: {detail}")

    print("\n### Targets of issue 3 (default planner: biased, goal_bias 0.9)\n")
    for tid in TASKS:
        s = summary[(tid, "biased")]
        v = s["first_feasible_s"]
        verdict(f"first feasible plan < 3 ms, task {tid}", v is not None and v < FIRST_PLAN_TARGET_S and s["n_feasible"] == len(seeds),
                f"median {fmt_s(v)}{'' if s['exact'] else ' (upper bound)'} over {s['n_feasible']}/{len(seeds)} seeds "
                f"(TLRRT_star {REFERENCE[(tid, 'biased')]['cpu_s'][0]:g} s)")
        v = s["first_solution_s"]
        verdict(f"first lasso of any violation < 3 ms, task {tid}", v is not None and v < FIRST_PLAN_TARGET_S, f"median {fmt_s(v)}")
        v = med([r.get("certified_s") for r in res["variants"]["biased"][tid]["first_feasible"]])
        verdict(f"first feasible plan with the certificate < 3 ms, task {tid}", v is not None and v < FIRST_PLAN_TARGET_S,
                f"median {fmt_s(v)} (the lower bound first, then the trees)")
    for tid, bar in COST_TARGETS.items():
        s = summary[(tid, "biased")]
        ok = s["prefix_after"] is not None and s["prefix_after"] < bar and s["violation_after"] == 0
        verdict(f"prefix cost after {cost_time:g} s < {bar}, task {tid}", ok,
                f"median {fmt(s['prefix_after'], 3)} (violation {fmt(s['violation_after'], 0)}); unbiased: "
                f"{fmt(summary[(tid, 'unbiased')]['prefix_after'], 3)}")
    s, o, u = seg.get(RATE_TARGET_AT), ob.get(RATE_TARGET_AT), ou.get(RATE_TARGET_AT)
    if s and o:
        verdict(f"iteration rate at {RATE_TARGET_AT:,} iterations >= OMPL RRT*", cpu_rate(o) >= cpu_rate(s),
                f"ours {fmt_rate(cpu_rate(o))} it/CPU-s vs OMPL {fmt_rate(cpu_rate(s))} it/CPU-s "
                f"(unbiased ours {fmt_rate(cpu_rate(u)) if u else '—'})")
    else:
        verdict(f"iteration rate at {RATE_TARGET_AT:,} iterations >= OMPL RRT*", False, "not measured (budget missing)")
    return verdicts


if __name__ == "__main__":
    sys.exit(main())
