"""Python sees the planner's geometry (bindings/geometry.cpp): labels, point-in-shape and the
nearest point, checked against an independent NumPy oracle written here, on 10 000 random points
per shape kind, 2D and 3D (issue 26: no second copy of the geometry in the package)."""
from __future__ import annotations

import json

import numpy as np
import pytest

import mvltl
from mvltl import _core, rewards

N = 10_000


def oracle_contains(shape: dict, x: np.ndarray) -> np.ndarray:
    """Closed shapes, rows of x; the polygon is convex and counter-clockwise."""
    kind = shape["type"]
    if kind == "box":
        return np.all((x >= shape["min"]) & (x <= shape["max"]), axis=1)
    if kind == "sphere":
        return np.linalg.norm(x - shape["center"], axis=1) <= shape["radius"]
    if kind == "cylinder":
        z0, z1 = shape["height"]
        return (np.linalg.norm(x[:, :2] - shape["center"], axis=1) <= shape["radius"]) & (x[:, 2] >= z0) & (x[:, 2] <= z1)
    v = np.asarray(shape["vertices"], float)
    e = np.roll(v, -1, axis=0) - v
    rel = x[:, None, :2] - v[None]
    inside = np.all(e[None, :, 0] * rel[..., 1] - e[None, :, 1] * rel[..., 0] >= 0, axis=1)
    if shape.get("height") is not None:
        inside &= (x[:, 2] >= shape["height"][0]) & (x[:, 2] <= shape["height"][1])
    return inside


def random_shape(kind: str, dim: int, rng: np.random.Generator) -> dict:
    c = rng.uniform(3, 7, dim)
    if kind == "box":
        return dict(type="box", min=(c - rng.uniform(0.5, 2, dim)).tolist(), max=(c + rng.uniform(0.5, 2, dim)).tolist())
    if kind == "sphere":
        return dict(type="sphere", center=c.tolist(), radius=float(rng.uniform(0.5, 2.5)))
    if kind == "cylinder":
        return dict(type="cylinder", center=c[:2].tolist(), radius=float(rng.uniform(0.5, 2.5)),
                    height=sorted(rng.uniform(1, 9, 2).tolist()))
    angles = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 9)))     # a convex polygon, counter-clockwise
    r = rng.uniform(1, 3)
    vertices = np.stack([c[0] + r * np.cos(angles), c[1] + r * np.sin(angles)], axis=1).tolist()
    shape = dict(type="polygon", vertices=vertices)
    if dim == 3:
        shape["height"] = sorted(rng.uniform(1, 9, 2).tolist())
    return shape


CASES = [("box", 2), ("box", 3), ("sphere", 2), ("sphere", 3), ("cylinder", 3), ("polygon", 2), ("polygon", 3)]


@pytest.mark.parametrize("kind, dim", CASES)
def test_labels_are_the_planners_on_random_points(kind, dim):
    rng = np.random.default_rng(CASES.index((kind, dim)))
    regions = {f"r{i}": random_shape(kind, dim, rng) for i in range(5)}
    spec = mvltl.parse_spec(json.dumps(dict(dimension=dim, bounds=[[0, 10]] * dim, start=[0.01] * dim,
                                            regions=regions, task="F r0")), "random.json")
    label = rewards.labeler_from_spec(spec)
    x = rng.uniform(0, 10, (N, dim))
    expected = {name: oracle_contains(s, x) for name, s in json.loads(spec.to_json())["regions"].items()}
    got = [label(p) for p in x]
    for name, inside in expected.items():
        assert np.array_equal(np.array([name in g for g in got]), inside), name


def normalised(shape: dict, dim: int) -> dict:
    """The shape as the loader keeps it (a polygon counter-clockwise), for the oracle."""
    spec = mvltl.parse_spec(json.dumps(dict(dimension=dim, bounds=[[0, 10]] * dim, start=[0.01] * dim,
                                            regions={"a": shape}, task="F a")), "one-shape.json")
    return json.loads(spec.to_json())["regions"]["a"]


@pytest.mark.parametrize("kind, dim", CASES)
def test_nearest_points_are_in_the_shape_and_no_farther_than_any_sampled_point(kind, dim):
    rng = np.random.default_rng(100 + CASES.index((kind, dim)))
    shape = random_shape(kind, dim, rng)
    core = _core.parse_shape(json.dumps(shape), dim)
    samples = rng.uniform(0, 10, (20_000, dim))
    inside = samples[oracle_contains(normalised(shape, dim), samples)]
    assert len(inside) > 20                                             # (the check below is not empty)
    for x in rng.uniform(0, 10, (300, dim)):
        p = rewards.nearest_in_shape(shape, x)
        assert core.distance(p) <= 1e-9                                     # in the closed shape
        d = np.linalg.norm(x - p)
        assert d == pytest.approx(core.distance(x), abs=1e-9)
        assert d <= np.linalg.norm(inside - x, axis=1).min() + 1e-9         # no sampled inside point is nearer


def test_bad_shapes_and_points_are_clear_errors():
    with pytest.raises(mvltl.SpecError, match="radius"):
        _core.parse_shape('{"type": "sphere", "center": [0, 0], "radius": -1}', 2)
    with pytest.raises(mvltl.SpecError, match="not convex"):
        _core.parse_shape('{"type": "polygon", "vertices": [[0, 0], [2, 0], [1, 0.2], [1, 2]]}', 2)
    label = rewards.labeler_from_spec(json.dumps(dict(dimension=2, bounds=[[0, 1], [0, 1]], start=[0.5, 0.5],
                                                      task="F o")))
    with pytest.raises(ValueError):
        label([np.nan, 0.5])
