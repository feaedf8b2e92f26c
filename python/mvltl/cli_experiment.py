"""``mvltl experiment ...``: the paper's experiments (see ``mvltl.experiments``).

Wire into the main parser with ``add_parser(subparsers)``; it sets ``func`` on the parsed
arguments, like the other subcommands.
"""
from __future__ import annotations

import argparse
import time

from . import experiments


def _budget(args: argparse.Namespace):
    methods = None
    if getattr(args, "methods", None):
        methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    return experiments.budget(args.budget, seeds=args.seeds, steps=args.steps, methods=methods)


def _protocol(args: argparse.Namespace):
    return experiments.protocol(args.protocol, split_length=args.split_length, lookahead=args.lookahead,
                                n_bar=args.n_bar)


def _cmd_infeasibility(args: argparse.Namespace) -> int:
    trials = args.trials if args.trials is not None else experiments.BUDGETS[args.budget].infeasibility_trials
    result = experiments.infeasibility(
        trials=trials,
        goals=args.goals,
        seed=args.seed,
        out_dir=args.out,
        iterations=args.iterations,
        time_limit=None if args.time_limit is not None and args.time_limit <= 0 else args.time_limit,
        seal_probability=args.seal_probability,
        progress=not args.quiet,
        results_md=None if args.no_report else args.results_md,
        figure=None if args.no_report else args.figure,
    )
    return _infeasibility_verdict(result, args.out, None if args.no_report else (args.results_md, args.figure))


def _infeasibility_verdict(result: dict, out: str, report: tuple[str, str] | None) -> int:
    """Print the study's table and its pass line; exit status 0 when every relaxed plan was found within 1 s."""
    experiments.print_summary(result)
    print(f"\nrecords: {out}/results.json" + ("" if report is None else f"; report: {report[0]}, {report[1]}"))
    s = result["summary"]
    ok = all(s[f"{t}/relaxed"]["success"] == 1.0 and s[f"{t}/relaxed"]["max_time_s"] < 1.0 for t in result["config"]["tasks"])
    print(("PASS" if ok else "FAIL") + "  relaxed: 100% success and every plan < 1 s")
    return 0 if ok else 1


def _print_learning(result: dict) -> None:
    print(f"{'task/method':<28} {'final success':>14} {'curve mean':>11}")
    for key, v in result["summary"].items():
        print(f"{key:<28} {v['final_mean']:>8.2f} ± {v['final_std']:.2f} {v['auc']:>11.2f}")
    for c in result["claims"]:
        print(f"{'holds' if c['holds'] else 'FAILS'}: D-RRT* beats {c['baseline']} on {c['scenario']}")


def _print_feasibility(result: dict) -> None:
    for r in result["records"]:
        print(f"{r['title']}: plan violation {r['sealed_plan_violation']} sealed -> {r['feasible_plan_violation']} "
              f"without the walls; exactly satisfied {r['exact']}/{r['episodes']}")


def _print_efficiency(result: dict) -> None:
    for key, v in result["summary"].items():
        wall = "-" if v["median_wall"] is None else f"{v['median_wall']:.0f} s"
        print(f"{key:<28} segments at 90 %: {v['reached']}/{v['segments']}; median wall per segment {wall}")


def _print_accepting(result: dict) -> None:
    print(f"{result['title']}: exact plan {'found' if result['strict_plan_found'] else 'none'}; "
          f"plan violation {result['plan_violation']}")
    for name, v in result["summary"].items():
        print(f"{name:<16} accepting-sets reward max {v['reward_max']}; minimally violating "
              f"{v['minimally_violating']}/{v['episodes']}")


PRINTERS = {"learning-curves": _print_learning, "feasibility": _print_feasibility,
            "efficiency": _print_efficiency, "accepting-sets": _print_accepting}


def _run_one(name: str, args: argparse.Namespace, budget) -> dict:
    protocol = _protocol(args)
    print(f"== experiment {name} (budget {budget.name}, protocol {protocol.tag})", flush=True)
    t0 = time.monotonic()
    result = experiments.EXPERIMENTS[name](budget, root=args.out, results_md=None if args.no_report else args.results_md,
                                           figures=args.figures, workers=args.workers, progress=not args.quiet,
                                           protocol=protocol)
    PRINTERS[name](result)
    print(f"== {name}: {time.monotonic() - t0:.0f} s", flush=True)
    return result


def _cmd_learning(args: argparse.Namespace) -> int:
    _run_one(args.experiment, args, _budget(args))
    if not args.no_report:
        print(f"report: {args.results_md}")
    return 0


def _cmd_all(args: argparse.Namespace) -> int:
    budget = _budget(args)
    t0 = time.monotonic()
    for name in experiments.EXPERIMENTS:
        _run_one(name, args, budget)
    print(f"== experiment infeasibility (budget {budget.name})", flush=True)
    out, figure = f"{args.out}/infeasibility", f"{args.figures}/infeasibility.png"
    result = experiments.infeasibility(trials=budget.infeasibility_trials, out_dir=out, progress=not args.quiet,
                                       results_md=None if args.no_report else args.results_md,
                                       figure=None if args.no_report else figure)
    code = _infeasibility_verdict(result, out, None if args.no_report else (args.results_md, figure))
    print(f"all experiments: {time.monotonic() - t0:.0f} s" + ("" if args.no_report else f"; report: {args.results_md}"))
    return code


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--budget", choices=list(experiments.BUDGETS), default="small",
                   help="tiny: seconds (tests); small: about 30 min on 2 cores per experiment (default); paper: full scale")
    p.add_argument("--out", default="out/experiments", help="runs, records and CSVs (default out/experiments)")
    p.add_argument("--workers", type=int, default=2, help="training / evaluation processes at once (default 2)")
    p.add_argument("--seeds", type=int, help="seeds per method (overrides the budget)")
    p.add_argument("--steps", type=int, help="environment steps per policy (overrides the budget)")
    p.add_argument("--results-md", default="docs/results.md", help="report file (default docs/results.md)")
    p.add_argument("--figures", default="docs/figures", help="folder of the PNG figures (default docs/figures)")
    p.add_argument("--no-report", action="store_true", help="do not touch the report")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    g = p.add_argument_group("protocol (the same for every method; docs/experiments.md)")
    g.add_argument("--protocol", choices=list(experiments.PROTOCOLS), default="paper",
                   help="paper: the paper's segments, no lookahead, nominal n-bar (default); pieces: segments cut "
                        "into 2.5 m pieces and lookahead 2, for every method")
    g.add_argument("--split-length", type=float, help="cut segments into pieces of about this length, m (0: no split; "
                                                      "overrides --protocol)")
    g.add_argument("--lookahead", type=int, help="reward targets in every method's observation (overrides --protocol)")
    g.add_argument("--n-bar", choices=["nominal", "step-limit"],
                   help="Theorem 1's n-bar for r++: the segment's nominal steps (the paper's) or the env's step "
                        "limit (ablation; overrides --protocol)")
    g.add_argument("--methods", help="comma-separated methods of the learning curves (default all: "
                                     + ",".join(experiments.METHODS) + ")")


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``experiment`` (with its subcommands) to an argparse subparsers object."""
    ex = subparsers.add_parser("experiment", help="the paper's experiments (Sec. V): learning curves, feasibility, "
                                                  "infeasibility, efficiency, accepting sets",
                               description="Reproduce the paper's experiments; each writes CSV/JSON under --out, PNG "
                                           "figures and its section of docs/results.md (docs/experiments.md).")
    sub = ex.add_subparsers(dest="experiment", required=True, metavar="EXPERIMENT")
    inf = sub.add_parser(
        "infeasibility",
        help="Sec. V-5.5: random cluttered workspaces with 12 goals, relaxed vs relax=False",
        description="The paper's infeasibility study (Sec. V-5.5): random trials of a cluttered 2D workspace "
                    "with 12 obstacle-free goal discs (some sealed inside walls), tasks phi_3,fin and phi_3,inf, "
                    "planned relaxed (minimum violation) and with relax=False. Writes the table to "
                    "docs/results.md and a bar chart to docs/figures/infeasibility.png. "
                    "Exit status 0 when every relaxed plan is found within 1 s.",
    )
    inf.add_argument("--budget", choices=list(experiments.BUDGETS), default="paper",
                     help="; ".join(f"{b.name}: {b.infeasibility_trials} trials" for b in experiments.BUDGETS.values())
                     + " (default paper)")
    inf.add_argument("--trials", type=int, help="number of trials (overrides --budget)")
    inf.add_argument("--goals", type=int, default=12, help="goal regions per trial (default 12)")
    inf.add_argument("--seed", type=int, default=0, help="seed of the random workspaces (default 0)")
    inf.add_argument("--iterations", type=int, default=2000, help="planner iteration budget per tree (default 2000)")
    inf.add_argument("--time-limit", type=float, default=0.75,
                     help="planner time limit per plan in s (default 0.75; 0: none)")
    inf.add_argument("--seal-probability", type=float, default=0.05,
                     help="probability that a goal is sealed inside a ring of walls (default 0.05)")
    inf.add_argument("--out", default="out/infeasibility", help="records and trial specs (default out/infeasibility)")
    inf.add_argument("--results-md", default="docs/results.md", help="report file (default docs/results.md)")
    inf.add_argument("--figure", default="docs/figures/infeasibility.png", help="bar chart (PNG)")
    inf.add_argument("--no-report", action="store_true", help="do not write the report and chart")
    inf.add_argument("--quiet", action="store_true", help="no progress bar")
    inf.set_defaults(func=_cmd_infeasibility)

    helps = {
        "learning-curves": "Fig. 4/5: D-RRT* vs G-RRT*, NED, TL at equal environment steps (chained policy, monitored)",
        "feasibility": "sealing walls removed: plan violation 0 and the chained policy satisfies the task exactly",
        "efficiency": "Fig. 6b: wall time per reach-avoid segment to 90 %% success, D-RRT* vs D-NED",
        "accepting-sets": "the accepting-sets reward (Hasanbeig et al.) is flat on phi1,fin with g2 sealed; ours is not",
    }
    for name, text in helps.items():
        p = sub.add_parser(name, help=text, description=text[0].upper() + text[1:] + ".")
        _common(p)
        p.set_defaults(func=_cmd_learning)
    al = sub.add_parser("all", help="every experiment in turn (infeasibility last), regenerating docs/results.md",
                        description="Run learning-curves, feasibility, efficiency, accepting-sets and infeasibility "
                                    "with one budget; training runs are shared and cached under --out.")
    _common(al)
    al.set_defaults(func=_cmd_all)
    return ex
