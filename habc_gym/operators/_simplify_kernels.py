"""The numba pass of the vertex reduction (:mod:`habc_gym.operators.simplify`): drop the vertices
whose removal keeps ``f`` under a cap, one forward sweep, with a plain-Python reference that the
tests compare with it. ``geo`` is the problem's geometry argument
(:attr:`habc_gym.geometry.model.Geometry.args`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from habc_gym.geometry.kernels import segment_check_capped


@njit(cache=True, inline="always")
def _turn(ax, ay, bx, by, cx, cy):
    """Turning angle at ``b`` (0 where a segment has length 0), as Eq. 8 and the kernels compute it."""
    ux = bx - ax
    uy = by - ay
    vx = cx - bx
    vy = cy - by
    nu = math.hypot(ux, uy)
    nv = math.hypot(vx, vy)
    if nu == 0.0 or nv == 0.0:
        return 0.0
    return math.acos(min(1.0, max(-1.0, (ux * vx + uy * vy) / (nu * nv))))


@njit(cache=True)
def drop_pass(geo, pts, clear, f_cap, need, cap, target, w_length, w_safety, w_smooth):
    """One forward pass: the indices of the vertices kept when every vertex whose removal keeps the
    path's ``f`` (length, the smallest segment clearance as ``mindis``, the largest turn) at most
    ``f_cap`` and whose shortcut clears at least ``need`` is dropped, while more than ``target``
    vertices remain. ``clear`` holds the segments' clearances capped at ``cap`` (the shortcuts are
    measured as far: :func:`segment_check_capped`). The length, the smallest clearance and the
    largest turn of the path with a vertex dropped come from prefix and suffix minima and maxima,
    so the pass makes one exact segment check per candidate vertex."""
    n = pts.shape[0]
    keep = np.empty(n, dtype=np.int64)
    if n <= 2:
        for i in range(n):
            keep[i] = i
        return keep[:n]
    seg = np.empty(n - 1)
    for i in range(n - 1):
        seg[i] = math.hypot(pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1])
    turn = np.zeros(n)
    for i in range(1, n - 1):
        turn[i] = _turn(pts[i - 1, 0], pts[i - 1, 1], pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1])
    suf_len = np.zeros(n)  # length from vertex i to the goal
    suf_clear = np.full(n, np.inf)  # least clearance of segments i, i+1, ...
    for i in range(n - 2, -1, -1):
        suf_len[i] = suf_len[i + 1] + seg[i]
        suf_clear[i] = min(suf_clear[i + 1], clear[i])
    suf_turn = np.zeros(n + 1)  # largest turn at vertices i, i+1, ... (original neighbours)
    for i in range(n - 1, -1, -1):
        suf_turn[i] = max(suf_turn[i + 1], turn[i])
    keep[0] = 0
    m = 1
    count = n
    pre_len = 0.0
    pre_clear = np.inf
    pre_turn = 0.0
    c_in = clear[0]
    l_in = seg[0]
    for i in range(1, n - 1):
        a = keep[m - 1]
        if count > target:
            ax = pts[a, 0]
            ay = pts[a, 1]
            cx = pts[i + 1, 0]
            cy = pts[i + 1, 1]
            l_new = math.hypot(cx - ax, cy - ay)
            c_new = segment_check_capped(geo, ax, ay, cx, cy, need, cap) if l_new > 0.0 else -1.0
            if c_new >= need:
                t_new = suf_turn[i + 2] if i + 2 <= n - 1 else 0.0
                if m >= 2:
                    p = keep[m - 2]
                    t_new = max(t_new, _turn(pts[p, 0], pts[p, 1], ax, ay, cx, cy))
                if i + 2 <= n - 1:
                    t_new = max(t_new, _turn(ax, ay, cx, cy, pts[i + 2, 0], pts[i + 2, 1]))
                low = min(pre_clear, c_new, suf_clear[i + 1])
                f_new = w_length * (pre_len + l_new + suf_len[i + 1]) + w_safety / low + w_smooth * max(pre_turn, t_new)
                if f_new <= f_cap:
                    c_in = c_new
                    l_in = l_new
                    count -= 1
                    continue
        if m >= 2:
            p = keep[m - 2]
            pre_turn = max(pre_turn, _turn(pts[p, 0], pts[p, 1], pts[a, 0], pts[a, 1], pts[i, 0], pts[i, 1]))
        pre_clear = min(pre_clear, c_in)
        pre_len += l_in
        keep[m] = i
        m += 1
        c_in = clear[i]
        l_in = seg[i]
    keep[m] = n - 1
    return keep[:m + 1]
