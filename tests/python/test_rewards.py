"""Rewards (python/mvltl/rewards.py): eq. 8 on hand-made trajectories, Theorem 1 defaults,
the baselines on a real plan."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

import mvltl
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
from mvltl.rewards import (GrrtReward, NedReward, TlReward, TubeReward, labeler_from_spec,
                           theorem1_min_r_plus_plus)

EXAMPLE = "examples/car_phi1_feasible.yaml"


def seg(points):
    w = np.asarray(points, float)
    steps = np.linalg.norm(np.diff(w, axis=0), axis=1)
    c = np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]])
    return SimpleNamespace(waypoints=w, cost_to_go=c, goal="g")


LINE = seg([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]])  # Dist = 4, 3, 2, 1, 0


def test_eq8_hand_trajectory():
    r = TubeReward(LINE, radius=0.5, r_plus=1.0, r_plus_plus=100.0, r_minus=-50.0)
    r.reset([0, 0.2])
    assert r.d_min == 4.0 and r.best_index == 0
    np.testing.assert_allclose(r.extra(), [1 / 5])
    traj = [([0.3, 0.6], 0.0, False),   # outside every ball: D = inf, no progress
            ([1.0, 0.4], 1.0, False),   # ball 1: D = 3 < 4 -> r+
            ([0.1, 0.0], 0.0, False),   # back in ball 0: D = 4 > D_min
            ([1.5, 0.0], 1.0, False),   # in balls 1 and 2 (closed): D = 2 -> r+
            ([1.6, 0.0], 0.0, False),   # D = 2 = D_min: not strictly less
            ([3.4, 0.0], 1.0, False),   # ball 3 only: D = 1
            ([3.6, 0.0], 100.0, True)]  # goal ball: D = 0 -> r++
    prev = np.array([0, 0.2])
    for x, want, reached in traj:
        assert r(prev, x, False) == (want, reached)
        prev = np.asarray(x, float)
    assert r.d_min == 0.0 and r.best_index == 4
    np.testing.assert_allclose(r.extra(), [1.0])


def test_collision_has_priority():
    r = TubeReward(LINE, radius=0.5, r_plus=1.0, r_plus_plus=100.0, r_minus=-50.0)
    r.reset([0, 0])
    assert r([0, 0], [1, 0], True) == (-50.0, False)
    assert r([0, 0], [4, 0], True) == (-50.0, False)  # collision beats the goal
    r.reset([0, 0])
    assert r([0, 0], [4, 0], False) == (100.0, True)


def test_outside_start_and_markov_extra():
    r = TubeReward(LINE, radius=0.5)
    r.reset([10, 10])
    assert math.isinf(r.d_min) and r.best_index == -1
    np.testing.assert_allclose(r.extra(), [0.0])
    rew, _ = r([10, 10], [0, 0], False)
    assert rew == r.r_plus  # inf -> 4
    # D_min is a function of extra(): Dist[j_best].
    j = int(round(r.extra()[0] * len(LINE.waypoints))) - 1
    assert r.dist[j] == r.d_min


def test_d_min_monotone_random_walk():
    rng = np.random.default_rng(0)
    r = TubeReward(LINE, radius=0.6)
    x = np.zeros(2)
    r.reset(x)
    last = r.d_min
    for _ in range(500):
        x2 = x + rng.normal(scale=0.3, size=2)
        rew, reached = r(x, x2, False)
        assert r.d_min <= last
        assert rew == (r.r_plus_plus if reached else (r.r_plus if r.d_min < last else 0.0))
        last, x = r.d_min, x2
        if reached:
            r.reset(x := np.zeros(2))
            last = r.d_min


def test_theorem1_defaults_random_segments():
    rng = np.random.default_rng(1)
    for _ in range(200):
        n = int(rng.integers(1, 40))
        pts = np.cumsum(rng.normal(size=(n, int(rng.integers(2, 4)))), axis=0)
        gamma = float(rng.uniform(0.9, 0.999))
        kw = {"max_steps": int(rng.integers(10, 400))} if rng.random() < 0.5 else {}
        r = TubeReward(seg(pts), gamma=gamma, **kw)
        assert r.N == len(np.unique(r.dist[r.dist > 0]))
        assert r.theorem1_holds
        # paper form (absorbing goal) and terminal form, checked from the definitions
        paper = r.r_plus * (1 - gamma ** r.N) / gamma ** r.n_bar
        assert r.r_plus_plus >= paper
        # worst goal-reaching episode beats the best non-reaching one (terminal goal)
        assert gamma ** r.n_bar * r.r_plus_plus > r.r_plus * (1 - gamma ** r.N) / (1 - gamma) or r.N == 0
        assert r.r_minus < 0


def test_theorem1_helper():
    assert theorem1_min_r_plus_plus(1.0, 0.5, 2, 1) == pytest.approx(0.75 / 0.5)
    assert theorem1_min_r_plus_plus(1.0, 0.5, 2, 1, terminal=True) == pytest.approx(3.0)
    with pytest.raises(ValueError):
        theorem1_min_r_plus_plus(1.0, 1.0, 2, 1)


def test_validation():
    r = TubeReward(LINE)
    with pytest.raises(ValueError):
        r.reset([np.nan, 0])
    r.reset([0, 0])
    with pytest.raises(ValueError):
        r([0, 0], [0, np.inf], False)
    with pytest.raises(ValueError):
        r([0, 0], [0, 0, 0], False)
    with pytest.raises(ValueError):
        TubeReward(LINE, radius=0)
    with pytest.raises(ValueError):
        TubeReward(LINE, radius=-1)
    with pytest.raises(ValueError):
        TubeReward(SimpleNamespace(waypoints=np.zeros((0, 2)), cost_to_go=np.zeros(0)))
    with pytest.raises(ValueError):
        TubeReward(SimpleNamespace(waypoints=np.array([[0, np.nan]]), cost_to_go=np.zeros(1)))
    with pytest.raises(ValueError):
        NedReward(LINE).reset([np.nan, 1])


def test_ned():
    r = NedReward(LINE, goal_radius=0.5)
    r.reset([0, 0])
    assert r([0, 0], [1, 0], False) == (-3.0, False)
    assert r([1, 0], [3.8, 0], False) == (r.r_plus_plus, True)
    assert r([1, 0], [2, 0], True) == (r.r_minus, False)
    assert r.r_minus < -3.0 and r.extra().shape == (0,)


@pytest.fixture(scope="module")
def real_plan():
    return mvltl.plan(EXAMPLE, seed=0, iterations=1500)


def test_labeler_matches_plan(real_plan):
    label = labeler_from_spec(mvltl.load_spec(EXAMPLE))
    for node in real_plan.prefix + real_plan.suffix:
        assert sorted(label(node["x"])) == sorted(node["label"])


def test_tube_on_real_segments(real_plan):
    for s in real_plan.segments:
        r = TubeReward(s)
        assert r.theorem1_holds
        r.reset(s.waypoints[0])
        total, reached = 0.0, False
        for a, b in zip(s.waypoints[:-1], s.waypoints[1:]):
            rew, reached = r(a, b, False)
            total += rew
        assert reached and r.d_min == 0.0


def test_tl_follows_plan(real_plan):
    spec = mvltl.load_spec(EXAMPLE)
    r = TlReward(real_plan, labeler_from_spec(spec))
    assert r.extra_dim == real_plan.automaton.num_states
    path = real_plan.points("prefix")
    r.reset(path[0])
    qs = [r.q]
    for a, b in zip(path[:-1], path[1:]):
        r(a, b, False)
        qs.append(r.q)
        assert r.extra().sum() == 1.0 and r.extra()[r.q] == 1.0
    assert r.q in r.accepting
    suffix = real_plan.points("suffix")
    visits = r.accepting_visits
    for a, b in zip(suffix[:-1], suffix[1:]):
        r(a, b, False)
    assert r.accepting_visits > visits and r.q in r.accepting
    assert r.total_violation == real_plan.violation["total"]
    assert r([0, 0], [0, 0], True)[0] == r.r_minus


def test_grrt_and_ned_on_real_plan(real_plan):
    g = GrrtReward(real_plan)
    pts = g.waypoints
    g.reset(pts[0])
    # the end of the prefix is x* = the goal point, but not yet reached (window)
    n_pre = len(real_plan.prefix)
    reached = False
    for i in range(1, len(pts)):
        rew, reached = g(pts[i - 1], pts[i], False)
        if i == n_pre - 1:
            assert not reached
        if reached:
            break
    assert reached and i > n_pre + len(real_plan.suffix) // 2  # only at the end of the lap
    assert g.theorem1_holds
    s = real_plan.segments[0]
    n = NedReward(s)
    n.reset(s.waypoints[0])
    assert n(s.waypoints[0], s.waypoints[1], False)[0] < 0


def test_grrt_lasso_ending_at_its_start_is_not_reached_at_the_start():
    """phi_1,fin ends in ginit, around the start: the episode must not count as done at step 0."""
    spec = mvltl.load_spec(ROOT / "examples" / "demo_car.yaml")
    plan = mvltl.plan(spec, task="G !o & F (g1 & F (g2 & F (g3 & F ginit)))", seed=0)
    g = GrrtReward(plan)
    start = g.waypoints[0]
    assert np.linalg.norm(g.goal - start) <= g.radius + g.goal_radius   # the end is next to the start
    g.reset(start)
    assert g.best_index < len(g.waypoints) // 2          # near the beginning of the path, not its end
    assert not g(start, start, False)[1]
    assert not g(start, g.waypoints[1], False)[1]


def test_tube_goal_region_is_the_segments_region_as_neds():
    from mvltl.rewards import Goal

    region = [{"type": "sphere", "center": [4.5, 0.0], "radius": 0.8}]
    tube = TubeReward(LINE, radius=0.5, r_plus=1.0, r_plus_plus=100.0, goal_region=region)
    ned = NedReward(LINE, goal_region=region)
    for x in ([3.8, 0.0], [4.0, 0.6], [5.2, 0.0], [3.6, 0.0], [4.0, 0.7]):
        x = np.asarray(x)
        inside = np.linalg.norm(x - [4.5, 0.0]) <= 0.8
        tube.reset([0, 0])
        ned.reset([0, 0])
        assert tube([0, 0], x, False)[1] == ned([0, 0], x, False)[1] == inside
    # without a region: the ball around the last waypoint; a goal test narrows either
    ball = Goal([4.0, 0.0], 0.5, test=lambda x: x[1] >= 0)
    assert ball.reached(np.array([4.2, 0.1])) and not ball.reached(np.array([4.2, -0.1]))
    assert not ball.reached(np.array([4.6, 0.0]))
    assert Goal([4.0, 0.0], 0.5, region).nearest(np.array([0.0, 0.0])).tolist() == [3.7, 0.0]


def test_tube_collision_costs_what_the_progress_pays():
    """r- = -N r+: a collision cancels the progress along the whole tube, no more (with
    r- = -r++ one collision cost as much as ~225 balls and standing still was the optimum)."""
    r = TubeReward(LINE)
    assert r.N == 4 and r.r_minus == -4 * r.r_plus
    assert r.r_plus_plus > -r.r_minus and r.theorem1_holds
