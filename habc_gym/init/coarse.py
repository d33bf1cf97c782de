"""A first path from a coarse grid: cheap on any map size, for a seconds budget on a large map.

RRT* samples over the start's component of free space and its medial axis
(``Problem.sampling_cells``, ``Problem.medial_cells``), and the roadmap picks its nodes there:
arrays over the whole grid, built once per problem, that on a 4000 x 4000 map cost about as much
as the distance field itself. :func:`coarse_route` needs only the field. It cuts the map into
``block`` x ``block`` blocks, conservatively: a block is free when every one of its cells'
centres clears ``min_clearance + 0.7071`` px, so that every point of the block clears
``min_clearance`` (a point is at most half a cell's diagonal from its cell's centre). The
shortest chain of free blocks joins the start to the goal (A* over block centres; a diagonal
step only between two free side blocks, so that every step lies inside free blocks), and is
pulled taut into exactly checked segments. Every path it returns is checked exactly before it
is returned. Narrow passages (a door or corridor narrower than a free block) defeat it: it then
returns None and the caller goes on as without it. Deterministic: no random numbers.
"""

from __future__ import annotations

import heapq
import math
import time
import weakref

import numpy as np
from numba import njit

from habc_gym.geometry.kernels import HALF_DIAG, segment_clears
from habc_gym.init._chain import unwind
from habc_gym.problem import Problem

#: The coarse grid of :func:`coarse_route` has about this many blocks (or fewer) on any map.
COARSE_BLOCKS = 250_000
#: The margins (px above ``min_clearance``) of the paths :func:`coarse_routes` draws.
MARGINS = (8.0, 4.0, 2.0, 0.0)
#: The start and the goal join the free block centres within this many blocks of their own.
REACH = 2


def block_size(height: int, width: int) -> int:
    """The block side (px) that cuts a ``height`` x ``width`` map into at most about
    :data:`COARSE_BLOCKS` blocks (at least 2)."""
    return max(2, math.ceil(math.sqrt(height * width / COARSE_BLOCKS)))


@njit(cache=True)
def block_clearance(clear, block):
    """``(ceil(H / block), ceil(W / block))``: the least ``clear`` of each block's cells (the edge
    blocks hold fewer). Block by block, each block's rows in turn (no division per cell)."""
    h, w = clear.shape
    bh = (h + block - 1) // block
    bw = (w + block - 1) // block
    out = np.empty((bh, bw))
    for br in range(bh):
        r0 = br * block
        r1 = min(r0 + block, h)
        for bc in range(bw):
            c0 = bc * block
            c1 = min(c0 + block, w)
            low = np.inf
            for r in range(r0, r1):
                for c in range(c0, c1):
                    v = clear[r, c]
                    if v < low:
                        low = v
            out[br, bc] = low
    return out


@njit(cache=True)
def _block_chain(free, xs, ys, seed_cost, goal_cost, gx, gy, weight=1.0):
    """The shortest chain of ``free`` blocks (A* over the centres ``(xs[col], ys[row])``, the
    Euclidean distance to ``(gx, gy)`` as the estimate) from a block of finite ``seed_cost`` to
    one of finite ``goal_cost``, both costs added at the ends: ``(k, 2)`` block rows and columns
    from the seed end, empty when none joins them. A diagonal step needs both side blocks free.
    With ``weight`` above 1 the estimate counts that many times (weighted A*: a chain at most
    ``weight`` times the shortest, found after far fewer blocks on a large open map)."""
    bh, bw = free.shape
    n = bh * bw
    best = np.full(n, np.inf)
    came = np.full(n, -1, dtype=np.int64)
    heap = [(0.0, 0.0, np.int64(0))]
    heap.pop()
    for k in range(n):
        if free.flat[k] and seed_cost.flat[k] < np.inf:
            best[k] = seed_cost.flat[k]
            r = k // bw
            c = k - r * bw
            heapq.heappush(heap, (best[k] + weight * math.hypot(xs[c] - gx, ys[r] - gy), best[k], np.int64(k)))
    goal_best = np.inf
    goal_from = np.int64(-1)
    while heap:
        f, d, k = heapq.heappop(heap)
        if f >= goal_best:
            break
        if d > best[k]:
            continue
        r = k // bw
        c = k - r * bw
        if goal_cost[r, c] < np.inf and d + goal_cost[r, c] < goal_best:
            goal_best = d + goal_cost[r, c]
            goal_from = k
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                if dr == 0 and dc == 0:
                    continue
                nr = r + dr
                nc = c + dc
                if nr < 0 or nr >= bh or nc < 0 or nc >= bw or not free[nr, nc]:
                    continue
                if dr != 0 and dc != 0 and not (free[r, nc] and free[nr, c]):
                    continue
                q = nr * bw + nc
                nd = d + math.hypot(xs[nc] - xs[c], ys[nr] - ys[r])
                if nd < best[q]:
                    best[q] = nd
                    came[q] = k
                    heapq.heappush(heap, (nd + weight * math.hypot(xs[nc] - gx, ys[nr] - gy), nd, np.int64(q)))
    if goal_from < 0:
        return np.empty((0, 2), dtype=np.int64)
    return unwind(came, goal_from, bw)


def _centres(n_cells: int, block: int) -> np.ndarray:
    """Centre coordinate (px) of each block along an axis of ``n_cells`` cells."""
    lo = np.arange(0, n_cells, block, dtype=np.float64)
    hi = np.minimum(lo + block, n_cells) - 1.0
    return 0.5 * (lo + hi)


def _end_costs(problem: Problem, point: np.ndarray, free: np.ndarray, xs: np.ndarray, ys: np.ndarray,
               block: int) -> np.ndarray:
    """Per block, the length of the exactly checked segment from ``point`` to the centre of each
    free block within :data:`REACH` blocks of the point's own (inf elsewhere)."""
    cost = np.full(free.shape, np.inf)
    row, col = problem.cell(point)
    br, bc = row // block, col // block
    for r in range(max(br - REACH, 0), min(br + REACH + 1, free.shape[0])):
        for c in range(max(bc - REACH, 0), min(bc + REACH + 1, free.shape[1])):
            centre = (float(xs[c]), float(ys[r]))
            if free[r, c] and problem.segment_feasible(point, centre):
                cost[r, c] = math.dist(point, centre)
    return cost


def pull_taut(problem: Problem, points: np.ndarray, need: float = 0.0) -> np.ndarray:
    """A polyline through some of ``points`` (first and last kept) whose every segment is
    exactly feasible and clears ``need`` (``Problem.segment_clears``), given that consecutive
    ``points`` are joined by such segments: from each
    kept point, the next is found by doubling the stride while the segment stays feasible, then
    halving back (``O(log n)`` segment checks per kept point, not the ``O(n)`` of the farthest)."""
    keep = [0]
    at = 0
    last = len(points) - 1
    while at < last:
        ok, step = at + 1, 1
        bad = None
        while ok < last:  # gallop: ok is feasible, try ok + step
            j = min(at + 2 * step, last)
            if not problem.segment_clears(points[at], points[j], need):
                bad = j
                break
            ok, step = j, 2 * step
        if bad is not None:
            while bad - ok > 1:  # ok feasible, bad not: halve
                mid = (ok + bad) // 2
                if problem.segment_clears(points[at], points[mid], need):
                    ok = mid
                else:
                    bad = mid
        keep.append(ok)
        at = ok
    return points[keep]


class CoarseGrid:
    """The coarse grid of one problem: its blocks' least clearance, computed once, from which
    :meth:`route` draws a path for any ``margin``.

    Args:
        problem: the planning problem (its distance field is read once, here).
        block: the block side in px (None: :func:`block_size`).
    """

    def __init__(self, problem: Problem, block: int | None = None) -> None:
        h, w = problem.grid.height, problem.grid.width
        self.problem = problem
        self.block = block_size(h, w) if block is None else int(block)
        self.clearance = block_clearance(problem.field.map_clearance, self.block)
        self.xs, self.ys = _centres(w, self.block), _centres(h, self.block)

    def joins(self, margin: float = 0.0) -> bool:
        """False when the blocks free at ``margin`` cannot join the start's block to the goal's
        (their 8-connected components differ: one pass over the blocks, no search)."""
        from habc_gym.geometry.distance import component_of

        free = np.ascontiguousarray(self.clearance >= self.problem.min_clearance + margin + HALF_DIAG)
        (sr, sc), (gr, gc) = (tuple(v // self.block for v in self.problem.cell(p))
                              for p in (self.problem.start, self.problem.goal))
        near = [(r, c) for r in range(max(sr - REACH, 0), min(sr + REACH + 1, free.shape[0]))
                for c in range(max(sc - REACH, 0), min(sc + REACH + 1, free.shape[1])) if free[r, c]]
        if not near:
            return False
        own = np.zeros(free.shape, dtype=bool)
        for r, c in near:
            if not own[r, c]:
                own |= component_of(free, r, c)
        return bool(own[max(gr - REACH, 0):gr + REACH + 1, max(gc - REACH, 0):gc + REACH + 1].any())

    def route(self, margin: float = 0.0, weight: float = 1.0) -> np.ndarray | None:
        """A feasible start-goal polyline through blocks every point of which clears
        ``min_clearance + margin``, pulled taut into segments that clear as much; None when the
        free blocks do not join the start to the goal (or, never for a consistent field, when
        the exact check of the result fails)."""
        problem = self.problem
        start, goal = problem.start, problem.goal
        need = problem.min_clearance + margin
        free = self.clearance >= need + HALF_DIAG
        seeds = _end_costs(problem, start, free, self.xs, self.ys, self.block)
        ends = _end_costs(problem, goal, free, self.xs, self.ys, self.block)
        if not (np.isfinite(seeds).any() and np.isfinite(ends).any()):
            return None
        chain = _block_chain(free, self.xs, self.ys, seeds, ends, float(goal[0]), float(goal[1]), float(weight))
        if len(chain) == 0:
            return None
        points = np.vstack([start, np.column_stack([self.xs[chain[:, 1]], self.ys[chain[:, 0]]]), goal])
        path = pull_taut(problem, points, need)
        path[0] = start
        path[-1] = goal
        if len(path) < 2 or (problem.path_clearances_capped(path) < 0.0).any():  # a piece shorter than min_segment
            return None
        return path


def coarse_routes(problem: Problem, until: float | None = None, deadline: float | None = None,
                  margins: tuple[float, ...] = MARGINS, block: int | None = None) -> list[np.ndarray]:
    """Feasible start-goal polylines from the coarse grid (:class:`CoarseGrid`), one per margin
    it can serve, the widest first (a path equal to the one before is dropped): a wider margin
    gives a longer path of larger ``mindis``, and the search starts from all of them. Once
    ``until`` (a ``time.perf_counter()`` value) has passed with one path found, no further margin
    is tried. A margin whose free blocks do not join the start's block to the goal's (one pass
    over the blocks) is skipped before any search. Where no margin joins them (a map dense with
    small obstacles, whose gaps are narrower than a block), finer grids are tried at margin 0,
    the block side shrinking by a quarter each time down to 2 px, then the cells themselves
    (:func:`level_route` at :func:`neck_level`, else at ``min_clearance``: corridors narrower than
    any block). On a map of :data:`LEVEL_CELLS` cells or more where no margin joins them, the
    route at the neck level comes before the finer grids (:func:`neck_route`: on a 4000 x 4000 map
    dense with small obstacles less than they cost, and the widest route). The straight segment
    alone when it is feasible; an empty list when nothing joins the start to the goal, or where
    ``deadline`` (a ``time.perf_counter()`` value) passed first (no grid or cell search starts
    after it; a cell search stops at it). The chains come from a
    weighted A* (:data:`FIRST_WEIGHT`: a first path in a few ms on a 4000 x 4000 map). Reads only
    the distance field, never ``Problem.sampling_cells``."""
    if problem.segment_clears(problem.start, problem.goal):
        return [np.array([problem.start, problem.goal], dtype=np.float64)]
    def late() -> bool:
        return deadline is not None and time.perf_counter() >= deadline

    grid = CoarseGrid(problem, block)
    paths: list[np.ndarray] = []
    for margin in margins:
        if (paths and until is not None and time.perf_counter() >= until) or late():
            break
        path = grid.route(margin, FIRST_WEIGHT) if grid.joins(margin) else None
        if path is not None and not (paths and np.array_equal(path, paths[-1])):
            paths.append(path)
    if not paths and block is None and problem.grid.height * problem.grid.width >= LEVEL_CELLS and not late():
        neck = neck_route(problem, deadline)  # the widest route: less than the finer grids cost here
        if neck is not None and neck[1] is not None:
            return [neck[1]]
    side = grid.block
    while not paths and side > 2 and not late():
        side = max(2, min(side - 1, (3 * side) // 4))
        finer = CoarseGrid(problem, side)
        path = finer.route(0.0, FIRST_WEIGHT) if finer.joins(0.0) else None
        if path is not None:
            paths.append(path)
    if not paths and not late():  # corridors narrower than any block (a maze): the cells, at the neck
        level = neck_level(problem, deadline)
        path = None if level is None else level_route(problem, level, FIRST_WEIGHT, deadline)
        if path is None and level is not None and level > problem.min_clearance:
            path = level_route(problem, problem.min_clearance, FIRST_WEIGHT, deadline)
        if path is not None:
            paths.append(path)
    return paths


# -- routes through the cells whose centres clear a level ------------------------------------------
#: Heap pops per call of the cell search (a few ms), so that the clock is read between calls.
POPS_PER_CALL = 200_000
#: The first room of :func:`level_route`'s heap arrays (doubled whenever full).
HEAP_START = 1 << 16
#: :func:`level_route` keeps its per-cell state in tiles of ``2**TILE_SHIFT`` x ``2**TILE_SHIFT``
#: cells, made when the search first opens one of their cells: a first route across a 4000 x 4000
#: map opens some 24 K cells in 133 tiles (2 MB), where arrays of the map's size had it touch
#: 80 MB of fresh pages (a first route took 0.02-0.1 s, most of it page faults).
TILE_SHIFT = 6
#: The first room of :func:`level_route`'s tile pools, in tiles (doubled whenever full).
TILES_START = 64
#: The estimate of :func:`level_route`'s search counts this many times the straight distance left:
#: a route at most that much longer than the shortest at its level, found after far fewer cells.
LEVEL_WEIGHT = 1.2
#: The coarse grids' chains (:func:`coarse_routes`) count theirs this many times: a first path as
#: soon as possible (on a 4000 x 4000 map dense with small obstacles 10 ms instead of 60).
FIRST_WEIGHT = 1.5


@njit(cache=True, inline="always")
def _heap_push(keys, cells, size, key, cell):
    """Push ``(key, cell)`` onto the binary min-heap held by ``keys[:size]``, ``cells[:size]``;
    returns the new size (the arrays must have room)."""
    i = size
    while i > 0:
        up = (i - 1) >> 1
        if keys[up] <= key:
            break
        keys[i] = keys[up]
        cells[i] = cells[up]
        i = up
    keys[i] = key
    cells[i] = cell
    return size + 1


@njit(cache=True, inline="always")
def _heap_pop(keys, cells, size):
    """The cell of least key of the heap ``keys[:size]``, ``cells[:size]`` (removed; size - 1 left)."""
    top = cells[0]
    size -= 1
    key = keys[size]
    cell = cells[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and keys[child + 1] < keys[child]:
            child += 1
        if keys[child] >= key:
            break
        keys[i] = keys[child]
        cells[i] = cells[child]
        i = child
    if size > 0:
        keys[i] = key
        cells[i] = cell
    return top


@njit(cache=True, inline="always")
def _tiles_across(width):
    """The number of tiles along a row of a map ``width`` cells wide (:data:`TILE_SHIFT`)."""
    return (width + (1 << TILE_SHIFT) - 1) >> TILE_SHIFT


@njit(cache=True, inline="always")
def _tile_at(tiles, r, c, tw):
    """The offset of cell ``(r, c)`` in the tile pools (-1: its tile is not made yet); ``tw`` is
    the number of tiles along a row."""
    slot = tiles[(r >> TILE_SHIFT) * tw + (c >> TILE_SHIFT)]
    if slot < 0:
        return -1
    mask = (1 << TILE_SHIFT) - 1
    return (np.int64(slot) << (2 * TILE_SHIFT)) + ((r & mask) << TILE_SHIFT) + (c & mask)


@njit(cache=True, inline="always")
def _tile_make(tiles, r, c, tw, state):
    """The offset of cell ``(r, c)`` in the tile pools, its tile made (the next free slot, counted
    in ``state[3]``) when it is not yet; the pools must have room."""
    at = _tile_at(tiles, r, c, tw)
    if at >= 0:
        return at
    tiles[(r >> TILE_SHIFT) * tw + (c >> TILE_SHIFT)] = np.int32(state[3])
    state[3] += 1
    return _tile_at(tiles, r, c, tw)


@njit(cache=True)
def _cell_search(geo, clear, level, weight, gx, gy, targets, target_cost, tiles, best, seen, keys, cells, state,
                 max_pops):
    """A slice of a weighted A* over the map cells whose centres clear ``level``: 8-connected, a
    diagonal step exactly checked (:func:`segment_clears` at ``level``), an axis step free (the
    nearest point of an axis-parallel unit segment to a lattice point is an end, so it clears what
    its two centres clear). A cell's state sits in tile pools (:data:`TILE_SHIFT`; ``tiles`` maps
    each tile of the map to its slot, -1 before the search opens a cell of it): ``seen`` is 0 for
    a cell not reached, else the step that reached it (``3 * (dr + 1) + (dc + 1) + 1``; 5 at a
    seed), plus 16 once it is expanded; ``best`` (float32) its distance. An expanded cell is never
    opened again (with ``weight`` above 1 the estimate is not consistent, and re-expanding cost
    ten times the search on an indoor map; the route stays within ``weight`` times the shortest),
    and the first goal-side cell expanded ends the search. The open cells wait in a binary heap on
    two arrays (``keys``, ``cells``: estimate and flat cell index, stale entries skipped when
    popped; heapq over numba's typed list, which a resumable search needs, cost a few
    microseconds a push). ``state`` is ``[goal distance, goal cell, heap size, tiles made]``.
    Returns 0 when ``max_pops`` pops were made, 1 when the goal side was reached, 2 when no cell is
    left, 3 when the heap arrays are full, 4 when the tile pools are (the caller grows them and
    calls again)."""
    hgt, wid = clear.shape
    tw = _tiles_across(wid)
    room = seen.shape[0] >> (2 * TILE_SHIFT)
    sq2 = math.sqrt(2.0)
    size = np.int64(state[2])
    pops = 0
    while size > 0:
        if pops >= max_pops or size + 8 > keys.shape[0] or state[3] + 3 > room:
            state[2] = size
            return 0 if pops >= max_pops else (3 if size + 8 > keys.shape[0] else 4)
        k = _heap_pop(keys, cells, size)
        size -= 1
        pops += 1
        r = k // wid
        c = k - r * wid
        at = _tile_at(tiles, r, c, tw)
        if seen[at] >= 16:
            continue
        seen[at] |= 16
        d = float(best[at])
        for t in range(targets.shape[0]):
            if targets[t] == k:  # the first goal-side cell expanded ends the search
                state[0] = d + target_cost[t]
                state[1] = k
                state[2] = size
                return 1
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                if dr == 0 and dc == 0:
                    continue
                nr = r + dr
                nc = c + dc
                if nr < 0 or nr >= hgt or nc < 0 or nc >= wid or clear[nr, nc] < level:
                    continue
                q = _tile_at(tiles, nr, nc, tw)
                mark = 0 if q < 0 else seen[q]
                nd = d + (sq2 if dr != 0 and dc != 0 else 1.0)
                if mark >= 16 or (mark != 0 and nd >= best[q]):
                    continue
                if dr != 0 and dc != 0 and not segment_clears(geo, float(c), float(r), float(nc), float(nr), level):
                    continue
                q = _tile_make(tiles, nr, nc, tw, state)
                seen[q] = 3 * (dr + 1) + (dc + 1) + 1
                best[q] = nd
                size = _heap_push(keys, cells, size, nd + weight * math.hypot(nc - gx, nr - gy), nr * wid + nc)
    state[2] = size
    return 2


@njit(cache=True)
def _seed_heap(keys, cells, state, seeds, seed_cost, tiles, best, seen, wid, weight, gx, gy):
    """Start :func:`_cell_search` from the ``seeds`` cells at distances ``seed_cost`` (the tile
    pools must have room for their tiles: at most four)."""
    tw = _tiles_across(wid)
    size = np.int64(state[2])
    for i in range(seeds.shape[0]):
        k = seeds[i]
        r = k // wid
        c = k - r * wid
        at = _tile_make(tiles, r, c, tw, state)
        best[at] = seed_cost[i]
        seen[at] = 5
        size = _heap_push(keys, cells, size, seed_cost[i] + weight * math.hypot(c - gx, r - gy), k)
    state[2] = size


@njit(cache=True, inline="always")
def _step_into(tiles, seen, k, wid, tw):
    """The step :func:`_cell_search` marked at flat cell ``k`` (``3 * (dr + 1) + (dc + 1)``; 4 at a
    seed)."""
    return (seen[_tile_at(tiles, k // wid, k % wid, tw)] & 15) - 1


@njit(cache=True)
def _unwind_steps(tiles, seen, end, wid):
    """The ``(row, col)`` cells from the search's seed to ``end``, seed first, following the steps
    :func:`_cell_search` marked in ``seen``."""
    tw = _tiles_across(wid)
    length = 1
    k = end
    code = _step_into(tiles, seen, k, wid, tw)
    while code != 4:
        k -= (code // 3 - 1) * wid + (code % 3 - 1)
        code = _step_into(tiles, seen, k, wid, tw)
        length += 1
    out = np.empty((length, 2), dtype=np.int64)
    k = end
    for i in range(length - 1, -1, -1):
        out[i, 0] = k // wid
        out[i, 1] = k - (k // wid) * wid
        code = _step_into(tiles, seen, k, wid, tw)
        if code != 4:
            k -= (code // 3 - 1) * wid + (code % 3 - 1)
    return out


def _ends(problem: Problem, point: np.ndarray, level: float) -> tuple[np.ndarray, np.ndarray]:
    """The cells around ``point`` whose centres clear ``level`` and which a segment clearing it
    joins to the point: their flat indices and those segments' lengths."""
    clear = problem.field.map_clearance
    h, w = clear.shape
    r0, c0 = problem.cell(point)
    cells, costs = [], []
    for r in range(max(r0 - 1, 0), min(r0 + 2, h)):
        for c in range(max(c0 - 1, 0), min(c0 + 2, w)):
            centre = (float(c), float(r))
            if clear[r, c] >= level and problem.segment_clears(point, centre, level):
                cells.append(r * w + c)
                costs.append(math.dist(point, centre))
    return np.array(cells, dtype=np.int64), np.array(costs, dtype=np.float64)


def level_route(problem: Problem, level: float, weight: float = LEVEL_WEIGHT,
                deadline: float | None = None) -> np.ndarray | None:
    """A feasible start-goal polyline clearing ``level`` (at least ``min_clearance``) through the
    cells whose centres clear it (:func:`level_chain`), pulled taut into exactly checked segments
    that clear it too; None when those cells do not join the two ends, or once ``deadline`` (a
    ``time.perf_counter()`` value) has passed. Deterministic (no random numbers)."""
    level = max(float(level), problem.min_clearance)
    found = level_chain(problem, level, weight, deadline)
    if found is None:
        return None
    points = np.vstack([problem.start, found[0][:, ::-1].astype(np.float64), problem.goal])
    path = pull_taut(problem, points, level)
    path[0], path[-1] = problem.start, problem.goal
    if len(path) < 2 or (problem.path_clearances_capped(path) < 0.0).any():  # a piece shorter than min_segment
        return None
    return path


def level_chain(problem: Problem, level: float, weight: float = LEVEL_WEIGHT,
                deadline: float | None = None) -> tuple[np.ndarray, float] | None:
    """The weighted A* of :func:`_cell_search` from the start's cells to the goal's through the
    cells whose centres clear ``level``: ``(cells, length)``, the ``(row, col)`` cells from the
    start's side to the goal's and the length from the start to the goal along them (float32
    sums); None when they do not join, or once ``deadline`` has passed."""
    clear = problem.field.map_clearance
    h, w = clear.shape
    seeds, seed_cost = _ends(problem, problem.start, level)
    targets, target_cost = _ends(problem, problem.goal, level)
    if len(seeds) == 0 or len(targets) == 0:
        return None
    # float32 distances (a route's length to 1e-3 is plenty for its choice) and one byte of state,
    # in tiles made where the search goes (:data:`TILE_SHIFT`): the pages a search touches on a
    # 16 M-cell map were the first call's dearest part
    side = 1 << TILE_SHIFT
    tiles = np.full(_tiles_across(h) * _tiles_across(w), -1, dtype=np.int32)
    room = max(TILES_START, 4)  # the seeds' cells span four tiles at most
    best = np.empty(room * side * side, dtype=np.float32)
    seen = np.zeros(room * side * side, dtype=np.uint8)
    keys, cells = np.empty(HEAP_START), np.empty(HEAP_START, dtype=np.int64)
    gx, gy = float(problem.goal[0]), float(problem.goal[1])
    state = np.array([np.inf, -1.0, 0.0, 0.0])
    _seed_heap(keys, cells, state, seeds, seed_cost, tiles, best, seen, w, float(weight), gx, gy)
    while True:
        if deadline is not None and time.perf_counter() >= deadline:
            return None
        status = _cell_search(problem.geometry.args, clear, level, float(weight), gx, gy, targets, target_cost,
                              tiles, best, seen, keys, cells, state, POPS_PER_CALL)
        if status == 3:  # the heap's arrays are full: twice as long, the entries kept
            keys, cells = np.concatenate([keys, np.empty_like(keys)]), np.concatenate([cells, np.empty_like(cells)])
        elif status == 4:  # the tile pools are full: twice as many tiles, those made kept
            best, seen = np.concatenate([best, np.empty_like(best)]), np.concatenate([seen, np.zeros_like(seen)])
        elif status != 0:
            break
    if state[1] < 0:
        return None
    return _unwind_steps(tiles, seen, int(state[1]), w), float(state[0])


def levels(problem: Problem) -> list[float]:
    """The clearances a cell centre can have between ``min_clearance`` and what the endpoints
    clear, highest first: square roots of sums of two squares (distances between lattice points),
    the only values the field holds."""
    low, high = problem.min_clearance, problem.end_clearance
    top = int(math.floor(high * high + 1e-9))
    bottom = max(int(math.ceil(low * low - 1e-9)), 0)
    squares = {a * a + b * b for a in range(int(math.isqrt(top)) + 1) for b in range(a, int(math.isqrt(top)) + 1)}
    out = sorted((math.sqrt(k) for k in squares if bottom <= k <= top), reverse=True)
    return [v for v in out if v >= low - 1e-12] or [low]


def neck_level(problem: Problem, deadline: float | None = None) -> float | None:
    """The highest of :func:`levels` at which the cells whose centres clear it join the start's
    cell to the goal's (8-connected: :func:`~habc_gym.geometry.distance.joins`), by bisection;
    None when even ``min_clearance`` does not, or once ``deadline`` has passed. Each test writes
    the same mask array (a large map's fresh pages cost as much as the test)."""
    from habc_gym.geometry.distance import joins as cells_join

    candidates = levels(problem)
    clear = problem.field.map_clearance
    (sr, sc), (gr, gc) = problem.cell(problem.start), problem.cell(problem.goal)
    mask = np.empty(clear.shape, dtype=bool)

    def joins(level: float) -> bool:
        return bool(cells_join(np.greater_equal(clear, level, out=mask), sr, sc, gr, gc))

    lo, hi = 0, len(candidates) - 1  # candidates[hi] is the lowest level
    if deadline is not None and time.perf_counter() >= deadline:
        return None
    if joins(candidates[lo]):  # often: what the endpoints clear (one pass over the grid)
        return candidates[lo]
    if not joins(candidates[hi]):
        return None
    while hi - lo > 1:  # candidates[hi] joins, candidates[lo] does not
        if deadline is not None and time.perf_counter() >= deadline:
            return None
        mid = (lo + hi) // 2
        if joins(candidates[mid]):
            hi = mid
        else:
            lo = mid
    return candidates[hi]


#: :class:`LevelRoutes` serves maps of this many cells or more (2000 x 2000).
LEVEL_CELLS = 4_000_000
#: The routes of :class:`LevelRoutes` are at least this factor of clearance apart (the shortest
#: route at a level just below the last one is most often the same corridor).
LEVEL_RATIO = 0.85


class LevelRoutes:
    """A seed source for large maps under a seconds budget: :func:`level_route` at the highest
    level the cells join start and goal at (:func:`neck_level`; one level lower where the exact
    diagonals do not follow the 8-connected test; the first path's route there, found with
    :data:`FIRST_WEIGHT`, and again with :data:`LEVEL_WEIGHT`, shorter), then at levels
    :data:`LEVEL_RATIO` below each other, each with room for two more such searches before
    ``deadline``, best route score first. On a map of
    :data:`LEVEL_CELLS` cells or more the medial-axis roadmap of the corridors costs more than the
    distance field (on a 4000 x 4000 map dense with small obstacles 1.3 s, where the field takes
    0.4 and a cell search at one level 0.1); on smaller maps the corridors (shorter routes that
    clear a little less) come first and are cheap. Serves only a ``time.perf_counter()`` deadline
    (a seconds budget): under the other budgets, and on smaller maps, it gives no paths, so their
    runs stay as they were.

    Args:
        count: at most this many routes (levels).
        min_cells: the least map size it serves.
    """

    def __init__(self, count: int = 3, min_cells: int = LEVEL_CELLS) -> None:
        self.count = int(count)  # levels, the neck's two routes counting as one
        self.min_cells = int(min_cells)

    def paths(self, problem: Problem, deadline: object) -> list[np.ndarray]:
        """Routes at the neck level and below (see the class docstring), best score first."""
        if not isinstance(deadline, float) or problem.grid.height * problem.grid.width < self.min_cells:
            return []
        neck = neck_route(problem, deadline)
        if neck is None:
            return []
        top, first, took = neck
        w = problem.weights
        found: list[tuple[float, np.ndarray]] = []
        below = math.inf  # the next route's level is at most this (a rung LEVEL_RATIO down)
        if first is not None:
            metrics = problem.exact_metrics(first)
            if metrics is not None:
                found.append((w.length * metrics.length + w.safety / metrics.mindis, first))
                below = LEVEL_RATIO * top
            # the neck's route again with the closer estimate (a shorter route at the same level)
            if LEVEL_WEIGHT < FIRST_WEIGHT and deadline - time.perf_counter() >= 2.0 * took:
                t0 = time.perf_counter()
                path = level_route(problem, top, deadline=deadline)
                took = max(took, time.perf_counter() - t0)
                metrics = None if path is None else problem.exact_metrics(path)
                if metrics is not None:
                    found.append((w.length * metrics.length + w.safety / metrics.mindis, path))
        for level in (v for v in levels(problem) if v < top - 1e-12):
            # another rung only with room for two more such searches: its own and the polish's
            if len(found) > self.count or (found and deadline - time.perf_counter() < 2.0 * took):
                break
            if level > below:
                continue
            t0 = time.perf_counter()
            path = level_route(problem, level, deadline=deadline)
            took = max(took, time.perf_counter() - t0)
            if path is None:
                continue
            metrics = problem.exact_metrics(path)
            if metrics is not None:
                found.append((w.length * metrics.length + w.safety / metrics.mindis, path))
                below = LEVEL_RATIO * level
        found.sort(key=lambda item: item[0])
        return [path for _, path in found]


#: problem -> (its neck level, the route there or None, the seconds they took); kept with the problem.
_NECKS: weakref.WeakKeyDictionary[Problem, tuple[float, np.ndarray | None, float]] = weakref.WeakKeyDictionary()


def neck_route(problem: Problem, deadline: float | None = None) -> tuple[float, np.ndarray | None, float] | None:
    """:func:`neck_level`, the route at it (:func:`level_route` with :data:`FIRST_WEIGHT`; at a
    lower level where the exact diagonals do not follow the 8-connected test) and the seconds they
    took, computed once per problem (the first path of a large map and the first of its level
    routes); None where no level joins start and goal, or where ``deadline`` passed first (then
    nothing is kept)."""
    if problem in _NECKS:
        return _NECKS[problem]
    t0 = time.perf_counter()
    top = neck_level(problem, deadline)
    if top is None:
        return None
    path = None
    for level in (v for v in levels(problem) if v <= top + 1e-12):
        path = level_route(problem, level, FIRST_WEIGHT, deadline)
        if path is not None:
            top = level
            break
        if deadline is not None and time.perf_counter() >= deadline:
            return None
    _NECKS[problem] = (top, path, time.perf_counter() - t0)
    return _NECKS[problem]

