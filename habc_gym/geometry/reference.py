"""Slow, obviously-correct numpy versions of the geometry kernels, used only by the tests.

The operators' own moves have their plain-Python references beside them, in the operators'
kernel modules (e.g. :mod:`habc_gym.operators._polish_kernels`)."""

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


def length_and_smoothness(path: np.ndarray) -> tuple[float, float]:
    """``(Length, Smoothness)`` in plain numpy: the sum of segment lengths and the largest turning angle
    (Eq. 8 read with arccos; consecutive duplicate points dropped)."""
    seg = np.diff(np.asarray(path, dtype=np.float64), axis=0)
    norms = np.linalg.norm(seg, axis=1)
    seg, norms = seg[norms > 0], norms[norms > 0]
    if len(seg) < 2:
        return float(norms.sum()), 0.0
    cos = np.einsum("ij,ij->i", seg[:-1], seg[1:]) / (norms[:-1] * norms[1:])
    return float(norms.sum()), float(np.arccos(np.clip(cos, -1.0, 1.0)).max())
