"""Generated test and benchmark worlds: goal rooms behind narrow doors, a sealed room, a bent
corridor. ``narrow_passage_world`` returns a spec document (a dict: write it as JSON
and load it with ``mvltl.load_spec``) whose minimum violation is known by construction."""

from __future__ import annotations

__all__ = ["CLUTTERED_TASKS", "cluttered_world", "narrow_passage_world", "PHI_FIN", "PHI_INF"]

PHI_FIN = "G !o & F g1 & F g2 & F g3"
PHI_INF = "G !o & G F g1 & G F g2 & G F g3"
WALL = 0.1


def _box(lo, hi, height):
    return {"type": "box", "min": lo + ([0.0] if height else []), "max": hi + ([height] if height else [])}


def _room(x0, y0, size, door, width, height):
    """Walls of a square room with a door of `width` in the wall `door` ('s', 'n', 'w', 'e'), or none."""
    x1, y1 = x0 + size, y0 + size
    mid_x, mid_y = x0 + size / 2, y0 + size / 2
    walls = []
    for side, (lo, hi) in {"s": ([x0, y0], [x1, y0 + WALL]), "n": ([x0, y1 - WALL], [x1, y1]),
                           "w": ([x0, y0], [x0 + WALL, y1]), "e": ([x1 - WALL, y0], [x1, y1])}.items():
        if side != door:
            walls.append(_box(lo, hi, height))
        elif side in "sn":  # two pieces around a gap of `width` in the middle
            walls += [_box(lo, [mid_x - width / 2, hi[1]], height), _box([mid_x + width / 2, lo[1]], hi, height)]
        else:
            walls += [_box(lo, [hi[0], mid_y - width / 2], height), _box([lo[0], mid_y + width / 2], hi, height)]
    return walls


def _bent_corridor(x0, y0, width, height):
    """An L-shaped corridor of `width` from (x0, y0): 2 m east, then 2 m north, walled on both sides."""
    return [_box([x0, y0 - WALL], [x0 + 2 + width + WALL, y0], height),
            _box([x0, y0 + width], [x0 + 2, y0 + width + WALL], height),
            _box([x0 + 2 + width, y0 - WALL], [x0 + 2 + width + WALL, y0 + 2 + width], height),
            _box([x0 + 2 - WALL, y0 + width], [x0 + 2, y0 + 2 + width], height)]


def narrow_passage_world(dimension: int = 2, variant: int = 0, sealed: bool = True,
                         robot_radius: float = 0.25, margin: float = 0.05) -> dict:
    """A 10 x 10 m world (3D: 10 x 10 x 2 m, walls of full height, lids on the rooms, a floating
    ball): g1 in a room behind a door `margin` wider than the robot, g2 in a room that is sealed
    (or has such a door: the feasible twin), g3 at the end of a bent corridor of that width.
    ``variant`` moves the doors to other walls. Minimum violation when sealed: 1 for PHI_FIN,
    2 for PHI_INF; 0 on the twin."""
    height = 2.0 if dimension == 3 else None
    width = 2 * robot_radius + margin
    doors = ["snwe"[(variant + k) % 4] for k in range(2)]
    obstacles = _room(1.0, 5.5, 2.5, doors[0], width, height)
    obstacles += _room(6.0, 6.0, 2.5, None if sealed else doors[1], width, height)
    obstacles += _bent_corridor(4.0, 1.0, width, height)
    if dimension == 3:
        obstacles += [{"type": "box", "min": [1.0, 5.5, 1.9], "max": [3.5, 8.0, 2.0]},
                      {"type": "box", "min": [6.0, 6.0, 1.9], "max": [8.5, 8.5, 2.0]},
                      {"type": "sphere", "center": [5.0, 5.0, 1.0], "radius": 0.4}]
    z = [1.0] if dimension == 3 else []
    ball = lambda c: {"type": "sphere", "center": c + z, "radius": 0.3}  # noqa: E731
    return {
        "dimension": dimension,
        "bounds": [[0, 10], [0, 10], [0, 2]][:dimension],
        "robot": {"radius": robot_radius},
        "start": [1.0, 1.0] + z,
        "obstacles": obstacles,
        "regions": {"g1": ball([2.25, 6.75]), "g2": ball([7.25, 7.25]),
                    "g3": ball([4.0 + 2 + width / 2, 1.0 + 2 + width / 2 - 0.4])},
        "task": PHI_INF,
        "planner": {"step": 0.5, "iterations": 2000},
    }


# ----------------------------------------------------------------------------- random cluttered worlds

#: Tasks of the random cluttered worlds: the paper's car task φ1,inf and quadrotor task φ2,inf.
CLUTTERED_TASKS = {2: "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))", 3: "G !o & G F g1 & G F g2 & G F g3"}


def cluttered_world(seed: int, dimension: int = 2, clutter: int | None = None) -> dict:
    """A random cluttered world in the style of the paper's (car_phi1.yaml, drone_phi2.yaml): a
    10 x 10 m floor (3D: 10 x 10 x 4 m), ``clutter`` random obstacles (2D: 26 boxes and discs;
    3D: 24 boxes from the floor, pillars and floating balls), three goal regions g1-g3 and the
    start (``ginit``, a 0.4 m ball around it), all clear of the obstacles with room for the robot
    (0.2 m car, 0.15 m quadrotor). Task: the car's φ1,inf (g1, g2, g3, back to the start, forever)
    or the quadrotor's φ2,inf (each goal infinitely often). Deterministic in ``seed``; a spec
    document (dict) for ``mvltl.load_spec`` after writing it as JSON."""
    import numpy as np

    if dimension not in (2, 3):
        raise ValueError(f"dimension must be 2 or 3, got {dimension!r}")
    rng = np.random.default_rng([int(seed), dimension])
    size, height = 10.0, 4.0
    robot = 0.2 if dimension == 2 else 0.15
    n = (26 if dimension == 2 else 24) if clutter is None else int(clutter)
    r4 = lambda v: round(float(v), 3)  # noqa: E731

    def point(margin: float) -> np.ndarray:
        xy = rng.uniform(margin, size - margin, 2)
        return xy if dimension == 2 else np.r_[xy, rng.uniform(0.8, height - 0.8)]

    # goals and start first, far apart; obstacles must keep clear of them
    keep_clear: list[tuple[np.ndarray, float]] = []
    start = np.r_[1.0, 1.0] if dimension == 2 else np.r_[1.0, 1.0, 1.0]
    keep_clear.append((start, 0.4 + robot + 0.3))
    goals = {}
    while len(goals) < 3:
        c = point(1.0)
        if all(np.linalg.norm((c - k)[:2]) > 2.5 for k, _ in keep_clear):
            goals[f"g{len(goals) + 1}"] = c
            keep_clear.append((c, 0.5 + robot + 0.2))

    def clear_of_keep(lo: np.ndarray, hi: np.ndarray) -> bool:
        """The box [lo, hi] (xy) leaves each kept ball of the floor plan free."""
        for c, r in keep_clear:
            d = np.maximum(np.maximum(lo - c[:2], 0.0), c[:2] - hi)
            if float(np.linalg.norm(d)) <= r:
                return False
        return True

    obstacles = []
    while len(obstacles) < n:
        kind = rng.random()
        c = rng.uniform(0.0, size, 2)
        if kind < 0.5:                                             # a box (a building in 3D)
            w = rng.uniform(0.4, 1.1, 2)
            lo, hi = c - w / 2, c + w / 2
            shape = {"type": "box", "min": [r4(v) for v in lo], "max": [r4(v) for v in hi]}
            if dimension == 3:
                shape = {"type": "box", "min": [r4(lo[0]), r4(lo[1]), 0.0],
                         "max": [r4(hi[0]), r4(hi[1]), r4(rng.uniform(0.8, 2.6))]}
        else:
            radius = float(rng.uniform(0.2, 0.45))
            lo, hi = c - radius, c + radius
            if dimension == 2:
                shape = {"type": "sphere", "center": [r4(c[0]), r4(c[1])], "radius": r4(radius)}
            elif kind < 0.75:                                      # a pillar
                shape = {"type": "cylinder", "center": [r4(c[0]), r4(c[1])], "radius": r4(radius * 0.6),
                         "height": [0.0, 3.5]}
            else:                                                  # a floating ball
                shape = {"type": "sphere", "center": [r4(c[0]), r4(c[1]), r4(rng.uniform(1.0, 3.0))],
                         "radius": r4(radius)}
        if clear_of_keep(np.asarray(lo), np.asarray(hi)):
            obstacles.append(shape)
    regions = {name: {"type": "sphere", "center": [r4(v) for v in c], "radius": 0.5} for name, c in goals.items()}
    return {
        "description": f"random cluttered world (mvltl.worlds.cluttered_world seed {seed}, dimension {dimension})",
        "dimension": dimension,
        "bounds": [[0, size], [0, size]] + ([[0, height]] if dimension == 3 else []),
        "robot": {"radius": robot},
        "start": [float(v) for v in start],
        "start_label": {"name": "ginit", "radius": 0.4},
        "obstacle_label": "o",
        "obstacles": obstacles,
        "regions": regions,
        "task": CLUTTERED_TASKS[dimension],
        "planner": {"step": 0.5 if dimension == 2 else 0.6, "iterations": 5000, "seed": 0},
    }
