"""PyBullet environments (python/mvltl/envs): checker, plan tracking, collisions, action checks."""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env  # gymnasium and pybullet are required dependencies

import mvltl
from mvltl import envs, rewards
from mvltl.planning import Segment

ROOT = Path(__file__).resolve().parents[2]
CAR_SPEC = ROOT / "examples" / "car_phi1_feasible.yaml"
DRONE_SPEC = ROOT / "examples" / "drone_phi1.yaml"


@pytest.fixture(scope="module")
def car_plan():
    # 5 cm of clearance: edges of a plain plan may clear obstacles by millimetres, less than
    # the scripted tracker's 2 cm tolerance (as mvltl demo plans with clearance for policies).
    spec = mvltl.load_spec(CAR_SPEC)
    return spec, mvltl.plan(spec, seed=0, iterations=2000, clearance=0.05)


@pytest.fixture(scope="module")
def drone_plan():
    spec = mvltl.load_spec(DRONE_SPEC)
    return spec, mvltl.plan(spec, seed=0, iterations=2000, clearance=0.05)  # as car_plan


def _check(env):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings count as failures, except:
        warnings.filterwarnings("ignore", message=".*not having a spec.*")  # envs.make is not gym.make
        check_env(env, skip_render_check=False)


def test_check_env_car(car_plan):
    spec, plan = car_plan
    env = envs.make("car", spec, plan.segments[0], render_mode="rgb_array")
    _check(env)
    env.close()


def test_check_env_drone(drone_plan):
    spec, plan = drone_plan
    env = envs.make("drone", spec, plan.segments[0], render_mode="rgb_array")
    _check(env)
    env.close()


def _tracker(env, tol=0.02, etol=0.03):
    """Turn-then-drive tracking of the segment's polyline (uses the env's true state; test only).
    The plans' edges clear obstacles by little, so corner-cutting pursuit would not do."""
    w = env.waypoints
    j = 1 if len(w) > 1 else 0

    def act():
        nonlocal j
        x = env.pos
        while j < len(w) - 1 and np.linalg.norm(w[j] - x) < tol:
            j += 1
        d = w[j] - x
        e = math.atan2(d[1], d[0]) - env.theta
        e = (e + math.pi) % (2 * math.pi) - math.pi
        v = min(0.6, 2.0 * float(np.linalg.norm(d))) if abs(e) < etol else 0.0
        return np.array([v, np.clip(1.5 * e, -1, 1)], np.float32)

    return act


def test_car_follows_plan_segments(car_plan):
    """Every segment (prefix and suffix) of a planner's plan is drivable in the env to its goal."""
    spec, plan = car_plan
    assert [s for s in plan.segments if s.part == "prefix"]
    for seg in plan.segments:
        env = envs.make("car", spec, seg, pos_noise=0.0, vel_scale=0.0, heading_noise=0.0)
        env.reset(seed=seg.index)
        act = _tracker(env)
        info = {}
        for _ in range(env.max_steps):
            _, r, term, trunc, info = env.step(act())
            if term or trunc:
                break
        assert info["reached"] and not info["collided"], (seg.index, info)
        assert r == env.reward.r_plus_plus
        env.close()


def test_car_collision_terminates(car_plan):
    spec, plan = car_plan
    env = envs.make("car", spec, plan.segments[0], pos_noise=0.0)
    # the box obstacle min [1.85, 3.57] max [2.95, 4.52]: start left of it, facing +x
    env.reset(seed=0, options={"x0": [1.3, 4.0], "heading": 0.0, "v": 0.0, "omega": 0.0})
    for k in range(100):
        _, r, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        if term:
            break
    assert term and info["collided"] and not info["reached"]
    assert r == env.reward.r_minus
    # detected within one control period of first contact (x + r crosses the face at 1.85)
    assert 1.85 - 0.2 < info["x"][0] <= 1.85 - 0.2 + 1.0 * 0.1 + 1e-9
    env.close()


def test_car_bounds_are_collision(car_plan):
    spec, plan = car_plan
    env = envs.make("car", spec, plan.segments[0])
    env.reset(seed=0, options={"x0": [1.0, 0.5], "heading": -math.pi / 2, "v": 0.0, "omega": 0.0})
    for _ in range(50):
        _, r, term, _, info = env.step(np.array([1.0, 0.0]))
        if term:
            break
    assert term and info["collided"] and info["x"][1] - 0.2 < 0.0
    env.close()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite_action_rejected(car_plan, drone_plan, bad):
    for robot, (spec, plan), n in (("car", car_plan, 2), ("drone", drone_plan, 4)):
        env = envs.make(robot, spec, plan.segments[0])
        env.reset(seed=0)
        a = np.zeros(n, np.float32)
        a[-1] = bad
        with pytest.raises(ValueError, match="action"):
            env.step(a)
        env.close()


def test_seeding_reproducible(car_plan):
    spec, plan = car_plan
    env = envs.make("car", spec, plan.segments[0])
    o1, _ = env.reset(seed=123)
    o2, _ = env.reset(seed=123)
    o3, _ = env.reset(seed=124)
    np.testing.assert_array_equal(o1, o2)
    assert not np.array_equal(o1, o3)
    env.close()


def test_drone_hovers_and_tracks_velocity(drone_plan):
    spec, plan = drone_plan
    env = envs.make("drone", spec, plan.segments[0], pos_noise=0.0, vel_scale=0.0)
    env.reset(seed=0, options={"x0": [1.0, 2.0, 1.0]})
    for _ in range(60):  # 2 s of hover
        _, _, term, _, info = env.step(np.zeros(4))
        assert not term
    assert np.linalg.norm(info["x"] - [1.0, 2.0, 1.0]) < 0.05
    for _ in range(45):  # 1.5 s at +x 0.5 m/s
        _, _, term, _, info = env.step(np.array([0.5, 0, 0, 0]))
        assert not term
    assert abs(env.vel[0] - 0.5) < 0.1 and abs(env.vel[2]) < 0.1
    env.close()


def test_drone_follows_plan_segments(drone_plan):
    """Velocity commands toward the next waypoint fly every segment of a 3D plan to its goal."""
    spec, plan = drone_plan
    for seg in plan.segments:
        env = envs.make("drone", spec, seg, pos_noise=0.0, vel_scale=0.0, heading_noise=0.0)
        env.reset(seed=seg.index)
        w = env.waypoints
        j = 1 if len(w) > 1 else 0
        info = {}
        for _ in range(env.max_steps):
            while j < len(w) - 1 and np.linalg.norm(w[j] - env.p) < 0.1:
                j += 1
            d = w[j] - env.p
            n = max(float(np.linalg.norm(d)), 1e-9)
            vd = d / n * min(0.5, 2.0 * n)
            _, r, term, trunc, info = env.step(np.clip([vd[0], vd[1], vd[2] / 0.5, 0.0], -1, 1))
            if term or trunc:
                break
        assert info["reached"] and not info["collided"], (seg.index, info)
        env.close()


def _reference_drone_control(env, v_d, r_d, yaw_d):
    """The drone's controller as first written, in NumPy (the env's runs on floats)."""
    from mvltl.envs import drone as d

    R = env.R
    acc = d.KV * (v_d - env.vel)
    na = float(np.linalg.norm(acc))
    if na > d.A_MAX:
        acc *= d.A_MAX / na
    F = d.MASS * (acc + np.array([0.0, 0.0, d.G]))
    fxy = math.hypot(F[0], F[1])
    lim = max(F[2], 0.1 * d.MASS * d.G) * math.tan(d.TILT_MAX)
    if fxy > lim:
        F[0] *= lim / fxy
        F[1] *= lim / fxy
    F[2] = max(F[2], 0.1 * d.MASS * d.G)
    b3d = F / np.linalg.norm(F)
    yaw = math.atan2(R[1, 0], R[0, 0])
    yaw_d = yaw + max(-0.5, min(0.5, d._wrap(yaw_d + r_d * d.PHYS_DT - yaw)))
    b1c = np.array([math.cos(yaw_d), math.sin(yaw_d), 0.0])
    b2d = np.cross(b3d, b1c)
    b2d /= np.linalg.norm(b2d)
    Rd = np.column_stack([np.cross(b2d, b3d), b2d, b3d])
    E = Rd.T @ R - R.T @ Rd
    e_r = 0.5 * np.array([E[2, 1], E[0, 2], E[1, 0]])
    w = env.w_body
    e_w = w - np.array([0.0, 0.0, r_d])
    tau = -d.K_R * e_r - d.K_W * e_w + np.cross(w, d.INERTIA * w)
    T = float(F @ R[:, 2])
    f = d._ALLOC_INV @ np.array([T, tau[0], tau[1], tau[2]])
    return np.clip(f, 0.0, d.F_MAX), yaw_d


def test_drone_controller_equals_its_numpy_form(drone_plan):
    """The float controller gives the NumPy controller's rotor thrusts and yaw setpoint over
    random attitudes, velocities, body rates and commands (tilted, saturated, upside down)."""
    spec, plan = drone_plan
    env = envs.make("drone", spec, plan.segments[0])
    rng = np.random.default_rng(5)
    for _ in range(300):
        q = rng.normal(size=4)
        env.reset(seed=int(rng.integers(1000)), options={"orientation": list(q / np.linalg.norm(q)),
                                                         "v": list(rng.uniform(-3, 3, 3)),
                                                         "omega": list(rng.uniform(-8, 8, 3)),
                                                         "yaw": float(rng.uniform(-4, 4))})
        v_d, r_d, yaw_d = rng.uniform(-1.5, 1.5, 3), float(rng.uniform(-2, 2)), env.yaw_d
        want, want_yaw = _reference_drone_control(env, v_d, r_d, yaw_d)
        got = env._control(v_d, r_d)
        assert np.allclose(got, want, rtol=1e-9, atol=1e-12) and math.isclose(env.yaw_d, want_yaw, abs_tol=1e-12)
    env.close()


def test_drone_floor_is_collision(drone_plan):
    spec, plan = drone_plan
    env = envs.make("drone", spec, plan.segments[0], pos_noise=0.0, vel_scale=0.0)
    env.reset(seed=0, options={"x0": [1.0, 2.0, 0.5]})
    for _ in range(200):
        _, r, term, _, info = env.step(np.array([0, 0, -1.0, 0]))
        if term:
            break
    assert term and info["collided"]
    env.close()


def test_render_and_save(tmp_path, car_plan, drone_plan):
    for robot, (spec, plan) in (("car", car_plan), ("drone", drone_plan)):
        env = envs.make(robot, spec, plan.segments[0], render_mode="rgb_array", render_size=(96, 80))
        env.reset(seed=0)
        frames = [env.render()]
        for _ in range(3):
            env.step(env.action_space.sample())
            frames.append(env.render())
        assert frames[0].shape == (80, 96, 3) and frames[0].dtype == np.uint8
        assert frames[0].std() > 0
        assert envs.save_rollout(frames, tmp_path / f"{robot}.gif").stat().st_size > 0
        assert envs.save_rollout(frames, tmp_path / f"{robot}.png").stat().st_size > 0
        env.close()


def test_a_nonconvex_polygon_is_refused_as_the_spec_loader_refuses_it():
    """(The envs once ear-clipped polygons that no spec could hold; a prism is its convex hull.)"""
    spec = {"dimension": 2, "bounds": [[0, 4], [0, 4]], "robot": {"radius": 0.1}, "start": [0.5, 0.5],
            "obstacles": [{"type": "polygon", "vertices": [[1, 1], [3, 1], [3, 3], [2.5, 3], [2.5, 1.5],
                                                            [1.5, 1.5], [1.5, 3], [1, 3]]}],
            "regions": {}}
    seg = type("S", (), {"waypoints": np.array([[0.5, 0.5], [2.0, 2.5]]),
                         "cost_to_go": np.array([2.2, 0.0]), "index": 0, "length": 2.2})()
    with pytest.raises(ValueError, match="is not convex"):
        envs.make("car", spec, seg)
    with pytest.raises(mvltl.SpecError, match="not convex"):
        mvltl.parse_spec(json.dumps(dict(spec, task="F o")), "nonconvex.json")


@pytest.mark.parametrize("baseline", ["tl", "grrt"])
def test_whole_task_baselines_run_in_the_env(car_plan, baseline):
    """The TL and G-RRT* rewards drive one episode over the whole lasso: the env checker
    passes, and tracking the lasso reaches acceptance (TL) or the lap's end (G-RRT*) with the
    plan's own violation."""
    spec, plan = car_plan
    segment = envs.lasso_segment(plan)
    if baseline == "tl":
        reward = rewards.TlReward(plan, rewards.labeler_from_spec(spec))
    else:
        reward = rewards.GrrtReward(plan)
    # The test's turn-then-drive tracker stops to turn at every waypoint: slower than the
    # step limit derived from the path length assumes, hence an explicit limit.
    env = envs.make("car", spec, segment, reward=reward, pos_noise=0.0, vel_scale=0.0, heading_noise=0.0,
                    max_steps=6000)
    _check(env)
    env.reset(seed=0)
    act = _tracker(env)
    info = {}
    for _ in range(env.max_steps):
        _, _, term, trunc, info = env.step(act())
        if term or trunc:
            break
    assert not info["collided"], info
    if baseline == "tl":
        assert reward.accepting_visits >= 1
        # The monitor's run on the driven path violates no more than the plan said (the
        # plan may be suboptimal within its budget; the monitor picks its own run).
        assert reward.total_violation <= plan.violation["total"]
    else:
        assert info["reached"]
    env.close()


# ---------------------------------------------------------------- dynamics, residual, starts along

def _open_segment(dim: int):
    """A straight 6 m segment through empty space (the dynamics' effects alone)."""
    from mvltl.planning import Segment

    w = np.c_[np.linspace(1.0, 7.0, 13), np.full(13, 5.0)] if dim == 2 else \
        np.c_[np.linspace(1.0, 7.0, 13), np.full(13, 5.0), np.full(13, 2.0)]
    c = np.linspace(6.0, 0.0, 13)
    return Segment(0, "prefix", 0, 1, "", (), w, c, 0)


OPEN_2D = {"dimension": 2, "bounds": [[0, 10], [0, 10]], "robot": {"radius": 0.2}, "start": [1, 5],
           "obstacles": [], "regions": {}, "task": "G !o"}
OPEN_3D = {"dimension": 3, "bounds": [[0, 10], [0, 10], [0, 4]], "robot": {"radius": 0.15}, "start": [1, 5, 2],
           "obstacles": [], "regions": {}, "task": "G !o"}


def _roll(env, action, steps, options=None):
    env.reset(seed=0, options=options)
    xs = []
    for _ in range(steps):
        _, _, term, trunc, info = env.step(np.asarray(action, np.float32))
        xs.append(info["x"])
        if term or trunc:
            break
    return np.asarray(xs)


def test_car_dynamics_change_what_they_claim():
    from mvltl.envs.dynamics import dynamics_for

    seg = _open_segment(2)
    still = dict(x0=[1.0, 5.0], heading=0.0, v=0.0, omega=0.0)
    nominal = envs.make("car", OPEN_2D, seg)
    straight = _roll(nominal, [1.0, 0.0], 30, still)
    assert abs(straight[-1, 1] - 5.0) < 1e-9                      # nominal: straight ahead
    # a steering bias turns a car that is told to go straight (left for a positive bias)
    biased = envs.make("car", OPEN_2D, seg, dynamics={"steering_bias": 0.5})
    turned = _roll(biased, [1.0, 0.0], 30, still)
    assert turned[-1, 1] > 5.3
    # traction: the wheels deliver that share of the speed
    slow = envs.make("car", OPEN_2D, seg, dynamics={"traction": 0.5})
    assert math.isclose(np.linalg.norm(_roll(slow, [1.0, 0.0], 30, still)[-1] - [1, 5]),
                        0.5 * np.linalg.norm(straight[-1] - [1, 5]), rel_tol=1e-6)
    # lag: slower actuators, less distance in the first second from standing
    lagged = envs.make("car", OPEN_2D, seg, dynamics={"lag": 4.0})
    assert _roll(lagged, [1.0, 0.0], 10, still)[-1, 0] < _roll(nominal, [1.0, 0.0], 10, still)[-1, 0] - 0.2
    # slip: in a left turn the car slides outward (to the right of the nominal arc)
    slippy = envs.make("car", OPEN_2D, seg, dynamics={"slip": 0.3})
    arc_nominal, arc_slip = _roll(nominal, [0.5, 0.5], 10, still), _roll(slippy, [0.5, 0.5], 10, still)
    assert arc_slip[-1, 1] < arc_nominal[-1, 1] - 0.02
    # the observation reports the measured turn rate
    obs, *_ = biased.step(np.zeros(2, np.float32))
    assert math.isclose(obs[5], (biased.omega + 0.5) / 2.0, rel_tol=1e-5)
    for env in (nominal, biased, slow, lagged, slippy):
        env.close()
    assert dynamics_for("car", "perturbed").steering_bias != 0
    with pytest.raises(ValueError, match="steering_bias"):
        dynamics_for("car", {"steering_bias": "a lot"})
    with pytest.raises(ValueError, match="unknown key.*mass"):
        dynamics_for("car", {"mass": 2})
    with pytest.raises(ValueError, match="traction"):
        dynamics_for("car", {"traction": 0})


def test_drone_dynamics_change_what_they_claim():
    seg = _open_segment(3)
    hover = dict(x0=[5.0, 5.0, 2.0], v=[0, 0, 0], omega=[0, 0, 0], yaw=0.0, orientation=[0, 0, 0, 1])
    nominal = envs.make("drone", OPEN_3D, seg)
    held = _roll(nominal, [0, 0, 0, 0], 60, hover)
    assert np.linalg.norm(held[-1] - [5, 5, 2]) < 0.05                      # nominal: it hovers
    heavy = envs.make("drone", OPEN_3D, seg, dynamics={"mass": 1.15})
    sunk = _roll(heavy, [0, 0, 0, 0], 90, hover)                            # 3 s
    assert 5.0 * (2.0 - sunk[-1, 2]) / 3.0 > 0.25                           # sinks (steady 9.81 * 0.15 / 4 m/s)
    windy = envs.make("drone", OPEN_3D, seg, dynamics={"drag": 1.0, "wind": [1.0, 0.0, 0.0]})
    blown = _roll(windy, [0, 0, 0, 0], 90, hover)
    assert blown[-1, 0] - 5.0 > 0.3 and abs(blown[-1, 1] - 5.0) < 0.05      # pushed downwind
    turned = envs.make("drone", OPEN_3D, seg, dynamics={"heading_bias": math.pi / 2})
    flown = _roll(turned, [1.0, 0, 0, 0], 60, hover)                        # told +x, flies +y
    assert flown[-1, 1] - 5.0 > 0.8 and abs(flown[-1, 0] - 5.0) < 0.1
    for env in (nominal, heavy, windy, turned):
        env.close()


def test_residual_env_at_zero_action_is_the_prior(car_plan):
    spec, plan = car_plan
    seg = plan.segments[0]
    reward = lambda: rewards.TubeReward(seg)  # noqa: E731
    prior_env = envs.make("car", spec, seg, reward=reward(), lookahead=2)
    residual = envs.make("car", spec, seg, reward=reward(), lookahead=2, residual=True)
    prior_env.reset(seed=3)
    obs, _ = residual.reset(seed=3)
    assert obs.shape[0] == prior_env.observation_space.shape[0] + 2       # the prior's action is observed
    for _ in range(40):
        a = prior_env.prior_action()
        assert np.allclose(obs[10:12], a)     # state (6), two lookahead targets (4), the prior (2)
        o1, r1, t1, tr1, i1 = prior_env.step(a)
        obs, r2, t2, tr2, i2 = residual.step(np.zeros(2, np.float32))
        assert np.allclose(i1["x"], i2["x"]) and r1 == r2 and (t1, tr1) == (t2, tr2)
        if t1 or tr1:
            break
    # a correction moves it within residual_scale of the prior
    scaled = envs.make("car", spec, seg, reward=reward(), lookahead=2, residual=True, residual_scale=0.25)
    scaled.reset(seed=3)
    p = scaled.prior_action()
    before = (scaled.v, scaled.omega)
    scaled.step(np.array([-1.0, 1.0], np.float32))
    cmd = np.clip(p + 0.25 * np.array([-1.0, 1.0]), -1, 1)
    # first-order lag toward the command: the state moved toward cmd * (V_MAX, W_MAX)
    assert (scaled.v - before[0]) * (cmd[0] * 1.0 - before[0]) >= 0
    for env in (prior_env, residual, scaled):
        env.close()


@pytest.mark.parametrize("robot", ["car", "drone"])
def test_starts_along_the_path_stay_free_in_their_segment_and_move_along_it(car_plan, drone_plan, robot):
    spec, plan = car_plan if robot == "car" else drone_plan
    seg = max(plan.segments, key=lambda s: s.length)
    env = envs.make(robot, spec, seg, start_along=1.0)
    w = np.asarray(seg.waypoints)
    a, b = w[:-1], w[1:]
    n_along = 0
    for k in range(40):
        obs, info = env.reset(seed=k)
        x = info["x"]
        n_along += info["along"]
        assert not env.world.out_of_bounds(x) and not env._collides_at(x)
        # on the path (within the start noise) and not in its last tenth
        t = np.clip(np.einsum("ij,ij->i", x - a, b - a) / np.maximum(np.einsum("ij,ij->i", b - a, b - a), 1e-12), 0, 1)
        near = np.linalg.norm(a + t[:, None] * (b - a) - x, axis=1)
        j = int(np.argmin(near))
        assert near[j] < 0.25
        assert env.reward.d_min >= 0.05 * seg.length - 2 * env.reward.radius
        # moving along the path's direction there
        d = (b[j] - a[j]) / np.linalg.norm(b[j] - a[j])
        v = np.array([math.cos(env.theta), math.sin(env.theta)]) * env.v if robot == "car" else env.vel
        assert float(np.dot(v[:2] if robot == "car" else v, d[:2] if robot == "car" else d)) > 0.2
        if robot == "car":
            assert env._collides_at(x) is False
    assert n_along >= 38
    # evaluation envs start at the segment's start
    plain = envs.make(robot, spec, seg)
    _, info = plain.reset(seed=0)
    assert np.linalg.norm(info["x"] - w[0]) < 0.3 and not info["along"]
    env.close()
    plain.close()


@pytest.mark.parametrize("dim", [2, 3])
def test_many_boxes_are_merged_into_compound_bodies_with_the_same_contacts(dim, monkeypatch):
    """A map's thousands of boxes load as compound bodies of COMPOUND_CHILDREN boxes (PyBullet
    drops children beyond that silently): a probe ball touches an obstacle in the merged world
    exactly where it does in the world of one body per box, and where the C++ geometry says."""
    import pybullet as p

    from mvltl import _core
    from mvltl.envs import world as world_mod

    rng = np.random.default_rng(dim)
    n = 300
    lo = rng.uniform(0.0, 9.5, (n, dim))
    hi = lo + rng.uniform(0.05, 0.4, (n, dim))
    spec = {"dimension": dim, "bounds": [[0, 10]] * dim, "robot": {"radius": 0.1}, "start": [0.05] * dim,
            "obstacles": [{"type": "box", "min": a.tolist(), "max": b.tolist()} for a, b in zip(lo, hi)],
            "regions": {}, "task": "G !o"}
    merged = world_mod.World(spec)
    assert len(merged.obstacle_ids) == -(-n // world_mod.COMPOUND_CHILDREN)
    monkeypatch.setattr(world_mod, "MERGE_BOXES_ABOVE", 10 ** 9)
    single = world_mod.World(spec)
    assert len(single.obstacle_ids) == n
    boxes = [_core.parse_shape(json.dumps(o), dim) for o in spec["obstacles"]]
    radius, z = 0.05, world_mod.PLANE_Z_2D
    probes = np.concatenate([(lo + hi) / 2, rng.uniform(0.0, 10.0, (400, dim))])
    for w in (merged, single):
        ball = p.createCollisionShape(p.GEOM_SPHERE, radius=radius, physicsClientId=w.client)
        w.probe = p.createMultiBody(1.0, ball, -1, basePosition=[0, 0, -5], physicsClientId=w.client)
    agree = 0
    for x in probes:
        at = list(x) + ([z] if dim == 2 else [])
        truth = min(b.distance(list(x)) for b in boxes) < radius - 1e-3
        far = min(b.distance(list(x)) for b in boxes) > radius + 1e-3
        seen = []
        for w in (merged, single):
            p.resetBasePositionAndOrientation(w.probe, at, [0, 0, 0, 1], physicsClientId=w.client)
            p.performCollisionDetection(physicsClientId=w.client)
            seen.append(w.in_contact(w.probe))
        assert seen[0] == seen[1], x
        if truth or far:                     # (within 1 mm of a surface either answer is fine)
            assert seen[0] == truth, x
            agree += 1
    assert agree > 0.9 * len(probes)


def _sensing_world(dim: int) -> dict:
    """A 6 m workspace with one wall whose face is at x = 3 (the robot starts at x = 2)."""
    return {"dimension": dim, "bounds": [[0, 6]] * dim, "robot": {"radius": 0.1}, "start": [2.0] * dim,
            "obstacles": [{"type": "box", "min": [3.0] + [0.5] * (dim - 1), "max": [3.5] + [5.5] * (dim - 1)}],
            "regions": {"g": {"type": "sphere", "center": [1.0] * dim, "radius": 0.3}}, "task": "F g"}


def test_ray_ranges_read_the_distance_to_a_wall_and_to_the_bounds():
    """A car at (2, 2) facing +x with 8 rays: straight ahead the wall face 1 m away, behind the
    bound 2 m away; turned to face +y, the ray ahead sees the bound 4 m away (beyond 3 m: 1.0)
    and the ray to its right the wall. Regions are not seen."""
    from mvltl.envs.world import ray_directions

    spec = _sensing_world(2)
    seg = Segment(index=0, part="prefix", q=0, q_next=1, goal="g", goal_label=("g",),
                                 waypoints=np.array([[2.0, 2.0], [1.0, 1.0]]), cost_to_go=np.array([1.414, 0.0]),
                                 violation=0)
    env = envs.make("car", spec, seg, rays=8, ray_range=3.0, pos_noise=0.0, heading_noise=0.0)
    layout = {part["name"]: part for part in env.observation_layout()}
    assert layout["ranges"]["size"] == 8 and env.observation_space.shape[0] == sum(p["size"] for p in layout.values())
    obs, _ = env.reset(seed=0, options={"x0": [2.0, 2.0]})
    for heading, ahead, behind, right in ((0.0, 1.0, 2.0, 2.0), (math.pi / 2, 3.0, 2.0, 1.0)):
        env.unwrapped.theta = heading
        ranges = env.unwrapped._range_obs() * 3.0
        # ray k points at angle 2 pi k / 8 from the heading: 0 ahead, 4 behind, 6 to the right
        assert ranges[0] == pytest.approx(ahead, abs=1e-3) and ranges[4] == pytest.approx(behind, abs=1e-3)
        assert ranges[6] == pytest.approx(right, abs=1e-3)
    o = env.unwrapped._obs()
    first = layout["ranges"]["first"]
    assert np.allclose(o[first:first + 8] * 3.0, env.unwrapped._range_obs() * 3.0)
    assert np.allclose(np.linalg.norm(ray_directions(16, 3), axis=1), 1.0)
    env.close()


def test_ray_ranges_match_the_geometry_in_3d():
    """Every ray of a quadrotor at (2, 2, 2) equals the distance along it to the wall's face or a
    bound, whichever comes first, computed analytically (slab test)."""
    from mvltl.envs.world import ray_directions

    spec = _sensing_world(3)
    seg = Segment(index=0, part="prefix", q=0, q_next=1, goal="g", goal_label=("g",),
                                 waypoints=np.array([[2.0] * 3, [1.0] * 3]), cost_to_go=np.array([1.732, 0.0]),
                                 violation=0)
    env = envs.make("drone", spec, seg, rays=32, ray_range=5.0, pos_noise=0.0)
    env.reset(seed=0, options={"x0": [2.0, 2.0, 2.0]})
    x = np.array(env.unwrapped._x)
    lo, hi = np.array([3.0, 0.5, 0.5]), np.array([3.5, 5.5, 5.5])
    for d, r in zip(ray_directions(32, 3), env.unwrapped._range_obs() * 5.0):
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (lo - x) / d, (hi - x) / d
            enter, leave = np.nanmax(np.minimum(t1, t2)), np.nanmin(np.maximum(t1, t2))
            exits = np.where(d > 0, (6.0 - x) / d, np.where(d < 0, -x / d, np.inf)).min()
        wall = enter if enter <= leave and enter > 0 else np.inf
        assert r == pytest.approx(min(wall, exits, 5.0), abs=2e-3), d
    env.close()


def test_rays_are_checked():
    spec = _sensing_world(2)
    seg = Segment(index=0, part="prefix", q=0, q_next=1, goal="g", goal_label=("g",),
                                 waypoints=np.array([[2.0, 2.0], [1.0, 1.0]]), cost_to_go=np.array([1.414, 0.0]),
                                 violation=0)
    with pytest.raises(ValueError, match="rays must be an integer"):
        envs.make("car", spec, seg, rays=-1)
    with pytest.raises(ValueError, match="ray_range must be a finite length"):
        envs.make("car", spec, seg, rays=4, ray_range=0.05)
