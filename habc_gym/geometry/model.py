"""The feasibility model of a map: its clearance field, minimum clearance, minimum segment length
and sample step, and the one door to the kernels of :mod:`habc_gym.geometry.kernels`.

A :class:`Geometry` packs the field's arrays and the three numbers once (:attr:`Geometry.args`)
and answers the questions the search asks from Python. Numba code (RRT*, the roadmap, the
operators' own moves) takes ``args`` as one argument and hands it on to the kernels; nothing
outside this package unpacks it.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager

import numpy as np

from habc_gym.geometry import kernels
from habc_gym.geometry.distance import ClearanceField

#: Weight of each counter of the cost tally (:data:`habc_gym.geometry.kernels.T_CALLS` and the
#: following) in the ``checks`` count, in units of :data:`CHECK_UNIT`: about the CPU nanoseconds
#: each costs, fitted (non-negative least squares) so that checks track the planner's time across
#: the 24 instances, both presets and random policies (``benchmarks/bench_checks.py``).
CHECK_WEIGHTS = np.array([53, 80, 1, 5, 179, 359000, 93, 7600, 0, 0], dtype=np.int64)
#: One check is the weight of one sample walked along a segment (``T_STEPS``).
CHECK_UNIT = 80


def checks_of(tally: np.ndarray) -> int:
    """The ``checks`` count of a raw tally difference: ``(CHECK_WEIGHTS @ tally) // CHECK_UNIT``
    (integers throughout, so it is the same number on every machine)."""
    return int(np.dot(CHECK_WEIGHTS, tally)) // CHECK_UNIT


class Geometry:
    """A clearance field with the feasibility model the checks apply.

    Args:
        field: the map's clearance field.
        min_clearance: a point is feasible when it clears at least this (px).
        min_segment: segments shorter than this (px) are infeasible (0: none).
        step: sample spacing along segments (px); any value <= 1 keeps the checks exact.

    Attributes:
        args: the kernels' geometry argument (:func:`habc_gym.geometry.kernels.pack`).
        tally: its cost tally (``args[7]``): raw int64 counters the kernels add to.
    """

    def __init__(self, field: ClearanceField, min_clearance: float, min_segment: float = 0.0,
                 step: float = kernels.SAMPLE_STEP) -> None:
        self.field = field
        self.min_clearance = float(min_clearance)
        self.min_segment = float(min_segment)
        self.step = float(step)
        self.args = kernels.pack(field, self.min_clearance, self.min_segment, self.step)
        self.tally = self.args[7]

    def snapshot(self) -> np.ndarray:
        """A copy of :attr:`tally`. A run charges itself ``tally - snapshot`` across its own work
        (and :func:`checks_of` the sum), so runs sharing one geometry never see each other's checks."""
        return self.tally.copy()

    def charge(self, slot: int, amount: int) -> None:
        """Add ``amount`` to counter ``slot`` of the tally (Python callers' own costs)."""
        self.tally[slot] += amount

    def private(self) -> tuple:
        """A geometry argument like :attr:`args` with a fresh tally of its own (its last item):
        for work whose result is shared between runs, built once and charged to each (the roadmap)."""
        return (*self.args[:7], np.zeros(kernels.N_TALLY, dtype=np.int64))

    @contextmanager
    def charging(self, tally: np.ndarray) -> Iterator[None]:
        """Work done through this geometry inside the block is charged to ``tally`` (a private
        tally, see :meth:`private`) instead of this geometry's own."""
        own = self.args[7]
        before = own.copy()
        try:
            yield
        finally:
            tally += own - before
            own[:] = before

    def clearance(self, point: Sequence[float]) -> float:
        """Exact distance from a point to the nearest obstacle centre."""
        x, y = float(point[0]), float(point[1])
        return float(kernels.segment_mindis_exact(self.args, x, y, x, y))

    def segment_check(self, a: Sequence[float], b: Sequence[float], need: float = 0.0) -> float:
        """Exact clearance of segment a-b, or -1.0 if it is infeasible (or, with ``need`` above the
        minimum clearance, clears less than ``need``)."""
        return float(kernels.segment_check(self.args, float(a[0]), float(a[1]), float(b[0]), float(b[1]), need))

    def path_clearances(self, path: np.ndarray) -> np.ndarray:
        """Per-segment clearance of a polyline ``(n, 2)``; -1 marks infeasible segments."""
        return kernels.path_check(self.args, np.ascontiguousarray(path, dtype=np.float64))

    def segment_clears(self, a: Sequence[float], b: Sequence[float], need: float) -> bool:
        """True when segment a-b is feasible and clears ``need`` (the verdict of
        :meth:`segment_check`, measured no further than ``need``)."""
        return bool(kernels.segment_clears(self.args, float(a[0]), float(a[1]), float(b[0]), float(b[1]), need))

    def segment_check_capped(self, a: Sequence[float], b: Sequence[float], need: float, cap: float) -> float:
        """:meth:`segment_check` with the clearance capped at ``cap`` (-1.0 where it gives -1.0)."""
        return float(kernels.segment_check_capped(self.args, float(a[0]), float(a[1]), float(b[0]), float(b[1]),
                                                  need, cap))

    def path_clearances_capped(self, path: np.ndarray, cap: float) -> np.ndarray:
        """:meth:`path_clearances` with every clearance capped at ``cap`` (-1 where infeasible)."""
        return kernels.path_check_capped(self.args, np.ascontiguousarray(path, dtype=np.float64), float(cap))

    def path_mindis(self, path: np.ndarray, stop: float = 0.0) -> float:
        """Exact ``mindis`` of a polyline, -1.0 when it is infeasible; with ``stop > 0`` possibly
        (early) some value below ``stop`` once the path is known to clear less than that."""
        return float(kernels.path_min_clearance(self.args, np.ascontiguousarray(path, dtype=np.float64), stop))

    def mindis_exact(self, path: np.ndarray) -> float:
        """Exact ``mindis`` (Eq. 6) of a polyline, feasible or not."""
        return float(kernels.path_mindis_exact(self.args, np.ascontiguousarray(path, dtype=np.float64)))

    def nearest_feature(self, a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
        """``(clearance, t, qx, qy)``: the closest obstacle feature ``q`` seen along a-b and where
        on the segment (``a + t*(b - a)``) the distance to it is smallest."""
        c, t, qx, qy = kernels.nearest_feature(self.args, float(a[0]), float(a[1]), float(b[0]), float(b[1]))
        return float(c), float(t), float(qx), float(qy)
