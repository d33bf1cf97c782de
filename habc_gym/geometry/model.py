"""The feasibility model of a map: its clearance field, minimum clearance, minimum segment length
and sample step, and the one door to the kernels of :mod:`habc_gym.geometry.kernels`.

A :class:`Geometry` packs the field's arrays and the three numbers once (:attr:`Geometry.args`)
and answers the questions the search asks from Python. Numba code (RRT*, the roadmap, the
operators' own moves) takes ``args`` as one argument and hands it on to the kernels; nothing
outside this package unpacks it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from habc_gym.geometry import kernels
from habc_gym.geometry.distance import ClearanceField


class Geometry:
    """A clearance field with the feasibility model the checks apply.

    Args:
        field: the map's clearance field.
        min_clearance: a point is feasible when it clears at least this (px).
        min_segment: segments shorter than this (px) are infeasible (0: none).
        step: sample spacing along segments (px); any value <= 1 keeps the checks exact.

    Attributes:
        args: the kernels' geometry argument (:func:`habc_gym.geometry.kernels.pack`).
    """

    def __init__(self, field: ClearanceField, min_clearance: float, min_segment: float = 0.0,
                 step: float = kernels.SAMPLE_STEP) -> None:
        self.field = field
        self.min_clearance = float(min_clearance)
        self.min_segment = float(min_segment)
        self.step = float(step)
        self.args = kernels.pack(field, self.min_clearance, self.min_segment, self.step)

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
