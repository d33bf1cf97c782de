"""Map files in, :class:`~habc_gym.grid.gridmap.GridMap` out; Moving AI scenarios; PNG out.

Formats read by :func:`load_map` (chosen by the file's extension, case-insensitive):

* ROS ``map_server`` YAML (``.yaml``/``.yml``) plus the image it names (relative to the YAML's
  folder unless absolute). Keys: ``image`` (required), ``resolution``, ``origin``, ``negate``,
  ``occupied_thresh``, ``free_thresh``, ``mode``. Missing optional keys take map_server's defaults
  (resolution 1.0 here, origin ``[0, 0, 0]``, negate 0, 0.65, 0.196, ``trinary``). ``mode: scale``
  and ``mode: raw`` are accepted but read like ``trinary``: we only need occupied / free / unknown,
  and the thresholds decide that the same way in every mode.
* Bare images (``.png``, ``.pgm``, ``.ppm``, ``.pnm``, ``.bmp``, ``.jpg``, ``.jpeg``) read with
  map_server's defaults (negate 0, occupied_thresh 0.65, free_thresh 0.196). Colour channels are
  averaged (alpha dropped), as map_server does; EXIF orientation is ignored, as map_server does.
  8-bit samples are used as they are; other sample ranges (16-bit PNG, PNM with ``maxval`` other than
  255) are first scaled to 0..255 in float64.
* Moving AI ``.map`` (``type octile``, ``height H``, ``width W``, ``map``, then H rows of W
  characters; LF or CRLF). ``.`` ``G`` ``S`` are passable; ``@`` ``O`` ``T`` ``W`` blocked; any
  other character is a corrupt file.
* ``.npy``: a 2D bool array, or a numeric one holding only 0 and 1 (True / 1 = obstacle).

Occupancy of an image pixel with value ``v`` (float64, as map_server reads it):
``p = (255 - v) / 255`` (``p = v / 255`` with negate); occupied when ``p > occupied_thresh``,
free when ``p < free_thresh``, unknown otherwise. Grey 205 gives ``p = 0.19608 > 0.196``: unknown.

Every problem with a file raises :class:`~habc_gym.errors.MapError` whose message is one line naming
the file, the bad value and what was expected; a bad keyword argument raises
:class:`~habc_gym.errors.InputError`. The loader never resizes (see :mod:`habc_gym.grid.resize`).

One module per format: :mod:`~habc_gym.grid.io.image` (images, the occupancy rule, PNG out),
:mod:`~habc_gym.grid.io.ros` (map_server YAML), :mod:`~habc_gym.grid.io.movingai` (``.map`` and
``.scen``) and :mod:`~habc_gym.grid.io.npy`; :mod:`~habc_gym.grid.io.files` holds what they share.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from habc_gym.errors import InputError
from habc_gym.grid.gridmap import GridMap
from habc_gym.grid.io.files import check_file, fail
from habc_gym.grid.io.image import (
    DEFAULT_FREE_THRESH,
    DEFAULT_OCCUPIED_THRESH,
    IMAGE_SUFFIXES,
    PNG_FREE,
    PNG_OCCUPIED,
    PNG_UNKNOWN,
    image_map,
    save_map_png,
)
from habc_gym.grid.io.movingai import Scenario, load_movingai, load_scen
from habc_gym.grid.io.npy import load_npy
from habc_gym.grid.io.ros import ROS_MODES, YAML_SUFFIXES, read_ros_yaml

__all__ = [
    "DEFAULT_FREE_THRESH",
    "DEFAULT_MAX_CELLS",
    "DEFAULT_OCCUPIED_THRESH",
    "IMAGE_SUFFIXES",
    "MAP_SUFFIXES",
    "PNG_FREE",
    "PNG_OCCUPIED",
    "PNG_UNKNOWN",
    "ROS_MODES",
    "Scenario",
    "UNKNOWN_MODES",
    "YAML_SUFFIXES",
    "load_map",
    "load_scen",
    "resolve_map",
    "save_map_png",
]

DEFAULT_MAX_CELLS = 25_000_000
"""Refuse maps with more cells than this (5000 x 5000) unless told otherwise."""

MAP_SUFFIXES = (*YAML_SUFFIXES, *IMAGE_SUFFIXES, ".map", ".npy")
"""Every extension :func:`load_map` reads."""

UNKNOWN_MODES = ("occupied", "free")


def _check_unknown(unknown: str) -> bool:
    """Validate the ``unknown`` option; True when unknown cells count as occupied."""
    if unknown not in UNKNOWN_MODES:
        raise InputError(f"unknown={unknown!r}: expected one of {', '.join(map(repr, UNKNOWN_MODES))}")
    return unknown == "occupied"


def _check_threshold_arg(name: str, value: float | None) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= float(value) <= 1.0:
        raise InputError(f"{name}={value!r}: expected a number in [0, 1]")
    return float(value)


def _check_negate_arg(value: bool | int | None) -> bool | None:
    if value is None:
        return None
    if value not in (0, 1) or not isinstance(value, (bool, int)):
        raise InputError(f"negate={value!r}: expected 0, 1, True or False")
    return bool(value)


def load_map(
    path: str | os.PathLike[str],
    *,
    unknown: str = "occupied",
    negate: bool | int | None = None,
    occupied_thresh: float | None = None,
    free_thresh: float | None = None,
    max_cells: int = DEFAULT_MAX_CELLS,
) -> GridMap:
    """Read a map file into a :class:`GridMap` (never resized).

    Args:
        path: a ROS ``.yaml``/``.yml``, an image (``.png``, ``.pgm``, ``.bmp``, ``.jpg``, ...), a
            Moving AI ``.map`` or a ``.npy`` array.
        unknown: ``"occupied"`` (default) or ``"free"``: what unknown cells of an image map
            count as. The ``unknown`` mask of the result marks them either way.
        negate: overrides the YAML's ``negate`` (images only).
        occupied_thresh: overrides the YAML's / default ``occupied_thresh`` (images only).
        free_thresh: overrides the YAML's / default ``free_thresh`` (images only).
        max_cells: refuse maps with more cells than this; checked from the header where the format
            has one, before the pixels are decoded.

    Returns:
        The grid; ``resolution`` and ``origin`` come from the YAML (1.0 and ``(0, 0, 0)`` for
        other formats), ``source`` is the path as given.

    Raises:
        MapError: the file is missing, a directory, of an unknown type, unreadable, corrupt, empty,
            larger than ``max_cells``, or a YAML with a missing ``image`` or bad values.
        InputError: a keyword argument has a bad value.
    """
    unknown_occupied = _check_unknown(unknown)
    negate_arg = _check_negate_arg(negate)
    occ_arg = _check_threshold_arg("occupied_thresh", occupied_thresh)
    free_arg = _check_threshold_arg("free_thresh", free_thresh)
    if isinstance(max_cells, bool) or not isinstance(max_cells, int) or max_cells <= 0:
        raise InputError(f"max_cells={max_cells!r}: expected a positive integer")

    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"map path {path!r}: expected a file path (str or os.PathLike)")
    path = Path(path)
    check_file(path)
    suffix = path.suffix.lower()
    if suffix == ".map":
        return load_movingai(path, max_cells)
    if suffix == ".npy":
        return load_npy(path, max_cells)
    if suffix in YAML_SUFFIXES:
        meta = read_ros_yaml(path)
        image_path = meta.image
        resolution, origin = meta.resolution, meta.origin
        yaml_negate, yaml_occ, yaml_free = meta.negate, meta.occupied_thresh, meta.free_thresh
    elif suffix in IMAGE_SUFFIXES:
        image_path = path
        resolution, origin = 1.0, (0.0, 0.0, 0.0)
        yaml_negate, yaml_occ, yaml_free = False, DEFAULT_OCCUPIED_THRESH, DEFAULT_FREE_THRESH
    else:
        raise fail(path, f"unknown map extension {path.suffix!r}, expected one of {', '.join(MAP_SUFFIXES)}")
    return image_map(path, image_path, resolution=resolution, origin=origin,
                     negate=yaml_negate if negate_arg is None else negate_arg,
                     occupied_thresh=yaml_occ if occ_arg is None else occ_arg,
                     free_thresh=yaml_free if free_arg is None else free_arg,
                     unknown_occupied=unknown_occupied, max_cells=max_cells)


def resolve_map(map: str | os.PathLike[str] | GridMap | np.ndarray, unknown: str = "occupied") -> GridMap:
    """A GridMap from a map file (read by :func:`load_map`), a GridMap (returned as it is) or a 2D
    boolean array (True = obstacle).

    Raises:
        InputError: ``map`` is none of these.
        MapError: the file cannot be read (see :func:`load_map`).
    """
    if isinstance(map, GridMap):
        return map
    if isinstance(map, np.ndarray):
        return GridMap(map.astype(bool))
    if isinstance(map, (str, os.PathLike)):
        return load_map(map, unknown=unknown)
    raise InputError(f"map {map!r}: expected a file path, a GridMap or a 2D boolean array")
