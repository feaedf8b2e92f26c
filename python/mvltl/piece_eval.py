"""Each policy of a trained folder on its own piece: how far along its path it gets.

A chained policy fails when any one of its policies does, and its episode says only where the
chain stopped. ``evaluate_pieces`` runs every policy alone from its own training starts (the
piece's evaluation env, deterministic actions) and measures, per policy, the outcomes (reached,
collision, timeout), the distance driven and the progress along its path (``path_progress``):
enough to tell a policy that stands still from one that drives and crashes, or one that drives
in circles. ``mvltl eval TRAIN_DIR --pieces`` prints it as a table.
"""
from __future__ import annotations

import time

import numpy as np

from .chain import ChainedPolicy, drive
from .training.tasks import make_eval_env

__all__ = ["evaluate_pieces", "path_progress", "pieces_table", "REACH", "AHEAD"]


#: The robot follows the path where it is within REACH m of it; progress looks at most AHEAD m of
#: path past the progress so far (so a path that comes back near its start, like a lasso that
#: returns to it, does not count as done at step 0).
REACH = 0.5
AHEAD = 1.0


def path_progress(waypoints: np.ndarray, positions: np.ndarray, reach: float = REACH, ahead: float = AHEAD) -> float:
    """Metres of the path covered by ``positions`` in order: the progress ``s`` (arc length from
    the first waypoint) grows to the farthest point of the path within ``reach`` of a position
    and at most ``ahead`` past ``s``; it never decreases."""
    a, b = waypoints[:-1], waypoints[1:]
    ab = b - a
    seg = np.linalg.norm(ab, axis=1)
    start = np.concatenate([[0.0], np.cumsum(seg)])[:-1]
    denom = np.where(seg > 0, seg ** 2, 1.0)
    s = 0.0
    for x in positions:
        t = np.clip(np.einsum("ij,ij->i", x - a, ab) / denom, 0.0, 1.0)
        arc = start + t * seg
        near = (np.linalg.norm(a + t[:, None] * ab - x, axis=1) <= reach) & (arc <= s + ahead)
        if near.any():
            s = max(s, float(arc[near].max()))
    return s


def _episode(env, actor, waypoints: np.ndarray, seed: int) -> dict:
    obs, info = env.reset(seed=seed)
    dim = waypoints.shape[1]
    positions = [np.asarray(info["x"], float)[:dim]]
    outcome, _ = drive(env, actor, obs, lambda info: positions.append(np.asarray(info["x"], float)[:dim]))
    xs = np.asarray(positions)
    return dict(outcome=outcome, steps=len(xs) - 1, driven=float(np.linalg.norm(np.diff(xs, axis=0), axis=1).sum()),
                progress=path_progress(waypoints, xs))


def evaluate_pieces(policy: ChainedPolicy, episodes: int = 5, seed: int = 0) -> list[dict]:
    """One record per policy (chain order): ``segment``, ``piece``, ``name``, ``path_length``
    (m), the outcome counts over ``episodes`` episodes (seeds ``seed ..``), and the medians of
    the steps, the distance ``driven`` and the ``progress`` along the path (m, ``path_progress``)."""
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    out = []
    for key in sorted(policy.by_key):       # chain order, each policy once
        job, actor = policy.by_key[key]
        waypoints = np.asarray(job.segment.waypoints, float)
        env = make_eval_env(job, prior=policy.prior)
        t0 = time.monotonic()
        try:
            eps = [_episode(env, actor, waypoints, seed + k) for k in range(episodes)]
        finally:
            env.close()
        out.append(dict(
            segment=int(job.index), piece=int(job.piece), name=job.name,
            path_length=float(job.segment.length),
            episodes=episodes,
            reached=sum(e["outcome"] == "reached" for e in eps),
            collisions=sum(e["outcome"] == "collision" for e in eps),
            timeouts=sum(e["outcome"] == "timeout" for e in eps),
            median_steps=float(np.median([e["steps"] for e in eps])),
            median_driven=float(np.median([e["driven"] for e in eps])),
            median_progress=float(np.median([e["progress"] for e in eps])),
            wall_s=round(time.monotonic() - t0, 3)))
    return out


def pieces_table(rows: list[dict]) -> str:
    """The records of ``evaluate_pieces`` as a plain-text table."""
    lines = [f"{'policy':<16} {'path m':>7} {'reached':>8} {'collided':>9} {'timeout':>8} {'driven m':>9} "
             f"{'along the path m':>17}"]
    for r in rows:
        n = r["episodes"]
        lines.append(f"{r['name']:<16} {r['path_length']:>7.1f} {r['reached']:>4}/{n:<3} {r['collisions']:>5}/{n:<3} "
                     f"{r['timeouts']:>4}/{n:<3} {r['median_driven']:>9.1f} {r['median_progress']:>17.1f}")
    return "\n".join(lines)
