"""Shortest and widest paths over grid cells, for the lower bound of :mod:`habc_gym.bound`.

Both work on a mask of cells (``True`` = may be crossed) and on cell centres, so they are bounds
and estimates of the continuous quantities, never paths the planner returns.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from numba import njit
from scipy import ndimage

#: Moves of the 16-neighbourhood: the 8 king moves and the 8 knight moves, ``(drow, dcol)``.
MOVES16 = np.array([(dr, dc) for dr in range(-2, 3) for dc in range(-2, 3)
                    if (dr, dc) != (0, 0) and math.gcd(abs(dr), abs(dc)) == 1],
                   dtype=np.int64)

#: Largest ratio of a 16-neighbourhood grid path to the straight line it stands for: between two
#: neighbouring move directions ``theta`` apart the worst target lies on the bisector, at
#: ``1 / cos(theta / 2)``; the widest gap is the 26.57 degrees between a rook and a knight move.
STRETCH16 = 1.0 / math.cos(0.5 * math.atan2(1.0, 2.0))


@njit(cache=True)
def _geodesic16(free, moves, sr, sc, gr, gc):
    """Dijkstra over cell centres with the moves of :data:`MOVES16`, each as long as its straight
    line. A move is allowed when its two cells are free and, for a knight move, so are the two
    cells its segment crosses between them. Returns ``inf`` when the goal cell is not reached."""
    h, w = free.shape
    best = np.full((h, w), np.inf)
    best[sr, sc] = 0.0
    lengths = np.sqrt((moves[:, 0] ** 2 + moves[:, 1] ** 2).astype(np.float64))
    heap = [(0.0, sr * w + sc)]
    while heap:
        d, v = heapq.heappop(heap)
        r = v // w
        c = v - r * w
        if d > best[r, c]:
            continue
        if r == gr and c == gc:
            return d
        for k in range(moves.shape[0]):
            dr = moves[k, 0]
            dc = moves[k, 1]
            nr = r + dr
            nc = c + dc
            if nr < 0 or nr >= h or nc < 0 or nc >= w or not free[nr, nc]:
                continue
            if abs(dr) == 2 and not (free[r + dr // 2, c] and free[r + dr // 2, nc]):
                continue
            if abs(dc) == 2 and not (free[r, c + dc // 2] and free[nr, c + dc // 2]):
                continue
            nd = d + lengths[k]
            if nd < best[nr, nc]:
                best[nr, nc] = nd
                heapq.heappush(heap, (nd, nr * w + nc))
    return np.inf


def geodesic16(free: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> float:
    """Length of the shortest 16-neighbourhood path between two cells ``(row, col)`` over ``free``
    (``inf`` when there is none); a continuous path the mask contains is at least this long
    divided by :data:`STRETCH16`, up to a fraction of a pixel per corner."""
    free = np.ascontiguousarray(free, dtype=np.bool_)
    if not (free[start] and free[goal]):
        return math.inf
    return float(_geodesic16(free, MOVES16, start[0], start[1], goal[0], goal[1]))


def widest_level(values: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> float:
    """The largest ``v`` for which the cells with ``values >= v`` join ``start`` to ``goal``
    8-connectedly (the bottleneck of the widest path), ``-inf`` when no level does."""
    levels = np.unique(values[np.isfinite(values)])
    top = min(values[start], values[goal])
    levels = levels[levels <= top]

    def joined(v: float) -> bool:
        labels, _ = ndimage.label(values >= v, structure=np.ones((3, 3), dtype=int))
        return labels[start] != 0 and labels[start] == labels[goal]

    if len(levels) == 0 or not joined(levels[0]):
        return -math.inf
    lo, hi = 0, len(levels) - 1  # joined(levels[lo]) holds; find the last level that does
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if joined(levels[mid]):
            lo = mid
        else:
            hi = mid - 1
    return float(levels[lo])
