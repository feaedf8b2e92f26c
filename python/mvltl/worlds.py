"""Generated test and benchmark worlds: goal rooms behind narrow doors, a sealed room, a bent
corridor (issue 12). ``narrow_passage_world`` returns a spec document (a dict: write it as JSON
and load it with ``mvltl.load_spec``) whose minimum violation is known by construction."""

from __future__ import annotations

__all__ = ["narrow_passage_world", "PHI_FIN", "PHI_INF"]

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
