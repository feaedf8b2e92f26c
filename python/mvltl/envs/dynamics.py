"""Perturbed dynamics: how far each robot's real physics may differ from its nominal model.

The learner never sees the dynamics (the paper's opaque box), and the env's path-following prior
(``SegmentEnv.prior_action``: steer or fly at the next waypoint) knows none of it either. Under the
nominal dynamics that prior already follows every planned path of the examples; a perturbation is
where a learned policy has something to add (docs/training.md, "Value of learning").

``dynamics_for(robot, value)`` reads a config value: ``None`` or ``"nominal"`` (no change),
``"perturbed"`` (the robot's preset below), or a mapping of the fields of the robot's class
(unknown keys and out-of-range values are a ``ValueError`` naming the key).

Car (``CarDynamics``):

==================  =====  ==========================================================================
``lag``             1.0    factor on the actuator time constants (speed 0.2 s, turn rate 0.1 s)
``steering_bias``   0.0    rad/s added to the turn rate the car really makes (a misaligned steering)
``traction``        1.0    share of the commanded speed the wheels deliver (wheel slip on the ground)
``slip``            0.0    the car slides sideways in a turn: its velocity points ``slip * omega``
                           rad outward of its heading (s per rad: 0.1 at 2 rad/s is 11 degrees)
==================  =====  ==========================================================================

Quadrotor (``DroneDynamics``):

==================  =====  ==========================================================================
``mass``            1.0    factor on the true mass (and inertia); the on-board controller keeps the
                           nominal mass in its thrust feed-forward, so a heavier drone sinks: with its
                           velocity P loop the steady sink is ``g (mass - 1) / KV`` m/s, which the climb
                           command's 0.5 m/s can hold only up to ``mass`` = 1 + KV 0.5 / g = 1.2 (so the
                           +50 % of a heavier payload is beyond what any policy of this drone can fly)
``drag``            0.0    linear air drag, 1/s: an acceleration ``-drag (v - wind)``
``wind``            [0,0,0] the air's velocity, m/s (with ``drag`` > 0: a steady push)
``heading_bias``    0.0    rad: the on-board velocity loop's frame is turned this much about z (a
                           mis-mounted or badly calibrated compass): a commanded velocity is flown
                           that much to the left
==================  =====  ==========================================================================
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping

__all__ = ["CarDynamics", "DroneDynamics", "PRESETS", "dynamics_for"]


def _number(name: str, value: Any, lo: float, hi: float, robot: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not lo <= value <= hi:
        raise ValueError(f"dynamics.{name} ({robot}) must be a number in [{lo:g}, {hi:g}], got {value!r}")
    return float(value)


@dataclass(frozen=True)
class CarDynamics:
    lag: float = 1.0
    steering_bias: float = 0.0
    traction: float = 1.0
    slip: float = 0.0

    def __post_init__(self) -> None:
        for name, lo, hi in (("lag", 0.1, 20.0), ("steering_bias", -2.0, 2.0), ("traction", 0.1, 1.0),
                             ("slip", 0.0, 0.5)):
            object.__setattr__(self, name, _number(name, getattr(self, name), lo, hi, "car"))

    @property
    def nominal(self) -> bool:
        return self == CarDynamics()


@dataclass(frozen=True)
class DroneDynamics:
    mass: float = 1.0
    drag: float = 0.0
    wind: tuple[float, float, float] = (0.0, 0.0, 0.0)
    heading_bias: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", _number("mass", self.mass, 0.5, 2.0, "drone"))
        object.__setattr__(self, "drag", _number("drag", self.drag, 0.0, 10.0, "drone"))
        object.__setattr__(self, "heading_bias", _number("heading_bias", self.heading_bias, -math.pi, math.pi,
                                                         "drone"))
        wind = self.wind
        if isinstance(wind, (str, bytes)) or not hasattr(wind, "__len__") or len(wind) != 3:
            raise ValueError(f"dynamics.wind (drone) must be a list of 3 numbers (m/s), got {wind!r}")
        object.__setattr__(self, "wind", tuple(_number("wind", w, -5.0, 5.0, "drone") for w in wind))

    @property
    def nominal(self) -> bool:
        return self == DroneDynamics()


_CLASSES = {"car": CarDynamics, "drone": DroneDynamics}

#: The ``"perturbed"`` preset of each robot: chosen so that the path-following prior alone fails
#: the examples' plans while every perturbation stays within what the actions can command
#: (docs/benchmarks.md, "Value of learning", measures both).
PRESETS: dict[str, dict[str, Any]] = {
    "car": dict(lag=3.0, steering_bias=0.6, traction=0.8, slip=0.15),
    "drone": dict(mass=1.1, drag=0.5, wind=(0.6, 0.3, 0.0), heading_bias=0.2),
}


def dynamics_for(robot: str, value: Any = None):
    """The ``robot``'s dynamics for a config value (module doc): None / "nominal", "perturbed",
    or a mapping of fields."""
    if robot not in _CLASSES:
        raise ValueError(f"unknown robot {robot!r} (expected one of {', '.join(_CLASSES)})")
    cls = _CLASSES[robot]
    if value is None or value == "nominal":
        return cls()
    if value == "perturbed":
        return cls(**PRESETS[robot])
    if isinstance(value, (cls,)):
        return value
    if not isinstance(value, Mapping):
        raise ValueError(f"dynamics must be 'nominal', 'perturbed' or a mapping of "
                         f"{', '.join(f.name for f in dataclasses.fields(cls))}, got {value!r}")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(value) - known)
    if unknown:
        raise ValueError(f"dynamics: unknown key(s) {', '.join(unknown)} for the {robot} "
                         f"(known: {', '.join(sorted(known))})")
    return cls(**dict(value))


def as_dict(dynamics) -> dict:
    """The fields of a dynamics object (JSON-able)."""
    d = dataclasses.asdict(dynamics)
    return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}
