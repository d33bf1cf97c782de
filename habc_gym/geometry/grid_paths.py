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
def _allowed(values, level, r, c, dr, dc, h, w):
    """True when the move ``(dr, dc)`` from cell ``(r, c)`` stays over cells with ``values >= level``:
    its two cells and, for a knight move, the two cells its segment crosses between them (the
    same cells both ways, so the moves are symmetric)."""
    nr = r + dr
    nc = c + dc
    if nr < 0 or nr >= h or nc < 0 or nc >= w or not values[nr, nc] >= level:
        return False
    if abs(dr) == 2 and not (values[r + dr // 2, c] >= level and values[r + dr // 2, nc] >= level):
        return False
    if abs(dc) == 2 and not (values[r, c + dc // 2] >= level and values[nr, c + dc // 2] >= level):
        return False
    return True


@njit(cache=True)
def _geodesic16(values, level, moves, sr, sc, gr, gc, heur, best, parent, limit):
    """A* over cell centres with the moves of :data:`MOVES16`, each as long as its straight line,
    over the cells whose ``values >= level`` (see :func:`_allowed`). The heuristic is ``heur`` (a
    consistent one: distances to the goal over a mask that contains this one) or, when ``heur`` is
    empty, the straight line to the goal (consistent, since no move is shorter than its straight
    line); so the keys taken from the heap never decrease, and the goal's is its distance.

    Returns ``(length, neck, expanded, complete)``: the shortest length and the smallest value over
    the cells the path found uses (its cells and the cells its knight moves cross), ``(inf,
    -inf)`` without a path; how many cells the search expanded; and True. After ``limit``
    expansions the search stops: ``length`` is then the key it had reached, a lower bound of the
    shortest length (every path to the goal crosses the search's frontier, and a consistent
    heuristic never overestimates), ``neck`` is ``-inf`` and ``complete`` False.

    ``best`` and ``parent`` are work arrays of ``values``' shape, all ``inf`` and ``-1``; they are
    left so (only the cells touched are reset, so a search that stays near its path is cheap)."""
    w = values.shape[1]
    touched = [sr * w + sc]
    result = _search16(values, level, moves, sr, sc, gr, gc, heur, best, parent, touched, limit)
    bf = best.ravel()
    pf = parent.ravel()
    for v in touched:
        bf[v] = np.inf
        pf[v] = -1
    return result


@njit(cache=True)
def _search16(values, level, moves, sr, sc, gr, gc, heur, best, parent, touched, limit):
    """The search of :func:`_geodesic16`; appends every cell whose distance it sets to ``touched``."""
    h, w = values.shape
    guided = heur.shape[0] > 0
    best[sr, sc] = 0.0
    lengths = np.sqrt((moves[:, 0] ** 2 + moves[:, 1] ** 2).astype(np.float64))
    h0 = heur[sr, sc] if guided else math.hypot(gr - sr, gc - sc)
    heap = [(h0, 0.0, sr * w + sc)]
    expanded = 0
    while heap:
        key, d, v = heapq.heappop(heap)
        r = v // w
        c = v - r * w
        if d > best[r, c]:
            continue
        if r == gr and c == gc:
            break
        if expanded >= limit:
            return key, -np.inf, expanded, False
        expanded += 1
        for k in range(moves.shape[0]):
            dr = moves[k, 0]
            dc = moves[k, 1]
            if not _allowed(values, level, r, c, dr, dc, h, w):
                continue
            nr = r + dr
            nc = c + dc
            nd = d + lengths[k]
            if nd < best[nr, nc]:
                rest = heur[nr, nc] if guided else math.hypot(gr - nr, gc - nc)
                if rest == np.inf:
                    continue
                best[nr, nc] = nd
                parent[nr, nc] = v
                touched.append(nr * w + nc)
                heapq.heappush(heap, (nd + rest, nd, nr * w + nc))
    if best[gr, gc] == np.inf:
        return np.inf, -np.inf, expanded, True
    neck = values[gr, gc]
    r, c = gr, gc
    while parent[r, c] >= 0:
        p = parent[r, c]
        pr = p // w
        pc = p - pr * w
        neck = min(neck, values[pr, pc])
        dr = r - pr
        dc = c - pc
        if abs(dr) == 2:
            neck = min(neck, values[pr + dr // 2, pc], values[pr + dr // 2, c])
        if abs(dc) == 2:
            neck = min(neck, values[pr, pc + dc // 2], values[r, pc + dc // 2])
        r, c = pr, pc
    return best[gr, gc], neck, expanded, True


@njit(cache=True)
def _distances16(values, level, moves, gr, gc):
    """Dijkstra from cell ``(gr, gc)`` over the cells whose ``values >= level``, with the moves of
    :data:`MOVES16`: every cell's shortest distance to it (``inf`` where it does not reach)."""
    h, w = values.shape
    best = np.full((h, w), np.inf)
    best[gr, gc] = 0.0
    lengths = np.sqrt((moves[:, 0] ** 2 + moves[:, 1] ** 2).astype(np.float64))
    heap = [(0.0, gr * w + gc)]
    while heap:
        d, v = heapq.heappop(heap)
        r = v // w
        c = v - r * w
        if d > best[r, c]:
            continue
        for k in range(moves.shape[0]):
            if not _allowed(values, level, r, c, moves[k, 0], moves[k, 1], h, w):
                continue
            nr = r + moves[k, 0]
            nc = c + moves[k, 1]
            nd = d + lengths[k]
            if nd < best[nr, nc]:
                best[nr, nc] = nd
                heapq.heappush(heap, (nd, nr * w + nc))
    return best


_NO_HEURISTIC = np.zeros((0, 0))


def geodesic16(free: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> float:
    """Length of the shortest 16-neighbourhood path between two cells ``(row, col)`` over ``free``
    (``inf`` when there is none); a continuous path the mask contains is at least this long
    divided by :data:`STRETCH16`, up to a fraction of a pixel per corner."""
    free = np.ascontiguousarray(free, dtype=np.bool_)
    return geodesic16_level(free.view(np.uint8), 1.0, start, goal)[0]


def geodesic16_level(values: np.ndarray, level: float, start: tuple[int, int], goal: tuple[int, int],
                     heuristic: np.ndarray | None = None,
                     work: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[float, float]:
    """:func:`geodesic16` over the cells whose ``values >= level``: ``(length, neck)``.

    ``length`` is the shortest length and ``neck`` the smallest value over the cells the path found
    uses: up to ``level = neck`` the mask keeps that path, so the shortest length stays the same.
    ``(inf, -inf)`` when there is no path. ``heuristic``: the
    :func:`distances16` to ``goal`` over a mask that contains this one (a lower level), which
    only makes the search faster. ``work``: :func:`work_arrays` for ``values`` to reuse between
    searches (they are left as they were given).
    """
    length, neck, _, _ = search16(values, level, start, goal, heuristic, work)
    return length, neck


def search16(values: np.ndarray, level: float, start: tuple[int, int], goal: tuple[int, int],
             heuristic: np.ndarray | None = None, work: tuple[np.ndarray, np.ndarray] | None = None,
             limit: int | None = None) -> tuple[float, float, int, bool]:
    """:func:`geodesic16_level` with a cap: ``(length, neck, expanded, complete)``. After ``limit``
    expanded cells (None: no cap) the search stops with ``complete`` False, ``length`` a lower
    bound of the shortest length (the key its frontier had reached) and ``neck`` ``-inf``."""
    values = np.ascontiguousarray(values)
    if not (values[start] >= level and values[goal] >= level):
        return math.inf, -math.inf, 0, True
    heur = _NO_HEURISTIC if heuristic is None else np.ascontiguousarray(heuristic, dtype=np.float64)
    best, parent = work_arrays(values.shape) if work is None else work
    cap = np.iinfo(np.int64).max if limit is None else max(int(limit), 0)
    length, neck, expanded, complete = _geodesic16(values, float(level), MOVES16, start[0], start[1], goal[0],
                                                   goal[1], heur, best, parent, cap)
    return float(length), float(neck), int(expanded), bool(complete)


def work_arrays(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Work arrays for :func:`geodesic16_level` on a map of this shape (``(H, W)``)."""
    return np.full(shape, np.inf), np.full(shape, -1, dtype=np.int64)


def distances16(values: np.ndarray, level: float, goal: tuple[int, int]) -> np.ndarray:
    """Every cell's shortest 16-neighbourhood distance to ``goal`` over the cells whose
    ``values >= level`` (``inf`` where none), as :func:`geodesic16` measures it."""
    values = np.ascontiguousarray(values)
    if not values[goal] >= level:
        return np.full(values.shape, np.inf)
    return _distances16(values, float(level), MOVES16, goal[0], goal[1])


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
