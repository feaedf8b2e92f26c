#!/usr/bin/env python3
"""Planning at map scale: many obstacles and occupancy grid maps (``mvplan plan``, one process per
run, so that the memory is the run's own).

Worlds, generated from ``--seed`` (default 0) and cached under ``--out``:

* **random boxes**: N boxes with sides of 0.2-0.6 m at a constant density of one box per 2 m^2
  (2D; per 8 m^3 in 3D), in a square (a cube) of at least 6 m; the start and the goal ball near
  opposite corners, kept clear; task ``G !o & F g``; N from ``--counts`` (default 30, 300,
  3000, 30000);
* **grid maps** (2D, ``map:`` a map_server YAML + PGM at 5 cm): ``--grids`` cells per side
  (default 200, 1000, 4000), a border wall and rooms of random size drawn as walls with a
  1 m door each.

Each run: ``mvplan plan SPEC --time-limit T`` (``--time-limit``, default 4 s), ``iterations``
10^9 (the time limit ends it). Reported per world: obstacles (boxes after merging, for maps),
the time at which the plan was first certified (``max(bound_time_s, first_feasible_s)`` when the
plan is feasible and the bound is 0), the certificate's time, the planner's time and the
process's (reading the spec included), peak memory, and whether the plan met its bound.

    .venv/bin/python benchmarks/scale.py                      # all (a few minutes)
    .venv/bin/python benchmarks/scale.py --counts 30,3000 --grids 200 --time-limit 2
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import random
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def mvplan_path() -> Path:
    for candidate in (ROOT / "build" / "mvplan", ROOT / ".venv" / "bin" / "mvplan"):
        if candidate.exists():
            return candidate
    sys.exit("mvplan not found: run make build")


def box_world(count: int, dim: int, seed: int) -> dict:
    rng = random.Random(seed * 1_000_003 + count * 10 + dim)
    side = (count * (2.0 if dim == 2 else 8.0)) ** (1.0 / dim)
    side = max(side, 6.0)
    start, goal = [1.0] * dim, [side - 1.0] * dim
    boxes = []
    while len(boxes) < count:
        lo = [rng.uniform(0, side - 0.6) for _ in range(dim)]
        size = [rng.uniform(0.2, 0.6) for _ in range(dim)]
        hi = [a + b for a, b in zip(lo, size)]
        # keep the start and the goal region clear
        if any(all(l - 1.0 <= p <= h + 1.0 for l, h, p in zip(lo, hi, q)) for q in (start, goal)):
            continue
        boxes.append({"type": "box", "min": [round(v, 4) for v in lo], "max": [round(v, 4) for v in hi]})
    return dict(dimension=dim, bounds=[[0, side]] * dim, robot={"radius": 0.2}, start=start, obstacles=boxes,
                regions={"g": {"type": "sphere", "center": goal, "radius": 0.5}}, task="G !o & F g",
                planner={"step": 1.0, "iterations": 10**9, "seed": 0})


def grid_world(cells: int, seed: int, folder: Path) -> dict:
    """A map_server map of cells x cells at 5 cm: a border wall and walled rooms with doors."""
    rng = random.Random(seed * 7919 + cells)
    res = 0.05
    img = bytearray([254]) * (cells * cells)

    def wall(c0, r0, c1, r1):   # inclusive cell rectangle, image rows from the top
        for r in range(max(r0, 0), min(r1, cells - 1) + 1):
            row = r * cells
            img[row + max(c0, 0):row + min(c1, cells - 1) + 1] = bytes([0]) * (min(c1, cells - 1) - max(c0, 0) + 1)

    t = 2                                           # 10 cm walls
    wall(0, 0, cells - 1, t - 1), wall(0, cells - t, cells - 1, cells - 1)
    wall(0, 0, t - 1, cells - 1), wall(cells - t, 0, cells - 1, cells - 1)
    door = 20                                       # 1 m
    for _ in range(max(1, cells * cells // 40_000)):
        w, h = rng.randint(60, 200), rng.randint(60, 200)
        c0, r0 = rng.randint(t, max(t, cells - w - t)), rng.randint(t, max(t, cells - h - t))
        c1, r1 = min(c0 + w, cells - t - 1), min(r0 + h, cells - t - 1)
        if c1 - c0 < 2 * door or r1 - r0 < 2 * door:
            continue
        # the start's and the goal's corners stay open
        if (c0 < 60 and r1 > cells - 60) or (c1 > cells - 60 and r0 < 60):
            continue
        wall(c0, r0, c1, r0 + t - 1), wall(c0, r1 - t + 1, c1, r1), wall(c0, r0, c0 + t - 1, r1), wall(c1 - t + 1, r0, c1, r1)
        mid = rng.randint(c0 + door, c1 - door)
        for r in range(r0, r0 + t):                 # a door in the room's top wall
            img[r * cells + mid:r * cells + mid + door] = bytes([254]) * door
    pgm = folder / f"grid{cells}_seed{seed}.pgm"
    pgm.write_bytes(f"P5\n{cells} {cells}\n255\n".encode() + bytes(img))
    yaml = pgm.with_suffix(".yaml")
    yaml.write_text(f"image: {pgm.name}\nresolution: {res}\norigin: [0.0, 0.0, 0.0]\n")
    side = cells * res
    return dict(dimension=2, map=yaml.name, robot={"radius": 0.2}, start=[1.0, 1.0],
                regions={"g": {"type": "sphere", "center": [side - 1.0, side - 1.0], "radius": 0.5}},
                task="G !o & F g", planner={"step": 1.0, "iterations": 10**9, "seed": 0})


def run(spec_path: Path, time_limit: float) -> dict:
    out = spec_path.with_suffix(".plan.json")
    t0 = time.monotonic()
    proc = subprocess.run(["/usr/bin/time", "-f", "%M", str(mvplan_path()), "plan", str(spec_path), "--time-limit",
                           str(time_limit), "--out", str(out), "--quiet"], capture_output=True, text=True)
    wall = time.monotonic() - t0
    rss_kb = int(proc.stderr.strip().splitlines()[-1]) if proc.stderr.strip() else 0
    row = dict(spec=spec_path.name, exit=proc.returncode, wall_s=round(wall, 2), rss_mb=round(rss_kb / 1024))
    if out.exists():
        plan = json.loads(out.read_text())
        stats, cert = plan["stats"], plan["certificate"]
        row.update(planner_s=stats["time_s"], first_feasible_s=stats.get("first_feasible_s"),
                   bound_s=cert["bound_time_s"], certificate_s=cert["time_s"], computed=cert["computed"],
                   stopped=cert.get("stopped"), lower_bound=cert["lower_bound"], minimal=cert["minimal"],
                   violation=plan["violation"]["total"] if plan.get("found") else None)
        certified = (cert["computed"] and cert["lower_bound"] == 0 and stats.get("first_feasible_s") is not None)
        row["certified_s"] = round(max(cert["bound_time_s"], stats["first_feasible_s"]), 3) if certified else None
        row["obstacles"] = len(json.loads(spec_path.read_text()).get("obstacles", [])) if "map" not in \
            json.loads(spec_path.read_text()) else None
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--counts", default="30,300,3000,30000", help="box counts (comma-separated)")
    ap.add_argument("--grids", default="200,1000,4000", help="grid map sides in cells (comma-separated)")
    ap.add_argument("--dims", default="2,3", help="dimensions of the box worlds")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=4.0)
    ap.add_argument("--out", default=str(ROOT / "out" / "bench_scale"))
    args = ap.parse_args(argv)
    folder = Path(args.out)
    folder.mkdir(parents=True, exist_ok=True)
    print(f"machine: {platform.node()} {platform.machine()}, {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}; "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; mvplan --time-limit {args.time_limit:g}", flush=True)
    rows = []
    for dim in [int(d) for d in args.dims.split(",") if d]:
        for n in [int(c) for c in args.counts.split(",") if c]:
            spec = folder / f"boxes{dim}d_{n}_seed{args.seed}.json"
            if not spec.exists():
                spec.write_text(json.dumps(box_world(n, dim, args.seed)))
            rows.append(dict(world=f"{n} boxes, {dim}D", **run(spec, args.time_limit)))
            print(rows[-1], flush=True)
    for cells in [int(c) for c in args.grids.split(",") if c]:
        spec = folder / f"grid{cells}_seed{args.seed}.json"
        if not spec.exists():
            spec.write_text(json.dumps(grid_world(cells, args.seed, folder)))
        row = run(spec, args.time_limit)
        boxes = len(json.loads(subprocess.run([sys.executable, "-c", "import mvltl,sys; print(mvltl.load_spec(sys.argv[1]).to_json())",
                                               str(spec)], capture_output=True, text=True).stdout or "{}").get("obstacles", []))
        rows.append(dict(world=f"grid {cells}² (5 cm)", **dict(row, obstacles=boxes)))
        print(rows[-1], flush=True)
    (folder / "scale.json").write_text(json.dumps(rows, indent=1) + "\n")
    print()
    print("| world | obstacles | certified plan at (s) | certificate (s) | planner (s) | process (s) | memory (MB) | "
          "violation / bound |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        cert = r.get("certified_s")
        bound = r.get("lower_bound")
        print(f"| {r['world']} | {r.get('obstacles')} | {cert if cert is not None else '-'} | "
              f"{r.get('certificate_s', 0):.2f}{' (stopped)' if r.get('stopped') else ''} | {r.get('planner_s', 0):.2f} | "
              f"{r['wall_s']:.2f} | {r['rss_mb']} | {r.get('violation')} / {bound} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
