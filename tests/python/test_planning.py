"""Minimum-violation planning end to end (issue 3): ``mvltl.plan``, the plan JSON, ``mvplan plan``.

Every plan is re-checked here with geometry written independently of the C++ engine:
  * collision: signed distances of the robot centre to each obstacle (box, disc/ball,
    convex polygon/prism, cylinder), sampled densely along every path edge, >= the radius;
  * labels: point containment in the spec's shapes (and the start-label ball);
  * label traces: the interval of each edge inside each (convex) shape, found on the convex
    function t -> sdf(a + t (b - a)) by ternary search and bisection; the labels between the
    breakpoints give the trace sigma_1 .. sigma_k of the edge;
  * violation: along each edge (x, q) -> (x', q') the automaton reads sigma_1 taking q -> q'
    and sigma_2 .. sigma_{k-1} staying in q' (sigma_k is the next edge's sigma_1); the costs are
    ``Buchi.violation`` of the plan's own automaton. A trivial suffix is the self-loop (x*, q*).
Plus the lasso's shape (prefix ends where the suffix starts, the suffix is a closed cycle with an
accepting state), the segments (chained, covering the path, cost-to-go), determinism and the CLIs.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mvltl
from mvltl._mvplan import find_mvplan
from mvltl.planning import Plan

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
ITERATIONS = 3000
TOL = 1e-6


# ---------------------------------------------------------------- independent geometry

def _box_sdf(p, lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    q = np.abs(p - (lo + hi) / 2) - (hi - lo) / 2
    return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0))


def _polygon_sdf(p2, vertices):
    """Signed distance to a convex polygon (any orientation)."""
    v = np.asarray(vertices, float)
    area = 0.5 * sum(v[i, 0] * v[(i + 1) % len(v), 1] - v[(i + 1) % len(v), 0] * v[i, 1] for i in range(len(v)))
    if area < 0:
        v = v[::-1]
    inside_depth = -math.inf
    outside = math.inf
    for i in range(len(v)):
        a, b = v[i], v[(i + 1) % len(v)]
        e = b - a
        n = np.array([e[1], -e[0]]) / np.linalg.norm(e)  # outward for counter-clockwise
        inside_depth = max(inside_depth, float(n @ (p2 - a)))
        t = np.clip((p2 - a) @ e / (e @ e), 0.0, 1.0)
        outside = min(outside, float(np.linalg.norm(p2 - (a + t * e))))
    return inside_depth if inside_depth <= 0 else outside


def _extrude(d_xy, z, height):
    w = np.array([d_xy, max(height[0] - z, z - height[1])])
    return float(np.linalg.norm(np.maximum(w, 0.0)) + min(w.max(), 0.0))


def sdf(shape, p):
    """Signed distance from point p (dimension coordinates) to a spec shape (JSON form)."""
    kind = shape["type"]
    p = np.asarray(p, float)
    if kind == "box":
        return _box_sdf(p, shape["min"], shape["max"])
    if kind == "sphere":
        return float(np.linalg.norm(p - np.asarray(shape["center"], float)) - shape["radius"])
    if kind == "cylinder":
        d = float(np.linalg.norm(p[:2] - np.asarray(shape["center"], float)) - shape["radius"])
        return _extrude(d, p[2], shape["height"])
    if kind == "polygon":
        d = _polygon_sdf(p[:2], shape["vertices"])
        return _extrude(d, p[2], shape["height"]) if "height" in shape else d
    raise AssertionError(f"unknown shape {kind}")


class Workspace:
    """The spec's shapes, read from Spec.to_json() (nothing from the C++ geometry)."""

    def __init__(self, spec: mvltl.Spec):
        ws = json.loads(spec.to_json())
        self.dim = ws["dimension"]
        self.bounds = np.asarray(ws["bounds"], float)
        self.radius = ws["robot"]["radius"]
        self.obstacles = ws["obstacles"]
        self.labelled = [(name, shape) for name, shape in ws["regions"].items()]
        if ws.get("start_label"):
            sl = ws["start_label"]
            self.labelled.append((sl["name"], {"type": "sphere", "center": list(spec.start), "radius": sl["radius"]}))
        self.labelled += [(ws["obstacle_label"], ob) for ob in self.obstacles]
        self.start = np.asarray(spec.start, float)

    def label(self, p) -> frozenset[str]:
        return frozenset(name for name, shape in self.labelled if sdf(shape, p) <= 0.0)

    def clearance(self, p) -> float:
        return min((sdf(ob, p) for ob in self.obstacles), default=math.inf)

    def edge_free(self, a, b) -> tuple[bool, float]:
        """Sampled check; returns (free, the worst clearance - radius)."""
        length = float(np.linalg.norm(b - a))
        spacing = max(self.radius, 1e-3) / 8
        n = max(2, int(math.ceil(length / spacing)) + 1)
        worst = math.inf
        for t in np.linspace(0.0, 1.0, n):
            p = a + t * (b - a)
            if np.any(p < self.bounds[:, 0] - TOL) or np.any(p > self.bounds[:, 1] + TOL):
                return False, -math.inf
            worst = min(worst, self.clearance(p) - self.radius)
        return worst >= -TOL, worst

    def trace(self, a, b) -> list[frozenset[str]]:
        """Labels met along a -> b: L(a), the labels between breakpoints, L(b); consecutive distinct."""
        breaks = {0.0, 1.0}
        length = float(np.linalg.norm(b - a))
        if length > 0:
            for _, shape in self.labelled:
                f = lambda t, shape=shape: sdf(shape, a + t * (b - a))  # convex in t
                if f(0.0) > length and f(1.0) > length:  # sdf is 1-Lipschitz: out of reach
                    continue
                lo, hi = 0.0, 1.0
                for _ in range(100):  # ternary search for the minimum
                    m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
                    if f(m1) <= f(m2):
                        hi = m2
                    else:
                        lo = m1
                tmin = (lo + hi) / 2
                if f(tmin) > 0:
                    continue
                for outer in (0.0, 1.0):
                    if f(outer) <= 0:
                        continue
                    x_in, x_out = tmin, outer  # bisect the crossing
                    for _ in range(80):
                        mid = (x_in + x_out) / 2
                        if f(mid) <= 0:
                            x_in = mid
                        else:
                            x_out = mid
                    breaks.add(x_in)
        ts = sorted(breaks)
        labels = [self.label(a)]
        for t0, t1 in zip(ts, ts[1:]):
            if t1 - t0 > 1e-9:
                labels.append(self.label(a + (t0 + t1) / 2 * (b - a)))
        labels.append(self.label(b))
        out = [labels[0]]
        for s in labels[1:]:
            if s != out[-1]:
                out.append(s)
        return out


# ---------------------------------------------------------------- plans and their checks

def edges(nodes):
    """(node, next node) pairs of a path; a one-node suffix is the self-loop."""
    if len(nodes) == 1:
        return [(nodes[0], nodes[0])]
    return list(zip(nodes, nodes[1:]))


def recomputed_violation(plan: Plan, ws: Workspace, nodes) -> int:
    nba = plan.automaton
    total = 0
    for n0, n1 in edges(nodes):
        a, b = np.asarray(n0["x"], float), np.asarray(n1["x"], float)
        q, q2 = n0["q"], n1["q"]
        sigma = ws.trace(a, b)
        total += nba.violation(sorted(sigma[0]), q, q2)
        for s in sigma[1:-1]:
            total += nba.violation(sorted(s), q2, q2)  # raises if q2 has no self-loop
    return total


def lasso_word(ws: Workspace, nodes):
    word = []
    for n0, n1 in edges(nodes):
        sigma = ws.trace(np.asarray(n0["x"], float), np.asarray(n1["x"], float))
        word += [sorted(s) for s in (sigma[:-1] if len(sigma) > 1 else sigma)]
    return word


def check_plan(plan: Plan, spec: mvltl.Spec) -> None:
    """Every invariant of a found plan, re-checked independently."""
    ws = Workspace(spec)
    assert plan.found
    nba = plan.automaton
    assert nba.is_state_based
    pre, suf = plan.prefix, plan.suffix
    assert pre and suf
    # The lasso's shape.
    assert np.allclose(pre[0]["x"], ws.start)
    assert pre[0]["q"] == nba.initial
    assert pre[-1]["x"] == suf[0]["x"] and pre[-1]["q"] == suf[0]["q"], "the prefix must end where the suffix starts"
    assert suf[-1]["x"] == suf[0]["x"] and suf[-1]["q"] == suf[0]["q"], "the suffix must be a closed cycle"
    assert any(n["q"] in nba.accepting for n in suf), "the cycle must visit an accepting state"
    # Labels at the nodes, and collision-free edges (the closing edge of the cycle included).
    for part in (pre, suf):
        for n in part:
            assert ws.label(np.asarray(n["x"], float)) == frozenset(n["label"]), n
        for n0, n1 in edges(part):
            free, worst = ws.edge_free(np.asarray(n0["x"], float), np.asarray(n1["x"], float))
            assert free, f"edge {n0['x']} -> {n1['x']} collides (clearance - radius = {worst:.3g})"
    # Lengths and violation.
    length = lambda nodes: sum(float(np.linalg.norm(np.subtract(b["x"], a["x"]))) for a, b in zip(nodes, nodes[1:]))
    assert plan.cost["prefix_length"] == pytest.approx(length(pre), abs=1e-9)
    assert plan.cost["suffix_length"] == pytest.approx(length(suf), abs=1e-9)
    v = plan.violation
    assert v["total"] == v["prefix"] + v["suffix"]
    assert recomputed_violation(plan, ws, pre) == v["prefix"]
    assert recomputed_violation(plan, ws, suf) == v["suffix"]
    for part in ("prefix", "suffix"):
        assert sum(s["cost"] for s in v["steps"] if s["part"] == part) == v[part]
    assert plan.feasible == (v["total"] == 0)
    if plan.feasible:  # a monitor of the path's word accepts it
        assert nba.accepts_lasso(prefix=lasso_word(ws, pre), cycle=lasso_word(ws, suf))
    check_segments(plan)


def check_segments(plan: Plan) -> None:
    segs = plan.segments
    assert segs, "a found plan with a moving path has segments"
    assert [s.index for s in segs] == list(range(len(segs)))
    assert sum(s.violation for s in segs) == plan.violation["total"]
    assert all(s.violation == 0 for s in segs) or not plan.feasible
    for s in segs:
        assert s.part in ("prefix", "suffix")
        assert len(s.waypoints) >= 2 and s.length > 0
        steps = np.linalg.norm(np.diff(s.waypoints, axis=0), axis=1)
        assert np.allclose(s.cost_to_go, np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]]))
        assert s.goal == " & ".join(s.goal_label)
    for a, b in zip(segs, segs[1:]):
        assert a.q_next == b.q
        assert np.array_equal(a.waypoints[-1], b.waypoints[0])
    suffix_segs = [s for s in segs if s.part == "suffix"]
    if suffix_segs:
        assert suffix_segs[-1].q_next == suffix_segs[0].q  # the cycle closes
        assert np.allclose(suffix_segs[-1].waypoints[-1], plan.suffix[-1]["x"])
    # Segments cover the path: their waypoints, joined, are the path's positions.
    for part, nodes in (("prefix", plan.prefix), ("suffix", plan.suffix)):
        ss = [s for s in segs if s.part == part]
        if not ss:
            continue
        joined = [ss[0].waypoints[0]] + [w for s in ss for w in s.waypoints[1:]]
        path = [np.asarray(n["x"]) for n in nodes]
        dedup = [path[0]] + [p for p0, p in zip(path, path[1:]) if not np.array_equal(p0, p)]
        assert len(joined) == len(dedup) and all(np.array_equal(a, b) for a, b in zip(joined, dedup))


def strip_times(d: dict) -> dict:
    """The plan JSON without its wall-clock fields (everything else is deterministic)."""
    d = json.loads(json.dumps(d))
    for key in ("time_s", "first_solution_s", "first_feasible_s"):
        d["stats"].pop(key, None)
    for key in ("time_s", "bound_time_s"):
        d.get("certificate", {}).pop(key, None)
    return d


_plans: dict = {}


def planned(name: str, **options) -> tuple[Plan, mvltl.Spec]:
    options = {k: v for k, v in options.items() if v is not None}
    key = (name, tuple(sorted(options.items())))
    if key not in _plans:
        spec = mvltl.load_spec(EXAMPLES / name)
        _plans[key] = (mvltl.plan(spec, **{"iterations": ITERATIONS, "seed": 0, **options}), spec)
    return _plans[key]


# ---------------------------------------------------------------- the examples

@pytest.mark.parametrize("name", ["car_phi1_feasible.yaml", "car_phi1.yaml", "unit_square.yaml"])
def test_plan_is_valid(name):
    plan, spec = planned(name)
    check_plan(plan, spec)


PHI1_FIN = "G !o & F (g1 & F (g2 & F (g3 & F ginit)))"


@pytest.mark.parametrize("task", [None, PHI1_FIN], ids=["phi1_inf", "phi1_fin"])
def test_feasible_workspace_has_violation_zero(task):
    plan, spec = planned("car_phi1_feasible.yaml", task=task)
    if task:
        check_plan(plan, spec)
    assert plan.violation["total"] == 0
    assert plan.feasible


def test_sealed_goal_costs_exactly_one_per_visit():
    # phi1,inf visits g2 forever: one violated g2 step in the prefix (reaching acceptance the
    # first time) and one per cycle. The suffix's violation is counted once (per period).
    plan, _ = planned("car_phi1.yaml")
    assert (plan.violation["prefix"], plan.violation["suffix"]) == (1, 1)
    assert not plan.feasible
    for part in ("prefix", "suffix"):
        (step,) = [s for s in plan.violation["steps"] if s["cost"] > 0 and s["part"] == part]
        assert "g2" in step["required"] and "g2" not in step["label"]


def test_sealed_goal_costs_exactly_one_finite():
    # 3000 iterations per tree sometimes settle for 2 (skipping g1 and g2 at once); the
    # minimum needs a few thousand more on this 10 x 10 cluttered workspace.
    plan, spec = planned("car_phi1.yaml", task=PHI1_FIN, iterations=6000)
    check_plan(plan, spec)
    assert plan.violation["total"] == 1
    (step,) = [s for s in plan.violation["steps"] if s["cost"] > 0]
    assert "g2" in step["required"] and "g2" not in step["label"]


def test_unit_square_task_a_is_satisfied():
    plan, _ = planned("unit_square.yaml")
    assert plan.feasible


def test_no_relax_on_the_sealed_goal_finds_no_plan():
    plan, _ = planned("car_phi1.yaml", relax=False)
    assert not plan.found and not plan.feasible
    assert plan.prefix == [] and plan.suffix == [] and plan.segments == ()
    assert plan.violation["total"] is None and plan.violation["steps"] == []
    # The certificate proves that no plan exists (g2 is sealed), so no tree is grown.
    assert plan.certificate["computed"] and plan.lower_bound is None
    assert plan.stats["iterations"] == 0
    unproven, _ = planned("car_phi1.yaml", relax=False, certify=False)
    assert not unproven.found and unproven.stats["iterations"] > 0


def test_same_seed_same_plan():
    spec = mvltl.load_spec(EXAMPLES / "car_phi1.yaml")
    a, b = (json.loads(mvltl.plan(spec, iterations=1500, seed=7).to_json()) for _ in range(2))
    assert strip_times(a) == strip_times(b)


@pytest.mark.parametrize("dimension", [2, 3])
def test_generated_cluttered_workspace(dimension, tmp_path):
    rng = np.random.default_rng(3 + dimension)
    size = 10.0
    start = np.full(dimension, 1.0)
    goals = {"g1": np.array([8.5, 8.5, 2.0][:dimension]), "g2": np.array([8.5, 1.5, 2.0][:dimension])}
    obstacles = []
    while len(obstacles) < 25:
        c = rng.uniform(0.5, size - 0.5, dimension)
        if dimension == 3:
            c[2] = rng.uniform(0.5, 3.5)
        r = float(rng.uniform(0.2, 0.6))
        if min(np.linalg.norm(c - p) for p in [start, *goals.values()]) < r + 1.2:
            continue
        kind = rng.choice(["box", "sphere", "cylinder" if dimension == 3 else "polygon"])
        if kind == "box":
            lo = np.maximum(c - r, 0.0)
            hi = np.minimum(c + r, [size, size, 4.0][:dimension])
            obstacles.append({"type": "box", "min": lo.tolist(), "max": hi.tolist()})
        elif kind == "sphere":
            obstacles.append({"type": "sphere", "center": c.tolist(), "radius": r})
        elif kind == "cylinder":
            obstacles.append({"type": "cylinder", "center": c[:2].tolist(), "radius": r, "height": [0.0, 3.0]})
        else:
            angles = np.sort(rng.uniform(0, 2 * np.pi, 5))
            obstacles.append({"type": "polygon",
                              "vertices": [[c[0] + r * math.cos(t), c[1] + r * math.sin(t)] for t in angles]})
    doc = {
        "dimension": dimension,
        "bounds": [[0, size], [0, size], [0, 4]][:dimension],
        "robot": {"radius": 0.15},
        "start": start.tolist(),
        "obstacles": obstacles,
        "regions": {name: {"type": "sphere", "center": c.tolist(), "radius": 0.5} for name, c in goals.items()},
        "task": "G !o & F g1 & F g2",
        "planner": {"step": 0.6, "iterations": ITERATIONS, "seed": 0},
    }
    path = tmp_path / f"cluttered{dimension}d.json"
    path.write_text(json.dumps(doc))
    spec = mvltl.load_spec(path)
    plan = mvltl.plan(spec)
    check_plan(plan, spec)
    assert plan.feasible


# ---------------------------------------------------------------- Python API

def test_plan_round_trips_through_json(tmp_path):
    plan, _ = planned("unit_square.yaml")
    path = plan.save(tmp_path / "sub" / "plan.json")
    again = Plan.load(path)
    assert again.data == plan.data
    assert [s.index for s in again.segments] == [s.index for s in plan.segments]
    assert isinstance(again.segments[0].waypoints, np.ndarray)
    assert again.segments[0].waypoints.shape[1] == 2
    assert again.points("prefix").shape == (len(plan.prefix), 2)
    assert isinstance(plan.automaton, mvltl.Buchi)


def test_plan_json_schema():
    plan, _ = planned("car_phi1.yaml")
    d = plan.data
    for key in ("formula", "found", "feasible", "aps", "violation", "cost", "prefix", "suffix", "segments", "stats",
                "automaton"):
        assert key in d
    assert set(d["violation"]) >= {"prefix", "suffix", "total", "steps"}
    for s in d["violation"]["steps"]:
        assert set(s) >= {"segment", "part", "edge", "required", "label", "cost", "q", "q_next"}
        assert d["segments"][s["segment"]]["part"] in ("prefix", "suffix")
    assert set(d["cost"]) >= {"prefix_length", "suffix_length", "objective"}
    assert set(d["prefix"][0]) == {"x", "q", "label"}
    assert set(d["segments"][0]) >= {"index", "part", "q", "q_next", "goal", "waypoints", "cost_to_go", "violation"}
    assert set(d["stats"]) >= {"iterations", "prefix_iterations", "suffix_iterations", "nodes", "time_s",
                               "first_solution_s", "first_solution_iteration", "first_feasible_s",
                               "first_feasible_iteration"}
    assert d["automaton"]["hoa"].startswith("HOA: v1")


def test_plan_options_and_errors():
    spec = mvltl.load_spec(EXAMPLES / "unit_square.yaml")
    calls = []
    plan = mvltl.plan(spec, task="G !o & F l1", iterations=300, seed=1, beta=10.0, step=0.1,
                      progress=lambda done, budget, solved: calls.append((done, budget, solved)))
    # The formula as the translator prints it (children of & in structural order).
    assert plan.found and mvltl.parse_formula(plan.formula) == mvltl.parse_formula("G !o & F l1")
    assert calls and calls[-1][0] == calls[-1][1] == 300
    nba = mvltl.translate("G !o & F l2")
    assert mvltl.plan(spec, nba=nba, iterations=300).found
    assert mvltl.plan(str(EXAMPLES / "unit_square.yaml"), iterations=200).found  # a path is loaded
    with pytest.raises(mvltl.SpecError, match="zz"):
        mvltl.plan(spec, task="F zz")
    with pytest.raises(mvltl.LtlSyntaxError):
        mvltl.plan(spec, task="F (")
    with pytest.raises(ValueError):
        mvltl.plan(spec, task="F l1", nba=nba)
    with pytest.raises(ValueError):
        mvltl.plan(spec, step=-1.0)

    def boom(done, budget, solved):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        mvltl.plan(spec, iterations=100000, progress=boom)


@pytest.mark.parametrize("beta", [-math.inf, 0.0, -1.0, math.nan])
def test_plan_beta_is_positive_or_inf(beta):
    """One rule for beta in mvplan, the spec and mvltl.plan: > 0, or inf (lexicographic)."""
    spec = mvltl.load_spec(EXAMPLES / "unit_square.yaml")
    with pytest.raises(ValueError, match=r"planner option beta must be positive .*inf or null: lexicographic"):
        mvltl.plan(spec, beta=beta, iterations=50)


def test_spec_bindings(tmp_path):
    spec = mvltl.load_spec(EXAMPLES / "car_phi1.yaml")
    assert spec.dimension == 2
    assert spec.start == [1.0, 1.0]
    assert spec.bounds == [(0.0, 10.0), (0.0, 10.0)]
    assert set(spec.aps) == {"g1", "g2", "g3", "ginit", "o"}
    assert spec.start_label == ("ginit", 0.4)
    assert "g2" in spec.task
    assert mvltl.parse_spec(spec.to_json(), "again.json") == spec
    import pickle

    assert pickle.loads(pickle.dumps(spec)) == spec
    bad = tmp_path / "bad.yaml"
    bad.write_text("dimension: 2\nbounds: [[0, 1], [0, 1]]\nstart: [0.5, 0.5]\ntask: F a\nregions:\n"
                   "  a: {type: cube, center: [0.2, 0.2]}\n")
    with pytest.raises(mvltl.SpecError) as err:
        mvltl.load_spec(bad)
    assert isinstance(err.value, ValueError)
    assert "bad.yaml" in str(err.value) and err.value.key_path == "regions.a.type"


# ---------------------------------------------------------------- CLIs

def mvplan(*args, **kw):
    return subprocess.run([str(find_mvplan()), *map(str, args)], capture_output=True, text=True, timeout=120, **kw)


def test_mvplan_plan_writes_the_plan(tmp_path):
    out = tmp_path / "plan.json"
    r = mvplan("plan", EXAMPLES / "unit_square.yaml", "--iterations", 1500, "--seed", 3, "--out", out)
    assert r.returncode == 0, r.stderr
    cli = Plan.load(out)
    spec = mvltl.load_spec(EXAMPLES / "unit_square.yaml")
    check_plan(cli, spec)
    # The CLI and the Python API make the same plan for the same seed.
    py = mvltl.plan(spec, iterations=1500, seed=3)
    a, b = json.loads(cli.to_json()), json.loads(py.to_json())
    assert strip_times(a) == strip_times(b)
    r = mvplan("plan", EXAMPLES / "unit_square.yaml", "--iterations", 200, "--quiet")
    assert r.returncode == 0 and r.stderr == ""
    assert json.loads(r.stdout)["found"] is True


def test_mvplan_plan_no_plan_exit_3(tmp_path):
    out = tmp_path / "none.json"
    r = mvplan("plan", EXAMPLES / "car_phi1.yaml", "--no-relax", "--iterations", 1000, "--out", out)
    assert r.returncode == 3, r.stderr
    assert "no plan" in r.stderr
    d = json.loads(out.read_text())
    assert d["found"] is False and d["prefix"] == [] and d["violation"]["total"] is None


def test_mvplan_plan_bad_input_exit_2(tmp_path):
    bad = tmp_path / "broken.yaml"
    bad.write_text("dimension: 4\n")
    r = mvplan("plan", bad)
    assert r.returncode == 2 and "broken.yaml" in r.stderr
    r = mvplan("plan", tmp_path / "missing.yaml")
    assert r.returncode == 2 and "missing.yaml" in r.stderr
    r = mvplan("plan", EXAMPLES / "unit_square.yaml", "--task", "G !o & F (l1 &")
    assert r.returncode == 2 and "column" in r.stderr
    r = mvplan("plan", EXAMPLES / "unit_square.yaml", "--task", "F nowhere")
    assert r.returncode == 2 and "nowhere" in r.stderr
    r = mvplan("plan", EXAMPLES / "unit_square.yaml", "--iterations", "lots")
    assert r.returncode == 2 and "--iterations" in r.stderr
    r = mvplan("plan", EXAMPLES / "unit_square.yaml", "--bogus")
    assert r.returncode == 2
    hoa = tmp_path / "foreign.hoa"
    hoa.write_text(mvltl.translate("F zz").to_hoa())
    r = mvplan("plan", EXAMPLES / "unit_square.yaml", "--nba", hoa)
    assert r.returncode == 2 and "zz" in r.stderr
    hoa.write_text("HOA: v1\nnot an automaton\n")
    r = mvplan("plan", EXAMPLES / "unit_square.yaml", "--nba", hoa)
    assert r.returncode == 2 and "foreign.hoa" in r.stderr


def test_mvplan_plan_with_nba_file(tmp_path):
    hoa = tmp_path / "task.hoa"
    hoa.write_text(mvltl.translate("G !o & F l2").to_hoa())
    r = mvplan("plan", EXAMPLES / "unit_square.yaml", "--nba", hoa, "--iterations", 500, "--quiet")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["found"] and d["feasible"]


def test_mvplan_help():
    r = mvplan("plan", "--help")
    assert r.returncode == 0 and "usage: mvplan plan SPEC" in r.stdout and "--no-relax" in r.stdout
    r = mvplan("--help")
    assert r.returncode == 0 and "plan SPEC" in r.stdout


def test_mvltl_plan_and_plot(tmp_path, capsys):
    from mvltl.cli import main

    out, png = tmp_path / "p.json", tmp_path / "p.png"
    assert main(["plan", str(EXAMPLES / "unit_square.yaml"), "--iterations", "800", "--out", str(out),
                 "--png", str(png), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "violation 0" in text and out.is_file() and png.stat().st_size > 0
    png2 = tmp_path / "again.png"
    assert main(["plot", str(out), "--spec", str(EXAMPLES / "unit_square.yaml"), "--out", str(png2)]) == 0
    assert png2.stat().st_size > 0
    assert main(["plan", str(EXAMPLES / "car_phi1.yaml"), "--no-relax", "--iterations", "300", "--quiet"]) == 3
    assert main(["plan", str(tmp_path / "missing.yaml")]) == 2


def test_plot_plan_3d(tmp_path):
    from mvltl.plotting import plot_plan

    spec = mvltl.load_spec(EXAMPLES / "drone_phi1.yaml")
    plan = mvltl.plan(spec, iterations=500)
    assert plot_plan(plan, spec, tmp_path / "drone.png").stat().st_size > 0
    with pytest.raises(ValueError, match="trees"):
        plot_plan(plan, spec, tmp_path / "x.png", trees=True)


def test_mvltl_plan_help():
    r = subprocess.run([sys.executable, "-m", "mvltl", "plan", "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "--no-relax" in r.stdout and "--png" in r.stdout
