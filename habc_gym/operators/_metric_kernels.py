"""The numba moves of the metric operators (:mod:`habc_gym.operators.metric`): the length
operator's shortcut and the smoothness operator's corner cut. They take the problem's geometry
argument ``geo`` (:attr:`habc_gym.geometry.model.Geometry.args`) and check segments through
:func:`habc_gym.geometry.kernels.segment_check`."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from habc_gym.geometry.kernels import segment_check, turn_angles


@njit(cache=True)
def shortcut(geo, path, clear, keep):
    """Greedy line-of-sight shortcut (the length operator): from each anchor jump to the farthest
    later node whose direct segment is feasible and clears at least ``keep``.

    Returns the kept node indices and their segment clearances.
    """
    n = path.shape[0]
    idx = np.empty(n, dtype=np.int64)
    out = np.empty(n - 1)
    m = 0
    idx[0] = 0
    i = 0
    while i < n - 1:
        nxt = i + 1
        c_best = clear[i]
        for j in range(n - 1, i + 1, -1):
            c = segment_check(geo, path[i, 0], path[i, 1], path[j, 0], path[j, 1], keep)
            if c >= 0.0:
                nxt = j
                c_best = c
                break
        out[m] = c_best
        m += 1
        idx[m] = nxt
        i = nxt
    return idx[: m + 1].copy(), out[:m].copy()


@njit(cache=True)
def cut_corner(geo, pts, lam):
    """The smoothness operator's move: at the sharpest vertex ``k`` put two points at
    ``lam * min(adjacent segment lengths)`` along its two segments.

    Returns ``(k, q1x, q1y, q2x, q2y, c0, c1, c2)`` with the clearances of the three new segments;
    ``k = -1`` when there is no corner to cut (straight path or exact U-turn), ``c0 = -1`` when
    the cut is infeasible."""
    angles = turn_angles(pts)
    k = int(np.argmax(angles)) + 1
    if angles[k - 1] == 0.0:
        return -1, 0.0, 0.0, 0.0, 0.0, -1.0, -1.0, -1.0
    ux = pts[k - 1, 0] - pts[k, 0]
    uy = pts[k - 1, 1] - pts[k, 1]
    vx = pts[k + 1, 0] - pts[k, 0]
    vy = pts[k + 1, 1] - pts[k, 1]
    lu = math.sqrt(ux * ux + uy * uy)
    lv = math.sqrt(vx * vx + vy * vy)
    d = min(lu, lv)
    q1x = pts[k, 0] + (lam * d / lu) * ux
    q1y = pts[k, 1] + (lam * d / lu) * uy
    q2x = pts[k, 0] + (lam * d / lv) * vx
    q2y = pts[k, 1] + (lam * d / lv) * vy
    if q1x == q2x and q1y == q2y:
        return -1, 0.0, 0.0, 0.0, 0.0, -1.0, -1.0, -1.0
    c0 = segment_check(geo, pts[k - 1, 0], pts[k - 1, 1], q1x, q1y)
    if c0 < 0.0:
        return k, q1x, q1y, q2x, q2y, -1.0, -1.0, -1.0
    c1 = segment_check(geo, q1x, q1y, q2x, q2y)
    if c1 < 0.0:
        return k, q1x, q1y, q2x, q2y, -1.0, -1.0, -1.0
    c2 = segment_check(geo, q2x, q2y, pts[k + 1, 0], pts[k + 1, 1])
    if c2 < 0.0:
        return k, q1x, q1y, q2x, q2y, -1.0, -1.0, -1.0
    return k, q1x, q1y, q2x, q2y, c0, c1, c2
