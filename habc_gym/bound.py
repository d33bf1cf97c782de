"""Lower bounds of the objective on a problem (smoothness is >= 0, so ``f >= w1 Length + w2 / mindis``).

**The neck.** ``C*`` bounds from above the ``mindis`` any feasible path can have: it is the exact
neck of the plane between start and goal (:mod:`habc_gym.geometry.voronoi`: the widest route
over the Voronoi diagram of the obstacle centres, and the endpoints' own clearance), which paths
reach. The cell-centre cap it replaces (a path whose every point clears ``c`` crosses an
8-connected chain of cells whose centres clear ``c - 0.707``, half a pixel's diagonal; so the
widest such chain plus 0.707) is kept beside it as ``grid_clearance``: the diagram is never above
it, and up to 0.707 below (a 1 px door: 1.0 where the cells allow 1.71). :func:`neck` skips the
diagram where the endpoints decide.

**The cells' values.** A path whose every point clears ``c`` lies in cells that hold a point
clearing ``c``: those whose *value*, an upper bound of the largest clearance over the cell's
closed square, is at least ``c``. The value is taken from the diagram
(:func:`~habc_gym.geometry.voronoi.cell_max_clearance`: the largest clearance over a square is
at a corner, at a diagram vertex inside it or where a ridge crosses its border) and is never above
the centre's clearance plus 0.707 (clearance is 1-Lipschitz, and no point of a cell is more than
0.707 from its centre), which it replaces: a door is closed above the largest clearance its
cells hold, not 0.707 above its centre's (a 1 px door's pixel: 1.12 where the centre said 1.71),
so fewer short routes through doors the plane does not pass at a level count at that level.
Without a ladder (``C*`` at ``min_clearance``) the centres' clearance plus 0.707 serves.

**The simple bound** ``w1 L* + w2 / C*``. ``L*`` bounds the length of any feasible path from
below, up to grid resolution: ``L(r)`` with ``r`` the problem's ``min_clearance``, where ``L(c)`` is
the shortest 16-neighbourhood path over the cells whose value is at least ``c``, divided by the
largest stretch of that neighbourhood (1.027), less the two endpoints' offsets from their cell
centres, and never below the straight line.

**The corridor bound** (``objective``, never below the simple one). A path whose ``mindis`` is
``m`` lies in the cells whose value is at least ``m``, and as the simple bound's argument shows
for ``r``, its length is at least ``L(m)``. ``L`` does not decrease with ``c``
(a higher level keeps fewer cells). Take levels ``r = C_1 < C_2 < ... < C_k < C*`` and
``C_(k+1) = C*``. A feasible path has ``r <= m <= C*``, so some ``i`` has
``C_i <= m <= C_(i+1)``; then its length is at least ``L(m) >= L(C_i)`` and ``1 / m >= 1 / C_(i+1)``, so

    f >= w1 L(C_i) + w2 / C_(i+1) >= min over i of [w1 L(C_i) + w2 / C_(i+1)].

For ``i = 1`` the term is at least the simple bound (``C_2 <= C*``), and every later term too
(``L(C_i) >= L(r)``), so the minimum is never below it; the finer the ladder, the closer the
minimum comes to ``inf over m of [w1 L(m) + w2 / m]``. A level joins start and goal in the plane
exactly when it is at most the neck (a route clearing ``C`` clears every lower level), so a
ladder that ends at the exact neck holds every level the plane joins and no other: the levels the
grid joins but the plane does not (up to 0.707 above the neck) are never searched nor counted.

The ladder here is geometric: ``C_j = r LADDER_RATIO^(j-1)`` below ``C* / LADDER_RATIO``, then
``C_k = C* / LADDER_RATIO`` (so within a term the ``w2`` part is off by at most that factor), and
the bound is the minimum above over it, to :data:`TOLERANCE`. Few of its levels need a search (A*, guided by
every cell's distance to the goal at the level ``r``, which no higher level's distance undercuts;
on maps over :data:`GUIDE_CELLS` cells by the straight line):

* the shortest path found at ``C_j`` stays in the mask up to the smallest value among the cells
  it uses (its neck), so ``L`` is known, the same, at every level up to there;
* between two levels ``C_a < C_b`` where ``L`` is known, every term ``i`` in ``[a, b)`` is at least
  ``w1 L(C_a) + w2 / C_b``, exactly the least of them where ``L(C_a) = L(C_b)``; a range whose
  least possible term is no lower than the best term found is left out, any other is split at
  its middle level (the ranges with the lowest least possible term first). Once every range left
  is within :data:`TOLERANCE` of the best term, the bound is the least of the best term and the
  ranges' least possible terms: at most that share below the ladder's exact minimum, and still a
  lower bound.

**A cap on the work.** The searches of one bound expand at most :data:`WORK_PER_CELL` cells per
map cell in all (deterministic, so the same problem gives the same bound). A search the cap cuts
short reports the key its frontier had reached, a lower bound of its length (every path to the
goal crosses the frontier, and the heuristic never overestimates); the argument above holds
with any lower bounds of the ``L(C_i)``, so the bound stays a bound, only a looser one
(``complete`` False). Once the cap is spent the refinement stops with the least of the best term
and the least possible terms left.

Like the simple bound it is not reached (it takes each term's length and clearance from
different paths); the gap to it says how much any planner could still gain at most.

``habc-gym bound`` prints both (and the cell centres' cap beside the exact one); ``habc-gym plan
--certify`` adds the corridor bound to a result; the benchmarks and the experiment report
measure against the corridor bound.
"""

from __future__ import annotations

import bisect
import heapq
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from habc_gym.geometry import kernels
from habc_gym.geometry.grid_paths import STRETCH16, distances16, search16, widest_level, work_arrays
from habc_gym.geometry.voronoi import cell_max_clearance, diagram, exact_neck
from habc_gym.problem import Problem

#: The ladder's step between clearance levels (a ratio): within a term, the ``w2`` part is off by at
#: most this factor from the finest ladder the grid allows.
LADDER_RATIO = 1.02
#: The searches stop once no range of levels left can have a term below ``(1 - TOLERANCE)`` times
#: the best one found; the bound is then the least of the best term and those ranges' least
#: possible terms, at most this share below the ladder's minimum.
TOLERANCE = 1e-3
#: The searches of one bound expand at most this many cells per map cell in all, and at most
#: :data:`WORK_MAX` cells (a deterministic cap on its time: about ten seconds; a search it cuts
#: short still gives a lower bound of its length).
WORK_PER_CELL = 4.0
WORK_MAX = 12_000_000
#: Maps of more cells than this guide the searches by the straight line, not by a full Dijkstra
#: search from the goal (which costs as much as a search that expands the whole map).
GUIDE_CELLS = 4_000_000


@dataclass(frozen=True)
class Neck:
    """Caps on ``mindis``: ``exact``, the neck of the plane (:mod:`habc_gym.geometry.voronoi`,
    capped by the endpoints' clearance; ``how`` says what decided it: ``"endpoints"`` without the
    diagram, ``"voronoi"`` with it), and ``grid``, the cell-centre cap (the widest chain of cell
    centres plus half a cell's diagonal, and the endpoints' clearance)."""

    exact: float
    grid: float
    how: str


def neck(problem: Problem) -> Neck:
    """The caps of ``mindis`` on ``problem`` (see :class:`Neck`).

    The diagram is skipped where the endpoints decide: the best ``mindis`` is at most their
    clearance ``e``, and it is ``e`` when some path clears ``e``: every point of a cell whose centre
    clears ``e + 0.707`` clears ``e``, so an 8-connected chain of such cells, joined to the start
    and to the goal by segments that clear ``e`` (exactly checked) to the centres of cells of the
    chain, is such a path. So is ``e <= min_clearance`` for every feasible path. The diagram is
    computed once per map (its clearance field) and kept for the other problems on it."""
    e = min(problem.clearance(problem.start), problem.clearance(problem.goal))
    if e > problem.min_clearance and _cells_clear(problem, e):
        return Neck(e, e, "endpoints")  # a chain of cells clearing e + 0.707: the cells' cap is e too
    centre = problem.field.map_clearance
    chain = widest_level(centre, problem.cell(problem.start), problem.cell(problem.goal))
    grid = min(e, chain + kernels.HALF_DIAG)
    if e <= problem.min_clearance:
        return Neck(e, grid, "endpoints")
    vor = diagram(problem.field, problem.grid.occupied)
    plane = exact_neck(vor, problem.start, problem.goal, problem.clearance(problem.start),
                       problem.clearance(problem.goal))
    return Neck(min(plane, grid), grid, "voronoi")


#: The endpoints are joined to the centres of the cells this many rows or columns from their own.
_REACH = 2


def _cells_clear(problem: Problem, level: float) -> bool:
    """True when a path clearing ``level`` joins start and goal through cells whose centres clear
    ``level + 0.707`` (see :func:`neck`)."""
    centre = problem.field.map_clearance
    solid = centre >= level + kernels.HALF_DIAG
    labels, _ = ndimage.label(solid, structure=np.ones((3, 3), dtype=int))

    def reached(point: np.ndarray) -> set[int]:
        r, c = problem.cell(point)
        out = set()
        for rr in range(max(r - _REACH, 0), min(r + _REACH + 1, centre.shape[0])):
            for cc in range(max(c - _REACH, 0), min(c + _REACH + 1, centre.shape[1])):
                label = int(labels[rr, cc])
                if label and label not in out and problem.segment_check(point, (cc, rr), level) >= level:
                    out.add(label)
        return out

    return bool(reached(problem.start) & reached(problem.goal))


def cell_values(problem: Problem, top: float) -> np.ndarray:
    """An upper bound of the largest clearance over each cell (``(H, W)``), exact enough for the
    levels from ``min_clearance`` to ``top``: a cell may hold a point clearing ``c`` only where its
    value is at least ``c`` (:func:`~habc_gym.geometry.voronoi.cell_max_clearance`, from the map's
    diagram)."""
    field = problem.field
    vor = diagram(field, problem.grid.occupied)
    return cell_max_clearance(vor, field.near_y, field.near_x, field.map_clearance,
                              max(problem.min_clearance, kernels.HALF_DIAG), top)


@dataclass(frozen=True)
class LowerBound:
    """The bounds of the module docstring.

    ``length`` (L*, px), ``clearance`` (C*, px: the exact neck) and ``simple`` (``w1 L* + w2 / C*``);
    ``objective``, the corridor bound (``>= simple``), reached by the term ``w1 corridor_length + w2
    / corridor_clearance`` (the length bound at that term's level and the top of its interval);
    ``searches``, how many clearance levels were searched (A*) for it; ``grid_clearance``, the
    cap the cell centres alone give (at least ``clearance``); ``expanded``, the cells the searches
    expanded; ``complete``, False where the cap on them (:data:`WORK_PER_CELL`, :data:`WORK_MAX`)
    cut a search short or stopped the refinement before the tolerance was met (the bound is then
    lower, still a bound).
    """

    length: float
    clearance: float
    simple: float
    objective: float
    corridor_length: float
    corridor_clearance: float
    searches: int
    grid_clearance: float = math.nan
    expanded: int = 0
    complete: bool = True

    def to_dict(self) -> dict[str, float | int | bool]:
        return {"length": self.length, "clearance": self.clearance, "simple": self.simple,
                "objective": self.objective, "corridor_length": self.corridor_length,
                "corridor_clearance": self.corridor_clearance, "searches": self.searches,
                "grid_clearance": self.grid_clearance, "expanded": self.expanded, "complete": self.complete}


def lower_bound(problem: Problem, ratio: float = LADDER_RATIO, tolerance: float = TOLERANCE,
                work: float = WORK_PER_CELL) -> LowerBound:
    """Both bounds of the module docstring (``inf`` when the goal is provably unreachable);
    ``ratio`` (> 1) is the ladder's step, ``tolerance`` (in [0, 1)) the relative shortfall allowed,
    ``work`` (> 0) the cells the searches may expand per map cell, at most :data:`WORK_MAX` in all
    (``inf``: no cap)."""
    if not ratio > 1.0:
        raise ValueError(f"ratio={ratio!r}: expected > 1")
    if not 0.0 <= tolerance < 1.0:
        raise ValueError(f"tolerance={tolerance!r}: expected a number in [0, 1)")
    if not work > 0.0:
        raise ValueError(f"work={work!r}: expected a number > 0 (cells expanded per map cell)")
    s_cell, g_cell = problem.cell(problem.start), problem.cell(problem.goal)
    half = kernels.HALF_DIAG
    caps = neck(problem)
    clearance = caps.exact
    low = problem.min_clearance
    # the cells' largest clearance from the diagram where a ladder of levels will be searched;
    # else the centres' plus 0.707 (the simple bound's length at r alone)
    centre = cell_values(problem, clearance) if clearance > low * ratio else problem.field.map_clearance + half
    straight = math.dist(problem.start, problem.goal)
    offsets = math.dist(problem.start, s_cell[::-1]) + math.dist(problem.goal, g_cell[::-1])
    # every cell's distance to the goal at the lowest level guides the search at every level
    # (on large maps the straight line does: the guide costs a whole-map search)
    guide = distances16(centre, low, g_cell) if centre.size <= GUIDE_CELLS else None
    work_arrays_ = work_arrays(centre.shape)
    budget = [math.inf if math.isinf(work) else min(int(work * centre.size), WORK_MAX)]
    expanded = [0]
    cut_short = [False]  # a search stopped by the cap (its length only a lower bound of L)

    def length_of(grid: float) -> float:
        return max(straight, grid / STRETCH16 - offsets) if math.isfinite(grid) else math.inf

    def length_at(level: float) -> tuple[float, float, bool]:
        """A lower bound of ``L(level)`` (``L`` itself when the search completes) and the neck of
        the path found (``inf``, ``-inf`` without one; ``-inf`` for a search cut short)."""
        left = budget[0] - expanded[0]
        limit = None if math.isinf(left) else max(int(left), 0)
        grid, neck_, used, done = search16(centre, level, s_cell, g_cell, guide, work_arrays_, limit)
        expanded[0] += used
        cut_short[0] |= not done
        return length_of(grid), neck_, done

    def spent() -> bool:
        return expanded[0] >= budget[0]

    def result(objective: float, corridor_length: float, corridor_clearance: float, searches: int,
               complete: bool) -> LowerBound:
        return LowerBound(length, clearance, simple, objective, corridor_length, corridor_clearance, searches,
                          caps.grid, expanded[0], complete and not cut_short[0])

    length, first_neck, first_done = length_at(low)
    simple = math.inf
    if not (math.isfinite(length) and clearance >= low):
        return result(math.inf, length, clearance, 1, first_done)
    w1, w2 = problem.weights.length, problem.weights.safety
    simple = w1 * length + w2 / clearance
    # the ladder: C_j = r ratio^j below C* / ratio, then C* / ratio; the top term is [C* / ratio, C*]
    count = math.ceil(math.log(clearance / low) / math.log(ratio)) - 1 if clearance > low * ratio else 0
    if count <= 0:
        return result(simple, length, clearance, 1, first_done)
    ladder = [low * ratio**j for j in range(count)] + [clearance / ratio]

    known: dict[int, float] = {0: length}  # ladder index -> L there (a lower bound of it)
    searches = 1

    def learn(j: int, at: float, neck_: float) -> int:
        """Record L at ladder index j, and at the highest index the path found still fits (its neck)."""
        known[j] = at
        k = bisect.bisect_right(ladder, neck_) - 1
        if k > j and math.isfinite(at):
            known[k] = at
            return k
        return j

    def length_and_learn(j: int) -> int:
        nonlocal searches
        at, neck_, _ = length_at(ladder[j])
        searches += 1
        return learn(j, at, neck_)

    learn(0, length, first_neck)
    last = len(ladder) - 1
    if last not in known:
        if spent():  # no search left: the top level's length is at least the lowest level's
            known[last] = length
            cut_short[0] = True
        else:
            length_and_learn(last)
    best = (w1 * known[last] + w2 / clearance, known[last], clearance)
    # intervals (a, b) of ladder indices with L known at both ends: their terms j in [a, b) are at
    # least w1 L(C_a) + w2 / C_b, exactly that where L(C_a) = L(C_b); lowest first
    edges = sorted(known)
    heap = [(w1 * known[a] + w2 / ladder[b], a, b) for a, b in zip(edges, edges[1:], strict=False)]
    heapq.heapify(heap)
    while heap and heap[0][0] < best[0] * (1.0 - tolerance) and not spent():
        low_term, a, b = heapq.heappop(heap)
        if b == a + 1 or known[a] == known[b]:
            best = (low_term, known[a], ladder[b])
            continue
        mid = (a + b) // 2
        reach = length_and_learn(mid)
        reach = min(reach, b)
        for x, y in ((a, mid), (mid, reach), (reach, b)):
            if x < y:
                heapq.heappush(heap, (w1 * known[x] + w2 / ladder[y], x, y))
    complete = not (heap and heap[0][0] < best[0] * (1.0 - tolerance))
    if heap and heap[0][0] < best[0]:  # the least term of a range left (within the tolerance when complete)
        low_term, a, b = heap[0]
        best = (low_term, known[a], ladder[b])
    objective, corridor_length, corridor_clearance = best
    return result(objective, corridor_length, corridor_clearance, searches, complete)
