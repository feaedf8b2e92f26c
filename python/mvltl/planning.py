"""Minimum-violation planning from Python: ``load_spec``, ``plan`` and the ``Plan`` result.

The C++ planner (``mvltl._core.plan``, GIL released while it runs) returns the plan JSON of
docs/formats.md; ``Plan`` is a read-only view of it with numpy waypoints, the automaton as
an ``mvltl.Buchi`` and ``save`` / ``load``. ``Plan.to_json()`` is the JSON the planner wrote.
"""
from __future__ import annotations

import json
import math
import numbers
import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from . import _core

__all__ = ["Plan", "PlanMismatchError", "Segment", "Spec", "SpecError", "check_plan_matches", "inflate_robot",
           "load_spec", "parse_spec", "plan"]

Spec = _core.Spec
SpecError = _core.SpecError
parse_spec = _core.parse_spec


def load_spec(path: str | os.PathLike[str]) -> Spec:
    """Read and validate a workspace + task file (YAML or JSON).

    Raises ``SpecError`` (a ``ValueError``) whose message names the file, the key and the problem.
    """
    return _core.load_spec(os.fspath(path))


#: Top-level keys every plan JSON has, and their JSON types.
_PLAN_KEYS = {"found": bool, "aps": list, "prefix": list, "suffix": list, "segments": list, "violation": dict,
              "stats": dict}

#: The C++ types of the integer overrides: seed is unsigned 64 bits (the type is its range);
#: iterations signed 64 bits, whose documented range the planner checks (a value beyond the
#: type is beyond that range too, and is refused here in the planner's words).
_INT_TYPES = {"seed": (0, 2**64 - 1), "iterations": (-2**63, 2**63 - 1)}


def _check_int(name: str, value) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    lo, hi = _INT_TYPES[name]
    if not lo <= value <= hi:
        limits = _core.PLANNER_OPTION_RANGES
        span = limits[name]["text"] if name in limits else f"in [{lo}, {hi}]"
        raise ValueError(f"planner option {name} must be {span}, got {value}")


@dataclass(frozen=True)
class Segment:
    """One reach-avoid sub-task (paper eq. 4-5): follow ``waypoints`` to the last one, where the
    automaton reads the goal label and moves from ``q`` to ``q_next``. ``cost_to_go[i]`` is the
    path length left from ``waypoints[i]``; ``violation`` what the segment's reads cost."""

    index: int
    part: str
    q: int
    q_next: int
    goal: str
    goal_label: tuple[str, ...]
    waypoints: np.ndarray
    cost_to_go: np.ndarray
    violation: int

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Segment":
        waypoints = np.asarray(d["waypoints"], dtype=float)
        waypoints.setflags(write=False)
        cost_to_go = np.asarray(d["cost_to_go"], dtype=float)
        cost_to_go.setflags(write=False)
        if waypoints.ndim != 2 or len(waypoints) == 0 or waypoints.shape[1] not in (2, 3):
            raise ValueError(f"waypoints must be a non-empty list of 2D or 3D points, got shape {waypoints.shape}")
        if not np.isfinite(waypoints).all():
            raise ValueError("waypoints must be finite (NaN or infinite coordinates)")
        if cost_to_go.shape != (len(waypoints),):
            raise ValueError(f"cost_to_go has {cost_to_go.size} entries for {len(waypoints)} waypoints")
        if not np.isfinite(cost_to_go).all() or (cost_to_go < 0).any():
            raise ValueError("cost_to_go must be finite and >= 0")
        return cls(
            index=int(d["index"]),
            part=str(d["part"]),
            q=int(d["q"]),
            q_next=int(d["q_next"]),
            goal=str(d["goal"]),
            goal_label=tuple(d.get("goal_label", ())),
            waypoints=waypoints,
            cost_to_go=cost_to_go,
            violation=int(d["violation"]),
        )

    @property
    def length(self) -> float:
        """Path length of the segment."""
        return float(self.cost_to_go[0]) if len(self.cost_to_go) else 0.0


@dataclass(frozen=True)
class Plan:
    """A lasso plan (prefix, then the suffix cycle forever) and its reach-avoid segments.

    Attributes mirror the plan JSON: ``found``, ``feasible``, ``formula``, ``aps``, ``violation``
    (dict: prefix, suffix, total, steps), ``cost`` (dict: prefix_length, suffix_length, objective),
    ``prefix`` / ``suffix`` (lists of {x, q, label}), ``segments`` (``Segment``), ``stats``.
    """

    data: Mapping[str, Any] = field(repr=False)
    segments: tuple[Segment, ...] = field(repr=False)

    @classmethod
    def from_json(cls, text: str, source: str = "<string>") -> "Plan":
        """The plan of a plan JSON text. Raises ValueError naming ``source`` and the problem
        when the text is not JSON or not a plan (docs/formats.md)."""
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"{source}: not a plan: invalid JSON at line {e.lineno}, column {e.colno} ({e.msg}); "
                             f"a truncated file? write it again with mvltl plan / mvplan plan") from None
        if not isinstance(data, dict):
            raise ValueError(f"{source}: not a plan: expected a JSON object (docs/formats.md), "
                             f"got a {type(data).__name__}")
        for key, kind in _PLAN_KEYS.items():
            if not isinstance(data.get(key), kind):
                raise ValueError(f"{source}: not a plan: key {key!r} " +
                                 ("is missing" if key not in data else f"must be a {kind.__name__}"))
        segments = []
        for i, seg in enumerate(data["segments"]):
            try:
                segments.append(Segment.from_dict(seg))
            except (KeyError, TypeError, ValueError) as e:
                raise ValueError(f"{source}: not a plan: segments[{i}]: malformed ({type(e).__name__}: {e})") from None
            if segments[-1].index != i:   # (repeated segments trained into the same folders)
                raise ValueError(f"{source}: not a plan: segments[{i}] has index {segments[-1].index}; the segments "
                                 f"must be numbered 0, 1, ... in order")
        for part in ("prefix", "suffix"):
            for i, node in enumerate(data[part]):
                try:
                    x = np.asarray(node["x"], dtype=float)
                    ok = x.ndim == 1 and x.size in (2, 3) and bool(np.isfinite(x).all())
                except (KeyError, TypeError, ValueError):
                    ok = False
                if not ok:
                    raise ValueError(f"{source}: not a plan: {part}[{i}].x must be a finite 2D or 3D point")
        return cls(data=data, segments=tuple(segments))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> "Plan":
        """Read a plan JSON file (written by ``save``, ``mvplan plan`` or ``mvltl plan``).
        Raises SpecError for an unreadable file (missing, a directory, too large, not UTF-8) and
        ValueError for one that is not a plan, both naming the file."""
        return cls.from_json(_core.read_input_file(os.fspath(path)), os.fspath(path))

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.data, indent=indent) + ("\n" if indent is not None else "")

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the plan JSON (atomically: a killed process never leaves half a file)."""
        from .atomic import atomic_write_text

        return atomic_write_text(path, self.to_json())

    # The JSON's top-level fields.
    @property
    def found(self) -> bool:
        """True when a plan exists."""
        return bool(self.data["found"])

    @property
    def feasible(self) -> bool:
        """True when the plan satisfies the task (violation 0)."""
        return bool(self.data["feasible"])

    @property
    def formula(self) -> str:
        """The task formula."""
        return str(self.data["formula"])

    @property
    def aps(self) -> list[str]:
        """AP names of the labels."""
        return list(self.data["aps"])

    @property
    def dimension(self) -> int:
        """2 or 3."""
        return int(self.data.get("dimension", 2))

    @property
    def violation(self) -> dict:
        """{prefix, suffix, total, steps}; None totals when no plan."""
        return self.data["violation"]

    @property
    def cost(self) -> dict:
        """{prefix_length, suffix_length, objective}."""
        return self.data["cost"]

    @property
    def certificate(self) -> dict:
        """The evidence of minimality (docs/planner.md, "Certificate"): {computed, lower_bound,
        minimal, witness_violation, resolution, cells, zones, witness_cells, bound_time_s, time_s,
        stopped}."""
        return self.data.get("certificate", {"computed": False, "lower_bound": None, "minimal": None})

    @property
    def lower_bound(self) -> int | None:
        """No plan in this workspace can violate the task less (None: not computed, or no plan exists)."""
        return self.certificate.get("lower_bound")

    @property
    def minimal(self) -> bool | None:
        """True when the plan's violation equals its lower bound (provably minimal); False when it is
        above it; None without a bound."""
        return self.certificate.get("minimal")

    @property
    def prefix(self) -> list:
        """Prefix nodes {x, q, label}; its last node is the suffix's first."""
        return self.data["prefix"]

    @property
    def suffix(self) -> list:
        """Suffix cycle nodes {x, q, label}; last == first."""
        return self.data["suffix"]

    @property
    def stats(self) -> dict:
        """{iterations, nodes, time_s, first_solution_s, ...}."""
        return self.data["stats"]

    @property
    def provenance(self) -> dict | None:
        """What the plan was made for: {spec, world, task, task_from, robot_radius}
        (docs/formats.md); None for a plan written before plans carried it."""
        p = self.data.get("provenance")
        return p if isinstance(p, dict) else None

    @cached_property
    def automaton(self) -> _core.Buchi:
        """The state-based automaton the q indices refer to (read from the plan's HOA once)."""
        return _core.Buchi.from_hoa(self.data["automaton"]["hoa"])

    def points(self, part: str) -> np.ndarray:
        """The positions of ``part`` ("prefix" or "suffix") as an (n, dimension) array."""
        if part not in ("prefix", "suffix"):
            raise ValueError(f"part must be 'prefix' or 'suffix', got {part!r}")
        nodes = self.data[part]
        return np.asarray([n["x"] for n in nodes], dtype=float).reshape(len(nodes), self.dimension)

    def __repr__(self) -> str:
        if not self.found:
            return f"<mvltl.Plan no plan ({self.stats.get('iterations')} iterations)>"
        return (
            f"<mvltl.Plan violation {self.violation['total']}, length {self.cost['prefix_length']:.3g}"
            f" + {self.cost['suffix_length']:.3g}, {len(self.segments)} segments>"
        )


def plan(
    spec: Spec | str | os.PathLike[str],
    *,
    task: str | None = None,
    nba: _core.Buchi | str | None = None,
    seed: int | None = None,
    iterations: int | None = None,
    time_limit: float | None = None,
    relax: bool | None = None,
    beta: float | None = None,
    step: float | None = None,
    clearance: float | None = None,
    certify: bool | None = None,
    progress: Callable[[int, int, bool], None] | None = None,
) -> Plan:
    """Plan a minimally-violating lasso path for ``spec`` (a ``Spec`` or a spec file path).

    Keyword options override the spec's ``planner:`` keys, checked against the same ranges
    (``beta`` > 0, or ``math.inf``: lexicographic, violation first). ``task`` replaces the
    spec's formula; ``nba`` (an ``mvltl.Buchi`` or HOA text) replaces its automaton. ``progress(done, budget, solved)`` is called about ten times a
    second from the planning thread. ``clearance`` (> 0) plans for a robot that much larger than
    the spec's (a safety margin for controllers that track the path with some error, e.g. the
    learned policies); the plan JSON records it as ``"clearance"``. ``certify=False`` skips the
    violation certificate (``plan.lower_bound`` is then None). Returns a ``Plan`` (``plan.found``
    is False when there is none, e.g. ``relax=False`` on an infeasible task); ``plan.minimal``
    says whether its violation is provably the least possible. When ``progress`` returns true,
    planning stops and the best plan so far is returned; Ctrl-C stops planning
    (KeyboardInterrupt). Bad input raises ValueError naming the option or key: ``SpecError``,
    ``LtlSyntaxError`` (naming the spec file and ``task:``), a bad option or automaton.
    """
    if not isinstance(spec, _core.Spec):
        spec = load_spec(spec)
    if task is not None and nba is not None:
        raise ValueError("task and nba exclude each other")
    _check_int("seed", seed)
    _check_int("iterations", iterations)
    for name, value in (("time_limit", time_limit), ("beta", beta), ("step", step)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, numbers.Real)):
            raise ValueError(f"planner option {name} must be a number, got {value!r}")
    nba_hoa = nba.to_hoa() if isinstance(nba, _core.Buchi) else nba
    source = spec.source
    if clearance is not None:
        spec = inflate_robot(spec, clearance)
    try:
        text = _core.plan(spec, task=task, nba_hoa=nba_hoa, seed=seed, iterations=iterations,
                          time_limit=time_limit, relax=relax, beta=beta, step=step, certify=certify,
                          progress=progress)
    except _core.LtlSyntaxError as e:
        formula = spec.task if task is None else task
        where = f"{source}: task: " if task is None else "task: "
        err = _core.LtlSyntaxError(where + _core.formula_error_text(formula, e.column, e.message))
        err.column, err.message = e.column, e.message
        raise err from None
    if clearance is not None:
        data = json.loads(text)
        data["clearance"] = float(clearance)
        if isinstance(data.get("provenance"), dict):
            data["provenance"]["spec"] = source     # not the inflated spec's "(robot radius + ...)" name
        text = json.dumps(data)
    return Plan.from_json(text)


class PlanMismatchError(ValueError):
    """A plan used with a spec it was not made for (``check_plan_matches``)."""


def check_plan_matches(plan: Plan, spec: Spec, *, plan_name: str = "the plan") -> None:
    """Raise ``PlanMismatchError`` when ``plan`` was not made for ``spec``'s world and task:
    a different world fingerprint or task (``plan.provenance``, when the plan has it), a
    robot radius larger than the one planned for, another dimension, an AP the spec does not
    define, a start other than the spec's, or a waypoint outside the bounds. ``plan_name``
    names the plan in the message (e.g. its file). The CLIs skip it with ``--force``."""
    def mismatch(problem: str) -> PlanMismatchError:
        return PlanMismatchError(f"{plan_name} was not made for {spec.source}: {problem} (plan again for this "
                                 f"spec, or pass --force to use it anyway)")

    prov = plan.provenance
    if prov is not None:
        if prov.get("world") != spec.fingerprint:
            raise mismatch(f"its world fingerprint {prov.get('world')} (planned in {prov.get('spec')}) differs "
                           f"from the spec's {spec.fingerprint}: the bounds, obstacles, regions or start differ")
        if prov.get("task_from") == "spec" and prov.get("task") != spec.task:
            raise mismatch(f"it was planned for the task {prov.get('task')!r}, the spec's task is {spec.task!r}")
        radius = prov.get("robot_radius")
        if isinstance(radius, (int, float)) and radius < spec.robot_radius - 1e-12:
            raise mismatch(f"it was planned for a robot of radius {radius:g}, smaller than the spec's "
                           f"{spec.robot_radius:g}")
    if plan.dimension != spec.dimension:
        raise mismatch(f"it is {plan.dimension}D, the spec is {spec.dimension}D")
    unknown = sorted(set(plan.aps) - set(spec.aps))
    if unknown:
        raise mismatch(f"its APs {', '.join(unknown)} are not defined by the spec (defined: {', '.join(spec.aps)})")
    if not plan.found:
        return
    start = plan.points("prefix")[0]
    if not np.allclose(start, spec.start, rtol=0, atol=1e-9 * (1 + float(np.abs(spec.start).max()))):
        raise mismatch(f"it starts at {start.tolist()}, the spec's start is {list(spec.start)}")
    lo, hi = np.array(spec.bounds, dtype=float).T
    tol = 1e-9 * (hi - lo)
    for name, points in [("prefix", plan.points("prefix")), ("suffix", plan.points("suffix"))] + [
            (f"segments[{s.index}]", s.waypoints) for s in plan.segments]:
        pts = np.asarray(points, dtype=float).reshape(-1, spec.dimension)
        outside = np.flatnonzero(((pts < lo - tol) | (pts > hi + tol)).any(axis=1))
        if outside.size:
            raise mismatch(f"{name} point {pts[outside[0]].tolist()} is outside the bounds {spec.bounds}")


def inflate_robot(spec: Spec, clearance: float) -> Spec:
    """``spec`` with the robot's radius larger by ``clearance`` (validated again: a start that is
    free for the robot but not with the margin is reported as such)."""
    if not (isinstance(clearance, (int, float)) and math.isfinite(clearance) and clearance >= 0):
        raise ValueError(f"clearance must be a finite number >= 0, got {clearance!r}")
    data = json.loads(spec.to_json())
    data["robot"]["radius"] = float(data["robot"]["radius"]) + float(clearance)
    try:
        return _core.parse_spec(json.dumps(data), f"{spec.source} (robot radius + clearance {clearance:g})")
    except SpecError as e:
        raise SpecError(f"with clearance {clearance:g}: {e}") from None

