"""Occupancy grid maps as input (spec key ``map``: ROS map_server YAML + PGM / PNG image in 2D,
a voxel .npy array in 3D; cpp/src/spec/occupancy_map.cpp): the cells agree with the image under map_server's rule, the
boxes cover exactly the blocked cells, bad map files are spec errors naming file and key, and
the shipped floor plan plans collision-free (checked on the grid itself) and certified."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mvltl

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def write_pgm(path: Path, pixels: np.ndarray) -> None:
    rows, cols = pixels.shape
    path.write_bytes(f"P5\n{cols} {rows}\n255\n".encode() + pixels.astype(np.uint8).tobytes())


def map_spec(tmp_path: Path, image: str, resolution=0.1, origin=(0.0, 0.0), negate=0, occupied=0.65, free=0.196,
             unknown="obstacle", extra: str = "") -> mvltl.Spec:
    (tmp_path / "m.yaml").write_text(f"image: {image}\nresolution: {resolution}\norigin: [{origin[0]}, {origin[1]}, 0]\n"
                                     f"negate: {negate}\noccupied_thresh: {occupied}\nfree_thresh: {free}\n{extra}")
    (tmp_path / "s.yaml").write_text(json.dumps(dict(dimension=2, map=dict(file="m.yaml", unknown=unknown),
                                                     robot=dict(radius=0.0), start=[origin[0] + 0.01, origin[1] + 0.01],
                                                     task="F o")))
    return mvltl.load_spec(tmp_path / "s.yaml")


def expected_blocked(pixels: np.ndarray, negate: int, occupied: float, free: float, unknown_blocks: bool) -> np.ndarray:
    """map_server's trinary rule, with the image's row 0 at the top: blocked[row from bottom, col]."""
    p = pixels.astype(float) / 255.0
    occ = p if negate else 1.0 - p
    blocked = (occ > occupied) | (unknown_blocks & ~(occ < free))
    return blocked[::-1]


def covered(spec: mvltl.Spec, points: np.ndarray) -> np.ndarray:
    boxes = [(np.array(o["min"]), np.array(o["max"])) for o in json.loads(spec.to_json())["obstacles"]]
    assert all(o["type"] == "box" for o in json.loads(spec.to_json())["obstacles"])
    inside = np.zeros(len(points), bool)
    for lo, hi in boxes:
        inside |= np.all((points >= lo) & (points <= hi), axis=1)
    return inside


@pytest.mark.parametrize("negate, unknown", [(0, "obstacle"), (1, "obstacle"), (0, "free")])
@pytest.mark.parametrize("kind", ["pgm", "png"])
def test_grid_cells_agree_with_the_image(tmp_path, kind, negate, unknown):
    rng = np.random.default_rng(3)
    pixels = rng.choice([0, 40, 128, 200, 254, 255], size=(17, 23))      # every class, in runs and alone
    pixels[5:9, 4:15] = 0                                                   # a block merged across rows
    pixels[-1, 0] = 0 if negate else 254                                    # the start's cell is free
    if kind == "pgm":
        write_pgm(tmp_path / "m.pgm", pixels)
    else:
        from PIL import Image

        Image.fromarray(pixels.astype(np.uint8), mode="L").save(tmp_path / "m.png")
    origin, res = (-1.5, 2.0), 0.1
    spec = map_spec(tmp_path, f"m.{kind}", resolution=res, origin=origin, negate=negate, unknown=unknown)
    rows, cols = pixels.shape
    np.testing.assert_allclose(spec.bounds, [[origin[0], origin[0] + cols * res], [origin[1], origin[1] + rows * res]])
    want = expected_blocked(pixels, negate, 0.65, 0.196, unknown == "obstacle")
    r, c = np.mgrid[0:rows, 0:cols]
    centres = np.stack([origin[0] + (c.ravel() + 0.5) * res, origin[1] + (r.ravel() + 0.5) * res], axis=1)
    assert np.array_equal(covered(spec, centres), want.ravel())
    # merged: fewer boxes than blocked cells, and none reaching a free cell's centre
    assert len(json.loads(spec.to_json())["obstacles"]) < want.sum()


BAD_MAPS = [   # (the map YAML, the message it gives)
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\n", r"m\.yaml: origin: a rotated map"),
    ("image: missing.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", r"missing\.pgm: cannot read the file"),
    ("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\n", r"m\.yaml: resolution: must be > 0"),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.9\n", r"thresholds must satisfy"),
    ("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", r"bad\.pgm: not a readable PGM image"),
    ("image: m.gif\nresolution: 0.1\norigin: [0, 0, 0]\n", r"m\.yaml: image: 'm\.gif': expected a \.pgm or \.png"),
]


@pytest.mark.parametrize("map_yaml, message", BAD_MAPS)
def test_bad_map_files_name_the_file_and_key(tmp_path, map_yaml, message):
    write_pgm(tmp_path / "m.pgm", np.full((4, 4), 254))
    (tmp_path / "bad.pgm").write_bytes(b"P5\n4 4\n255\n\x00")           # shorter than 4 x 4
    np.testing.assert_allclose(map_spec(tmp_path, "m.pgm").bounds, [[0.0, 0.4], [0.0, 0.4]])   # valid as written
    (tmp_path / "m.yaml").write_text(map_yaml)
    with pytest.raises(mvltl.SpecError, match=message):
        mvltl.load_spec(tmp_path / "s.yaml")


def test_a_3d_map_is_a_voxel_map(tmp_path):
    write_pgm(tmp_path / "m.pgm", np.full((4, 4), 254))
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    (tmp_path / "s3.yaml").write_text(json.dumps(dict(dimension=3, map="m.yaml", start=[0, 0, 0], task="F o")))
    with pytest.raises(mvltl.SpecError, match=r"m\.yaml: voxels: missing"):
        mvltl.load_spec(tmp_path / "s3.yaml")


def test_the_floor_plan_plans_collision_free_on_its_grid_and_certified():
    spec = mvltl.load_spec(EXAMPLES / "floor_plan.yaml")
    plan = mvltl.plan(spec, seed=0)
    assert plan.found and plan.violation["total"] == 1 and plan.minimal      # the store room is sealed
    assert plan.certificate["computed"] and plan.lower_bound == 1
    # independent check on the grid itself: no occupied cell within the robot's radius of the path
    text = (EXAMPLES / "maps" / "floor.pgm").read_bytes()
    header_end = text.index(b"\n255\n") + 5
    cols, rows = map(int, text[:header_end].split(b"\n")[2].split())
    pixels = np.frombuffer(text[header_end:], np.uint8).reshape(rows, cols)
    blocked = expected_blocked(pixels, 0, 0.65, 0.196, True)
    res, radius = 0.05, 0.2
    occupied = np.argwhere(blocked)                                          # (row from bottom, col)
    centres = np.stack([(occupied[:, 1] + 0.5) * res, (occupied[:, 0] + 0.5) * res], axis=1)
    points = np.concatenate([plan.points("prefix"), plan.points("suffix")])
    for a, b in zip(points[:-1], points[1:]):
        for t in np.linspace(0, 1, max(2, int(np.linalg.norm(b - a) / (res / 2)) + 1)):
            p = a + t * (b - a)
            gap = np.linalg.norm(np.maximum(np.abs(centres - p) - res / 2, 0), axis=1)   # to each occupied cell
            assert gap.min() >= radius - 1e-9, (p, gap.min())


def test_a_map_and_its_boxes_written_out_are_the_same_world(tmp_path):
    spec = mvltl.load_spec(EXAMPLES / "floor_plan.yaml")
    written = tmp_path / "boxes.json"
    written.write_text(spec.to_json())                                       # the map's boxes as obstacles
    again = mvltl.load_spec(written)
    assert again.fingerprint == spec.fingerprint
    a, b = mvltl.plan(spec, seed=0, iterations=500), mvltl.plan(again, seed=0, iterations=500)
    assert a.lower_bound == b.lower_bound == 1 and a.violation == b.violation
    np.testing.assert_array_equal(a.points("prefix"), b.points("prefix"))      # the same plan


@pytest.mark.parametrize("dtype", [bool, np.uint8, np.int64, np.float32, np.float64])
def test_voxel_maps_cover_exactly_their_occupied_voxels(tmp_path, dtype):
    rng = np.random.default_rng(5)
    occupied = rng.random((9, 7, 5)) < 0.3
    occupied[2:7, 1:5, 1:4] = True                  # a block merged along x, y and z
    occupied[0, 0, 0] = False                       # the start's voxel
    np.save(tmp_path / "v.npy", occupied.astype(dtype))
    origin, res = (-1.0, 0.5, 2.0), 0.2
    (tmp_path / "v.yaml").write_text(f"voxels: v.npy\nresolution: {res}\norigin: {list(origin)}\n")
    (tmp_path / "s.yaml").write_text(json.dumps(dict(dimension=3, map="v.yaml", robot=dict(radius=0.0),
                                                     start=[origin[0] + 0.01, origin[1] + 0.01, origin[2] + 0.01],
                                                     task="F o")))
    spec = mvltl.load_spec(tmp_path / "s.yaml")
    np.testing.assert_allclose(spec.bounds, [[o, o + n * res] for o, n in zip(origin, occupied.shape)])
    i, j, k = np.mgrid[0:9, 0:7, 0:5]
    centres = np.stack([origin[0] + (i.ravel() + 0.5) * res, origin[1] + (j.ravel() + 0.5) * res,
                        origin[2] + (k.ravel() + 0.5) * res], axis=1)
    assert np.array_equal(covered(spec, centres), occupied.ravel())
    assert len(json.loads(spec.to_json())["obstacles"]) < occupied.sum()


@pytest.mark.parametrize("array, message", [
    (np.zeros((4, 4), bool), "expected a 3D array"),
    (np.asfortranarray(np.zeros((3, 4, 5), bool)), "Fortran order"),
    (np.zeros((3, 3, 3), np.complex64), "dtype"),
])
def test_bad_voxel_arrays_name_the_file(tmp_path, array, message):
    np.save(tmp_path / "v.npy", array)
    (tmp_path / "v.yaml").write_text("voxels: v.npy\nresolution: 0.1\norigin: [0, 0, 0]\n")
    (tmp_path / "s.yaml").write_text(json.dumps(dict(dimension=3, map="v.yaml", start=[0.01, 0.01, 0.01],
                                                     task="F o")))
    with pytest.raises(mvltl.SpecError, match=rf"v\.npy: not a readable \.npy voxel array: {message}"):
        mvltl.load_spec(tmp_path / "s.yaml")
