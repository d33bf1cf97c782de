"""Hot geometry kernels (numba): segment feasibility, clearance along segments, exact ``mindis``.

Every public kernel that looks at the map takes the *geometry argument* ``geo`` first: the tuple
``(occ, dist, near_y, near_x, r, min_len, h)`` that :func:`pack` builds once per problem from the
padded arrays of :class:`~habc_gym.geometry.distance.ClearanceField` and the feasibility model
(minimum clearance ``r``, minimum segment length ``min_len``, sample step ``h``). Callers hand it
on whole (:attr:`habc_gym.geometry.model.Geometry.args`); only this module opens it. It is a plain
tuple, not a named one, because numba types a plain tuple's items in C at every call from Python
and a named tuple's in Python (twice the call overhead).

Points are in *map* pixel coordinates. A segment is sampled every ``h`` px or closer (both ends
included), so every point of it lies within ``h/2`` of a sample. Two facts make the checks exact:

* the clearance is 1-Lipschitz, and at a sample ``s`` whose nearest cell centre is ``c`` it is at
  least ``dist[c] - |s - c|``: where that bound is large, nothing near ``s`` needs looking at;
* elsewhere, every obstacle closer than ``R`` to a point within ``h/2`` of ``s`` lies in the square
  of half-side ``R + h/2`` around ``s``, and we measure the exact point-segment distance to each.

:func:`segment_check` is the search's workhorse: it rejects a segment as soon as it sees an
obstacle closer than the required clearance (a coarse pass first, since most segments the search
tries are bad), bounds the clearance from above with the nearest-obstacle features of the cells
around the samples, then refines that bound to the exact value with the square scan above. So every
clearance the search caches, and every ``mindis`` it scores, is exact; feasibility is exact too.
Slow numpy versions of each live in :mod:`habc_gym.geometry.reference` and the tests compare them.

Every segment check of a run, whoever asks it, ends in :func:`segment_check`,
:func:`segment_feasible`, :func:`segment_clears`, :func:`segment_mindis_exact`,
:func:`path_min_clearance`, :func:`pixel_path_mindis` or :func:`nearest_feature`, so the cost
count lives in ``geo`` too: its last item is an int64 *tally*
(:data:`T_CALLS` ... :data:`T_ALLOC`) to which these kernels add the segments they check, the
samples they walk and the cells they scan, RRT* the tree nodes it visits, and a few Python callers
their own costs. The tally is only ever added to, and its counts depend on the inputs alone, so
it is deterministic; :func:`habc_gym.geometry.model.checks_of` weighs a difference of two tallies
into the ``checks`` of :class:`habc_gym.budget.Budget`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Half a pixel's diagonal (px): a point in a cell is at most this far from the cell centre.
HALF_DIAG = 0.7071067811865476
#: Safety margin (px) on the free-ball skips of :func:`_closer_than` against rounding.
_EPS = 1e-9
#: Largest sample spacing along segments (px). Any value <= 1 keeps the checks exact.
SAMPLE_STEP = 0.5


#: Slots of the cost tally (``geo[7]``, int64): what the kernels (and a few Python callers) did.
T_CALLS = 0  #: segment checks (one per segment a kernel looks at)
T_STEPS = 1  #: samples walked along segments (lookups of the nearest-obstacle arrays)
T_CELLS = 2  #: cells scanned by the exact square scans
T_NODES = 3  #: RRT* tree nodes visited (nearest-node bucket search, near set)
T_ITERS = 4  #: RRT* iterations consumed
T_RUNS = 5  #: RRT* runs (set-up of the tree arrays)
T_ARCS = 6  #: roadmap heap pops and arcs relaxed by Dijkstra
T_EVALS = 7  #: path evaluations (charged by the planner and the peers: building an individual)
T_DRAWS = 8  #: roadmap Dijkstra searches (the draw's set-up)
T_ALLOC = 9  #: RRT* iterations drawn up front (the block of uniforms of a run)
N_TALLY = 10


def pack(field, min_clearance: float, min_segment: float, step: float = SAMPLE_STEP,
         tally: np.ndarray | None = None) -> tuple:
    """The geometry argument ``geo`` of the kernels: ``(occ, dist, near_y, near_x, r, min_len, h,
    tally)`` of a :class:`~habc_gym.geometry.distance.ClearanceField`, a minimum clearance ``r``
    (px), a minimum segment length (px, 0 for none), a sample step ``h`` (px, at most 1) and the
    cost tally, an int64 array of :data:`N_TALLY` counters (new and zero unless given) that the
    kernels add to (see :data:`T_CALLS` and the following)."""
    if tally is None:
        tally = np.zeros(N_TALLY, dtype=np.int64)
    return (field.occ, field.dist, field.near_y, field.near_x, float(min_clearance), float(min_segment),
            float(step), tally)


@njit(cache=True, inline="always")
def charge(geo, slot, amount):
    """Add ``amount`` to counter ``slot`` of the geometry argument's cost tally."""
    geo[7][slot] += amount


@njit(cache=True, inline="always")
def min_clearance(geo):
    """The minimum clearance ``r`` (px) of a geometry argument."""
    return geo[4]


@njit(cache=True, inline="always")
def _seg_dist2(px: float, py: float, ax: float, ay: float, dx: float, dy: float, len2: float) -> float:
    """Squared distance from point p to segment a + t*(dx, dy), t in [0, 1]."""
    if len2 == 0.0:
        t = 0.0
    else:
        t = ((px - ax) * dx + (py - ay) * dy) / len2
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    ex = ax + t * dx - px
    ey = ay + t * dy - py
    return ex * ex + ey * ey


@njit(cache=True, inline="always")
def _inside(ax: float, ay: float, bx: float, by: float, rows: int, cols: int) -> bool:
    """Both ends (padded coordinates) lie in the padded array; False for NaN too. The box is
    convex, so the whole segment then lies in it and its sample count is bounded."""
    hi_x = cols - 1.0
    hi_y = rows - 1.0
    return (0.0 <= ax <= hi_x and 0.0 <= bx <= hi_x and 0.0 <= ay <= hi_y and 0.0 <= by <= hi_y)


@njit(cache=True, inline="always")
def _padded_segment(ax: float, ay: float, bx: float, by: float, rows: int, cols: int):
    """Segment a-b in the padded arrays' coordinates: ``(inside, ax, ay, dx, dy, len2, length, ux,
    uy)`` with ``(ux, uy)`` the unit direction (0 for a point), ``inside`` as :func:`_inside` says
    for the shifted ends."""
    ax += 1.0
    ay += 1.0
    bx += 1.0
    by += 1.0
    dx = bx - ax
    dy = by - ay
    len2 = dx * dx + dy * dy
    length = math.sqrt(len2)
    ux = 0.0 if length == 0.0 else dx / length
    uy = 0.0 if length == 0.0 else dy / length
    return _inside(ax, ay, bx, by, rows, cols), ax, ay, dx, dy, len2, length, ux, uy


@njit(cache=True)
def _n_samples(length: float, h: float) -> int:
    if length == 0.0:
        return 1
    return int(math.ceil(length / h)) + 1


@njit(cache=True)
def _upper_clearance(dist, near_y, near_x, ax, ay, bx, by, h, stop):
    """Distance from the segment to the nearest-obstacle features seen at its samples (>= truth).

    Returns early, with some value below ``stop``, as soon as a feature closer than ``stop`` is seen.
    Returns ``(value, samples looked at)``.
    """
    rows, cols = dist.shape
    inside, ax, ay, dx, dy, len2, length, _, _ = _padded_segment(ax, ay, bx, by, rows, cols)
    if not inside:
        return 0.0, 0
    n = _n_samples(length, h)
    best2 = np.inf
    stop2 = stop * stop
    last = -1
    for i in range(n):
        t = 0.0 if n == 1 else i / (n - 1)
        sx = ax + t * dx
        sy = ay + t * dy
        if sx < 0.0 or sy < 0.0 or sx > cols - 1.0 or sy > rows - 1.0:
            return 0.0, i + 1
        i0 = min(int(sy), rows - 2)
        j0 = min(int(sx), cols - 2)
        for k in range(4):
            ci = i0 + (k >> 1)
            cj = j0 + (k & 1)
            qy = near_y[ci, cj]
            qx = near_x[ci, cj]
            key = qy * cols + qx
            if key == last:
                continue
            last = key
            d2 = _seg_dist2(float(qx), float(qy), ax, ay, dx, dy, len2)
            if d2 < best2:
                best2 = d2
                if d2 < stop2:
                    return math.sqrt(d2), i + 1
    return math.sqrt(best2), n


@njit(cache=True)
def _upper_walk(dist, near_y, near_x, ax, ay, bx, by, h, stop):
    """Like :func:`_upper_clearance`, but the walk leaps: from a sample ``s`` whose clearance is at
    least ``lb`` it moves on by ``max(lb - stop, h)``, since no point closer than that to ``s``
    can be closer than ``stop`` to an obstacle; at each sample it measures the nearest cell's
    obstacle against the whole segment. Cheap in open space; the bound is looser than
    :func:`_upper_clearance`'s (fewer features seen), but it still returns early, with a value
    below ``stop``, as soon as a feature closer than ``stop`` is seen. Returns ``(value, samples
    looked at)``."""
    rows, cols = dist.shape
    inside, ax, ay, dx, dy, len2, length, ux, uy = _padded_segment(ax, ay, bx, by, rows, cols)
    if not inside:
        return 0.0, 0
    best2 = np.inf
    stop2 = stop * stop
    t = 0.0
    steps = 0
    while True:
        steps += 1
        sx = ax + t * ux
        sy = ay + t * uy
        ci = min(max(int(sy + 0.5), 0), rows - 1)
        cj = min(max(int(sx + 0.5), 0), cols - 1)
        d2 = _seg_dist2(float(near_x[ci, cj]), float(near_y[ci, cj]), ax, ay, dx, dy, len2)
        if d2 < best2:
            best2 = d2
            if d2 < stop2:
                return math.sqrt(d2), steps
        if t >= length:
            return math.sqrt(best2), steps
        ex = sx - cj
        ey = sy - ci
        t = min(t + max(dist[ci, cj] - math.sqrt(ex * ex + ey * ey) - stop, h), length)


@njit(cache=True)
def _closer_than(occ, dist, ax, ay, bx, by, radius, h, stop):
    """Exact: smallest obstacle distance below ``radius`` from the segment, or ``radius`` if none.

    The radius tightens as closer obstacles are found, so the result is the exact minimum whenever
    it is below the starting radius. Returns early, with some value below ``stop``, as soon as an
    obstacle closer than ``stop`` is found (``stop = 0`` measures the whole segment).

    The walk along the segment skips ahead by the free ball at each point: at a point ``s`` whose
    clearance is at least ``lb`` (the nearest cell's exact distance minus the offset to it), no
    point within ``lb - best`` of ``s`` can be closer than ``best`` to an obstacle. Where that
    ball is smaller than ``h/2`` the cells within ``best + h/2`` of ``s`` are scanned exactly,
    which settles every point within ``h/2`` of ``s``. Open space costs a few lookups per segment.
    Returns ``(value, points walked, cells scanned)``.
    """
    rows, cols = dist.shape
    inside, ax, ay, dx, dy, len2, length, ux, uy = _padded_segment(ax, ay, bx, by, rows, cols)
    if not inside:
        return 0.0, 0, 0
    best = radius
    best2 = radius * radius
    half = 0.5 * h
    done = -half  # every point of the segment up to this arc length is settled
    steps = 0
    cells = 0
    while done < length:
        steps += 1
        t = min(done + half, length)
        sx = ax + t * ux
        sy = ay + t * uy
        ci = min(max(int(sy + 0.5), 0), rows - 1)
        cj = min(max(int(sx + 0.5), 0), cols - 1)
        ex = sx - cj
        ey = sy - ci
        free = dist[ci, cj] - math.sqrt(ex * ex + ey * ey) - best - _EPS
        if free >= half:
            done = t + free
            continue
        reach = best + half
        r0 = max(0, int(math.floor(sy - reach)))
        r1 = min(rows - 1, int(math.ceil(sy + reach)))
        c0 = max(0, int(math.floor(sx - reach)))
        c1 = min(cols - 1, int(math.ceil(sx + reach)))
        cells += (r1 - r0 + 1) * (c1 - c0 + 1)
        for qy in range(r0, r1 + 1):
            for qx in range(c0, c1 + 1):
                if occ[qy, qx]:
                    d2 = _seg_dist2(float(qx), float(qy), ax, ay, dx, dy, len2)
                    if d2 < best2:
                        best2 = d2
                        best = math.sqrt(d2)
        if best < stop:
            return best, steps, cells
        done = t + half
    return best, steps, cells


@njit(cache=True, inline="always")
def _charge_segment(tally, steps, cells):
    """One segment check that walked ``steps`` samples and scanned ``cells`` cells."""
    tally[T_CALLS] += 1
    tally[T_STEPS] += steps
    if cells:
        tally[T_CELLS] += cells


@njit(cache=True, inline="always")
def _charge_path(tally, calls, steps, cells):
    """``calls`` segment checks of a path kernel, with the samples and cells they walked."""
    tally[T_CALLS] += calls
    tally[T_STEPS] += steps
    if cells:
        tally[T_CELLS] += cells


@njit(cache=True, inline="always")
def _too_short(min_len, ax, ay, bx, by):
    """True when segment a-b is shorter than ``min_len`` and not of length 0: infeasible before
    anything is looked at (the caller charges the segment check). It takes the numbers, not
    ``geo`` or the tally: handed an array, the inlined helper would pay its reference counts at
    every call, twice the time of a segment rejected here."""
    dx = bx - ax
    dy = by - ay
    length = math.sqrt(dx * dx + dy * dy)
    return 0.0 < length < min_len


@njit(cache=True)
def segment_check(geo, ax, ay, bx, by, need=0.0):
    """Exact clearance of segment a-b, or -1.0 when it is infeasible or clears less than ``need``.

    Infeasible means: some point of the segment is closer than ``r`` to an obstacle (exact), or
    the segment is shorter than ``min_len`` (and not of length 0). With ``need > r`` the check
    also gives up (-1.0) as soon as it sees an obstacle closer than ``need``.
    """
    occ, dist, near_y, near_x, r, min_len, h, tally = geo
    if _too_short(min_len, ax, ay, bx, by):
        tally[T_CALLS] += 1
        return -1.0
    need = max(r, need)
    # an upper bound first, from the nearest-obstacle features a leaping walk sees (steps of at
    # least 4 h): a feature closer than ``need`` proves the segment bad (most segments the
    # search tries are), otherwise it is the starting radius of the exact walk
    upper, n1 = _upper_walk(dist, near_y, near_x, ax, ay, bx, by, 4.0 * h, need)
    if upper < need:
        _charge_segment(tally, n1, 0)
        return -1.0
    exact, n2, cells = _closer_than(occ, dist, ax, ay, bx, by, upper, h, need)
    _charge_segment(tally, n1 + n2, cells)
    if exact < need:
        return -1.0
    return exact


@njit(cache=True)
def segment_check_capped(geo, ax, ay, bx, by, need, cap):
    """:func:`segment_check` with its clearance capped at ``cap``: -1.0 exactly where it gives
    -1.0, else ``min(clearance, cap)`` (exact; ``cap`` below ``max(r, need)`` counts as that).

    The exact walk starts at ``cap`` instead of at the clearance's upper bound, so a segment in
    open space costs a few leaps, not a scan of every cell within its clearance. A start-goal
    path clears at most what its endpoints clear, so capping there (the polish, the corridors,
    the vertex reduction) loses nothing of ``mindis``."""
    occ, dist, near_y, near_x, r, min_len, h, tally = geo
    if _too_short(min_len, ax, ay, bx, by):
        tally[T_CALLS] += 1
        return -1.0
    need = max(r, need)
    upper, n1 = _upper_walk(dist, near_y, near_x, ax, ay, bx, by, 4.0 * h, need)
    if upper < need:
        _charge_segment(tally, n1, 0)
        return -1.0
    exact, n2, cells = _closer_than(occ, dist, ax, ay, bx, by, min(upper, max(cap, need)), h, need)
    _charge_segment(tally, n1 + n2, cells)
    if exact < need:
        return -1.0
    return exact


@njit(cache=True)
def path_check_capped(geo, path, cap):
    """Per-segment :func:`segment_check_capped` of a polyline ``(n, 2)`` (-1 where infeasible)."""
    n = path.shape[0]
    out = np.empty(max(n - 1, 0))
    for i in range(n - 1):
        out[i] = segment_check_capped(geo, path[i, 0], path[i, 1], path[i + 1, 0], path[i + 1, 1], 0.0, cap)
    return out


@njit(cache=True)
def segment_feasible(geo, ax, ay, bx, by):
    """Exact verdict only (no clearance value): True when every point of a-b clears ``r`` and the
    segment is not shorter than ``min_len``. Cheaper than :func:`segment_check` where the clearance
    is large, since nothing beyond ``r`` is measured; RRT* uses it. The walk of
    :func:`_closer_than` skips free space by itself: an upper-bound pass over the segment first
    (as :func:`segment_check` makes) costs more on RRT*'s short edges than the blocked ones it
    rejects early save."""
    occ, dist, near_y, near_x, r, min_len, h, tally = geo
    if _too_short(min_len, ax, ay, bx, by):
        tally[T_CALLS] += 1
        return False
    got, steps, cells = _closer_than(occ, dist, ax, ay, bx, by, r, h, r)
    _charge_segment(tally, steps, cells)
    return got >= r


@njit(cache=True)
def segment_clears(geo, ax, ay, bx, by, need):
    """Verdict only: True when segment a-b is feasible and clears ``need`` (``need >= r``), the
    verdict of ``segment_check(geo, a, b, need) >= need`` with nothing beyond ``need`` measured.

    Both compare the same exact distance, ``sqrt`` of the least :func:`_seg_dist2` over the
    obstacle centres, with ``need``; the walk's starting radius sits a hair above ``need`` so that
    a distance below ``need`` is never lost to the rounding of ``need * need``."""
    occ, dist, near_y, near_x, r, min_len, h, tally = geo
    if _too_short(min_len, ax, ay, bx, by):
        tally[T_CALLS] += 1
        return False
    need = max(r, need)
    got, steps, cells = _closer_than(occ, dist, ax, ay, bx, by, need * (1.0 + 1e-9) + 1e-12, h, need)
    _charge_segment(tally, steps, cells)
    return got >= need


@njit(cache=True)
def segment_mindis_exact(geo, ax, ay, bx, by):
    """Exact minimum distance from segment a-b to the obstacle centres (a point's clearance when
    a = b); ``geo``'s clearance and segment limits play no part."""
    occ, dist, near_y, near_x, _, _, h, tally = geo
    upper, n1 = _upper_clearance(dist, near_y, near_x, ax, ay, bx, by, h, 0.0)
    got, n2, cells = _closer_than(occ, dist, ax, ay, bx, by, upper, h, 0.0)
    _charge_segment(tally, n1 + n2, cells)
    return got


@njit(cache=True)
def path_check(geo, path):
    """Per-segment :func:`segment_check` of a polyline ``(n, 2)``; the array holds -1 where infeasible."""
    n = path.shape[0]
    out = np.empty(max(n - 1, 0))
    for i in range(n - 1):
        out[i] = segment_check(geo, path[i, 0], path[i, 1], path[i + 1, 0], path[i + 1, 1])
    return out


@njit(cache=True)
def pixel_path_mindis(geo, pts):
    """Exact ``mindis`` of a pixel path (inner vertices on pixel centres, steps of about a pixel:
    IAACO's ants), -1.0 when it is infeasible: the number ``path_min_clearance(geo, pts, 0)``
    gives, with only the steps that may hold the minimum measured.

    ``ub``, the least clearance of an inner vertex (exact, from the distance field), bounds the
    minimum from above; clearance is 1-Lipschitz, so a step between vertices clearing ``c_a`` and
    ``c_b`` clears at least ``min(c_a, c_b) - length / 2``. Steps whose bound exceeds ``ub`` (by a
    margin far above rounding) cannot hold the minimum nor be infeasible when the rest are not;
    the others (and the steps out of the start and into the goal) are measured exactly, each walk
    starting a hair above the best so far, so the result is the same least squared distance's root
    over the same obstacle centres."""
    occ, dist, near_y, near_x, r, min_len, h, tally = geo
    n = pts.shape[0]
    for k in range(n - 1):
        if _too_short(min_len, pts[k, 0], pts[k, 1], pts[k + 1, 0], pts[k + 1, 1]):
            tally[T_CALLS] += 1
            return -1.0
    if n < 3:
        return path_min_clearance(geo, pts, 0.0)
    clear = np.empty(n)
    ub = np.inf
    for k in range(1, n - 1):
        clear[k] = dist[int(pts[k, 1]) + 1, int(pts[k, 0]) + 1]
        if clear[k] < ub:
            ub = clear[k]
    best = ub * (1.0 + 1e-9) + 1e-12
    steps = 0
    cells = 0
    calls = 0
    for k in range(n - 1):
        if 0 < k < n - 2:
            dx = pts[k + 1, 0] - pts[k, 0]
            dy = pts[k + 1, 1] - pts[k, 1]
            if min(clear[k], clear[k + 1]) - 0.5 * math.sqrt(dx * dx + dy * dy) - 1e-6 > ub:
                continue
        calls += 1
        got, st, ce = _closer_than(occ, dist, pts[k, 0], pts[k, 1], pts[k + 1, 0], pts[k + 1, 1],
                                   best * (1.0 + 1e-9) + 1e-12, h, r)
        steps += st
        cells += ce
        if got < r:
            _charge_path(tally, calls, steps, cells)
            return -1.0
        if got < best:
            best = got
    _charge_path(tally, calls, steps, cells)
    return best


@njit(cache=True)
def path_mindis_exact(geo, path):
    """Exact ``mindis`` of a polyline (Eq. 6 over every segment); a single point gives its clearance."""
    n = path.shape[0]
    if n == 1:
        return segment_mindis_exact(geo, path[0, 0], path[0, 1], path[0, 0], path[0, 1])
    best = np.inf
    for i in range(n - 1):
        d = segment_mindis_exact(geo, path[i, 0], path[i, 1], path[i + 1, 0], path[i + 1, 1])
        if d < best:
            best = d
    return best


@njit(cache=True)
def path_min_clearance(geo, path, stop):
    """Exact ``mindis`` of a feasible polyline, -1.0 when it is infeasible, or (early) some value
    below ``stop`` once the path is known to clear less than ``stop``.

    The same number as the minimum of :func:`path_check`'s clearances, found with one running
    radius: a segment clearing more than the best so far costs a few lookups (the scout phase
    ranks raw RRT* paths of dozens of segments by ``f`` with it).
    """
    occ, dist, near_y, near_x, r, min_len, h, tally = geo
    n = path.shape[0]
    if n < 2:
        return -1.0
    lim = max(r, stop)
    best = np.inf
    calls = 0
    steps = 0
    for i in range(n - 1):
        ax = path[i, 0]
        ay = path[i, 1]
        bx = path[i + 1, 0]
        by = path[i + 1, 1]
        dx = bx - ax
        dy = by - ay
        length = math.sqrt(dx * dx + dy * dy)
        calls += 1
        if 0.0 < length < min_len:
            _charge_path(tally, calls, steps, 0)
            return -1.0
        upper, k = _upper_clearance(dist, near_y, near_x, ax, ay, bx, by, 4.0 * h if length > 8.0 * h else h, lim)
        steps += k
        if upper < r:
            _charge_path(tally, calls, steps, 0)
            return -1.0
        if upper < best:
            best = upper
        if best < stop:
            _charge_path(tally, calls, steps, 0)
            return best
    cells = 0
    for i in range(n - 1):
        best, k, c = _closer_than(occ, dist, path[i, 0], path[i, 1], path[i + 1, 0], path[i + 1, 1], best, h, lim)
        steps += k
        cells += c
        if best < r:
            _charge_path(tally, calls, steps, cells)
            return -1.0
        if best < stop:
            _charge_path(tally, calls, steps, cells)
            return best
    _charge_path(tally, calls, steps, cells)
    return best


@njit(cache=True)
def length_and_smoothness(path):
    """``(Length, Smoothness)`` of a polyline: sum of segment lengths and the largest turning angle.

    Zero-length segments (consecutive duplicate points) are skipped, so ``[S, T]`` turns 0.
    """
    n = path.shape[0]
    total = 0.0
    worst = 0.0
    px = 0.0
    py = 0.0
    have_prev = False
    for i in range(n - 1):
        dx = path[i + 1, 0] - path[i, 0]
        dy = path[i + 1, 1] - path[i, 1]
        seg = math.sqrt(dx * dx + dy * dy)
        if seg == 0.0:
            continue
        total += seg
        if have_prev:
            c = (px * dx + py * dy) / (math.sqrt(px * px + py * py) * seg)
            if c > 1.0:
                c = 1.0
            elif c < -1.0:
                c = -1.0
            a = math.acos(c)
            if a > worst:
                worst = a
        px = dx
        py = dy
        have_prev = True
    return total, worst


@njit(cache=True)
def turn_angles(path):
    """Turning angle at every interior vertex (0 where a neighbouring segment has length 0)."""
    n = path.shape[0]
    out = np.zeros(max(n - 2, 0))
    for i in range(1, n - 1):
        ux = path[i, 0] - path[i - 1, 0]
        uy = path[i, 1] - path[i - 1, 1]
        vx = path[i + 1, 0] - path[i, 0]
        vy = path[i + 1, 1] - path[i, 1]
        nu = math.sqrt(ux * ux + uy * uy)
        nv = math.sqrt(vx * vx + vy * vy)
        if nu == 0.0 or nv == 0.0:
            continue
        c = (ux * vx + uy * vy) / (nu * nv)
        c = min(1.0, max(-1.0, c))
        out[i - 1] = math.acos(c)
    return out


@njit(cache=True)
def nearest_feature(geo, ax, ay, bx, by):
    """``(clearance, t, qx, qy)``: the closest obstacle feature ``q`` seen along a-b and where on the
    segment (``a + t*(b - a)``) the distance to it is smallest. Map coordinates."""
    _, dist, near_y, near_x, _, _, h, tally = geo
    rows, cols = dist.shape
    pax = ax + 1.0
    pay = ay + 1.0
    if not _inside(pax, pay, bx + 1.0, by + 1.0, rows, cols):
        return 0.0, 0.0, ax, ay
    dx = bx - ax
    dy = by - ay
    len2 = dx * dx + dy * dy
    n = _n_samples(math.sqrt(len2), h)
    tally[T_CALLS] += 1
    tally[T_STEPS] += n
    best2 = np.inf
    bqx = 0.0
    bqy = 0.0
    for i in range(n):
        t = 0.0 if n == 1 else i / (n - 1)
        sx = pax + t * dx
        sy = pay + t * dy
        if sx < 0.0 or sy < 0.0 or sx > cols - 1.0 or sy > rows - 1.0:
            continue
        i0 = min(int(sy), rows - 2)
        j0 = min(int(sx), cols - 2)
        for k in range(4):
            qy = float(near_y[i0 + (k >> 1), j0 + (k & 1)])
            qx = float(near_x[i0 + (k >> 1), j0 + (k & 1)])
            d2 = _seg_dist2(qx, qy, pax, pay, dx, dy, len2)
            if d2 < best2:
                best2 = d2
                bqx = qx
                bqy = qy
    if len2 == 0.0:
        tt = 0.0
    else:
        tt = min(1.0, max(0.0, ((bqx - pax) * dx + (bqy - pay) * dy) / len2))
    return math.sqrt(best2), tt, bqx - 1.0, bqy - 1.0


@njit(cache=True)
def has_zero_segment(path):
    """True when two consecutive points coincide."""
    for i in range(path.shape[0] - 1):
        if path[i, 0] == path[i + 1, 0] and path[i, 1] == path[i + 1, 1]:
            return True
    return False


@njit(cache=True)
def inner_centroid(path):
    """Mean of a polyline's inner vertices (both ends excluded); NaN when it has none."""
    n = path.shape[0]
    if n < 3:
        return math.nan, math.nan
    sx = 0.0
    sy = 0.0
    for i in range(1, n - 1):
        sx += path[i, 0]
        sy += path[i, 1]
    return sx / (n - 2), sy / (n - 2)


@njit(cache=True)
def path_stats(points, clear):
    """``(length, smoothness, mindis, has_zero_segment)`` of a path with known segment clearances."""
    length, smoothness = length_and_smoothness(points)
    mindis = np.inf
    for i in range(clear.shape[0]):
        if clear[i] < mindis:
            mindis = clear[i]
    return length, smoothness, mindis, has_zero_segment(points)
