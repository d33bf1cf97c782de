"""NumPy ``.npy`` maps: a 2D bool array, or a numeric one of only 0 and 1 (True / 1 = obstacle)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from habc_gym.grid.gridmap import GridMap
from habc_gym.grid.io.files import check_cells, fail, one_line

__all__ = ["load_npy"]


def load_npy(path: Path, max_cells: int) -> GridMap:
    """A ``.npy`` map, its shape and dtype checked from the header before the array is read."""
    try:
        with path.open("rb") as fh:
            version = np.lib.format.read_magic(fh)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
            else:
                shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
    except OSError as exc:
        raise fail(path, f"cannot be read ({exc.strerror or exc}), expected a .npy file") from exc
    except (ValueError, EOFError, SyntaxError) as exc:
        raise fail(path, f"not a valid .npy file ({one_line(exc, 120)}), expected a 2D bool array") from exc
    if len(shape) != 2:
        raise fail(path, f"array has shape {tuple(shape)}, expected a 2D array (rows, columns)")
    if dtype.hasobject or dtype.fields is not None:
        raise fail(path, f"array dtype {dtype}, expected bool or 0/1 numbers")
    if dtype.kind not in "biuf":
        raise fail(path, f"array dtype {dtype}, expected bool or 0/1 numbers")
    check_cells(path, int(shape[0]), int(shape[1]), max_cells)
    try:
        array = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise fail(path, f"corrupt .npy file ({one_line(exc, 120)}), expected a 2D bool array") from exc
    if array.dtype.kind == "b":
        return GridMap(array, source=str(path))
    if array.dtype.kind == "f" and not np.isfinite(array).all():
        bad = tuple(int(v) for v in np.argwhere(~np.isfinite(array))[0])
        raise fail(path, f"value {array[bad].item()} at (row, col) {bad}, expected finite 0/1 values")
    not_binary = (array != 0) & (array != 1)
    if not_binary.any():
        bad = tuple(int(v) for v in np.argwhere(not_binary)[0])
        raise fail(path, f"value {array[bad].item()!r} at (row, col) {bad}, expected only 0 (free) and 1 (obstacle)")
    return GridMap(array == 1, source=str(path))
