"""The numba moves of the band polish (:mod:`habc_gym.operators.polish`): the elastic-band
relaxation and the widening push, each with a slow plain-Python reference that the tests compare
with it bit for bit. ``geo`` is the problem's geometry argument
(:attr:`habc_gym.geometry.model.Geometry.args`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from habc_gym.geometry.kernels import nearest_feature, segment_check_capped, segment_clears, segment_mindis_exact
from habc_gym.geometry.model import Geometry


@njit(cache=True)
def relax_band(geo, pts, need, sweeps, alpha):
    """Tighten a polyline in place like an elastic band that keeps ``need`` px of clearance.

    Gauss-Seidel sweeps over the interior vertices: vertex ``i`` moves the fraction ``alpha`` of
    the way to the midpoint of its neighbours (then ``alpha / 4``) when both of its new segments
    clear at least ``need`` (exact, :func:`segment_clears`: the verdict of ``segment_check``,
    measured no further than ``need``); the endpoints never move. Each move
    shortens the path and spreads its turning over the neighbours. A vertex whose neighbours have
    not moved since its last failed try is skipped (the try would fail again), so the result is
    that of trying every vertex in every sweep, stopping after a sweep that moves none. Returns
    the number of moves made."""
    n = pts.shape[0]
    now = np.ones(n, dtype=np.bool_)
    nxt = np.zeros(n, dtype=np.bool_)
    total = 0
    for _ in range(sweeps):
        count = 0
        for i in range(1, n - 1):
            if not now[i]:
                continue
            mx = 0.5 * (pts[i - 1, 0] + pts[i + 1, 0])
            my = 0.5 * (pts[i - 1, 1] + pts[i + 1, 1])
            a = alpha
            for _try in range(2):
                qx = pts[i, 0] + a * (mx - pts[i, 0])
                qy = pts[i, 1] + a * (my - pts[i, 1])
                if (segment_clears(geo, pts[i - 1, 0], pts[i - 1, 1], qx, qy, need)
                        and segment_clears(geo, qx, qy, pts[i + 1, 0], pts[i + 1, 1], need)):
                    pts[i, 0] = qx
                    pts[i, 1] = qy
                    count += 1
                    now[i + 1] = True  # its left neighbour changed: try it in this sweep too
                    nxt[i - 1] = True
                    nxt[i] = True
                    nxt[i + 1] = True
                    break
                a *= 0.25
        total += count
        if count == 0:
            break
        now[:] = nxt
        nxt[:] = False
    return total


@njit(cache=True)
def widen_band(geo, pts, clear, target, sweeps, cap, patience=0, idle=0):
    """Push a polyline away from the obstacles, in place, towards ``target`` px of clearance.

    ``clear`` holds the exact clearance of every segment capped at ``cap`` (at least ``target``:
    the capped values then order and compare as the exact ones do wherever a decision depends on
    them) and is kept up to date. Gauss-Seidel
    sweeps over the interior vertices with a segment below ``target``: the vertex steps away from
    the nearest obstacle feature of its lower segment (:func:`nearest_feature`) by the clearance
    that segment misses, else by half or a quarter of it. A step is kept when the vertex itself
    clears more than before and each of its two segments clears at least the lesser of ``target``
    and its clearance before (exact, :func:`segment_check`), so the smallest clearance never falls
    and no segment drops below ``target``; the endpoints never move. Stops after ``sweeps`` sweeps,
    after one that moves nothing, once no segment is below ``target``, or (``patience`` above 0)
    after ``patience`` sweeps in a row that did not raise the smallest clearance (on a path pinned
    in a corridor every vertex keeps moving without the bottleneck gaining; ``idle`` such sweeps
    of an earlier call on the same push count too, so that a push split into calls stops where a
    whole one would). Returns the smallest segment clearance and the sweeps in a row, at the end,
    that did not raise it."""
    n = pts.shape[0]
    low_best = clear.min() if n > 1 else 0.0
    if patience > 0 and idle >= patience:
        return low_best, idle
    for _ in range(sweeps):
        moved = 0
        low = 0
        for i in range(1, n - 1):
            lo = min(clear[i - 1], clear[i])
            if lo >= target:
                continue
            low += 1
            j = i - 1 if clear[i - 1] <= clear[i] else i
            _, _, qx, qy = nearest_feature(geo, pts[j, 0], pts[j, 1], pts[j + 1, 0], pts[j + 1, 1])
            ux = pts[i, 0] - qx
            uy = pts[i, 1] - qy
            norm = math.sqrt(ux * ux + uy * uy)
            if norm == 0.0:
                continue
            here = segment_mindis_exact(geo, pts[i, 0], pts[i, 1], pts[i, 0], pts[i, 1])
            need1 = min(target, clear[i - 1])
            need2 = min(target, clear[i])
            step = (target - lo) / norm
            for _try in range(3):
                px = pts[i, 0] + step * ux
                py = pts[i, 1] + step * uy
                step *= 0.5
                c1 = segment_check_capped(geo, pts[i - 1, 0], pts[i - 1, 1], px, py, need1, cap)
                if c1 < need1 or c1 < 0.0:
                    continue
                c2 = segment_check_capped(geo, px, py, pts[i + 1, 0], pts[i + 1, 1], need2, cap)
                if c2 < need2 or c2 < 0.0:
                    continue
                if segment_mindis_exact(geo, px, py, px, py) <= here:
                    continue
                pts[i, 0] = px
                pts[i, 1] = py
                clear[i - 1] = c1
                clear[i] = c2
                moved += 1
                break
        if moved == 0 or low == 0:
            break
        if patience > 0:
            now = clear.min()
            if now > low_best:
                low_best = now
                idle = 0
            else:
                idle += 1
                if idle >= patience:
                    break
    return clear.min(), idle


def relax_band_reference(geometry: Geometry, pts: np.ndarray, need: float, sweeps: int, alpha: float) -> np.ndarray:
    """:func:`relax_band` in plain Python: every interior vertex is tried in every sweep (no
    bookkeeping of which vertices may still move) until a sweep moves none. The feasibility test
    is the geometry's own exact segment check. Returns a relaxed copy."""
    pts = np.array(pts, dtype=np.float64)
    for _ in range(sweeps):
        count = 0
        for i in range(1, len(pts) - 1):
            mid = 0.5 * (pts[i - 1] + pts[i + 1])
            for a in (alpha, alpha / 4):
                q = pts[i] + a * (mid - pts[i])
                if (geometry.segment_check(pts[i - 1], q, need) >= need
                        and geometry.segment_check(q, pts[i + 1], need) >= need):
                    pts[i] = q
                    count += 1
                    break
        if count == 0:
            break
    return pts


def widen_band_reference(geometry: Geometry, pts: np.ndarray, target: float,
                         sweeps: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`widen_band` in plain Python, every segment's clearance measured again after each move
    (no cached clearances); the push direction comes from the same nearest-feature kernel. Returns
    a pushed copy and its segment clearances."""
    pts = np.array(pts, dtype=np.float64)
    for _ in range(sweeps):
        clear = geometry.path_clearances(pts)
        if (clear >= target).all():
            break
        moved = 0
        for i in range(1, len(pts) - 1):
            before = geometry.segment_check(pts[i - 1], pts[i]), geometry.segment_check(pts[i], pts[i + 1])
            if min(before) >= target:
                continue
            j = i - 1 if before[0] <= before[1] else i
            q = np.array(geometry.nearest_feature(pts[j], pts[j + 1])[2:])
            away = pts[i] - q
            norm = math.sqrt(away[0] * away[0] + away[1] * away[1])
            if norm == 0.0:
                continue
            here = geometry.clearance(pts[i])
            step = (target - min(before)) / norm
            for _try in range(3):
                cand = pts[i] + step * away
                step *= 0.5
                c = geometry.segment_check(pts[i - 1], cand), geometry.segment_check(cand, pts[i + 1])
                if all(ci >= 0.0 and ci >= min(target, bi) for ci, bi in zip(c, before, strict=True)) \
                        and geometry.clearance(cand) > here:
                    pts[i] = cand
                    moved += 1
                    break
        if moved == 0:
            break
    return pts, geometry.path_clearances(pts)
