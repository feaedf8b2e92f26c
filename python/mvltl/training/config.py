"""Training hyper-parameters (one SAC run per segment) and how to read them from a file.

Defaults are the ones measured fastest to success on a 2-core CPU (docs/training.md,
``benchmarks/training.py``); SB3's own SAC defaults are ``TrainConfig.sb3_defaults()``.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass
from typing import Any, Mapping

__all__ = ["N_BAR_CHOICES", "PROTOCOLS", "TrainConfig", "load_config"]

#: ``TrainConfig.discount``: the default discount per 0.1 s of control (the car's period).
GAMMA_PER_TENTH = 0.99

#: ``TrainConfig.n_bar``: the nominal steps (the paper's, the default), or the env's step limit.
N_BAR_CHOICES = ("nominal", "step-limit")


@dataclass
class TrainConfig:
    """SAC (stable-baselines3) settings for one segment, plus the run's bookkeeping.

    ``steps``: environment steps per segment (the budget). ``utd``: gradient updates per
    environment step (SB3's ``gradient_steps / train_freq``; below 1 trains every ``1/utd``
    steps). ``reward_scale``: rewards are multiplied by ``reward_scale / r_plus_plus`` of the
    segment (a positive factor: the optimal policies and Theorem 1's inequality are unchanged,
    and the goal is worth ``reward_scale`` whatever the segment's horizon); 0 disables it.
    ``warmup_prior``: during the ``learning_starts`` warm-up, act with the env's naive
    ``heuristic_action`` (steer toward the next waypoint) plus Gaussian noise of this standard
    deviation instead of uniform random actions (0: SB3's uniform warm-up).
    ``train_freq``: env steps between training phases (each of ``utd * train_freq`` updates).
    ``use_sde`` / ``sde_sample_freq``: SB3's generalised state-dependent exploration instead of
    white noise; SB3 draws new exploration noise at every training phase (and every
    ``sde_sample_freq`` steps when > 0), so with ``train_freq`` k the noise holds for k steps.
    ``collision_penalty``: r- = -collision_penalty * r++ (tube and NED; eq. 8 only needs r- < 0).
    ``eval_every`` / ``eval_episodes``: deterministic evaluations (success rate in the CSV log).
    ``checkpoint_every``: steps between atomic checkpoints (a killed run loses at most that many).
    ``restart_after`` / ``attempts``: an attempt whose evaluations have all failed after
    ``restart_after`` steps starts over with a new seed, up to ``attempts`` attempts (0: never).
    ``target_success``: a segment stops early once an evaluation reaches it (1 disables the stop
    below perfection; ``None`` never stops early). ``plateau_evals`` / ``plateau_success``: with
    early stopping on (``target_success`` set), a segment also stops once its best evaluation is
    at least ``plateau_success`` and the last ``plateau_evals`` evaluations did not reach it again
    (SAC's evaluations swing: a piece at 90 % can spend its whole budget without reaching 100 %
    while its best policy, the one kept, already does its job; 0: off).
    ``prior_imitation``: at the end of the warm-up, fit the actor to the warm-up's transitions
    (the warm-up prior plus its noise) with that many behaviour-cloning steps, so SAC starts
    from the prior's policy; ``critic_warmup``: for that many updates after the warm-up only the
    critics learn (the actor keeps that policy while its critic learns its value). Both 0 by
    default; the quadrotor demo uses 1000 / 1000 (docs/training.md). Batched trainer only.
    ``lookahead``: the policy also observes the
    next that many targets of its reward (the waypoints ahead of its best ball; NED: the goal)
    relative to the robot (docs/envs.md); 0 for the paper's bare observation.
    ``rays``: the policy also observes the range to the nearest obstacle or bound along that many
    rays spread around it in its own frame, seeing ``ray_range`` m (docs/envs.md, "Range
    sensing"); 0: off (the paper's observation).
    ``split_length``: segments longer than this (m) are trained as pieces of about this length
    (0: the paper's decomposition only, see pieces.split_segment).
    ``tube_spacing``: the tube's waypoints are resampled at equal steps of at most this (m;
    ``pieces.resample_segment``): every ball then pays for the same length of path. ``None``:
    the planner's step η of the spec (``planner.step``, as the paper's tube is the tree's
    waypoints about one step apart); 0: the plan's own waypoints (bunched where rewiring met a
    goal: crawling there paid more than driving).
    ``start_along``: the share of training episodes that start further along the path, moving
    along it at 0.5-1 x top speed (a reverse curriculum: the far end of a long path gets into
    the replay buffer); evaluations always start at the piece's start. 0: the paper's starts.
    ``arriving_starts``: a piece the chain hands over to starts moving along the direction the
    chain arrives from (within ``heading_noise``, at 0.5-1 x ``vel_scale`` x top speed), as the
    chain hands over; False: velocities uniform in +-``vel_scale`` x the maxima, reversing
    included (the paper's "randomised initial velocities"; under slow actuators many such
    starts cannot be recovered from in clutter, and the chain never hands over so).
    ``residual``: the policy's action is added to the env's path-following prior
    (``SegmentEnv.prior_action``) and the prior's action is part of the observation; the actor
    starts with a zero mean (the deterministic policy *is* the prior) and a spread of
    ``warmup_prior``, and its warm-up explores around the prior. False: plain SAC (the paper's).
    ``residual_scale``: the correction is ``residual_scale`` times the policy's action (in
    [-1, 1] per component): enough to steer against a bias or slow down, not to cancel the
    prior (with 1, a car piece at 95 % learnt to stand still before a narrow passage).
    ``dynamics``: the robot's physics (``envs.dynamics``: "nominal", "perturbed" or a mapping of
    its fields), unknown to the learner and to the prior, for training, evaluation and the chain.
    ``heldout_episodes``: at the end of a piece, its best-evaluated policy and its final one are
    run from that many held-out starts (other seeds than the periodic evaluations') and the
    better one is kept; the prior alone is run from the same starts, for comparison (0: off).
    ``pos_noise``: start spread (m, std) around the segment's first waypoint (None: half the goal
    radius of the segment that hands over, see pieces.start_noises). ``heading_noise``: initial
    heading spread (rad) around the direction the chain arrives from (pieces.arrival_headings);
    the chain's first unit starts in every direction.
    ``n_bar``: Theorem 1's step count n-bar that sets the tube's r++ (tube, G-RRT*):
    ``"nominal"``, the segment's nominal steps L / (v_max dt) (the paper's choice, the default),
    or ``"step-limit"``, the env's step limit (about 3x the nominal steps + 100; the default
    before 2026-12-17, kept as an ablation: its r+ is 4-12x weaker, docs/training.md).
    ``handover_share``: when a job carries recorded hand-over states (``mvltl finetune``), the
    share of its training and evaluation starts drawn from them.
    ``snapshot_every``: also keep the current policy every that many steps as
    ``snapshots/model_<steps>.zip`` (and at an early stop), for learning curves of the whole
    chain (``mvltl.experiments``); 0: none.
    ``tensorboard``: a folder for TensorBoard scalars, one run per piece (``training.board``:
    returns, evaluations, entropy coefficient, losses, steps/s); None: none.
    """

    steps: int = 60_000
    net: tuple[int, ...] = (64, 64)
    batch_size: int = 128
    buffer_size: int = 200_000
    gamma: float | None = None
    tau: float = 0.005
    learning_rate: float = 1e-3
    ent_coef: str | float = "auto"
    learning_starts: int = 2_000
    use_sde: bool = False
    warmup_prior: float = 0.3
    sde_sample_freq: int = -1
    utd: float = 1.0
    train_freq: int = 1
    reward_scale: float = 10.0
    collision_penalty: float = 1.0
    eval_every: int = 2_500
    eval_episodes: int = 20
    target_success: float | None = 0.95
    plateau_evals: int = 4
    prior_imitation: int = 0
    critic_warmup: int = 0
    plateau_success: float = 0.9
    checkpoint_every: int = 5_000
    restart_after: int = 15_000
    attempts: int = 3
    torch_threads: int = 1
    lookahead: int = 2
    rays: int = 0
    ray_range: float = 3.0
    split_length: float = 0.0
    tube_spacing: float | None = None
    start_along: float = 0.5
    arriving_starts: bool = True
    residual: bool = True
    residual_scale: float = 0.5
    target_entropy: float | None = None
    dynamics: Any = None
    heldout_episodes: int = 20
    pos_noise: float | None = None
    vel_scale: float = 1.0
    heading_noise: float = math.pi / 4
    time_slack: float = 3.0
    snapshot_every: int = 0
    handover_share: float = 0.5
    n_bar: str = "nominal"
    tensorboard: str | None = None

    def __post_init__(self) -> None:
        if isinstance(self.net, (str, bytes)) or not hasattr(self.net, "__iter__"):
            raise ValueError(f"net must be a list of layer widths, got {self.net!r}")
        self.net = tuple(int(n) for n in self.net)
        if self.target_success is not None and not isinstance(self.target_success, (int, float)):
            raise ValueError(f"target_success must be a number in (0, 1] or null, got {self.target_success!r}")
        self.validate()

    def validate(self) -> None:
        def positive_int(name: str, minimum: int = 1) -> None:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
                raise ValueError(f"training config: {name} must be an integer >= {minimum}, got {v!r}")

        def finite(name: str, allow_zero: bool, hint: str = "") -> None:
            """A finite number, > 0 (or >= 0 with ``allow_zero``; ``hint`` says what 0 means)."""
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0 \
                    or (v == 0 and not allow_zero):
                what = f">= 0{hint}" if allow_zero else "a finite number > 0"
                raise ValueError(f"training config: {name} must be {what}, got {v!r}")

        positive_int("lookahead", 0)
        positive_int("rays", 0)         # (at most envs.world.MAX_RAYS: the env checks)
        finite("ray_range", False)
        if not isinstance(self.use_sde, bool):
            raise ValueError(f"training config: use_sde must be true or false, got {self.use_sde!r}")
        if isinstance(self.sde_sample_freq, bool) or not isinstance(self.sde_sample_freq, int) \
                or self.sde_sample_freq < -1 or self.sde_sample_freq == 0:
            raise ValueError(f"training config: sde_sample_freq must be -1 or an integer >= 1, got {self.sde_sample_freq!r}")
        for name in ("steps", "train_freq", "batch_size", "buffer_size", "eval_every", "eval_episodes",
                     "checkpoint_every", "torch_threads"):
            positive_int(name)
        positive_int("learning_starts", 0)
        positive_int("restart_after", 0)
        positive_int("snapshot_every", 0)
        positive_int("attempts")
        positive_int("plateau_evals", 0)
        positive_int("prior_imitation", 0)
        positive_int("critic_warmup", 0)
        if isinstance(self.plateau_success, bool) or not isinstance(self.plateau_success, (int, float)) \
                or not 0.0 < self.plateau_success <= 1.0:
            raise ValueError(f"training config: plateau_success must be in (0, 1], got {self.plateau_success!r}")
        if not self.net or any(n < 1 for n in self.net):
            raise ValueError(f"training config: net must list positive layer widths, got {self.net!r}")
        for name, lo, hi in (("gamma", 0.0, 1.0), ("tau", 0.0, 1.0)):
            v = getattr(self, name)
            if name == "gamma" and v is None:
                continue
            if not (isinstance(v, (int, float)) and lo < v < hi or (name == "tau" and v == 1.0)):
                raise ValueError(f"training config: {name} must be in ({lo}, {hi}), got {v!r}")
        for name in ("learning_rate", "utd", "time_slack", "heading_noise", "collision_penalty", "residual_scale"):
            finite(name, allow_zero=False)
        finite("vel_scale", allow_zero=True)
        finite("warmup_prior", allow_zero=True, hint=" (0: uniform warm-up)")
        finite("split_length", allow_zero=True, hint=" (0: no split)")
        if self.tube_spacing is not None:
            finite("tube_spacing", allow_zero=True, hint=" (0: the plan's own waypoints), or null")
        if isinstance(self.start_along, bool) or not isinstance(self.start_along, (int, float)) \
                or not 0.0 <= self.start_along <= 1.0:
            raise ValueError(f"training config: start_along must be in [0, 1], got {self.start_along!r}")
        if not isinstance(self.arriving_starts, bool):
            raise ValueError(f"training config: arriving_starts must be true or false, got {self.arriving_starts!r}")
        if not isinstance(self.residual, bool):
            raise ValueError(f"training config: residual must be true or false, got {self.residual!r}")
        positive_int("heldout_episodes", 0)
        if self.target_entropy is not None and (isinstance(self.target_entropy, bool) or not isinstance(
                self.target_entropy, (int, float)) or not math.isfinite(self.target_entropy)):
            raise ValueError(f"training config: target_entropy must be a number or null, got {self.target_entropy!r}")
        if not (self.dynamics is None or isinstance(self.dynamics, (str, Mapping))):
            raise ValueError(f"training config: dynamics must be 'nominal', 'perturbed' or a mapping, "
                             f"got {self.dynamics!r}")
        if isinstance(self.dynamics, str) and self.dynamics not in ("nominal", "perturbed"):
            raise ValueError(f"training config: dynamics must be 'nominal', 'perturbed' or a mapping, "
                             f"got {self.dynamics!r}")
        finite("reward_scale", allow_zero=True, hint=" (0: off)")
        if isinstance(self.ent_coef, str):
            init = self.ent_coef[5:] if self.ent_coef.startswith("auto_") else None
            ok = self.ent_coef == "auto"
            if init is not None:
                try:
                    ok = math.isfinite(float(init)) and float(init) > 0
                except ValueError:
                    ok = False
            if not ok:
                raise ValueError(f"training config: ent_coef must be a number, 'auto' or 'auto_<initial value>', "
                                 f"got {self.ent_coef!r}")
        elif not isinstance(self.ent_coef, (int, float)) or not math.isfinite(self.ent_coef) or self.ent_coef < 0:
            raise ValueError(f"training config: ent_coef must be a finite number >= 0, got {self.ent_coef!r}")
        if self.target_success is not None and not (0.0 < float(self.target_success) <= 1.0):
            raise ValueError(f"training config: target_success must be in (0, 1] or null, "
                             f"got {self.target_success!r}")
        if self.tensorboard is not None and (not isinstance(self.tensorboard, str) or not self.tensorboard
                                             or "\0" in self.tensorboard):
            raise ValueError(f"training config: tensorboard must be a folder path or null, got {self.tensorboard!r}")
        if self.n_bar not in N_BAR_CHOICES:
            raise ValueError(f"training config: n_bar must be one of {', '.join(N_BAR_CHOICES)}, got {self.n_bar!r}")
        if not (isinstance(self.handover_share, (int, float)) and 0.0 <= self.handover_share <= 1.0):
            raise ValueError(f"training config: handover_share must be in [0, 1], got {self.handover_share!r}")
        if self.pos_noise is not None and (not math.isfinite(self.pos_noise) or self.pos_noise < 0):
            raise ValueError(f"training config: pos_noise must be >= 0 or null, got {self.pos_noise!r}")

    def discount(self, robot: str | None = None) -> float:
        """SAC's gamma: ``gamma``, or when None the same discount per second for every robot,
        ``GAMMA_PER_TENTH ** (dt / 0.1 s)`` with the robot's control period dt (car 0.1 s: 0.99;
        quadrotor 1/30 s: 0.9967). With 0.99 at the quadrotor's 30 Hz a goal 11 m away (341 steps)
        was worth 3 % of its reward at the start and Theorem 1's r++ made each ball 1/600 of it;
        its pieces learnt under perturbed dynamics only with the per-second discount."""
        if self.gamma is not None:
            return float(self.gamma)
        if robot is None:
            return GAMMA_PER_TENTH
        from mvltl.envs import env_class

        return float(GAMMA_PER_TENTH ** (env_class(robot).dt / 0.1))

    def entropy_target(self, act_dim: int) -> float:
        """SAC's target entropy: ``target_entropy``, or SB3's ``-act_dim`` when None."""
        return -float(act_dim) if self.target_entropy is None else float(self.target_entropy)

    # SB3 arguments -------------------------------------------------------------------------
    def sac_kwargs(self, robot: str | None = None) -> dict[str, Any]:
        """Keyword arguments for ``stable_baselines3.SAC`` (``robot``: for the default gamma)."""
        if self.utd * self.train_freq >= 1:
            train_freq, gradient_steps = self.train_freq, max(1, int(round(self.utd * self.train_freq)))
        else:
            train_freq, gradient_steps = max(1, int(round(1 / self.utd))), 1
        return dict(
            learning_rate=self.learning_rate,
            buffer_size=self.buffer_size,
            learning_starts=self.learning_starts,
            batch_size=self.batch_size,
            tau=self.tau,
            gamma=self.discount(robot),
            train_freq=train_freq,
            gradient_steps=gradient_steps,
            ent_coef=self.ent_coef,
            target_entropy="auto" if self.target_entropy is None else float(self.target_entropy),
            use_sde=bool(self.use_sde),
            sde_sample_freq=int(self.sde_sample_freq),
            policy_kwargs=dict(net_arch=list(self.net)),
        )

    @classmethod
    def sb3_defaults(cls, **overrides: Any) -> "TrainConfig":
        """SB3 2.x's own SAC defaults (256x256, lr 3e-4, one update per step, uniform warm-up, no
        reward scale)."""
        base = dict(net=(256, 256), batch_size=256, buffer_size=1_000_000, learning_rate=3e-4,
                    learning_starts=100, utd=1.0, tau=0.005, gamma=0.99, reward_scale=0.0, warmup_prior=0.0)
        base.update(overrides)
        return cls(**base)

    @classmethod
    def for_protocol(cls, protocol: str = "product", **overrides: Any) -> "TrainConfig":
        """The defaults of a learning protocol (``PROTOCOLS``): ``product`` (the defaults: pieces,
        starts along the path, the residual policy over the prior) or ``paper`` (the paper's
        method: whole segments, the paper's observation, plain SAC from the paper's starts)."""
        if protocol not in PROTOCOLS:
            raise ValueError(f"unknown protocol {protocol!r} (expected one of {', '.join(PROTOCOLS)})")
        return cls(**{**PROTOCOLS[protocol], **overrides})

    def replace(self, **changes: Any) -> "TrainConfig":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        d["net"] = list(self.net)
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], what: str = "training config") -> "TrainConfig":
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise ValueError(f"{what}: unknown key(s) {', '.join(unknown)} (known: {', '.join(sorted(known))})")
        try:
            return cls(**dict(d))
        except (TypeError, ValueError) as e:
            message = str(e).removeprefix("training config: ")
            raise ValueError(f"{what}: {message}") from None


#: ``TrainConfig.for_protocol``: each protocol's changes to the defaults (``product`` is the defaults).
PROTOCOLS: dict[str, dict[str, Any]] = {
    "product": {},
    "paper": dict(lookahead=0, start_along=0.0, arriving_starts=False, residual=False,
                  heading_noise=math.pi / 2),
}


def load_config(path: str | os.PathLike[str] | None = None, protocol: str = "product",
                **overrides: Any) -> TrainConfig:
    """A ``TrainConfig`` from a YAML or JSON file (any subset of the fields) over the defaults of
    ``protocol``, with ``overrides`` (``None`` values ignored) on top. No path: the defaults."""
    if protocol not in PROTOCOLS:
        raise ValueError(f"unknown protocol {protocol!r} (expected one of {', '.join(PROTOCOLS)})")
    data: dict[str, Any] = dict(PROTOCOLS[protocol])
    if path is not None:
        from mvltl import _core

        text = _core.read_input_file(os.fspath(path))      # size, UTF-8, FIFO and NUL checks, naming the file
        try:
            if str(path).endswith(".json"):
                data = json.loads(text)
            else:
                import yaml

                data = yaml.safe_load(text) or {}
        except Exception as e:  # noqa: BLE001 - any parse error becomes one clear message
            raise ValueError(f"{path}: cannot parse the training config: {e}") from None
        if not isinstance(data, dict):
            raise ValueError(f"{path}: the training config must be a mapping of keys to values")
        data = {**PROTOCOLS[protocol], **data}
    data.update({k: v for k, v in overrides.items() if v is not None})
    return TrainConfig.from_dict(data, what=str(path) if path else "training config")
