"""A planning problem: map, start, goal, weights and minimum clearance, with its distance field.

Every algorithm receives a :class:`Problem`. It answers the questions operators ask (is this
segment feasible, how much clearance has it, what does this path score) through its
:class:`~habc_gym.geometry.model.Geometry` (``problem.geometry``), the one door to the kernels of
:mod:`habc_gym.geometry.kernels`; nothing else walks pixels. Numba code (RRT*, the roadmap, the
operators' own moves) takes ``problem.geometry.args`` as one argument.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from functools import cached_property

import numpy as np
from scipy import ndimage

from habc_gym.errors import InputError, NoFeasiblePath
from habc_gym.geometry import kernels
from habc_gym.geometry.distance import ClearanceField, FieldTimeout, cells_where, component_of
from habc_gym.geometry.kernels import SAMPLE_STEP
from habc_gym.geometry.model import Geometry
from habc_gym.grid.gridmap import GridMap
from habc_gym.objective import Metrics, Weights

MIN_CLEARANCE = 1.0
"""The minimum clearance (px, the robot's radius) of a problem when none is given: a path is
feasible when its ``mindis`` is at least this. Every face takes it from here (through
:mod:`habc_gym.defaults`): ``PlannerConfig.min_clearance``, ``habc-gym plan`` and ``bound``,
experiment configs."""

#: Start and goal closer than this (px) are one point: a :class:`Problem` refuses them (InputError)
#: rather than return the trivial path, which no planner needs to search for.
MIN_START_GOAL_DISTANCE = 1e-9


def as_point(value: Sequence[float], what: str) -> np.ndarray:
    """A finite ``(x, y)`` as a float64 array, or an InputError naming ``what``."""
    try:
        point = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{what} {value!r}: expected two numbers x y") from None
    if point.shape != (2,) or not np.isfinite(point).all():
        raise InputError(f"{what} {value!r}: expected two finite numbers x y")
    return point


class Problem:
    """Map + start + goal + model settings, the one object every algorithm receives.

    Args:
        grid: the occupancy grid.
        start, goal: pixel coordinates ``(x, y)``; they must lie on the map with clearance
            ``>= min_clearance`` and at least :data:`MIN_START_GOAL_DISTANCE` apart, else
            :class:`InputError`.
        weights: objective weights (Eq. 9).
        min_clearance: a path is feasible when ``mindis >= min_clearance`` (px).
        min_segment: segments shorter than this (px) are infeasible (0: the paper's model).
        deadline: a ``time.perf_counter()`` value (a seconds budget's search deadline) by which the
            distance field must be ready, else :class:`NoFeasiblePath` ("none within the time
            budget"); None: no deadline.
    """

    def __init__(self, grid: GridMap, start: Sequence[float], goal: Sequence[float], *,
                 weights: Weights | None = None, min_clearance: float = MIN_CLEARANCE,
                 min_segment: float = 0.0, deadline: float | None = None) -> None:
        if not (math.isfinite(min_clearance) and min_clearance > 0):
            raise InputError(f"min_clearance={min_clearance!r}: expected a number > 0 (px)")
        if not (math.isfinite(min_segment) and min_segment >= 0):
            raise InputError(f"min_segment={min_segment!r}: expected a number >= 0 (px)")
        self.grid = grid
        self.weights = weights or Weights()
        self.min_clearance = float(min_clearance)
        self.min_segment = float(min_segment)
        built = time.perf_counter()
        try:
            self.field = ClearanceField(grid.occupied, deadline)
        except FieldTimeout:
            raise NoFeasiblePath(
                f"none within the time budget on {grid.source}: its distance field of {grid.height} x {grid.width} "
                f"cells was not ready after {time.perf_counter() - built:.2f} s (a larger budget finds one)") from None
        #: Wall seconds the distance field took: what one more pass over the grid costs here. A
        #: seconds budget builds the per-problem structures (:meth:`built`) only with that much
        #: time left (:func:`habc_gym.budget.affords`).
        self.field_seconds = time.perf_counter() - built
        self.geometry = Geometry(self.field, self.min_clearance, self.min_segment, SAMPLE_STEP)
        self.start = self._check_endpoint(as_point(start, "start"), "start")
        self.goal = self._check_endpoint(as_point(goal, "goal"), "goal")
        gap = math.hypot(float(self.goal[0] - self.start[0]), float(self.goal[1] - self.start[1]))
        if gap < MIN_START_GOAL_DISTANCE:
            raise InputError(
                f"start ({self.start[0]:g}, {self.start[1]:g}) and goal ({self.goal[0]:g}, {self.goal[1]:g}) "
                f"coincide: expected two points at least {MIN_START_GOAL_DISTANCE:g} px apart (nothing to plan)")

    def _check_endpoint(self, point: np.ndarray, what: str) -> np.ndarray:
        x, y = float(point[0]), float(point[1])
        if not self.grid.contains(x, y):
            raise InputError(
                f"{what} ({x:g}, {y:g}) is off the map {self.grid.source}: expected "
                f"0 <= x <= {self.grid.width - 1} and 0 <= y <= {self.grid.height - 1}")
        clearance = self.clearance(point)
        if clearance < self.min_clearance:
            where = "inside an obstacle" if self.grid.is_occupied(x, y) else "too close to an obstacle"
            raise InputError(
                f"{what} ({x:g}, {y:g}) is {where} on {self.grid.source}: clearance {clearance:.2f} px, "
                f"expected >= min_clearance {self.min_clearance:g} px")
        point.setflags(write=False)
        return point

    # -- geometry -------------------------------------------------------------------------------
    def clearance(self, point: Sequence[float]) -> float:
        """Exact distance from a point to the nearest obstacle centre."""
        return self.geometry.clearance(point)

    def segment_check(self, a: Sequence[float], b: Sequence[float], need: float = 0.0) -> float:
        """Exact clearance of segment a-b, or -1.0 if it is infeasible.

        With ``need`` above ``min_clearance`` it also returns -1.0 (early) for a segment whose
        clearance is below ``need``.
        """
        return self.geometry.segment_check(a, b, need)

    def segment_feasible(self, a: Sequence[float], b: Sequence[float]) -> bool:
        """True when every point of segment a-b has clearance >= ``min_clearance``."""
        return self.segment_check(a, b) >= 0.0

    def path_clearances(self, path: np.ndarray) -> np.ndarray:
        """Per-segment clearance of a polyline ``(n, 2)``; -1 marks infeasible segments."""
        return self.geometry.path_clearances(path)

    def segment_clears(self, a: Sequence[float], b: Sequence[float], need: float = 0.0) -> bool:
        """True when segment a-b is feasible and clears ``need`` (``segment_check(a, b, need) >= 0``),
        measured no further than ``need``: cheap where the segment clears far more (open space)."""
        return self.geometry.segment_clears(a, b, need)

    def segment_check_capped(self, a: Sequence[float], b: Sequence[float], need: float = 0.0,
                             cap: float | None = None) -> float:
        """:meth:`segment_check` with the clearance capped at ``cap`` (default :attr:`end_clearance`)."""
        return self.geometry.segment_check_capped(a, b, need, self.end_clearance if cap is None else cap)

    @cached_property
    def end_clearance(self) -> float:
        """The lesser clearance of the start and the goal: no start-goal path clears more. Measured
        once per problem on a tally of its own (no run's checks depend on which run asked first)."""
        geo = self.geometry.private()
        return min(float(kernels.segment_mindis_exact(geo, float(p[0]), float(p[1]), float(p[0]), float(p[1])))
                   for p in (self.start, self.goal))

    def path_clearances_capped(self, path: np.ndarray, cap: float | None = None) -> np.ndarray:
        """:meth:`path_clearances` with each clearance capped at ``cap`` (default
        :attr:`end_clearance`, which loses nothing of a start-goal path's ``mindis``); -1 marks
        infeasible segments. A segment in open space then costs a few lookups, not a scan of
        every cell within its clearance."""
        return self.geometry.path_clearances_capped(path, self.end_clearance if cap is None else cap)

    def path_mindis(self, path: np.ndarray, stop: float = 0.0) -> float:
        """Exact ``mindis`` of a polyline (the minimum of :meth:`path_clearances`), -1.0 when it is
        infeasible; with ``stop > 0`` it may return early with a value below ``stop`` once the path
        is known to clear less than that."""
        return self.geometry.path_mindis(path, stop)

    def path_feasible(self, path: np.ndarray) -> bool:
        """True when the polyline joins start to goal and every segment is feasible."""
        path = np.asarray(path, dtype=np.float64)
        if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] != 2:
            return False
        if not (np.array_equal(path[0], self.start) and np.array_equal(path[-1], self.goal)):
            return False
        return bool((self.path_clearances(path) >= 0.0).all())

    def mindis_exact(self, path: np.ndarray) -> float:
        """Exact ``mindis`` (Eq. 6) of a polyline: the minimum of exact point-segment distances."""
        return self.geometry.mindis_exact(path)

    # -- objective ------------------------------------------------------------------------------
    def metrics(self, path: np.ndarray, mindis: float) -> Metrics:
        """Metrics of a path whose ``mindis`` is known."""
        length, smoothness = kernels.length_and_smoothness(path)
        return Metrics(length, mindis, smoothness, self.weights.objective(length, mindis, smoothness))

    def evaluate(self, path: np.ndarray, exact: bool = True) -> Metrics | None:
        """Metrics of a path, or None when it is infeasible (an infeasible path has no ``f``)."""
        path = np.ascontiguousarray(path, dtype=np.float64)
        clear = self.path_clearances(path)
        if len(clear) == 0 or (clear < 0).any():
            return None
        mindis = self.mindis_exact(path) if exact else float(clear.min())
        return self.metrics(path, mindis)

    def exact_metrics(self, path: np.ndarray) -> Metrics | None:
        """The exact metrics of a path (the same numbers as ``evaluate(path, exact=True)``), or None
        when it is infeasible. ``mindis`` comes from one walk whose radius is the smallest
        clearance so far (:meth:`path_mindis`), so a long polished path in open space costs a few
        lookups per segment, not a scan of every cell within each segment's clearance."""
        path = np.ascontiguousarray(path, dtype=np.float64)
        if path.ndim != 2 or path.shape[0] < 2:
            return None
        mindis = self.path_mindis(path)
        return None if mindis < 0.0 else self.metrics(path, mindis)

    # -- reachability ---------------------------------------------------------------------------
    def cell(self, p: np.ndarray) -> tuple[int, int]:
        """``(row, col)`` of the pixel containing a point on the map (edges clamped)."""
        row = min(max(int(math.floor(p[1] + 0.5)), 0), self.grid.height - 1)
        col = min(max(int(math.floor(p[0] + 0.5)), 0), self.grid.width - 1)
        return row, col

    #: The per-problem structures built on first use, over the whole grid (RRT*'s and the
    #: roadmap's): on a 4000 x 4000 map together about as dear as the distance field.
    STRUCTURES = ("may_be_free", "_start_component", "sampling_cells", "medial_cells")

    def built(self, name: str) -> bool:
        """True when the structure ``name`` (one of :data:`STRUCTURES`) has been built."""
        if name not in self.STRUCTURES:
            raise InputError(f"unknown problem structure {name!r}: expected one of {self.STRUCTURES}")
        return name in self.__dict__

    @cached_property
    def may_be_free(self) -> np.ndarray:
        """Cells that may hold a point with clearance >= min_clearance (their centre has >= r - 0.707)."""
        return self.field.map_clearance >= self.min_clearance - kernels.HALF_DIAG

    @cached_property
    def _start_component(self) -> np.ndarray:
        """The cells that may hold a feasible point and are 8-connected to the start's cell, or all
        cells that may hold one if the start's cell cannot (never, for a valid start)."""
        free = np.ascontiguousarray(self.may_be_free)
        own = component_of(free, *self.cell(self.start))
        return own if own.any() else free

    @cached_property
    def sampling_cells(self) -> tuple[np.ndarray, np.ndarray]:
        """``(rows, cols)`` int32 of the cells that may hold a feasible point and are connected to
        the start: RRT* samples uniformly over them."""
        return cells_where(self._start_component)

    @cached_property
    def medial_cells(self) -> tuple[np.ndarray, np.ndarray]:
        """``(rows, cols)`` int32 of the sampling cells on the medial axis of free space whose centre
        is feasible (``ClearanceField.medial_axis``): where RRT* with ``medial_share`` samples."""
        keep = self.field.medial_axis() & (self.field.map_clearance >= self.min_clearance)
        keep &= self._start_component
        return cells_where(keep)

    def provably_unreachable(self) -> bool:
        """True when start and goal lie in different components of the (over-approximated) free set.

        A point with clearance ``>= r`` lies in a cell whose centre has clearance ``>= r - 0.707``,
        and a continuous feasible path visits an 8-connected chain of such cells, so different
        components prove that no feasible path exists.
        """
        if not self.may_be_free[self.cell(self.start)]:  # never, for a valid start
            labels, _ = ndimage.label(self.may_be_free, structure=np.ones((3, 3), dtype=int))
            return int(labels[self.cell(self.start)]) != int(labels[self.cell(self.goal)])
        return not bool(self._start_component[self.cell(self.goal)])

    def require_reachable(self) -> None:
        """Raise :class:`NoFeasiblePath` at once when the goal is provably unreachable."""
        if self.provably_unreachable():
            raise NoFeasiblePath(
                f"goal ({self.goal[0]:g}, {self.goal[1]:g}) is unreachable from start "
                f"({self.start[0]:g}, {self.start[1]:g}) on {self.grid.source} with min_clearance "
                f"{self.min_clearance:g} px (they lie in different free components)")
