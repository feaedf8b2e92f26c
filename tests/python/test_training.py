"""Training side (python/mvltl/training, chain.py): config checks, segment splitting, a tiny
train -> chain -> monitor run through the process pool and through Ray, kill and resume.

Budgets are tiny (a few thousand steps): these tests check that the pieces connect and that the
bookkeeping is right, not that the policies are good (benchmarks/training.py does that)."""
from __future__ import annotations

import csv
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import torch
import pytest

import mvltl
from mvltl import atomic, pieces
from mvltl.chain import ChainedPolicy, evaluate_chain, summary_line
from mvltl.monitor import TraceMonitor
from mvltl.rewards import labeler_from_spec
from mvltl.training import checkpoint, tasks
from mvltl.training.config import TrainConfig, load_config

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

TINY_SPEC = """
dimension: 2
bounds: [[0, 4], [0, 4]]
robot: {radius: 0.2}
start: [1, 1]
obstacle_label: o
obstacles: []
regions:
  a: {type: sphere, center: [2.6, 1], radius: 0.4}
  b: {type: sphere, center: [2.6, 2.6], radius: 0.4}
task: "G !o & G F (a & F b)"
planner: {step: 0.5, iterations: 1500, seed: 0}
"""

TINY_CONFIG = dict(steps=1200, learning_starts=200, eval_every=600, eval_episodes=2, checkpoint_every=600,
                   batch_size=64, net=[32, 32], target_success=None)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tiny")
    spec_file = folder / "tiny.yaml"
    spec_file.write_text(TINY_SPEC)
    spec = mvltl.load_spec(spec_file)
    plan = mvltl.plan(spec, seed=0)
    assert plan.found and plan.feasible
    assert {s.part for s in plan.segments} == {"prefix", "suffix"}    # laps are exercised
    return spec_file, spec, plan


@pytest.fixture(scope="module")
def trained(tiny, tmp_path_factory):
    """The tiny plan's segments trained once through the local process pool."""
    from mvltl.training import train_plan

    _, spec, plan = tiny
    out = tmp_path_factory.mktemp("trained")
    manifest = train_plan(plan, spec, "car", "tube", TrainConfig(**TINY_CONFIG), out, workers=2, progress=False)
    return out, manifest


# ----------------------------------------------------------------------------- config

def test_config_defaults_validate_and_map_to_sac():
    cfg = TrainConfig()
    kw = cfg.sac_kwargs()
    assert kw["policy_kwargs"] == {"net_arch": list(cfg.net)}
    assert kw["train_freq"] == 1 and kw["gradient_steps"] == 1       # utd 1
    assert TrainConfig(utd=0.5).sac_kwargs()["train_freq"] == 2
    assert TrainConfig(utd=2).sac_kwargs()["gradient_steps"] == 2
    assert (TrainConfig(train_freq=8).sac_kwargs()["train_freq"], TrainConfig(train_freq=8).sac_kwargs()["gradient_steps"]) == (8, 8)
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg
    # the paper's n-bar, and the batch and evaluation period the car demo was measured with
    assert (cfg.n_bar, cfg.batch_size, cfg.eval_every) == ("nominal", 128, 2500)
    sb3 = TrainConfig.sb3_defaults()
    assert sb3.net == (256, 256) and sb3.learning_rate == 3e-4 and sb3.utd == 1


@pytest.mark.parametrize("key, value, message", [
    ("steps", 0, "steps must be an integer >= 1"),
    ("gamma", 1.0, "gamma must be in"),
    ("net", [], "net must list"),
    ("utd", float("nan"), "utd must be a finite number"),
    ("ent_coef", "often", "ent_coef must be"),
    ("reward_scale", -1, "reward_scale must be >= 0"),
    ("target_success", 1.5, "target_success"),
    ("split_length", -1, "split_length"),
    ("ent_coef", float("nan"), "ent_coef must be a finite number"),
    ("ent_coef", "auto_x", "ent_coef must be"),
    ("target_success", "0.5", "target_success must be a number"),
    ("net", "64", "net must be a list"),
    ("plateau_evals", -1, "plateau_evals must be an integer >= 0"),
    ("plateau_success", 0.0, "plateau_success must be in"),
    ("prior_imitation", -5, "prior_imitation must be an integer >= 0"),
    ("critic_warmup", 1.5, "critic_warmup must be an integer >= 0"),
])
def test_config_rejects_bad_values(key, value, message):
    with pytest.raises(ValueError, match=message) as err:
        TrainConfig.from_dict({key: value})
    assert str(err.value).count("training config") == 1


def test_config_file_errors(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("stepz: 10\n")
    with pytest.raises(ValueError, match="unknown key.*stepz"):
        load_config(f)
    f.write_text("steps: [1, 2\n")
    with pytest.raises(ValueError, match="cannot parse"):
        load_config(f)
    f.write_text("steps: 500\nnet: [16]\n")
    cfg = load_config(f, batch_size=32, steps=None)
    assert cfg.steps == 500 and cfg.net == (16,) and cfg.batch_size == 32


# ----------------------------------------------------------------------------- splitting

def test_split_segment_keeps_the_path_and_the_transition(tiny):
    _, _, plan = tiny
    seg = max(plan.segments, key=lambda s: s.length)
    for n in range(1, min(4, len(seg.waypoints) - 1) + 1):
        parts = pieces.split_segment(seg, n)
        assert len(parts) == n
        joined = np.vstack([parts[0].waypoints] + [p.waypoints[1:] for p in parts[1:]])
        assert np.array_equal(joined, seg.waypoints)
        assert math.isclose(sum(p.length for p in parts), seg.length, rel_tol=1e-9)
        for p in parts:
            assert p.cost_to_go[-1] == 0 and len(p.waypoints) >= 2
        assert all(p.q == p.q_next == seg.q and p.goal_label == () for p in parts[:-1])
        assert (parts[-1].q_next, parts[-1].goal_label, parts[-1].violation) == (seg.q_next, seg.goal_label, seg.violation)


def test_jobs_follow_the_chain_order(tiny, tmp_path):
    _, spec, plan = tiny
    jobs = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(split_length=0.8), str(tmp_path))
    keys = [j.key for j in jobs]
    assert keys == sorted(keys) and {j.index for j in jobs} == {s.index for s in plan.segments}
    assert any(j.pieces > 1 for j in jobs)
    assert jobs[0].start_noise == pieces.FIRST_SEGMENT_NOISE
    assert all(j.start_noise > 0 for j in jobs)
    lasso = tasks.jobs_for_plan(plan, spec, "car", "g-rrt", TrainConfig(), str(tmp_path))
    assert [j.index for j in lasso] == [-1]
    with pytest.raises(ValueError, match="segment 99 does not exist"):
        tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(), str(tmp_path), segments=[99])
    with pytest.raises(ValueError, match="unknown reward"):
        tasks.jobs_for_plan(plan, spec, "car", "dense", TrainConfig(), str(tmp_path))
    trivial = mvltl.plan(spec, task="G !o", seed=0)
    with pytest.raises(ValueError, match="no segments"):
        tasks.jobs_for_plan(trivial, spec, "car", "tube", TrainConfig(), str(tmp_path))


def test_jobs_pickle_after_use(tiny, tmp_path):
    import pickle

    _, spec, plan = tiny
    job = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(), str(tmp_path))[-1]
    tasks.segment_reward(job, 100)           # caches the plan and its automaton (C++ objects)
    copy = pickle.loads(pickle.dumps(job))
    assert copy.key == job.key and np.array_equal(copy.segment.waypoints, job.segment.waypoints)


def test_starts_face_the_direction_the_chain_arrives_from(tiny, tmp_path):
    _, spec, plan = tiny
    jobs = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(split_length=0.8, heading_noise=1e-9), str(tmp_path))
    assert jobs[0].start_heading is None
    first_suffix = next(j for j in jobs if j.segment.part == "suffix")
    for before, job in zip(jobs, jobs[1:]):
        if job is first_suffix:      # also reached from the end of each lap: a mean, or None
            continue
        w = pieces.split_segment(plan.segments[before.index], before.pieces)[before.piece].waypoints
        d = w[-1] - w[-2]
        if np.linalg.norm(d) > 1e-6:
            assert math.isclose(job.start_heading, math.atan2(d[1], d[0]), abs_tol=1e-12)
    env = tasks.make_eval_env(jobs[1])
    try:
        for seed in range(10):       # and moving forward, as the chain hands over (arriving_starts)
            env.reset(seed=seed)
            assert abs(env.theta - jobs[1].start_heading) < 1e-6 and 0.5 * 1.0 <= env.v <= 1.0
    finally:
        env.close()
    paper = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(split_length=0.8, heading_noise=1e-9,
                                                                       arriving_starts=False), str(tmp_path))
    env = tasks.make_eval_env(paper[1])
    try:
        assert any(env.reset(seed=seed) and env.v < 0 for seed in range(20))    # the paper's: any velocity
    finally:
        env.close()


def test_final_pieces_end_inside_their_goal_region(tiny):
    _, spec, plan = tiny
    label = labeler_from_spec(spec)
    boundary = next(s for s in plan.segments if s.goal == "a" and len(s.waypoints) > 2)
    # A copy of a segment to region a whose goal node sits exactly on a's boundary.
    w = np.array(boundary.waypoints, float)
    centre = np.array([2.6, 1.0])
    towards = (centre - w[-2]) / np.linalg.norm(centre - w[-2])
    w[-1] = centre - 0.4 * towards
    from mvltl.planning import Segment

    steps = np.linalg.norm(np.diff(w, axis=0), axis=1)
    seg = Segment(boundary.index, boundary.part, boundary.q, boundary.q_next, boundary.goal, boundary.goal_label,
                  w, np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]]), boundary.violation)
    ext = pieces.extend_into_goal(plan, seg, label, "o")
    test = pieces.segment_goal_test(plan, seg, label)
    assert len(ext.waypoints) == len(w) + 1 and test(ext.waypoints[-1]) and "a" in label(ext.waypoints[-1])
    assert np.array_equal(ext.waypoints[:-1], w) and ext.cost_to_go[-1] == 0
    assert math.isclose(ext.length, seg.length + np.linalg.norm(ext.waypoints[-1] - w[-1]))
    hop = Segment(0, "prefix", 0, 0, "", (), np.array([[1.0, 1.0], [1.0, 1.0]]), np.array([0.0, 0.0]), 0)
    assert pieces.extend_into_goal(plan, hop, label) is hop


def test_resampling_spaces_the_tube_evenly_and_keeps_the_ends():
    from mvltl.planning import Segment

    # bunched at both ends, as the planner's paths are where rewiring met a goal
    w = np.array([[0, 0], [0.01, 0], [0.02, 0], [0.03, 0], [1.0, 0], [1.0, 0.5], [1.0, 0.98], [1.0, 0.99],
                  [1.0, 1.0]], float)
    steps = np.linalg.norm(np.diff(w, axis=0), axis=1)
    c = np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]])
    seg = Segment(0, "prefix", 0, 1, "a", ("a",), w, c, 0)
    even = pieces.resample_segment(seg, 0.3)
    gaps = np.linalg.norm(np.diff(even.waypoints, axis=0), axis=1)
    # ceil(2 / 0.3) = 7 equal steps of arc length (the one across the corner is a shorter chord)
    assert len(even.waypoints) == 8 and np.allclose(np.delete(gaps, 3), 2.0 / 7) and gaps[3] < 2.0 / 7
    assert even.waypoints[0].tolist() == [0, 0] and even.waypoints[-1].tolist() == [1, 1]
    # the new points lie on the old path, and cost_to_go is the length left along the new one
    assert all(min(abs(p[1]), abs(p[0] - 1)) < 1e-12 for p in even.waypoints)
    assert np.allclose(even.cost_to_go, np.concatenate([np.cumsum(gaps[::-1])[::-1], [0.0]]))
    assert (even.q, even.q_next, even.goal_label, even.violation) == (seg.q, seg.q_next, seg.goal_label, seg.violation)
    assert pieces.resample_segment(seg, 0) is seg
    assert pieces.resample_path([[1.0, 2.0], [1.0, 2.0]], 0.5).tolist() == [[1.0, 2.0]]
    with pytest.raises(ValueError, match="spacing"):
        pieces.resample_path(w, float("nan"))


def test_on_an_even_tube_crawling_pays_less_than_driving():
    """On the planner's bunched waypoints a policy crawling through the bunch collected more r+
    than one driving the whole segment; on the resampled tube every metre pays the same."""
    from mvltl.planning import Segment
    from mvltl.rewards import TubeReward

    bunch = np.c_[np.linspace(0.0, 1.0, 66), np.zeros(66)]           # 65 waypoints in the first metre
    rest = np.c_[np.linspace(1.5, 10.0, 18), np.zeros(18)]
    w = np.vstack([bunch, rest])
    steps = np.linalg.norm(np.diff(w, axis=0), axis=1)
    seg = Segment(0, "prefix", 0, 1, "", (), w, np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]]), 0)

    def paid(reward, xs):
        reward.reset(xs[0])
        return sum(reward(a, b, False)[0] for a, b in zip(xs, xs[1:]) if True)

    crawl = [np.array([x, 0.0]) for x in np.arange(0.0, 1.0, 0.015)]    # 1.5 cm a step through the bunch
    drive = [np.array([x, 0.0]) for x in np.arange(0.0, 9.4, 0.1)]      # 10 cm a step, most of the segment
    bunched = TubeReward(seg, r_plus=1.0, r_plus_plus=1e6)
    assert paid(bunched, crawl) > paid(bunched, drive) * 0.6           # the old tube: the metre of crawling pays most
    even = TubeReward(pieces.resample_segment(seg, 0.5), r_plus=1.0, r_plus_plus=1e6)
    assert paid(even, drive) > 5 * paid(even, crawl)
    assert even.radius >= 0.1 and even.N == 20


def test_goal_needs_the_label_of_the_transition(tiny, tmp_path):
    _, spec, plan = tiny
    seg = next(s for s in plan.segments if s.goal == "a")
    test = pieces.segment_goal_test(plan, seg, labeler_from_spec(spec))
    assert test(np.array([2.6, 1.0]))          # inside a
    assert not test(np.array([1.0, 1.0]))      # outside: the transition would cost a violation


def test_hops_get_no_policy_and_the_segment_before_takes_their_transition(tmp_path):
    # demo_car's plan: arriving in ginit takes q3 -> q4, and the accepting q4 -> q0 is read at
    # the same place (4 mm and 11 mm "segments", the planner's stay-put edges).
    spec = mvltl.load_spec(EXAMPLES / "demo_car.yaml")
    plan = mvltl.plan(spec, seed=0, clearance=0.1)
    hops = [s for s in plan.segments if pieces.is_hop(plan, s)]
    assert hops and all(s.length <= pieces.HOP_LENGTH for s in hops)
    units = pieces.chain_pieces(plan, 2.5)
    assert {i for i, _k, _n in units} == {s.index for s in plan.segments} - {s.index for s in hops}
    jobs = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(split_length=2.5), str(tmp_path))
    assert [(j.index, j.piece) for j in jobs] == [(i, k) for i, k, _n in units]
    labeler = labeler_from_spec(spec)
    automaton = plan.automaton
    for hop in hops:
        before = plan.segments[hop.index - 1]
        assert pieces.hops_after(plan, before.index)[0].index == hop.index
        last = pieces.split_segment(before, pieces.pieces_for(before, 2.5))[-1]
        test = pieces.segment_goal_test(plan, last, labeler)
        end = np.asarray(before.waypoints[-1])
        assert test(end)
        # where the test passes, the hop's own transition costs no more than planned
        rng = np.random.default_rng(0)
        for x in end + rng.uniform(-1.0, 1.0, size=(200, 2)):
            if test(x):
                label = sorted(labeler(x))
                for seg in (hop, before):
                    planned = automaton.violation(sorted(seg.goal_label), seg.q, seg.q_next)
                    assert automaton.violation(label, seg.q, seg.q_next) <= planned
    with pytest.raises(ValueError, match=rf"segment {hops[0].index} is a hop"):
        tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(), str(tmp_path), segments=[hops[0].index])


# ----------------------------------------------------------------------------- envs for the chain

def test_set_segment_keeps_the_robot(tiny, tmp_path):
    _, spec, plan = tiny
    jobs = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(), str(tmp_path))
    env = tasks.make_eval_env(jobs[0])
    try:
        env.reset(seed=3)
        for _ in range(5):
            _, _, _, _, info = env.step(np.array([0.5, 0.2]))
        pose = (env.pos.copy(), env.theta, env.v, env.omega)
        job = jobs[1]
        limit = tasks.job_step_limit(job)
        obs = env.set_segment(job.segment, tasks.segment_reward(job, limit), max_steps=limit)
        assert env.observation_space.contains(obs)
        assert np.array_equal(env.pos, pose[0]) and (env.theta, env.v, env.omega) == pose[1:]
        assert env.max_steps == limit == tasks.make_eval_env(job).max_steps
        assert np.array_equal(env.waypoints, job.segment.waypoints)
    finally:
        env.close()


def test_lookahead_points_at_the_next_waypoints_in_the_body_frame(tiny):
    from mvltl import envs

    _, spec, plan = tiny
    seg = plan.segments[0]
    env = envs.make("car", spec, seg, lookahead=2)
    try:
        assert env.observation_space.shape == (6 + 2 * 2 + 1,)
        target = env.reward.targets(2)
        assert target.shape == (2, 2)
        d = seg.waypoints[1] - seg.waypoints[0]
        heading = math.atan2(d[1], d[0])
        obs, _ = env.reset(seed=0, options={"x0": seg.waypoints[0], "heading": heading, "v": 0.0, "omega": 0.0})
        look = obs[6:10].reshape(2, 2)
        rel = env.reward.targets(2)[0] - seg.waypoints[0]
        dist = float(np.linalg.norm(rel))
        # Facing the path: the first target lies ahead (x > 0), squashed to d / (d + 1).
        assert look[0, 0] > 0 and abs(np.linalg.norm(look[0]) - dist / (dist + 1.0)) < 1e-5
        env2 = envs.make("car", spec, seg, lookahead=2)
        obs2, _ = env2.reset(seed=0, options={"x0": seg.waypoints[0], "heading": heading + math.pi, "v": 0.0, "omega": 0.0})
        assert obs2[6] < 0       # facing away: the target is behind
        env2.close()
    finally:
        env.close()
    with pytest.raises(ValueError, match="targets"):
        envs.make("car", spec, seg, reward=mvltl.rewards.TlReward(plan, labeler_from_spec(spec)), lookahead=1)


def test_heuristic_action_heads_for_the_next_waypoint(tiny):
    from mvltl import envs

    _, spec, plan = tiny
    seg = plan.segments[0]
    env = envs.make("car", spec, seg, lookahead=1)
    try:
        d = seg.waypoints[1] - seg.waypoints[0]
        heading = math.atan2(d[1], d[0])
        env.reset(seed=0, options={"x0": seg.waypoints[0], "heading": heading, "v": 0.0, "omega": 0.0})
        facing = env.heuristic_action()
        assert facing[0] > 0.9 and abs(facing[1]) < 0.2           # straight ahead
        env.reset(seed=0, options={"x0": seg.waypoints[0], "heading": heading + math.pi / 2, "v": 0.0, "omega": 0.0})
        assert env.heuristic_action()[1] < -0.5                      # target on the right: turn right
        for _ in range(60):                                          # and it does reach the goal
            _, _, term, trunc, info = env.step(env.heuristic_action())
            if term or trunc:
                break
        assert info["reached"] and not info["collided"]
    finally:
        env.close()


def test_warmup_prior_is_an_sac_subclass():
    from stable_baselines3 import SAC

    from mvltl.training.worker import _sac_class

    assert _sac_class(TrainConfig(warmup_prior=0.0)) is SAC
    assert issubclass(_sac_class(TrainConfig()), SAC) and _sac_class(TrainConfig()) is not SAC


# ----------------------------------------------------------------------------- the batched SAC

class _Spaces:
    """Spaces only (SB3 builds a SAC from them; nothing steps)."""

    def __new__(cls, obs_dim, act_dim):
        import gymnasium as gym

        class Env(gym.Env):
            observation_space = gym.spaces.Box(-1, 1, (obs_dim,), np.float32)
            action_space = gym.spaces.Box(-1, 1, (act_dim,), np.float32)

            def reset(self, *, seed=None, options=None):
                return self.observation_space.sample(), {}

            def step(self, action):
                return self.observation_space.sample(), 0.0, False, False, {}

        return Env()


def test_batched_update_equals_sb3_sac_piece_by_piece():
    """Three SB3 SACs (auto entropy, auto from 0.1, fixed 0.2; different lr, gamma, tau) and a
    BatchedSAC holding the same weights take three updates on the same minibatches and noise:
    actor, critics, targets, entropy coefficients and Adam states agree to float tolerance; a
    masked slot stays as it was."""
    import torch
    from stable_baselines3 import SAC
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.type_aliases import ReplayBufferSamples

    from mvltl.training.batched import Batch, BatchedSAC

    D, A, B, net = 5, 2, 32, [16, 16]
    confs = [dict(learning_rate=1e-3, gamma=0.99, tau=0.005, ent_coef="auto"),
             dict(learning_rate=3e-4, gamma=0.95, tau=0.02, ent_coef="auto_0.1"),
             dict(learning_rate=1e-3, gamma=0.9, tau=0.01, ent_coef=0.2)]
    models = []
    for k, c in enumerate(confs):
        m = SAC("MlpPolicy", _Spaces(D, A), seed=k, buffer_size=10, policy_kwargs=dict(net_arch=net), device="cpu", **c)
        m.set_logger(configure(None, []))
        models.append(m)

    def batched_from(ms):
        b = BatchedSAC(len(confs), D, A, net)
        for k, (m, c) in enumerate(zip(ms, confs)):
            b.configure(k, **c)
            b.from_sb3(k, m)
        return b

    def assert_same(mine, ref, slots):
        for k in slots:
            for a, b in ((mine.actor.flat[k], ref.actor.flat[k]), (mine.critic.flat[[k, 3 + k]], ref.critic.flat[[k, 3 + k]]),
                         (mine.target[[k, 3 + k]], ref.target[[k, 3 + k]]), (mine.log_alpha[k], ref.log_alpha[k]),
                         (mine.actor_opt.exp_avg[k], ref.actor_opt.exp_avg[k]),
                         (mine.critic_opt.exp_avg_sq[[k, 3 + k]], ref.critic_opt.exp_avg_sq[[k, 3 + k]]),
                         (mine.alpha_opt.exp_avg[k], ref.alpha_opt.exp_avg[k])):
                assert torch.allclose(a, b, rtol=1e-4, atol=1e-6), (k, float((a - b).abs().max()))
            assert mine.actor_opt.step[k].item() == ref.actor_opt.step[k].item()

    mine = batched_from(models)
    frozen = mine.slot_state(1)
    g = torch.Generator().manual_seed(7)
    for it in range(3):
        obs, nxt = torch.rand(3, B, D, generator=g) * 2 - 1, torch.rand(3, B, D, generator=g) * 2 - 1
        act, rew = torch.rand(3, B, A, generator=g) * 2 - 1, torch.randn(3, B, 1, generator=g)
        done = (torch.rand(3, B, 1, generator=g) < 0.2).float()
        eps = [[], []]
        for k, m in enumerate(models):
            sample = ReplayBufferSamples(obs[k], act[k], nxt[k], done[k], rew[k])
            m.replay_buffer.sample = lambda *a, _s=sample, **kw: _s
            torch.manual_seed(100 * it + k)           # SB3 draws the noise at s, then at s'
            eps[0].append(torch.empty(B, A).normal_())
            eps[1].append(torch.empty(B, A).normal_())
            torch.manual_seed(100 * it + k)
            if k != 1 or it == 0:
                m.train(gradient_steps=1, batch_size=B)
        active = None if it == 0 else torch.tensor([True, False, True])
        if it == 1:
            frozen = mine.slot_state(1)
        mine.update(Batch(obs, act, rew, nxt, done), active, eps=(torch.stack(eps[0]), torch.stack(eps[1])))
        assert_same(mine, batched_from(models), range(3))
        assert mine.log_alpha[0].item() != 0.0       # the entropy coefficient did move
    for key in ("actor", "critic", "target", "log_alpha"):
        assert torch.equal(mine.slot_state(1)[key], frozen[key]), key
    # and back: slot k into an SB3 model, which then holds the same weights and optimiser states
    fresh = SAC("MlpPolicy", _Spaces(D, A), seed=9, buffer_size=10, policy_kwargs=dict(net_arch=net), device="cpu", **confs[0])
    mine.to_sb3(0, fresh)
    for p, q in zip(fresh.policy.parameters(), models[0].policy.parameters()):
        assert torch.allclose(p, q, rtol=1e-4, atol=1e-6)
    st, ref = fresh.critic.optimizer.state_dict()["state"], models[0].critic.optimizer.state_dict()["state"]
    assert st.keys() == ref.keys() and all(torch.allclose(st[i]["exp_avg"], ref[i]["exp_avg"], atol=1e-6) for i in st)


def test_dropping_finished_slots_leaves_the_others_runs_unchanged():
    """A group drops the slots of finished pieces (``keep_slots``): the slots left take the same
    update as in the full model, and their buffers keep their contents."""
    import copy

    import torch

    from mvltl.training.batched import Batch, BatchedSAC, ReplayTensor

    D, A, B = 4, 2, 16
    full = BatchedSAC(3, D, A, [8, 8])
    for k, c in enumerate([dict(learning_rate=1e-3, gamma=0.99, tau=0.005, ent_coef="auto"),
                           dict(learning_rate=3e-4, gamma=0.95, tau=0.02, ent_coef=0.2),
                           dict(learning_rate=5e-4, gamma=0.9, tau=0.01, ent_coef="auto_0.1")]):
        full.configure(k, **c)
        full.reset_slot(k, seed=10 + k)
    g = torch.Generator().manual_seed(3)
    batch = Batch(torch.rand(3, B, D, generator=g), torch.rand(3, B, A, generator=g) * 2 - 1,
                  torch.randn(3, B, 1, generator=g), torch.rand(3, B, D, generator=g), torch.zeros(3, B, 1))
    eps = (torch.randn(3, B, A, generator=g), torch.randn(3, B, A, generator=g))
    full.update(batch, eps=eps)                        # some Adam state first
    small = copy.deepcopy(full)
    small.keep_slots([0, 2])
    full.update(batch, eps=eps)
    keep = [0, 2]
    small.update(Batch(*(t[keep] for t in (batch.obs, batch.actions, batch.rewards, batch.next_obs, batch.dones))),
                 eps=(eps[0][keep], eps[1][keep]))
    assert small.k == 2
    for j, k in enumerate(keep):
        a, b = full.slot_state(k), small.slot_state(j)
        for key in ("actor", "critic", "target", "log_alpha"):
            assert torch.allclose(a[key], b[key], rtol=1e-5, atol=1e-7), (k, key)
        assert np.array_equal(a["actor_opt"]["step"], b["actor_opt"]["step"])
    acts = small.act(np.zeros((2, D), np.float32))
    assert acts.shape == (2, A)
    buf = ReplayTensor(3, 5, D, A)
    for k in range(3):
        for n in range(k + 2):
            buf.add(k, np.full(D, k), np.zeros(A), float(10 * k + n), np.zeros(D), False)
    buf.keep_slots([2])
    assert buf.size(0) == 4 and buf.data.shape[0] == 1
    assert buf.data[0, :4, D + A].tolist() == [20.0, 21.0, 22.0, 23.0]


def test_imitation_fits_the_prior_and_critic_warmup_holds_the_actor():
    """``imitate`` fits slot 0's actor to noisy prior actions (its mean action ends near the
    prior's, its spread near the noise) and leaves the masked slot 1 alone; an update with
    ``actor_active`` False moves the critics but not that actor."""
    import torch

    from mvltl.training.batched import Batch, BatchedSAC

    D, A, B = 3, 2, 256
    sac = BatchedSAC(2, D, A, [32, 32])
    for k in range(2):
        sac.configure(k, learning_rate=3e-3, gamma=0.99, tau=0.005, ent_coef="auto")
        sac.reset_slot(k, seed=k)
    g = torch.Generator().manual_seed(0)

    def batch():
        obs = torch.rand(2, B, D, generator=g) * 2 - 1
        prior = torch.tanh(torch.stack([obs[..., 0] - obs[..., 1], 0.5 * obs[..., 2]], -1))
        act = (prior + 0.1 * torch.randn(2, B, A, generator=g)).clamp(-1, 1)
        return Batch(obs, act, torch.zeros(2, B, 1), obs, torch.zeros(2, B, 1)), prior

    untouched = sac.slot_state(1)["actor"]
    for _ in range(600):
        b, _ = batch()
        sac.imitate(b, np.array([True, False]))
    b, prior = batch()
    got = torch.from_numpy(np.stack([sac.act(b.obs[:, i].numpy()) for i in range(64)], 1))
    assert float((got[0] - prior[0, :64]).abs().mean()) < 0.08
    assert torch.equal(sac.slot_state(1)["actor"], untouched)
    actor0, critic0 = sac.slot_state(0)["actor"], sac.slot_state(0)["critic"]
    sac.update(b, actor_active=np.array([False, True]))
    assert torch.equal(sac.slot_state(0)["actor"], actor0)
    assert not torch.equal(sac.slot_state(0)["critic"], critic0)
    assert not torch.equal(sac.slot_state(1)["actor"], untouched)


def test_numpy_actor_is_the_deterministic_sb3_policy():
    from stable_baselines3 import SAC

    from mvltl.training.batched import NumpyActor

    from mvltl.training.batched import BatchedSAC

    models = [SAC("MlpPolicy", _Spaces(7, 3), seed=s, buffer_size=10, policy_kwargs=dict(net_arch=[8, 8]), device="cpu")
              for s in range(2)]
    obs = np.random.default_rng(0).uniform(-1, 1, (5, 7)).astype(np.float32)
    fast = NumpyActor.from_sb3(models[0])
    for o in obs:
        assert np.allclose(fast.predict(o)[0], models[0].predict(o, deterministic=True)[0], atol=1e-6)
    batched = BatchedSAC(2, 7, 3, [8, 8])       # and its per-step action: both slots in one forward
    for k, m in enumerate(models):
        batched.from_sb3(k, m)
    want = np.stack([m.predict(o, deterministic=True)[0] for m, o in zip(models, obs[:2])])
    assert np.allclose(batched.act(obs[:2]), want, atol=1e-6)
    sampled = batched.act(obs[:2], [np.random.default_rng(1), np.random.default_rng(2)])
    assert sampled.shape == (2, 3) and np.all(np.abs(sampled) < 1) and not np.allclose(sampled, want)


# ----------------------------------------------------------------------------- train -> chain -> monitor

def test_pool_trains_every_segment_and_writes_its_files(trained):
    """The local pool trains the plan's pieces as two groups (one per worker) of batched SAC."""
    from mvltl.training.pool import groups

    out, manifest = trained
    assert [r["status"] for r in manifest["results"]] == ["ok"] * len(manifest["jobs"])
    assert manifest["trainer"] == "batched" and {r["trainer"] for r in manifest["results"]} == {"batched"}
    jobs = [tasks.SegmentJob(**e["job"]) for e in manifest["jobs"]]
    dealt = groups(jobs, 2)
    assert len(dealt) == 2 and sorted(i for g in dealt for i in g) == list(range(len(jobs)))
    assert all(g == sorted(g) for g in dealt)                       # each group in chain order
    for piece in {j.piece for j in jobs}:                           # each place in a segment shared out
        counts = [sum(jobs[i].piece == piece for i in g) for g in dealt]
        assert max(counts) - min(counts) <= 1, (piece, counts)
    for r in manifest["results"]:
        folder = Path(r["out_dir"])
        for name in ("log.csv", "curve.png", "model.zip", "checkpoint.json", "result.json"):
            assert (folder / name).exists(), name
        with open(folder / "log.csv") as f:
            rows = list(csv.DictReader(f))
        assert [int(x["steps"]) for x in rows] == [600, 1200]
        assert r["steps"] == 1200
    assert json.loads((out / "train.json").read_text())["reward"] == "tube"


def test_groups_share_out_the_first_pieces_of_segments(tiny, tmp_path):
    """Segments of two pieces and two workers: dealt in plain chain order one group would get
    every first piece (the slow ones); each group gets half of them."""
    from dataclasses import replace

    from mvltl.training.pool import groups

    _, spec, plan = tiny
    job = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(steps=100), str(tmp_path))[0]
    jobs = [replace(job, index=s, piece=p, pieces=2, out_dir=str(tmp_path / f"{s}_{p}")) for s in range(6) for p in range(2)]
    dealt = groups(jobs, 2)
    assert [sum(jobs[i].piece == 0 for i in g) for g in dealt] == [3, 3]
    assert [len(g) for g in dealt] == [6, 6]


def test_tl_jobs_of_automata_of_different_sizes_get_their_own_groups(tiny, tmp_path):
    """TL observes the one-hot of its automaton's state: TL jobs of two tasks whose automata
    differ in size must not share a batched learner (the paper run trained φ2,fin and φ2,inf
    together and failed with "observation/action sizes differ from its group's")."""
    from mvltl.training.pool import groups

    _, spec, plan = tiny
    other = mvltl.plan(spec, task="G !o & F a & F b", seed=0)
    assert other.automaton.num_states != plan.automaton.num_states
    config = TrainConfig(steps=100)
    jobs = [j for k, p in enumerate((plan, other, plan))
            for j in tasks.jobs_for_plan(p, spec, "car", "tl", config, str(tmp_path / str(k)))]
    dealt = groups(jobs, 1)
    assert sorted(sorted(g) for g in dealt) == [[0, 2], [1]]
    for g in dealt:
        sizes = {tasks.make_training_env(jobs[i]).observation_space.shape for i in g}
        assert len(sizes) == 1, sizes


def test_chain_runs_and_the_monitor_is_rechecked(trained, tiny):
    out, _ = trained
    _, spec, plan = tiny
    policy = ChainedPolicy.load(out, laps=2)
    suffix = [k for k in sorted(policy.by_key) if plan.segments[k[0]].part == "suffix"]
    prefix = [k for k in sorted(policy.by_key) if k not in suffix]
    assert suffix and policy.order() == prefix + suffix + suffix
    assert policy.visits_needed() == 3 and policy.plan_minimum() == 0
    episode, _ = policy.run(seed=5)
    assert episode.laps == 2 and 0 <= episode.laps_completed <= 2
    # Recompute the verdict independently from the recorded positions.
    monitor = TraceMonitor(plan.automaton, labeler_from_spec(spec), policy.visits_needed())
    for x in episode.positions:
        monitor.observe(x)
    assert monitor.violation == episode.violation
    assert [sorted(l) for l in monitor.labels] == episode.labels
    assert episode.plan_minimum == 0 and episode.steps == len(episode.positions) - 1
    assert episode.success == ((not episode.collided) and episode.violation <= 0)
    outcomes = {s["outcome"] for s in episode.segments}
    assert outcomes <= {"reached", "timeout", "collision"}
    data = episode.to_dict()
    assert set(data) >= {"violation", "plan_minimum", "collided", "goals_visited", "laps_completed", "success"}


def test_scripted_trajectory_gets_the_hand_computed_violation(tiny):
    """The monitor on scripted paths through the tiny world, for the task G !o & F(a & F b):
    a then b is 0; skipping a is 1; touching nothing is 2 (both eventualities paid)."""
    _, spec, _ = tiny
    label = labeler_from_spec(spec)
    automaton = mvltl.translate("G !o & F (a & F b)", state_based=True)

    def violation(points):
        m = TraceMonitor(automaton, label, 1)
        for x in points:
            m.observe(np.array(x, float))
        return m.violation

    line = lambda a, b, n=20: [np.array(a) + (np.array(b) - np.array(a)) * t for t in np.linspace(0, 1, n)]
    assert violation(line([1, 1], [2.6, 1]) + line([2.6, 1], [2.6, 2.6])) == 0
    assert violation(line([1, 1], [1, 2.6]) + line([1, 2.6], [2.6, 2.6])) == 1
    assert violation(line([1, 1], [1, 3])) == 2


def test_eval_summary_line(trained):
    out, _ = trained
    result = evaluate_chain(ChainedPolicy.load(out), episodes=2, progress=False)
    line = summary_line(result)
    assert re.fullmatch(r"summary: success \d+/2 episodes; mean violation [0-9.]+ \(plan minimum 0\); "
                        r"collisions \d+; wall [0-9.]+ s", line), line
    assert len(result["runs"]) == 2


def test_cli_run_and_eval(trained, tmp_path):
    from mvltl.cli import main

    out, _ = trained
    assert main(["run", str(out), "--out", str(tmp_path / "run")]) in (0, 1)
    traj = json.loads((tmp_path / "run" / "trajectory.json").read_text())
    assert len(traj["positions"]) == traj["steps"] + 1
    assert (tmp_path / "run" / "trajectory.png").stat().st_size > 0
    assert main(["eval", str(out), "--episodes", "1", "--quiet", "--out", str(tmp_path / "e.json")]) == 0
    assert json.loads((tmp_path / "e.json").read_text())["episodes"] == 1


def test_the_chain_of_priors_and_other_dynamics_from_the_cli(trained, tmp_path):
    """``mvltl eval --prior``: the same pieces, monitor and episodes with the prior alone;
    ``--dynamics`` runs a folder under other physics (a bad value is an error naming it)."""
    from mvltl.cli import main

    out, _ = trained
    prior = ChainedPolicy.load(out, prior=True)
    assert prior.prior and prior.order() == ChainedPolicy.load(out).order()
    ep, _ = prior.run(seed=3)
    assert ep.steps > 0 and ep.plan_minimum == ChainedPolicy.load(out).plan_minimum()
    assert main(["eval", str(out), "--prior", "--episodes", "2", "--quiet", "--out", str(tmp_path / "p.json")]) == 0
    record = json.loads((tmp_path / "p.json").read_text())
    assert record["policies"] == "prior" and record["episodes"] == 2
    assert main(["eval", str(out), "--episodes", "1", "--quiet", "--dynamics", "{steering_bias: 0.5}",
                 "--out", str(tmp_path / "d.json")]) == 0
    assert json.loads((tmp_path / "d.json").read_text())["policies"] == "learned"
    biased = ChainedPolicy.load(out, dynamics={"steering_bias": 0.5})
    assert all(j.config["dynamics"] == {"steering_bias": 0.5} for j in biased.jobs)
    with pytest.raises(ValueError, match="dynamics.*mass"):
        ChainedPolicy.load(out, dynamics={"mass": 2.0})       # a quadrotor's field on a car


def test_path_progress_follows_the_path_in_order():
    """Progress along a path: it grows as the robot moves along it, not when it stands beside
    the path's end of a loop that returns to the start, nor when it is off the path."""
    from mvltl.piece_eval import path_progress

    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [0, 0.1]], float)   # a loop back to the start
    assert path_progress(square, np.array([[0, 0], [0, 0.05]])) == pytest.approx(0.0)
    along = np.array([[x, 0.1] for x in np.linspace(0, 2, 21)] + [[2.1, y] for y in np.linspace(0, 2, 21)])
    assert path_progress(square, along) == pytest.approx(4.0)
    assert path_progress(square, along[::-1]) == pytest.approx(1.0)       # backwards: only the first metre
    assert path_progress(square, np.array([[1, 1]])) == pytest.approx(0.0)   # the middle: 1 m from any edge
    jump = np.array([[0.5, 0], [1.5, 0], [2, 1.2]])     # the last is on the path, but 1.7 m ahead
    assert path_progress(square, jump) == pytest.approx(1.5)
    assert path_progress(square, jump, ahead=3.0) == pytest.approx(3.2)


def test_eval_pieces_runs_each_policy_alone(trained, tmp_path, capsys):
    """``mvltl eval --pieces``: one record per policy in chain order, outcomes that add up, and
    a progress no longer than the path."""
    from mvltl.cli import main
    from mvltl.piece_eval import evaluate_pieces

    out, _ = trained
    policy = ChainedPolicy.load(out)
    rows = evaluate_pieces(policy, episodes=2, seed=7)
    assert [(r["segment"], r["piece"]) for r in rows] == sorted(policy.by_key)
    for r in rows:
        assert r["reached"] + r["collisions"] + r["timeouts"] == 2
        assert 0 <= r["median_progress"] <= r["path_length"] + 1e-9 and r["median_driven"] >= 0
    assert main(["eval", str(out), "--pieces", "--episodes", "1", "--out", str(tmp_path / "p.json")]) == 0
    assert "along the path m" in capsys.readouterr().out
    assert len(json.loads((tmp_path / "p.json").read_text())) == len(rows)


def test_a_moved_training_folder_still_loads(trained, tmp_path):
    import shutil

    out, _ = trained
    moved = tmp_path / "moved"
    shutil.copytree(out, moved)
    real = out.with_name(out.name + "_away")
    out.rename(real)            # the recorded absolute paths no longer exist
    try:
        policy = ChainedPolicy.load(moved)
        assert len(policy.models) == len(policy.jobs)
    finally:
        real.rename(out)


def test_retraining_some_segments_keeps_the_others(trained, tmp_path):
    import shutil

    from mvltl.training import train_plan

    out, manifest = trained
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    from mvltl.planning import Plan

    plan = Plan.load(copy / "plan.json")
    spec = mvltl.parse_spec(manifest["jobs"][0]["job"]["spec_json"])
    again = train_plan(plan, spec, "car", "tube", TrainConfig(**dict(TINY_CONFIG, steps=300, eval_every=300,
                                                                     checkpoint_every=300)),
                       copy, segments=[0], progress=False)
    keys = [(e["job"]["index"], e["job"]["piece"]) for e in again["jobs"]]
    assert keys == [(e["job"]["index"], e["job"]["piece"]) for e in manifest["jobs"]]
    assert len(again["results"]) == len(keys)
    assert ChainedPolicy.load(copy).order()        # still a whole chain


def test_cli_train_with_the_sb3_reference_trainer(tiny, tmp_path):
    from mvltl.cli import main

    spec_file, _, plan = tiny
    plan.save(tmp_path / "plan.json")
    (tmp_path / "cfg.json").write_text(json.dumps(dict(TINY_CONFIG, steps=300, eval_every=300, checkpoint_every=300)))
    assert main(["train", str(tmp_path / "plan.json"), str(spec_file), "--robot", "car", "--segments", "0",
                 "--trainer", "sb3", "--config", str(tmp_path / "cfg.json"), "--quiet", "--workers", "1",
                 "--out", str(tmp_path / "t")]) == 0
    manifest = json.loads((tmp_path / "t" / "train.json").read_text())
    assert manifest["trainer"] == "sb3" and {r["trainer"] for r in manifest["results"]} == {"sb3"}
    assert checkpoint.load_checkpoint(next((tmp_path / "t").glob("segment_00*")))["trainer"] == "sb3"


def test_malformed_manifest_is_a_clear_error(tmp_path):
    (tmp_path / "train.json").write_text('{"jobs": [{"nojob": 1}]}')
    with pytest.raises(ValueError, match="train.json: malformed"):
        ChainedPolicy.load(tmp_path)


def test_cli_reports_bad_input(tmp_path, capsys):
    from mvltl.cli import main

    assert main(["run", str(tmp_path)]) == 2
    assert "train.json" in capsys.readouterr().err
    (tmp_path / "plan.json").write_text("{not json")
    (tmp_path / "s.yaml").write_text(TINY_SPEC)
    assert main(["train", str(tmp_path / "plan.json"), str(tmp_path / "s.yaml"), "--robot", "car"]) == 2
    capsys.readouterr()
    assert main(["finetune", str(tmp_path), "--out", str(tmp_path / "ft")]) == 2
    assert "train.json" in capsys.readouterr().err


def test_ray_backend_trains_a_group_into_loadable_models(tiny, tmp_path):
    """One Ray task trains a group of two pieces (one worker)."""
    pytest.importorskip("ray")   # part of the rl extra that make test installs
    import ray
    from stable_baselines3 import SAC

    from mvltl.training.pool import train_jobs

    _, spec, plan = tiny
    jobs = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(**TINY_CONFIG), str(tmp_path))[:2]
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        results = train_jobs(jobs, backend="ray", workers=1, progress=False)
    finally:
        ray.shutdown()
    assert [r["status"] for r in results] == ["ok", "ok"] and {r["trainer"] for r in results} == {"batched"}
    for r in results:
        model = SAC.load(r["model"], device="cpu")
        assert model.observation_space.shape[0] > 0


@pytest.mark.parametrize("trainer", ["batched", "sb3"])
def test_failing_segment_does_not_take_the_others_down(tiny, tmp_path, trainer):
    """A bad job fails alone: in its batched group (one worker) or as its own SB3 job."""
    from mvltl.training.pool import train_jobs

    _, spec, plan = tiny
    jobs = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(**dict(TINY_CONFIG, steps=600)), str(tmp_path))[:2]
    jobs[0].config = dict(jobs[0].config, buffer_size=-5)      # rejected by TrainConfig in the worker
    results = train_jobs(jobs, workers=1, progress=False, trainer=trainer)
    assert results[0]["status"] == "failed" and "buffer_size" in results[0]["error"]
    assert results[1]["status"] == "ok" and results[1]["trainer"] == trainer
    assert json.loads((Path(jobs[0].out_dir) / "result.json").read_text())["status"] == "failed"


def _train_one(job, trainer, resume=False):
    from mvltl.training import group, worker

    if trainer == "sb3":
        return worker.train_segment(job, resume=resume)
    (result,) = group.train_group([job], resume=resume)
    return result


def test_the_sb3_path_refuses_prior_imitation(tiny, tmp_path):
    _, spec, plan = tiny
    cfg = TrainConfig(**dict(TINY_CONFIG, prior_imitation=10))
    job = tasks.jobs_for_plan(plan, spec, "car", "tube", cfg, str(tmp_path))[0]
    result = _train_one(job, "sb3")
    assert result["status"] == "failed" and "batched trainer" in result["error"]


def test_a_piece_starts_from_its_imitated_prior(tiny, tmp_path):
    """prior_imitation + critic_warmup: the first evaluation after the warm-up sees the policy
    fitted to the warm-up prior (the tiny plan's pieces: the prior reaches the goal), while
    plain SAC after as many updates has not learned it yet."""
    _, spec, plan = tiny
    base = dict(TINY_CONFIG, steps=600, eval_every=600, eval_episodes=5, learning_starts=500, residual=False)
    successes = {}
    for name, extra in (("imitated", dict(prior_imitation=300, critic_warmup=200)), ("plain", {})):
        job = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(**base, **extra), str(tmp_path / name))[0]
        result = _train_one(job, "batched")
        assert result["status"] == "ok", result.get("traceback")
        successes[name] = result["final_success"]
    assert successes["imitated"] >= 0.8 and successes["imitated"] > successes["plain"], successes


@pytest.mark.parametrize("trainer", ["batched", "sb3"])
def test_an_attempt_without_success_restarts_with_a_new_seed(tiny, tmp_path, monkeypatch, trainer):
    from mvltl.training import run

    _, spec, plan = tiny
    calls = []

    def never(model, env, episodes, seed=run.EVAL_SEED):      # every evaluation fails
        calls.append(episodes)
        return dict(success=0.0, mean_return=0.0, collisions=0)

    monkeypatch.setattr(run, "evaluate_policy", never)
    cfg = TrainConfig(**dict(TINY_CONFIG, steps=600, eval_every=300, checkpoint_every=300,
                             restart_after=300, attempts=2, heldout_episodes=0))
    job = tasks.jobs_for_plan(plan, spec, "car", "tube", cfg, str(tmp_path))[0]
    result = _train_one(job, trainer)
    assert result["status"] == "ok", result.get("traceback")
    assert result["attempt"] == 1 and len(result["earlier_attempts"]) == 1
    first = result["earlier_attempts"][0]
    assert first["steps"] == 300 and first["seed"] == job.seed and result["seed"] != job.seed
    assert result["steps"] == 600 and result["total_steps"] == 900
    assert len(calls) == 3       # 300 (then the restart), 300, 600: the restarted attempt is not restarted again
    with open(Path(job.out_dir) / "log.csv") as f:
        assert [int(r["steps"]) for r in csv.DictReader(f)] == [300, 600]


@pytest.mark.parametrize("trainer", ["batched", "sb3"])
def test_a_job_that_stopped_early_stays_stopped_on_resume(tiny, tmp_path, monkeypatch, trainer):
    from mvltl.training import run

    _, spec, plan = tiny
    monkeypatch.setattr(run, "evaluate_policy",
                        lambda model, env, episodes, seed=run.EVAL_SEED: dict(success=1.0, mean_return=1.0, collisions=0))
    cfg = TrainConfig(**dict(TINY_CONFIG, steps=1200, eval_every=300, checkpoint_every=600, target_success=1.0))
    job = tasks.jobs_for_plan(plan, spec, "car", "tube", cfg, str(tmp_path))[0]
    first = _train_one(job, trainer)
    assert first["status"] == "ok" and first["steps"] == 300          # stopped at the first evaluation
    for _ in range(2):                                                 # and stays stopped, resume after resume
        again = _train_one(job, trainer, resume=True)
        assert again["status"] == "ok", again.get("traceback")
        assert again["steps"] == 300 and again["resumed_from"] == 300


@pytest.mark.parametrize("trainer", ["batched", "sb3"])
def test_a_piece_stops_on_a_plateau_once_its_best_is_good_enough(tiny, tmp_path, monkeypatch, trainer):
    """Early stopping on: best 0.9 at the second evaluation, then 3 evaluations below it ->
    stop (plateau_evals 3); the kept model is the best one. Without early stopping (the
    experiments' curves) the run goes to its full budget."""
    from mvltl.training import run

    _, spec, plan = tiny
    successes = iter([0.5, 0.9, 0.85, 0.9, 0.8, 0.85, 0.7, 0.6, 0.6, 0.6, 0.6, 0.6])
    monkeypatch.setattr(run, "evaluate_policy", lambda model, env, episodes, seed=run.EVAL_SEED: dict(
        success=next(successes), mean_return=1.0, collisions=0))
    cfg = TrainConfig(**dict(TINY_CONFIG, steps=2400, eval_every=200, checkpoint_every=600, target_success=1.0,
                             plateau_evals=3, plateau_success=0.9, learning_starts=100))
    job = tasks.jobs_for_plan(plan, spec, "car", "tube", cfg, str(tmp_path / "on"))[0]
    result = _train_one(job, trainer)
    assert result["status"] == "ok" and result["steps"] == 1400 and result["best_success"] == 0.9
    successes = iter([0.5, 0.9, 0.85, 0.8, 0.7, 0.6] * 2)
    off = TrainConfig(**dict(cfg.to_dict(), target_success=None, steps=1200))
    job = tasks.jobs_for_plan(plan, spec, "car", "tube", off, str(tmp_path / "off"))[0]
    assert _train_one(job, trainer)["steps"] == 1200


# ----------------------------------------------------------------------------- checkpoints

def test_atomic_write_leaves_the_old_file_on_error(tmp_path):
    f = tmp_path / "x.txt"
    atomic.atomic_write_text(f, "old")

    def broken(tmp):
        Path(tmp).write_text("half")
        raise RuntimeError("killed")

    with pytest.raises(RuntimeError):
        atomic.atomic_write(f, broken)
    assert f.read_text() == "old" and list(tmp_path.iterdir()) == [f]


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_atomic_writes_keep_the_mode_a_plain_open_gives(tmp_path, umask):
    """Files written atomically get 0666 less the umask (the temporary file's 0600 used to
    survive the rename: a results folder copied to a shared disk was unreadable to others)."""
    old = os.umask(umask)
    try:
        f = atomic.atomic_write_text(tmp_path / "plan.json", "{}")
        plain = tmp_path / "plain.json"
        plain.write_text("{}")
        assert f.stat().st_mode & 0o777 == plain.stat().st_mode & 0o777 == 0o666 & ~umask
        os.chmod(f, 0o600)                 # overwriting keeps the umask's mode too
        atomic.atomic_write_text(f, "{}")
        assert f.stat().st_mode & 0o777 == 0o666 & ~umask
    finally:
        os.umask(old)


def test_atomic_writes_refuse_devices_and_follow_symlinks(tmp_path):
    target = tmp_path / "real.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    atomic.atomic_write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"      # the link stays, its file is replaced
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for bad in (fifo, tmp_path, Path("/dev/null")):
        with pytest.raises(ValueError, match="not a regular file"):
            atomic.atomic_write_text(bad, "x")
    assert Path("/dev/null").is_char_device()


def _train_command(tiny, tmp_path, config: dict, *extra: str) -> tuple[list[str], Path]:
    """The ``mvltl train`` command line of the tiny plan with TINY_CONFIG and ``config`` on top."""
    spec_file, _, plan = tiny
    plan_file = tmp_path / "plan.json"
    plan.save(plan_file)
    cfg = tmp_path / "cfg.json"
    cfg.write_text(json.dumps(dict(TINY_CONFIG, **config)))
    out = tmp_path / "train"
    return [sys.executable, "-m", "mvltl", "train", str(plan_file), str(spec_file), "--robot", "car",
            "--config", str(cfg), "--out", str(out), "--quiet", *extra], out


def test_killed_run_resumes_from_its_checkpoint(tiny, tmp_path):
    """Kill the CLI and its worker (one batched group of two pieces) between two checkpoints:
    each resumed piece continues from its last checkpoint (losing at most checkpoint_every
    steps) and its log has no gaps or repeats."""
    cmd, out = _train_command(tiny, tmp_path, dict(steps=4000, eval_every=250, checkpoint_every=500),
                              "--segments", "0,1", "--workers", "1")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.Popen(cmd, env=env, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    killed_at = None

    def checkpoints():
        try:
            return [checkpoint.load_checkpoint(f) for f in sorted(out.glob("segment_0[01]*"))]
        except ValueError:          # caught between a worker's writes: look again
            return []

    while time.time() < deadline and proc.poll() is None:
        recs = checkpoints()
        folder = next(out.glob("segment_00*"), None) if out.exists() else None
        log = folder / "log.csv" if folder else None
        logged = len(log.read_text().splitlines()) - 1 if log and log.exists() else 0
        # After the checkpoints at >= 1000 steps, and after an evaluation the resume must drop.
        if len(recs) == 2 and all(r and r["steps"] >= 1000 for r in recs) and logged * 250 > recs[0]["steps"]:
            os.killpg(proc.pid, signal.SIGKILL)       # the CLI and its worker, mid-run
            break
        time.sleep(0.05)
    proc.wait(timeout=60)
    recs = checkpoints()
    assert len(recs) == 2 and all(recs), "the run finished or never checkpointed before the kill"
    killed_at = [r["steps"] for r in recs]
    assert killed_at[0] >= 1000 and killed_at[0] < 4000
    folders = sorted(out.glob("segment_0[01]*"))
    assert not any((f / "result.json").exists() for f in folders)
    rc = subprocess.run(cmd + ["--resume"], env=env, capture_output=True, text=True, timeout=400)
    assert rc.returncode == 0, rc.stderr[-2000:]
    for folder, at in zip(folders, killed_at):
        result = json.loads((folder / "result.json").read_text())
        assert result["resumed_from"] == at and result["trainer"] == "batched"
        assert result["steps"] == 4000
        with open(folder / "log.csv") as f:
            rows = list(csv.DictReader(f))
        assert [int(r["steps"]) for r in rows] == list(range(250, 4001, 250))     # no lost or repeated rows
        episodes = [int(r["episodes"]) for r in rows]
        assert episodes == sorted(episodes) and episodes[-1] > 0


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_workers_die_with_the_train_command(tiny, tmp_path, sig):
    """``kill -9`` (or SIGTERM) of ``mvltl train`` alone, not its process group: its workers end
    with it (before, they went on writing the folder while a --resume ran alongside them)."""
    cmd, out = _train_command(tiny, tmp_path, dict(steps=200_000, eval_every=1000, checkpoint_every=1000),
                              "--workers", "2")
    proc = subprocess.Popen(cmd, env=dict(os.environ, OMP_NUM_THREADS="1"), start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def children() -> list[int]:
        found = []
        for status in Path("/proc").glob("[0-9]*/status"):
            try:
                fields = dict(line.split(":\t", 1) for line in status.read_text().splitlines() if ":\t" in line)
            except OSError:
                continue
            if fields.get("PPid", "").strip() == str(proc.pid):
                found.append(int(status.parent.name))
        return found

    deadline = time.time() + 120
    while time.time() < deadline and not list(out.glob("segment_*/progress.json")):
        time.sleep(0.1)
    workers = children()
    assert workers, "no worker started"
    os.kill(proc.pid, sig)                 # the command alone
    proc.wait(timeout=30)
    time.sleep(2.0)
    alive = [w for w in workers if Path(f"/proc/{w}").exists()
             and "zombie" not in (Path(f"/proc/{w}/status").read_text() if Path(f"/proc/{w}").exists() else "zombie")]
    assert alive == [], f"workers {alive} outlived the train command"


def test_a_free_worker_takes_over_pieces_of_a_busy_group(tiny, tmp_path):
    """Two workers, groups of two long pieces and one short one: once the short one is done,
    one long piece is released by its group (checkpoint) and goes on in a new worker, resumed
    from there; every piece ends with its full, unbroken log and an SB3-loadable model."""
    from dataclasses import replace

    from stable_baselines3 import SAC

    from mvltl.training.pool import groups, train_jobs

    _, spec, plan = tiny
    long_cfg = TrainConfig(**dict(TINY_CONFIG, steps=6000, eval_every=500, checkpoint_every=500))
    short_cfg = TrainConfig(**dict(TINY_CONFIG, steps=200, eval_every=200, learning_starts=100))
    base = tasks.jobs_for_plan(plan, spec, "car", "tube", long_cfg, str(tmp_path))[0]
    jobs = [replace(base, piece=0, pieces=3, out_dir=str(tmp_path / name), config=cfg.to_dict())
            for name, cfg in (("long_a", long_cfg), ("short", short_cfg), ("long_b", long_cfg))]
    assert groups(jobs, 2) == [[0, 2], [1]]
    results = train_jobs(jobs, workers=2, progress=False)
    assert [r["status"] for r in results] == ["ok"] * 3
    moved = [r for r in (results[0], results[2]) if r["resumed_from"] is not None]
    # (moved only before its last two evaluation periods: 6000 - 2 * 500)
    assert len(moved) == 1 and 0 < moved[0]["resumed_from"] < 5000, [r["resumed_from"] for r in results]
    for r, steps in zip(results, (6000, 200, 6000)):
        assert r["steps"] == steps
        folder = Path(r["out_dir"])
        assert not (folder / "release.request").exists()
        with open(folder / "log.csv") as f:
            logged = [int(x["steps"]) for x in csv.DictReader(f)]
        every = 500 if steps == 6000 else 200
        assert logged == list(range(every, steps + 1, every))       # no lost or repeated rows
        SAC.load(r["model"], device="cpu")


LINE_SPEC = """
dimension: 2
bounds: [[0, 5], [0, 3]]
robot: {radius: 0.2}
start: [0.6, 1.5]
obstacle_label: o
obstacles: []
regions:
  a: {type: sphere, center: [4.2, 1.5], radius: 0.4}
task: "F a"
planner: {step: 0.5, iterations: 800, seed: 0}
"""


def test_three_pieces_train_to_success_together_into_sb3_models(tmp_path):
    """K = 3 pieces (a 4 m path cut in three, each starting roughly facing its path) in one
    batched group reach success within 4000 steps each, and every model.zip is an SB3 SAC whose
    own predict() scores what the trainer's evaluation scored."""
    import dataclasses

    from stable_baselines3 import SAC

    from mvltl.training import group, run

    (tmp_path / "line.yaml").write_text(LINE_SPEC)
    spec = mvltl.load_spec(tmp_path / "line.yaml")
    plan = mvltl.plan(spec, seed=0)
    cfg = TrainConfig(steps=4000, learning_starts=300, eval_every=500, eval_episodes=5, checkpoint_every=2000,
                      batch_size=64, net=[32, 32], target_success=1.0, restart_after=0, split_length=1.3)
    jobs = tasks.jobs_for_plan(plan, spec, "car", "tube", cfg, str(tmp_path / "out"), segments=[0])
    assert [j.name for j in jobs] == ["segment_00_0", "segment_00_1", "segment_00_2"]
    d = np.diff(jobs[0].segment.waypoints[:2], axis=0)[0]      # the chain's first piece starts every way
    jobs[0] = dataclasses.replace(jobs[0], start_heading=float(math.atan2(d[1], d[0])))
    results = group.train_group(jobs)
    assert [r["status"] for r in results] == ["ok"] * 3, [r.get("error") for r in results]
    for job, r in zip(jobs, results):
        assert r["best_success"] >= 0.8 and r["steps"] <= 4000, r
        model = SAC.load(r["model"], device="cpu")
        assert model.policy.actor.latent_pi[0].out_features == 32
        env = tasks.make_eval_env(job)
        try:
            assert run.evaluate_policy(model, env, cfg.eval_episodes)["success"] == r["best_success"]
        finally:
            env.close()
    assert sum(r["best_success"] == 1.0 for r in results) >= 2


def test_progress_bars_show_each_pieces_own_rate(tmp_path):
    from mvltl.training.pool import _Bars

    jobs = [tasks.SegmentJob(spec_json="{}", plan_json="{}", index=i, robot="car", reward="tube",
                             config=TrainConfig(steps=3000).to_dict(), out_dir=str(tmp_path / f"p{i}"))
            for i in range(2)]
    (tmp_path / "p0").mkdir()
    (tmp_path / "p0" / "progress.json").write_text(json.dumps(dict(steps=1500, total=3000, success=0.5, wall_s=10.0)))
    bars = _Bars(jobs, show=True)
    try:
        bars.update()
        started, waiting = (b.format_dict for b in bars.bars)
        assert started["n"] == 1500 and 9.5 < started["elapsed"] < 11 and waiting["n"] == 0 and waiting["elapsed"] < 1
    finally:
        bars.close()


def test_demo_runs_the_whole_pipeline(tiny, tmp_path, capsys):
    from mvltl.cli import main

    spec_file, _, _ = tiny
    cfg = tmp_path / "cfg.json"
    cfg.write_text(json.dumps(dict(TINY_CONFIG, steps=600, eval_every=300, checkpoint_every=300)))
    rc = main(["demo", "--spec", str(spec_file), "--budget", "600", "--config", str(cfg), "--episodes", "2",
               "--clearance", "0.05", "--out", str(tmp_path / "demo"), "--quiet",
               "--finetune-rounds", "1", "--finetune-episodes", "2", "--finetune-budget", "300"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert re.search(r"^finetune +round 1: ", out, re.M), out
    assert re.search(r"^summary: success \d+/2 episodes; mean violation [0-9.]+ \(plan minimum 0\); "
                     r"collisions \d+; wall [0-9.]+ s$", out, re.M), out
    for name in ("plan.png", "learning_curves.png", "eval.json", "train.json", "run/trajectory.png"):
        assert (tmp_path / "demo" / name).exists(), name


# ----------------------------------------------------------------------------- hand-over fine-tuning

def test_handover_state_restores_the_robot(tiny):
    """reset(options=handover_state()) puts the robot back where it was, at the same speed; a pool
    of such states supplies a share of the starts."""
    _, spec, plan = tiny
    env = mvltl.envs.make("car", spec, plan.segments[0])
    try:
        env.reset(seed=0)
        for _ in range(15):
            env.step(np.array([0.8, 0.4], np.float32))
        state = env.handover_state()
        assert set(state) == {"x0", "heading", "v", "omega"} and state["v"] > 0
        json.dumps(state)
        env.reset(seed=1, options=state)
        again = env.handover_state()
        for k in state:
            assert np.allclose(again[k], state[k], atol=1e-6), k
    finally:
        env.close()
    pooled = mvltl.envs.make("car", spec, plan.segments[0], start_states=[state], start_states_share=1.0)
    plain = mvltl.envs.make("car", spec, plan.segments[0], start_states=[state], start_states_share=0.0)
    try:
        assert all(np.allclose(pooled.reset(seed=s)[1]["x"], state["x0"]) for s in range(5))
        assert not any(np.allclose(plain.reset(seed=s)[1]["x"], state["x0"]) for s in range(5))
    finally:
        pooled.close()
        plain.close()
    with pytest.raises(ValueError, match="start_states_share"):
        mvltl.envs.make("car", spec, plan.segments[0], start_states_share=1.5)


def test_drone_handover_state_round_trips():
    spec = mvltl.load_spec(Path(__file__).resolve().parents[2] / "examples" / "drone_small.yaml")
    plan = mvltl.plan(spec, seed=0, iterations=300)
    env = mvltl.envs.make("drone", spec, plan.segments[0])
    try:
        env.reset(seed=0)
        for _ in range(10):
            env.step(np.array([0.5, 0.2, 0.3, 0.1], np.float32))
        state = env.handover_state()
        assert set(state) == {"x0", "orientation", "v", "omega", "yaw"}
        env.reset(seed=3, options=json.loads(json.dumps(state)))
        again = env.handover_state()
        for k in state:
            assert np.allclose(again[k], state[k], atol=1e-6), k
    finally:
        env.close()


def test_finetune_trains_the_pieces_that_failed_from_their_handovers(trained, tmp_path, monkeypatch):
    """finetune: one piece 'failed' from two hand-overs (patched recording, so that the test does
    not depend on how well the tiny policies fly): it is trained from its policy with those
    starts; the others are copied; the new folder evaluates."""
    from mvltl.training import handovers

    out, _ = trained
    policy = ChainedPolicy.load(out)
    real = handovers.record_handovers(policy, 2, seed=5, progress=False)
    for key, recorded in real.items():
        assert key in policy.by_key and 1 <= len(recorded) <= 2
        assert all(outcome in ("reached", "timeout", "collision") and "x0" in state for state, outcome in recorded)
    victim = policy.order()[1]
    env = tasks.make_eval_env(policy.by_key[victim][0])
    states = []
    try:
        for s in (1, 2):
            env.reset(seed=s)
            states.append(env.handover_state())
    finally:
        env.close()
    original = handovers.record_handovers

    def patched(policy, episodes, seed=0, progress=True):
        rec = {key: [(state, "reached") for state, _ in recorded]                 # the real states,
               for key, recorded in original(policy, episodes, seed, progress).items()}  # all handed over,
        rec[victim] = [(state, "collision") for state in states]                  # but the victim's
        return rec

    monkeypatch.setattr(handovers, "record_handovers", patched)
    new = tmp_path / "ft"
    manifest = handovers.finetune(policy, out, new, episodes=2, steps=600, workers=1, progress=False)
    summary = {p["name"]: p for p in json.loads((new / handovers.HANDOVERS).read_text())["pieces"]}
    tuned = [j for j in manifest["jobs"] if j["job"]["init_model"]]
    assert [tuple((j["job"]["index"], j["job"]["piece"])) for j in tuned] == [victim]
    job = tuned[0]["job"]
    assert len(job["start_states"]) == 2 and job["config"]["steps"] == 600
    assert Path(job["init_model"]).parent.parent == out.resolve()
    rows = (Path(job["out_dir"]) / "log.csv").read_text().splitlines()
    assert rows[-1].split(",")[0] == "600"
    for entry in manifest["jobs"]:
        name = Path(entry["job"]["out_dir"]).name
        assert summary[name]["finetuned"] == bool(entry["job"]["init_model"])
        if not entry["job"]["init_model"]:
            assert (new / name / "model.zip").read_bytes() == (out / name / "model.zip").read_bytes()
    result = evaluate_chain(ChainedPolicy.load(new), 1, progress=False)
    assert result["episodes"] == 1
    with pytest.raises(ValueError, match="folder of their own"):
        handovers.finetune(policy, out, out, episodes=1)



# ----------------------------------------------------------------------------- residual policy, held-out choice

@pytest.mark.parametrize("trainer", ["batched", "sb3"])
def test_residual_actor_at_initialisation_is_the_prior(tiny, tmp_path, trainer):
    """The residual policy's deterministic action is 0 before any update: the chain it makes
    drives exactly as the chain of priors (``ChainedPolicy.load(..., prior=True)``)."""
    from stable_baselines3 import SAC

    from mvltl.training import batched, worker

    _, spec, plan = tiny
    job = tasks.jobs_for_plan(plan, spec, "car", "tube", TrainConfig(**TINY_CONFIG), str(tmp_path))[0]
    env = tasks.make_eval_env(job)
    od, ad = env.observation_space.shape[0], env.action_space.shape[0]
    if trainer == "batched":
        model = batched.BatchedSAC(2, od, ad, job.train_config.net)
        model.reset_slot(1, 7)
        model.residual_init(1, 0.3)
        actor = model.numpy_actor(1)
        out = model.actor.forward(torch.zeros(2, 1, od), model.actor.flat.detach())
        assert torch.allclose(out[1, 0, ad:], torch.full((ad,), math.log(0.3)))     # the warm-up's spread
    else:
        sac = SAC("MlpPolicy", tasks.make_training_env(job), seed=0, device="cpu", **job.train_config.sac_kwargs())
        worker._residual_init_sb3(sac, 0.3)
        actor = sac
    prior_env = tasks.make_eval_env(job, prior=True)
    for seed in range(3):
        obs, info = env.reset(seed=seed)
        prior_env.reset(seed=seed)
        while True:
            a, _ = actor.predict(obs, deterministic=True)
            assert np.allclose(a, 0.0, atol=1e-7)
            obs, _, t, tr, info = env.step(a)
            _, _, t2, tr2, info2 = prior_env.step(np.zeros(ad, np.float32))
            assert np.allclose(info["x"], info2["x"])
            if t or tr:
                break
    env.close()
    prior_env.close()


def test_results_compare_the_kept_policy_with_the_prior_on_heldout_starts(trained):
    _, manifest = trained
    for r in manifest["results"]:
        h = r["heldout"]
        assert h["episodes"] == TINY_CONFIG.get("heldout_episodes", 20) and h["seed"] != 10_000
        assert h["kept"] in ("best", "final") and 0.0 <= h["prior_success"] <= 1.0
        assert h["success"] == (h["final_success"] if h["kept"] == "final" else h["best_success"])
        assert h["success"] >= min(h["best_success"], h["final_success"])


def test_protocols_and_their_defaults():
    paper, product = TrainConfig.for_protocol("paper"), TrainConfig.for_protocol("product")
    assert (paper.residual, paper.start_along, paper.split_length, paper.lookahead) == (False, 0.0, 0.0, 0)
    assert product == TrainConfig() and product.residual and product.start_along > 0
    assert load_config(None, protocol="paper", steps=5).steps == 5 and not load_config(None, protocol="paper").residual
    with pytest.raises(ValueError, match="protocol"):
        TrainConfig.for_protocol("magic")
    with pytest.raises(ValueError, match="dynamics"):
        TrainConfig(dynamics="windy")
    with pytest.raises(ValueError, match="start_along"):
        TrainConfig(start_along=1.5)


def test_an_unwritable_target_is_named_not_its_temporary_file(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    target = blocker / "plan.json"             # its folder is a file: no temporary file can be made there
    with pytest.raises(OSError) as e:
        atomic.atomic_write_text(target, "{}")
    assert str(e.value).startswith(f"{target}: cannot write") and ".tmp" not in str(e.value)


def _board_scalars(folder: Path) -> dict[str, list[tuple[int, float]]]:
    """Every scalar of one TensorBoard run, read as TensorBoard reads it (purged events hidden)."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(folder))
    acc.Reload()
    return {tag: [(e.step, e.value) for e in acc.Scalars(tag)] for tag in acc.Tags()["scalars"]}


@pytest.mark.parametrize("trainer", ["batched", "sb3"])
def test_tensorboard_gets_each_pieces_scalars_for_both_trainers(tiny, tmp_path, trainer):
    from mvltl.cli import main

    spec_file, _, plan = tiny
    plan.save(tmp_path / "plan.json")
    (tmp_path / "cfg.json").write_text(json.dumps(dict(TINY_CONFIG, steps=600, eval_every=300, checkpoint_every=300,
                                                       learning_starts=100)))
    assert main(["train", str(tmp_path / "plan.json"), str(spec_file), "--robot", "car", "--segments", "0",
                 "--trainer", trainer, "--config", str(tmp_path / "cfg.json"), "--quiet", "--workers", "1",
                 "--out", str(tmp_path / "t"), "--tensorboard", str(tmp_path / "tb")]) == 0
    runs = sorted(p for p in (tmp_path / "tb").iterdir())
    pieces = sorted(p.name for p in (tmp_path / "t").glob("segment_00*"))
    assert [r.name for r in runs] == pieces                     # one run per piece, named as its folder
    scalars = _board_scalars(runs[0])
    assert [s for s, _ in scalars["eval/success_rate"]] == [300, 600]
    for tag in ("eval/mean_reward", "eval/collisions", "train/ent_coef", "train/actor_loss", "train/critic_loss",
                "time/fps", "rollout/ep_rew_mean"):
        assert tag in scalars, tag
    with open(tmp_path / "t" / pieces[0] / "log.csv") as f:
        log = list(csv.DictReader(f))
    assert [v for _, v in scalars["eval/mean_reward"]] == pytest.approx([float(r["eval_return"]) for r in log], rel=1e-5)
    assert all(v > 0 for _, v in scalars["train/ent_coef"]) and all(v > 0 for _, v in scalars["time/fps"])


def test_tensorboard_resume_keeps_one_curve(tiny, tmp_path):
    """A resumed piece continues its run: what was logged after the checkpoint is purged, as
    log.csv drops those rows, so every step appears once."""
    from mvltl.training import train_plan

    _, spec, plan = tiny
    cfg = dict(TINY_CONFIG, steps=600, eval_every=200, checkpoint_every=400, learning_starts=100,
               tensorboard=str(tmp_path / "tb"))
    train_plan(plan, spec, "car", "tube", TrainConfig(**cfg), tmp_path / "t", segments=[0], workers=1, progress=False)
    piece = sorted((tmp_path / "t").glob("segment_00*"))[0]
    assert [s for s, _ in _board_scalars(tmp_path / "tb" / piece.name)["eval/success_rate"]] == [200, 400, 600]
    # back to the checkpoint at 400 (as a run killed after its evaluation at 600 would be)
    record = checkpoint.load_checkpoint(piece)
    assert record["steps"] == 600
    train_plan(plan, spec, "car", "tube", TrainConfig(**dict(cfg, steps=800)), tmp_path / "t", segments=[0],
               workers=1, progress=False, resume=True)
    steps = [s for s, _ in _board_scalars(tmp_path / "tb" / piece.name)["eval/success_rate"]]
    assert steps == [200, 400, 600, 800]


def test_tensorboard_option_is_checked():
    with pytest.raises(ValueError, match="tensorboard must be a folder path"):
        TrainConfig(tensorboard="")
    with pytest.raises(ValueError, match="tensorboard must be a folder path"):
        TrainConfig(tensorboard=3)


def test_tensorboard_purges_what_a_resume_does_again(tmp_path):
    from mvltl.training.board import open_board

    def row(steps, value):
        return dict(steps=steps, wall_s=steps / 100, train_return="", eval_success=value, eval_return=value,
                    eval_collisions=0)

    first = open_board(str(tmp_path), tmp_path / "segment_00", 0, 0)
    for s in (200, 400, 600):
        first.evaluation(row(s, 0.0), {})
    first.close()
    again = open_board(str(tmp_path), tmp_path / "segment_00", 0, 401)    # resumed from the checkpoint at 400
    for s in (600, 800):
        again.evaluation(row(s, 1.0), {})
    again.close()
    assert _board_scalars(tmp_path / "segment_00")["eval/success_rate"] == [(200, 0.0), (400, 0.0), (600, 1.0), (800, 1.0)]
    restarted = open_board(str(tmp_path), tmp_path / "segment_00", 1, 0)
    restarted.evaluation(row(200, 0.5), {})
    restarted.close()
    assert _board_scalars(tmp_path / "segment_00" / "attempt_1")["eval/success_rate"] == [(200, 0.5)]


def _recorded_chain_observations(train_dir, count: int):
    """``count`` observations the chained policy met in its own runs, each with the piece that saw
    it and the action it sent."""
    policy = ChainedPolicy.load(train_dir)
    seen = []

    class Recorder:
        def __init__(self, name, actor):
            self.name, self.actor = name, actor

        def predict(self, obs, deterministic=True):
            action, state = self.actor.predict(obs, deterministic=deterministic)
            seen.append((self.name, np.asarray(obs, np.float32).copy(), np.asarray(action, np.float32).copy()))
            return action, state

    policy.by_key = {k: (job, Recorder(job.name, actor)) for k, (job, actor) in policy.by_key.items()}
    seed = 0
    while len(seen) < count:
        policy.run(seed=seed)
        seed += 1
    return seen[:count]


@pytest.mark.parametrize("fmt", ["onnx", "torchscript"])
def test_exported_actors_give_the_chains_actions(trained, tmp_path, fmt):
    from mvltl.cli import main

    out, _ = trained
    assert main(["export", str(out), "--format", fmt, "--out", str(tmp_path / "x")]) == 0
    chain = json.loads((tmp_path / "x" / "chain.json").read_text())
    pieces = {p["name"]: p for p in chain["pieces"]}
    assert chain["robot"]["name"] == "car" and len(chain["robot"]["action"]) == chain["robot"]["action_dim"] == 2
    assert set(chain["order"]) == set(pieces) and chain["order"][0] == "segment_00"
    for p in pieces.values():      # the layout covers the observation exactly, in order
        assert sum(part["size"] for part in p["observation"]) == p["observation_dim"] == len(p["observation_low"])
        assert [part["first"] for part in p["observation"]] == list(
            np.cumsum([0] + [part["size"] for part in p["observation"]])[:-1])
        assert p["residual"] == {"on": True, "scale": 0.5}
        assert p["goal"]["kind"] in ("region", "ball")
    final = [p for p in pieces.values() if "transition" in p["goal"]]
    assert final and any(p["goal"]["transition"]["label"] for p in final)

    if fmt == "onnx":
        import onnxruntime

        sessions = {n: onnxruntime.InferenceSession(str(tmp_path / "x" / p["model"]), providers=["CPUExecutionProvider"])
                    for n, p in pieces.items()}

        def act(name, obs):
            return sessions[name].run(["action"], {"obs": obs})[0]
    else:
        import torch

        with warnings.catch_warnings():     # (torch 2.13 deprecates TorchScript; libtorch still loads it)
            warnings.simplefilter("ignore", DeprecationWarning)
            modules = {n: torch.jit.load(str(tmp_path / "x" / p["model"])) for n, p in pieces.items()}

        def act(name, obs):
            with torch.no_grad():
                return modules[name](torch.from_numpy(obs)).numpy()

    seen = _recorded_chain_observations(out, 1000)
    for name in {n for n, _, _ in seen}:
        obs = np.stack([o for n, o, _ in seen if n == name])
        expected = np.stack([a for n, _, a in seen if n == name])
        np.testing.assert_allclose(act(name, obs), expected, atol=1e-5)     # a batch of them at once


def test_export_errors_are_clear(tmp_path, trained):
    from mvltl.cli import main

    assert main(["export", str(tmp_path)]) == 2            # no train.json
    with pytest.raises(SystemExit):
        main(["export", str(trained[0]), "--format", "tflite"])


def test_train_json_holds_the_plan_and_spec_once_and_reads_older_files(trained, tmp_path):
    """Before: one copy of the plan and spec per job (258 KB for the 13-piece demo)."""
    from mvltl.training.manifest import read_manifest

    out, manifest = trained
    raw = json.loads((out / "train.json").read_text())
    plan_text = manifest["jobs"][0]["job"]["plan_json"]
    assert len(raw["jobs"]) > 1 and raw["plans"] == [plan_text] and len(raw["specs"]) == 1
    assert all("plan_json" not in e["job"] and e["job"]["plan_ref"] == 0 for e in raw["jobs"])
    assert (out / "train.json").read_text().count('\\"segments\\"') == 1      # the plan's text, once
    # an older train.json, the texts inline in every job, reads the same
    copy = tmp_path / "old"
    shutil.copytree(out, copy)
    for e in raw["jobs"]:
        e["job"]["spec_json"], e["job"]["plan_json"] = raw["specs"][e["job"].pop("spec_ref")], raw["plans"][
            e["job"].pop("plan_ref")]
    del raw["specs"], raw["plans"]
    (copy / "train.json").write_text(json.dumps(raw))
    assert [e["job"] for e in read_manifest(copy)["jobs"]] == [
        dict(e["job"], out_dir=str(copy / Path(e["job"]["out_dir"]).name)) for e in read_manifest(out)["jobs"]]
    assert ChainedPolicy.load(copy).order() == ChainedPolicy.load(out).order()
