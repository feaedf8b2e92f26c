"""``mvltl experiment ...``: the paper's experiments (see ``mvltl.experiments``).

Wire into the main parser with ``add_parser(subparsers)``; it sets ``func`` on the parsed
arguments, like the other subcommands.
"""
from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

from . import experiments
from .options import option


def _budget(args: argparse.Namespace):
    methods = None
    if getattr(args, "methods", None):
        methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    return experiments.budget(args.budget, seeds=args.seeds, steps=args.steps, methods=methods)


def _protocol(args: argparse.Namespace):
    return experiments.protocol(args.protocol, split_length=getattr(args, "split_length", None),
                                lookahead=getattr(args, "lookahead", None), n_bar=getattr(args, "n_bar", None),
                                dynamics=args.dynamics)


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
        budget=args.budget if args.trials is None else None,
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


def _command() -> str:
    return "mvltl " + " ".join(shlex.quote(a) for a in sys.argv[1:])


def _schedule(names, args: argparse.Namespace, budget):
    """What ``names`` will train (``experiments.schedule``; makes and caches the plans)."""
    from .experiments.scenarios import scenarios_for
    from .experiments.schedule import make_schedule

    root, protocol = Path(args.out), _protocol(args)
    scen = scenarios_for(budget.world)
    return make_schedule([(n, experiments.EXPERIMENTS[n].runs(budget, scen, protocol, root)) for n in names], root)


def _eval_episodes(name: str, budget, sched) -> int:
    """Monitored chain episodes an experiment evaluates (not training: not in the ETA)."""
    # (a shared run's curve.json is cached by its first section: only the own runs count)
    return experiments.EXPERIMENTS[name].episodes(budget, [e.run for e in sched.own(name)])


def _dry_run(names, args: argparse.Namespace, budget) -> int:
    """Print the runs, the total steps and the estimated wall time; train nothing."""
    from .experiments.rate import hms, load_rate

    sched = _schedule(names, args, budget)
    rate = load_rate(args.out, args.rate)
    print(f"Dry run of `{_command()}` (budget {budget.name}, protocol {_protocol(args).tag}, --out {args.out}): "
          f"nothing is trained.\n")
    print("\n".join(sched.table()))
    print("\n| section | runs | policies | steps | done (cache) | to train | chain episodes to evaluate |")
    print("|---|---|---|---|---|---|---|")
    for name in names:
        own = sched.own(name)
        print(f"| {name} | {len(own)} | {sum(len(e.jobs) for e in own)} | {sched.total(name):,} | "
              f"{sched.done(name):,} | {sched.total(name) - sched.done(name):,} | {_eval_episodes(name, budget, sched):,} |")
    total, done = sched.total(), sched.done()
    print(f"\ntotal: {total:,} environment steps; {done:,} done (cached or checkpointed); {total - done:,} to train")
    if rate.steps_per_s > 0:
        print(f"estimated training wall time: {hms((total - done) / rate.steps_per_s)} at {rate.steps_per_s:,.1f} "
              f"steps/s ({rate.source}); evaluation of the chained policies comes on top")
    else:
        print(f"no estimate: no measured rate ({rate.source}); pass --rate STEPS_PER_S")
    return 0


def _run_one(name: str, args: argparse.Namespace, budget, overall=None) -> dict:
    protocol = _protocol(args)
    say = overall.write if overall is not None else print
    say(f"== experiment {name} (budget {budget.name}, protocol {protocol.tag})")
    if overall is not None:
        overall.section(name)
    t0 = time.monotonic()
    experiment = experiments.EXPERIMENTS[name]
    result = experiment.run(budget, root=args.out, results_md=None if args.no_report else args.results_md,
                            figures=args.figures, workers=args.workers, progress=not args.quiet, protocol=protocol,
                            overall=overall)
    for line in experiment.summary(result):
        print(line)
    say(f"== {name}: {time.monotonic() - t0:.0f} s")
    return result


def _start(names, args: argparse.Namespace, budget):
    """The overall bar of a command (``experiments.progress``), after printing its total."""
    from .experiments.progress import Overall

    sched = _schedule(names, args, budget)
    total, done = sched.total(), sched.done()
    print(f"== {total:,} environment steps in all ({done:,} done before: cache, checkpoints; "
          f"{total - done:,} to train); `--dry-run` lists the runs", flush=True)
    return Overall(sched, show=not args.quiet)


def _finish(overall, args: argparse.Namespace) -> None:
    from .experiments.rate import hms, save_rate

    rate = overall.rate
    print(f"== trained {overall.trained:,} environment steps in {hms(overall.train_wall_s)} of training"
          + (f" ({rate:,.1f} steps/s)" if rate else "") + f"; wall time {hms(overall.wall_s)}", flush=True)
    save_rate(args.out, overall.trained, overall.train_wall_s, _command())


def _cmd_learning(args: argparse.Namespace) -> int:
    budget = _budget(args)
    if args.dry_run:
        return _dry_run([args.experiment], args, budget)
    with _start([args.experiment], args, budget) as overall:
        _run_one(args.experiment, args, budget, overall)
    _finish(overall, args)
    if not args.no_report:
        print(f"report: {args.results_md}")
    return 0


def _cmd_all(args: argparse.Namespace) -> int:
    from .experiments.rate import hms
    from .experiments.report import machine_line, replace_section

    budget = _budget(args)
    names = [n for n, e in experiments.EXPERIMENTS.items() if e.in_all]
    if args.dry_run:
        return _dry_run(names, args, budget)
    t0 = time.monotonic()
    sections = []
    with _start(names, args, budget) as overall:
        for name in names:
            before = overall.poll()
            result = _run_one(name, args, budget, overall)
            sections.append(dict(section=name, wall_s=result["timing"]["wall_s"], steps=result["timing"]["steps"],
                                 trained_steps=overall.poll() - before))
    _finish(overall, args)
    print(f"== experiment infeasibility (budget {budget.name})", flush=True)
    out, figure = f"{args.out}/infeasibility", f"{args.figures}/infeasibility.png"
    t1 = time.monotonic()
    result = experiments.infeasibility(trials=budget.infeasibility_trials, out_dir=out, progress=not args.quiet,
                                       results_md=None if args.no_report else args.results_md,
                                       figure=None if args.no_report else figure, budget=budget.name)
    sections.append(dict(section="infeasibility", wall_s=round(time.monotonic() - t1, 1), steps=0, trained_steps=0))
    code = _infeasibility_verdict(result, out, None if args.no_report else (args.results_md, figure))
    wall = time.monotonic() - t0
    record = dict(command=_command(), budget=budget.name, protocol=_protocol(args).tag, sections=sections,
                  wall_s=round(wall, 1), steps=overall.total, trained_steps=overall.trained,
                  train_wall_s=round(overall.train_wall_s, 1), steps_per_s=overall.rate,
                  date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    from .atomic import atomic_write_text

    atomic_write_text(Path(args.out) / "all.json", json.dumps(record, indent=1) + "\n")
    for s in sections:
        print(f"   {s['section']:<16} {hms(s['wall_s']):>14}  {s['trained_steps']:>12,} steps trained")
    print(f"all experiments: {hms(wall)} ({wall:.0f} s)" + ("" if args.no_report else f"; report: {args.results_md}"))
    if not args.no_report:
        experiments.write_claims(args.results_md, args.out, _command(), infeasibility_dir=out, protocol=_protocol(args))
        rows = [f"| {s['section']} | {hms(s['wall_s'])} | {s['steps']:,} | {s['trained_steps']:,} |" for s in sections]
        replace_section(args.results_md, "Run of `mvltl experiment all`", "\n".join([
            f"`{record['command']}`. " + machine_line(), "",
            f"Wall time in all: **{hms(wall)}** ({wall:,.0f} s, measured); {overall.total:,} environment steps, "
            f"{overall.trained:,} of them trained by this command in {hms(overall.train_wall_s)} of training"
            + (f" ({overall.rate:,.1f} steps/s, all workers)" if overall.rate else "") + f" (records: "
            f"`{Path(args.out) / 'all.json'}`).", "",
            "| section | wall time | environment steps | trained by this command |", "|---|---|---|---|", *rows]),
            first=True)
    return code


def _cmd_claims(args: argparse.Namespace) -> int:
    protocol = _protocol(args)
    cs = experiments.write_claims(args.results_md, args.out, _command(),
                                  infeasibility_dir=args.infeasibility_out or f"{args.out}/infeasibility",
                                  protocol=None if protocol.is_default else protocol)
    for c in cs:
        print(f"{c['verdict']:<14} {c['claim']}")
    print(f"report: {args.results_md}")
    return 0


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--budget", choices=list(experiments.BUDGETS), default="small",
                   help="tiny: seconds (tests); small: about 30 min on 2 cores per experiment (default); paper: full scale")
    p.add_argument("--out", default="out/experiments", help="runs, records and CSVs (default out/experiments)")
    p.add_argument("--workers", type=option("workers"), default=2, help="training / evaluation processes at once (default 2)")
    p.add_argument("--seeds", type=option("seeds"), help="seeds per method (overrides the budget)")
    p.add_argument("--steps", type=option("steps"), help="environment steps per policy (overrides the budget)")
    p.add_argument("--results-md", default="docs/results.md", help="report file (default docs/results.md)")
    p.add_argument("--figures", default="docs/figures", help="folder of the PNG figures (default docs/figures)")
    p.add_argument("--no-report", action="store_true", help="do not touch the report")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--dry-run", action="store_true",
                   help="train nothing: print the runs (section, scenario, method, seed, policies, steps), the total "
                        "environment steps (done / to train) and the estimated training wall time")
    p.add_argument("--rate", type=option("rate"), help="training rate for the --dry-run estimate, steps/s (default: the rate "
                                              "the last command measured under --out, else the built-in one)")
    g = p.add_argument_group("protocol (the same for every method; docs/experiments.md)")
    g.add_argument("--protocol", choices=list(experiments.PROTOCOLS), default="paper",
                   help="paper: the paper's segments, no lookahead, nominal n-bar, plain SAC (default); pieces: "
                        "segments cut into 2.5 m pieces and lookahead 2; product: the paper's segments with the "
                        "product learner (lookahead 2, starts along the path, residual policy over the "
                        "path-following prior); for every method")
    _dynamics_option(g)
    g.add_argument("--split-length", type=option("length"), help="cut segments into pieces of about this length, m (0: no split; "
                                                      "overrides --protocol)")
    g.add_argument("--lookahead", type=option("lookahead"), help="reward targets in every method's observation (overrides --protocol)")
    g.add_argument("--n-bar", choices=["nominal", "step-limit"],
                   help="Theorem 1's n-bar for r++: the segment's nominal steps (the paper's) or the env's step "
                        "limit (ablation; overrides --protocol)")
    g.add_argument("--methods", help="comma-separated methods of the learning curves (default all: "
                                     + ",".join(experiments.METHODS) + ")")


def _dynamics_option(p) -> None:
    p.add_argument("--dynamics", choices=list(experiments.DYNAMICS), default="nominal",
                   help="physics every method trains and is evaluated in: nominal (default) or perturbed (the "
                        "robot's preset, where the path-following prior alone fails; docs/training.md)")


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
    inf.add_argument("--trials", type=option("trials"), help="number of trials (overrides --budget)")
    inf.add_argument("--goals", type=option("goals"), default=12, help="goal regions per trial (default 12)")
    inf.add_argument("--seed", type=option("seed"), default=0, help="seed of the random workspaces (default 0)")
    inf.add_argument("--iterations", type=option("iterations"), default=2000, help="planner iteration budget per tree (default 2000)")
    inf.add_argument("--time-limit", type=option("time_limit_or_none"), default=0.75,
                     help="planner time limit per plan in s (default 0.75; 0: none)")
    inf.add_argument("--seal-probability", type=option("probability"), default=0.05,
                     help="probability that a goal is sealed inside a ring of walls (default 0.05)")
    inf.add_argument("--out", default="out/infeasibility", help="records and trial specs (default out/infeasibility)")
    inf.add_argument("--results-md", default="docs/results.md", help="report file (default docs/results.md)")
    inf.add_argument("--figure", default="docs/figures/infeasibility.png", help="bar chart (PNG)")
    inf.add_argument("--no-report", action="store_true", help="do not write the report and chart")
    inf.add_argument("--quiet", action="store_true", help="no progress bar")
    inf.set_defaults(func=_cmd_infeasibility)

    for name, experiment in experiments.EXPERIMENTS.items():
        p = sub.add_parser(name, help=experiment.help,
                           description=experiment.help[0].upper() + experiment.help[1:] + ".")
        _common(p)
        p.set_defaults(func=_cmd_learning)
    al = sub.add_parser("all", help="every experiment in turn (infeasibility last), regenerating docs/results.md",
                        description="Run learning-curves, ablation, feasibility, efficiency, accepting-sets and "
                                    "infeasibility with one budget, then the claims' verdicts; training runs are "
                                    "shared and cached under --out, and an interrupted run resumes from them. Prints "
                                    "the total environment steps first, shows one overall progress bar (steps "
                                    "done / total, ETA) and the measured wall time per section and in all "
                                    "(<out>/all.json and docs/results.md). --dry-run only plans and estimates.")
    _common(al)
    al.set_defaults(func=_cmd_all)
    cl = sub.add_parser("claims", help="rewrite the claims' verdicts section of docs/results.md from the records",
                        description="Judge every claim of the paper's Sec. V from the experiments' records under "
                                    "--out (results_*.json, infeasibility/results.json): holds / does not hold / "
                                    "not run, with the rule and the numbers. Trains nothing.")
    cl.add_argument("--out", default="out/experiments", help="records of the experiments (default out/experiments)")
    cl.add_argument("--infeasibility-out", help="records of the infeasibility study (default <out>/infeasibility)")
    cl.add_argument("--results-md", default="docs/results.md", help="report file (default docs/results.md)")
    cl.add_argument("--protocol", choices=list(experiments.PROTOCOLS), default="paper",
                    help="judge the records of this protocol (default paper; its section title carries the tag)")
    _dynamics_option(cl)
    cl.set_defaults(func=_cmd_claims)
    return ex
