"""The numba moves of the path crossover (:mod:`habc_gym.operators.crossover`, Algorithm 3): the
shortest free link between two paths and the join along it. ``geo`` is the problem's geometry
argument (:attr:`habc_gym.geometry.model.Geometry.args`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from habc_gym.geometry.kernels import length_and_smoothness, segment_check


@njit(cache=True)
def best_link(geo, a, b, k, l):
    """Algorithm 3's links ``(k-1, l-1), (k-1, l+2), (k+2, l-1), (k+2, l+2)`` from path ``a`` to path
    ``b``: ``(i, j, clearance)`` of the shortest collision-free one, or ``(-1, -1, -1.0)``."""
    best_i = -1
    best_j = -1
    best_c = -1.0
    best_d = np.inf
    for i in (k - 1, k + 2):
        for j in (l - 1, l + 2):
            c = segment_check(geo, a[i, 0], a[i, 1], b[j, 0], b[j, 1])
            if c < 0.0:
                continue
            ex = a[i, 0] - b[j, 0]
            ey = a[i, 1] - b[j, 1]
            d = math.sqrt(ex * ex + ey * ey)
            if d < best_d:
                best_d = d
                best_i = i
                best_j = j
                best_c = c
    return best_i, best_j, best_c


@njit(cache=True)
def join_paths(a, a_clear, i, b, b_clear, j, link_clear):
    """``a[:i+1] + b[j:]`` with its segment clearances (the link a[i]-b[j] has ``link_clear``; a
    zero-length link is dropped) and ``(length, smoothness, mindis)``."""
    same = a[i, 0] == b[j, 0] and a[i, 1] == b[j, 1]
    head = i if same else i + 1
    n = head + b.shape[0] - j
    pts = np.empty((n, 2))
    pts[:head] = a[:head]
    pts[head:] = b[j:]
    clear = np.empty(n - 1)
    clear[:i] = a_clear[:i]
    if same:
        clear[i:] = b_clear[j:]
    else:
        clear[i] = link_clear
        clear[i + 1:] = b_clear[j:]
    length, smoothness = length_and_smoothness(pts)
    mindis = np.inf
    for t in range(n - 1):
        if clear[t] < mindis:
            mindis = clear[t]
    return pts, clear, length, smoothness, mindis
