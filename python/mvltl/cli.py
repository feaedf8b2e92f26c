"""The ``mvltl`` command line (``mvltl --help``). Each subcommand is a small function."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from . import LtlSyntaxError, translate

# The paper's task formulas (Sec. V) and the anchor formulas of the benchmarks.
DEMO_FORMULAS = {
    "phi1_fin": "G !o & F(g1 & F(g2 & F(g3 & F ginit)))",
    "phi1_inf": "G !o & GF(g1 & F(g2 & F(g3 & F ginit)))",
    "phi2_inf": "G !o & GF g1 & GF g2 & GF g3",
    "phi2_fin": "G !o & F g1 & F g2 & F g3",
    "fairness": "GF p -> GF q",
    "persistence": "FG p & GF q",
}


def _cmd_demo(args: argparse.Namespace) -> int:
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
    return 0


def _cmd_translate(args: argparse.Namespace) -> int:
    nba = translate(args.formula, state_based=args.state_based)
    text = {"hoa": nba.to_hoa, "dot": nba.to_dot, "json": nba.to_json, "never": nba.to_never}[args.format]()
    sys.stdout.write(text)
    if args.png:
        from .plotting import draw_automaton

        draw_automaton(nba, args.png)
        print(f"wrote {args.png}", file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mvltl", description="Minimally-violating LTL planning and learning.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    demo = sub.add_parser("demo", help="translate the paper's task formulas and draw their automata")
    demo.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    demo.set_defaults(func=_cmd_demo)

    tr = sub.add_parser("translate", help="LTL formula -> Büchi automaton (as `mvplan ltl2nba`)")
    tr.add_argument("formula", help="LTL formula, Spot or SPIN syntax")
    tr.add_argument("--format", choices=["hoa", "dot", "json", "never"], default="hoa")
    tr.add_argument("--state-based", action="store_true", help="accepting states instead of accepting edges")
    tr.add_argument("--png", metavar="FILE", help="also draw the automaton to FILE")
    tr.set_defaults(func=_cmd_translate)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except LtlSyntaxError as err:
        print(f"mvltl: error: malformed formula: {err}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as err:
        print(f"mvltl: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
