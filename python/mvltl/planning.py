"""Minimum-violation planning from Python: ``load_spec``, ``plan`` and the ``Plan`` result.

The C++ planner (``mvltl._core.plan``, GIL released while it runs) returns the plan JSON of
docs/formats.md; ``Plan`` is a read-only view of it with numpy waypoints, the automaton as
an ``mvltl.Buchi`` and ``save`` / ``load``. ``Plan.to_json()`` is the JSON the planner wrote.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from . import _core

__all__ = ["Plan", "Segment", "Spec", "SpecError", "inflate_robot", "load_spec", "parse_spec", "plan"]

Spec = _core.Spec
SpecError = _core.SpecError
parse_spec = _core.parse_spec


def load_spec(path: str | os.PathLike[str]) -> Spec:
    """Read and validate a workspace + task file (YAML or JSON).

    Raises ``SpecError`` (a ``ValueError``) whose message names the file, the key and the problem.
    """
    return _core.load_spec(os.fspath(path))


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
    def from_json(cls, text: str) -> "Plan":
        data = json.loads(text)
        return cls(data=data, segments=tuple(Segment.from_dict(s) for s in data.get("segments", [])))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> "Plan":
        """Read a plan JSON file (written by ``save``, ``mvplan plan`` or ``mvltl plan``)."""
        return cls.from_json(Path(path).read_text())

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
        minimal, witness_violation, resolution, cells, zones, witness_cells, bound_time_s, time_s}."""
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

    Keyword options override the spec's ``planner:`` keys (``beta=math.inf``: lexicographic,
    violation first). ``task`` replaces the spec's formula; ``nba`` (an ``mvltl.Buchi`` or HOA
    text) replaces its automaton. ``progress(done, budget, solved)`` is called about ten times a
    second from the planning thread. ``clearance`` (> 0) plans for a robot that much larger than
    the spec's (a safety margin for controllers that track the path with some error, e.g. the
    learned policies); the plan JSON records it as ``"clearance"``. ``certify=False`` skips the
    violation certificate (``plan.lower_bound`` is then None). Returns a ``Plan`` (``plan.found``
    is False when there is none, e.g. ``relax=False`` on an infeasible task); ``plan.minimal``
    says whether its violation is provably the least possible. Ctrl-C stops planning
    (KeyboardInterrupt).
    """
    if not isinstance(spec, _core.Spec):
        spec = load_spec(spec)
    if task is not None and nba is not None:
        raise ValueError("task and nba exclude each other")
    nba_hoa = nba.to_hoa() if isinstance(nba, _core.Buchi) else nba
    if clearance is not None:
        spec = inflate_robot(spec, clearance)
    if beta is not None and math.isnan(beta):
        raise ValueError("beta must be a number (math.inf: lexicographic), got nan")
    text = _core.plan(
        spec,
        task=task,
        nba_hoa=nba_hoa,
        seed=seed,
        iterations=iterations,
        time_limit=time_limit,
        relax=relax,
        beta=beta,
        step=step,
        certify=certify,
        progress=progress,
    )
    if clearance is not None:
        data = json.loads(text)
        data["clearance"] = float(clearance)
        text = json.dumps(data)
    return Plan.from_json(text)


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

