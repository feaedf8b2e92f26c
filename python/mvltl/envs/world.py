"""Spec (the planner's workspace) -> static PyBullet bodies in a DIRECT client.

Shapes (the spec's normalised JSON, see docs/spec_format.md):

* ``box``      ``min``/``max``                  -> GEOM_BOX
* ``sphere``   ``center``/``radius``            -> GEOM_SPHERE in 3D; a tall GEOM_CYLINDER in 2D
* ``cylinder`` ``center`` (xy), ``radius``, ``height`` [lo, hi] (3D) -> GEOM_CYLINDER
* ``polygon``  ``vertices`` (xy, convex, as the spec loader requires), ``height`` (3D, optional)
  -> a prism, one GEOM_MESH collision shape.

A world with more than ``MERGE_BOXES_ABOVE`` boxes (an occupancy map's merged cells, thousands
of them) gets its boxes as static compound bodies of ``COMPOUND_CHILDREN`` neighbouring boxes
each instead of one body per box: the same contacts, built an order of magnitude faster.

In 2D every obstacle is a prism from z = 0 to ``WALL_HEIGHT_2D``; the car moves in the plane
z = ``PLANE_Z_2D``. Regions are visual-only bodies (no collision shape), so they never collide.
The workspace bounds are not bodies: :meth:`World.out_of_bounds` checks them analytically.
"""
from __future__ import annotations

import json
import math
from typing import Any, Mapping

import gymnasium as gym
import numpy as np
import pybullet as p

from .dynamics import dynamics_for

WALL_HEIGHT_2D = 1.0   # m, height of the 2D obstacle prisms
PLANE_Z_2D = 0.5       # m, height of the car's centre in 2D worlds
LOOKAHEAD_SCALE = 1.0  # m, the distance at which a lookahead feature is half its full length
#: Range sensing (``rays`` > 0): how far a ray sees by default (m) and the most rays an env casts.
RAY_RANGE = 3.0
MAX_RAYS = 256
#: Starts along the path (``start_along``): not in the last ALONG_END of its length (a start
#: there has nothing left to learn), ALONG_NOISE m off it (std), moving at U(ALONG_SPEED) of the
#: robot's top speed (the chain hands over at speed), heading within ALONG_HEADING_NOISE rad of
#: the path's direction.
ALONG_END = 0.1
ALONG_NOISE = 0.05
ALONG_SPEED = (0.5, 1.0)
ALONG_HEADING_NOISE = math.pi / 8

#: PyBullet keeps at most this many children of a compound shape and silently drops the rest
#: (MAX_COMPOUND_COLLISION_SHAPES of its shared-memory API).
COMPOUND_CHILDREN = 16
#: Worlds with more boxes than this build them as compound bodies (``World._add_boxes``).
MERGE_BOXES_ABOVE = 64

OBSTACLE_RGBA = (0.45, 0.45, 0.5, 1.0)
REGION_RGBAS = [
    (0.2, 0.7, 0.3, 0.45), (0.2, 0.4, 0.9, 0.45), (0.9, 0.6, 0.1, 0.45),
    (0.7, 0.2, 0.7, 0.45), (0.1, 0.7, 0.8, 0.45), (0.9, 0.3, 0.3, 0.45),
]


def spec_dict(spec: Any) -> dict:
    """Accepts a ``mvltl.Spec`` (anything with ``to_json()``), a path, JSON text or a dict."""
    if isinstance(spec, Mapping):
        return dict(spec)
    if hasattr(spec, "to_json"):
        return json.loads(spec.to_json())
    if isinstance(spec, str) and spec.lstrip().startswith("{"):
        return json.loads(spec)
    from mvltl import load_spec  # a path

    return json.loads(load_spec(spec).to_json())


def _polygon_area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _convex(v: np.ndarray) -> bool:
    """Whether the polygon is convex: the planner's own check (``_core.parse_shape``)."""
    from mvltl import _core

    try:
        _core.parse_shape(json.dumps({"type": "polygon", "vertices": np.asarray(v, float).tolist()}), 2)
    except ValueError:
        return False
    return True


def ray_directions(rays: int, dim: int) -> np.ndarray:
    """``rays`` unit vectors (rays, dim) spread evenly around the robot in its own frame: 2D, at
    equal angles from straight ahead; 3D, a Fibonacci sphere (equal area per ray)."""
    k = np.arange(rays, dtype=float)
    if dim == 2:
        a = 2.0 * math.pi * k / max(rays, 1)
        return np.c_[np.cos(a), np.sin(a)]
    z = 1.0 - 2.0 * (k + 0.5) / max(rays, 1)
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    a = math.pi * (3.0 - math.sqrt(5.0)) * k
    return np.c_[r * np.cos(a), r * np.sin(a), z]


def _z_order(points: np.ndarray) -> np.ndarray:
    """Indices that sort ``points`` (n, 3) along a Z-order (Morton) curve of their bounding box:
    points close in space come close in the order."""
    span = np.ptp(points, axis=0)
    q = ((points - points.min(axis=0)) / np.where(span > 0, span, 1.0) * 1023).astype(np.int64)
    key = np.zeros(len(points), np.int64)
    for bit in range(10):
        for axis in range(3):
            key |= ((q[:, axis] >> bit) & 1) << (3 * bit + axis)
    return np.argsort(key, kind="stable")


class World:
    """The static world of one spec in its own PyBullet DIRECT client.

    ``obstacle_ids`` are the static collision bodies, ``region_ids`` maps region name -> visual ids.
    """

    def __init__(self, spec: Any, gravity: float = 0.0, time_step: float = 1.0 / 240.0):
        self.spec = spec_dict(spec)
        self.dim = int(self.spec["dimension"])
        self.bounds = np.asarray(self.spec["bounds"], float)
        self.robot_radius = float(self.spec["robot"]["radius"])
        self.client = p.connect(p.DIRECT)
        c = self.client
        p.setGravity(0, 0, -gravity, physicsClientId=c)
        p.setTimeStep(time_step, physicsClientId=c)
        self.obstacle_ids: list[int] = []
        self.region_ids: dict[str, list[int]] = {}
        obstacles = self.spec.get("obstacles", [])
        boxes = [ob for ob in obstacles if ob["type"] == "box"]
        if len(boxes) > MERGE_BOXES_ABOVE:
            self.obstacle_ids += self._add_boxes(boxes, OBSTACLE_RGBA)
            obstacles = [ob for ob in obstacles if ob["type"] != "box"]
        for ob in obstacles:
            self.obstacle_ids += self._add(ob, OBSTACLE_RGBA, collide=True)
        for k, (name, reg) in enumerate(self.spec.get("regions", {}).items()):
            self.region_ids[name] = self._add(reg, REGION_RGBAS[k % len(REGION_RGBAS)], collide=False)
        sl = self.spec.get("start_label")
        if sl:
            st = list(self.spec["start"])  # drawn as a flat disc (floor in 3D), not to hide the robot
            disc = {"type": "cylinder", "center": st[:2], "radius": sl["radius"],
                    "height": [float(self.bounds[-1, 0]), float(self.bounds[-1, 0]) + 0.02]}
            self.region_ids[sl["name"]] = self._add(disc, (0.6, 0.6, 0.6, 0.6), collide=False)
        self._markers: list[int] = []

    # ---------------------------------------------------------------- geometry
    def z_range(self, shape: Mapping[str, Any], collide: bool = True) -> tuple[float, float]:
        if self.dim == 2:
            return (0.0, WALL_HEIGHT_2D) if collide else (0.0, 0.02)  # regions: flat, under the car
        h = shape.get("height")
        if h is None:
            return float(self.bounds[2, 0]), float(self.bounds[2, 1])
        return float(h[0]), float(h[1])

    def _body(self, col: int, vis: int, pos, collide: bool) -> int:
        return p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col if collide else -1,
                                 baseVisualShapeIndex=vis, basePosition=list(map(float, pos)),
                                 physicsClientId=self.client)

    def _add(self, shape: Mapping[str, Any], rgba, collide: bool) -> list[int]:
        c = self.client
        t = shape["type"]
        if t == "box":
            lo, hi = self._box_extents(shape, collide)
            he = (hi - lo) / 2
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=he.tolist(), physicsClientId=c) if collide else -1
            vis = p.createVisualShape(p.GEOM_BOX, halfExtents=he.tolist(), rgbaColor=rgba, physicsClientId=c)
            return [self._body(col, vis, (lo + hi) / 2, collide)]
        if t == "sphere" and self.dim == 3:
            r = float(shape["radius"])
            col = p.createCollisionShape(p.GEOM_SPHERE, radius=r, physicsClientId=c) if collide else -1
            vis = p.createVisualShape(p.GEOM_SPHERE, radius=r, rgbaColor=rgba, physicsClientId=c)
            return [self._body(col, vis, shape["center"], collide)]
        if t in ("sphere", "cylinder"):
            r = float(shape["radius"])
            z0, z1 = self.z_range(shape, collide)
            hgt = z1 - z0
            col = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=hgt, physicsClientId=c) if collide else -1
            vis = p.createVisualShape(p.GEOM_CYLINDER, radius=r, length=hgt, rgbaColor=rgba, physicsClientId=c)
            cx, cy = shape["center"][:2]
            return [self._body(col, vis, (cx, cy, (z0 + z1) / 2), collide)]
        if t == "polygon":
            v = np.asarray(shape["vertices"], float)
            z0, z1 = self.z_range(shape, collide)
            if not _convex(v):     # (as the spec loader: the prism would be its convex hull)
                raise ValueError(f"polygon {v.tolist()} is not convex: split it into convex polygons")
            return [self._prism(v, z0, z1, rgba, collide)]
        raise ValueError(f"unknown shape type {t!r}")

    def _box_extents(self, shape: Mapping[str, Any], collide: bool) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) corner of a box in 3D (a 2D box becomes its prism)."""
        lo = np.asarray(shape["min"], float)
        hi = np.asarray(shape["max"], float)
        if self.dim == 2:
            lo = np.r_[lo, 0.0]
            hi = np.r_[hi, self.z_range(shape, collide)[1]]
        return lo, hi

    def _add_boxes(self, boxes: list[Mapping[str, Any]], rgba) -> list[int]:
        """Static compound bodies of up to ``COMPOUND_CHILDREN`` boxes each, neighbours together
        (Z-order of the centres), so each body's bounding box stays small for the broad phase."""
        c = self.client
        lo, hi = (np.array(a) for a in zip(*(self._box_extents(b, True) for b in boxes)))
        centres, halves = (lo + hi) / 2, (hi - lo) / 2
        ids = []
        for chunk in np.array_split(_z_order(centres), -(-len(boxes) // COMPOUND_CHILDREN)):
            kinds = [p.GEOM_BOX] * len(chunk)
            he, at = halves[chunk].tolist(), centres[chunk].tolist()
            col = p.createCollisionShapeArray(kinds, halfExtents=he, collisionFramePositions=at, physicsClientId=c)
            vis = p.createVisualShapeArray(kinds, halfExtents=he, visualFramePositions=at, physicsClientId=c)
            body = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
                                     basePosition=[0.0, 0.0, 0.0], physicsClientId=c)
            for k in range(len(chunk)):
                p.changeVisualShape(body, -1, shapeIndex=k, rgbaColor=rgba, physicsClientId=c)
            ids.append(body)
        return ids

    def _prism(self, v: np.ndarray, z0: float, z1: float, rgba, collide: bool) -> int:
        c = self.client
        if _polygon_area(v) < 0:
            v = v[::-1]
        centre = v.mean(axis=0)
        zc = (z0 + z1) / 2
        hz = (z1 - z0) / 2
        local = v - centre
        n = len(local)
        verts = [[float(a), float(b), -hz] for a, b in local] + [[float(a), float(b), hz] for a, b in local]
        idx: list[int] = []
        for k in range(1, n - 1):           # bottom (facing down) and top (facing up) fans
            idx += [0, k + 1, k]
            idx += [n, n + k, n + k + 1]
        for k in range(n):                  # sides
            a, b = k, (k + 1) % n
            idx += [a, b, n + b, a, n + b, n + a]
        col = p.createCollisionShape(p.GEOM_MESH, vertices=verts, physicsClientId=c) if collide else -1
        vis = p.createVisualShape(p.GEOM_MESH, vertices=verts, indices=idx, rgbaColor=rgba, physicsClientId=c)
        return self._body(col, vis, (centre[0], centre[1], zc), collide)

    # ------------------------------------------------------------------ queries
    def ray_distances(self, centre: np.ndarray, directions: np.ndarray, max_range: float) -> np.ndarray:
        """Distance (m) from ``centre`` along each unit vector of ``directions`` (k, dim) to the
        first obstacle or the workspace's bounds, at most ``max_range``. Rays start on the
        robot's ball (its radius out), so the robot's own body is never seen; regions have no
        collision shape, so rays pass them. 2D: in the plane the car moves in."""
        x = np.asarray(centre, float)[: self.dim]
        d = np.asarray(directions, float).reshape(-1, self.dim)
        near = self.robot_radius
        lift = (lambda v: np.c_[v, np.full(len(v), PLANE_Z_2D)]) if self.dim == 2 else (lambda v: v)
        starts, ends = lift(x + near * d), lift(x + max_range * d)
        hits = p.rayTestBatch(starts.tolist(), ends.tolist(), physicsClientId=self.client)
        out = np.array([near + h[2] * (max_range - near) if h[0] >= 0 else max_range for h in hits], float)
        with np.errstate(divide="ignore", invalid="ignore"):      # (axes a ray does not move along)
            exits = np.where(d > 0, (self.bounds[:, 1] - x) / d, np.where(d < 0, (self.bounds[:, 0] - x) / d, np.inf))
        return np.minimum(out, np.clip(exits.min(axis=1), 0.0, max_range))

    def out_of_bounds(self, x: np.ndarray) -> bool:
        """The robot (ball/disc of ``robot_radius``) leaves the workspace box."""
        r = self.robot_radius
        x = np.asarray(x[: self.dim], float)
        return bool(np.any(x - r < self.bounds[:, 0]) or np.any(x + r > self.bounds[:, 1]))

    def in_contact(self, body: int) -> bool:
        """Whether ``body`` penetrates or touches an obstacle (PyBullet narrow phase; call after
        ``stepSimulation`` or ``performCollisionDetection``)."""
        for cp in p.getContactPoints(bodyA=body, physicsClientId=self.client):
            if cp[8] <= 0.0:
                return True
        return False

    def region(self, name: str) -> Mapping[str, Any]:
        if name in self.spec.get("regions", {}):
            return self.spec["regions"][name]
        sl = self.spec.get("start_label")
        if sl and sl["name"] == name:
            return {"type": "sphere", "center": list(self.spec["start"]), "radius": sl["radius"]}
        raise KeyError(name)

    def set_markers(self, points: np.ndarray, radius: float = 0.05, rgba=(1.0, 0.1, 0.1, 1.0)) -> None:
        """Visual-only markers (e.g. the segment's waypoints), for rendering."""
        c = self.client
        for b in self._markers:
            p.removeBody(b, physicsClientId=c)
        self._markers = []
        vis = p.createVisualShape(p.GEOM_SPHERE, radius=radius, rgbaColor=rgba, physicsClientId=c)
        for pt in np.asarray(points, float):
            pos = list(pt) + ([PLANE_Z_2D] if self.dim == 2 else [])
            self._markers.append(p.createMultiBody(0.0, -1, vis, basePosition=pos, physicsClientId=c))

    def close(self) -> None:
        if self.client is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None


# ====================================================================== base env
def _default_reward(segment, max_steps: int):
    """``TubeReward(segment)`` with its Theorem-1 horizon n_bar set to the env's step limit."""
    from mvltl.rewards import TubeReward

    return TubeReward(segment, max_steps=max_steps)


class SegmentEnv(gym.Env):
    """Common part of the car and drone envs: one reach-avoid segment of a plan.

    Subclasses set ``state_dim``, ``v_max`` (m/s, for the step limit) and ``dt`` (control period, s)
    and implement ``_make_robot``, ``_place`` (set the initial state), ``_advance`` (one control
    period; returns ``collided``), ``_position`` and ``_state_obs``.

    Step limit (truncation): ``max_steps = ceil(time_slack * L / (v_max * dt)) + extra_steps``
    with ``L`` the segment's path length (``segment.cost_to_go[0]``), ``time_slack = 3``,
    ``extra_steps = 100`` (turning, spinning up); override with ``max_steps=``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    robot_name = ""      # "car" / "drone": which dynamics (envs.dynamics) apply
    state_dim = 0
    action_dim = 0
    v_max = 1.0
    dt = 0.1
    gravity = 0.0
    time_step = 1.0 / 240.0

    def __init__(self, spec, segment, reward=None, *, pos_noise: float = 0.05, vel_scale: float = 0.5,
                 heading_noise: float = float(np.pi), max_steps: int | None = None, time_slack: float = 3.0,
                 extra_steps: int = 100, lookahead: int = 0, heading: float | None = None,
                 start_states: list[dict] | None = None, start_states_share: float = 0.0,
                 start_along: float = 0.0, arriving: bool = False, dynamics=None, residual: bool = False,
                 residual_scale: float = 1.0, rays: int = 0, ray_range: float = RAY_RANGE,
                 render_mode: str | None = None,
                 render_size: tuple[int, int] = (320, 320)):
        super().__init__()
        self.dynamics = dynamics_for(self.robot_name, dynamics)
        self.residual = bool(residual)
        self.residual_scale = float(residual_scale)
        if not (math.isfinite(self.residual_scale) and self.residual_scale > 0):
            raise ValueError(f"residual_scale must be a finite number > 0, got {residual_scale!r}")
        self.start_along = float(start_along)
        self.arriving = bool(arriving)
        if not 0.0 <= self.start_along <= 1.0:
            raise ValueError(f"start_along must be in [0, 1], got {start_along!r}")
        self.world = World(spec, gravity=self.gravity, time_step=self.time_step)
        self.dim = self.world.dim
        self.segment = segment
        self.waypoints = np.asarray(segment.waypoints, float)
        self.pos_noise = float(pos_noise)
        self.start_states = list(start_states or [])
        self.start_states_share = float(start_states_share)
        if not 0.0 <= self.start_states_share <= 1.0:
            raise ValueError(f"start_states_share must be in [0, 1], got {start_states_share!r}")
        self.vel_scale = float(vel_scale)
        self.heading_noise = float(heading_noise)
        self.heading = None if heading is None else float(heading)
        length = float(getattr(segment, "length", np.sum(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1))))
        self.time_slack, self.extra_steps = float(time_slack), int(extra_steps)
        self.max_steps = int(max_steps) if max_steps is not None else self.step_limit(length)
        self.reward = reward if reward is not None else _default_reward(segment, self.max_steps)
        self.lookahead = int(lookahead)
        if self.lookahead < 0:
            raise ValueError(f"lookahead must be >= 0, got {lookahead}")
        if self.lookahead and not hasattr(self.reward, "targets"):
            raise ValueError(f"lookahead={lookahead} needs a reward with targets(k) "
                             f"({type(self.reward).__name__} has none)")
        if isinstance(rays, bool) or not isinstance(rays, (int, np.integer)) or not 0 <= rays <= MAX_RAYS:
            raise ValueError(f"rays must be an integer in [0, {MAX_RAYS}], got {rays!r}")
        self.rays = int(rays)
        self.ray_range = float(ray_range)
        if self.rays and not (math.isfinite(self.ray_range) and self.ray_range > self.world.robot_radius):
            raise ValueError(f"ray_range must be a finite length above the robot's radius "
                             f"({self.world.robot_radius:g} m), got {ray_range!r}")
        self._ray_dirs = ray_directions(self.rays, self.dim)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.render_size = tuple(render_size)
        ed = int(self.reward.extra_dim)
        elo = np.broadcast_to(np.asarray(getattr(self.reward, "extra_low", 0.0), np.float32), (ed,))
        ehi = np.broadcast_to(np.asarray(getattr(self.reward, "extra_high", 1.0), np.float32), (ed,))
        signed = np.ones(self.state_dim + self.lookahead * self.dim, np.float32)
        prior = np.ones(self.action_dim if self.residual else 0, np.float32)
        ranges = np.ones(self.rays, np.float32)
        self._obs_low = np.r_[-signed, 0.0 * ranges, -prior, elo].astype(np.float32)
        self._obs_high = np.r_[signed, ranges, prior, ehi].astype(np.float32)
        self.observation_space = gym.spaces.Box(self._obs_low, self._obs_high, dtype=np.float32)
        self.robot = self._make_robot()
        self._steps = 0
        self._x = np.zeros(self.dim)
        self._markers_set = False

    # ------------------------------------------------------------------ gym API
    def _check_action(self, action) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action {action!r} has shape {a.shape}, expected {self.action_space.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action {action!r} is not finite (NaN/inf components are rejected)")
        return np.clip(a, -1.0, 1.0)

    def _sample_start(self) -> np.ndarray:
        w0 = self.waypoints[0]
        for _ in range(200):
            x = w0 + self.np_random.normal(0.0, self.pos_noise, size=self.dim) if self.pos_noise > 0 else w0.copy()
            if not self.world.out_of_bounds(x) and not self._collides_at(x):
                return x
        return w0.copy()

    def _collides_at(self, x) -> bool:
        return False

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        x0 = self._sample_start()
        options = dict(options or {})
        along = None
        # A share of the starts are recorded states (handover_state) the chain handed over here.
        if self.start_states and "x0" not in options and self.np_random.uniform() < self.start_states_share:
            options.update(self.start_states[int(self.np_random.integers(len(self.start_states)))])
        # A share start further along the path, moving along it (``start_along``).
        elif self.start_along and "x0" not in options and self.np_random.uniform() < self.start_along:
            along = self._sample_along()
            if along is not None:
                x0, direction, speed, _index = along
                options.update(self._moving_options(direction, speed, ALONG_HEADING_NOISE))
        # A piece the chain hands over to starts moving, as the chain hands over: forward along
        # its heading (the arrival direction within heading_noise) at 0.5-1 x vel_scale x top speed.
        if self.arriving and along is None and not {"v", "heading", "yaw"} & set(options):
            h = self._base_heading(x0)
            direction = np.r_[math.cos(h), math.sin(h), np.zeros(self.dim - 2)]
            options.update(self._moving_options(direction, self.vel_scale * float(self.np_random.uniform(*ALONG_SPEED)),
                                                self.heading_noise))
        if "x0" in options:
            x0 = np.asarray(options["x0"], float)
        self._place(x0, options)
        self._steps = 0
        self._x = self._position()
        if along is not None and hasattr(self.reward, "reset_along"):
            self.reward.reset_along(self._x.copy(), along[3])
        else:
            self.reward.reset(self._x.copy())
        return self._obs(), {"x": self._x.copy(), "along": along is not None}

    def _sample_along(self):
        """A start on the path past its first point: a point at a uniform arc length in
        [0, (1 - ALONG_END) L) plus N(0, ALONG_NOISE^2) per coordinate, collision-free and in
        bounds (up to 50 draws), moving along the path (its direction there) at a speed of
        U(ALONG_SPEED) times the robot's maximum: the states the chain hands a policy over in,
        spread over the whole path instead of its start (a reverse curriculum). Returns
        (x, direction, speed fraction, waypoint index) or None (no such point)."""
        w = self.waypoints
        steps = np.linalg.norm(np.diff(w, axis=0), axis=1)
        total = float(steps.sum())
        if len(w) < 2 or total <= 1e-9:
            return None
        cum = np.concatenate([[0.0], np.cumsum(steps)])
        for _ in range(50):
            s = float(self.np_random.uniform(0.0, (1.0 - ALONG_END) * total))
            j = int(min(np.searchsorted(cum, s, side="right") - 1, len(steps) - 1))
            while steps[j] <= 1e-9 and j + 1 < len(steps):
                j += 1
            t = min(max((s - cum[j]) / max(steps[j], 1e-12), 0.0), 1.0)
            x = w[j] + t * (w[j + 1] - w[j]) + self.np_random.normal(0.0, ALONG_NOISE, size=self.dim)
            if self.world.out_of_bounds(x) or self._collides_at(x):
                continue
            direction = (w[j + 1] - w[j]) / max(steps[j], 1e-12)
            return x, direction, float(self.np_random.uniform(*ALONG_SPEED)), j
        return None

    def _moving_options(self, direction: np.ndarray, speed: float, heading_noise: float) -> dict:
        """``_place`` options for a robot moving at ``speed`` times its top speed, heading along
        unit ``direction`` within +-``heading_noise`` (uniform)."""
        return {}

    def step(self, action):
        a = self._check_action(action)
        if self.residual:          # the action corrects the path-following prior, within its scale
            a = np.clip(self.prior_action() + self.residual_scale * a, -1.0, 1.0)
        x_prev = self._x
        collided = bool(self._advance(a))
        self._x = self._position()
        if self.world.out_of_bounds(self._x):
            collided = True
        self._steps += 1
        r, reached = self.reward(x_prev.copy(), self._x.copy(), collided)
        terminated = bool(collided or reached)
        truncated = bool(self._steps >= self.max_steps and not terminated)
        info = {"x": self._x.copy(), "collided": collided, "reached": bool(reached), "steps": self._steps}
        return self._obs(), float(r), terminated, truncated, info

    def handover_state(self) -> dict:
        """The robot's full state as ``reset(options=...)`` takes it back (JSON-able): the chained
        policy records it where it switches segments, and training can start from it."""
        return {"x0": self._x.tolist(), **self._state_options()}

    def _state_options(self) -> dict:
        """``_place`` options that restore the robot's state besides its position."""
        return {}

    def step_limit(self, length: float) -> int:
        """Truncation for a segment of path length ``length`` (see ``step_limit_for``)."""
        return self.step_limit_for(length, self.time_slack, self.extra_steps)

    @classmethod
    def step_limit_for(cls, length: float, time_slack: float = 3.0, extra_steps: int = 100) -> int:
        """``ceil(time_slack L / (v_max dt)) + extra_steps`` for this robot."""
        return int(np.ceil(time_slack * length / (cls.v_max * cls.dt))) + int(extra_steps)

    @classmethod
    def nominal_steps_for(cls, length: float) -> int:
        """``ceil(L / (v_max dt))`` (at least 1): the control steps to cover path length ``L`` at
        the robot's top speed, the nominal step count of a segment (Theorem 1's n-bar as the
        paper sets it; ``TrainConfig.n_bar = "nominal"``)."""
        return max(1, int(np.ceil(float(length) / (cls.v_max * cls.dt) - 1e-9)))

    def set_segment(self, segment, reward, max_steps: int | None = None) -> np.ndarray:
        """Switch to another segment without touching the robot (chained policies, eq. 9): new
        waypoints and reward (reset at the current position), the step counter restarts and the
        step limit is the new segment's (or ``max_steps``). The reward's observation size must not
        change. Returns the observation under the new segment."""
        if int(reward.extra_dim) != int(self.reward.extra_dim):
            raise ValueError(f"set_segment: the new reward's extra_dim {reward.extra_dim} differs from "
                             f"{self.reward.extra_dim} (the observation size would change)")
        if self.lookahead and not hasattr(reward, "targets"):
            raise ValueError("set_segment: lookahead needs a reward with targets(k)")
        self.segment = segment
        self.waypoints = np.asarray(segment.waypoints, float)
        length = float(getattr(segment, "length", np.sum(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1))))
        self.max_steps = int(max_steps) if max_steps is not None else self.step_limit(length)
        self.reward = reward
        self._steps = 0
        self._markers_set = False
        self.reward.reset(self._x.copy())
        return self._obs()

    def _base_heading(self, x0) -> float:
        """Mean initial heading (yaw): ``heading`` when given, else the direction to waypoint 1."""
        if self.heading is not None:
            return self.heading
        nxt = self.waypoints[1] if len(self.waypoints) > 1 else self.waypoints[0]
        d = (nxt - np.asarray(x0, float))[:2]
        return math.atan2(d[1], d[0]) if np.linalg.norm(d) > 1e-9 else 0.0

    def _heading(self) -> float | None:
        """Angle of the frame the actions act in (the car's heading); None: the world frame."""
        return None

    def prior_action(self) -> np.ndarray:
        """The path-following prior: a naive action toward the reward's next target
        (``reward.targets(1)``; the tube's: the waypoint after the best ball), with no model of
        the dynamics, only what each action component commands (car: turn toward it and drive;
        drone: fly at it). Zeros (stop, hover) when the reward has no targets or the target is
        the robot's own position. With ``residual`` the policy's action is added to it."""
        rel = self._prior_target()
        if rel is None:
            return np.zeros(self.action_space.shape, np.float32)
        return np.clip(self._toward(rel), -1.0, 1.0).astype(np.float32)

    def _prior_target(self) -> np.ndarray | None:
        """The next target relative to the robot, or None (no target, or the robot is on it)."""
        if not hasattr(self.reward, "targets"):
            return None
        rel = np.asarray(self.reward.targets(1), float).reshape(-1)[: self.dim] - self._x
        return None if float(np.linalg.norm(rel)) < 1e-9 else rel

    def heuristic_action(self) -> np.ndarray:
        """``prior_action``, for the warm-up of a policy that is not residual; uniform random
        where the prior has no target (TL with no region ahead, NED inside its goal)."""
        if self._prior_target() is None:
            return self.np_random.uniform(-1.0, 1.0, size=self.action_space.shape).astype(np.float32)
        return self.prior_action()

    def _toward(self, rel: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _action_frame(self) -> np.ndarray | None:
        """R (2, 2), the xy rotation of the frame the actions act in (``_heading``), so that a
        world row vector v becomes ``v @ R`` in that frame; None: the world frame."""
        h = self._heading()
        if h is None:
            return None
        c, s = math.cos(h), math.sin(h)
        return np.array([[c, -s], [s, c]])

    def _lookahead_obs(self) -> np.ndarray:
        """The next ``lookahead`` targets of the reward (``reward.targets(k)``: the waypoints ahead
        of the best ball) relative to the robot, in the frame its actions act in, squashed as
        ``d / (|d| + LOOKAHEAD_SCALE)`` (direction kept, length in [0, 1))."""
        if not self.lookahead:
            return np.zeros(0, np.float32)
        rel = np.asarray(self.reward.targets(self.lookahead), float).reshape(self.lookahead, self.dim) - self._x
        turn = self._action_frame()
        if turn is not None:
            rel[:, :2] = rel[:, :2] @ turn          # world -> the actions' frame
        norm = np.linalg.norm(rel, axis=1, keepdims=True)
        return (rel / (norm + LOOKAHEAD_SCALE)).astype(np.float32).reshape(-1)

    def _range_obs(self) -> np.ndarray:
        """``rays`` ranges to the nearest obstacle or bound (``World.ray_distances``) along
        directions fixed in the frame the actions act in, each divided by ``ray_range`` (1:
        nothing within range)."""
        if not self.rays:
            return np.zeros(0, np.float32)
        d = self._ray_dirs.copy()
        turn = self._action_frame()
        if turn is not None:
            d[:, :2] = d[:, :2] @ turn.T            # the actions' frame -> world
        return (self.world.ray_distances(self._x, d, self.ray_range) / self.ray_range).astype(np.float32)

    def observation_layout(self) -> list[dict]:
        """The observation's parts in order (``_obs``): name, first index, size and what each
        holds; the same layout a policy exported for a robot reads (``mvltl export``)."""
        parts = [("state", self.state_dim, list(self.state_names)),
                 ("lookahead", self.lookahead * self.dim,
                  f"the next {self.lookahead} targets of the reward (tube: the waypoints after the best "
                  f"ball) minus the robot's position, in the frame the actions act in "
                  f"({'the body' if type(self)._heading is not SegmentEnv._heading else 'the world'}), each squashed as "
                  f"d / (|d| + {LOOKAHEAD_SCALE:g} m)"),
                 ("ranges", self.rays,
                  f"{self.rays} ranges to the nearest obstacle or workspace bound, along directions spread "
                  f"evenly in the frame the actions act in (ray_directions), divided by {self.ray_range:g} m "
                  f"(1: nothing within range)"),
                 ("prior_action", self.action_dim if self.residual else 0,
                  "the path-following prior's action toward the first target (prior_action)"),
                 ("reward_extra", int(self.reward.extra_dim), type(self.reward).__name__ + ".extra(): "
                  + (self.reward.extra.__doc__ or "").strip().split("\n")[0])]
        layout, first = [], 0
        for name, size, meaning in parts:
            if size:
                layout.append(dict(name=name, first=first, size=int(size), meaning=meaning))
                first += int(size)
        return layout

    def _obs(self) -> np.ndarray:
        prior = self.prior_action() if self.residual else np.zeros(0, np.float32)
        o = np.r_[self._state_obs(), self._lookahead_obs(), self._range_obs(), prior,
                  np.asarray(self.reward.extra(), np.float32).reshape(-1)]
        return np.clip(o.astype(np.float32), self._obs_low, self._obs_high)

    def _norm_pos(self, x) -> np.ndarray:
        lo, hi = self.world.bounds[:, 0], self.world.bounds[:, 1]
        return 2.0 * (np.asarray(x[: self.dim]) - lo) / (hi - lo) - 1.0

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .render import render_world

        if not self._markers_set:
            self.world.set_markers(self.waypoints)
            self._markers_set = True
        return render_world(self.world, self._x, size=self.render_size)

    def close(self):
        if getattr(self, "world", None) is not None:
            self.world.close()
            self.world = None
