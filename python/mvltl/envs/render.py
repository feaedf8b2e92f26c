"""RGB rendering (PyBullet's TinyRenderer, works in DIRECT mode) and rollout writers.

* 2D worlds: top view, a near-orthographic camera (far away, narrow field of view) over the bounds.
* 3D worlds: a perspective view from a corner above the workspace, looking at its centre.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np
import pybullet as p


def render_world(world, x=None, size=(320, 320)) -> np.ndarray:
    """An ``(H, W, 3)`` uint8 image of ``world`` (the robot body included)."""
    w, h = int(size[0]), int(size[1])
    b = world.bounds
    c = world.client
    cx, cy = b[0].mean(), b[1].mean()
    ext = max(b[0, 1] - b[0, 0], b[1, 1] - b[1, 0])
    if world.dim == 2:
        dist = 50.0
        fov = math.degrees(2 * math.atan(0.55 * ext / (dist - 1.0)))
        view = p.computeViewMatrix([cx, cy, dist], [cx, cy, 0.0], [0, 1, 0], physicsClientId=c)
        proj = p.computeProjectionMatrixFOV(fov, w / h, dist - 2.0, dist + 1.0, physicsClientId=c)
    else:
        cz = b[2].mean()
        target = [cx, cy, cz * 0.6]
        view = p.computeViewMatrixFromYawPitchRoll(target, 1.25 * ext, yaw=-35.0, pitch=-40.0, roll=0.0,
                                                   upAxisIndex=2, physicsClientId=c)
        proj = p.computeProjectionMatrixFOV(55.0, w / h, 0.1, 5 * ext, physicsClientId=c)
    img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, flags=p.ER_NO_SEGMENTATION_MASK,
                           physicsClientId=c)
    rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))
    return np.ascontiguousarray(rgba[:, :, :3])


def save_rollout(frames: Sequence[np.ndarray], path, fps: int = 10, max_tiles: int = 8) -> Path:
    """Write frames to ``path``: ``.gif`` -> an animation (PIL); ``.png`` -> up to ``max_tiles`` frames,
    evenly spaced, side by side (a contact sheet; one frame gives that frame)."""
    from PIL import Image

    path = Path(path)
    frames = [np.asarray(f, dtype=np.uint8) for f in frames]
    if not frames:
        raise ValueError("save_rollout: no frames")
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".gif":
        ims = [Image.fromarray(f) for f in frames]
        ims[0].save(path, save_all=True, append_images=ims[1:], duration=max(1, int(1000 / fps)), loop=0)
    elif path.suffix.lower() == ".png":
        idx = np.unique(np.linspace(0, len(frames) - 1, min(max_tiles, len(frames))).astype(int))
        Image.fromarray(np.concatenate([frames[i] for i in idx], axis=1)).save(path)
    else:
        raise ValueError(f"save_rollout: unknown extension {path.suffix!r} (use .png or .gif)")
    return path
