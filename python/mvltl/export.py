"""Export a trained chain for a robot: each piece's actor as ONNX or TorchScript, and the chain
(``chain.json``) a C++ or ROS node needs to run it without Python (``mvltl export``).

What the exported actor is: the deterministic SAC policy, ``obs -> tanh(mu(obs))``, one float32
row of the observation in, one action in [-1, 1] out (input ``obs`` of shape (batch, obs_dim),
output ``action`` of shape (batch, act_dim)). These are exactly the actions the chained policy
sends its env (``chain.drive``); a test checks that on 1,000 observations of a chain run.

What ``chain.json`` holds, so that a node can build the observation and act on it:

* ``robot``: its name, control period ``dt``, ``action`` (one line per component: what a
  value of 1 commands) and ``state`` (what each state component of the observation is);
* ``order``: the pieces in execution order (prefix, then ``laps`` rounds of the suffix);
* per piece (``pieces``): its model file, ``observation`` layout (``SegmentEnv.observation_layout``:
  parts, first index, size, meaning; the whole vector is clipped to ``observation_low`` /
  ``observation_high``), ``residual`` (when on, the action sent to the robot is
  ``clip(prior + scale * actor(obs), -1, 1)``, with the prior's action also in the observation),
  the path it follows (``waypoints``; the tube's ``ball_radius``) and its ``goal``: a region of
  the spec (all of the listed shapes, closed) or a ball, and for the piece that ends a segment
  the automaton transition ``q -> q_next`` its goal label takes.

The path-following prior (``SegmentEnv.prior_action``) is a few lines per robot: car, pure
pursuit toward the next target, ``[max(-0.3, cos a), 1.5 a]`` with ``a`` the heading error;
quadrotor, unit velocity toward it, ``[u_x, u_y, u_z VXY_MAX / VZ_MAX, 0]``.
"""
from __future__ import annotations

import json
import logging
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import atomic_write, atomic_write_text

__all__ = ["FORMATS", "actor_module", "export_chain"]

FORMATS = {"onnx": ".onnx", "torchscript": ".pt"}
CHAIN_FILE = "chain.json"
EXPORT_VERSION = 1


def actor_module(actor):
    """A ``torch.nn.Module`` computing ``actor`` (a ``training.batched.NumpyActor``: hidden layers
    with ReLU, then the mean head) followed by tanh: the deterministic action."""
    import torch

    class Actor(torch.nn.Module):
        def __init__(self):
            super().__init__()
            layers = []
            for j, (w, b) in enumerate(actor.layers):
                lin = torch.nn.Linear(w.shape[0], w.shape[1])
                with torch.no_grad():
                    lin.weight.copy_(torch.from_numpy(np.ascontiguousarray(w.T)))
                    lin.bias.copy_(torch.from_numpy(np.asarray(b)))
                layers.append(lin)
                if j < len(actor.layers) - 1:
                    layers.append(torch.nn.ReLU())
            self.net = torch.nn.Sequential(*layers)

        def forward(self, obs):
            return torch.tanh(self.net(obs)[..., :actor.act_dim])

    return Actor().eval()


def _save_actor(module, obs_dim: int, fmt: str, path: Path) -> None:
    import torch

    example = torch.zeros(1, obs_dim)
    if fmt == "torchscript":
        with warnings.catch_warnings():      # (torch 2.13 deprecates tracing; libtorch still loads it)
            warnings.simplefilter("ignore", DeprecationWarning)
            traced = torch.jit.trace(module, example)
        atomic_write(path, lambda tmp: traced.save(str(tmp)))
        return
    import importlib.util

    if importlib.util.find_spec("onnx") is None or importlib.util.find_spec("onnxscript") is None:
        # (torch's exporter needs both; a clear message instead of torch's)
        raise RuntimeError("--format onnx needs the onnx and onnxscript packages: .venv/bin/pip install onnx "
                           "onnxscript (or the 'export' extra); --format torchscript needs neither")

    def write(tmp) -> None:
        # (torch's exporter logs that torchvision's operators are skipped, and warns of its own
        # deprecations: neither concerns an MLP)
        quiet = logging.getLogger("torch.onnx")
        level = quiet.level
        quiet.setLevel(logging.ERROR)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                program = torch.onnx.export(module, (example,), input_names=["obs"], output_names=["action"],
                                            dynamic_shapes={"obs": {0: torch.export.Dim("batch")}}, dynamo=True,
                                            verbose=False)
        finally:
            quiet.setLevel(level)
        program.save(str(tmp))

    atomic_write(path, write)


def _goal(job, reward) -> dict:
    goal = reward.goal_spec
    out: dict[str, Any] = ({"kind": "region", "shapes": goal.region} if goal.region is not None else
                           {"kind": "ball", "center": goal.point.tolist(), "radius": goal.radius})
    if job.index >= 0 and job.final_piece:
        seg = job.plan.segments[job.index]
        out["transition"] = dict(q=seg.q, q_next=seg.q_next, label=list(seg.goal_label), goal=seg.goal,
                                 rule="the label at the robot's position takes q -> q_next at no more than the "
                                      "plan's violation cost for it")
    return out


def _piece_record(job, env, model_file: str) -> dict:
    reward = env.reward
    record = dict(name=job.name, segment=job.index, piece=job.piece, reward=job.reward, model=model_file,
                  observation=env.observation_layout(), observation_dim=int(env.observation_space.shape[0]),
                  observation_low=env.observation_space.low.tolist(),
                  observation_high=env.observation_space.high.tolist(),
                  residual=dict(on=env.residual, scale=env.residual_scale),
                  step_limit=int(env.max_steps),
                  waypoints=np.asarray(getattr(reward, "waypoints", env.waypoints)).tolist())
    if hasattr(reward, "radius") and hasattr(reward, "waypoints"):
        record["ball_radius"] = float(reward.radius)
    if hasattr(reward, "goal_spec"):
        record["goal"] = _goal(job, reward)
    return record


def export_chain(train_dir: str | Path, out_dir: str | Path, fmt: str = "onnx", laps: int | None = None) -> Path:
    """Write every piece's actor of the chain in ``train_dir`` (``mvltl train``'s folder) to
    ``out_dir`` in ``fmt`` (``FORMATS``) and ``chain.json`` beside them; returns its path."""
    from .chain import ChainedPolicy
    from .training.tasks import make_eval_env

    if fmt not in FORMATS:
        raise ValueError(f"unknown export format {fmt!r} (expected one of {', '.join(FORMATS)})")
    chain = ChainedPolicy.load(train_dir, laps=laps)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pieces, robot = [], None
    for job, actor in sorted(chain.by_key.values(), key=lambda ja: ja[0].key):
        if not hasattr(actor, "layers"):
            raise ValueError(f"{job.name}: its policy is not a plain MLP actor (gSDE?); it cannot be exported")
        env = make_eval_env(job)
        try:
            file_name = job.name + FORMATS[fmt]
            _save_actor(actor_module(actor), int(env.observation_space.shape[0]), fmt, out / file_name)
            pieces.append(_piece_record(job, env, file_name))
            if robot is None:
                robot = dict(name=env.robot_name, dt=float(env.dt), action=list(env.action_names),
                             action_dim=int(env.action_dim), state=list(env.state_names),
                             dynamics=job.train_config.dynamics)
        finally:
            env.close()
    names = {job.key: job.name for job, _ in chain.by_key.values()}
    record = dict(version=EXPORT_VERSION, format=fmt, source=str(Path(train_dir).resolve()), robot=robot,
                  laps=chain.executed_laps, order=[names[k] for k in chain.order()], pieces=pieces,
                  start=json.loads(chain.jobs[0].spec_json)["start"])
    return atomic_write_text(out / CHAIN_FILE, json.dumps(record, indent=1) + "\n")
