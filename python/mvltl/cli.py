"""The ``mvltl`` command line (``mvltl --help``). Each subcommand is a small function."""
from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

from . import LtlSyntaxError, SpecError, TranslationLimitError, translate
from .locking import FolderLockedError
from .options import option

# The paper's task formulas (Sec. V) and the anchor formulas of the benchmarks.
DEMO_FORMULAS = {
    "phi1_fin": "G !o & F(g1 & F(g2 & F(g3 & F ginit)))",
    "phi1_inf": "G !o & GF(g1 & F(g2 & F(g3 & F ginit)))",
    "phi2_inf": "G !o & GF g1 & GF g2 & GF g3",
    "phi2_fin": "G !o & F g1 & F g2 & F g3",
    "fairness": "GF p -> GF q",
    "persistence": "FG p & GF q",
}


def _cmd_formulas(args: argparse.Namespace) -> int:
    from .plotting import draw_automaton

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"{'task':<12} {'states':>6} {'edges':>6} {'ms':>7}  formula")
    for name, formula in DEMO_FORMULAS.items():
        start = time.perf_counter()
        nba = translate(formula)
        ms = 1000 * (time.perf_counter() - start)
        print(f"{name:<12} {nba.num_states:>6} {nba.num_edges:>6} {ms:>7.2f}  {formula}")
        (out / f"{name}.hoa").write_text(nba.to_hoa())
        (out / f"{name}.dot").write_text(nba.to_dot())
        draw_automaton(nba, out / f"{name}.png", title=f"{name}: {formula}")
    print(f"\nwrote HOA, DOT and PNG drawings of each automaton to {out}/")
    print(f"\n{DEMO_FORMULAS['phi2_inf']} as HOA:\n{translate(DEMO_FORMULAS['phi2_inf']).to_hoa()}")
    # The main job: a minimally-violating plan for an infeasible task (g2 is walled in).
    from .planning import load_spec, plan
    from .plotting import plot_plan

    from .data import examples_dir

    example = examples_dir() / "car_phi1.yaml"
    if example.exists():
        spec = load_spec(example)
        result = plan(spec, seed=0)
        v = result.violation
        print(f"plan for {example.name} ({spec.task}): found {result.found}, violation {v['total']} "
              f"(prefix {v['prefix']}, suffix {v['suffix']}), {len(result.segments)} reach-avoid segments, "
              f"{result.stats['time_s']:.2f} s")
        for step in v["steps"]:
            print(f"  violated: {step['part']} needs '{step['required']}', reads {step['label'] or '{}'} (cost {step['cost']})")
        result.save(out / "car_phi1_plan.json")
        plot_plan(result, spec, out / "car_phi1_plan.png")
        print(f"wrote {out}/car_phi1_plan.json and {out}/car_phi1_plan.png")
    return 0


def _cmd_translate(args: argparse.Namespace) -> int:
    from . import _core

    limits = {k: v for k, v in (("max_states", args.max_states), ("max_edges", args.max_edges),
                                ("time_limit", args.time_limit)) if v is not None}
    try:
        nba = translate(args.formula, state_based=args.state_based, **limits)
    except LtlSyntaxError as e:     # with the caret and the hint for Unicode operators, as mvplan
        raise LtlSyntaxError(_core.formula_error_text(args.formula, e.column, e.message)) from None
    text = {"hoa": nba.to_hoa, "dot": nba.to_dot, "json": nba.to_json, "never": nba.to_never}[args.format]()
    sys.stdout.write(text)
    if args.png:
        from .plotting import draw_automaton

        draw_automaton(nba, args.png)
        print(f"wrote {args.png}", file=sys.stderr)
    return 0


def _plan_summary(plan) -> str:
    st = plan.stats
    if not plan.found:
        return f"no plan found ({st['iterations']} iterations, {st['time_s']:.3f} s)"
    v, c = plan.violation, plan.cost
    first = st.get("first_solution_s")
    first_text = f", first plan after {first * 1000:.1f} ms" if first is not None else ""
    bound = plan.lower_bound
    certified = ("not certified" if bound is None
                 else f"{'minimal' if plan.minimal else 'ABOVE'} (lower bound {bound})")
    return (
        f"plan found: {'satisfies the task' if plan.feasible else 'violates the task'}, violation {v['total']} "
        f"(prefix {v['prefix']}, suffix {v['suffix']}), {certified}, "
        f"length {c['prefix_length']:.3f} + {c['suffix_length']:.3f}, "
        f"{len(plan.segments)} segments, {st['iterations']} iterations, {st['nodes']} nodes, "
        f"{st['time_s']:.3f} s{first_text}"
    )


def _cmd_plan(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from .planning import load_spec, plan

    spec = load_spec(args.spec)
    nba = _read_automaton(args.nba) if args.nba else None
    bar = tqdm(total=1, unit="it", desc="planning", disable=True if args.quiet else None, leave=False)
    # Ctrl-C stops planning and keeps the best plan so far, as `mvplan plan` does; a second
    # Ctrl-C interrupts at once (KeyboardInterrupt).
    interrupted = []

    def on_sigint(_signum, _frame) -> None:
        interrupted.append(True)
        signal.signal(signal.SIGINT, signal.default_int_handler)

    def progress(done: int, budget: int, solved: bool) -> bool:
        if bar.total != budget:
            bar.reset(total=budget)
        bar.n = done
        bar.set_postfix_str("plan found" if solved else "searching", refresh=False)
        bar.refresh()
        return bool(interrupted)

    previous = signal.signal(signal.SIGINT, on_sigint)
    try:
        result = plan(spec, task=args.task, nba=nba, seed=args.seed, iterations=args.iterations,
                      time_limit=args.time_limit, relax=False if args.no_relax else None, beta=args.beta,
                      step=args.step, clearance=args.clearance, certify=False if args.no_certify else None,
                      progress=progress)
    except SpecError as err:
        if getattr(err, "key_path", None) == "task" and nba is not None:   # the automaton's APs, not the task line
            raise ValueError(f"{args.nba}: the automaton's {err.problem} (in {args.spec})") from None
        if getattr(err, "key_path", None) == "task" and args.task is not None:   # as mvplan: the option, not the file
            raise ValueError(f"--task: {err.problem} (in {args.spec})") from None
        raise
    finally:
        signal.signal(signal.SIGINT, previous)
        bar.close()
    to_stdout = args.out == "-"
    if to_stdout:
        sys.stdout.write(result.to_json())
    elif args.out:
        result.save(args.out)
    summary = sys.stderr if to_stdout else sys.stdout
    if interrupted:
        print("mvltl: interrupted; " + ("wrote the best plan found so far" if args.out else
                                        "the best plan found so far:"), file=sys.stderr)
    print(_plan_summary(result) + (f" -> {args.out}" if args.out and not to_stdout else ""), file=summary)
    if args.png:
        from .plotting import plot_plan

        plot_plan(result, spec, args.png)
        print(f"wrote {args.png}", file=summary)
    if not result.found:
        proven = result.certificate.get("computed") and result.lower_bound is None
        print("mvltl: no plan" + (" (proven: no plan exists in this workspace)" if proven
                                  else " (the time limit ended the search: raise --time-limit)"
                                  if result.certificate.get("stopped") else
                                  " (--no-relax: the task may be infeasible)" if args.no_relax else ""),
              file=sys.stderr)
        return 3
    if result.minimal is False:
        print(f"mvltl: warning: the plan's violation {result.violation['total']} is above its lower bound "
              f"{result.lower_bound}: not proven minimal (more --iterations may find a better plan)", file=sys.stderr)
        return 4
    return 0


def _read_automaton(path: str):
    """The automaton of ``--nba FILE`` (checked text: size, UTF-8), its errors naming the file."""
    from . import _core

    text = _core.read_input_file(path)
    try:
        return _core.Buchi.from_hoa(text)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None


def _cmd_plot(args: argparse.Namespace) -> int:
    from .planning import Plan, check_plan_matches, load_spec
    from .plotting import plot_plan

    plan = Plan.load(args.plan)
    spec = load_spec(args.spec)
    if not args.force:
        check_plan_matches(plan, spec, plan_name=args.plan)
    out = Path(args.out) if args.out else Path(args.plan).with_suffix(".png")
    plot_plan(plan, spec, out, trees=args.trees)
    print(f"wrote {out}")
    return 0


BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _cmd_bench(args: argparse.Namespace) -> int:
    import subprocess

    script = BENCHMARKS / f"{args.name}.py"
    if not script.exists():
        raise ValueError(f"no benchmark {args.name!r}: {script} not found (the benchmarks live in the source tree)")
    return subprocess.call([sys.executable, str(script), *args.args])


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mvltl", description="Minimally-violating LTL planning and learning.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    fm = sub.add_parser("formulas", help="translate the paper's formulas, draw their automata, plan an infeasible task")
    fm.add_argument("--out", default="out/formulas", help="output folder (default: out/formulas)")
    fm.set_defaults(func=_cmd_formulas)

    tr = sub.add_parser("translate", help="LTL formula -> Büchi automaton (as `mvplan ltl2nba`)")
    tr.add_argument("formula", help="LTL formula, Spot or SPIN syntax")
    tr.add_argument("--format", choices=["hoa", "dot", "json", "never"], default="hoa")
    tr.add_argument("--state-based", action="store_true", help="accepting states instead of accepting edges")
    tr.add_argument("--png", metavar="FILE", help="also draw the automaton to FILE")
    tr.add_argument("--max-states", type=option("states"), metavar="N",
                    help="stop when an automaton of the translation exceeds N states (default 20000; 0: none)")
    tr.add_argument("--max-edges", type=option("states"), metavar="N", help="the same for edges (default 200000; 0: none)")
    tr.add_argument("--time-limit", type=option("time_limit"), metavar="S", help="stop after S seconds (default: none)")
    tr.set_defaults(func=_cmd_translate)

    pl = sub.add_parser("plan", help="minimum-violation TL-RRT* plan for a spec file (as `mvplan plan`)",
                        description="Plan a minimally-violating lasso path for the workspace + task of SPEC. "
                                    "Options override the spec's planner keys. The summary says whether the "
                                    "plan's violation meets its certified lower bound. Exit status: 0 plan "
                                    "found (minimal, or not certified), 4 plan found above its lower bound, "
                                    "3 no plan, 2 bad input.")
    pl.add_argument("spec", metavar="SPEC", help="workspace + task file (YAML or JSON)")
    task = pl.add_mutually_exclusive_group()
    task.add_argument("--task", metavar="LTL", help="plan for this formula instead of the spec's task")
    task.add_argument("--nba", metavar="FILE.hoa", help="plan with this Buchi automaton (HOA) instead")
    pl.add_argument("--out", metavar="PLAN.json", help="write the plan JSON here ('-': stdout)")
    pl.add_argument("--seed", type=option("plan_seed"), help="random seed (same seed, same plan)")
    pl.add_argument("--iterations", type=option("iterations"), metavar="N", help="iteration budget")
    pl.add_argument("--time-limit", type=option("time_limit"), metavar="S", help="stop after S seconds")
    pl.add_argument("--no-relax", action="store_true", help="feasible plans only (standard TL-RRT*)")
    pl.add_argument("--beta", type=option("beta"), metavar="B",
                    help="weighted objective length + B * violation (inf: lexicographic, the default)")
    pl.add_argument("--step", type=option("step"), metavar="S", help="steering step eta")
    pl.add_argument("--clearance", type=option("clearance"), metavar="M",
                    help="plan for a robot M larger than the spec's (a margin for learned controllers)")
    pl.add_argument("--no-certify", action="store_true",
                    help="skip the violation certificate (lower bound and witness)")
    pl.add_argument("--png", metavar="FILE", help="also draw the plan to FILE")
    pl.add_argument("--quiet", action="store_true", help="no progress bar")
    pl.set_defaults(func=_cmd_plan)

    pp = sub.add_parser("plot", help="draw a plan JSON over its workspace to PNG")
    pp.add_argument("plan", metavar="PLAN.json")
    pp.add_argument("--spec", required=True, metavar="SPEC", help="the spec the plan was made for")
    pp.add_argument("--out", metavar="PNG", help="output file (default: PLAN.png)")
    pp.add_argument("--trees", action="store_true", help="also draw the planner's trees (when the plan has them)")
    pp.add_argument("--force", action="store_true", help="draw a plan that was not made for SPEC")
    pp.set_defaults(func=_cmd_plot)

    names = sorted(p.stem for p in BENCHMARKS.glob("*.py")) if BENCHMARKS.exists() else []
    bn = sub.add_parser("bench", help="run one of the benchmarks (benchmarks/*.py), which print tables",
                        description="Run benchmarks/NAME.py with the given arguments (e.g. mvltl bench planner -- --help).")
    bn.add_argument("name", choices=names or None, metavar="NAME", help=f"one of: {', '.join(names) or '(none found)'}")
    bn.add_argument("args", nargs=argparse.REMAINDER, help="arguments for the benchmark script")
    bn.set_defaults(func=_cmd_bench)

    from .cli_experiment import add_parser as add_experiment_parser
    from .cli_learning import add_parsers as add_learning_parsers

    add_experiment_parser(sub)
    add_learning_parsers(sub)
    return parser


#: Commands whose Ctrl-C leaves checkpoints that ``--resume`` continues from.
RESUMABLE = ("train", "demo", "experiment")


def _translation_limit_hint(command: str, limit: str) -> str:
    """Which option sets the limit a translation stopped at, for the command that ran it."""
    if command == "translate":
        return f"mvltl translate --{limit.replace('_', '-')} sets this limit"
    if limit == "time_limit":
        return "the planner's time limit, --time-limit or planner.time_limit, bounds the translation too"
    return (f"the planner translates with the default {limit}; mvltl translate --{limit.replace('_', '-')} "
            f"shows how large the automaton is")


def main(argv: list[str] | None = None) -> int:
    """Exit status: the command's (0 done, 3 no plan, 1 a training job failed), 2 bad input
    (the message names the file, key, option or limit), 130 interrupted. Never a traceback for
    bad input, a locked folder or memory exhaustion."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except LtlSyntaxError as err:
        text = str(err)
        print(f"mvltl: error: {text if 'malformed formula' in text else 'malformed formula: ' + text}",
              file=sys.stderr)
        return 2
    except (ValueError, OSError, FolderLockedError) as err:  # SpecError is a ValueError
        print(f"mvltl: error: {err}", file=sys.stderr)
        return 2
    except TranslationLimitError as err:
        print(f"mvltl: error: {err} ({_translation_limit_hint(args.command, err.limit)})", file=sys.stderr)
        return 2
    except MemoryError:
        print(f"mvltl: error: out of memory in 'mvltl {args.command}': the input is too large for the memory "
              f"available (a smaller automaton or formula, fewer iterations, or more memory)", file=sys.stderr)
        return 2
    except RecursionError:
        print(f"mvltl: error: 'mvltl {args.command}': the input is nested too deeply", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        hint = (f" (rerun mvltl {args.command} with --resume to continue from the checkpoints)"
                if args.command in RESUMABLE else "")
        print(f"mvltl: interrupted{hint}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
