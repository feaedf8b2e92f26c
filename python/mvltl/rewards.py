"""Rewards for the learning side (paper Sec. IV-C, eq. 6-9, and the baselines of Sec. V).

Every reward follows one protocol, used by the environments (python/mvltl/envs/)::

    reward.extra_dim                  # length of the observation augmentation
    reward.reset(x)                   # x: robot position (2 or 3 coordinates) at episode start
    reward.extra()                    # float32 array of length extra_dim (goes into the observation)
    r, reached = reward(x_prev, x, collided)

``TubeReward`` is the paper's reward (eq. 8) for one reach-avoid segment; ``NedReward``,
``TlReward`` and ``GrrtReward`` are the baselines "NED", "TL" and "G-RRT*". See docs/rewards.md.
"""
from __future__ import annotations

import json
import math
from typing import Any, Callable, Iterable, Mapping

import numpy as np

from mvltl.pieces import default_radius, resample_path

__all__ = [
    "Goal",
    "GrrtReward",
    "NedReward",
    "TlReward",
    "TubeReward",
    "default_radius",
    "goal_regions",
    "labeler_from_spec",
    "nearest_in_shape",
    "region_shapes_from_spec",
    "theorem1_min_r_plus_plus",
]

#: Default r++ is this factor above the Theorem-1 minimum (the theorem needs r++ >= bound; a
#: margin makes the inequality strict, as the proof's J(pi*) > J(pi_bar) wants).
R_PLUS_PLUS_MARGIN = 1.1


# ----------------------------------------------------------------------------- helpers

def _position(x: Any, dim: int | None, what: str) -> np.ndarray:
    a = np.asarray(x, dtype=float).reshape(-1)
    if dim is not None and a.shape[0] != dim:
        raise ValueError(f"{what}: expected {dim} coordinates, got {a.shape[0]}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what}: position must be finite, got {a.tolist()}")
    return a


def _check_gamma(gamma: float) -> float:
    gamma = float(gamma)
    if not (0.0 < gamma < 1.0):
        raise ValueError(f"gamma must be in (0, 1), got {gamma}")
    return gamma


def _positive(value: float, name: str) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value}")
    return value


def theorem1_min_r_plus_plus(
    r_plus: float, gamma: float, N: int, n_bar: int, terminal: bool = False
) -> float:
    """The smallest r++ for which Theorem 1's argument holds.

    Paper (goal absorbing, r++ received at every step once there)::

        r++ >= r+ (1 - gamma^N) / gamma^n_bar

    ``terminal=True``: the episode ends at the goal (our envs), so the goal pays r++ once,
    ``J(pi*) >= gamma^n_bar r++`` instead of ``gamma^n_bar r++ / (1 - gamma)``, and the bound is
    ``r+ (1 - gamma^N) / ((1 - gamma) gamma^n_bar)`` (larger by 1/(1-gamma), so it implies the
    paper's). ``N``: the most r+ rewards an episode can collect; ``n_bar``: the most steps a
    goal-reaching policy needs.
    """
    r_plus = _positive(r_plus, "r_plus")
    gamma = _check_gamma(gamma)
    if int(N) < 0 or int(n_bar) < 0:
        raise ValueError(f"N and n_bar must be >= 0, got N={N}, n_bar={n_bar}")
    bound = r_plus * (1.0 - gamma ** int(N)) / gamma ** int(n_bar)
    return bound / (1.0 - gamma) if terminal else bound


def _path_arrays(waypoints: Any, cost_to_go: Any | None, what: str) -> tuple[np.ndarray, np.ndarray]:
    w = np.asarray(waypoints, dtype=float)
    if w.ndim != 2 or w.shape[0] == 0:
        raise ValueError(f"{what}: waypoints must be a non-empty (n, dim) array, got shape {w.shape}")
    if w.shape[1] not in (2, 3):
        raise ValueError(f"{what}: waypoints must have 2 or 3 coordinates, got {w.shape[1]}")
    if not np.all(np.isfinite(w)):
        raise ValueError(f"{what}: waypoints must be finite")
    if cost_to_go is None:
        steps = np.linalg.norm(np.diff(w, axis=0), axis=1)
        c = np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]])
    else:
        c = np.asarray(cost_to_go, dtype=float).reshape(-1)
        if c.shape[0] != w.shape[0]:
            raise ValueError(f"{what}: cost_to_go has {c.shape[0]} entries for {w.shape[0]} waypoints")
        if not np.all(np.isfinite(c)) or np.any(c < 0):
            raise ValueError(f"{what}: cost_to_go must be finite and >= 0")
        if c[-1] != 0.0:
            raise ValueError(f"{what}: cost_to_go must end with 0 (Dist(x_N) = 0), got {c[-1]}")
    return w.copy(), c.copy()


# ----------------------------------------------------------------------------- goal of a piece

class Goal:
    """Where a reach-avoid piece ends, one rule for every reward that has a goal (tube, NED):
    inside the segment's *goal region* when ``region`` is given (spec shapes, the regions of the
    segment's planned goal label: ``goal_regions``; inside all of them, closed), else within
    ``radius`` of ``point`` (the piece's last waypoint: pieces that end inside a segment, and goal
    labels that name no region); and, when ``test`` is given, where it holds too (training
    passes "the label here takes the segment's transition at its planned cost",
    ``pieces.segment_goal_test``). ``distance(x)``: to the region (0 inside), else to the point."""

    def __init__(self, point: Any, radius: float, region: list[Mapping[str, Any]] | None = None,
                 test: Callable[[np.ndarray], bool] | None = None) -> None:
        self.point = np.asarray(point, float).copy()
        self.radius = _positive(radius, "goal radius")
        self.region = [dict(r) for r in region] if region else None
        self._shapes = core_shapes(self.region, self.point.size) if self.region else None
        self.test = test

    def distance(self, x: np.ndarray) -> float:
        if self.region is None:
            return float(np.linalg.norm(x - self.point))
        return _region_distance(self._shapes, x)[0]

    def nearest(self, x: np.ndarray) -> np.ndarray:
        """The goal's point nearest to ``x`` (the region's, or ``point``)."""
        return self.point if self.region is None else _region_distance(self._shapes, x)[1]

    def reached(self, x: np.ndarray, distance: float | None = None) -> bool:
        d = self.distance(x) if distance is None else distance
        inside = d <= self.radius if self.region is None else d == 0.0
        return inside and (self.test is None or bool(self.test(x)))


# ----------------------------------------------------------------------------- tube (eq. 8)

class TubeReward:
    """The paper's reward (eq. 6-8) for one reach-avoid segment x_0 x_1 ... x_N.

    Definitions (paper Sec. IV-C):

    - ``Ball_r(x_j) = {x : |x - x_j| <= r}`` (Euclidean, closed) for every waypoint j = 0..N.
    - ``Dist(x_j) = Cost(x_j) - Cost(x_N)`` = ``segment.cost_to_go[j]`` (path length left; 0 at x_N).
    - ``D(x) = min {Dist(x_j) : x in Ball_r(x_j)}`` and ``inf`` when x is in no ball. Balls
      overlap, so "the ball containing x" is read as the best one (least Dist = furthest along
      the path; ties: the larger index).
    - ``D_min`` = min of D over the episode's states so far, starting with ``D(x_0)`` at
      ``reset``; ``j_best`` the waypoint index that attains it (-1 before any ball).

    Reward of the step to x (decreasing priority, eq. 8):
    ``r_minus`` if ``collided``; ``r_plus_plus`` (and ``reached = True``) if x reaches the goal
    (``Goal``: inside ``goal_region`` when given, the segment's goal region as NED's; else
    ``|x - x_N| <= goal_radius``, ``goal_radius`` defaulting to ``radius``, then this is exactly
    ``D(x) = 0``; and ``goal_test(x)`` when given); ``r_plus`` if ``D(x) < D_min``; else 0. D_min
    is then updated with D(x) whatever the branch (it is the min over all states).

    ``extra()`` = ``[(j_best + 1) / (N + 1)]`` (0: no ball yet, 1: the goal's ball). D_min =
    ``Dist(x_{j_best})`` is a function of it, so (x, extra) makes the reward Markovian (the
    paper's remark after Theorem 1).

    Defaults (computed per segment):

    - ``radius r = max(0.75 * max_j |x_{j+1} - x_j|, pieces.MIN_DEFAULT_RADIUS)``: consecutive balls
      overlap (r > half the largest spacing), so the balls form a tube without gaps.
    - ``N`` = number of distinct positive Dist values: each r+ strictly lowers D_min to one of
      them (0 pays r++ instead), so an episode collects at most N r+ (the paper's "N balls";
      N = len(waypoints) - 1 when waypoints are distinct).
    - ``n_bar`` (the paper's "maximum number of steps reaching the goal"): ``n_bar`` when given
      (training passes the segment's nominal steps, L / (v_max dt), the paper's choice, or the
      env's step limit, ``TrainConfig.n_bar``), else ``max_steps`` when given (the env's step
      limit: a goal-reaching episode is at most that long), else ``ceil(L / step_length)`` with
      L = ``cost_to_go[0]`` and ``step_length`` defaulting to r / 2.
    - ``r_plus = 1``; ``r_plus_plus = 1.1 * theorem1_min_r_plus_plus(r_plus, gamma, N, n_bar,
      terminal=True)`` (the goal ends the episode, see that function; this also satisfies the
      paper's r++ >= r+ (1 - gamma^N) / gamma^n_bar); ``r_minus = -N r_plus``: a collision costs
      what the progress along the whole tube pays (the paper asks only r- < 0; with r- = -r++ a
      collision cost as much as hundreds of balls and standing still was the safe optimum).

    The waypoints are taken as given; training resamples them at an even spacing first
    (``pieces.resample_segment``, ``TrainConfig.tube_spacing``), so every ball pays for the
    same length of path.

    ``bound`` (the minimum r++) and ``N``, ``n_bar`` are attributes; ``theorem1_holds`` checks
    the chosen values against the bound.
    """

    def __init__(
        self,
        segment: Any,
        radius: float | None = None,
        r_plus: float | None = None,
        r_plus_plus: float | None = None,
        r_minus: float | None = None,
        gamma: float = 0.99,
        goal_radius: float | None = None,
        *,
        max_steps: int | None = None,
        step_length: float | None = None,
        goal_test: Callable[[np.ndarray], bool] | None = None,
        goal_region: list[Mapping[str, Any]] | None = None,
        n_bar: int | None = None,
    ) -> None:
        self.goal_test = goal_test
        self._init_path(
            getattr(segment, "waypoints", None),
            getattr(segment, "cost_to_go", None),
            radius, r_plus, r_plus_plus, r_minus, gamma, goal_radius, max_steps, step_length,
            what=f"segment {getattr(segment, 'index', '?')}", n_bar=n_bar,
        )
        self.goal_spec = Goal(self.goal, self.goal_radius, goal_region, goal_test)

    # Shared with GrrtReward.
    def _init_path(self, waypoints, cost_to_go, radius, r_plus, r_plus_plus, r_minus, gamma,
                   goal_radius, max_steps, step_length, what, n_bar=None) -> None:
        if waypoints is None:
            raise ValueError(f"{what}: needs .waypoints (and .cost_to_go)")
        self.waypoints, self.dist = _path_arrays(waypoints, cost_to_go, what)
        self.dim = self.waypoints.shape[1]
        self.goal = self.waypoints[-1].copy()
        self.gamma = _check_gamma(gamma)
        if radius is None:
            radius = default_radius(self.waypoints)
        self.radius = _positive(radius, "radius")
        self.goal_radius = self.radius if goal_radius is None else _positive(goal_radius, "goal_radius")
        self.N = int(np.unique(self.dist[self.dist > 0]).size)
        length = float(self.dist[0])
        if n_bar is not None:
            if int(n_bar) < 1:
                raise ValueError(f"n_bar must be >= 1, got {n_bar}")
            self.n_bar = int(n_bar)
        elif max_steps is not None:
            if int(max_steps) < 1:
                raise ValueError(f"max_steps must be >= 1, got {max_steps}")
            self.n_bar = int(max_steps)
        else:
            step = self.radius / 2 if step_length is None else _positive(step_length, "step_length")
            self.n_bar = max(1, int(math.ceil(length / step)))
        self.r_plus = 1.0 if r_plus is None else _positive(r_plus, "r_plus")
        self.bound = theorem1_min_r_plus_plus(self.r_plus, self.gamma, self.N, self.n_bar, terminal=True)
        if r_plus_plus is None:
            r_plus_plus = R_PLUS_PLUS_MARGIN * self.bound if self.N > 0 else 10.0 * self.r_plus
        self.r_plus_plus = _positive(r_plus_plus, "r_plus_plus")
        if r_minus is None:
            r_minus = -max(self.N, 1) * self.r_plus
        r_minus = float(r_minus)
        if not math.isfinite(r_minus) or r_minus >= 0:
            raise ValueError(f"r_minus must be a finite number < 0, got {r_minus}")
        self.r_minus = r_minus
        self.extra_dim = 1
        self._best = -1
        self._d_min = math.inf
        self._started = False

    @property
    def theorem1_holds(self) -> bool:
        """r++ >= the Theorem-1 bound (terminal-goal form) for this segment's N and n_bar."""
        return self.r_plus_plus >= self.bound

    @property
    def d_min(self) -> float:
        """D_min: the least D over the episode so far (inf before any ball)."""
        return self._d_min

    @property
    def best_index(self) -> int:
        """The waypoint index attaining D_min (-1 before any ball)."""
        return self._best

    def ball_distance(self, x: Any) -> tuple[float, int]:
        """(D(x), j): the best ball containing x and its Dist; (inf, -1) outside every ball."""
        x = _position(x, self.dim, "x")
        return self._best_ball(np.linalg.norm(self.waypoints - x, axis=1) <= self.radius)

    def _best_ball(self, candidates: np.ndarray) -> tuple[float, int]:
        """(Dist, index) of the ball of least Dist among the `candidates` mask (ties: the
        later waypoint); (inf, -1) when the mask is empty."""
        inside = np.flatnonzero(candidates)
        if inside.size == 0:
            return math.inf, -1
        d = self.dist[inside]
        j = int(inside[np.flatnonzero(d == d.min())[-1]])
        return float(self.dist[j]), j

    def reset(self, x: Any) -> None:
        d, j = self.ball_distance(x)
        self._d_min, self._best = d, j
        self._started = True

    def extra(self) -> np.ndarray:
        """Progress along the tube: (index of the best ball + 1) / number of waypoints."""
        return np.array([(self._best + 1) / len(self.waypoints)], dtype=np.float32)

    def targets(self, k: int) -> np.ndarray:
        """The ``k`` waypoints after the best ball (the last one repeated at the end), for the
        envs' ``lookahead`` observation."""
        n = len(self.waypoints)
        idx = np.minimum(np.arange(self._best + 1, self._best + 1 + int(k)), n - 1)
        return self.waypoints[idx]

    def reset_along(self, x: Any, index: int) -> None:
        """``reset`` for a start further along the path (near waypoint ``index``): the balls
        already tell where on the path x is."""
        self.reset(x)

    def _reached(self, x: np.ndarray) -> bool:
        return self.goal_spec.reached(x)

    def __call__(self, x_prev: Any, x: Any, collided: bool) -> tuple[float, bool]:
        if not self._started:
            raise RuntimeError("call reset(x) before stepping the reward")
        _position(x_prev, self.dim, "x_prev")
        x = _position(x, self.dim, "x")
        d, j = self.ball_distance(x)
        improved = d < self._d_min
        if improved:
            self._d_min, self._best = d, j
        if collided:
            return self.r_minus, False
        if self._reached(x):
            return self.r_plus_plus, True
        if improved:
            return self.r_plus, False
        return 0.0, False


# ----------------------------------------------------------------------------- regions

def core_shapes(shapes: Iterable[Mapping[str, Any]], dimension: int) -> list:
    """The planner's own shapes (``_core.Shape``: ``contains``, ``nearest``, ``distance``; C++
    geometry/shape.hpp) of spec shape mappings, validated as a spec's are. Python computes no
    geometry of its own."""
    from mvltl import _core

    return [_core.parse_shape(json.dumps(dict(s)), int(dimension)) for s in shapes]


def nearest_in_shape(shape: Mapping[str, Any], x: Any) -> np.ndarray:
    """The point of the closed ``shape`` (a spec shape: box, sphere, cylinder, convex polygon or
    prism) nearest to ``x`` (``x`` itself inside), by the planner's geometry. ``|x -
    nearest_in_shape(shape, x)|`` is the Euclidean distance to the shape, 0 inside."""
    p = np.asarray(x, dtype=float).reshape(-1)
    return np.asarray(core_shapes([shape], p.size)[0].nearest(p), float)


def _spec_dict(spec: Any) -> dict:
    if hasattr(spec, "to_json"):
        spec = spec.to_json()
    return json.loads(spec) if isinstance(spec, str) else dict(spec)


def region_shapes_from_spec(spec: Any) -> dict[str, dict]:
    """AP name -> shape of every labelled region of a spec (``regions`` and the ``start_label``
    ball around ``start``); obstacles are left out (no reward leads into them)."""
    data = _spec_dict(spec)
    out = {name: dict(shape) for name, shape in (data.get("regions") or {}).items()}
    start_label = data.get("start_label")
    if start_label and isinstance(data.get("start"), list):
        out[start_label["name"]] = {"type": "sphere", "center": data["start"], "radius": start_label["radius"]}
    return out


def goal_regions(spec: Any, goal_label: Iterable[str]) -> list[dict]:
    """The shapes of the regions named in ``goal_label`` (a segment's planned goal label): the
    segment's goal region is where all of them hold. Empty when the label names no region (the
    transition is taken on a label without a region, e.g. a violating skip)."""
    shapes = region_shapes_from_spec(spec)
    return [shapes[ap] for ap in sorted(goal_label) if ap in shapes]


def _region_distance(shapes: list, x: np.ndarray) -> tuple[float, np.ndarray]:
    """(distance, target): the largest distance from x to one of ``shapes`` (``core_shapes``; 0
    iff x is in all of them, closed; a lower bound of the distance to their intersection) and
    the nearest point of that farthest shape."""
    best_d, best_p = -1.0, x
    for shape in shapes:
        d = float(shape.distance(x))
        if d > best_d:
            best_d, best_p = d, np.asarray(shape.nearest(x), float)
    return max(best_d, 0.0), best_p


# ----------------------------------------------------------------------------- NED

class NedReward:
    """Baseline "NED" (Sec. V): reward = minus the Euclidean distance to the goal, per segment
    ("D-NED" when trained per segment, as the paper does in 5.6).

    The goal is the segment's *goal region* when ``goal_region`` is given (a list of spec shapes,
    ``goal_regions(spec, segment.goal_label)``: the paper's "distance between the robot and
    destination"): reward ``-dist(x, region)`` (0 inside; the largest distance to one of the
    shapes when the label names several), reached on entering it. Without ``goal_region`` (a
    piece that ends inside a segment, a goal label that names no region) the goal is the
    segment's last waypoint: reward ``-|x - x_N|``, reached within ``goal_radius`` of it. The
    intermediate waypoints never enter the reward.

    Goal and collision use the same priorities as eq. 8 (collision first). Our choice of the
    terminal values (the paper gives none): with ``D`` = the largest distance of a waypoint to the
    goal (at least ``goal_radius``), ``r_plus_plus = +D / (1 - gamma)`` on reaching the goal
    (``reached = True``, and ``goal_test(x)`` when given) and ``r_minus = -D / (1 - gamma)`` on
    collision: colliding is never better than staying at distance D forever, and reaching the
    goal is worth at least as much as any stream of distance penalties avoided.
    ``goal_radius`` defaults to ``TubeReward``'s default radius of the same segment.
    ``extra_dim = 0``. ``targets(k)``: the goal's nearest point to the robot, ``k`` times.
    """

    def __init__(self, segment: Any, gamma: float = 0.99, goal_radius: float | None = None,
                 r_plus_plus: float | None = None, r_minus: float | None = None,
                 goal_test: Callable[[np.ndarray], bool] | None = None,
                 goal_region: list[Mapping[str, Any]] | None = None) -> None:
        self.goal_test = goal_test
        w, _ = _path_arrays(getattr(segment, "waypoints", None), None, "NED segment") \
            if getattr(segment, "waypoints", None) is not None else (None, None)
        if w is None:
            raise ValueError("NED: segment needs .waypoints")
        self.waypoints = w
        self.dim = w.shape[1]
        self.goal = w[-1].copy()
        self.goal_region = [dict(r) for r in goal_region] if goal_region else None
        self.gamma = _check_gamma(gamma)
        if goal_radius is None:
            goal_radius = default_radius(w)
        self.goal_radius = _positive(goal_radius, "goal_radius")
        self.goal_spec = Goal(self.goal, self.goal_radius, self.goal_region, goal_test)
        scale = max(max(self.distance(p) for p in w), self.goal_radius)
        self.r_plus_plus = scale / (1 - self.gamma) if r_plus_plus is None else float(r_plus_plus)
        self.r_minus = -scale / (1 - self.gamma) if r_minus is None else float(r_minus)
        self.extra_dim = 0
        self._x = w[0].copy()
        self._started = False

    def distance(self, x: Any) -> float:
        """Distance from x to the goal (the region, or the last waypoint)."""
        return self.goal_spec.distance(_position(x, self.dim, "x"))

    def reset(self, x: Any) -> None:
        self._x = _position(x, self.dim, "x")
        self._started = True

    def reset_along(self, x: Any, index: int) -> None:
        self.reset(x)

    def extra(self) -> np.ndarray:
        return np.zeros(0, dtype=np.float32)

    def targets(self, k: int) -> np.ndarray:
        """The goal's point nearest to the robot (the region's, or the last waypoint), ``k``
        times (NED knows only the goal), for the envs' ``lookahead`` and warm-up prior."""
        return np.repeat(np.asarray(self.goal_spec.nearest(self._x), float)[None, :], int(k), axis=0)

    def _reached(self, x: np.ndarray, dist: float) -> bool:
        return self.goal_spec.reached(x, dist)

    def __call__(self, x_prev: Any, x: Any, collided: bool) -> tuple[float, bool]:
        if not self._started:
            raise RuntimeError("call reset(x) before stepping the reward")
        _position(x_prev, self.dim, "x_prev")
        x = _position(x, self.dim, "x")
        self._x = x
        if collided:
            return self.r_minus, False
        dist = self.distance(x)
        if self._reached(x, dist):
            return self.r_plus_plus, True
        return -dist, False


# ----------------------------------------------------------------------------- labeler

def labeler_from_spec(spec: Any) -> Callable[[Any], frozenset]:
    """L_X for a spec (an ``mvltl.Spec``, its ``to_json()`` text, or the dict): x -> the set of
    AP names holding at x: the planner's labeller itself (``_core.Labeler``, geometry/labels.hpp:
    the robot centre only, closed shapes; each region's name; ``obstacle_label`` inside any
    uninflated obstacle; ``start_label`` a ball of its radius around ``start``)."""
    from mvltl import _core

    if isinstance(spec, str):
        spec = _core.parse_spec(spec, "the labelled spec")
    elif not isinstance(spec, _core.Spec):
        spec = _core.parse_spec(json.dumps(dict(spec)), "the labelled spec")
    labeler = _core.Labeler(spec)
    dim = labeler.dimension

    def label(x: Any) -> frozenset:
        return frozenset(labeler.labels(_position(x, dim, "x")))
    return label


# ----------------------------------------------------------------------------- TL

#: TL's progress distance: the weight of each positive literal beyond the first on an automaton
#: edge (an edge that asks for two regions at once is far harder to take than one region).
EXTRA_LITERAL_WEIGHT = 10.0


def _edge_weight(positives: int) -> float:
    """TL's weight of an automaton edge whose cheapest cube has ``positives`` positive literals."""
    return 1.0 + EXTRA_LITERAL_WEIGHT * max(0, positives - 1)


def _automaton_distance(automaton: Any) -> list[float]:
    """Dijkstra distance from each state to an accepting state (0 there), edge weight
    ``_edge_weight`` of its cheapest cube. ``Buchi.distance_to_acceptance`` is
    1 for every state of relaxed-style automata (any state jumps to acceptance on the letter
    with all goals), which gives no progress signal."""
    import heapq
    n = int(automaton.num_states)
    rev: list[list[tuple[int, float]]] = [[] for _ in range(n)]
    for e in automaton.edges:
        w = _edge_weight(min((len(pos) for pos, _neg in e.cubes), default=0))
        rev[int(e.dst)].append((int(e.src), w))
    dist = [math.inf] * n
    heap = [(0.0, int(q)) for q in automaton.accepting]
    for _, q in heap:
        dist[q] = 0.0
    heapq.heapify(heap)
    while heap:
        d, q = heapq.heappop(heap)
        if d > dist[q]:
            continue
        for src, w in rev[q]:
            if d + w < dist[src]:
                dist[src] = d + w
                heapq.heappush(heap, (d + w, src))
    return dist


class TlReward:
    """Baseline "TL" (Cai et al. 2021, relaxed as in the paper): one reward over the product
    state (x, q) for the whole task.

    The automaton (``plan.automaton``, state-based) is advanced on-line as in the paper's
    Sec. III (``q --L(s)--> q'`` for a transition (s, a, s')): at each step it reads
    ``sigma = labeler(x_prev)`` and moves to

        q' = argmin over edges q -> q'  of  lam * D_V(sigma, q -> q') + progress * d(q')

    (``d`` = the automaton distance to acceptance of ``_automaton_distance``: shortest path
    where an edge costs 1 + 10 per positive literal beyond the first of its cheapest cube, so
    edges that need two regions at once (disjoint regions: never) count as long; ties: stay in q, then the smaller index), i.e.
    the successor of the largest immediate reward without the acceptance bonus. The reward is

        progress * (d(q) - d(q'))   [0 when q is accepting: a new lap starts]
        - lam * D_V(sigma, q -> q')   + accept_bonus if q' is accepting
        ; r_minus instead if collided.

    The progress term telescopes between accepting visits, so it cannot be farmed. With the
    defaults (progress 1, lam 1.5) a violating transition is taken only when it skips at least
    two automaton steps per violated AP, e.g. reading g2 while g1 is still owed. ``extra()`` is
    the one-hot of q (``extra_dim = num_states``). ``reached`` is True on an accepting visit only
    when ``terminate_on_accept`` (default False: infinite-horizon tasks go on).
    ``total_violation`` and ``accepting_visits`` accumulate over the episode.

    ``regions`` (AP name -> spec shape, ``region_shapes_from_spec``): when given, the reward has
    ``targets(k)`` (for the envs' warm-up prior and ``lookahead``): the nearest point of the
    *next progress region*, the region(s) of the first edge on the automaton's shortest path
    from q to acceptance (edge weights as ``d``; edges without a region literal are followed)
    that names one. This is what TL knows (the automaton and the labels), not the plan. With no
    such edge (q accepting with only a self-loop) the target is the robot's own position, and
    the envs' ``heuristic_action`` falls back to a uniform random action. Without ``regions``
    the reward has no ``targets``.
    """

    def __init__(self, plan: Any, labeler: Callable[[Any], Iterable[str]], lam: float = 1.5,
                 progress: float = 1.0, accept_bonus: float = 10.0, r_minus: float = -10.0,
                 terminate_on_accept: bool = False, regions: Mapping[str, Mapping[str, Any]] | None = None,
                 path_states: Iterable[int] | None = None) -> None:
        self.automaton = plan.automaton
        self.path_states = None if path_states is None else [int(q) for q in path_states]
        self.labeler = labeler
        self.lam = _positive(lam, "lam")
        self.progress = float(progress)
        self.accept_bonus = float(accept_bonus)
        self.r_minus = float(r_minus)
        self.terminate_on_accept = bool(terminate_on_accept)
        self.dim = int(getattr(plan, "dimension", 2))
        n = int(self.automaton.num_states)
        self.num_states = n
        self.extra_dim = n
        self.accepting = frozenset(int(q) for q in self.automaton.accepting)
        self.distance = _automaton_distance(self.automaton)
        self.successors: list[list[int]] = [[] for _ in range(n)]
        for e in self.automaton.edges:
            if int(e.dst) not in self.successors[int(e.src)]:
                self.successors[int(e.src)].append(int(e.dst))
        for s in self.successors:
            s.sort()
        self.q = int(self.automaton.initial)
        self.total_violation = 0
        self.accepting_visits = 0
        self._started = False
        self._x = np.zeros(self.dim)
        self.regions = None if regions is None else {k: dict(v) for k, v in regions.items()}
        if self.regions is not None:
            self._next = [core_shapes(self._next_regions(q), self.dim) for q in range(n)]
            self.targets = self._targets     # only a TL reward that knows the regions has targets

    def _next_regions(self, q: int) -> list[dict]:
        """The shapes of the next progress region from automaton state q (see the class doc)."""
        best_edge: dict[int, tuple[float, int, tuple]] = {}
        for e in self.automaton.edges:
            src, dst = int(e.src), int(e.dst)
            if src == dst or not e.cubes:
                continue
            pos = min((tuple(p) for p, _neg in e.cubes), key=len)
            key = (_edge_weight(len(pos)) + self._finite(self.distance[dst]), dst, pos)
            if src not in best_edge or key < best_edge[src]:
                best_edge[src] = key
        seen = set()
        while q in best_edge and q not in seen:
            seen.add(q)
            _cost, dst, pos = best_edge[q]
            named = [self.regions[ap] for ap in sorted(pos) if ap in self.regions]
            if named:
                return named
            q = dst
        return []

    def _targets(self, k: int) -> np.ndarray:
        shapes = self._next[self.q]
        goal = _region_distance(shapes, self._x)[1] if shapes else self._x
        return np.repeat(np.asarray(goal, float)[None, :], int(k), axis=0)

    def _finite(self, d: float) -> float:
        return d if math.isfinite(d) else 1e9

    def step_automaton(self, label: Iterable[str]) -> tuple[int, int]:
        """(q', D_V) chosen from q on ``label`` by the rule above (does not change q)."""
        names = sorted(label)
        best = None
        for q2 in self.successors[self.q]:
            v = int(self.automaton.violation(names, self.q, q2))
            key = (self.lam * v + self.progress * self._finite(self.distance[q2]), q2 != self.q, q2)
            if best is None or key < best[0]:
                best = (key, q2, v)
        if best is None:
            raise RuntimeError(f"automaton state {self.q} has no outgoing edge")
        return best[1], best[2]

    def reset(self, x: Any) -> None:
        self._x = _position(x, self.dim, "x")
        self.q = int(self.automaton.initial)
        self.total_violation = 0
        self.accepting_visits = 0
        self._started = True

    def reset_along(self, x: Any, index: int) -> None:
        """``reset`` for a start near waypoint ``index`` of the lasso: the automaton resumes in
        the plan's state there (``path_states``, the lasso's ``qs``; without them, the initial)."""
        self.reset(x)
        if self.path_states is not None:
            self.q = self.path_states[int(min(max(index, 0), len(self.path_states) - 1))]

    def extra(self) -> np.ndarray:
        """The one-hot of the automaton state q."""
        one_hot = np.zeros(self.num_states, dtype=np.float32)
        one_hot[self.q] = 1.0
        return one_hot

    def __call__(self, x_prev: Any, x: Any, collided: bool) -> tuple[float, bool]:
        if not self._started:
            raise RuntimeError("call reset(x) before stepping the reward")
        x_prev = _position(x_prev, self.dim, "x_prev")
        self._x = _position(x, self.dim, "x")
        q = self.q
        q2, v = self.step_automaton(self.labeler(x_prev))
        reward = 0.0
        if q not in self.accepting:
            reward += self.progress * (self._finite(self.distance[q]) - self._finite(self.distance[q2]))
        reward -= self.lam * v
        self.q = q2
        self.total_violation += v
        accepted = q2 in self.accepting
        if accepted:
            self.accepting_visits += 1
            reward += self.accept_bonus
        if collided:
            return self.r_minus, False
        return float(reward), bool(accepted and self.terminate_on_accept)


# ----------------------------------------------------------------------------- G-RRT*

class GrrtReward(TubeReward):
    """Baseline "G-RRT*": eq. 8 over the whole lasso path ``tau_pre [tau_suf]^omega``, no
    decomposition (one policy).

    Waypoints: the prefix positions, then ``laps`` copies of the suffix cycle (each without its
    first point, which is the previous copy's last); Dist = path length left to the end
    (recomputed from the positions). The goal is the end x* (the accepting node), reached after
    the prefix and ``laps`` suffix laps (default 1; give more for longer unrolled episodes).

    One change to eq. 6 is unavoidable: the lasso passes x* (and often other places) more than
    once, and with "the best ball containing x" over the whole path the end of the prefix
    would already be in the goal's ball (D = 0). So D(x) only considers the balls ahead of the
    best one within ``horizon`` of path length: j with Dist(x_j) >= D_min - horizon (``horizon``
    default 4 r; an episode starts with the first ball as the best one). Reached = the goal's ball is in that window
    and ``|x - x*| <= goal_radius``. Defaults of r, r+, r++, r- as ``TubeReward``, computed on
    the unrolled path. ``extra()`` as ``TubeReward`` (best index / number of waypoints).
    """

    def __init__(self, plan: Any, radius: float | None = None, r_plus: float | None = None,
                 r_plus_plus: float | None = None, r_minus: float | None = None,
                 gamma: float = 0.99, goal_radius: float | None = None, *,
                 laps: int = 1, horizon: float | None = None, max_steps: int | None = None,
                 step_length: float | None = None, n_bar: int | None = None, spacing: float = 0.0) -> None:
        pre = np.asarray(plan.points("prefix"), dtype=float)
        suf = np.asarray(plan.points("suffix"), dtype=float)
        if pre.shape[0] == 0:
            raise ValueError("G-RRT*: the plan has no prefix (no plan found?)")
        self.laps = int(laps)
        if self.laps < 1:
            raise ValueError(f"laps must be >= 1, got {laps}")
        parts = [pre] + ([suf[1:]] * self.laps if suf.shape[0] > 1 else [])
        full = np.concatenate(parts, axis=0)
        if spacing > 0:        # the same even tube as the per-piece reward (pieces.resample_path)
            full = resample_path(full, spacing)
        self._init_path(full, None, radius, r_plus, r_plus_plus, r_minus, gamma, goal_radius,
                        max_steps, step_length, what="G-RRT* path", n_bar=n_bar)
        self.goal_spec = Goal(self.goal, self.goal_radius)
        self.horizon = 4 * self.radius if horizon is None else _positive(horizon, "horizon")

    def ball_distance(self, x: Any) -> tuple[float, int]:
        x = _position(x, self.dim, "x")
        near = np.linalg.norm(self.waypoints - x, axis=1) <= self.radius
        if math.isfinite(self._d_min):
            near &= self.dist >= self._d_min - self.horizon
        return self._best_ball(near)

    def reset(self, x: Any) -> None:
        # The episode starts at the path's first ball: the window is the path's start. (With
        # "all balls" a lasso that ends where it starts, e.g. phi_1,fin ending at ginit, was
        # "reached" at the first step.)
        self._d_min, self._best = float(self.dist[0]), 0
        d, j = self.ball_distance(x)
        if d < self._d_min:
            self._d_min, self._best = d, j
        self._started = True

    def reset_along(self, x: Any, index: int) -> None:
        """A start near waypoint ``index`` of the lasso: the window starts there."""
        j = int(min(max(index, 0), len(self.waypoints) - 1))
        self._d_min, self._best = float(self.dist[j]), j
        d, jj = self.ball_distance(x)
        if d < self._d_min:
            self._d_min, self._best = d, jj
        self._started = True

    def _reached(self, x: np.ndarray) -> bool:
        return bool(self._d_min == 0.0 and self.goal_spec.reached(x))
