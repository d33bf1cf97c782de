"""A roadmap on the medial axis of free space, for cheap and varied scout restarts.

Not the paper's. The scout phase (Algorithm 7) replaces a stagnant path with fresh RRT* paths,
and on maps with doors and corridors one RRT* run costs thousands of iterations (several ms),
each time from scratch. :class:`RoadmapRestart` pays once per problem instead: it builds a
probabilistic roadmap whose nodes sit on the medial axis of the clearance field (the ridge
between obstacles, where doors and corridor centres are) and whose edges are exactly checked
segments, and then draws each restart path as the shortest start-goal path under randomly
perturbed edge lengths. A draw costs one Dijkstra search on a graph of one or two thousand nodes
(far less than an RRT* run: the documentation's Performance page) and every path it returns is
feasible by construction.

Nodes: the start, the goal and, in every ``spacing`` x ``spacing`` bucket of the map, the medial
cell of largest clearance (``Problem.medial_cells``). Edges: node
pairs closer than ``radius`` whose segment is feasible; when the start and the goal lie in
different components (1 px gaps and corridors, a start at the end of a thin curved channel), the
shortest 8-connected chain of feasible cells between them, pulled taut into exactly checked
segments (:func:`grid_route`), joins them, and its vertices join the nodes around them.
Noise: edge ``(i, j)`` of length ``L`` weighs
``L * exp(noise * (z_i + z_j) / 2)`` with ``z`` one standard normal per node and draw (so whole
regions get dearer or cheaper together), from the caller's generator: the same seed draws the
same path.

When the roadmap does not join the start to the goal (a pocket no edge reaches, 1 px corridors)
every draw falls back to the given RRT* configuration, so the restart never fails where RRT* would
succeed.
"""

from __future__ import annotations

import heapq
import math
import time
import weakref
from collections.abc import Callable
from typing import Any

import numpy as np
from numba import njit
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from habc_gym.budget import affords
from habc_gym.errors import InputError
from habc_gym.geometry.kernels import N_TALLY, T_ARCS, T_DRAWS, segment_feasible
from habc_gym.geometry.model import checks_of
from habc_gym.init._chain import unwind
from habc_gym.operators.base import PathSource
from habc_gym.params import Configurable, Param
from habc_gym.problem import Problem


@njit(cache=True)
def _feasible_pairs(geo, xy, pairs):
    """Exact feasibility of the segment of each node pair."""
    out = np.zeros(pairs.shape[0], dtype=np.bool_)
    for k in range(pairs.shape[0]):
        i = pairs[k, 0]
        j = pairs[k, 1]
        out[k] = segment_feasible(geo, xy[i, 0], xy[i, 1], xy[j, 0], xy[j, 1])
    return out


@njit(cache=True)
def _bucket_best(rows, cols, clear, spacing, per_row, n_buckets):
    """Indices, ascending, of the cell of largest ``clear[row, col]`` in each ``spacing`` x
    ``spacing`` bucket (the first on ties)."""
    best = np.full(n_buckets, -1, dtype=np.int64)
    best_c = np.empty(n_buckets)
    for i in range(len(rows)):
        b = np.int64(rows[i] // spacing) * per_row + np.int64(cols[i] // spacing)
        c = clear[rows[i], cols[i]]
        if best[b] < 0 or c > best_c[b]:
            best[b] = i
            best_c[b] = c
    keep = np.zeros(len(rows), dtype=np.bool_)
    for b in range(n_buckets):
        if best[b] >= 0:
            keep[best[b]] = True
    return np.flatnonzero(keep)


@njit(cache=True, inline="always")
def _less(h, i, f, d, k):
    """Tuple order of heap entry ``i`` against ``(f, d, k)``: ``h[i] < (f, d, k)``."""
    if h[i, 0] != f:
        return h[i, 0] < f
    if h[i, 1] != d:
        return h[i, 1] < d
    return h[i, 2] < k


@njit(cache=True)
def _sift_down(h, start, pos):
    """CPython's ``heapq._siftdown`` on the ``(f, d, k)`` rows of ``h``."""
    f, d, k = h[pos, 0], h[pos, 1], h[pos, 2]
    while pos > start:
        parent = (pos - 1) >> 1
        if not (f < h[parent, 0] or (f == h[parent, 0] and (d < h[parent, 1] or (d == h[parent, 1]
                                                                                  and k < h[parent, 2])))):
            break
        h[pos, 0], h[pos, 1], h[pos, 2] = h[parent, 0], h[parent, 1], h[parent, 2]
        pos = parent
    h[pos, 0], h[pos, 1], h[pos, 2] = f, d, k


@njit(cache=True)
def _array_push(h, size, f, d, k):
    """``heapq.heappush`` onto the rows ``h[:size]``; the new size."""
    h[size, 0], h[size, 1], h[size, 2] = f, d, k
    _sift_down(h, 0, size)
    return size + 1


@njit(cache=True)
def _array_pop(h, size):
    """``heapq.heappop`` from the rows ``h[:size]`` (CPython's sift-up to a leaf, then down);
    the popped ``(f, d, k)``."""
    f, d, k = h[size - 1, 0], h[size - 1, 1], h[size - 1, 2]
    size -= 1
    if size == 0:
        return f, d, k
    rf, rd, rk = h[0, 0], h[0, 1], h[0, 2]
    h[0, 0], h[0, 1], h[0, 2] = f, d, k
    pos = 0
    child = 1
    while child < size:
        right = child + 1
        if right < size and not _less(h, child, h[right, 0], h[right, 1], h[right, 2]):
            child = right
        h[pos, 0], h[pos, 1], h[pos, 2] = h[child, 0], h[child, 1], h[child, 2]
        pos = child
        child = 2 * pos + 1
    h[pos, 0], h[pos, 1], h[pos, 2] = f, d, k
    _sift_down(h, 0, pos)
    return rf, rd, rk


@njit(cache=True)
def _grid_route_slice(geo, free, target, target_cost, tr_rows, tr_cols, best, came, h, state, max_pops):
    """At most ``max_pops`` heap pops of the search for the shortest 8-connected chain of ``free``
    cells (centres that clear ``r``) from a seed cell to a ``target`` cell: A* with the octile
    distance to the nearest target (``tr_rows``, ``tr_cols``), ``target_cost`` (per cell,
    ``(H, W)``) added on the step into a target cell. A unit step between two centres that both
    clear ``r`` clears ``r`` all along (the nearest point of an axis-parallel unit segment to an
    obstacle centre on the lattice is an endpoint), so only diagonal steps are checked, exactly.

    The open cells are ``(f, d, k)`` rows of ``h`` (its size in ``state[0]``), pushed and popped
    by ``heapq``'s algorithm, so ties go by ``d``, then by cell. The search's state (``best``,
    ``came``, ``h``) is kept between calls: slices of any size make the same pushes and pops, so
    the same chain. Returns the flat index of the target cell reached, -1 after ``max_pops`` pops,
    -2 when no cell is left, -3 when ``h`` is full (the caller grows it and calls again)."""
    hgt, wid = free.shape
    n_t = tr_rows.shape[0]
    sq2 = math.sqrt(2.0)
    size = state[0]
    pops = 0
    while size > 0:
        if pops >= max_pops or size + 8 > h.shape[0]:
            state[0] = size
            return -1 if pops >= max_pops else -3
        _, d, kf = _array_pop(h, size)
        size -= 1
        k = np.int64(kf)
        pops += 1
        if d > best[k]:
            continue
        rr = k // wid
        cc = k % wid
        if target[rr, cc]:
            state[0] = size
            return k
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                if dr == 0 and dc == 0:
                    continue
                nr = rr + dr
                nc = cc + dc
                if nr < 0 or nr >= hgt or nc < 0 or nc >= wid or not free[nr, nc]:
                    continue
                q = nr * wid + nc
                step = 1.0 if dr == 0 or dc == 0 else sq2
                nd = d + step + (target_cost[nr, nc] if target[nr, nc] else 0.0)
                if nd >= best[q]:
                    continue
                if step > 1.0 and not segment_feasible(geo, float(cc), float(rr), float(nc), float(nr)):
                    continue
                best[q] = nd
                came[q] = k
                est = np.inf
                for t in range(n_t):
                    dy = abs(tr_rows[t] - nr)
                    dx = abs(tr_cols[t] - nc)
                    est = min(est, max(dx, dy) + 0.41421356237309515 * min(dx, dy))
                size = _array_push(h, size, nd + est, nd, float(q))
    state[0] = size
    return -2


@njit(cache=True)
def _grid_route_start(seed, seed_cost, tr_rows, tr_cols, best, came, h, state):
    """Start :func:`_grid_route_slice`'s search: ``best``/``came`` reset and the ``seed`` cells
    (``seed_cost`` from the start, per cell, ``(H, W)``) pushed in index order. Returns -3 when
    ``h`` is too short for them, else 0."""
    wid = seed.shape[1]
    n_t = tr_rows.shape[0]
    best[:] = np.inf
    came[:] = -1
    size = state[0]
    for k in range(seed.size):
        if seed.flat[k]:
            best[k] = seed_cost.flat[k]
            rr = k // wid
            cc = k % wid
            est = np.inf
            for t in range(n_t):
                dy = abs(tr_rows[t] - rr)
                dx = abs(tr_cols[t] - cc)
                est = min(est, max(dx, dy) + 0.41421356237309515 * min(dx, dy))
            if size + 1 > h.shape[0]:
                return -3
            size = _array_push(h, size, best[k] + est, best[k], float(k))
    state[0] = size
    return 0


#: Under a deadline a roadmap is begun only with this many times the distance field's seconds left.
ROADMAP_FIELDS = 3.0


class RoadmapTimeout(Exception):
    """A roadmap (or its grid route) was not done by its deadline (a seconds budget's)."""


#: Under a deadline the grid route makes this many heap pops per call (about 6 ms on a maze of a
#: million cells): the clock is read between calls.
GRID_POPS_PER_CALL = 20_000
#: Under a deadline the roadmap checks this many node pairs per call.
PAIRS_PER_CALL = 20_000


def _search(geo, free, ends, deadline: float | None) -> np.ndarray:
    """The chain of :func:`_grid_route_slice`'s search between the ``ends`` (``(mask, cost)`` of
    the seed cells, then of the target cells), as ``(k, 2)`` rows/columns from the seed end; empty
    when there is none. Without a ``deadline`` in one call; with one a slice at a time (the same
    cells), :class:`RoadmapTimeout` once ``deadline`` (``time.perf_counter()``) passes."""
    (seed, seed_cost), (target, target_cost) = ends
    tr_rows, tr_cols = (a.astype(np.int64) for a in np.nonzero(target))
    n = free.size
    best, came = np.empty(n), np.empty(n, dtype=np.int64)
    heap, state = np.empty((max(int(seed.sum()) + 8, 1 << 14), 3)), np.zeros(1, dtype=np.int64)
    _grid_route_start(seed, seed_cost, tr_rows, tr_cols, best, came, heap, state)
    pops = np.iinfo(np.int64).max if deadline is None else GRID_POPS_PER_CALL
    while True:
        if deadline is not None and time.perf_counter() >= deadline:
            raise RoadmapTimeout
        end = _grid_route_slice(geo, free, target, target_cost, tr_rows, tr_cols, best, came, heap, state, pops)
        if end == -3:  # the heap rows are full: twice as many, the entries kept
            heap = np.concatenate([heap, np.empty_like(heap)])
        elif end == -2:
            return np.empty((0, 2), dtype=np.int64)
        elif end >= 0:
            return unwind(came, end, free.shape[1])


def grid_route(problem: Problem, deadline: float | None = None) -> np.ndarray | None:
    """A short feasible start-goal polyline that follows the cell centres clearing
    ``min_clearance`` (:func:`_grid_route_slice`), pulled taut: from each kept vertex, the farthest
    later vertex reachable by one exactly checked segment is the next. It hugs the obstacles
    (``mindis`` about ``min_clearance``) but passes where sampling cannot (1 px corridors, 1 px
    gaps) and is close to the shortest path; None when no chain of such cells joins the two ends.
    Deterministic (no random numbers). With a ``deadline`` (``time.perf_counter()``) the search
    runs a slice at a time (the same chain) and raises :class:`RoadmapTimeout` once it passes."""
    h, w = problem.grid.height, problem.grid.width
    free = np.ascontiguousarray(problem.field.map_clearance >= problem.min_clearance)
    ends = []
    for point in (problem.start, problem.goal):
        mask = np.zeros((h, w), dtype=bool)
        cost = np.zeros((h, w))
        r0, c0 = problem.cell(point)
        for r in range(max(r0 - 1, 0), min(r0 + 2, h)):
            for c in range(max(c0 - 1, 0), min(c0 + 2, w)):
                if free[r, c] and problem.segment_feasible(point, (float(c), float(r))):
                    mask[r, c] = True
                    cost[r, c] = math.dist(point, (c, r))
        if not mask.any():
            return None
        ends.append((mask, cost))
    cells = _search(problem.geometry.args, free, ends, deadline)
    if len(cells) == 0:
        return None
    points = np.vstack([problem.start, cells[:, ::-1].astype(np.float64), problem.goal])
    keep = [0]
    at = 0
    while at < len(points) - 1:
        if deadline is not None and time.perf_counter() >= deadline:
            raise RoadmapTimeout
        nxt = at + 1
        for j in range(at + 2, len(points)):
            if problem.segment_check(points[at], points[j]) < 0.0:
                break
            nxt = j
        keep.append(nxt)
        at = nxt
    path = points[keep]
    if (problem.path_clearances(path) < 0).any():  # a piece shorter than min_segment
        return None
    path[0] = problem.start
    path[-1] = problem.goal
    return path


@njit(cache=True)
def _dijkstra(indptr, target, edge, weight, source, goal, pred, best, tally):
    """Shortest path from ``source`` to ``goal`` (``heapq`` of ``(distance, node)``, lazy
    deletion); fills ``pred`` and returns True when ``goal`` is reached. Arc ``a`` (from the node
    whose ``indptr`` range holds it, to ``target[a]``) weighs ``weight[edge[a]]``. The arcs
    relaxed and the heap pops are added to the cost tally ``tally[T_ARCS]``."""
    best[:] = np.inf
    pred[:] = -1
    best[source] = 0.0
    heap = [(0.0, source)]
    while heap:
        d, v = heapq.heappop(heap)
        tally[T_ARCS] += 1
        if d > best[v]:
            continue  # a stale entry
        if v == goal:
            return True
        tally[T_ARCS] += indptr[v + 1] - indptr[v]
        for a in range(indptr[v], indptr[v + 1]):
            w = target[a]
            nd = d + weight[edge[a]]
            if nd < best[w]:
                best[w] = nd
                pred[w] = v
                heapq.heappush(heap, (nd, w))
    return False


class Graph:
    """Nodes joined by undirected edges, searched by Dijkstra: the roadmap's, or the roadmap with
    more edges (:mod:`habc_gym.init.corridor`).

    Attributes:
        xy: float64 ``(n, 2)`` node positions; node 0 is the start, node 1 the goal.
        start, goal: the problem's endpoints (the graph keeps no reference to the problem).
        edges: int64 ``(m, 2)`` node pairs joined by a feasible segment.
        lengths: float64 ``(m,)`` their lengths (px).
    """

    def __init__(self, xy: np.ndarray, edges: np.ndarray, start: np.ndarray, goal: np.ndarray) -> None:
        self.xy = xy
        self.edges = edges
        self.start = start
        self.goal = goal
        self.lengths = np.hypot(*(self.xy[self.edges[:, 0]] - self.xy[self.edges[:, 1]]).T)
        n = len(self.xy)
        # both directions of every edge, grouped by tail (CSR)
        tails = np.concatenate([self.edges[:, 0], self.edges[:, 1]])
        order = np.argsort(tails, kind="stable")
        self._target = np.concatenate([self.edges[:, 1], self.edges[:, 0]])[order]
        self._edge = np.concatenate([np.arange(len(self.edges))] * 2)[order]
        self._indptr = np.searchsorted(tails[order], np.arange(n + 1)).astype(np.int64)
        self._pred = np.empty(n, dtype=np.int64)
        self._best = np.empty(n)

    def shortest(self, weights: np.ndarray, tally: np.ndarray | None = None) -> np.ndarray | None:
        """The start-goal path of least total ``weights`` (one per edge), or None if there is none;
        its cost goes to ``tally`` (a geometry argument's cost tally) when given."""
        if tally is None:
            tally = np.zeros(N_TALLY, dtype=np.int64)
        tally[T_DRAWS] += 1
        if not _dijkstra(self._indptr, self._target, self._edge, np.ascontiguousarray(weights, dtype=np.float64),
                         0, 1, self._pred, self._best, tally):
            return None
        chain = [1]
        while chain[-1] != 0:
            chain.append(int(self._pred[chain[-1]]))
        path = self.xy[chain[::-1]].copy()
        path[0] = self.start
        path[-1] = self.goal
        return path

    def sample(self, rng: np.random.Generator, noise: float, tally: np.ndarray | None = None) -> np.ndarray | None:
        """One random start-goal path: the shortest under edge lengths scaled by
        ``exp(noise * (z_i + z_j) / 2)``, with ``z`` one standard normal per node (its cost goes
        to ``tally`` when given)."""
        return self.shortest(self.noisy(rng, noise), tally)

    def noisy(self, rng: np.random.Generator, noise: float) -> np.ndarray:
        """Edge lengths scaled as :meth:`sample` scales them (one normal per node from ``rng``)."""
        scale = np.exp(0.5 * noise * rng.standard_normal(len(self.xy)))
        return self.lengths * scale[self.edges[:, 0]] * scale[self.edges[:, 1]]


class Roadmap(Graph):
    """The medial-axis roadmap of one problem (see the module docstring).

    Attributes:
        xy: float64 ``(n, 2)`` node positions; node 0 is the start, node 1 the goal.
        start, goal: the problem's endpoints (the roadmap keeps no reference to the problem).
        edges: int64 ``(m, 2)`` node pairs joined by a feasible segment.
        lengths: float64 ``(m,)`` their lengths (px).
        connected: True when some chain of edges joins the start to the goal.
        tally: the cost tally of building it (its own, not the problem's: the roadmap is shared
            by every run on the problem, and :class:`RoadmapRestart` charges it to each).
    """

    def __init__(self, problem: Problem, spacing: float, radius: float, deadline: float | None = None) -> None:
        if not (math.isfinite(spacing) and spacing > 0):
            raise InputError(f"roadmap spacing={spacing!r}: expected a number > 0 (px)")
        if not (math.isfinite(radius) and radius > 0):
            raise InputError(f"roadmap radius={radius!r}: expected a number > 0 (px)")
        self._geo = problem.geometry.private()
        self._deadline = deadline
        self.tally = self._geo[7]
        self.xy = np.vstack([problem.start, problem.goal, self._medial_nodes(problem, spacing)])
        edges = self._edges(problem, radius)  # may add nodes
        super().__init__(self.xy, edges, problem.start, problem.goal)
        self.connected = self.shortest(self.lengths, self.tally) is not None
        del self._geo, self._deadline

    @property
    def checks(self) -> int:
        """What building the roadmap cost, in checks."""
        return checks_of(self.tally)

    @staticmethod
    def _medial_nodes(problem: Problem, spacing: float) -> np.ndarray:
        """One node per bucket: the medial cell of largest clearance (the first on ties)."""
        rows, cols = problem.medial_cells
        per_row = int(problem.grid.width // spacing) + 1
        n_buckets = (int(problem.grid.height // spacing) + 1) * per_row
        pick = _bucket_best(rows, cols, problem.field.map_clearance, float(spacing), per_row, n_buckets)
        nodes = np.column_stack([cols[pick], rows[pick]]).astype(np.float64)
        at_end = (nodes == problem.start).all(axis=1) | (nodes == problem.goal).all(axis=1)
        return nodes[~at_end]

    def _edges(self, problem: Problem, radius: float) -> np.ndarray:
        """Feasible node pairs within ``radius``; then, when the start and the goal lie in
        different components, the pulled grid route between them (:func:`grid_route`) is added:
        its vertices become nodes, joined in turn and to every node within ``radius`` that a
        feasible segment reaches."""
        pairs = cKDTree(self.xy).query_pairs(radius, output_type="ndarray").astype(np.int64)
        pairs = pairs[self._feasible(problem, pairs)]
        labels = self._components(pairs, len(self.xy))
        if labels[0] != labels[1]:
            with problem.geometry.charging(self.tally):  # the roadmap's own cost, charged to each user
                route = grid_route(problem, self._deadline)
            if route is not None:
                pairs = np.vstack([pairs, self._add_route(problem, route, radius)])
        return np.unique(pairs, axis=0) if len(pairs) else pairs.reshape(0, 2)

    def _add_route(self, problem: Problem, route: np.ndarray, radius: float) -> np.ndarray:
        """Add the interior vertices of a feasible start-goal polyline as nodes; return the new
        edges: the route's segments, and its new nodes' feasible pairs within ``radius``."""
        n = len(self.xy)
        inner = route[1:-1]
        self.xy = np.vstack([self.xy, inner])
        ids = np.concatenate([[0], np.arange(n, n + len(inner)), [1]]).astype(np.int64)
        chain = np.sort(np.column_stack([ids[:-1], ids[1:]]), axis=1)
        if len(inner) == 0:
            return chain
        near = cKDTree(self.xy[:n]).query_ball_point(inner, radius)
        extra = np.array([(j, n + i) for i, js in enumerate(near) for j in js], dtype=np.int64).reshape(-1, 2)
        extra = extra[self._feasible(problem, extra)]
        return np.vstack([chain, extra])

    @staticmethod
    def _components(pairs: np.ndarray, n: int) -> np.ndarray:
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        return connected_components(graph, directed=False)[1]

    def _feasible(self, problem: Problem, pairs: np.ndarray) -> np.ndarray:
        if len(pairs) == 0:
            return np.zeros(0, dtype=bool)
        pairs = np.ascontiguousarray(pairs)
        if self._deadline is None:
            return _feasible_pairs(self._geo, self.xy, pairs)
        out = []
        for k in range(0, len(pairs), PAIRS_PER_CALL):  # the same verdicts, the clock read between slices
            if time.perf_counter() >= self._deadline:
                raise RoadmapTimeout
            out.append(_feasible_pairs(self._geo, self.xy, pairs[k:k + PAIRS_PER_CALL]))
        return np.concatenate(out)


def unfinished(problem: Problem) -> Roadmap:
    """A roadmap of the start and the goal alone, joining nothing (what a source has when its
    deadline cut the building short)."""
    graph = Roadmap.__new__(Roadmap)
    Graph.__init__(graph, np.vstack([problem.start, problem.goal]), np.empty((0, 2), dtype=np.int64),
                   problem.start, problem.goal)
    graph.connected = False
    graph.tally = np.zeros(N_TALLY, dtype=np.int64)
    return graph


#: problem -> {(spacing, radius): Roadmap}; entries go when their problem does.
_ROADMAPS: weakref.WeakKeyDictionary[Problem, dict[tuple[float, float], Roadmap]] = weakref.WeakKeyDictionary()


class RoadmapRestart(Configurable):
    """A restart path source for the scout phase: draws from the problem's :class:`Roadmap`,
    built on first use, or runs ``fallback`` (RRT*) when the roadmap does not join start and goal.

    Callable like :class:`~habc_gym.init.rrt_star.RRTStar`: ``source(problem, rng) -> path or None``.

    Args:
        fallback: the RRT* runs used where the roadmap cannot serve (anything with RRT*'s call
            and ``step_for``: an :class:`~habc_gym.init.rrt_star.RRTStar`, an
            :class:`~habc_gym.init.sources.RRTRuns`).
        deadline: a seconds budget's search deadline (``time.perf_counter()``; None: none):
            before it, draws only when the roadmap is built or affordable (:meth:`affordable`).
        **settings: ``roadmap_spacing``, ``roadmap_radius``, ``roadmap_noise`` (``params``):
            the bucket size (px) of the node selection (None: half the RRT* step on the
            problem), the longest edge (px; None: 2.5 x ``roadmap_spacing``) and the standard deviation
            of the log-normal edge noise (0: always the shortest path).
    """

    params = (
        Param("roadmap_spacing", 0.0, default=None, open_low=True, optional=True,
              doc="bucket size (px) of the roadmap's node selection (null: half the RRT* step)"),
        Param("roadmap_radius", 0.0, default=None, open_low=True, optional=True,
              doc="longest roadmap edge in px (null: 2.5 x roadmap_spacing)"),
        Param("roadmap_noise", 0.0, default=0.5,
              doc="standard deviation of the log-normal edge noise of a roadmap draw (0: the shortest path)"),
    )
    roadmap_spacing: float | None
    roadmap_radius: float | None
    roadmap_noise: float

    def __init__(self, fallback: PathSource, *, deadline: float | None = None, **settings: Any) -> None:
        self.fallback = fallback
        self.deadline = deadline
        self.configure(settings)
        self._paid: set[tuple[int, float, float]] = set()  # (problem, spacing, radius) already charged
        self._late: dict[tuple[int, float, float], Roadmap] = {}  # roadmaps the deadline cut: none here

    def key(self, problem: Problem) -> tuple[float, float]:
        """The roadmap's ``(spacing, radius)`` on ``problem``: what its per-problem roadmap is built and cached by."""
        spacing = self.roadmap_spacing if self.roadmap_spacing is not None else 0.5 * self.fallback.step_for(problem)
        radius = self.roadmap_radius if self.roadmap_radius is not None else 2.5 * spacing
        return float(spacing), float(radius)

    def built(self, problem: Problem) -> bool:
        """True when the roadmap of ``problem`` with these settings exists (a draw then costs
        one Dijkstra search, not the roadmap's construction)."""
        return self.key(problem) in _ROADMAPS.get(problem, {})

    def affordable(self, problem: Problem) -> bool:
        """True when a draw may run: without a deadline, once the roadmap is built, or while more
        time is left before the deadline than :data:`ROADMAP_FIELDS` times what the problem's
        distance field took (:func:`~habc_gym.budget.affords`: the medial axis, its cells, the
        node selection and the pair checks are each a pass over the grid or more); else a draw
        returns None (a restart then keeps its path; the initial population repeats its paths)."""
        return (self.deadline is None or self.built(problem)
                or affords(self.deadline, ROADMAP_FIELDS * problem.field_seconds))

    def roadmap(self, problem: Problem, deadline: object = None) -> Roadmap:
        """The roadmap of ``problem``, built once per problem and settings and shared by every
        source (an environment's episodes on one instance reuse it). Every source pays its
        building cost (:attr:`Roadmap.tally`) into the problem's tally once, on first use, whether
        it built the roadmap or found it built: a run's ``checks`` do not depend on which runs
        came before it on the same problem. Under a deadline (a seconds budget) the building
        stops there (:class:`RoadmapTimeout`): this source then has a roadmap that joins nothing
        (:func:`unfinished`; its draws fall back to RRT*, the corridors find none), and nothing is
        kept for other runs. ``deadline``: an earlier time (a ``time.perf_counter()`` value) by
        which this building must end (the seed sources' own, under a seconds budget; other kinds
        of deadline are ignored here)."""
        key = self.key(problem)
        built = _ROADMAPS.setdefault(problem, {})
        if key not in built:
            if (id(problem), *key) in self._late:
                return self._late[(id(problem), *key)]
            until = self.deadline
            if isinstance(deadline, float) and until is not None:
                until = min(until, deadline)
            try:
                built[key] = Roadmap(problem, *key, deadline=until)
            except RoadmapTimeout:  # not done by the deadline: none for this run (nothing is kept for others)
                self._late[(id(problem), *key)] = unfinished(problem)
                return self._late[(id(problem), *key)]
        roadmap = built[key]
        # keyed by value, not by the Roadmap object: a deep copy of this source (the env's paired
        # reference run forks the planner) then knows what it has paid without copying roadmaps
        paid = (id(problem), *key)
        if paid not in self._paid:
            self._paid.add(paid)
            problem.geometry.tally[:] += roadmap.tally
        return roadmap

    def draw(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        """A roadmap path, or None when the roadmap does not join start and goal (no RRT*)."""
        roadmap = self.roadmap(problem)
        return roadmap.sample(rng, self.roadmap_noise, problem.geometry.tally) if roadmap.connected else None

    def seeds(self) -> Callable[[Problem, np.random.Generator], np.ndarray | None]:
        """A path source for an initial population: its first call returns the roadmap's shortest
        path (no noise), later calls :meth:`draw` (varied paths); None when the roadmap does not
        join start and goal."""
        first = [True]

        def source(problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
            if not self.affordable(problem):
                return None
            if first[0]:
                first[0] = False
                roadmap = self.roadmap(problem)
                return roadmap.shortest(roadmap.lengths) if roadmap.connected else None
            return self.draw(problem, rng)

        return source

    def __call__(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        if not self.affordable(problem):
            return None
        path = self.draw(problem, rng)
        return self.fallback(problem, rng) if path is None else path
