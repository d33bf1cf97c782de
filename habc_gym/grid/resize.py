"""Bring a map to the paper's ``size x size`` pixels without ever opening a wall.

Two ways, chosen by :func:`plan_standardise`:

* **crop** (no resampling): every side shorter than ``size`` is padded with occupied pixels (centred:
  the odd pixel goes to the bottom / right), then a ``size x size`` window is cut. Among all windows
  (containing every ``keep`` point, when given) the one with the most known-free pixels wins; ties go
  to the smallest row offset, then the smallest column offset. Deterministic, and it keeps as much of
  the map's open space as possible. ``method="auto"`` crops when the longer side is at most
  ``crop_tolerance`` (5 %) longer than ``size`` (Moving AI 512 -> 500), or shorter than ``size``.
* **scale**: pad to a square of side ``n = max(H, W)`` with occupied pixels (centred), then
  downscale by ``s = n / size`` (non-integer allowed) with the any-occupied rule: target pixel ``i``
  covers source rows ``floor(i*s) .. ceil((i+1)*s) - 1`` (same for columns; computed in exact integer
  arithmetic), and is occupied when ANY source pixel it covers is occupied. Target ``unknown`` is
  ``any(source unknown)`` among target pixels that cover no known obstacle ("after occupied"), so a
  grid read with either ``unknown`` policy keeps that policy.

Neither way frees an occupied source pixel: a cropped map is a window of the source and every
occupied source pixel lies in the cover of the target pixel that contains its centre. Walls get up to
one target pixel thicker when scaling. Cropping may cut a connection that ran outside the window, so
callers check that their start and goal stay connected.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from habc_gym.errors import InputError
from habc_gym.grid.gridmap import GridMap

__all__ = ["METHODS", "ResizePlan", "apply_plan", "plan_standardise", "standardise"]

METHODS = ("auto", "crop", "scale")
"""Accepted values of ``method``."""


@dataclass(frozen=True)
class ResizePlan:
    """What :func:`apply_plan` does to a grid of ``source_shape``.

    Attributes:
        method: ``"crop"`` (pad, then cut a window) or ``"scale"`` (pad to square, then any-occupied
            resampling).
        source_shape: ``(H, W)`` of the grid the plan was made for.
        size: target side (px).
        pad: occupied rows/columns added first: ``(top, bottom, left, right)``.
        window: ``(row, col)`` of the crop window's top-left pixel in padded coordinates
            (``(0, 0)`` when scaling).
        side: side of the padded square that is resampled (``size`` when cropping).
    """

    method: str
    source_shape: tuple[int, int]
    size: int
    pad: tuple[int, int, int, int]
    window: tuple[int, int]
    side: int

    @property
    def scale(self) -> float:
        """Source pixels per target pixel (1.0 when cropping)."""
        return self.side / self.size

    @property
    def padded_shape(self) -> tuple[int, int]:
        """Shape after padding, before the crop or resampling."""
        top, bottom, left, right = self.pad
        return self.source_shape[0] + top + bottom, self.source_shape[1] + left + right

    def to_target(self, x: float, y: float) -> tuple[float, float]:
        """Source pixel coordinates ``(x, y)`` to target pixel coordinates (pixel centres map to
        the centre of the target pixel that contains them when scaling)."""
        top, _, left, _ = self.pad
        xp, yp = x + left, y + top
        if self.method == "crop":
            return xp - self.window[1], yp - self.window[0]
        s = self.scale
        return (xp + 0.5) / s - 0.5, (yp + 0.5) / s - 0.5

    def describe(self) -> str:
        """One line saying what the plan does, for logs and READMEs."""
        h, w = self.source_shape
        top, bottom, left, right = self.pad
        padding = f"pad occupied top {top} bottom {bottom} left {left} right {right}, " if any(self.pad) else ""
        if self.method == "crop":
            r, c = self.window
            return (
                f"{w}x{h} -> {self.size}x{self.size}: {padding}crop rows {r}..{r + self.size - 1}, "
                f"columns {c}..{c + self.size - 1} (padded coordinates)"
            )
        return (
            f"{w}x{h} -> {self.size}x{self.size}: {padding}downscale {self.side}/{self.size} = "
            f"{self.scale:.6g} any-occupied"
        )


def plan_standardise(
    grid: GridMap,
    size: int = 500,
    keep: Sequence[tuple[float, float]] | None = None,
    *,
    method: str = "auto",
    crop_tolerance: float = 0.05,
) -> ResizePlan:
    """Decide how to bring ``grid`` to ``size x size`` (see the module docstring).

    Args:
        grid: the source map.
        size: target side in pixels.
        keep: source points ``(x, y)`` a crop window must contain (ignored when scaling, which
            keeps everything).
        method: ``"auto"``, ``"crop"`` or ``"scale"``.
        crop_tolerance: with ``"auto"``, crop when ``max(H, W) <= size * (1 + crop_tolerance)``.

    Returns:
        The plan.

    Raises:
        InputError: bad ``size``, ``method`` or ``crop_tolerance``, a ``keep`` point off the map, or
            no crop window holding every ``keep`` point.
    """
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size <= 0:
        raise InputError(f"size={size!r}: expected a positive integer")
    size = int(size)
    if method not in METHODS:
        raise InputError(f"method={method!r}: expected one of {', '.join(map(repr, METHODS))}")
    if not (isinstance(crop_tolerance, (int, float)) and math.isfinite(crop_tolerance) and crop_tolerance >= 0):
        raise InputError(f"crop_tolerance={crop_tolerance!r}: expected a finite number >= 0")
    points = _keep_pixels(grid, keep)
    h, w = grid.shape
    if method == "auto":
        method = "crop" if max(h, w) <= size * (1.0 + crop_tolerance) else "scale"

    if method == "scale":
        side = max(h, w)
        top, left = (side - h) // 2, (side - w) // 2
        return ResizePlan("scale", (h, w), size, (top, side - h - top, left, side - w - left), (0, 0), side)

    top = max(0, (size - h) // 2)
    bottom = max(0, size - h - top)
    left = max(0, (size - w) // 2)
    right = max(0, size - w - left)
    pad = (top, bottom, left, right)
    window = _best_window(grid, size, pad, [(r + top, c + left) for r, c in points])
    return ResizePlan("crop", (h, w), size, pad, window, size)


def apply_plan(grid: GridMap, plan: ResizePlan) -> GridMap:
    """Carry out a :class:`ResizePlan` made for a grid of this shape.

    Args:
        grid: the source map (shape ``plan.source_shape``).
        plan: from :func:`plan_standardise`.

    Returns:
        The ``plan.size x plan.size`` grid; resolution multiplied by ``plan.scale``, origin moved to
        the new lower-left corner (rotated by the origin's yaw).

    Raises:
        InputError: the grid's shape is not the plan's.
    """
    if grid.shape != plan.source_shape:
        raise InputError(f"{grid.source}: grid shape {grid.shape}, expected the plan's {plan.source_shape}")
    top, bottom, left, right = plan.pad
    widths = ((top, bottom), (left, right))
    occupied = np.pad(grid.occupied, widths, constant_values=True)
    unknown = np.pad(grid.unknown, widths, constant_values=False)
    if plan.method == "crop":
        r, c = plan.window
        occupied = occupied[r : r + plan.size, c : c + plan.size]
        unknown = unknown[r : r + plan.size, c : c + plan.size]
    else:
        known_obstacle = occupied & ~unknown
        occupied = _any_occupied(occupied, plan.size)
        unknown = _any_occupied(unknown, plan.size) & ~_any_occupied(known_obstacle, plan.size)

    # New lower-left corner, in source pixels from the source's lower-left corner.
    padded_h = plan.padded_shape[0]
    row0, col0 = plan.window
    dx = col0 - left
    dy = (padded_h - row0 - plan.side) - bottom
    res = grid.resolution
    x0, y0, yaw = grid.origin
    cos, sin = math.cos(yaw), math.sin(yaw)
    origin = (x0 + res * (cos * dx - sin * dy), y0 + res * (sin * dx + cos * dy), yaw)
    source = f"{grid.source} [standardised: {plan.describe()}]"
    return GridMap(occupied, resolution=res * plan.scale, origin=origin, source=source, unknown=unknown)


def standardise(
    grid: GridMap,
    size: int = 500,
    keep: Sequence[tuple[float, float]] | None = None,
    *,
    method: str = "auto",
    crop_tolerance: float = 0.05,
) -> GridMap:
    """Bring ``grid`` to ``size x size`` pixels without freeing any occupied pixel.

    See the module docstring for the rules; :func:`plan_standardise` tells what this will do.

    Args:
        grid: the source map.
        size: target side in pixels (the paper uses 500).
        keep: source points ``(x, y)`` a crop window must contain.
        method: ``"auto"`` (crop when at most ``crop_tolerance`` larger, else scale), ``"crop"`` or
            ``"scale"``.
        crop_tolerance: see ``method``.

    Returns:
        The new grid.

    Raises:
        InputError: see :func:`plan_standardise`.
    """
    plan = plan_standardise(grid, size, keep, method=method, crop_tolerance=crop_tolerance)
    return apply_plan(grid, plan)


# --------------------------------------------------------------------------------------------------


def _keep_pixels(grid: GridMap, keep: Sequence[tuple[float, float]] | None) -> list[tuple[int, int]]:
    """``(row, col)`` of the pixel holding each keep point."""
    if keep is None:
        return []
    pixels = []
    for point in keep:
        try:
            x, y = (float(v) for v in point)
        except (TypeError, ValueError):
            raise InputError(f"keep point {point!r}: expected (x, y) numbers") from None
        if not (math.isfinite(x) and math.isfinite(y) and grid.contains(x, y)):
            raise InputError(f"keep point {point!r}: expected a point on the {grid.width}x{grid.height} map")
        pixels.append((min(int(math.floor(y + 0.5)), grid.height - 1), min(int(math.floor(x + 0.5)), grid.width - 1)))
    return pixels


def _best_window(
    grid: GridMap, size: int, pad: tuple[int, int, int, int], keep: list[tuple[int, int]]
) -> tuple[int, int]:
    """Top-left ``(row, col)`` of the ``size`` window with the most known-free pixels."""
    top, bottom, left, right = pad
    free = np.pad(~grid.occupied & ~grid.unknown, ((top, bottom), (left, right)), constant_values=False)
    hp, wp = free.shape
    n_rows, n_cols = hp - size + 1, wp - size + 1
    integral = np.zeros((hp + 1, wp + 1), dtype=np.int64)
    integral[1:, 1:] = free.cumsum(axis=0, dtype=np.int64).cumsum(axis=1)
    counts = integral[size:, size:] - integral[:n_rows, size:] - integral[size:, :n_cols] + integral[:n_rows, :n_cols]
    allowed = np.ones_like(counts, dtype=bool)
    rows, cols = np.arange(n_rows)[:, None], np.arange(n_cols)[None, :]
    for r, c in keep:
        allowed &= (rows <= r) & (r < rows + size) & (cols <= c) & (c < cols + size)
    if not allowed.any():
        raise InputError(f"{grid.source}: no {size}x{size} window contains every keep point {keep} (row, col)")
    scores = np.where(allowed, counts, -1)
    flat = int(np.argmax(scores))  # first maximum in row-major order: smallest row, then column
    return flat // n_cols, flat % n_cols


def _cover(n: int, size: int) -> tuple[np.ndarray, np.ndarray]:
    """Source index ranges ``[lo, hi)`` each of ``size`` target cells covers along a side of ``n``."""
    i = np.arange(size, dtype=np.int64)
    lo = (i * n) // size
    hi = -((-(i + 1) * n) // size)
    return lo, hi


def _any_occupied(mask: np.ndarray, size: int) -> np.ndarray:
    """Square ``mask`` (n x n) to ``size x size``: True where any covered source cell is True."""
    n = mask.shape[0]
    lo, hi = _cover(n, size)
    sums = np.zeros((n + 1, mask.shape[1]), dtype=np.int64)
    np.cumsum(mask, axis=0, dtype=np.int64, out=sums[1:])
    rows = (sums[hi] - sums[lo]) > 0  # (size, n)
    sums = np.zeros((size, n + 1), dtype=np.int64)
    np.cumsum(rows, axis=1, dtype=np.int64, out=sums[:, 1:])
    return (sums[:, hi] - sums[:, lo]) > 0
