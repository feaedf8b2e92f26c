"""``mvltl train``, ``run``, ``eval`` and ``demo``: the learning side on the command line.

A training folder (``--out`` of ``mvltl train``) holds ``train.json`` (what was trained, for
``run`` / ``eval``), ``plan.json`` and one sub-folder per policy (log, curve, model, checkpoint;
see training/worker.py); ``mvltl demo`` adds plots, the run and the evaluation.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from .data import example
from .monitor import EVAL_EPISODE_SEED
from .options import option
from .training.plans import train_plan

__all__ = ["add_parsers", "train_plan"]

#: The spec `mvltl demo` runs without --spec (in ``data.examples_dir()``).
DEMO_SPEC_NAME = "demo_car.yaml"
#: Margin (m) the demo plans with around the robot: the policies track the plan with some error.
#: (The quadrotor's plain-SAC policies needed 0.3 m; the residual policies over the prior fly the
#: 0.1 m plans, docs/benchmarks.md "Learning".)
DEMO_CLEARANCE = 0.1
#: Steps per policy in the demo (each stops earlier once its evaluation succeeds every time).
DEMO_BUDGET = 30_000


def _print_results(manifest: dict) -> int:
    """The per-piece table of a training: best periodic evaluation, steps to 90 %, and on the
    held-out starts the kept policy against the prior alone."""
    failed = 0
    print(f"{'job':<14} {'status':<7} {'steps':>7} {'success':>8} {'to 90%':>8} {'held-out':>9} {'prior':>6} {'wall s':>7}")
    for r in manifest["results"]:
        if r.get("status") != "ok":
            failed += 1
            print(f"{r['name']:<14} failed  {r.get('error', '')}")
            continue
        to90 = "-" if r.get("steps_to_90") is None else str(r["steps_to_90"])
        h = r.get("heldout") or {}
        kept = f"{h['success']:.0%}" if h else "-"
        prior = f"{h['prior_success']:.0%}" if h else "-"
        print(f"{r['name']:<14} {'ok':<7} {r['steps']:>7} {r['best_success']:>8.0%} {to90:>8} {kept:>9} {prior:>6} "
              f"{r['wall_s']:>7.1f}")
    return failed


def _config(args):
    from .training.config import load_config

    board = getattr(args, "tensorboard", None)
    if board:
        from .training import board as tensorboard

        if not tensorboard.available():     # before any job starts, not in each
            raise ValueError(tensorboard.MISSING)
    return load_config(args.config, protocol=args.protocol, steps=args.budget, dynamics=_dynamics_arg(args),
                       tensorboard=str(Path(board).resolve()) if board else None)


def _dynamics_arg(args):
    """``--dynamics``: nominal, perturbed, or a YAML/JSON mapping of the robot's fields (or a file
    of one); None when not given."""
    value = getattr(args, "dynamics", None)
    if value is None or value in ("nominal", "perturbed"):
        return value
    import yaml

    path = Path(value)
    text = path.read_text() if path.is_file() else value
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ValueError(f"--dynamics: cannot parse {value!r} ({e})") from None
    if not isinstance(data, dict):
        raise ValueError(f"--dynamics: expected nominal, perturbed or a mapping such as '{{steering_bias: 0.5}}', "
                         f"got {value!r}")
    return data


def _cmd_train(args: argparse.Namespace) -> int:
    from .planning import Plan, load_spec

    plan = Plan.load(args.plan)
    spec = load_spec(args.spec)
    cfg = _config(args)
    try:
        segments = None if args.segments is None else [int(s) for s in args.segments.split(",")]
    except ValueError:
        raise ValueError(f"--segments: expected segment indices such as 0,2, got {args.segments!r}") from None
    manifest = train_plan(plan, spec, args.robot, args.reward, cfg, args.out, workers=args.workers,
                          backend=args.backend, address=args.address, resume=args.resume, laps=args.laps,
                          seed=args.seed, segments=segments, progress=not args.quiet, force=args.force,
                          plan_name=args.plan, trainer=args.trainer, slots=args.slots)
    failed = _print_results(manifest)
    print(f"wrote {args.out}/train.json ({manifest['wall_s']:.1f} s)")
    if failed:
        print(f"mvltl: {failed} training job(s) failed (see their result.json); rerun with --resume to continue",
              file=sys.stderr)
        return 1
    return 0


def _cmd_finetune(args: argparse.Namespace) -> int:
    from .chain import ChainedPolicy
    from .locking import folder_lock
    from .training.handovers import HANDOVERS, finetune

    with folder_lock(args.out, "mvltl finetune"):
        manifest = finetune(ChainedPolicy.load(args.train_dir), args.train_dir, args.out, episodes=args.episodes,
                            steps=args.budget, workers=args.workers, backend=args.backend, address=args.address,
                            seed=args.seed, progress=not args.quiet, trainer=args.trainer, slots=args.slots)
    done = json.loads((Path(args.out) / HANDOVERS).read_text())["pieces"]
    print(f"{'piece':<12} {'hand-overs':>10} {'failed':>7}  action")
    for p in done:
        print(f"{p['name']:<12} {p['handovers']:>10} {p['failures']:>7}  {'fine-tuned' if p['finetuned'] else 'kept'}")
    failed = _print_results(dict(results=[r for r, p in zip(manifest["results"], done) if p["finetuned"]]))
    print(f"wrote {args.out}/train.json; evaluate with: mvltl eval {args.out}")
    return 1 if failed else 0


def _run_and_report(policy, args, out_dir: Path) -> dict:
    from .envs import save_rollout
    from .plotting import plot_plan

    episode, frames = policy.run(seed=args.seed, render=bool(args.gif))
    out_dir.mkdir(parents=True, exist_ok=True)
    traj = out_dir / "trajectory.json"
    episode.save(traj)
    png = out_dir / "trajectory.png"
    job = policy.jobs[0]
    from .planning import parse_spec

    plot_plan(policy.plan, parse_spec(job.spec_json), png,
              trajectories=[(episode.positions, episode.collided)],
              title=f"executed: violation {episode.violation:g} (plan minimum {episode.plan_minimum}), "
                    f"{'collision' if episode.collided else 'no collision'}, {episode.laps_completed} laps")
    if args.gif and frames:
        save_rollout(frames, args.gif)
    verdict = "SUCCESS" if episode.success else "FAILURE"
    print(f"{verdict}: monitored violation {episode.violation:g} (plan minimum {episode.plan_minimum}); "
          f"collision {'yes' if episode.collided else 'no'}; goals visited {', '.join(episode.goals_visited) or '-'}; "
          f"laps completed {episode.laps_completed}/{episode.laps}; timeouts {episode.timeouts}; "
          f"{episode.steps} steps, {episode.wall_s:.1f} s")
    print(f"wrote {traj} and {png}" + (f" and {args.gif}" if args.gif else ""))
    return episode.to_dict()


def _cmd_run(args: argparse.Namespace) -> int:
    from .chain import ChainedPolicy

    policy = ChainedPolicy.load(args.train_dir, laps=args.laps, prior=args.prior, dynamics=_dynamics_arg(args))
    out = Path(args.out) if args.out else Path(args.train_dir) / ("run_prior" if args.prior else "run")
    ep = _run_and_report(policy, args, out)
    return 0 if ep["success"] else 1


def _cmd_eval(args: argparse.Namespace) -> int:
    from .chain import ChainedPolicy, evaluate_chain, summary_line
    from .atomic import atomic_write_text

    policy = ChainedPolicy.load(args.train_dir, laps=args.laps, prior=args.prior, dynamics=_dynamics_arg(args))
    if args.pieces:
        from .piece_eval import evaluate_pieces, pieces_table

        rows = evaluate_pieces(policy, args.episodes, seed=args.seed)
        name = "eval_pieces_prior.json" if args.prior else "eval_pieces.json"
        out = Path(args.out) if args.out else Path(args.train_dir) / name
        atomic_write_text(out, json.dumps(rows, indent=1) + "\n")
        print(pieces_table(rows))
        print(f"wrote {out}")
        return 0
    result = evaluate_chain(policy, args.episodes, seed=args.seed, progress=not args.quiet)
    out = Path(args.out) if args.out else Path(args.train_dir) / ("eval_prior.json" if args.prior else "eval.json")
    atomic_write_text(out, json.dumps(result, indent=1) + "\n")
    print(f"wrote {out}")
    print(summary_line(result))
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from .export import export_chain

    out = Path(args.out) if args.out else Path(args.train_dir) / f"export_{args.format}"
    try:
        chain_file = export_chain(args.train_dir, out, args.format, laps=args.laps)
    except RuntimeError as e:          # a missing exporter package
        print(f"mvltl: error: {e}", file=sys.stderr)
        return 2
    record = json.loads(chain_file.read_text())
    print(f"wrote {len(record['pieces'])} {args.format} actors and {chain_file} "
          f"(order: {len(record['order'])} pieces, {record['laps']} suffix laps)")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from .locking import folder_lock

    with folder_lock(args.out, "mvltl demo"):
        return _demo(args)


def _demo(args: argparse.Namespace) -> int:
    from .chain import ChainedPolicy, evaluate_chain, summary_line
    from .planning import load_spec, plan
    from .plotting import plot_learning_curve, plot_plan
    from .atomic import atomic_write_text

    t0 = time.monotonic()
    spec_path = Path(args.spec) if args.spec else example(DEMO_SPEC_NAME)
    spec = load_spec(spec_path)
    robot = args.robot or ("car" if spec.dimension == 2 else "drone")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"[1/4] planning {spec_path.name}: {spec.task}")
    clearance = DEMO_CLEARANCE if args.clearance is None else args.clearance
    result = plan(spec, seed=args.seed, clearance=clearance)
    if not result.found:
        print("mvltl demo: no plan found", file=sys.stderr)
        return 3
    v = result.violation
    print(f"      violation {v['total']} (prefix {v['prefix']}, suffix {v['suffix']}), "
          f"{len(result.segments)} segments, {result.stats['time_s']:.2f} s")
    plot_plan(result, spec, out / "plan.png")
    cfg = _config(args)
    from .pieces import chain_pieces

    units = len(chain_pieces(result, cfg.split_length))
    split = f"pieces of at most {cfg.split_length:g} m" if cfg.split_length else "whole segments"
    print(f"[2/4] training {units} policies with SAC for the {len(result.segments)} segments ({split}, "
          f"{'residual over the path-following prior' if cfg.residual else 'plain SAC'}; {cfg.steps} steps each at "
          f"most, {args.workers} workers)")
    manifest = train_plan(result, spec, robot, "tube", cfg, out, workers=args.workers, laps=args.laps,
                          seed=args.seed, progress=not args.quiet, trainer=args.trainer, slots=args.slots)
    failed = _print_results(manifest)
    logs = [r["log"] for r in manifest["results"] if r.get("status") == "ok"]
    if logs:
        plot_learning_curve(logs, out / "learning_curves.png", title=f"{spec_path.name}: segment learning curves")
    if failed:
        print(f"mvltl demo: {failed} segment(s) failed to train", file=sys.stderr)
        return 1
    final, tuned_rounds = _finetune_rounds(out, args)
    policy = ChainedPolicy.load(final, laps=args.laps)
    print("[3/4] running the chained policy once")
    run_args = argparse.Namespace(seed=args.seed, gif=str(out / "run.gif") if args.gif else None)
    _run_and_report(policy, run_args, out / "run")
    print(f"[4/4] evaluating {args.episodes} episodes (and the chain of priors alone, for comparison)")
    ev = evaluate_chain(policy, args.episodes, seed=EVAL_EPISODE_SEED, progress=not args.quiet)
    atomic_write_text(out / "eval.json", json.dumps(ev, indent=1) + "\n")
    ev_prior = evaluate_chain(ChainedPolicy.load(final, laps=args.laps, prior=True), args.episodes, seed=EVAL_EPISODE_SEED,
                              progress=False)
    atomic_write_text(out / "eval_prior.json", json.dumps(ev_prior, indent=1) + "\n")
    wall = time.monotonic() - t0
    print(f"\n{'stage':<10} {'result':<60}")
    print(f"{'plan':<10} violation {v['total']} in {result.stats['time_s']:.2f} s")
    print(f"{'train':<10} {len(manifest['results'])} policies in {manifest['wall_s']:.0f} s")
    for k, (folder, names, wall_ft) in enumerate(tuned_rounds, 1):
        print(f"{'finetune':<10} round {k}: {', '.join(names) or 'no piece failed from its hand-overs'}"
              + (f" in {wall_ft:.0f} s -> {folder}" if names else ""))
    print(f"{'evaluate':<10} {ev['successes']}/{ev['episodes']} successes, {ev['collisions']} collisions, "
          f"{ev['timeouts']} segment timeouts")
    print(f"{'prior':<10} {ev_prior['successes']}/{ev_prior['episodes']} successes, {ev_prior['collisions']} "
          f"collisions (the path-following prior alone on the same pieces)")
    print(f"wrote {out}/ (plan.png, learning_curves.png, run/trajectory.png, eval.json)")
    print(summary_line(ev, wall_s=wall))
    return 0


def _finetune_rounds(out: Path, args) -> tuple[Path, list]:
    """The demo's hand-over fine-tuning (training/handovers.py): up to ``--finetune-rounds``
    rounds, each into ``out/finetune_<k>``, until a round finds no piece failing from the states
    the chain hands it. Returns the final training folder and, per round, (folder, fine-tuned
    pieces, wall s)."""
    import shutil

    from .chain import ChainedPolicy
    from .training.handovers import HANDOVERS, finetune

    if args.finetune_rounds < 0:
        raise ValueError(f"--finetune-rounds must be >= 0, got {args.finetune_rounds}")
    from .locking import folder_lock

    final, rounds = out, []
    for k in range(1, args.finetune_rounds + 1):
        folder = out / f"finetune_{k}"
        print(f"      hand-over round {k}: recording {args.finetune_episodes} chain runs")
        with folder_lock(folder, "mvltl demo"):
            manifest = finetune(ChainedPolicy.load(final), final, folder, episodes=args.finetune_episodes,
                                steps=args.finetune_budget, workers=args.workers, seed=10_000 * k,
                                progress=not args.quiet, trainer=args.trainer, slots=args.slots)
        pieces = json.loads((folder / HANDOVERS).read_text())["pieces"]
        names = [p["name"] for p in pieces if p["finetuned"]]
        rounds.append((folder, names, manifest["wall_s"]))
        if not names:
            shutil.rmtree(folder)   # nothing changed: the chain stays where it was
            break
        print(f"      fine-tuned {', '.join(names)} ({args.finetune_budget} steps each at most)")
        final = folder
    return final, rounds


def _add_dynamics_option(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--dynamics", metavar="D",
                   help=f"{what}: nominal, perturbed (the robot's preset) or a mapping of its fields, e.g. "
                        "'{steering_bias: 0.5, lag: 2}' (car) or '{mass: 1.1, wind: [0.5, 0, 0], drag: 0.5}' "
                        "(quadrotor), or a YAML file of one (docs/envs.md, \"Dynamics\")")


def _add_training_options(p: argparse.ArgumentParser, budget_default: int | None) -> None:
    from .training.config import PROTOCOLS

    p.add_argument("--budget", type=option("steps"), metavar="STEPS", default=budget_default,
                   help="environment steps per segment (default: the config's steps)")
    p.add_argument("--config", metavar="FILE", help="training config (YAML/JSON; keys of TrainConfig, docs/training.md)")
    p.add_argument("--protocol", choices=list(PROTOCOLS), default="product",
                   help="product: pieces, starts along the path, a residual policy over the path-following "
                        "prior (default); paper: the paper's method, plain SAC on whole segments "
                        "(docs/training.md, \"Protocols\")")
    _add_dynamics_option(p, "the robot's physics while training (and in the trained folder's runs)")
    p.add_argument("--tensorboard", metavar="DIR",
                   help="also write TensorBoard scalars, one run per piece (tensorboard --logdir DIR; "
                        "config key tensorboard)")
    p.add_argument("--workers", type=option("workers"), default=2, help="segments trained at once (default 2)")
    p.add_argument("--seed", type=option("seed"), default=0, help="random seed (default 0)")
    p.add_argument("--laps", type=option("laps"), default=1, help="suffix laps of the chained policy (default 1)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    _add_trainer_options(p)


def _add_trainer_options(p: argparse.ArgumentParser) -> None:
    from .training.pool import MAX_SLOTS, TRAINERS

    p.add_argument("--trainer", choices=list(TRAINERS), default="batched",
                   help="batched: each worker trains its group of pieces at once in one batched SAC (default); "
                        "sb3: one stable-baselines3 SAC per piece (the reference)")
    p.add_argument("--slots", type=option("slots"), metavar="K",
                   help=f"pieces one batched worker trains at once (default: its whole group, at most {MAX_SLOTS})")


def add_parsers(sub) -> None:
    from .training.pool import BACKENDS
    from .training.tasks import REWARDS

    tr = sub.add_parser("train", help="train one SAC policy per reach-avoid segment of a plan",
                        description="Train the segments of PLAN.json in parallel (exit status 1 when a job failed).")
    tr.add_argument("plan", metavar="PLAN.json")
    tr.add_argument("spec", metavar="SPEC", help="the spec the plan was made for")
    tr.add_argument("--robot", choices=["car", "drone"], required=True)
    tr.add_argument("--reward", choices=list(REWARDS), default="tube",
                    help="tube (ours, eq. 8), ned (per segment), g-rrt or tl (one policy for the whole task)")
    tr.add_argument("--out", default="out/train", help="training folder (default out/train)")
    tr.add_argument("--backend", choices=list(BACKENDS), default="process",
                    help="process: local worker processes; ray: Ray tasks (--address for a cluster)")
    tr.add_argument("--address", help="Ray cluster address (ray backend), e.g. auto or ray://host:10001")
    tr.add_argument("--resume", action="store_true", help="continue each job from its last checkpoint")
    tr.add_argument("--segments", metavar="I,J", help="train only these segment indices")
    tr.add_argument("--force", action="store_true",
                    help="train a plan that was not made for SPEC (its world fingerprint, task, APs, start or "
                         "waypoints differ)")
    _add_training_options(tr, None)
    tr.set_defaults(func=_cmd_train)

    rn = sub.add_parser("run", help="execute the chained policy once and monitor it")
    rn.add_argument("train_dir", metavar="TRAIN_DIR", help="folder written by mvltl train")
    rn.add_argument("--seed", type=option("seed"), default=0)
    rn.add_argument("--laps", type=option("laps"), help="suffix laps (default: as trained)")
    rn.add_argument("--out", metavar="DIR", help="output folder (default TRAIN_DIR/run)")
    rn.add_argument("--gif", metavar="FILE.gif", help="also render an animation (slower)")
    rn.add_argument("--prior", action="store_true",
                    help="run the chain of priors instead (the path-following prior alone on every piece)")
    _add_dynamics_option(rn, "run under these dynamics instead of the training's")
    rn.set_defaults(func=_cmd_run)

    ev = sub.add_parser("eval", help="run the chained policy N times: success rate, violation, collisions")
    ev.add_argument("train_dir", metavar="TRAIN_DIR")
    ev.add_argument("--episodes", type=option("episodes"), default=50)
    ev.add_argument("--seed", type=option("seed"), default=EVAL_EPISODE_SEED,
                    help=f"first episode seed (default {EVAL_EPISODE_SEED})")
    ev.add_argument("--laps", type=option("laps"), help="suffix laps (default: as trained)")
    ev.add_argument("--out", metavar="FILE", help="results JSON (default TRAIN_DIR/eval.json, with --pieces "
                                                  "TRAIN_DIR/eval_pieces.json)")
    ev.add_argument("--pieces", action="store_true",
                    help="run each policy alone on its own piece instead of the chain: outcomes, distance "
                         "driven, progress along its path")
    ev.add_argument("--prior", action="store_true",
                    help="the chain of priors instead: every piece driven by the env's path-following prior "
                         "alone, no learned policy (what learning adds; writes eval_prior.json)")
    _add_dynamics_option(ev, "run under these dynamics instead of the training's")
    ev.add_argument("--quiet", action="store_true")
    ev.set_defaults(func=_cmd_eval)

    ex = sub.add_parser("export", help="export the chain's actors (ONNX or TorchScript) and chain.json for a robot",
                        description="Write each piece's deterministic actor (obs -> action in [-1, 1]) as ONNX or "
                                    "TorchScript, and chain.json: the piece order, each piece's observation layout, "
                                    "residual rule, path and goal (docs/training.md, \"Export\").")
    ex.add_argument("train_dir", metavar="TRAIN_DIR", help="folder written by mvltl train (or finetune)")
    ex.add_argument("--format", choices=["onnx", "torchscript"], default="onnx", help="default onnx")
    ex.add_argument("--out", metavar="DIR", help="output folder (default TRAIN_DIR/export_<format>)")
    ex.add_argument("--laps", type=option("laps"), help="suffix laps in chain.json's order (default: as trained)")
    ex.set_defaults(func=_cmd_export)

    ft = sub.add_parser("finetune", help="train pieces further from the states the chained policy hands them",
                        description="Run the chained policy of TRAIN_DIR, record the robot's state at every switch "
                                    "to a piece, and train each piece that failed from such a state further, from its "
                                    "policy, with half of its starts drawn from the recorded states (config "
                                    "handover_share). Writes a complete training folder to --out; rerun it on that "
                                    "folder to reach pieces further along the chain (docs/training.md).")
    ft.add_argument("train_dir", metavar="TRAIN_DIR", help="folder written by mvltl train (or finetune)")
    ft.add_argument("--out", required=True, help="the new training folder")
    ft.add_argument("--episodes", type=option("episodes"), default=30, help="chain runs that record hand-overs (default 30)")
    ft.add_argument("--budget", type=option("steps"), default=20_000, metavar="STEPS",
                    help="further environment steps per fine-tuned piece (default 20000)")
    ft.add_argument("--workers", type=option("workers"), default=2)
    ft.add_argument("--backend", choices=list(BACKENDS), default="process")
    ft.add_argument("--address", help="Ray cluster address (ray backend)")
    ft.add_argument("--seed", type=option("seed"), default=10_000, help="first recording episode seed (default 10000)")
    ft.add_argument("--quiet", action="store_true")
    _add_trainer_options(ft)
    ft.set_defaults(func=_cmd_finetune)

    dm = sub.add_parser("demo", help="the whole pipeline on a built-in example: plan, train, run, evaluate",
                        description="Plan the built-in car example (paper's phi1 with one goal sealed; or --spec), "
                                    "train its segments in parallel, run and evaluate the chained policy.")
    dm.add_argument("--spec", metavar="SPEC", help=f"workspace + task (default {DEMO_SPEC_NAME})")
    dm.add_argument("--robot", choices=["car", "drone"], help="default: car for 2D specs, drone for 3D")
    dm.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    dm.add_argument("--episodes", type=option("episodes"), default=50, help="evaluation episodes (default 50)")
    dm.add_argument("--clearance", type=option("clearance"), default=None,
                    help=f"planning margin around the robot, m (default {DEMO_CLEARANCE:g})")
    dm.add_argument("--gif", action="store_true", help="also render the run as a GIF")
    dm.add_argument("--finetune-rounds", type=option("rounds"), default=2, metavar="N",
                    help="rounds of hand-over fine-tuning after training (mvltl finetune; default 2, 0: none)")
    dm.add_argument("--finetune-episodes", type=option("episodes"), default=20, metavar="N",
                    help="chain runs recorded per round (default 20)")
    dm.add_argument("--finetune-budget", type=option("steps"), default=20_000, metavar="STEPS",
                    help="further steps per fine-tuned piece (default 20000)")
    _add_training_options(dm, DEMO_BUDGET)
    dm.set_defaults(func=_cmd_demo)
