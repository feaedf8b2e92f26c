"""The baselines as the paper defines them (issue 14), at the tiny budget: D-NED's reward is minus
the distance to the *segment's goal region* (not a waypoint of the plan), G-RRT*'s tube runs
over the whole lasso, TL's reward and warm-up target follow the automaton; Theorem 1's n-bar
(the paper's nominal steps vs the env's step limit) gives the r++ values docs/experiments.md
lists; every method of an experiment gets the same total environment steps under every
protocol; the experiment command accepts the protocol options. No training here (the end to end
tiny run is tests/python/test_experiments.py)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

import mvltl.pieces
from mvltl import rewards
from mvltl.experiments.scenarios import PHI1_FIN, Protocol, Scenario
from mvltl.planning import Segment

G3 = {"type": "box", "min": [3.0, 0.5], "max": [3.6, 1.1]}
RING = [  # walls around g2 (the sealed variant), as tests/python/test_experiments.py
    {"type": "box", "min": [2.6, 2.6], "max": [3.7, 2.72]},
    {"type": "box", "min": [2.6, 3.58], "max": [3.7, 3.7]},
    {"type": "box", "min": [2.6, 2.72], "max": [2.72, 3.58]},
    {"type": "box", "min": [3.58, 2.72], "max": [3.7, 3.58]},
]
WORLD = {
    "dimension": 2, "bounds": [[0, 4], [0, 4]], "robot": {"radius": 0.15}, "start": [0.6, 0.6],
    "start_label": {"name": "ginit", "radius": 0.3}, "obstacle_label": "o",
    "obstacles": [{"type": "sphere", "center": [2.0, 1.8], "radius": 0.3}] + RING,
    "regions": {"g1": {"type": "sphere", "center": [0.8, 3.2], "radius": 0.4},
                "g2": {"type": "box", "min": [2.9, 2.9], "max": [3.4, 3.4]},
                "g3": G3},
    "task": PHI1_FIN, "planner": {"step": 0.4, "iterations": 2000, "seed": 0},
}


def _segment(waypoints, goal_label=("g3",)) -> Segment:
    w = np.asarray(waypoints, float)
    steps = np.linalg.norm(np.diff(w, axis=0), axis=1)
    c = np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]])
    return Segment(index=0, part="prefix", q=0, q_next=1, goal="g3", goal_label=tuple(goal_label),
                   waypoints=w, cost_to_go=c, violation=0)


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """The sealed tiny world, its scenario and plan (made once, as the experiments make it)."""
    from mvltl.experiments.runs import plan_world

    d = tmp_path_factory.mktemp("baselines")
    (d / "sealed.json").write_text(json.dumps(WORLD))
    scen = Scenario("car_tiny_fin", "car, tiny φ1,fin", "car", str(d / "sealed.json"), str(d / "sealed.json"), PHI1_FIN)
    plan = plan_world(scen, "sealed", d / "runs")
    assert plan.found and len(plan.segments) >= 3
    return scen, plan, d / "runs"


def _jobs(world, reward, **config):
    from mvltl.experiments.runs import world_spec
    from mvltl.training.config import TrainConfig
    from mvltl.training.tasks import jobs_for_plan

    scen, plan, root = world
    return jobs_for_plan(plan, world_spec(scen, "sealed"), "car", reward, TrainConfig(**config), str(root / reward))


# ----------------------------------------------------------------------------- D-NED

def test_ned_is_minus_the_distance_to_the_goal_region():
    region = rewards.goal_regions(WORLD, ("g3",))
    assert region == [G3]
    straight = _segment([[1.0, 0.8], [2.0, 0.8], [3.3, 0.8]])
    r = rewards.NedReward(straight, goal_region=region)
    r.reset([1.0, 0.8])
    # 1 m left of the box's edge x = 3.0 (the last waypoint, inside the box, is 1.3 m away)
    assert r([1.0, 0.8], [2.0, 0.8], False) == (pytest.approx(-1.0), False)
    # below the box's corner (3.0, 0.5): the distance to the region, not to a point of the plan
    assert r([2.0, 0.8], [2.7, 0.1], False)[0] == pytest.approx(-math.hypot(0.3, 0.4))
    # moving toward the region pays more at every step; entering it is the goal
    xs = [[1.0 + 0.2 * k, 0.8] for k in range(10)]
    paid = [r(a, b, False)[0] for a, b in zip(xs, xs[1:])]
    assert all(b > a for a, b in zip(paid, paid[1:]))
    assert r.targets(2).tolist() == [[3.0, 0.8], [3.0, 0.8]]      # the region's nearest point
    assert r([2.9, 0.8], [3.05, 0.8], False) == (r.r_plus_plus, True)


def test_ned_ignores_the_plans_intermediate_waypoints():
    region = rewards.goal_regions(WORLD, ("g3",))
    straight = _segment([[1.0, 0.8], [2.0, 0.8], [3.3, 0.8]])
    detour = _segment([[1.0, 0.8], [1.0, 3.0], [2.5, 3.5], [3.8, 2.0], [3.3, 0.8]])
    a, b = rewards.NedReward(straight, goal_region=region), rewards.NedReward(detour, goal_region=region)
    rng = np.random.default_rng(0)
    for x in rng.uniform(0, 4, size=(50, 2)):
        a.reset(x)
        b.reset(x)
        if a.distance(x) > 0:
            assert a(x, x, False) == b(x, x, False)
    # the old target (the last waypoint) would differ: it is inside the region, 0.3 m from its edge
    a.reset([2.0, 0.8])
    assert a([2.0, 0.8], [2.0, 0.8], False)[0] != pytest.approx(-1.3)


def test_dned_jobs_target_each_segments_goal_region(world):
    from mvltl.training.tasks import job_step_limit, segment_reward

    scen, plan, _ = world
    jobs = _jobs(world, "ned", split_length=0.0, lookahead=0)
    moves = [s.index for s in plan.segments if not mvltl.pieces.is_hop(plan, s)]   # hops have no policy
    assert [j.index for j in jobs] == moves       # the paper's segments
    named = 0
    for job in jobs:
        seg = plan.segments[job.index]
        r = segment_reward(job, job_step_limit(job))
        expected = rewards.goal_regions(WORLD, seg.goal_label)
        if not expected:            # a label that names no region (a violating skip): the last waypoint
            assert r.goal_region is None
            continue
        assert r.goal_region == expected
        x0 = np.asarray(job.segment.waypoints[0], float)
        r.reset(x0)
        d = max(np.linalg.norm(x0 - rewards.nearest_in_shape(s, x0)) for s in expected)
        if d > 0:
            named += 1
            assert r(x0, x0, False) == (pytest.approx(-d), False)
        else:                       # a hop that starts inside its goal region
            assert r(x0, x0, False)[1] is (job.reward == "ned" and bool(r.goal_test(x0)))
    assert named >= 2


def test_dned_with_a_split_targets_the_region_only_at_the_segments_end(world):
    from mvltl.training.tasks import job_step_limit, segment_reward

    jobs = _jobs(world, "ned", split_length=1.0, lookahead=2)
    split = [j for j in jobs if j.pieces > 1]
    assert split, "no segment longer than 1 m in the tiny world"
    for job in split:
        r = segment_reward(job, job_step_limit(job))
        if job.final_piece:
            assert r.goal_region == (rewards.goal_regions(WORLD, job.segment.goal_label) or None)
        else:       # planner-guided: the piece's last waypoint (documented in docs/experiments.md)
            assert r.goal_region is None and np.allclose(r.goal, job.segment.waypoints[-1])


# ----------------------------------------------------------------------------- G-RRT*

def test_grrt_tube_runs_over_the_whole_lasso(world):
    from mvltl.envs import lasso_segment
    from mvltl.training.tasks import job_step_limit, segment_reward

    from mvltl.pieces import resample_path

    _, plan, _ = world
    (job,) = _jobs(world, "g-rrt", split_length=0.0, lookahead=0, tube_spacing=0.0)    # the plan's own waypoints
    r = segment_reward(job, job_step_limit(job))
    lasso = lasso_segment(plan)
    assert r.dist[0] == pytest.approx(lasso.length) and r.dist[0] == pytest.approx(sum(s.length for s in plan.segments))
    for seg in plan.segments:       # every segment's goal point is a ball of the one tube
        assert np.min(np.linalg.norm(r.waypoints - seg.waypoints[-1], axis=1)) < 1e-9
    # by default the same even tube as the pieces' (the planner's step apart)
    (even_job,) = _jobs(world, "g-rrt", split_length=0.0, lookahead=0)
    even = segment_reward(even_job, job_step_limit(even_job))
    assert np.allclose(even.waypoints, resample_path(lasso.waypoints, even_job.tube_spacing))
    steps = np.linalg.norm(np.diff(even.waypoints, axis=0), axis=1)
    assert steps.max() <= even_job.tube_spacing + 1e-9 and even.r_minus == -even.N * even.r_plus
    # following the path pays r+ beyond the first segment's goal too, and the lasso's end is the goal
    r.reset(lasso.waypoints[0])
    paid = [r(a, b, False) for a, b in zip(lasso.waypoints, lasso.waypoints[1:])]
    first_end = int(np.argmin(np.linalg.norm(lasso.waypoints - plan.segments[0].waypoints[-1], axis=1)))
    assert sum(p == (r.r_plus, False) for p in paid[first_end:-1]) >= 2
    assert paid[-1] == (r.r_plus_plus, True)


# ----------------------------------------------------------------------------- TL

def test_tl_reward_and_warmup_follow_the_automaton(world):
    from mvltl import envs
    from mvltl.training.tasks import job_step_limit, make_eval_env, segment_reward

    _, plan, _ = world
    (job,) = _jobs(world, "tl", split_length=0.0, lookahead=0)
    r = segment_reward(job, job_step_limit(job))
    assert isinstance(r, rewards.TlReward) and r.num_states == plan.automaton.num_states
    g1, g2 = WORLD["regions"]["g1"], WORLD["regions"]["g2"]
    start = np.asarray(WORLD["start"], float)
    r.reset(start)
    # φ1,fin: the first progress region is g1 (nothing of the plan: its nearest point)
    assert np.allclose(r.targets(1)[0], rewards.nearest_in_shape(g1, start))
    inside_g1 = np.asarray(g1["center"], float)
    q0 = r.q
    r(start, inside_g1, False)                 # reads L(start): no g1 yet
    assert r.q == q0
    reward, _ = r(inside_g1, inside_g1, False)  # reads g1: the automaton moves on, progress is paid
    assert r.q != q0 and reward > 0
    assert np.allclose(r.targets(1)[0], rewards.nearest_in_shape(g2, inside_g1))   # then g2
    # the warm-up prior steers toward that region, not at random
    env = make_eval_env(job)
    try:
        env.reset(seed=0, options={"x0": start, "heading": math.pi / 2, "v": 0.0, "omega": 0.0})
        a, b = env.heuristic_action(), env.heuristic_action()
        assert np.array_equal(a, b)
        d = rewards.nearest_in_shape(g1, start) - start
        assert abs(math.atan2(d[1], d[0]) - math.pi / 2) < 0.6 and a[0] > 0.5   # drive ahead, toward g1
        assert isinstance(env.unwrapped, envs.env_class("car"))
    finally:
        env.close()


# ----------------------------------------------------------------------------- n-bar

#: docs/experiments.md, "Theorem 1's n̄": a straight 2.5 m piece with 11 waypoints (N = 10),
#: gamma 0.99, r+ = 1, r++ = 1.1 x the terminal-goal bound; SAC sees r+ x 10 / r++.
DOCUMENTED = {("car", "nominal"): (25, 13.5, 0.74), ("car", "step-limit"): (175, 61.1, 0.16),
              ("drone", "nominal"): (75, 22.4, 0.45), ("drone", "step-limit"): (325, 275.7, 0.036)}


@pytest.mark.parametrize("robot,choice", list(DOCUMENTED))
def test_n_bar_choice_gives_the_documented_r_plus_plus(robot, choice):
    from mvltl.envs import env_class

    seg = _segment([[0.25 * k, 1.0] for k in range(11)])
    cls = env_class(robot)
    n_bar = cls.nominal_steps_for(seg.length) if choice == "nominal" else cls.step_limit_for(seg.length)
    r = rewards.TubeReward(seg, n_bar=n_bar)
    n, r_pp, scaled = DOCUMENTED[(robot, choice)]
    assert (r.N, r.n_bar) == (10, n)
    assert r.r_plus_plus == pytest.approx(r_pp, abs=0.05)
    assert 10.0 * r.r_plus / r.r_plus_plus == pytest.approx(scaled, abs=0.005)
    assert r.theorem1_holds


def test_jobs_use_the_configured_n_bar(world):
    from mvltl.envs import env_class
    from mvltl.training.tasks import job_step_limit, segment_reward, theorem1_steps

    for reward in ("tube", "g-rrt"):
        nominal = _jobs(world, reward, split_length=0.0, n_bar="nominal")
        limit = _jobs(world, reward, split_length=0.0, n_bar="step-limit")
        for a, b in zip(nominal, limit):
            ra, rb = segment_reward(a, job_step_limit(a)), segment_reward(b, job_step_limit(b))
            assert ra.n_bar == theorem1_steps(a, job_step_limit(a)) == env_class("car").nominal_steps_for(a.segment.length)
            assert rb.n_bar == job_step_limit(b) > 2 * ra.n_bar
            assert ra.r_plus_plus < rb.r_plus_plus        # a shorter n-bar: r+ weighs more against r++


def test_n_bar_choice_is_validated():
    from mvltl.training.config import TrainConfig

    with pytest.raises(ValueError, match="n_bar"):
        TrainConfig(n_bar="forever")
    with pytest.raises(ValueError, match="n_bar"):
        Protocol(n_bar="forever")


# ----------------------------------------------------------------------------- equal steps

@pytest.mark.parametrize("protocol", [Protocol(), Protocol(split_length=1.0, lookahead=2, n_bar="step-limit")],
                         ids=["paper", "split1"])
def test_every_method_gets_the_same_total_steps(world, protocol):
    from mvltl import experiments
    from mvltl.experiments.runs import Run

    scen, plan, root = world
    budget = experiments.budget("tiny")
    totals, folders = {}, set()
    for method in experiments.METHODS:
        run = Run.for_budget(scen, "sealed", method, 0, budget, protocol)
        _, _, jobs = run.jobs(root)
        totals[method] = sum(j.train_config.steps for j in jobs)
        for j in jobs:
            assert (j.train_config.split_length, j.train_config.lookahead, j.train_config.n_bar) == \
                (protocol.split_length, protocol.lookahead, protocol.n_bar)
        folders.add(run.folder(root))
    pieces = len(Run.for_budget(scen, "sealed", "D-RRT*", 0, budget, protocol).jobs(root)[2])
    moves = sum(not mvltl.pieces.is_hop(plan, s) for s in plan.segments)     # hops have no policy
    if protocol.split_length:
        assert pieces > moves, "the split protocol should cut some segment"
    else:
        assert pieces == moves
    assert len(set(totals.values())) == 1, f"unequal total steps: {totals}"
    assert totals["D-RRT*"] == budget.steps * pieces
    assert len(folders) == len(experiments.METHODS) and all(protocol.tag in str(f) for f in folders)


# ----------------------------------------------------------------------------- the command

def test_experiment_command_takes_the_protocol_options():
    from mvltl import cli
    from mvltl.cli_experiment import _budget, _protocol

    args = cli.build_parser().parse_args(
        ["experiment", "learning-curves", "--budget", "tiny", "--protocol", "pieces", "--n-bar", "step-limit",
         "--lookahead", "0", "--methods", "D-RRT*,NED"])
    assert _protocol(args) == Protocol(split_length=2.5, lookahead=0, n_bar="step-limit")
    assert _budget(args).methods == ("D-RRT*", "NED")
    args = cli.build_parser().parse_args(["experiment", "all", "--budget", "tiny"])
    assert _protocol(args) == Protocol() and _protocol(args).file_suffix == ""
    with pytest.raises(ValueError, match="unknown method"):
        _budget(cli.build_parser().parse_args(["experiment", "efficiency", "--methods", "PPO"]))
