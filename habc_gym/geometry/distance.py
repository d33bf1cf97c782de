"""The clearance field: Euclidean distance from every pixel centre to the nearest obstacle centre.

Obstacles are the centres of occupied pixels plus a ring of virtual occupied pixels just outside
the image (SPEC.md, Geometry), so every array here is the map padded by one pixel on each side:
map pixel ``(x, y)`` is padded cell ``[y + 1, x + 1]``.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import distance_transform_edt


class ClearanceField:
    """Padded occupancy, distance transform and nearest-obstacle (feature) transform of a grid.

    Attributes:
        occ: uint8 ``(H + 2, W + 2)``, 1 on obstacles (the ring included).
        dist: float64 ``(H + 2, W + 2)``, distance from each cell centre to the nearest obstacle centre.
        near_y, near_x: int32 ``(H + 2, W + 2)``, padded row/column of that nearest obstacle.
    """

    def __init__(self, occupied: np.ndarray) -> None:
        occupied = np.asarray(occupied, dtype=bool)
        h, w = occupied.shape
        padded = np.ones((h + 2, w + 2), dtype=bool)
        padded[1:-1, 1:-1] = occupied
        dist, (near_y, near_x) = distance_transform_edt(~padded, return_indices=True)
        self.occ = np.ascontiguousarray(padded, dtype=np.uint8)
        self.dist = np.ascontiguousarray(dist, dtype=np.float64)
        self.near_y = np.ascontiguousarray(near_y, dtype=np.int32)
        self.near_x = np.ascontiguousarray(near_x, dtype=np.int32)
        for array in (self.occ, self.dist, self.near_y, self.near_x):
            array.setflags(write=False)
        self.height = h
        self.width = w
        self._medial: dict[float, np.ndarray] = {}

    @property
    def map_clearance(self) -> np.ndarray:
        """Clearance of every map pixel centre, ``(H, W)`` (a view, read-only)."""
        return self.dist[1:-1, 1:-1]

    def medial_axis(self, min_gap: float = 2.0 * np.sqrt(2.0)) -> np.ndarray:
        """Map cells ``(H, W)`` on the medial axis of free space: a cell is on it when a 4-neighbour's
        nearest obstacle lies more than ``min_gap`` px from its own (the two sides of a corridor
        or a door meet there). Obstacle cells are never on it. Read-only; computed once per gap."""
        if min_gap in self._medial:
            return self._medial[min_gap]
        ny = self.near_y[1:-1, 1:-1].astype(np.int64)
        nx = self.near_x[1:-1, 1:-1].astype(np.int64)
        h, w = ny.shape
        mask = np.zeros((h, w), dtype=bool)
        for dy, dx in ((0, 1), (1, 0)):
            jump = (ny[:h - dy, :w - dx] - ny[dy:, dx:]) ** 2 + (nx[:h - dy, :w - dx] - nx[dy:, dx:]) ** 2 \
                > min_gap * min_gap
            mask[:h - dy, :w - dx] |= jump
            mask[dy:, dx:] |= jump
        mask &= self.map_clearance > 0
        mask.setflags(write=False)
        self._medial[min_gap] = mask
        return mask
