"""Segment geometry of a plan: how the plan's segments are cut into the pieces a chain runs.

Plan-level (no training, no torch): ``mvltl.training`` builds its jobs from these, the chained
policy (``mvltl.chain``) and the experiments count and order the pieces with them.

* ``pieces_for`` / ``split_segment``: segments longer than ``split_length`` are cut at waypoints
  into pieces of about equal path length; only the last piece carries the automaton transition;
* ``chain_pieces``: (segment, piece, pieces) of every policy of the chain, in execution order;
  a *hop* (``is_hop``: a segment of no real motion, the planner's stay-put edge after arriving
  in a region) gets no policy: the segment before it ends where both transitions are taken;
* ``start_noises`` / ``arrival_headings``: where and facing which way each piece starts (the
  hand-over ball of the piece before it, the direction the chain arrives from);
* ``resample_path`` / ``resample_segment``: a piece's tube waypoints at even spacing, and
  ``default_radius`` the radius of its balls;
* ``extend_into_goal`` / ``segment_goal_test``: the goal point pushed inside its region, and the
  test that the label there takes the segment's transition at its planned cost.
"""
from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from mvltl import _core

__all__ = ["FIRST_SEGMENT_NOISE", "HOP_LENGTH", "MIN_DEFAULT_RADIUS", "arrival_headings", "chain_pieces",
           "default_radius", "extend_into_goal", "hops_after",
           "is_hop", "pieces_for", "resample_path", "resample_segment", "segment_goal_test", "split_segment",
           "start_noises"]

#: Smallest default ball radius (workspace units, metres in the examples): segments whose
#: waypoints nearly coincide (e.g. a one-step hop inside a goal region) still get a usable ball.
MIN_DEFAULT_RADIUS = 0.1

#: Start spread (m) of a segment that nothing hands over to (the plan's first segment).
FIRST_SEGMENT_NOISE = 0.05

#: Path length (m) up to which a segment can be a hop (``is_hop``): well under a goal ball's
#: radius and a control step's travel, so the robot is where the segment ends when it starts
#: (the planner's constant).
HOP_LENGTH = float(_core.HOP_LENGTH)


def is_hop(plan, segment) -> bool:
    """Whether ``segment`` is a hop: the automaton moves on (``q -> q_next``) while the robot
    stays where the segment before it ended, with the same goal label (e.g. arriving in a region
    takes one transition and the next, to the accepting state, is read at the same place: the
    planner's stay-put edges). A hop is at most ``HOP_LENGTH`` long, is not the plan's first
    segment nor the suffix's first (which two segments hand over to), and follows a segment with
    the same goal label. No policy is trained for it: ``segment_goal_test`` of the segment before
    it also asks for the hop's transition, and the chain goes on to the next segment from there
    (a policy trained for a 4 mm segment learns slowly from starts spread around its ball). The
    rule is the planner's (``planning::is_hop``, decompose.cpp)."""
    i = int(segment.index)
    before = plan.segments[i - 1] if i > 0 else None
    return _core.is_hop(segment.part, float(segment.length), list(segment.goal_label),
                        before_part=None if before is None else before.part,
                        before_goal_label=[] if before is None else list(before.goal_label))


def hops_after(plan, index: int) -> list:
    """The hops (``is_hop``) right after segment ``index``, in order."""
    out = []
    for segment in plan.segments[int(index) + 1:]:
        if not is_hop(plan, segment):
            break
        out.append(segment)
    return out


def pieces_for(segment, split_length: float) -> int:
    """How many pieces ``segment`` is cut into: ceil(length / split_length), at most one per
    waypoint step; 1 when ``split_length`` is 0 (the paper's decomposition as is)."""
    if split_length <= 0 or segment.length <= split_length:
        return 1
    return max(1, min(len(segment.waypoints) - 1, int(math.ceil(segment.length / split_length))))


def split_segment(segment, pieces: int) -> list:
    """``segment`` cut at waypoints into ``pieces`` parts of about equal path length. Every part
    but the last is a plain reach-avoid task inside automaton state ``q`` (``q_next = q``, no goal
    label, violation 0); the last keeps the segment's transition, goal and violation."""
    from mvltl.planning import Segment

    if pieces <= 1:
        return [segment]
    w, c = np.asarray(segment.waypoints), np.asarray(segment.cost_to_go)
    travelled = c[0] - c
    cuts = [0]
    for k in range(1, pieces):
        j = int(np.argmin(np.abs(travelled - segment.length * k / pieces)))
        j = min(max(j, cuts[-1] + 1), len(w) - 1 - (pieces - k))
        cuts.append(j)
    cuts.append(len(w) - 1)
    parts = []
    for k in range(pieces):
        lo, hi = cuts[k], cuts[k + 1]
        last = k == pieces - 1
        parts.append(Segment(index=segment.index, part=segment.part, q=segment.q,
                             q_next=segment.q_next if last else segment.q,
                             goal=segment.goal if last else "", goal_label=segment.goal_label if last else (),
                             waypoints=w[lo:hi + 1], cost_to_go=c[lo:hi + 1] - c[hi],
                             violation=segment.violation if last else 0))
    return parts


def chain_pieces(plan, split_length: float) -> list[tuple[int, int, int]]:
    """(segment index, piece, pieces) of every policy of the chain, in execution order (hops,
    ``is_hop``, have none)."""
    return [(s.index, k, n) for s in plan.segments if not is_hop(plan, s)
            for n in [pieces_for(s, split_length)] for k in range(n)]


def start_noises(plan, pieces: list[tuple[int, int, int]], spacing: float = 0.0) -> list[float]:
    """Start spread (std, m) of each piece of the chain: half the tube radius (``default_radius``
    of the piece resampled at ``spacing``, 0: as planned) of every piece that can hand over to it
    (the previous one; for the first suffix piece also the last one, for laps)."""
    radii = [default_radius(resample_segment(split_segment(plan.segments[i], n)[k], spacing).waypoints)
             for i, k, n in pieces]
    first_suffix = next((u for u, (i, k, _n) in enumerate(pieces) if plan.segments[i].part == "suffix"), None)
    out = []
    for u in range(len(pieces)):
        before = [u - 1] if u > 0 else []
        if u == first_suffix:
            before.append(len(pieces) - 1)
        out.append(max([FIRST_SEGMENT_NOISE] + [0.5 * radii[b] for b in before]))
    return out


def _last_direction(plan, piece) -> np.ndarray | None:
    i, k, n = piece
    w = np.asarray(split_segment(plan.segments[i], n)[k].waypoints, float)
    d = np.diff(w[:, :2], axis=0)
    ok = np.linalg.norm(d, axis=1) > 1e-6
    return d[ok][-1] if ok.any() else None


def arrival_headings(plan, pieces: list[tuple[int, int, int]], spread: float = math.pi) -> list[float | None]:
    """The heading the chained robot has when each piece takes over: the direction of the last
    non-degenerate path step before the piece's start (None: unknown, start in every direction).
    The first suffix piece is reached from the prefix and, on later laps, from the suffix's end:
    when those two directions differ by more than ``spread`` it gets None."""
    steps = [_last_direction(plan, u) for u in pieces]

    def before(u: int) -> np.ndarray | None:
        for d in reversed(steps[:u]):
            if d is not None:
                return d
        return None

    first_suffix = next((u for u, (i, _k, _n) in enumerate(pieces) if plan.segments[i].part == "suffix"), None)
    out: list[float | None] = []
    for u in range(len(pieces)):
        d = before(u)
        heading = None if d is None else float(math.atan2(d[1], d[0]))
        if u == first_suffix and heading is not None:
            lap = before(len(pieces))
            lap_heading = float(math.atan2(lap[1], lap[0]))
            gap = abs(math.atan2(math.sin(lap_heading - heading), math.cos(lap_heading - heading)))
            if gap > spread:
                heading = None
            else:   # between the two arrivals
                heading = heading + math.atan2(math.sin(lap_heading - heading), math.cos(lap_heading - heading)) / 2
        out.append(heading)
    return out


def default_radius(waypoints: Any) -> float:
    """The tube's default ball radius for a path: ``max(0.75 * its largest waypoint spacing,
    MIN_DEFAULT_RADIUS)``: consecutive balls overlap (r > half the spacing), so they form a tube
    without gaps, and even a one-step hop has a ball a robot at speed can hit."""
    w = np.asarray(waypoints, float)
    spacing = np.linalg.norm(np.diff(w, axis=0), axis=1) if len(w) > 1 else np.zeros(0)
    return max(0.75 * float(spacing.max()) if spacing.size else 0.0, MIN_DEFAULT_RADIUS)


def resample_path(points, spacing: float) -> np.ndarray:
    """The polyline ``points`` resampled at equal arc-length steps of at most ``spacing``: its
    first and last point and ``ceil(L / spacing) - 1`` points evenly in between (L its length).
    Consecutive duplicates are dropped first; a path of no length is its first point.

    The planner's own waypoints bunch up where rewiring met a goal (65 waypoints less than 5 cm
    apart in one metre of car_phi1's middle segment): with one tube ball per waypoint a robot
    crawling there collects more r+ than one driving the whole segment. Evenly spaced balls pay
    the same per metre of the path everywhere (the paper's tube is built on the tree's waypoints,
    about one planner step apart)."""
    w = np.asarray(points, float)
    if w.ndim != 2 or len(w) == 0:
        raise ValueError(f"resample_path: expected an (n, dim) array of points, got shape {w.shape}")
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"resample_path: spacing must be a finite number > 0, got {spacing!r}")
    steps = np.linalg.norm(np.diff(w, axis=0), axis=1)
    keep = np.concatenate([[True], steps > 1e-12])
    w, steps = w[keep], steps[steps > 1e-12]
    total = float(steps.sum())
    if total <= 1e-12:
        return w[:1].copy()
    n = max(1, int(math.ceil(total / spacing - 1e-9)))
    cum = np.concatenate([[0.0], np.cumsum(steps)])
    s = np.linspace(0.0, total, n + 1)
    j = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(steps) - 1)
    t = ((s - cum[j]) / steps[j])[:, None]
    out = w[j] + t * (w[j + 1] - w[j])
    out[0], out[-1] = w[0], w[-1]
    return out


def resample_segment(segment, spacing: float):
    """``segment`` with its waypoints resampled at equal steps of at most ``spacing``
    (``resample_path``) and ``cost_to_go`` the path length left from each; the same segment when
    ``spacing`` is 0 (the plan's own waypoints)."""
    from mvltl.planning import Segment

    if spacing <= 0:
        return segment
    w = resample_path(segment.waypoints, spacing)
    steps = np.linalg.norm(np.diff(w, axis=0), axis=1)
    cost = np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]])
    return Segment(index=segment.index, part=segment.part, q=segment.q, q_next=segment.q_next, goal=segment.goal,
                   goal_label=segment.goal_label, waypoints=w, cost_to_go=cost, violation=segment.violation)


def extend_into_goal(plan, segment, labeler, obstacle_label: str | None = None):
    """``segment`` with one more waypoint, a little further along its last step, where the goal
    label holds (``segment_goal_test``). The planner's goal node is the first point whose label
    takes the transition, often on the region's boundary; a goal ball around it is half outside
    the region, where the tube reward pays nothing more and the goal does not count, so nothing
    leads the policy inside. Tried at 0.5, 0.75, 1 and 0.25 ball radii (no point inside an
    obstacle); unchanged when none qualifies or the segment has no direction (a hop in place)."""
    from mvltl.planning import Segment

    w, c = np.asarray(segment.waypoints, float), np.asarray(segment.cost_to_go, float)
    d = np.diff(w, axis=0)
    ok = np.linalg.norm(d, axis=1) > 1e-6
    if not ok.any():
        return segment
    u = d[ok][-1] / np.linalg.norm(d[ok][-1])
    radius = default_radius(w)
    test = segment_goal_test(plan, segment, labeler)
    for t in (0.5, 0.75, 1.0, 0.25):
        x = w[-1] + t * radius * u
        if test(x) and (obstacle_label is None or obstacle_label not in labeler(x)):
            return Segment(index=segment.index, part=segment.part, q=segment.q, q_next=segment.q_next,
                           goal=segment.goal, goal_label=segment.goal_label, waypoints=np.vstack([w, x]),
                           cost_to_go=np.append(c + t * radius, 0.0), violation=segment.violation)
    return segment


def segment_goal_test(plan, segment, labeler: Callable[[Any], Any]) -> Callable[[np.ndarray], bool]:
    """x -> whether the label at x lets the automaton take ``segment.q -> segment.q_next`` at no
    more than the cost of the planned label (``segment.goal_label``), and, for a segment's final
    piece, each transition of the hops after it (``hops_after``) at no more than theirs."""
    automaton = plan.automaton
    steps = [segment]
    if int(segment.q_next) == int(plan.segments[int(segment.index)].q_next):    # the final piece
        steps += hops_after(plan, segment.index)
    allowed = [(int(s.q), int(s.q_next), float(automaton.violation(sorted(s.goal_label), int(s.q), int(s.q_next))))
               for s in steps]
    cache: dict[frozenset, bool] = {}

    def test(x: np.ndarray) -> bool:
        label = frozenset(labeler(x))
        ok = cache.get(label)
        if ok is None:
            names = sorted(label)
            ok = cache[label] = all(float(automaton.violation(names, q, q2)) <= cost for q, q2, cost in allowed)
        return ok
    return test
