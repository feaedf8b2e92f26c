"""``mvltl experiment ...``: the paper's experiments (see ``mvltl.experiments``).

Wire into the main parser with ``add_parser(subparsers)``; it sets ``func`` on the parsed
arguments, like the other subcommands.
"""
from __future__ import annotations

import argparse

from . import experiments


def _cmd_infeasibility(args: argparse.Namespace) -> int:
    trials = args.trials if args.trials is not None else experiments.BUDGETS[args.budget]["trials"]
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
    experiments.print_summary(result)
    print(f"\nrecords: {args.out}/results.json" + ("" if args.no_report else f"; report: {args.results_md}, {args.figure}"))
    s = result["summary"]
    ok = all(s[f"{t}/relaxed"]["success"] == 1.0 and s[f"{t}/relaxed"]["max_time_s"] < 1.0 for t in result["config"]["tasks"])
    print(("PASS" if ok else "FAIL") + "  relaxed: 100% success and every plan < 1 s")
    return 0 if ok else 1


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``experiment`` (with its subcommands) to an argparse subparsers object."""
    ex = subparsers.add_parser("experiment", help="the paper's experiments (infeasibility study)",
                               description="Reproduce the paper's experiments.")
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
    inf.add_argument("--budget", choices=sorted(experiments.BUDGETS), default="paper",
                     help="small: 10 trials; paper: 50 trials (default)")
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
    return ex
