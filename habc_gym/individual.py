"""A path of the population with its cached per-segment clearances, metrics and counters."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from habc_gym.geometry import kernels
from habc_gym.problem import Problem


@dataclass(eq=False)
class Individual:
    """One path ``[S, p1, ..., T]`` of the population.

    ``points`` and ``clear`` are read-only arrays, shared freely between individuals: operators
    build new arrays and never write into old ones. ``clear[i]`` is the clearance of segment
    ``i`` (exact; see :mod:`habc_gym.geometry.kernels`), so a child that
    reuses parent segments reuses their clearances instead of walking pixels again. The polish's
    paths hold it capped at what the path's endpoints clear
    (:meth:`~habc_gym.problem.Problem.path_clearances_capped`): no value above that changes
    ``mindis``, and measuring it in open space would scan every cell within it.

    Attributes:
        stagnation: generations in a row without strict improvement (Algorithm 7's Stag_Value).
        reference: objective of this lineage at the start of the current generation.
        exhausted: names of deterministic operators known to leave this exact path unchanged, so
            the onlooker phase need not run them on it again (a cache: results are the same).
    """

    points: np.ndarray
    clear: np.ndarray
    length: float
    mindis: float
    smoothness: float
    objective: float
    stagnation: int = 0
    reference: float = math.inf
    exhausted: frozenset[str] = frozenset()

    @classmethod
    def build(cls, problem: Problem, points: np.ndarray, clear: np.ndarray | None = None) -> Individual:
        """Score a feasible path; ``clear`` (per-segment clearances) is computed when not given."""
        given = points
        points = np.ascontiguousarray(points, dtype=np.float64)
        if points is given and points.flags.writeable:  # frozen below: the caller's array stays writable
            points = points.copy()
        if clear is None:
            clear = problem.path_clearances(points)
        clear = np.ascontiguousarray(clear, dtype=np.float64)
        if len(clear) != len(points) - 1 or len(clear) == 0:
            raise ValueError("Individual.build needs a path of >= 2 points with one clearance per segment")
        length, smoothness, mindis, zero = kernels.path_stats(points, clear)
        if mindis < 0:
            raise ValueError("Individual.build needs a feasible path (a segment has clearance -1)")
        if zero:  # consecutive duplicate points are dropped (docs/paper.md)
            keep = np.any(points[1:] != points[:-1], axis=1)
            points = np.concatenate([points[:1], points[1:][keep]])
            clear = clear[keep]
        points.setflags(write=False)
        clear.setflags(write=False)
        return cls(points, clear, length, mindis, smoothness, problem.weights.objective(length, mindis, smoothness))

    @classmethod
    def from_stats(cls, problem: Problem, points: np.ndarray, clear: np.ndarray, length: float, smoothness: float,
                   mindis: float) -> Individual:
        """An individual whose metrics a kernel already computed (no duplicate points allowed)."""
        points.setflags(write=False)
        clear.setflags(write=False)
        return cls(points, clear, length, mindis, smoothness, problem.weights.objective(length, mindis, smoothness))

    def inherit(self, parent: Individual) -> Individual:
        """Take the parent's stagnation counter and reference (a child continues its lineage)."""
        self.stagnation = parent.stagnation
        self.reference = parent.reference
        return self

    def copy(self) -> Individual:
        """A new individual sharing the (read-only) arrays."""
        return Individual(self.points, self.clear, self.length, self.mindis, self.smoothness,
                          self.objective, self.stagnation, self.reference, self.exhausted)

    @property
    def vertices(self) -> int:
        """Number of points, start and goal included."""
        return int(self.points.shape[0])

    @property
    def safety(self) -> float:
        """Eq. 5."""
        return 1.0 / self.mindis

    def metric(self, index: int) -> float:
        """Metric by index: 0 length, 1 safety, 2 smoothness (the order of Algorithm 5 and 6)."""
        return (self.length, self.safety, self.smoothness)[index]

    def centroid(self) -> tuple[float, float]:
        """Mean of the inner vertices (start and goal excluded); NaN for a bare start-goal segment.
        Computed once per individual (the points never change)."""
        c = self.__dict__.get("_centroid")
        if c is None:
            c = kernels.inner_centroid(self.points)
            self.__dict__["_centroid"] = c
        return c

    def key(self) -> bytes:
        """Identity of the path's geometry, for dropping duplicates."""
        return self.points.tobytes()
