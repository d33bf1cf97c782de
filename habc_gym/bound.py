"""A lower bound of the objective on a problem: ``w1 * L* + w2 / C*`` (smoothness is >= 0).

``C*`` bounds from above the ``mindis`` any feasible path can have: it is at most the clearance
of the start and of the goal, and a path whose every point clears ``c`` crosses an 8-connected
chain of cells whose centres clear ``c - 0.707`` (half a pixel's diagonal), so the widest such
chain between the two endpoint cells caps it. ``L*`` bounds the length of any feasible path from
below, up to grid resolution: the shortest 16-neighbourhood path over the cells that may hold a
feasible point, divided by the largest stretch of that neighbourhood (1.027), less the two
endpoints' offsets from their cell centres, and never below the straight line. No single path
has both, so the bound is not reached; the gap to it says how much any planner could still gain.

``habc-gym bound`` prints it; the benchmark compares the planner's results with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from habc_gym.geometry import kernels
from habc_gym.geometry.grid_paths import STRETCH16, geodesic16, widest_level
from habc_gym.problem import Problem


@dataclass(frozen=True)
class LowerBound:
    """``length`` (L*, px), ``clearance`` (C*, px) and ``objective`` (``w1 * L* + w2 / C*``)."""

    length: float
    clearance: float
    objective: float

    def to_dict(self) -> dict[str, float]:
        return {"length": self.length, "clearance": self.clearance, "objective": self.objective}


def lower_bound(problem: Problem) -> LowerBound:
    """The bound of the module docstring (``inf`` when the goal is provably unreachable)."""
    s_cell, g_cell = problem.cell(problem.start), problem.cell(problem.goal)
    centre = problem.field.map_clearance
    half = kernels.HALF_DIAG
    cap = min(problem.clearance(problem.start), problem.clearance(problem.goal))
    widest = widest_level(centre, s_cell, g_cell) + half
    clearance = min(cap, widest)
    straight = math.dist(problem.start, problem.goal)
    grid = geodesic16(problem.may_be_free, s_cell, g_cell)
    offsets = math.dist(problem.start, s_cell[::-1]) + math.dist(problem.goal, g_cell[::-1])
    length = max(straight, grid / STRETCH16 - offsets) if math.isfinite(grid) else math.inf
    if not (math.isfinite(length) and clearance >= problem.min_clearance):
        return LowerBound(length, clearance, math.inf)
    w = problem.weights
    return LowerBound(length, clearance, w.length * length + w.safety / clearance)
