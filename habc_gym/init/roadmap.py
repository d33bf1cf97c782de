"""A roadmap on the medial axis of free space, for cheap and varied scout restarts.

Not the paper's. The scout phase (Algorithm 7) replaces a stagnant path with fresh RRT* paths,
and on maps with doors and corridors one RRT* run costs thousands of iterations (several ms),
each time from scratch. :class:`RoadmapRestart` pays once per problem instead: it builds a
probabilistic roadmap whose nodes sit on the medial axis of the clearance field (the ridge
between obstacles, where doors and corridor centres are) and whose edges are exactly checked
segments, and then draws each restart path as the shortest start-goal path under randomly
perturbed edge lengths. A draw costs one Dijkstra search on a graph of one or two thousand nodes
(0.2-0.7 ms on the 500 x 500 maps) and every path it returns is feasible by construction.

Nodes: the start, the goal and, in every ``spacing`` x ``spacing`` bucket of the map, the medial
cell of largest clearance (``Problem.medial_cells``). Edges: node
pairs closer than ``radius`` whose segment is feasible; while the start and the goal lie in
different components (a start at the end of a thin curved channel, say), the smaller component is
bridged to another along the shortest 4-connected chain of feasible cells, thinned into exactly
checked segments. Noise: edge ``(i, j)`` of length ``L`` weighs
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
import weakref
from typing import Any

import numpy as np
from numba import njit
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from habc_gym.errors import InputError
from habc_gym.geometry.kernels import N_TALLY, T_ARCS, T_DRAWS, segment_check, segment_feasible
from habc_gym.geometry.model import checks_of
from habc_gym.init.rrt_star import RRTStar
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
def _grid_chain(free, seed, target):  # noqa: ANN001, ANN202
    """Shortest 4-connected chain of ``free`` cells from any ``seed`` cell to any ``target`` cell
    (breadth first), as ``(k, 2)`` rows/columns from the seed end; empty when there is none.

    A unit step between two cell centres that both clear ``r`` clears ``r`` all along (the nearest
    point of an axis-parallel unit segment to an obstacle centre on the lattice is an endpoint),
    so such a chain is feasible segment by segment."""
    h, w = free.shape
    came = np.full(h * w, -2, dtype=np.int64)
    queue = np.empty(h * w, dtype=np.int64)
    head = 0
    tail = 0
    for k in range(h * w):
        if seed.flat[k]:
            came[k] = -1
            queue[tail] = k
            tail += 1
    while head < tail:
        k = queue[head]
        head += 1
        if target.flat[k]:
            length = 1
            c = k
            while came[c] >= 0:
                c = came[c]
                length += 1
            out = np.empty((length, 2), dtype=np.int64)
            c = k
            for i in range(length - 1, -1, -1):
                out[i, 0] = c // w
                out[i, 1] = c % w
                c = came[c]
            return out
        r = k // w
        c = k % w
        for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            rr = r + dr
            cc = c + dc
            if 0 <= rr < h and 0 <= cc < w:
                q = rr * w + cc
                if came[q] == -2 and free[rr, cc]:
                    came[q] = k
                    queue[tail] = q
                    tail += 1
    return np.empty((0, 2), dtype=np.int64)


@njit(cache=True)
def _dijkstra(indptr, target, edge, weight, source, goal, pred, best, tally):  # noqa: ANN001, ANN202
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


class Roadmap:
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

    def __init__(self, problem: Problem, spacing: float, radius: float) -> None:
        if not (math.isfinite(spacing) and spacing > 0):
            raise InputError(f"roadmap spacing={spacing!r}: expected a number > 0 (px)")
        if not (math.isfinite(radius) and radius > 0):
            raise InputError(f"roadmap radius={radius!r}: expected a number > 0 (px)")
        self.start = problem.start
        self.goal = problem.goal
        self._geo = problem.geometry.private()
        self.tally = self._geo[7]
        self.xy = np.vstack([problem.start, problem.goal, self._medial_nodes(problem, spacing)])
        self.edges = self._edges(problem, radius)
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
        self.connected = self.shortest(self.lengths, self.tally) is not None
        del self._geo

    @property
    def checks(self) -> int:
        """What building the roadmap cost, in checks."""
        return checks_of(self.tally)

    @staticmethod
    def _medial_nodes(problem: Problem, spacing: float) -> np.ndarray:
        """One node per bucket: the medial cell of largest clearance (the first on ties)."""
        rows, cols = problem.medial_cells
        clear = problem.field.map_clearance[rows, cols]
        bucket = (rows // spacing).astype(np.int64) * (int(problem.grid.width // spacing) + 1) \
            + (cols // spacing).astype(np.int64)
        order = np.lexsort((-clear, bucket))
        first = np.ones(len(order), dtype=bool)
        first[1:] = bucket[order][1:] != bucket[order][:-1]
        pick = np.sort(order[first])
        nodes = np.column_stack([cols[pick], rows[pick]]).astype(np.float64)
        at_end = (nodes == problem.start).all(axis=1) | (nodes == problem.goal).all(axis=1)
        return nodes[~at_end]

    def _edges(self, problem: Problem, radius: float) -> np.ndarray:
        """Feasible node pairs within ``radius``; then, while the start and the goal lie in
        different components, the smaller of the two is bridged to another component (see
        :meth:`_bridge`), which may add nodes."""
        pairs = cKDTree(self.xy).query_pairs(radius, output_type="ndarray").astype(np.int64)
        pairs = pairs[self._feasible(problem, pairs)]
        for _ in range(len(self.xy)):
            labels = self._components(pairs, len(self.xy))
            if labels[0] == labels[1]:
                break
            small = labels[0] if (labels == labels[0]).sum() <= (labels == labels[1]).sum() else labels[1]
            extra = self._bridge(problem, labels == small, radius)
            if extra is None:
                break
            pairs = np.vstack([pairs, extra])
        return np.unique(pairs, axis=0) if len(pairs) else pairs.reshape(0, 2)

    def _bridge(self, problem: Problem, side: np.ndarray, radius: float) -> np.ndarray | None:
        """Join the component ``side`` (a node mask) to another one along the shortest 4-connected
        chain of feasible cells, thinned greedily into segments of at most ``radius`` that are
        exactly feasible; the chain's interior points become nodes. None when no chain exists."""
        h, w = problem.grid.height, problem.grid.width
        cells = np.clip(np.floor(self.xy + 0.5).astype(np.int64), 0, [w - 1, h - 1])
        seed = np.zeros((h, w), dtype=bool)
        seed[cells[side, 1], cells[side, 0]] = True
        target = np.zeros((h, w), dtype=bool)
        target[cells[~side, 1], cells[~side, 0]] = True
        target &= ~seed
        free = problem.field.map_clearance >= problem.min_clearance
        chain = _grid_chain(free | seed | target, seed, target)
        if len(chain) == 0:
            return None
        first = np.flatnonzero(side & (cells[:, 0] == chain[0, 1]) & (cells[:, 1] == chain[0, 0]))[0]
        last = np.flatnonzero(~side & (cells[:, 0] == chain[-1, 1]) & (cells[:, 1] == chain[-1, 0]))[0]
        points = np.vstack([self.xy[first], chain[1:-1, ::-1].astype(np.float64), self.xy[last]])
        ids = [first]
        at = 0
        new_nodes = []
        while at < len(points) - 1:
            nxt = at
            for j in range(at + 1, len(points)):
                if math.dist(points[at], points[j]) > radius:
                    break
                if segment_check(self._geo, *points[at], *points[j]) >= 0.0:
                    nxt = j
            if nxt == at:
                return None
            if nxt == len(points) - 1:
                ids.append(last)
            else:
                new_nodes.append(points[nxt])
                ids.append(len(self.xy) + len(new_nodes) - 1)
            at = nxt
        if new_nodes:
            self.xy = np.vstack([self.xy, new_nodes])
        return np.sort(np.array([ids[:-1], ids[1:]], dtype=np.int64).T, axis=1)

    @staticmethod
    def _components(pairs: np.ndarray, n: int) -> np.ndarray:
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        return connected_components(graph, directed=False)[1]

    def _feasible(self, problem: Problem, pairs: np.ndarray) -> np.ndarray:
        if len(pairs) == 0:
            return np.zeros(0, dtype=bool)
        return _feasible_pairs(self._geo, self.xy, np.ascontiguousarray(pairs))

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
        scale = np.exp(0.5 * noise * rng.standard_normal(len(self.xy)))
        return self.shortest(self.lengths * scale[self.edges[:, 0]] * scale[self.edges[:, 1]], tally)


#: problem -> {(spacing, radius): Roadmap}; entries go when their problem does.
_ROADMAPS: weakref.WeakKeyDictionary[Problem, dict[tuple[float, float], Roadmap]] = weakref.WeakKeyDictionary()


class RoadmapRestart(Configurable):
    """A restart path source for the scout phase: draws from the problem's :class:`Roadmap`,
    built on first use, or runs ``fallback`` (RRT*) when the roadmap does not join start and goal.

    Callable like :class:`RRTStar`: ``source(problem, rng) -> path or None``.

    Args:
        fallback: the RRT* configuration used where the roadmap cannot serve.
        **settings: ``spacing``, ``radius``, ``noise`` (``params``; keys ``roadmap_<name>``):
            the bucket size (px) of the node selection (None: half the RRT* step on the
            problem), the longest edge (px; None: 2.5 x ``spacing``) and the standard deviation
            of the log-normal edge noise (0: always the shortest path).
    """

    params = (
        Param("roadmap_spacing", 0.0, default=None, open_low=True, optional=True, attr="spacing",
              doc="bucket size (px) of the roadmap's node selection (null: half the RRT* step)"),
        Param("roadmap_radius", 0.0, default=None, open_low=True, optional=True, attr="radius",
              doc="longest roadmap edge in px (null: 2.5 x roadmap_spacing)"),
        Param("roadmap_noise", 0.0, default=0.5, attr="noise",
              doc="standard deviation of the log-normal edge noise of a roadmap draw (0: the shortest path)"),
    )
    spacing: float | None
    radius: float | None
    noise: float

    def __init__(self, fallback: RRTStar, **settings: Any) -> None:
        self.fallback = fallback
        self.configure(settings)
        self._paid: list[Roadmap] = []

    def roadmap(self, problem: Problem) -> Roadmap:
        """The roadmap of ``problem``, built once per problem and settings and shared by every
        source (an environment's episodes on one instance reuse it). Every source pays its
        building cost (:attr:`Roadmap.tally`) into the problem's tally once, on first use, whether
        it built the roadmap or found it built: a run's ``checks`` do not depend on which runs
        came before it on the same problem."""
        spacing = self.spacing if self.spacing is not None else 0.5 * self.fallback.step_for(problem)
        radius = self.radius if self.radius is not None else 2.5 * spacing
        built = _ROADMAPS.setdefault(problem, {})
        key = (float(spacing), float(radius))
        if key not in built:
            built[key] = Roadmap(problem, spacing, radius)
        roadmap = built[key]
        if not any(paid is roadmap for paid in self._paid):
            self._paid.append(roadmap)
            problem.geometry.tally[:] += roadmap.tally
        return roadmap

    def draw(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        """A roadmap path, or None when the roadmap does not join start and goal (no RRT*)."""
        roadmap = self.roadmap(problem)
        return roadmap.sample(rng, self.noise, problem.geometry.tally) if roadmap.connected else None

    def __call__(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        path = self.draw(problem, rng)
        return self.fallback(problem, rng) if path is None else path
