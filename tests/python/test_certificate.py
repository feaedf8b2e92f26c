"""The violation certificate (issue 12): every plan carries a lower bound on the violation of
any plan, and the planner reaches it on narrow-passage worlds.

The minimum is established independently of the C++ engine: an independent flood fill over the
robot-inflated free space (signed distances written here, on a grid, in two versions: cells
certainly free and cells possibly free; both must agree) finds which goal regions the robot can
reach; the least violation of the plan's own automaton, reading only the letters the robot can
produce ({}, each reachable goal, the start label), is then a small shortest-lasso search over
automaton states (Buchi.violation). Plans are re-checked with test_planning's independent geometry.
"""

from __future__ import annotations

import heapq
import json
import math
from collections import deque
from pathlib import Path

import numpy as np
import pytest

import mvltl
from mvltl.worlds import PHI_FIN, PHI_INF, narrow_passage_world
from test_planning import EXAMPLES, check_plan, mvplan

R = 0.25  # robot radius of the generated worlds (doors, corridor: 2 R + 0.05)


# ---------------------------------------------------------------- independent geometry (vectorised)

def grid_sdf(shape: dict, pts: np.ndarray) -> np.ndarray:
    """Signed distance of each row of pts (n x d) to a spec shape (JSON form)."""
    kind = shape["type"]
    if kind == "box":
        lo, hi = np.asarray(shape["min"], float), np.asarray(shape["max"], float)
        q = np.abs(pts - (lo + hi) / 2) - (hi - lo) / 2
        return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)
    if kind == "sphere":
        return np.linalg.norm(pts - np.asarray(shape["center"], float), axis=1) - shape["radius"]
    if kind == "polygon" and len(pts[0]) == 2:  # convex: inside, the largest edge distance; outside, the nearest edge
        v = np.asarray(shape["vertices"], float)
        if sum(v[i, 0] * v[i - 1, 1] - v[i - 1, 0] * v[i, 1] for i in range(len(v))) > 0:
            v = v[::-1]  # counter-clockwise
        depth = np.full(len(pts), -np.inf)
        near = np.full(len(pts), np.inf)
        for a, b in zip(v, np.roll(v, -1, axis=0)):
            e = b - a
            n = np.array([e[1], -e[0]]) / np.linalg.norm(e)
            depth = np.maximum(depth, (pts - a) @ n)
            t = np.clip((pts - a) @ e / (e @ e), 0.0, 1.0)
            near = np.minimum(near, np.linalg.norm(pts - (a + t[:, None] * e), axis=1))
        return np.where(depth <= 0, depth, near)
    raise AssertionError(f"no vectorised signed distance for {kind} in {len(pts[0])}D")


def reachable_regions(spec: mvltl.Spec, h: float) -> tuple[set[str], set[str]]:
    """Names of the regions reachable from the start: (certainly, possibly), by flood fills of a
    grid of spacing h over the 2D free space, or over the footprint of a 3D world whose walls all
    span its full height (then every horizontal slice has the same connectivity)."""
    ws = json.loads(spec.to_json())
    bounds = np.asarray(ws["bounds"], float)[:2]
    nx, ny = (int(math.ceil((b[1] - b[0]) / h)) for b in bounds)
    xs = bounds[0, 0] + (np.arange(nx) + 0.5) * (bounds[0, 1] - bounds[0, 0]) / nx
    ys = bounds[1, 0] + (np.arange(ny) + 0.5) * (bounds[1, 1] - bounds[1, 0]) / ny
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    z = float(spec.start[2]) if ws["dimension"] == 3 else None
    pts = np.column_stack([gx.ravel(), gy.ravel()] + ([np.full(gx.size, z)] if z is not None else []))
    clear = np.full(len(pts), np.inf)
    for ob in ws["obstacles"]:
        if ws["dimension"] == 3 and ob["type"] == "box" and not (ob["min"][2] <= z <= ob["max"][2]):
            continue  # a lid or a floor plate: not in this slice
        clear = np.minimum(clear, grid_sdf(ob, pts))
    half_diag = h * math.sqrt(2) / 2 * 1.01
    out = []
    for margin in (+half_diag, -half_diag):  # certainly free cells, possibly free cells
        free = (clear > ws["robot"]["radius"] + margin).reshape(nx, ny)
        start = tuple(int(np.argmin(np.abs(axis - float(spec.start[k])))) for k, axis in enumerate((xs, ys)))
        seen = np.zeros_like(free)
        todo = deque([start]) if free[start] else deque()
        seen[start] = free[start]
        while todo:
            i, j = todo.popleft()
            for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                if 0 <= a < nx and 0 <= b < ny and free[a, b] and not seen[a, b]:
                    seen[a, b] = True
                    todo.append((a, b))
        names = {ws["start_label"]["name"]} if ws.get("start_label") else set()  # a ball around the start
        for name, shape in ws["regions"].items():
            inside = (grid_sdf(shape, pts) <= 0).reshape(nx, ny)
            if np.any(inside & seen):
                names.add(name)
        out.append(names)
    return out[0], out[1]


def least_violation(nba: mvltl.Buchi, letters: list[list[str]]) -> int:
    """The cheapest lasso of the automaton when the robot can read any of `letters`, in any order
    and as often as it likes: Dijkstra over states, then the cheapest cycle through an accepting
    state (at least one edge)."""
    n = nba.num_states

    def cost(q, q2):
        best = None
        for letter in letters:
            try:
                v = nba.violation(letter, q, q2)
            except Exception:  # no transition q -> q2
                return None
            if v >= 0:
                best = v if best is None else min(best, v)
        return best

    step = {(q, q2): c for q in range(n) for q2 in range(n) if (c := cost(q, q2)) is not None}

    def dijkstra(sources):
        dist = {}
        heap = [(c, q) for q, c in sources]
        heapq.heapify(heap)
        while heap:
            c, q = heapq.heappop(heap)
            if q in dist:
                continue
            dist[q] = c
            for (a, b), w in step.items():
                if a == q and b not in dist:
                    heapq.heappush(heap, (c + w, b))
        return dist

    prefix = dijkstra([(nba.initial, 0)])
    best = math.inf
    for q in nba.accepting:
        if q not in prefix:
            continue
        back = dijkstra([(b, w) for (a, b), w in step.items() if a == q])
        if q in back:
            best = min(best, prefix[q] + back[q])
    return best


def constructed_minimum(spec: mvltl.Spec, plan: mvltl.Plan, h: float) -> int:
    certain, possible = reachable_regions(spec, h)
    assert certain == possible, f"the flood fill cannot decide: certainly {certain}, possibly {possible}"
    return minimum_with(plan, certain)


def minimum_with(plan: mvltl.Plan, reachable: set[str]) -> int:
    letters = [[]] + [[g] for g in sorted(reachable) if g in plan.aps]
    return least_violation(plan.automaton, letters)


# ---------------------------------------------------------------- generated narrow-passage worlds

def narrow_world(dimension: int, variant: int, sealed: bool) -> dict:
    return narrow_passage_world(dimension, variant, sealed, robot_radius=R, margin=0.05)


def load_world(doc: dict, tmp_path: Path, name: str) -> mvltl.Spec:
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(doc))
    return mvltl.load_spec(path)


@pytest.mark.parametrize(("dimension", "variant"), [(2, 0), (2, 1), (2, 2), (3, 0), (3, 1)])
@pytest.mark.parametrize("sealed", [True, False], ids=["sealed", "feasible"])
def test_narrow_passages_reach_the_constructed_minimum(dimension, variant, sealed, tmp_path):
    spec = load_world(narrow_world(dimension, variant, sealed), tmp_path, f"narrow{dimension}d{variant}")
    certain, possible = reachable_regions(spec, h=1 / 60)  # conservative cells fit in the 5 cm gaps
    assert certain == possible == ({"g1", "g3"} if sealed else {"g1", "g2", "g3"})
    for task, seed in ((PHI_FIN, 0), (PHI_FIN, 1), (PHI_INF, 2)):
        plan = mvltl.plan(spec, task=task, seed=seed)
        check_plan(plan, spec)
        minimum = minimum_with(plan, certain)
        assert minimum == (0 if not sealed else (1 if task == PHI_FIN else 2))
        assert plan.lower_bound == minimum, (task, seed)
        assert plan.violation["total"] == minimum, (task, seed, plan.certificate)
        assert plan.minimal


_example_reachable: dict = {}


@pytest.mark.parametrize("name", ["car_phi1.yaml", "car_phi1_feasible.yaml"])
@pytest.mark.parametrize("clearance", [None, 0.1])
@pytest.mark.parametrize("task", ["phi1_fin", "phi1_inf"])
def test_sealed_goal_examples_reach_their_minimum(name, clearance, task):
    """The experiments' setting (clearance 0.1) on 10 seeds: 1 for phi1,fin and (1, 1) for phi1,inf
    in car_phi1.yaml, 0 on its feasible twin."""
    formula = {"phi1_fin": "G !o & F (g1 & F (g2 & F (g3 & F ginit)))",
               "phi1_inf": "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))"}[task]
    spec = mvltl.load_spec(EXAMPLES / name)
    if clearance:
        spec = mvltl.planning.inflate_robot(spec, clearance)
    # The possibly-reachable regions give a lower bound on the minimum; a plan re-checked here
    # (check_plan) that meets it proves it is the minimum. (With clearance 0.1 the route to g1
    # in car_phi1.yaml is a gap too narrow for the certainly-free cells even at 1 cm.)
    reachable = _example_reachable.get((name, clearance))
    if reachable is None:
        reachable = _example_reachable[(name, clearance)] = reachable_regions(spec, h=0.02)[1]
    expected = None
    for seed in range(10):
        plan = mvltl.plan(spec, task=formula, seed=seed, iterations=1500)
        if expected is None:
            expected = minimum_with(plan, reachable)
            assert expected == (0 if "feasible" in name else (1 if task == "phi1_fin" else 2))
            check_plan(plan, spec)
        assert plan.lower_bound == expected
        assert plan.violation["total"] == expected, (seed, plan.certificate)
        if task == "phi1_inf" and expected:
            assert (plan.violation["prefix"], plan.violation["suffix"]) == (1, 1)


def test_no_plan_exists_is_proven_without_trees(tmp_path):
    """relax=False on a sealed goal: the bound proves that no plan exists; no tree is grown."""
    spec = load_world(narrow_world(2, 0, True), tmp_path, "sealed")
    plan = mvltl.plan(spec, relax=False)
    assert not plan.found
    assert plan.certificate["computed"] and plan.lower_bound is None
    assert plan.stats["iterations"] == 0


def test_certificate_keys_and_the_uncertified_plan(tmp_path):
    spec = mvltl.load_spec(EXAMPLES / "unit_square.yaml")
    plan = mvltl.plan(spec, seed=0, iterations=500)
    c = plan.certificate
    assert set(c) == {"computed", "stopped", "lower_bound", "minimal", "witness_violation", "resolution", "cells",
                      "zones", "witness_cells", "bound_time_s", "time_s"}
    assert c["stopped"] is False
    assert c["computed"] and c["lower_bound"] == plan.violation["lower_bound"] == plan.lower_bound
    assert c["minimal"] == plan.violation["minimal"] == plan.minimal
    off = mvltl.plan(spec, seed=0, iterations=500, certify=False)
    assert not off.certificate["computed"] and off.lower_bound is None and off.minimal is None


def test_mvplan_reports_the_bound_and_exits_4_above_it(tmp_path):
    spec_path = tmp_path / "narrow.json"
    spec_path.write_text(json.dumps(narrow_world(2, 0, True)))
    ok = mvplan("plan", str(spec_path), "--task", PHI_FIN, "--out", str(tmp_path / "p.json"))
    assert ok.returncode == 0, ok.stderr
    assert "minimal (lower bound 1)" in ok.stderr
    # Without the time to meet it (one iteration; the time limit, which counts from the planner's
    # start, stops the witness): no plan (3), a plan above the bound (4) or, on a fast machine, one
    # at it (0); each reported as such. The automaton comes translated (--nba): the limit would
    # stop the translation first (exit 2).
    nba = tmp_path / "phi.hoa"
    nba.write_text(mvltl.translate(PHI_FIN).to_hoa())
    above = mvplan("plan", str(spec_path), "--nba", str(nba), "--iterations", "1", "--time-limit", "0.0001",
                   "--out", str(tmp_path / "q.json"))
    stopped = mvplan("plan", str(spec_path), "--task", PHI_FIN, "--time-limit", "0.0001", "--out", str(tmp_path / "r.json"))
    assert stopped.returncode == 2 and "translation stopped: time_limit" in stopped.stderr
    assert not (tmp_path / "r.json").exists()
    data = json.loads((tmp_path / "q.json").read_text())
    if not data["found"]:
        assert above.returncode == 3 and "no plan found" in above.stderr
        assert data["certificate"]["stopped"] or data["certificate"]["computed"]
    elif data["violation"]["minimal"] is False:
        assert above.returncode == 4
        assert "warning" in above.stderr and "above its lower bound" in above.stderr
    else:
        assert above.returncode == 0


def test_plans_do_not_depend_on_earlier_translations(tmp_path):
    """Same spec, task and seed: the same plan JSON, whatever the process planned before."""
    import subprocess
    import sys
    code = ("import json, sys, mvltl\n"
            "spec = mvltl.load_spec(sys.argv[1])\n"
            "if sys.argv[2] == 'warm':\n"
            "    for f in ['G !o & F g1 & F g2 & F g3', 'F (g1 & X g2) | G g3', 'G F g1 & G F g2']:\n"
            "        mvltl.translate(f); mvltl.plan(spec, task='G !o & F g1', iterations=300)\n"
            "d = json.loads(mvltl.plan(spec, task=sys.argv[3], seed=3, iterations=800).to_json())\n"
            "for k in ('time_s', 'first_solution_s', 'first_feasible_s'): d['stats'].pop(k)\n"
            "for k in ('time_s', 'bound_time_s'): d['certificate'].pop(k)\n"
            "print(json.dumps(d, sort_keys=True))\n")
    spec_path = EXAMPLES / "car_phi1.yaml"
    task = "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))"
    runs = [subprocess.run([sys.executable, "-c", code, str(spec_path), mode, task], capture_output=True, text=True,
                           check=True).stdout for mode in ("fresh", "warm")]
    assert runs[0] == runs[1]
