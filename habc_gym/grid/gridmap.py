"""The one occupancy-grid type every loader returns and every algorithm reads."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from habc_gym.errors import MapError


@dataclass(frozen=True, eq=False)
class GridMap:
    """A 2D occupancy grid.

    Pixel coordinates: ``x`` is the column (rightwards), ``y`` the row (downwards), the origin at
    the centre of the top-left pixel, so pixel ``(x, y)`` is ``occupied[y, x]``.

    Attributes:
        occupied: bool array ``(H, W)``; True where the robot may not be (unknown cells included
            when the loader was told to treat them as occupied, the default).
        resolution: metres per pixel (1.0 when the source does not say).
        origin: ROS ``(x, y, yaw)`` of the lower-left pixel's corner in metres.
        source: where the map came from, for messages.
        unknown: bool array ``(H, W)`` of cells the source marks unknown (all False if none).
    """

    occupied: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    source: str = "<array>"
    unknown: np.ndarray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        occ = np.ascontiguousarray(self.occupied, dtype=bool)
        if occ.ndim != 2 or occ.size == 0:
            raise MapError(f"{self.source}: occupancy must be a non-empty 2D array, got shape {occ.shape}")
        occ.setflags(write=False)
        object.__setattr__(self, "occupied", occ)
        unknown = np.zeros_like(occ) if self.unknown is None else np.ascontiguousarray(self.unknown, dtype=bool)
        if unknown.shape != occ.shape:
            raise MapError(f"{self.source}: unknown mask shape {unknown.shape} != {occ.shape}")
        unknown.setflags(write=False)
        object.__setattr__(self, "unknown", unknown)

    @property
    def height(self) -> int:
        """Rows."""
        return int(self.occupied.shape[0])

    @property
    def width(self) -> int:
        """Columns."""
        return int(self.occupied.shape[1])

    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)``."""
        return self.height, self.width

    def contains(self, x: float, y: float) -> bool:
        """True when the point lies on the map (within half a pixel of a pixel centre)."""
        return -0.5 <= x <= self.width - 0.5 and -0.5 <= y <= self.height - 0.5

    def is_occupied(self, x: float, y: float) -> bool:
        """Occupancy of the pixel containing ``(x, y)``; off the map counts as occupied."""
        if not self.contains(x, y):
            return True
        col = min(int(np.floor(x + 0.5)), self.width - 1)
        row = min(int(np.floor(y + 0.5)), self.height - 1)
        return bool(self.occupied[row, col])

    def pixel_to_world(self, x: float | np.ndarray, y: float | np.ndarray) -> tuple[float, float]:
        """Pixel coordinates to ROS map-frame metres (scalars or arrays).

        ROS ``map_server``: image row 0 is the top and world ``y`` grows upwards; ``origin`` is the
        world pose ``(x, y, yaw)`` of the lower-left pixel's lower-left corner, the image rotated
        by ``yaw`` (counter-clockwise) about it. Pixel ``(x, y)`` (its centre) lies
        ``((x + 0.5) * resolution, (height - 0.5 - y) * resolution)`` from that corner in the
        image's own axes.
        """
        u = (np.asarray(x, dtype=np.float64) + 0.5) * self.resolution
        v = (self.height - 0.5 - np.asarray(y, dtype=np.float64)) * self.resolution
        ox, oy, yaw = self.origin
        if yaw == 0.0:
            wx, wy = ox + u, oy + v
        else:
            c, s = math.cos(yaw), math.sin(yaw)
            wx, wy = ox + c * u - s * v, oy + s * u + c * v
        if np.ndim(wx) == 0:
            return float(wx), float(wy)
        return wx, wy

    def world_to_pixel(self, wx: float | np.ndarray, wy: float | np.ndarray) -> tuple[float, float]:
        """ROS map-frame metres to pixel coordinates; inverse of :meth:`pixel_to_world`."""
        ox, oy, yaw = self.origin
        dx, dy = np.asarray(wx, dtype=np.float64) - ox, np.asarray(wy, dtype=np.float64) - oy
        if yaw != 0.0:
            c, s = math.cos(yaw), math.sin(yaw)
            dx, dy = c * dx + s * dy, -s * dx + c * dy
        x = dx / self.resolution - 0.5
        y = self.height - 0.5 - dy / self.resolution
        if np.ndim(x) == 0:
            return float(x), float(y)
        return x, y

    def path_to_world(self, path: np.ndarray) -> np.ndarray:
        """A pixel path ``(n, 2)`` as ``(n, 2)`` map-frame metres (:meth:`pixel_to_world`)."""
        path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        wx, wy = self.pixel_to_world(path[:, 0], path[:, 1])
        return np.column_stack([wx, wy])
