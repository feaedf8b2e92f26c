"""PyBullet environments (python/mvltl/envs): checker, plan tracking, collisions, action checks."""
from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env  # gymnasium and pybullet are required dependencies

import mvltl
from mvltl import envs, rewards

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


def test_nonconvex_polygon_is_exact():
    spec = {"dimension": 2, "bounds": [[0, 4], [0, 4]], "robot": {"radius": 0.1}, "start": [0.5, 0.5],
            "obstacles": [{"type": "polygon", "vertices": [[1, 1], [3, 1], [3, 3], [2.5, 3], [2.5, 1.5],
                                                            [1.5, 1.5], [1.5, 3], [1, 3]]}],
            "regions": {}}
    seg = type("S", (), {"waypoints": np.array([[0.5, 0.5], [2.0, 2.5]]),
                         "cost_to_go": np.array([2.2, 0.0]), "index": 0, "length": 2.2})()
    env = envs.make("car", spec, seg)
    assert len(env.world.obstacle_ids) > 1      # ear-clipped
    assert not env._collides_at([2.0, 2.5])     # inside the notch: free
    assert env._collides_at([1.25, 2.5])        # in the left arm
    env.close()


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
