"""Slow, obviously-correct numpy versions of the kernels, used only by the tests."""

from __future__ import annotations

import math

import numpy as np

from habc_gym.geometry import kernels
from habc_gym.problem import SAMPLE_STEP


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


def widen_band(problem, pts: np.ndarray, target: float, sweeps: int) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
    """The widening push in plain Python, every segment's clearance measured again after each move
    (no cached clearances); the push direction comes from the same nearest-feature kernel. Returns
    a pushed copy and its segment clearances."""
    f = problem.field
    pts = np.array(pts, dtype=np.float64)
    for _ in range(sweeps):
        clear = problem.path_clearances(pts)
        if (clear >= target).all():
            break
        moved = 0
        for i in range(1, len(pts) - 1):
            before = problem.segment_check(pts[i - 1], pts[i]), problem.segment_check(pts[i], pts[i + 1])
            if min(before) >= target:
                continue
            j = i - 1 if before[0] <= before[1] else i
            q = np.array(kernels.nearest_feature(f.dist, f.near_y, f.near_x, *pts[j], *pts[j + 1], SAMPLE_STEP)[2:])
            away = pts[i] - q
            norm = math.sqrt(away[0] * away[0] + away[1] * away[1])
            if norm == 0.0:
                continue
            here = problem.clearance_exact(pts[i])
            step = (target - min(before)) / norm
            for _try in range(3):
                cand = pts[i] + step * away
                step *= 0.5
                c = problem.segment_check(pts[i - 1], cand), problem.segment_check(cand, pts[i + 1])
                if all(ci >= 0.0 and ci >= min(target, bi) for ci, bi in zip(c, before, strict=True)) \
                        and problem.clearance_exact(cand) > here:
                    pts[i] = cand
                    moved += 1
                    break
        if moved == 0:
            break
    return pts, problem.path_clearances(pts)
