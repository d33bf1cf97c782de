"""The clearance field: Euclidean distance from every pixel centre to the nearest obstacle centre.

Obstacles are the centres of occupied pixels plus a ring of virtual occupied pixels just outside
the image (the robot may not leave the known map; docs/paper.md), so every array here is the map
padded by one pixel on each side: map pixel ``(x, y)`` is padded cell ``[y + 1, x + 1]``.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np
from numba import njit


@njit(cache=True)
def _row_pass(fr, fc, dist, n, coor, g):
    """The row pass of the separable feature transform (Maurer, Qi and Raghavan 2003) on one row,
    as scipy's ``_VoronoiFT`` does it along a row, ties included: ``fr`` (length ``n``) holds the
    nearest obstacle row of each cell's column (-1: none), the row is ``coor``; writes the nearest
    feature of each cell (``fr``, ``fc``) and its distance (``dist``; inf without one). Every
    feature of the row's input sits in its own column, so its column is its index."""
    l = -1
    for ii in range(n):
        if fr[ii] >= 0:
            t = fr[ii] - coor
            w_r = float(t) * float(t)
            while l >= 1:
                i1 = g[l]
                i2 = g[l - 1]
                a = float(i1 - i2)
                b = float(ii - i1)
                c = a + b
                tu = float(fr[i2] - coor)
                tv = float(fr[i1] - coor)
                if c * (tv * tv) - b * (tu * tu) - a * w_r - a * b * c <= 0.0:
                    break
                l -= 1
            l += 1
            g[l] = ii
    maxl = l
    if maxl < 0:
        for ii in range(n):
            fc[ii] = ii
            dist[ii] = np.inf
        return
    # the envelope's features, copied: the row is rewritten in place below
    er = np.empty(maxl + 1, dtype=np.int32)
    ec = np.empty(maxl + 1, dtype=np.int32)
    for k in range(maxl + 1):
        er[k] = fr[g[k]]
        ec[k] = g[k]
    l = 0
    for ii in range(n):
        t0 = float(er[l] - coor)
        t1 = float(ec[l] - ii)
        delta1 = t0 * t0 + t1 * t1
        while l < maxl:
            t0 = float(er[l + 1] - coor)
            t1 = float(ec[l + 1] - ii)
            delta2 = t0 * t0 + t1 * t1
            if delta1 <= delta2:
                break
            delta1 = delta2
            l += 1
        fr[ii] = er[l]
        fc[ii] = ec[l]
        dist[ii] = math.sqrt(delta1)


@njit(cache=True, nogil=True)
def _columns_down(obstacle, near_y, r0, r1, c0, c1):
    """Rows ``r0 .. r1 - 1``, columns ``c0 .. c1 - 1``, of the column pass's first sweep (top
    down): each cell's nearest obstacle above it in its column, or itself (-1: none). Row ``r0 - 1``
    must be done."""
    for r in range(r0, r1):
        for c in range(c0, c1):
            if obstacle[r, c]:
                near_y[r, c] = r
            else:
                near_y[r, c] = near_y[r - 1, c] if r > 0 else -1


@njit(cache=True, nogil=True)
def _columns_up(obstacle, near_y, below, r0, r1, c0, c1):
    """Rows ``r1 - 1`` down to ``r0``, columns ``c0 .. c1 - 1``, of the column pass's second sweep:
    the nearest obstacle of the column, the upper one on a tie; ``below`` holds each column's
    nearest obstacle row below the rows done (-1: none) and is kept up to date."""
    for r in range(r1 - 1, r0 - 1, -1):
        for c in range(c0, c1):
            if obstacle[r, c]:
                below[c] = r
            up = near_y[r, c]
            down = below[c]
            if down >= 0 and (up < 0 or down - r < r - up):
                near_y[r, c] = down


@njit(cache=True, nogil=True)
def _rows(near_y, near_x, dist, g, r0, r1):
    """Rows ``r0 .. r1 - 1`` of the row pass (:func:`_row_pass`), with the distances."""
    w = near_y.shape[1]
    for r in range(r0, r1):
        _row_pass(near_y[r], near_x[r], dist[r], w, r, g)


def feature_dtype(h: int, w: int) -> type:
    """The integer type of the feature transform's rows and columns on an ``h`` x ``w`` padded
    grid: int16 where every index and the -1 of "none" fit (up to 32767 a side: a 4000 x 4000
    field is 64 MB smaller, and a large map's first path waits on those pages), else int32.
    The kernels read the same values either way."""
    return np.int16 if max(h, w) <= np.iinfo(np.int16).max else np.int32


def _field_arrays(h: int, w: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Empty ``(dist, near_y, near_x)`` of an ``h`` x ``w`` padded grid (:func:`feature_dtype`)."""
    kind = feature_dtype(h, w)
    return np.empty((h, w)), np.empty((h, w), dtype=kind), np.empty((h, w), dtype=kind)


def _feature_transform(obstacle: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(dist, near_y, near_x)`` of a boolean grid: for every cell its nearest obstacle cell and
    the distance to it. The same arrays as ``scipy.ndimage.distance_transform_edt(~obstacle,
    return_indices=True)``, bit for bit (the same separable algorithm and tie rules, pinned by
    the tests; the indices as :func:`feature_dtype`), in a fraction of its time and memory.
    Serial: numba's parallel threads keep spinning after a parallel loop and slowed the
    single-threaded planner that follows.

    Along the columns first. There every feature of a line lies on it, so the line's envelope
    keeps them all and each cell takes the nearest obstacle of its column, the upper one on a
    tie: two sweeps over the rows give it, row-major (the column of each feature is the cell's
    own, which the row pass knows); then along each row, over the columns' features. The three
    sweeps run a band of rows at a time in :class:`ClearanceField` under a deadline."""
    h, w = obstacle.shape
    dist, near_y, near_x = _field_arrays(h, w)
    _columns_down(obstacle, near_y, 0, h, 0, w)
    _columns_up(obstacle, near_y, np.full(w, -1, dtype=np.int32), 0, h, 0, w)
    _rows(near_y, near_x, dist, np.empty(w, dtype=np.int64), 0, h)
    return dist, near_y, near_x


#: Under a deadline the field is computed this many cells at a time, the clock read between bands.
FIELD_BAND_CELLS = 1_000_000
#: Under a deadline the field's bands run on this many threads at most (the machine's cores
#: permitting): its kernels release the GIL, the columns of the first pass and the rows of the
#: second are independent, and a 4000 x 4000 field is most of a one-second budget.
FIELD_THREADS = 2


class FieldTimeout(Exception):
    """The clearance field was not ready by its deadline (a seconds budget too short for the map)."""


def _banded_transform(obstacle: np.ndarray, deadline: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_feature_transform` a band of rows at a time, the clock read between bands, on up to
    :data:`FIELD_THREADS` threads (each its own columns in the column pass, its own rows in the row
    pass: the same arrays, bit for bit); :class:`FieldTimeout` once ``deadline``
    (``time.perf_counter()``) passes."""
    from concurrent.futures import ThreadPoolExecutor

    h, w = obstacle.shape
    workers = max(1, min(FIELD_THREADS, os.cpu_count() or 1, w, h))
    band = max(1, FIELD_BAND_CELLS // max(w // workers, 1))
    dist, near_y, near_x = _field_arrays(h, w)
    below = np.full(w, -1, dtype=np.int32)
    cuts = [w * k // workers for k in range(workers + 1)]
    late = []

    def columns(c0: int, c1: int) -> None:
        for r0 in range(0, h, band):
            if late or time.perf_counter() >= deadline:
                late.append(True)
                return
            _columns_down(obstacle, near_y, r0, min(r0 + band, h), c0, c1)
        for r1 in range(h, 0, -band):
            if late or time.perf_counter() >= deadline:
                late.append(True)
                return
            _columns_up(obstacle, near_y, below, max(r1 - band, 0), r1, c0, c1)

    def rows(k: int) -> None:
        g = np.empty(w, dtype=np.int64)
        for r0 in range(k * band, h, workers * band):
            if late or time.perf_counter() >= deadline:
                late.append(True)
                return
            _rows(near_y, near_x, dist, g, r0, min(r0 + band, h))

    if workers == 1:
        columns(0, w)
        if not late:
            rows(0)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            list(pool.map(columns, cuts[:-1], cuts[1:]))
            if not late:
                list(pool.map(rows, range(workers)))
    if late:
        raise FieldTimeout
    return dist, near_y, near_x


@njit(cache=True)
def cells_where(mask):
    """``(rows, cols)`` int32 of the True cells of a 2D mask in row-major order: ``np.nonzero``'s
    answer, without its int64 arrays (large maps hold millions of such cells)."""
    h, w = mask.shape
    n = 0
    for r in range(h):
        for c in range(w):
            if mask[r, c]:
                n += 1
    rows = np.empty(n, dtype=np.int32)
    cols = np.empty(n, dtype=np.int32)
    k = 0
    for r in range(h):
        for c in range(w):
            if mask[r, c]:
                rows[k] = r
                cols[k] = c
                k += 1
    return rows, cols


@njit(cache=True)
def _runs(mask):
    """The runs of True cells of a 2D mask, row by row: ``(lo, hi, first)``, run ``k`` covering
    columns ``lo[k]..hi[k]`` of its row, and row ``r``'s runs being ``first[r]..first[r + 1] - 1``."""
    h, w = mask.shape
    first = np.empty(h + 1, dtype=np.int64)
    n = 0
    for r in range(h):
        first[r] = n
        prev = False
        for c in range(w):
            cur = mask[r, c]
            if cur and not prev:
                n += 1
            prev = cur
    first[h] = n
    lo = np.empty(n, dtype=np.int32)
    hi = np.empty(n, dtype=np.int32)
    k = 0
    for r in range(h):
        prev = False
        for c in range(w):
            cur = mask[r, c]
            if cur and not prev:
                lo[k] = c
            elif prev and not cur:
                hi[k] = c - 1
                k += 1
            prev = cur
        if prev:
            hi[k] = w - 1
            k += 1
    return lo, hi, first


@njit(cache=True)
def find_root(parent, k):
    """The root of ``k`` in the union-find forest ``parent``, halving the path on the way."""
    while parent[k] != k:
        parent[k] = parent[parent[k]]
        k = parent[k]
    return k


@njit(cache=True)
def _joined_runs(mask):
    """The row runs of ``mask`` (:func:`_runs`) and their union-find forest over 8-connectivity:
    two runs of adjacent rows touch when their columns, one widened by a cell each side, overlap."""
    h = mask.shape[0]
    lo, hi, first = _runs(mask)
    parent = np.arange(len(lo), dtype=np.int64)
    for r in range(1, h):
        i = first[r - 1]
        j = first[r]
        while i < first[r] and j < first[r + 1]:
            if lo[j] <= hi[i] + 1 and hi[j] >= lo[i] - 1:
                a = find_root(parent, i)
                b = find_root(parent, j)
                if a != b:
                    if a < b:
                        parent[b] = a
                    else:
                        parent[a] = b
            if hi[i] + 1 <= hi[j]:
                i += 1
            else:
                j += 1
    return lo, hi, first, parent


@njit(cache=True, inline="always")
def _run_root(lo, hi, first, parent, r, c):
    """The root of the run holding cell ``(r, c)`` (-1: the cell is not in the mask)."""
    for k in range(first[r], first[r + 1]):
        if lo[k] <= c <= hi[k]:
            return find_root(parent, k)
    return -1


@njit(cache=True)
def component_of(mask, r0, c0):
    """The 8-connected component of ``mask`` holding cell ``(r0, c0)``, as a boolean array (empty
    when that cell is not in ``mask``): what ``scipy.ndimage.label`` with a full 3 x 3 structure
    gives as ``labels == labels[r0, c0]``. The mask's row runs are joined by union-find
    (:func:`_joined_runs`), so the grid is read twice in order and written once."""
    h, w = mask.shape
    out = np.zeros((h, w), dtype=np.bool_)
    if not mask[r0, c0]:
        return out
    lo, hi, first, parent = _joined_runs(mask)
    own = _run_root(lo, hi, first, parent, r0, c0)
    for r in range(h):
        for k in range(first[r], first[r + 1]):
            if find_root(parent, k) == own:
                out[r, lo[k]:hi[k] + 1] = True
    return out


@njit(cache=True)
def joins(mask, r0, c0, r1, c1):
    """True when cells ``(r0, c0)`` and ``(r1, c1)`` of ``mask`` lie in one 8-connected component:
    ``component_of(mask, r0, c0)[r1, c1]`` without writing the component (on a 16 M-cell grid a
    pass that writes no array of the grid's size)."""
    if not (mask[r0, c0] and mask[r1, c1]):
        return False
    lo, hi, first, parent = _joined_runs(mask)
    return _run_root(lo, hi, first, parent, r0, c0) == _run_root(lo, hi, first, parent, r1, c1)


@njit(cache=True)
def _medial_mask(near_y, near_x, dist, gap2):
    """The medial-axis mask of :meth:`ClearanceField.medial_axis` (padded arrays in, map cells out)."""
    h = near_y.shape[0] - 2
    w = near_y.shape[1] - 2
    mask = np.zeros((h, w), dtype=np.bool_)
    for r in range(h):
        for c in range(w):
            y0 = near_y[r + 1, c + 1]
            x0 = near_x[r + 1, c + 1]
            if c + 1 < w:
                ey = y0 - near_y[r + 1, c + 2]
                ex = x0 - near_x[r + 1, c + 2]
                if ey * ey + ex * ex > gap2:
                    mask[r, c] = True
                    mask[r, c + 1] = True
            if r + 1 < h:
                ey = y0 - near_y[r + 2, c + 1]
                ex = x0 - near_x[r + 2, c + 1]
                if ey * ey + ex * ex > gap2:
                    mask[r, c] = True
                    mask[r + 1, c] = True
    for r in range(h):
        for c in range(w):
            if not dist[r + 1, c + 1] > 0:
                mask[r, c] = False
    return mask


class ClearanceField:
    """Padded occupancy, distance transform and nearest-obstacle (feature) transform of a grid.

    With a ``deadline`` (``time.perf_counter()``: a seconds budget's) the transform runs a band of
    rows at a time and raises :class:`FieldTimeout` once it passes (on a 4000 x 4000 map the field
    alone takes about 0.4 s); without one it runs in one call.

    Attributes:
        occ: uint8 ``(H + 2, W + 2)``, 1 on obstacles (the ring included).
        dist: float64 ``(H + 2, W + 2)``, distance from each cell centre to the nearest obstacle centre.
        near_y, near_x: ``(H + 2, W + 2)``, padded row/column of that nearest obstacle (int16 up to
            32767 a side, else int32: :func:`feature_dtype`).
    """

    def __init__(self, occupied: np.ndarray, deadline: float | None = None) -> None:
        occupied = np.asarray(occupied, dtype=bool)
        h, w = occupied.shape
        padded = np.ones((h + 2, w + 2), dtype=bool)
        padded[1:-1, 1:-1] = occupied
        if deadline is None:
            self.dist, self.near_y, self.near_x = _feature_transform(padded)
        else:
            self.dist, self.near_y, self.near_x = _banded_transform(padded, deadline)
        self.occ = padded.view(np.uint8)
        for array in (self.occ, self.dist, self.near_y, self.near_x):
            array.setflags(write=False)
        self.height = h
        self.width = w
        self._medial: dict[float, np.ndarray] = {}

    @property
    def map_clearance(self) -> np.ndarray:
        """Clearance of every map pixel centre, ``(H, W)`` (a view, read-only)."""
        return self.dist[1:-1, 1:-1]

    def medial_axis(self, min_gap: float = 2.0 * np.sqrt(2.0)) -> np.ndarray:
        """Map cells ``(H, W)`` on the medial axis of free space: a cell is on it when a 4-neighbour's
        nearest obstacle lies more than ``min_gap`` px from its own (the two sides of a corridor
        or a door meet there). Obstacle cells are never on it. Read-only; computed once per gap."""
        if min_gap in self._medial:
            return self._medial[min_gap]
        mask = _medial_mask(self.near_y, self.near_x, self.dist, float(min_gap) * float(min_gap))
        mask.setflags(write=False)
        self._medial[min_gap] = mask
        return mask
