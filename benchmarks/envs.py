#!/usr/bin/env python3
"""Environment throughput (issue 4, "Must show"): env steps/s of the PyBullet car and drone envs
in a world of 30 obstacles, one core (``OMP_NUM_THREADS=1``, CPU affinity pinned to one core).

Worlds (fixed seed, generated here): the car in a 10 x 10 m 2D world with 30 obstacles (10 boxes,
10 discs = PyBullet cylinders, 10 triangles = convex mesh prisms); the drone in a 10 x 10 x 4 m 3D
world with 30 obstacles (10 boxes, 10 spheres, 10 cylinders). One straight segment across the
world; the default reward (``TubeReward``). Uniform random actions; ``reset`` on termination or
truncation, its time included (it is part of training). ``--repeats`` runs of ``--steps`` steps,
median reported, next to the anchor of ``../shared/reference/anchors.md`` (PyBullet DIRECT,
racecar + 50 static boxes, step + state read: ~6,300 steps/s). Targets: car >= 1,500, drone >= 500.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/envs.py [--steps 3000] [--repeats 5]
"""
from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import statistics  # noqa: E402
import time  # noqa: E402
from types import SimpleNamespace  # noqa: E402

import numpy as np  # noqa: E402

from mvltl import envs  # noqa: E402

ANCHOR = 6300.0
TARGETS = {"car": 1500.0, "drone": 500.0}


def world(dim: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    obs = []
    for k in range(30):
        c = rng.uniform(1.5, 8.5, 2)
        kind = k % 3
        if kind == 0:
            h = rng.uniform(0.15, 0.4, 2)
            lo, hi = list(c - h), list(c + h)
            if dim == 3:
                lo, hi = lo + [0.0], hi + [float(rng.uniform(1, 3.5))]
            obs.append({"type": "box", "min": lo, "max": hi})
        elif kind == 1:
            r = float(rng.uniform(0.15, 0.4))
            obs.append({"type": "sphere", "center": list(c) + ([float(rng.uniform(0.5, 3.5))] if dim == 3 else []),
                        "radius": r})
        elif dim == 2:
            ang = np.sort(rng.uniform(0, 2 * np.pi, 3))
            obs.append({"type": "polygon", "vertices": [list(c + 0.35 * np.array([np.cos(a), np.sin(a)])) for a in ang]})
        else:
            obs.append({"type": "cylinder", "center": list(c), "radius": float(rng.uniform(0.1, 0.3)),
                        "height": [0.0, float(rng.uniform(1, 4))]})
    bounds = [[0, 10], [0, 10]] + ([[0, 4]] if dim == 3 else [])
    start = [0.5, 0.5] + ([1.0] if dim == 3 else [])
    return {"dimension": dim, "bounds": bounds, "robot": {"radius": 0.2 if dim == 2 else 0.15},
            "start": start, "obstacles": obs, "regions": {}}


def segment(dim: int) -> SimpleNamespace:
    a = np.array([0.5, 0.5] + ([1.0] if dim == 3 else []))
    b = np.array([9.5, 9.5] + ([2.0] if dim == 3 else []))
    w = a + np.linspace(0, 1, 30)[:, None] * (b - a)
    ctg = np.linalg.norm(b - a) * (1 - np.linspace(0, 1, 30))
    return SimpleNamespace(index=0, part="prefix", waypoints=w, cost_to_go=ctg, length=float(ctg[0]))


def rate(robot: str, steps: int) -> float:
    dim = 2 if robot == "car" else 3
    env = envs.make(robot, world(dim), segment(dim))
    env.reset(seed=0)
    env.action_space.seed(0)
    acts = [env.action_space.sample() for _ in range(steps)]
    t = time.perf_counter()
    for a in acts:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    dt = time.perf_counter() - t
    env.close()
    return steps / dt


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    except (AttributeError, OSError):
        pass
    print("| env | obstacles | steps/s (median of %d x %d steps) | runs | anchor (racecar + 50 boxes) | target |"
          % (args.repeats, args.steps))
    print("|---|---|---|---|---|---|")
    lines, ok = [], True
    for robot in ("car", "drone"):
        runs = [rate(robot, args.steps) for _ in range(args.repeats)]
        med = statistics.median(runs)
        print(f"| {robot} | 30 | {med:,.0f} | {', '.join(f'{r:,.0f}' for r in runs)} | ~{ANCHOR:,.0f} | "
              f">= {TARGETS[robot]:,.0f} |")
        good = med >= TARGETS[robot]
        ok &= good
        lines.append(f"{'PASS' if good else 'FAIL'}  {robot} env steps/s >= {TARGETS[robot]:,.0f}: median {med:,.0f} "
                     f"({med / ANCHOR:.2f}x the PyBullet racecar anchor)")
    print()
    print("\n".join(lines))
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
