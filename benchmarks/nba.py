#!/usr/bin/env python3
"""LTL -> Büchi benchmark: mvltl.translate against LTL2BA 1.3 and Spot 2.13 (issue 2).

For every anchor formula of ``../shared/reference/nba_formulas.json`` it prints our states /
edges / median CPU time, the LTL2BA and Spot 2.13 figures recorded in that file, and Spot 2.13
measured in this run through ``spottl`` (``spot.translate(f, "BA")``), then the total states
over random formulas (``spot.randltl``, 4 APs, tree size 15-25, like the anchors' ltlcross
run: the automata of f and of !f), and the issue's targets as PASS/FAIL lines.

Times are CPU seconds (``time.process_time``) of one call, median over ``--repeat`` runs;
a formula whose runs add up to more than ``--budget`` seconds is stopped early (at least
one run), so g12 does not take minutes.

    .venv/bin/python benchmarks/nba.py                  # table + targets
    .venv/bin/python benchmarks/nba.py --json out.json  # and the results as JSON
    .venv/bin/python benchmarks/nba.py --only e12,f12 --repeat 21
    OMP_NUM_THREADS=1 is irrelevant here (no threads); run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

mvltl = None  # imported in main(), so that --help works anywhere
spot = None


def _import_tools() -> None:
    global mvltl, spot
    import warnings

    import mvltl as _mvltl

    try:
        with warnings.catch_warnings():  # spottl's SWIG modules warn on import
            warnings.simplefilter("ignore", DeprecationWarning)
            import spot as _spot
    except ImportError:  # spottl is a test/benchmark dependency
        sys.exit("benchmarks/nba.py needs Spot's Python bindings: pip install spottl")
    mvltl, spot = _mvltl, _spot

REPO = Path(__file__).resolve().parent.parent
DEFAULT_ANCHORS = REPO / ".." / "shared" / "reference" / "nba_formulas.json"

# Targets of issue 2: states on anchor formulas, CPU seconds, and the random-set ratio.
STATE_TARGETS = {"b": 4, "c": 3, "h1": 3, "h4": 4, "h5": 2}  # plus fN = N
TIME_TARGETS = {"e12": 0.010, "f12": 0.010, "g8": 0.100}
RANDOM_RATIO = 1.10


def timed(fn, repeat: int, budget: float):
    """(result of the last call, median CPU seconds) over up to ``repeat`` calls."""
    times = []
    spent = 0.0
    result = None
    for _ in range(max(1, repeat)):
        t0 = time.process_time()
        result = fn()
        dt = time.process_time() - t0
        times.append(dt)
        spent += dt
        if spent > budget:
            break
    return result, statistics.median(times), len(times)


def ours(formula: str, repeat: int, budget: float) -> dict:
    nba, t, runs = timed(lambda: mvltl.translate(formula), repeat, budget)
    return {"states": nba.num_states, "edges": nba.num_edges, "cpu_s": t, "runs": runs}


def spot_now(formula: str, repeat: int, budget: float) -> dict:
    aut, t, runs = timed(lambda: spot.translate(formula, "BA"), repeat, budget)
    return {"states": aut.num_states(), "edges": aut.num_edges(), "cpu_s": t, "runs": runs}


def ref(entry: dict, key: str) -> dict | None:
    v = entry.get(key)
    return v if isinstance(v, dict) else None


def fmt_se(d: dict | None) -> str:
    if d is None:
        return "—"
    return f"{d['states']} / {d['edges']}"


def fmt_t(s: float | None) -> str:
    if s is None:
        return "—"
    if s < 0.01:
        return f"{s * 1e3:.2f} ms"
    if s < 1.0:
        return f"{s * 1e3:.1f} ms"
    return f"{s:.2f} s"


def anchor_table(entries: list[dict], repeat: int, budget: float) -> list[dict]:
    rows = []
    for e in entries:
        f = e["formula"]
        row = {
            "id": e["id"],
            "formula": f,
            "ours": ours(f, repeat, budget),
            "ltl2ba_1_3": ref(e, "ltl2ba_1_3"),
            "ltl2ba_note": None if ref(e, "ltl2ba_1_3") else e.get("ltl2ba_1_3"),
            "spot_2_13_ref": ref(e, "spot_2_13_BA"),
            "spot_now": spot_now(f, repeat, budget),
        }
        o, s = row["ours"], row["spot_now"]
        row["time_ratio"] = o["cpu_s"] / s["cpu_s"] if s["cpu_s"] > 0 else None
        rows.append(row)
        print(f"  {e['id']:>4}: ours {o['states']}/{o['edges']} {fmt_t(o['cpu_s'])}, "
              f"spot {s['states']}/{s['edges']} {fmt_t(s['cpu_s'])}", file=sys.stderr, flush=True)
    return rows


def print_table(rows: list[dict]) -> None:
    print(f"Spot {spot.version()} measured in this run; CPU s, median of up to the given runs.\n")
    print("| id | ours st / ed | ours CPU | LTL2BA 1.3 st / ed | Spot 2.13 (file) st / ed / CPU "
          "| Spot now st / ed | Spot now CPU | ours / Spot time |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        lt = fmt_se(r["ltl2ba_1_3"]) if r["ltl2ba_1_3"] else (r["ltl2ba_note"] or "—")
        sr = r["spot_2_13_ref"]
        sref = f"{fmt_se(sr)} / {fmt_t(sr.get('cpu_s'))}" if sr else "—"
        ratio = f"{r['time_ratio']:.2f}" if r["time_ratio"] is not None else "—"
        print(f"| {r['id']} | {fmt_se(r['ours'])} | {fmt_t(r['ours']['cpu_s'])} | {lt} | {sref} "
              f"| {fmt_se(r['spot_now'])} | {fmt_t(r['spot_now']['cpu_s'])} | {ratio} |")
    print()
    print("Formulas:")
    for r in rows:
        print(f"- {r['id']}: `{r['formula']}`")
    print()


def random_comparison(count: int, seed: int, check: bool) -> dict:
    """Total states over the automata of f and !f for ``count`` randltl formulas."""
    gen = spot.randltl(4, count, seed=seed, tree_size=(15, 25))
    totals = {"ours_f": 0, "spot_f": 0, "ours_not_f": 0, "spot_not_f": 0}
    worst = []
    t_ours = t_spot = 0.0
    disagreements = []
    for f in gen:
        for key, g in (("f", f), ("not_f", spot.formula.Not(f))):
            text = g.to_str("spot", True)
            t0 = time.process_time()
            nba = mvltl.translate(text)
            t1 = time.process_time()
            aut = spot.translate(g, "BA")
            t2 = time.process_time()
            t_ours += t1 - t0
            t_spot += t2 - t1
            totals["ours_" + key] += nba.num_states
            totals["spot_" + key] += aut.num_states()
            worst.append((nba.num_states - aut.num_states(), nba.num_states, aut.num_states(), str(g)))
            if check and not spot.are_equivalent(spot.automaton(nba.to_hoa()), g):
                disagreements.append(str(g))
    ours_total = totals["ours_f"] + totals["ours_not_f"]
    spot_total = totals["spot_f"] + totals["spot_not_f"]
    worst.sort(reverse=True)
    return {
        "count": count,
        "seed": seed,
        **totals,
        "ours_total": ours_total,
        "spot_total": spot_total,
        "ratio": ours_total / spot_total if spot_total else float("inf"),
        "ratio_f": totals["ours_f"] / totals["spot_f"] if totals["spot_f"] else float("inf"),
        "ours_cpu_s": t_ours,
        "spot_cpu_s": t_spot,
        "worst": [{"extra": d, "ours": a, "spot": b, "formula": s} for d, a, b, s in worst[:10] if d > 0],
        "checked": check,
        "disagreements": disagreements,
    }


def print_random(r: dict) -> None:
    print(f"## Random formulas: {r['count']} x spot.randltl(4 APs, tree_size 15-25, seed {r['seed']}), "
          "automata of f and !f\n")
    print("| | ours | Spot now |")
    print("|---|---|---|")
    print(f"| states, f | {r['ours_f']} | {r['spot_f']} |")
    print(f"| states, !f | {r['ours_not_f']} | {r['spot_not_f']} |")
    print(f"| states, total | {r['ours_total']} | {r['spot_total']} |")
    print(f"| CPU s, total | {r['ours_cpu_s']:.3f} | {r['spot_cpu_s']:.3f} |")
    print(f"\nratio ours / Spot, total states of f and !f: {r['ratio']:.3f} "
          f"(f alone: {r['ratio_f']:.3f})")
    if r["worst"]:
        print("largest excess over Spot:")
        for w in r["worst"][:5]:
            print(f"  +{w['extra']} ({w['ours']} vs {w['spot']}): {w['formula']}")
    if r["checked"]:
        print(f"equivalence checked with Spot: {len(r['disagreements'])} disagreements")
        for d in r["disagreements"][:5]:
            print(f"  NOT EQUIVALENT: {d}")
    print()


def targets(rows: list[dict], rnd: dict | None) -> list[tuple[bool, str]]:
    by_id = {r["id"]: r for r in rows}
    out = []
    for i, want in STATE_TARGETS.items():
        if i in by_id:
            got = by_id[i]["ours"]["states"]
            out.append((got <= want, f"{i}: {got} states (target {want})"))
    for i, r in by_id.items():
        if i.startswith("f") and i[1:].isdigit():
            n, got = int(i[1:]), r["ours"]["states"]
            out.append((got <= n, f"{i}: {got} states (target {n})"))
    for i, limit in TIME_TARGETS.items():
        if i in by_id:
            t = by_id[i]["ours"]["cpu_s"]
            out.append((t <= limit, f"{i}: {fmt_t(t)} CPU (target <= {fmt_t(limit)})"))
    worse = [(r["id"], r["ours"]["states"], r["ltl2ba_1_3"]["states"]) for r in rows
             if r["ltl2ba_1_3"] and r["ours"]["states"] > r["ltl2ba_1_3"]["states"]]
    out.append((not worse, "never more states than LTL2BA"
                + (": " + ", ".join(f"{i} {a} > {b}" for i, a, b in worse) if worse else "")))
    if rnd is not None:
        out.append((rnd["ratio"] <= RANDOM_RATIO,
                    f"random total states {rnd['ours_total']} <= {RANDOM_RATIO:.2f} x Spot "
                    f"{rnd['spot_total']} (ratio {rnd['ratio']:.3f})"))
        if rnd["checked"]:
            out.append((not rnd["disagreements"], f"random formulas equivalent to Spot's: "
                        f"{len(rnd['disagreements'])} disagreements"))
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--anchors", type=Path, default=DEFAULT_ANCHORS,
                   help="anchor formulas with LTL2BA / Spot figures (default: %(default)s)")
    p.add_argument("--repeat", type=int, default=5, help="runs per formula and tool (median)")
    p.add_argument("--budget", type=float, default=5.0,
                   help="stop repeating a formula once its runs took this many CPU s")
    p.add_argument("--only", default="", help="comma-separated anchor ids to run")
    p.add_argument("--skip", default="", help="comma-separated anchor ids to leave out")
    p.add_argument("--random", type=int, default=200, help="number of random formulas (0: none)")
    p.add_argument("--seed", type=int, default=0, help="seed of spot.randltl")
    p.add_argument("--check", action="store_true",
                   help="also check each random translation's equivalence with Spot")
    p.add_argument("--json", type=Path, metavar="OUT", help="write the results as JSON")
    p.add_argument("--strict", action="store_true", help="exit 1 when a target fails")
    a = p.parse_args(argv)
    _import_tools()

    entries = json.loads(a.anchors.read_text())["formulas"]
    only = {s for s in a.only.split(",") if s}
    skip = {s for s in a.skip.split(",") if s}
    entries = [e for e in entries if (not only or e["id"] in only) and e["id"] not in skip]

    print(f"# mvltl LTL -> NBA benchmark\n\nmvltl {getattr(mvltl, '__version__', '?')}, "
          f"Spot {spot.version()}, Python {sys.version.split()[0]}\n")
    rows = anchor_table(entries, a.repeat, a.budget)
    print_table(rows)
    rnd = None
    if a.random > 0:
        print("random formulas ...", file=sys.stderr, flush=True)
        rnd = random_comparison(a.random, a.seed, a.check)
        print_random(rnd)
    res = targets(rows, rnd)
    print("## Targets (issue 2)\n")
    for ok, line in res:
        print(f"{'PASS' if ok else 'FAIL'}  {line}")
    n_fail = sum(not ok for ok, _ in res)
    print(f"\n{len(res) - n_fail} PASS, {n_fail} FAIL")
    if a.json:
        a.json.write_text(json.dumps({
            "spot_version": spot.version(),
            "anchors": rows,
            "random": rnd,
            "targets": [{"pass": ok, "what": line} for ok, line in res],
        }, indent=1))
    return 1 if (a.strict and n_fail) else 0


if __name__ == "__main__":
    sys.exit(main())
