"""Slow, obviously-correct numpy versions of the kernels, used only by the tests."""

from __future__ import annotations

import numpy as np


def obstacle_points(occupied: np.ndarray) -> np.ndarray:
    """``(m, 2)`` centres ``(x, y)`` of occupied pixels plus the virtual ring outside the image."""
    h, w = occupied.shape
    padded = np.ones((h + 2, w + 2), dtype=bool)
    padded[1:-1, 1:-1] = occupied
    ys, xs = np.nonzero(padded)
    return np.column_stack([xs - 1.0, ys - 1.0])


def segment_distance(a: np.ndarray, b: np.ndarray, points: np.ndarray) -> float:
    """Exact minimum distance from segment a-b to a set of points (brute force)."""
    a = np.asarray(a, dtype=np.float64)
    ab = np.asarray(b, dtype=np.float64) - a
    denom = float(ab @ ab)
    t = np.zeros(len(points)) if denom == 0.0 else np.clip((points - a) @ ab / denom, 0.0, 1.0)
    closest = a + t[:, None] * ab
    return float(np.sqrt(((points - closest) ** 2).sum(axis=1)).min())


def path_mindis(path: np.ndarray, occupied: np.ndarray) -> float:
    """Exact ``mindis`` of a polyline (brute force over every obstacle centre)."""
    pts = obstacle_points(occupied)
    path = np.asarray(path, dtype=np.float64)
    if len(path) == 1:
        return segment_distance(path[0], path[0], pts)
    return min(segment_distance(a, b, pts) for a, b in zip(path[:-1], path[1:], strict=True))


def length_and_turn(path: np.ndarray) -> tuple[float, float]:
    """``(Length, Smoothness)`` by the SPEC's definitions, in plain numpy."""
    seg = np.diff(np.asarray(path, dtype=np.float64), axis=0)
    norms = np.linalg.norm(seg, axis=1)
    seg, norms = seg[norms > 0], norms[norms > 0]
    if len(seg) < 2:
        return float(norms.sum()), 0.0
    cos = np.einsum("ij,ij->i", seg[:-1], seg[1:]) / (norms[:-1] * norms[1:])
    return float(norms.sum()), float(np.arccos(np.clip(cos, -1.0, 1.0)).max())


def relax_band(problem, pts: np.ndarray, need: float, sweeps: int, alpha: float) -> np.ndarray:  # noqa: ANN001
    """The elastic-band relaxation in plain Python: every interior vertex is tried in every sweep
    (no bookkeeping of which vertices may still move) until a sweep moves none. The feasibility
    test is the problem's own exact segment check. Returns a relaxed copy."""
    pts = np.array(pts, dtype=np.float64)
    for _ in range(sweeps):
        count = 0
        for i in range(1, len(pts) - 1):
            mid = 0.5 * (pts[i - 1] + pts[i + 1])
            for a in (alpha, alpha / 4):
                q = pts[i] + a * (mid - pts[i])
                if (problem.segment_check(pts[i - 1], q, need) >= need
                        and problem.segment_check(q, pts[i + 1], need) >= need):
                    pts[i] = q
                    count += 1
                    break
        if count == 0:
            break
    return pts
