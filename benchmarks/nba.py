#!/usr/bin/env python3
"""LTL -> Büchi benchmark: mvltl.translate against LTL2BA 1.3 and Spot 2.13 (issues 2 and 15).

For every anchor formula of ``../shared/reference/nba_formulas.json`` it prints our states /
edges / median CPU time, the LTL2BA and Spot 2.13 figures recorded in that file, and Spot 2.13
measured in this run through ``spottl`` (``spot.translate(f, "BA")``); then three sections of
totals against Spot in the same run:

- genltl's pattern families (``spot.gen``): every fixed set (dac, eh, hkrss, lily, p, sb, sejk)
  and every parametric family at sizes ``--family-sizes`` (default 1-3), per family;
- random formulas (``spot.randltl``, 4 APs, tree size 15-25, like the anchors' ltlcross run:
  the automata of f and of !f) as the generator writes them: *unsimplified* (``simplify=0`` is
  spot.randltl's default, so this section has always been the unsimplified one);
- the same generator with Spot's simplifier applied first (``randltl(..., simplify=3)``);

and the targets of both issues as PASS/FAIL lines. ``--check`` also checks every automaton of
these sections for equivalence with the formula (Spot's ``are_equivalent``; it complements our
automata, which takes minutes on some family members: use it with ``--family-sizes 1``). Our translation
runs under ``--time-limit`` (TranslateOptions::time_limit): a formula past it counts as a failure.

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
TIME_LIMIT = 10.0  # s, our translation's per-formula limit in the sections (--time-limit)


def _import_tools() -> None:
    global mvltl, spot
    import warnings

    import mvltl as _mvltl

    try:
        with warnings.catch_warnings():  # spottl's SWIG modules warn on import
            warnings.simplefilter("ignore", DeprecationWarning)
            import spot as _spot
            import spot.gen  # noqa: F401  (genltl's pattern families)
    except ImportError:  # spottl is a test/benchmark dependency
        sys.exit("benchmarks/nba.py needs Spot's Python bindings: pip install spottl")
    mvltl, spot = _mvltl, _spot

REPO = Path(__file__).resolve().parent.parent
DEFAULT_ANCHORS = REPO / ".." / "shared" / "reference" / "nba_formulas.json"

# Targets of issue 2: states on anchor formulas, CPU seconds, and the random-set ratio.
STATE_TARGETS = {"b": 4, "c": 3, "h1": 3, "h4": 4, "h5": 2}  # plus fN = N
TIME_TARGETS = {"e12": 0.010, "f12": 0.010, "g8": 0.100}
RANDOM_RATIO = 1.10
# Issue 15: total states no larger than Spot's on the families and both random sets, no
# formula above 1 s, total CPU time below Spot's.
SIZE_RATIO = 1.0
MAX_FORMULA_S = 1.0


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
    try:
        nba, t, runs = timed(lambda: mvltl.translate(formula), repeat, budget)
    except mvltl.TranslationLimitError as e:  # the default budget (TranslateOptions::max_edges, ...)
        return {"states": None, "edges": None, "cpu_s": None, "runs": 1, "limit": str(e)}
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
    if d.get("limit"):
        return "budget"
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
        }
        # Spot needs minutes where our default budget stops (g12: 3^12 edges): not run then.
        row["spot_now"] = spot_now(f, repeat, budget) if row["ours"]["states"] is not None else None
        o, s = row["ours"], row["spot_now"]
        row["time_ratio"] = o["cpu_s"] / s["cpu_s"] if s and s["cpu_s"] > 0 else None
        rows.append(row)
        print(f"  {e['id']:>4}: ours {fmt_se(o)} {fmt_t(o['cpu_s'])}, spot {fmt_se(s)} "
              f"{fmt_t(s['cpu_s'] if s else None)}", file=sys.stderr, flush=True)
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
        now = r["spot_now"]
        print(f"| {r['id']} | {fmt_se(r['ours'])} | {fmt_t(r['ours']['cpu_s'])} | {lt} | {sref} "
              f"| {fmt_se(now)} | {fmt_t(now['cpu_s'] if now else None)} | {ratio} |")
    stopped = [r["id"] for r in rows if r["ours"].get("limit")]
    if stopped:
        print(f"\n{', '.join(stopped)}: stopped by the default translation budget "
              f"({rows[[r['id'] for r in rows].index(stopped[0])]['ours']['limit']}); Spot not run")
    print()
    print("Formulas:")
    for r in rows:
        print(f"- {r['id']}: `{r['formula']}`")
    print()


def compare(formula, check: bool) -> dict:
    """One formula (a spot.formula): our automaton and Spot's, sizes, CPU s, equivalence."""
    text = formula.to_str("spot", True).replace("X[!]", "X")  # strong next = X on infinite words
    t0 = time.process_time()
    try:
        nba = mvltl.translate(text, time_limit=TIME_LIMIT)
        ours, error = nba.num_states, None
    except mvltl.TranslationLimitError as e:
        nba, ours, error = None, None, str(e)
    t1 = time.process_time()
    aut = spot.translate(formula, "BA")
    t2 = time.process_time()
    row = {"formula": str(formula), "ours": ours, "spot": aut.num_states(), "ours_cpu_s": t1 - t0,
           "spot_cpu_s": t2 - t1, "error": error, "equivalent": None}
    if check and nba is not None:
        row["equivalent"] = bool(spot.are_equivalent(spot.automaton(nba.to_hoa()), formula))
    return row


def summarise(rows: list[dict]) -> dict:
    done = [r for r in rows if r["ours"] is not None]
    ours = sum(r["ours"] for r in done)
    theirs = sum(r["spot"] for r in done)
    slowest = max(rows, key=lambda r: r["ours_cpu_s"]) if rows else None
    return {
        "formulas": len(rows),
        "ours_states": ours,
        "spot_states": theirs,
        "ratio": ours / theirs if theirs else float("inf"),
        "bigger": sum(r["ours"] > r["spot"] for r in done),
        "smaller": sum(r["ours"] < r["spot"] for r in done),
        "ours_cpu_s": sum(r["ours_cpu_s"] for r in rows),
        "spot_cpu_s": sum(r["spot_cpu_s"] for r in rows),
        "max_ours_cpu_s": slowest["ours_cpu_s"] if slowest else 0.0,
        "slowest": slowest["formula"] if slowest else None,
        "failed": [r["formula"] for r in rows if r["error"]],
        "disagreements": [r["formula"] for r in rows if r["equivalent"] is False],
        "checked": any(r["equivalent"] is not None for r in rows),
        "worst": sorted(({"extra": r["ours"] - r["spot"], "ours": r["ours"], "spot": r["spot"],
                          "formula": r["formula"]} for r in done if r["ours"] > r["spot"]),
                        key=lambda w: (-w["extra"], w["formula"]))[:10],
    }


def family_formulas(sizes: list[int]) -> list[tuple[str, object]]:
    """(family, formula) for genltl's fixed sets and its parametric families at ``sizes``."""
    gen = spot.gen
    out = []
    for p in range(gen.LTL_BEGIN, gen.LTL_END):
        name = gen.ltl_pattern_name(p)
        fixed = gen.ltl_pattern_max(p)
        args = range(1, fixed + 1) if fixed > 0 else sizes
        for n in args:
            try:
                f = gen.ltl_pattern(p, n, n) if gen.ltl_pattern_argc(p) == 2 else gen.ltl_pattern(p, n)
            except (RuntimeError, ValueError):  # a size the family does not have
                continue
            out.append((name, f))
    return out


def family_comparison(sizes: list[int], check: bool) -> dict:
    per_family: dict[str, list[dict]] = {}
    for name, f in family_formulas(sizes):
        per_family.setdefault(name, []).append(compare(f, check))
    rows = [r for rs in per_family.values() for r in rs]
    return {"sizes": sizes, "total": summarise(rows),
            "families": {name: summarise(rs) for name, rs in per_family.items()}}


def random_comparison(count: int, seed: int, check: bool, simplify: int = 0) -> dict:
    """Total states over the automata of f and !f for ``count`` randltl formulas."""
    gen = spot.randltl(4, count, seed=seed, tree_size=(15, 25), simplify=simplify)
    rows = {"f": [], "not_f": []}
    for f in gen:
        rows["f"].append(compare(f, check))
        rows["not_f"].append(compare(spot.formula.Not(f), check))
    total = summarise(rows["f"] + rows["not_f"])
    return {"count": count, "seed": seed, "simplify": simplify, "total": total,
            "f": summarise(rows["f"]), "not_f": summarise(rows["not_f"])}


def print_summary_rows(named: list[tuple[str, dict]]) -> None:
    print("| | formulas | ours states | Spot states | ratio | bigger / smaller | ours CPU s | Spot CPU s "
          "| slowest (ours) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, t in named:
        print(f"| {name} | {t['formulas']} | {t['ours_states']} | {t['spot_states']} | {t['ratio']:.3f} "
              f"| {t['bigger']} / {t['smaller']} | {t['ours_cpu_s']:.3f} | {t['spot_cpu_s']:.3f} "
              f"| {fmt_t(t['max_ours_cpu_s'])} |")


def print_details(t: dict) -> None:
    if t["worst"]:
        print("largest excess over Spot:")
        for w in t["worst"][:5]:
            print(f"  +{w['extra']} ({w['ours']} vs {w['spot']}): {w['formula']}")
    print(f"slowest of ours: {fmt_t(t['max_ours_cpu_s'])}: {t['slowest']}")
    for f in t["failed"]:
        print(f"  STOPPED (time limit {TIME_LIMIT} s): {f}")
    if t["checked"]:
        print(f"equivalence checked with Spot: {len(t['disagreements'])} disagreements")
        for d in t["disagreements"][:5]:
            print(f"  NOT EQUIVALENT: {d}")
    print()


def print_families(r: dict) -> None:
    print(f"## genltl pattern families (fixed sets; parametric at sizes {r['sizes']}), automata of f\n")
    print_summary_rows([(name, t) for name, t in r["families"].items()] + [("**total**", r["total"])])
    print()
    print_details(r["total"])


def print_random(r: dict) -> None:
    how = ("unsimplified (simplify=0, spot.randltl's default)" if r["simplify"] == 0
           else f"simplified by Spot first (simplify={r['simplify']})")
    print(f"## Random formulas, {how}: {r['count']} x spot.randltl(4 APs, tree_size 15-25, "
          f"seed {r['seed']}), automata of f and !f\n")
    print_summary_rows([("f", r["f"]), ("!f", r["not_f"]), ("**total**", r["total"])])
    print()
    print_details(r["total"])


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
             if r["ltl2ba_1_3"] and r["ours"]["states"] is not None
             and r["ours"]["states"] > r["ltl2ba_1_3"]["states"]]
    out.append((not worse, "never more states than LTL2BA"
                + (": " + ", ".join(f"{i} {a} > {b}" for i, a, b in worse) if worse else "")))
    if rnd is not None:
        t = rnd["total"]
        out.append((t["ratio"] <= RANDOM_RATIO,
                    f"random total states {t['ours_states']} <= {RANDOM_RATIO:.2f} x Spot "
                    f"{t['spot_states']} (ratio {t['ratio']:.3f})"))
    return out


def issue15_targets(sections: list[tuple[str, dict]]) -> list[tuple[bool, str]]:
    out = []
    for name, t in sections:
        out.append((t["ratio"] <= SIZE_RATIO and not t["failed"],
                    f"{name}: total states {t['ours_states']} <= Spot {t['spot_states']} (ratio {t['ratio']:.3f})"
                    + (f", {len(t['failed'])} stopped" if t["failed"] else "")))
        out.append((t["max_ours_cpu_s"] <= MAX_FORMULA_S,
                    f"{name}: slowest formula {fmt_t(t['max_ours_cpu_s'])} <= {fmt_t(MAX_FORMULA_S)}"))
        out.append((t["ours_cpu_s"] < t["spot_cpu_s"],
                    f"{name}: total CPU {t['ours_cpu_s']:.3f} s < Spot {t['spot_cpu_s']:.3f} s"))
        if t["checked"]:
            out.append((not t["disagreements"], f"{name}: equivalent to the formula: "
                        f"{len(t['disagreements'])} disagreements"))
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
    p.add_argument("--no-simplified", action="store_true",
                   help="leave out the random formulas simplified by Spot first (simplify=3)")
    p.add_argument("--family-sizes", default="1,2,3",
                   help="sizes of genltl's parametric families (comma-separated; empty: no family section)")
    p.add_argument("--time-limit", type=float, default=10.0,
                   help="our translation's time limit per formula in the sections (s; default %(default)s)")
    p.add_argument("--check", action="store_true",
                   help="also check each translation of the sections for equivalence with Spot")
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
    global TIME_LIMIT
    TIME_LIMIT = a.time_limit
    rows = anchor_table(entries, a.repeat, a.budget)
    print_table(rows)
    sections = []
    fam = None
    sizes = [int(x) for x in a.family_sizes.split(",") if x]
    if sizes:
        print("genltl families ...", file=sys.stderr, flush=True)
        fam = family_comparison(sizes, a.check)
        print_families(fam)
        sections.append(("genltl families", fam["total"]))
    rnd = raw = None
    if a.random > 0:
        print("random formulas ...", file=sys.stderr, flush=True)
        rnd = random_comparison(a.random, a.seed, a.check)
        print_random(rnd)
        sections.append(("random 4-AP (unsimplified)", rnd["total"]))
        if not a.no_simplified:
            print("random formulas simplified by Spot ...", file=sys.stderr, flush=True)
            raw = random_comparison(a.random, a.seed, a.check, simplify=3)
            print_random(raw)
            sections.append(("random 4-AP simplified by Spot", raw["total"]))
    res = targets(rows, rnd)
    print("## Targets (issue 2)\n")
    for ok, line in res:
        print(f"{'PASS' if ok else 'FAIL'}  {line}")
    res15 = issue15_targets(sections)
    print("\n## Targets (issue 15)\n")
    for ok, line in res15:
        print(f"{'PASS' if ok else 'FAIL'}  {line}")
    res = res + res15
    n_fail = sum(not ok for ok, _ in res)
    print(f"\n{len(res) - n_fail} PASS, {n_fail} FAIL")
    if a.json:
        a.json.write_text(json.dumps({
            "spot_version": spot.version(),
            "anchors": rows,
            "families": fam,
            "random": rnd,
            "random_simplified": raw,
            "targets": [{"pass": ok, "what": line} for ok, line in res],
        }, indent=1))
    return 1 if (a.strict and n_fail) else 0


if __name__ == "__main__":
    sys.exit(main())
