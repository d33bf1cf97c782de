"""Corridors: the start-goal routes the objective wants, chosen before the search starts.

Not the paper's. The safety term ``w2 / mindis`` dominates ``f`` on maps whose endpoints are well
clear of the walls, and ``mindis`` is set by the narrowest place of the corridor a path takes: the
search refines the corridor of its initial paths but rarely moves a whole path into another one.
:class:`CorridorSource` chooses corridors first, from the trade-off between clearance and length:

1. **Ladder.** On the problem's medial-axis roadmap (:class:`~habc_gym.init.roadmap.Roadmap`, built
   once per problem), every edge gets the clearance of its cell centres sampled every half pixel
   (an estimate: the exact check comes later). For each level ``C`` of a ladder from the endpoints'
   clearance down to ``min_clearance`` (geometric, ``levels`` rungs) the shortest roadmap route
   over the edges clearing ``C`` is one Dijkstra search on a graph of a few thousand nodes. A
   route is scored ``w1 * length + w2 / bottleneck``; equal routes are dropped.
2. **Centring and pulling taut.** Routes in the same corridor as a better one (every point of
   one within a few px of the other) are dropped, so the set holds different corridors. The best
   two are resampled and pushed away from the obstacles until their smallest clearance stops
   rising (as the polish does, :func:`~habc_gym.operators.polish.raise_clearance`); every kept
   route is then pulled taut keeping its exact clearance (:func:`~habc_gym.init.coarse.pull_taut`):
   a few vertices each, exactly checked, ``mindis`` known, ranked by ``w1 * length + w2 / mindis``.
3. **Alternatives.** The best route's edges are made dearer and the search is repeated at its
   level, which finds the next corridor around the obstacles the first one passes.

The planner seeds its initial population with the first ``seeds`` corridors (RRT* adds the rest)
and polishes the best of them at once, so a good polished path exists early under any budget;
restarts may draw from the same corridors (:meth:`CorridorSource.__call__`: a noisy roadmap route
over the edges that clear a corridor's level). No random numbers are drawn by the ladder: the same
problem gives the same corridors.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from habc_gym.budget import Deadline, passed
from habc_gym.geometry.kernels import HALF_DIAG, length_and_smoothness
from habc_gym.init.coarse import pull_taut
from habc_gym.init.population import QUICK_CELLS
from habc_gym.init.roadmap import Graph, Roadmap, RoadmapRestart, _feasible_pairs
from habc_gym.operators.polish import raise_clearance, resample
from habc_gym.params import Configurable, Param
from habc_gym.problem import Problem

#: Rungs of the ladder are this factor apart (a 5 % step in the safety term).
LADDER_RATIO = 0.95
#: Two corridors are the same when every point of one lies within this many px of the other
#: (plus half the smaller ``mindis``).
SAME_CORRIDOR = 3.0
#: The first this many distinct routes are centred before they are pulled taut (the push that
#: raises their clearance is the dearest step; the rest are ranked by their own clearance):
#: resampled every CENTRE_SPACING px, at most CENTRE_ATTEMPTS pushes.
CENTRED, CENTRE_SPACING, CENTRE_ATTEMPTS = 2, 3.0, 30
#: The start and the goal are joined to the roadmap's nodes within this many times their clearance.
ENDPOINT_REACH = 3.0
#: An alternative corridor's edges are made this many times dearer per earlier corridor using them.
DETOUR_PENALTY = 4.0


@njit(cache=True)
def _edge_levels(clear, xy, edges):
    """Estimated clearance of each roadmap edge: the least cell-centre clearance at its points
    sampled every half pixel (nearest cell)."""
    h, w = clear.shape
    out = np.empty(edges.shape[0])
    for k in range(edges.shape[0]):
        ax, ay = xy[edges[k, 0], 0], xy[edges[k, 0], 1]
        bx, by = xy[edges[k, 1], 0], xy[edges[k, 1], 1]
        n = int(math.ceil(2.0 * math.hypot(bx - ax, by - ay))) + 1
        low = np.inf
        for i in range(n + 1):
            t = i / n
            c = min(max(int(math.floor(ax + t * (bx - ax) + 0.5)), 0), w - 1)
            r = min(max(int(math.floor(ay + t * (by - ay) + 0.5)), 0), h - 1)
            v = clear[r, c]
            if v < low:
                low = v
        out[k] = low
    return out


@dataclass(frozen=True)
class Corridor:
    """One corridor: a taut feasible start-goal polyline, its exact ``mindis`` and length, the
    ladder level whose roadmap route it came from, and ``f`` less the smoothness term."""

    path: np.ndarray
    mindis: float
    length: float
    level: float
    score: float


class Corridors:
    """The corridors of one problem (see the module docstring), best first.

    Args:
        problem: the planning problem.
        roadmap: its medial-axis roadmap (connected).
        levels: rungs of the ladder.
        keep: at most this many corridors are centred and kept.
        deadline: a :data:`~habc_gym.budget.Deadline` after which no further corridor is centred
            (the first always is); None: never look at the clock.
    """

    def __init__(self, problem: Problem, roadmap: Roadmap, levels: int, keep: int,
                 deadline: Deadline = None) -> None:
        self.roadmap = roadmap = with_endpoints(problem, roadmap)
        self.edge_levels = _edge_levels(problem.field.map_clearance, roadmap.xy, roadmap.edges)
        cap = min(problem.clearance(problem.start), problem.clearance(problem.goal))
        w = problem.weights
        routes: list[tuple[float, float, np.ndarray]] = []  # (score, level, path)
        seen: set[bytes] = set()
        for level in self.ladder(cap, problem.min_clearance, levels):
            usable = self.usable(level, problem.min_clearance)
            path = roadmap.shortest(np.where(usable, roadmap.lengths, np.inf), problem.geometry.tally)
            if path is None:
                continue
            key = path.tobytes()
            if key in seen:
                continue
            seen.add(key)
            length, _ = length_and_smoothness(path)
            routes.append((w.length * length + w.safety / max(level, problem.min_clearance), level, path))
        routes.sort(key=lambda r: r[0])
        # distinct raw routes first (cheap), then centre and pull taut the survivors in order
        raw: list[tuple[np.ndarray, float]] = []
        for _, level, path in routes:
            if len(raw) >= keep:
                break
            if not any(_same(path, old, SAME_CORRIDOR + 0.5 * min(level, lv)) for old, lv in raw):
                raw.append((path, level))
        if raw and len(raw) < keep:
            raw += self._detours(problem, raw, keep)
        self.corridors: list[Corridor] = []
        for k, (path, level) in enumerate(raw):
            if self.corridors and passed(deadline):
                break
            self._add(problem, path, level, centre=k < CENTRED, deadline=deadline)
        self.corridors.sort(key=lambda c: c.score)

    def usable(self, level: float, low: float) -> np.ndarray:
        """The edges a route of ``level`` may take: those whose estimate is at least ``level`` less
        half a cell's diagonal (a point clears at most that much more than its cell's centre); at
        the last rung (``level <= low``, the minimum clearance) every edge, each being exactly
        feasible whatever its estimate."""
        if level <= low:
            return np.ones(len(self.edge_levels), dtype=bool)
        return self.edge_levels >= level - HALF_DIAG

    @staticmethod
    def ladder(cap: float, low: float, levels: int) -> list[float]:
        """The ladder's ``levels`` levels, from ``cap`` down to ``low`` (last), geometric: rungs
        :data:`LADDER_RATIO` apart, or further apart where that many rungs could not reach ``low``."""
        if levels <= 1 or cap <= low:
            return [low]
        ratio = min(LADDER_RATIO, (low / cap) ** (1.0 / (levels - 1)))
        out = [cap * ratio ** k for k in range(levels - 1)]
        return [v for v in out if v > low] + [low]

    def _add(self, problem: Problem, route: np.ndarray, level: float, centre: bool = False,
             deadline: Deadline = None) -> bool:
        """Pull ``route`` taut keeping its exact clearance (first, with ``centre``, pushed away from
        the obstacles until that clearance stops rising, up to ``deadline``); keep it unless a kept
        corridor is the same. True when kept."""
        pts = resample(route, CENTRE_SPACING)
        clear = problem.path_clearances_capped(pts)
        if len(clear) == 0 or clear.min() < 0:  # a route grazing at exactly min_clearance: the
            pts = route                           # resampled points, a rounding off it, may not be
            clear = problem.path_clearances_capped(pts)
            if len(clear) == 0 or clear.min() < 0:
                return False
        if centre:
            pts, clear = raise_clearance(problem, pts, first=0.3, tol=0.05, attempts=CENTRE_ATTEMPTS, deadline=deadline)
        taut = pull_taut(problem, pts, float(clear.min()))
        taut[0], taut[-1] = problem.start, problem.goal
        tclear = problem.path_clearances_capped(taut)
        if len(tclear) == 0 or tclear.min() < 0:
            return False
        mindis = float(tclear.min())
        length, _ = length_and_smoothness(taut)
        w = problem.weights
        new = Corridor(taut, mindis, length, level, w.length * length + w.safety / mindis)
        if any(_same(old.path, taut, SAME_CORRIDOR + 0.5 * min(old.mindis, mindis)) for old in self.corridors):
            return False
        self.corridors.append(new)
        return True

    def _detours(self, problem: Problem, raw: list[tuple[np.ndarray, float]],
                 keep: int) -> list[tuple[np.ndarray, float]]:
        """Alternatives to the best route: its level's search again with the edges near the routes
        found so far made dearer; each new distinct route is returned with that level."""
        roadmap = self.roadmap
        level = raw[0][1]
        weights = np.where(self.usable(level, problem.min_clearance), roadmap.lengths, np.inf)
        mid = 0.5 * (roadmap.xy[roadmap.edges[:, 0]] + roadmap.xy[roadmap.edges[:, 1]])
        radius = SAME_CORRIDOR + 0.5 * level
        found: list[tuple[np.ndarray, float]] = []
        penalised = 0
        for _ in range(keep):
            for path, _ in (raw + found)[penalised:]:
                weights = np.where(_near(mid, path, radius), weights * DETOUR_PENALTY, weights)
            penalised = len(raw) + len(found)
            path = roadmap.shortest(weights, problem.geometry.tally)
            if path is None:
                break
            if not any(_same(path, old, radius) for old, _ in raw + found):
                found.append((path, level))
            if len(raw) + len(found) >= keep:
                break
        return found


def with_endpoints(problem: Problem, roadmap: Roadmap) -> Graph:
    """The roadmap with the start and the goal also joined to every node within
    :data:`ENDPOINT_REACH` times their clearance (at least the roadmap's longest edge) that a feasible
    segment reaches: in an open room the medial axis can pass far from an endpoint, and a route
    that must first squeeze along the roadmap's short edges would understate the room's clearance."""
    tree = cKDTree(roadmap.xy)
    longest = float(roadmap.lengths.max()) if len(roadmap.lengths) else 0.0
    pairs = []
    for node, point in ((0, problem.start), (1, problem.goal)):
        reach = max(ENDPOINT_REACH * problem.clearance(point), longest)
        near = np.array(sorted(tree.query_ball_point(point, reach)), dtype=np.int64)
        near = near[near > 1]
        pairs.append(np.column_stack([np.full(len(near), node, dtype=np.int64), near]))
    pairs = np.vstack(pairs)
    if len(pairs):
        pairs = pairs[_feasible_pairs(problem.geometry.args, roadmap.xy, np.ascontiguousarray(pairs))]
    edges = np.unique(np.vstack([roadmap.edges, pairs]), axis=0)
    return Graph(roadmap.xy, edges, roadmap.start, roadmap.goal)



def _near(points: np.ndarray, path: np.ndarray, radius: float) -> np.ndarray:
    """For each point, True when it lies within ``radius`` of the polyline ``path`` (up to a
    quarter pixel: the polyline is sampled every half pixel)."""
    tree = cKDTree(resample(path, 0.5))
    dist, _ = tree.query(points, distance_upper_bound=radius + 0.25)
    return np.isfinite(dist)


def _same(a: np.ndarray, b: np.ndarray, radius: float) -> bool:
    """True when every point of polyline ``b`` (sampled every 2 px) lies within ``radius`` of
    polyline ``a`` and every point of ``a`` within ``radius`` of ``b``: one corridor."""
    return bool(_near(resample(b, 2.0), a, radius).all() and _near(resample(a, 2.0), b, radius).all())


class CorridorSource(Configurable):
    """Corridors for the initial population and restarts (see the module docstring).

    Args:
        roadmaps: the roadmap source whose per-problem roadmap the ladder runs on (its draws are
            the restarts' fallback where no corridor exists).
        **settings: ``corridor_seeds``, ``corridor_levels``, ``restart_corridor_share`` (``params``).
    """

    params = (
        Param("corridor_seeds", 0, 10_000, 0, integer=True,
              doc="initial paths taken from the clearance/length ladder's corridors (habc_gym.init.corridor), "
                  "best first, the best one polished at once (0: none, the paper)"),
        Param("corridor_levels", 1, 1000, 24, integer=True,
              doc="rungs of the corridor ladder, from the endpoints' clearance down to min_clearance "
                  "(5 % apart or more)"),
        Param("restart_corridor_share", 0.0, 1.0, 0.0,
              doc="share of roadmap restarts drawn along a corridor (over the roadmap edges clearing its level; "
                  "0: none)"),
    )
    corridor_seeds: int
    corridor_levels: int
    restart_corridor_share: float

    def __init__(self, roadmaps: RoadmapRestart, **settings: Any) -> None:
        self.roadmaps = roadmaps
        self.configure(settings)
        self._paid: set[tuple[Any, ...]] = set()  # (problem, settings) already charged

    def _key(self, problem: Problem) -> tuple[Any, ...]:
        return (*self.roadmaps.key(problem), self.corridor_levels, self.corridor_seeds)

    def _ladder(self, problem: Problem, deadline: Deadline = None) -> Corridors | None:
        """The problem's :class:`Corridors` (None when the roadmap does not join start and goal),
        computed once per problem and settings and paid for once by every source. A set that
        ``deadline`` cut short is this call's alone: it is not kept for the next runs on the
        problem, whose budgets may differ."""
        built = _CORRIDORS.setdefault(problem, {})
        key = self._key(problem)
        # on a large map (its seeds wait for the first path) the roadmap is dear: one not done by
        # the seeds' deadline would take the time their polish needs
        large = problem.grid.height * problem.grid.width >= QUICK_CELLS
        roadmap = self.roadmaps.roadmap(problem, deadline if large else None)
        if key not in built:
            tally = np.zeros_like(problem.geometry.tally)
            found: Corridors | None = None
            if roadmap.connected:
                with problem.geometry.charging(tally):
                    found = Corridors(problem, roadmap, self.corridor_levels, max(self.corridor_seeds, 1), deadline)
            if passed(deadline):
                problem.geometry.tally[:] += tally
                return found
            built[key] = (found, tally)
        found, tally = built[key]
        # every source pays the corridors' cost once per problem, whether it computed them or found
        # them computed (as the roadmap), so a run's checks do not depend on the runs before it
        paid = (id(problem), *key)
        if paid not in self._paid:
            self._paid.add(paid)
            problem.geometry.tally[:] += tally
        return found

    def paths(self, problem: Problem, deadline: Deadline = None) -> list[np.ndarray]:
        """The first ``corridor_seeds`` corridors' paths, best first (the planner's seed source,
        :class:`~habc_gym.operators.base.SeedSource`): none at ``corridor_seeds`` 0, and none once
        ``deadline`` has passed or while the roadmap is neither built nor affordable before the
        roadmap source's deadline (a seconds budget's)."""
        if self.corridor_seeds <= 0 or passed(deadline) or not self.roadmaps.affordable(problem):
            return []
        return [c.path.copy() for c in self.corridors(problem, deadline)[:self.corridor_seeds]]

    def corridors(self, problem: Problem, deadline: Deadline = None) -> list[Corridor]:
        """The problem's corridors, best first (computed once per problem and settings; an empty
        list when the roadmap does not join start and goal)."""
        found = self._ladder(problem, deadline)
        return [] if found is None else found.corridors

    def built(self, problem: Problem) -> bool:
        """True when the corridors of ``problem`` exist."""
        return self._key(problem) in _CORRIDORS.get(problem, {})

    def draw(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        """A restart path along a corridor: a noisy roadmap route over the edges that clear the
        level of a corridor drawn uniformly; None when there is no corridor, or when the roadmap
        is neither built nor affordable before its deadline."""
        if not self.roadmaps.affordable(problem):  # a seconds budget too short for the roadmap
            return None
        ladder = self._ladder(problem)
        if ladder is None or not ladder.corridors:
            return None
        level = ladder.corridors[int(rng.integers(len(ladder.corridors)))].level
        graph = ladder.roadmap
        weights = graph.noisy(rng, self.roadmaps.roadmap_noise)
        usable = ladder.usable(level, problem.min_clearance)
        return graph.shortest(np.where(usable, weights, np.inf), problem.geometry.tally)


class CorridorRestart:
    """A restart source: a corridor draw (:meth:`CorridorSource.draw`) with probability
    ``restart_corridor_share``, else ``source`` (the roadmap restart); no random number is drawn
    at share 0 or 1, and ``source`` serves where no corridor exists."""

    def __init__(self, corridors: CorridorSource, source: Any) -> None:
        self.corridors = corridors
        self.source = source

    def __call__(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        share = self.corridors.restart_corridor_share
        if share > 0.0 and (share >= 1.0 or rng.random() < share):
            path = self.corridors.draw(problem, rng)
            if path is not None:
                return path
        return self.source(problem, rng)


#: problem -> {settings: (corridors, their cost tally)}; entries go with their problem.
_Built = dict[tuple[Any, ...], tuple["Corridors | None", np.ndarray]]
_CORRIDORS: weakref.WeakKeyDictionary[Problem, _Built] = weakref.WeakKeyDictionary()
