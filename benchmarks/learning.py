#!/usr/bin/env python3
"""What the learning does, measured: whole segments, the value of learning over the prior, the demos.

Three sections (``--section``; ``all`` runs them in this order). Every run is cached under
``--out`` (a run whose ``train.json`` / record exists is not trained again), so an interrupted
benchmark resumes where it stopped; ``--fresh`` retrains.

1. ``segments`` -- **whole segments** (``split_length: 0``, the paper's decomposition as planned):
   car φ1,fin on ``examples/car_phi1.yaml`` and quadrotor φ2,fin on ``examples/drone_phi2.yaml``,
   ``--seeds`` seeds, ``--budget`` steps per segment (default 60 000), D-RRT* (tube) and D-NED
   (ned) at the same budget (``RUNS``), under nominal
   and perturbed dynamics (``envs.dynamics``, the robot's ``perturbed`` preset), with the product
   learner (``TrainConfig.for_protocol("product")``: starts along the path, the residual policy
   over the path-following prior, held-out choice of the kept policy) and, under nominal
   dynamics, the paper's plain SAC (``for_protocol("paper")``). Per learner and dynamics: the
   policies whose own periodic evaluation reached 90 % (and the median steps to it), the kept
   policy's and the prior's success on the same held-out starts, collapses (a final evaluation
   more than 5 points below the policy's best), and each policy's progress along its path at
   the end (``mvltl eval --pieces``, 5 episodes, median metres covered of the segment's length).
2. ``value`` -- **what learning adds over the prior**, under perturbed dynamics: the product
   defaults (whole segments) on ``car_phi1.yaml`` and ``drone_phi2.yaml`` (their own tasks,
   φ1,inf and φ2,inf), ``--value-budget`` steps per piece (default 30 000); then the learned chain
   and the chain of priors (``ChainedPolicy.load(..., prior=True)``) on the same 50 episodes.
3. ``demos`` -- **the product defaults as a user runs them**: ``mvltl demo --spec S`` (nominal
   dynamics) on ``demo_car.yaml`` (``make demo``'s), ``car_phi1.yaml``, ``drone_phi2.yaml`` and ``--worlds`` random cluttered worlds per
   robot (``mvltl.worlds.cluttered_world``, seeds from ``--world-seed``, default the date
   20261223, not chosen: the next ones are +1, +2, ...), each in its own process, timed; the
   demo's summary line, its chain-of-priors line and every piece's held-out record.

Plans: planner seed 0, clearance 0.1 m (as ``mvltl demo``). One thread per process; ``--workers``
(default 2) training processes.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/learning.py --section all
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/learning.py --section segments --seeds 1 --budget 20000
"""
from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import re  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
CLEARANCE = 0.1
SCENARIOS = {   # name: (robot, spec, task); whole segments use the finite-horizon tasks
    "car_phi1_fin": ("car", "car_phi1.yaml", "G !o & F (g1 & F (g2 & F (g3 & F ginit)))"),
    "drone_phi2_fin": ("drone", "drone_phi2.yaml", "G !o & F g1 & F g2 & F g3"),
}
VALUE = {"car_phi1": ("car", "car_phi1.yaml"), "drone_phi2": ("drone", "drone_phi2.yaml")}


def _plan(spec_path: Path, task: str | None, folder: Path):
    import mvltl
    from mvltl.planning import Plan

    folder.mkdir(parents=True, exist_ok=True)
    cached = folder / "plan.json"
    spec = mvltl.load_spec(spec_path)
    if cached.exists():
        return spec, Plan.load(cached)
    plan = mvltl.plan(spec, task=task, seed=0, clearance=CLEARANCE)
    plan.save(cached)
    return spec, plan


def _train(plan, spec, robot: str, cfg, out: Path, seed: int, workers: int, fresh: bool, reward: str = "tube") -> dict:
    from mvltl.training import train_plan
    from mvltl.training.manifest import read_manifest

    if (out / "train.json").exists() and not fresh:
        return read_manifest(out)
    if fresh and out.exists():
        shutil.rmtree(out)
    t0 = time.monotonic()
    resume = out.exists() and not fresh    # an interrupted run goes on from its checkpoints
    manifest = train_plan(plan, spec, robot, reward, cfg, out, workers=workers, seed=seed, progress=False,
                          resume=resume)
    print(f"  trained {out.relative_to(out.parents[2])} in {time.monotonic() - t0:.0f} s", flush=True)
    return manifest


def _pieces(out: Path, episodes: int = 5) -> list[dict]:
    from mvltl.chain import ChainedPolicy
    from mvltl.piece_eval import evaluate_pieces

    cached = out / "eval_pieces_bench.json"
    if cached.exists():
        return json.loads(cached.read_text())
    rows = evaluate_pieces(ChainedPolicy.load(out), episodes, seed=0)
    cached.write_text(json.dumps(rows, indent=1) + "\n")
    return rows


# ----------------------------------------------------------------------------- 1. whole segments

#: (learner, dynamics, reward) of the whole-segment runs: D-RRT* (tube) and D-NED (ned) at the same
#: budget, with the product learner under both dynamics and with the paper's plain SAC
RUNS = [("product", "nominal", "tube"), ("product", "perturbed", "tube"), ("paper", "nominal", "tube"),
        ("product", "nominal", "ned")]


def segments(args) -> dict:
    from mvltl.training.config import TrainConfig

    runs = []
    for name, (robot, spec_file, task) in SCENARIOS.items():
        if args.scenario and name not in args.scenario:
            continue
        for learner, dynamics, reward in RUNS:
            for seed in range(args.seeds):
                folder = Path(args.out) / "segments" / name / f"{reward}_{learner}_{dynamics}" / f"seed{seed}"
                spec, plan = _plan(EXAMPLES / spec_file, task, folder.parent.parent)
                cfg = TrainConfig.for_protocol(learner, steps=args.budget, split_length=0.0, dynamics=dynamics)
                t0 = time.monotonic()
                manifest = _train(plan, spec, robot, cfg, folder, seed, args.workers, args.fresh, reward)
                pieces = {p["name"]: p for p in _pieces(folder)}
                for r in manifest["results"]:
                    if r.get("status") != "ok":
                        runs.append(dict(scenario=name, reward=reward, learner=learner, dynamics=dynamics, seed=seed,
                                         name=r["name"], status=r.get("status"), error=r.get("error")))
                        continue
                    p = pieces[r["name"]]
                    runs.append(dict(scenario=name, reward=reward, learner=learner, dynamics=dynamics, seed=seed,
                                     name=r["name"],
                                     status="ok", steps=r["total_steps"], steps_to_90=r["steps_to_90"],
                                     best=r["best_success"], final=r["final_success"], wall_s=r["wall_s"],
                                     heldout=r.get("heldout"), length=p["path_length"],
                                     progress=p["median_progress"], reached=p["reached"], episodes=p["episodes"]))
                print(f"  {name} {reward} {learner} {dynamics} seed {seed}: {time.monotonic() - t0:.0f} s", flush=True)
    return dict(section="segments", budget=args.budget, seeds=args.seeds, runs=_with_other_scenarios(args, runs))


def _with_other_scenarios(args, runs: list[dict]) -> list[dict]:
    """``--scenario`` runs some scenarios: keep the earlier record's rows of the others (each row
    names its seed, so scenarios run with different ``--seeds`` share one table)."""
    record = Path(args.out) / "segments.json"
    if not args.scenario or not record.exists():
        return runs
    earlier = [r for r in json.loads(record.read_text()).get("runs", []) if r["scenario"] not in args.scenario]
    return earlier + runs


def _table_head(caption: str, columns: list[str]) -> list[str]:
    """A caption, a blank line, and a markdown table's header rows."""
    return [caption, "", "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]


def _segments_table(record: dict) -> str:
    lines = _table_head(f"Whole segments (split_length 0), {record['budget']} steps per segment "
                        f"and attempt (an attempt all of whose evaluations fail by 15 k steps restarts, up to 3), "
                        f"seeds 0.. per row; held-out: the kept policy and the prior alone from the same starts",
                        ["scenario", "reward", "learner", "dynamics", "at 90 % in own evaluations",
                         "median steps to 90 %", "held-out: kept policy", "held-out: prior alone",
                         "collapses (final < best − 5 pts)", "progress along the path (median of medians)"])
    keys = []
    for r in record["runs"]:
        k = (r["scenario"], r["reward"], r["learner"], r["dynamics"])
        if k not in keys:
            keys.append(k)
    for k in keys:
        rows = [r for r in record["runs"] if (r["scenario"], r["reward"], r["learner"], r["dynamics"]) == k
                and r["status"] == "ok"]
        failed = sum(1 for r in record["runs"] if (r["scenario"], r["reward"], r["learner"], r["dynamics"]) == k
                     and r["status"] != "ok")
        n = len(rows) + failed
        at90 = [r for r in rows if r["steps_to_90"] is not None]
        med = statistics.median(r["steps_to_90"] for r in at90) if at90 else None
        held = [r["heldout"] for r in rows if r.get("heldout")]
        kept = f"{statistics.mean(h['success'] for h in held):.2f}" if held else "-"
        prior = f"{statistics.mean(h['prior_success'] for h in held):.2f}" if held else "-"
        collapses = sum(1 for r in rows if r["final"] < r["best"] - 0.05)
        prog = statistics.median(r["progress"] / max(r["length"], 1e-9) for r in rows) if rows else 0.0
        lines.append(f"| {k[0]} | {k[1]} | {k[2]} | {k[3]} | {len(at90)} of {n}" + (f" ({failed} failed)" if failed else "")
                     + f" | {f'{med:g}' if med is not None else '-'} | {kept} | {prior} | {collapses} | {100 * prog:.0f} % |")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- 2. value of learning

def value(args) -> dict:
    from mvltl.chain import ChainedPolicy, evaluate_chain
    from mvltl.training.config import TrainConfig

    out = []
    for name, (robot, spec_file) in VALUE.items():
        folder = Path(args.out) / "value" / name
        spec, plan = _plan(EXAMPLES / spec_file, None, folder.parent / f"{name}_plan")
        cfg = TrainConfig.for_protocol("product", steps=args.value_budget, dynamics="perturbed")
        t0 = time.monotonic()
        manifest = _train(plan, spec, robot, cfg, folder, 0, args.workers, args.fresh)
        train_wall = manifest["wall_s"]
        evals = {}
        for prior in (False, True):
            cached = folder / ("eval_prior.json" if prior else "eval.json")
            if cached.exists() and not args.fresh:
                evals[prior] = json.loads(cached.read_text())
                continue
            ev = evaluate_chain(ChainedPolicy.load(folder, prior=prior), args.episodes, seed=1000, progress=False)
            cached.write_text(json.dumps(ev, indent=1) + "\n")
            evals[prior] = ev
        held = [r["heldout"] for r in manifest["results"] if r.get("heldout")]
        out.append(dict(world=name, robot=robot, pieces=len(manifest["results"]), train_wall_s=train_wall,
                        steps=sum(r.get("total_steps", 0) for r in manifest["results"]),
                        learned=_chain_row(evals[False]), prior=_chain_row(evals[True]),
                        pieces_at_prior_or_better=sum(h["success"] >= h["prior_success"] for h in held),
                        pieces_prior_fails=sum(h["prior_success"] < 0.9 for h in held)))
        print(f"  value {name}: {time.monotonic() - t0:.0f} s", flush=True)
    return dict(section="value", budget=args.value_budget, episodes=args.episodes, worlds=out)


def _chain_row(ev: dict) -> dict:
    return dict(successes=ev["successes"], episodes=ev["episodes"], collisions=ev["collisions"],
                timeouts=ev["timeouts"], mean_violation=ev["mean_violation"], plan_minimum=ev["plan_minimum"])


def _value_table(record: dict) -> str:
    lines = _table_head(f"Perturbed dynamics (the robot's preset), product defaults, {record['budget']} steps per "
                        f"piece at most; {record['episodes']} chain episodes each",
                        ["world", "pieces", "steps trained", "training wall", "learned chain", "chain of priors",
                         "pieces the prior alone fails (< 90 % held-out)", "pieces at or above the prior (held-out)"])
    for w in record["worlds"]:
        fmt = lambda c: (f"{c['successes']}/{c['episodes']} ({c['collisions']} collisions)")  # noqa: E731
        lines.append(f"| {w['world']} ({w['robot']}) | {w['pieces']} | {w['steps']:,} | {w['train_wall_s']:.0f} s "
                     f"| {fmt(w['learned'])} | {fmt(w['prior'])} | {w['pieces_prior_fails']} "
                     f"| {w['pieces_at_prior_or_better']} of {w['pieces']} |")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- 3. demos

SUMMARY = re.compile(r"summary: success (\d+)/(\d+) episodes; mean violation (\S+) \(plan minimum (\d+)\); "
                     r"collisions (\d+); wall ([\d.]+) s")
PRIOR = re.compile(r"^prior\s+(\d+)/(\d+) successes, (\d+) collisions", re.M)


def _demo_specs(args) -> list[tuple[str, str, Path]]:
    from mvltl.worlds import cluttered_world

    specs = [("demo_car", "car", EXAMPLES / "demo_car.yaml"), ("car_phi1", "car", EXAMPLES / "car_phi1.yaml"),
             ("drone_phi2", "drone", EXAMPLES / "drone_phi2.yaml")]
    folder = Path(args.out) / "demos" / "worlds"
    folder.mkdir(parents=True, exist_ok=True)
    for robot, dim in (("car", 2), ("drone", 3)):
        for k in range(args.worlds):
            seed = args.world_seed + k
            path = folder / f"{robot}_{seed}.json"
            path.write_text(json.dumps(cluttered_world(seed, dim), indent=1) + "\n")
            specs.append((f"{robot}_world_{seed}", robot, path))
    return specs


def demos(args) -> dict:
    from mvltl.training.manifest import read_manifest

    rows = []
    for name, robot, spec in _demo_specs(args):
        folder = Path(args.out) / "demos" / name
        record_file = folder / "bench_record.json"
        if record_file.exists() and not args.fresh:
            rows.append(json.loads(record_file.read_text()))
            continue
        if folder.exists():
            shutil.rmtree(folder)
        cmd = [sys.executable, "-m", "mvltl", "demo", "--spec", str(spec), "--robot", robot, "--out", str(folder),
               "--quiet"]
        t0 = time.monotonic()
        proc = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
        wall = time.monotonic() - t0
        m, mp = SUMMARY.search(proc.stdout), PRIOR.search(proc.stdout)
        row = dict(name=name, robot=robot, spec=str(spec), exit=proc.returncode, wall_s=round(wall, 1))
        if m:
            row.update(successes=int(m[1]), episodes=int(m[2]), mean_violation=m[3], plan_minimum=int(m[4]),
                       collisions=int(m[5]))
        if mp:
            row.update(prior_successes=int(mp[1]), prior_collisions=int(mp[3]))
        if (folder / "train.json").exists():
            results = read_manifest(folder)["results"]
            held = [r["heldout"] for r in results if r.get("heldout")]
            row.update(pieces=len(results), train_wall_s=read_manifest(folder)["wall_s"],
                       pieces_below_prior=sum(h["success"] < h["prior_success"] for h in held),
                       pieces_sac_policy=sum(1 for r in results if r.get("steps", 0) > 0))
        if proc.returncode != 0 or not m:
            row["stderr"] = proc.stderr[-2000:]
        record_file.parent.mkdir(parents=True, exist_ok=True)
        record_file.write_text(json.dumps(row, indent=1) + "\n")
        rows.append(row)
        print(f"  demo {name}: {row.get('successes')}/{row.get('episodes')} in {wall:.0f} s", flush=True)
    return dict(section="demos", rows=rows)


def _demos_table(record: dict) -> str:
    lines = _table_head("`mvltl demo --spec S` (nominal dynamics, product defaults), each in its own process",
                        ["world", "robot", "wall (demo, with planning and evaluation)", "pieces", "success (50 episodes)",
                         "collisions", "chain of priors", "pieces below the prior (held-out)"])
    for r in record["rows"]:
        ok = f"{r['successes']}/{r['episodes']}" if "successes" in r else f"exit {r['exit']}"
        prior = f"{r['prior_successes']}/{r['episodes']}" if "prior_successes" in r else "-"
        lines.append(f"| {r['name']} | {r['robot']} | {r['wall_s']:.0f} s | {r.get('pieces', '-')} | {ok} "
                     f"| {r.get('collisions', '-')} | {prior} | {r.get('pieces_below_prior', '-')} |")
    return "\n".join(lines)


SECTIONS = {"segments": (segments, _segments_table), "value": (value, _value_table), "demos": (demos, _demos_table)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--section", choices=[*SECTIONS, "all"], default="all")
    ap.add_argument("--out", default=str(ROOT / "out" / "bench_learning"), help="cache and records (default out/bench_learning)")
    ap.add_argument("--budget", type=int, default=60_000, help="steps per whole segment (default 60000)")
    ap.add_argument("--value-budget", type=int, default=30_000, help="steps per piece in 'value' (default 30000)")
    ap.add_argument("--seeds", type=int, default=3, help="seeds of the whole-segment runs (default 3)")
    ap.add_argument("--scenario", action="append", choices=list(SCENARIOS),
                    help="run this whole-segment scenario only (repeatable; default all); the record keeps the others' rows")
    ap.add_argument("--episodes", type=int, default=50, help="chain episodes in 'value' (default 50)")
    ap.add_argument("--worlds", type=int, default=5, help="random cluttered worlds per robot in 'demos' (default 5)")
    ap.add_argument("--world-seed", type=int, default=20261223, help="first world seed (default 20261223, the date)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--fresh", action="store_true", help="retrain instead of reading the cache")
    args = ap.parse_args(argv)
    for name in ("budget", "value_budget", "seeds", "episodes", "workers"):
        if getattr(args, name) < 1:
            ap.error(f"--{name.replace('_', '-')} must be >= 1")
    if args.worlds < 0:
        ap.error("--worlds must be >= 0")
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}; "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}", flush=True)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    for name, (run, table) in SECTIONS.items():
        if args.section not in (name, "all"):
            continue
        t0 = time.monotonic()
        print(f"[{name}]", flush=True)
        record = run(args)
        record["wall_s"] = round(time.monotonic() - t0, 1)
        (Path(args.out) / f"{name}.json").write_text(json.dumps(record, indent=1) + "\n")
        print()
        print(table(record))
        print(f"\n({name}: {record['wall_s']:.0f} s; record {Path(args.out) / (name + '.json')})\n", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
