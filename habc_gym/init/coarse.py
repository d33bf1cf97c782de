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

import numpy as np
from numba import njit

from habc_gym.geometry.kernels import HALF_DIAG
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
def _block_chain(free, xs, ys, seed_cost, goal_cost, gx, gy):
    """The shortest chain of ``free`` blocks (A* over the centres ``(xs[col], ys[row])``, the
    Euclidean distance to ``(gx, gy)`` as the estimate) from a block of finite ``seed_cost`` to
    one of finite ``goal_cost``, both costs added at the ends: ``(k, 2)`` block rows and columns
    from the seed end, empty when none joins them. A diagonal step needs both side blocks free."""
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
            heapq.heappush(heap, (best[k] + math.hypot(xs[c] - gx, ys[r] - gy), best[k], np.int64(k)))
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
                    heapq.heappush(heap, (nd + math.hypot(xs[nc] - gx, ys[nr] - gy), nd, np.int64(q)))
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

    def route(self, margin: float = 0.0) -> np.ndarray | None:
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
        chain = _block_chain(free, self.xs, self.ys, seeds, ends, float(goal[0]), float(goal[1]))
        if len(chain) == 0:
            return None
        points = np.vstack([start, np.column_stack([self.xs[chain[:, 1]], self.ys[chain[:, 0]]]), goal])
        path = pull_taut(problem, points, need)
        path[0] = start
        path[-1] = goal
        if len(path) < 2 or (problem.path_clearances(path) < 0.0).any():  # a piece shorter than min_segment
            return None
        return path


def coarse_routes(problem: Problem, until: float | None = None,
                  margins: tuple[float, ...] = MARGINS, block: int | None = None) -> list[np.ndarray]:
    """Feasible start-goal polylines from the coarse grid (:class:`CoarseGrid`), one per margin
    it can serve, the widest first (a path equal to the one before is dropped): a wider margin
    gives a longer path of larger ``mindis``, and the search starts from all of them. Once
    ``until`` (a ``time.perf_counter()`` value) has passed with one path found, no further margin
    is tried. The straight segment alone when it is feasible; an empty list when the coarse grid
    does not join the start to the goal at any margin. Reads only the distance field, never
    ``Problem.sampling_cells``."""
    if problem.segment_check(problem.start, problem.goal) >= 0.0:
        return [np.array([problem.start, problem.goal], dtype=np.float64)]
    grid = CoarseGrid(problem, block)
    paths: list[np.ndarray] = []
    for margin in margins:
        if paths and until is not None and time.perf_counter() >= until:
            break
        path = grid.route(margin)
        if path is not None and not (paths and np.array_equal(path, paths[-1])):
            paths.append(path)
    return paths
