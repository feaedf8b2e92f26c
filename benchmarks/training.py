#!/usr/bin/env python3
"""SAC training cost on one core and on two: the batched trainer against today's SB3 path,
the FLOP floor, and steps to 90 % success.

All on real training envs: the pieces of the plan of ``examples/demo_car.yaml`` (seed 0,
clearance 0.1), car, tube reward, our defaults (``TrainConfig()``: 64x64 nets, batch 256, one
update per env step, lr 1e-3); the SB3 path on its first piece (``segment_00_0``).

1. **SB3 path** (``--trainer sb3``, one SB3 SAC per piece per process; with ``--sb3-defaults``
   also SB3's own SAC defaults, ``TrainConfig.sb3_defaults()``, for reference): pure env steps/s (uniform random actions,
   resets included), SAC gradient updates/s (``model.train(gradient_steps=N)`` after the replay
   buffer holds ``learning_starts`` steps), and end-to-end training steps/s (``model.learn``).
2. **Batched trainer** (``group.py``) with K = 1, 4, 8, 16 pieces in one process (the plan's
   first K pieces; K = 16 repeats the plan's 12): aggregate gradient updates/s (K x batched
   ``BatchedSAC.update`` calls/s on a filled buffer) and aggregate training steps/s (the
   lockstep loop itself: K env steps, one batched action forward, replay writes, one batched
   update per step; evaluations and checkpoints off), after every slot's warm-up; ``repeats``
   timings of the same warmed-up group.
3. **FLOP floor** of one piece's gradient update, at batch B: the actor forward on s' and the two
   target critics on (s', a') (forward only), the two critics forward+backward for the critic
   loss, and the actor forward+backward through the two critics for the actor loss. With a
   forward pass costing 2 * (weights) * B FLOPs and a backward about twice that:
   ``FLOPs/update ~ (4 * W_actor + 14 * W_q) * 2 * B`` (W_q: one Q network; the batched update
   skips the critics' weight gradients of the actor loss, 2 W_q of the 14, so it does a little
   less than this). The machine's single-thread matmul rate is measured in the same run on the
   layers' own shapes (B x in @ in x out, one piece at a time), and on a large square matmul for
   reference; ``floor = rate / FLOPs`` (updates/s). measured / floor says how much of an update
   is overhead (Python, autograd, optimiser, small kernels), not arithmetic.
4. **Two cores**: two worker processes at once, as ``mvltl train --workers 2`` runs them: the
   SB3 path (one piece each) against the batched trainer (a group of 6 pieces each, the demo
   plan's 12 split between the two, and of 8 each); aggregate training steps/s.
5. **Steps to 90 % success** with the tube reward against the NED reward (the baseline), on
   ``segment_00_0``, several seeds (``--skip success`` to leave it out).

Everything runs with one thread per process (``OMP_NUM_THREADS=1``, ``torch.set_num_threads(1)``);
medians of ``repeats`` runs. The machine load (``os.getloadavg``) is printed with the results:
on a shared machine compare the ratios measured in the same run, not numbers across runs.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/training.py --budget small --skip success
"""
from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import platform  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402

import torch  # noqa: E402

import mvltl  # noqa: E402
from mvltl.training import tasks  # noqa: E402
from mvltl.training.config import TrainConfig  # noqa: E402
from mvltl.training.worker import train_segment  # noqa: E402

SPEC = "examples/demo_car.yaml"
PIECE = "segment_00_0"


@dataclass(frozen=True)
class Budget:
    repeats: int          # runs per throughput number (median reported)
    env_steps: int        # random-action env steps per run
    updates: int          # gradient updates per run (our defaults; SB3's: a quarter, they are ~4x slower)
    learn_steps: int      # model.learn steps per run after learning_starts (SB3's: a third)
    seeds: int            # seeds per reward for steps-to-90 %
    cap: int              # step cap per training run
    eval_every: int
    eval_episodes: int
    batched_s: float      # seconds per batched measurement (updates, then training steps)
    two_core_s: float     # seconds of the two-process measurement, per trainer


BUDGETS = {
    "small": Budget(repeats=3, env_steps=3000, updates=400, learn_steps=3000, seeds=3, cap=15_000,
                    eval_every=2500, eval_episodes=10, batched_s=6.0, two_core_s=30.0),
    "paper": Budget(repeats=5, env_steps=10_000, updates=2000, learn_steps=10_000, seeds=5, cap=60_000,
                    eval_every=2500, eval_episodes=20, batched_s=15.0, two_core_s=60.0),
}
K_VALUES = (1, 4, 8, 16)
K_TWO_CORES = (6, 8)      # pieces per worker: the demo plan's 12 split in two; 16 pieces in two


def log(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def median(xs):
    return statistics.median(xs)


# The training piece ------------------------------------------------------------------------------
def make_plan():
    spec = mvltl.load_spec(SPEC)
    return spec, mvltl.plan(spec, seed=0, clearance=0.1)


def plan_jobs(spec, plan, k: int, cfg: TrainConfig, out_dir: str, first: int = 0) -> list:
    """``k`` jobs of the plan's pieces (from piece ``first``, cycling), each in its own folder,
    with evaluations, checkpoints, early stops and restarts off (throughput only)."""
    import dataclasses

    quiet = cfg.replace(steps=10**9, eval_every=10**9, checkpoint_every=10**9, restart_after=0, target_success=None)
    jobs = tasks.jobs_for_plan(plan, spec, "car", "tube", quiet, out_dir)
    return [dataclasses.replace(jobs[(first + i) % len(jobs)], out_dir=os.path.join(out_dir, f"slot{first + i}"),
                                seed=first + i) for i in range(k)]


def piece_job(spec, plan, reward: str, cfg: TrainConfig, out_dir: str, seed: int = 0):
    """The job of ``PIECE`` (the first piece of segment 0) for ``reward``."""
    jobs = tasks.jobs_for_plan(plan, spec, "car", reward, cfg, out_dir, seed=seed, segments=[0])
    job = jobs[0]
    if job.name != PIECE:
        raise RuntimeError(f"expected the first job to be {PIECE}, got {job.name}")
    return job


# 1. Throughput ---------------------------------------------------------------------------------
def env_steps_per_s(env, steps: int, seed: int) -> float:
    env.reset(seed=seed)
    env.action_space.seed(seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        _obs, _r, terminated, truncated, _info = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


def new_sac(env, cfg: TrainConfig, seed: int):
    from stable_baselines3 import SAC

    return SAC("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **cfg.sac_kwargs())


def throughput_run(job, cfg: TrainConfig, b: Budget, scale: float, seed: int) -> dict:
    """One run: env steps/s, then a fresh SAC: fill the buffer, time learn(), time train()."""
    env = tasks.make_training_env(job)
    out = dict(env=env_steps_per_s(env, b.env_steps, seed))
    model = new_sac(env, cfg, seed)
    model.learn(cfg.learning_starts, progress_bar=False)          # fills the buffer, no update yet
    n_learn = max(200, int(b.learn_steps * scale))
    t0 = time.perf_counter()
    model.learn(n_learn, reset_num_timesteps=False, progress_bar=False)
    out["learn"] = n_learn / (time.perf_counter() - t0)
    n_upd = max(50, int(b.updates * scale))
    t0 = time.perf_counter()
    model.train(gradient_steps=n_upd, batch_size=cfg.batch_size)
    out["updates"] = n_upd / (time.perf_counter() - t0)
    out["model"] = model
    env.close()
    return out


def measure_throughput(spec, plan, configs: dict, b: Budget, tmp: str) -> dict:
    results = {}
    for name, (cfg, scale) in configs.items():
        job = piece_job(spec, plan, "tube", cfg, os.path.join(tmp, "throughput", name))
        runs = []
        for r in range(b.repeats):
            runs.append(throughput_run(job, cfg, b, scale, seed=r))
            log(f"throughput {name} run {r + 1}/{b.repeats}: env {runs[-1]['env']:.0f}/s, "
                f"learn {runs[-1]['learn']:.0f}/s, updates {runs[-1]['updates']:.1f}/s")
        results[name] = dict(cfg=cfg, model=runs[-1]["model"],
                             **{k: [run[k] for run in runs] for k in ("env", "learn", "updates")})
    return results


# 1b. The batched trainer ------------------------------------------------------------------------
def timed(fn, min_s: float, at_least: int = 20) -> float:
    """Calls of ``fn`` per second over at least ``min_s`` seconds and ``at_least`` calls."""
    n, t0 = 0, time.perf_counter()
    while n < at_least or time.perf_counter() - t0 < min_s:
        fn()
        n += 1
    return n / (time.perf_counter() - t0)


def warm_group(jobs):
    """A ``group._Group`` of ``jobs`` with every slot past its warm-up (buffers filled)."""
    from mvltl.training.group import _Group

    g = _Group(jobs, resume=False, slots=len(jobs))
    g.fill()
    while min(s.steps for s in g.slots) <= max(s.cfg.learning_starts for s in g.slots):
        g.step()
    return g


def batched_runs(spec, plan, k: int, cfg: TrainConfig, b: Budget, tmp: str) -> dict:
    """Aggregate gradient updates/s and training steps/s of one group of ``k`` pieces, each
    timed ``b.repeats`` times after one warm-up."""
    g = warm_group(plan_jobs(spec, plan, k, cfg, os.path.join(tmp, f"batched{k}")))
    rngs = [s.rng for s in g.slots]
    out = dict(updates=[], learn=[])
    for _ in range(b.repeats):
        out["updates"].append(k * timed(lambda: g.model.update(g.buffer.sample(g.batch_size, rngs)), b.batched_s / 2))
        out["learn"].append(k * timed(g.step, b.batched_s / 2))
    for slot in g.slots:
        slot.close()
    return out


def measure_batched(spec, plan, cfg: TrainConfig, b: Budget, tmp: str) -> dict:
    out = {}
    for k in K_VALUES:
        out[k] = batched_runs(spec, plan, k, cfg, b, tmp)
        log(f"batched K={k}: updates {median(out[k]['updates']):.0f}/s, train steps {median(out[k]['learn']):.0f}/s "
            f"(load {load()})")
    return out


# 1c. Two cores ---------------------------------------------------------------------------------
def _two_core_worker(trainer: str, k: int, first: int, seconds: float, queue) -> None:
    torch.set_num_threads(1)
    spec, plan = make_plan()
    cfg = TrainConfig()
    with tempfile.TemporaryDirectory(prefix="bench_2c_") as tmp:
        if trainer == "sb3":
            job = plan_jobs(spec, plan, 1, cfg, tmp, first)[0]
            env = tasks.make_training_env(job)
            model = new_sac(env, cfg, seed=first)
            model.learn(cfg.learning_starts, progress_bar=False)
            queue.put("ready")
            n, t0 = 0, time.perf_counter()
            while time.perf_counter() - t0 < seconds:
                model.learn(200, reset_num_timesteps=False, progress_bar=False)
                n += 200
            rate = n / (time.perf_counter() - t0)
            env.close()
        else:
            g = warm_group(plan_jobs(spec, plan, k, cfg, tmp, first))
            queue.put("ready")
            rate = k * timed(g.step, seconds)
            for slot in g.slots:
                slot.close()
    queue.put(rate)


def measure_two_cores(b: Budget) -> dict:
    """Aggregate training steps/s of two worker processes running at once, per trainer (each
    process's rate is timed after its own warm-up; the two are started together)."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    out = {}
    for trainer, k in [("sb3", 1)] + [("batched", k) for k in K_TWO_CORES]:
        q = [ctx.Queue() for _ in range(2)]
        procs = [ctx.Process(target=_two_core_worker, args=(trainer, k, w * k, b.two_core_s, q[w]))
                 for w in range(2)]
        for p in procs:
            p.start()
        for w in range(2):
            q[w].get()
        rates = [q[w].get() for w in range(2)]
        for p in procs:
            p.join()
        out[(trainer, k)] = rates
        log(f"two cores, {trainer} K={k}: {' + '.join(f'{r:.0f}' for r in rates)} = {sum(rates):.0f} train steps/s "
            f"(load {load()})")
    return out


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


# 2. FLOPs and the matmul rate ------------------------------------------------------------------
def linear_shapes(module) -> list[tuple[int, int]]:
    return [(m.in_features, m.out_features) for m in module.modules() if isinstance(m, torch.nn.Linear)]


def update_flops(model, batch: int) -> dict:
    """FLOPs of one SAC gradient update (matmuls only; see the module docstring)."""
    actor = linear_shapes(model.actor)
    q_nets = model.critic.q_networks
    q_one = linear_shapes(q_nets[0])
    w_actor = sum(i * o for i, o in actor)
    w_q = sum(i * o for i, o in q_one)
    fwd_passes_actor, fwd_passes_q = 4, 7 * len(q_nets)     # 4 W_a + 14 W_q for two critics
    flops = 2 * batch * (fwd_passes_actor * w_actor + fwd_passes_q * w_q)
    return dict(flops=flops, w_actor=w_actor, w_q=w_q, shapes=actor + q_one)


def matmul_gflops(shapes: list[tuple[int, int]], batch: int, min_time: float = 0.3) -> float:
    """Single-thread GFLOP/s of ``(batch x in) @ (in x out)`` over the layers' shapes together."""
    mats = [(torch.randn(batch, i), torch.randn(i, o)) for i, o in shapes]
    flops_once = sum(2 * batch * i * o for i, o in shapes)
    for a, w in mats:                                        # warm-up
        a @ w
    reps, elapsed = 0, 0.0
    t0 = time.perf_counter()
    while elapsed < min_time:
        for a, w in mats:
            a @ w
        reps += 1
        elapsed = time.perf_counter() - t0
    return flops_once * reps / elapsed / 1e9


def measure_flop_floor(throughput: dict, repeats: int) -> dict:
    out = {}
    for name, r in throughput.items():
        cfg = r["cfg"]
        f = update_flops(r["model"], cfg.batch_size)
        rates = [matmul_gflops(f["shapes"], cfg.batch_size) for _ in range(repeats)]
        out[name] = dict(f, gflops=rates)
    out["_square"] = [matmul_gflops([(1024, 1024)], 1024) for _ in range(repeats)]
    log("matmul rates: " + ", ".join(f"{k} {median(v['gflops']):.1f}" for k, v in out.items() if k[0] != "_")
        + f", 1024^3 {median(out['_square']):.1f} GFLOP/s")
    return out


# 3. Steps to 90 % success --------------------------------------------------------------------------
def measure_steps_to_90(spec, plan, b: Budget, tmp: str) -> dict:
    cfg = TrainConfig(steps=b.cap, eval_every=b.eval_every, eval_episodes=b.eval_episodes,
                      target_success=0.9, checkpoint_every=b.cap)
    results = {}
    for reward in ("tube", "ned"):
        runs = []
        for seed in range(b.seeds):
            job = piece_job(spec, plan, reward, cfg, os.path.join(tmp, f"{reward}_s{seed}"), seed=seed)
            res = train_segment(job)
            if res["status"] != "ok":
                raise RuntimeError(f"{reward} seed {seed} failed: {res.get('error')}")
            runs.append(res)
            log(f"{reward} seed {seed}: steps_to_90 {res['steps_to_90']}, wall_to_90 {res['wall_to_90']}, "
                f"best {res['best_success']:.2f}, {res['wall_s']:.0f} s")
        results[reward] = runs
    return results


def median_or_none(values: list):
    """Median over seeds counting "not reached" (None) as +inf; None when that median is inf."""
    m = median([float("inf") if v is None else v for v in values])
    return None if m == float("inf") else m


# Tables ------------------------------------------------------------------------------------
def fmt(x: float, digits: int = 0) -> str:
    return f"{x:,.{digits}f}"


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def describe(cfg: TrainConfig) -> str:
    return (f"{'x'.join(map(str, cfg.net))}, batch {cfg.batch_size}, utd {cfg.utd:g}, lr {cfg.learning_rate:g}")


def throughput_table(res: dict, base: str) -> str:
    rows = []
    for name, r in res.items():
        env, learn, upd = median(r["env"]), median(r["learn"]), median(r["updates"])
        ms_env, ms_upd = 1e3 / env, 1e3 * r["cfg"].utd / upd
        ms_other = 1e3 / learn - ms_env - ms_upd
        b = res[base]
        rows.append([f"{name} ({describe(r['cfg'])})", fmt(env), fmt(upd, 1),
                     f"{upd / median(b['updates']):.2f}x", fmt(learn), f"{learn / median(b['learn']):.2f}x",
                     f"{ms_env:.2f} + {ms_upd:.2f} + {ms_other:.2f}", " ".join(fmt(x) for x in r["learn"])])
    return table(["config", "env steps/s", "updates/s", "vs base", "train steps/s", "vs base",
                  "ms/train step: env + utd x update + rest", "train runs"], rows)


def flop_table(floor: dict, thr: dict) -> str:
    rows = []
    for name, f in floor.items():
        if name.startswith("_"):
            continue
        rate = median(f["gflops"]) * 1e9
        ceiling = rate / f["flops"]
        upd = median(thr[name]["updates"])
        rows.append([name, fmt(f["w_actor"]), fmt(f["w_q"]), f"{f['flops'] / 1e6:,.1f}",
                     fmt(rate / 1e9, 1), fmt(ceiling), fmt(upd, 1), f"{upd / ceiling:.1%}",
                     f"{1e3 / upd:.2f} / {1e3 / ceiling:.2f}"])
    return table(["config", "actor weights", "Q-net weights", "MFLOP/update", "matmul GFLOP/s (layer shapes)",
                  "updates/s floor", "measured updates/s", "measured / floor", "ms/update: measured / floor"],
                 rows)


def batched_table(res: dict, thr: dict, floor: dict) -> str:
    """Aggregate rates per K, against the SB3 path (ours, one piece) and the floor."""
    sb3_upd, sb3_learn = median(thr["ours"]["updates"]), median(thr["ours"]["learn"])
    f = floor["ours"]
    ceiling = median(f["gflops"]) * 1e9 / f["flops"]
    rows = [["SB3 path (1 piece)", fmt(sb3_upd), "1.00x", f"{sb3_upd / ceiling:.1%}", fmt(sb3_learn), "1.00x"]]
    for k, r in res.items():
        upd, learn = median(r["updates"]), median(r["learn"])
        rows.append([f"batched K = {k}", fmt(upd), f"{upd / sb3_upd:.2f}x", f"{upd / ceiling:.1%}", fmt(learn),
                     f"{learn / sb3_learn:.2f}x"])
    return table(["trainer (one core)", "updates/s (all pieces)", "vs SB3", f"of the floor ({fmt(ceiling)}/s)",
                  "train steps/s (all pieces)", "vs SB3"], rows)


def two_core_table(res: dict) -> str:
    base = sum(res[("sb3", 1)])
    rows = [[("SB3 path, 1 piece per worker" if trainer == "sb3" else f"batched, {k} pieces per worker"),
             " + ".join(fmt(r) for r in rates), fmt(sum(rates)), f"{sum(rates) / base:.2f}x"]
            for (trainer, k), rates in res.items()]
    return table(["two workers", "train steps/s per worker", "aggregate", "vs SB3"], rows)


def success_table(res: dict, cap: int, base: str = "ned") -> str:
    def cell(v, unit=""):
        if v is None:
            return f"not reached within {cap:,}" if not unit else "—"
        return f"{v:,.0f}{unit}"

    med = {k: (median_or_none([r["steps_to_90"] for r in runs]),
               median_or_none([r["wall_to_90"] for r in runs])) for k, runs in res.items()}
    rows = []
    for reward, runs in res.items():
        steps, wall = med[reward]
        bs, bw = med[base]
        ratio = f"{steps / bs:.2f}x" if steps is not None and bs is not None else "n/a"
        reached = sum(r["steps_to_90"] is not None for r in runs)
        per_seed = " ".join("—" if r["steps_to_90"] is None else f"{r['steps_to_90']:,}" for r in runs)
        best = " ".join(f"{r['best_success']:.2f}" for r in runs)
        rows.append([reward, f"{reached}/{len(runs)}", cell(steps), cell(wall, " s"), ratio, per_seed, best])
    return table(["reward", "reached 90 %", "median steps to 90 %", "median wall to 90 %", "steps vs ned",
                  "per seed", "best success per seed"], rows)


def machine_line() -> str:
    from mvltl.machine import cpu_model

    model = cpu_model()
    used = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else "?"
    return (f"machine: {model}; {os.cpu_count()} cores ({used} usable by this process), torch "
            f"{torch.__version__} ({torch.get_num_threads()} thread), python {platform.python_version()}")


# Main ---------------------------------------------------------------------------------------
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="See the module docstring / docs/benchmarks.md for what each number means.")
    ap.add_argument("--budget", choices=sorted(BUDGETS), default="small",
                    help="small: ~10 min on one core; paper: more repeats, 5 seeds, 60k-step cap")
    ap.add_argument("--skip", choices=["throughput", "batched", "two-cores", "success"], action="append", default=[],
                    help="skip a measurement (the FLOP floor and the batched table need the throughput one)")
    ap.add_argument("--sb3-defaults", action="store_true",
                    help="also measure the SB3 path with SB3's own SAC defaults (256x256; slow)")
    args = ap.parse_args(argv)
    b = BUDGETS[args.budget]
    torch.set_num_threads(1)
    t_start = time.monotonic()
    spec, plan = make_plan()
    configs = {"ours": (TrainConfig(), 1.0)}
    if args.sb3_defaults:
        configs["sb3"] = (TrainConfig.sb3_defaults(), 0.25)
    base = "sb3" if args.sb3_defaults else "ours"
    out = []
    with tempfile.TemporaryDirectory(prefix="bench_train_") as tmp:
        if "throughput" not in args.skip:
            thr = measure_throughput(spec, plan, configs, b, tmp)
            floor = measure_flop_floor(thr, b.repeats)
            out.append(f"SB3 path: throughput on {PIECE} (car, tube reward), median of {b.repeats}; base = {base} "
                       f"(load {load()})\n\n" + throughput_table(thr, base))
            out.append(f"FLOP floor of one gradient update (FLOPs = (4 W_actor + 14 W_q) * 2 * batch); "
                       f"1024^3 matmul: {median(floor['_square']):.1f} GFLOP/s (load {load()})\n\n"
                       + flop_table(floor, thr))
            if "batched" not in args.skip:
                bat = measure_batched(spec, plan, configs["ours"][0], b, tmp)
                out.append(f"Batched trainer on one core: K pieces of the demo plan in one process, median of "
                           f"{b.repeats}; base = the SB3 path (ours) above (load {load()})\n\n"
                           + batched_table(bat, thr, floor))
        if "two-cores" not in args.skip:
            two = measure_two_cores(b)
            out.append(f"Two workers at once, {b.two_core_s:.0f} s each (load {load()})\n\n" + two_core_table(two))
        if "success" not in args.skip:
            succ = measure_steps_to_90(spec, plan, b, tmp)
            out.append(f"Steps to 90 % success on {PIECE} (car, our defaults, {b.seeds} seeds, cap {b.cap:,}, "
                       f"eval every {b.eval_every:,} x {b.eval_episodes} episodes); base = ned\n\n"
                       + success_table(succ, b.cap))
    print("\n\n".join(out))
    print()
    print(machine_line())
    print(f"load average at the end: {load()}")
    print(f"budget {args.budget}: {time.monotonic() - t_start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
