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

Occupancy of an image pixel with value ``v`` (float64, exactly as ``tools/check_path.py``):
``p = (255 - v) / 255`` (``p = v / 255`` with negate); occupied when ``p > occupied_thresh``,
free when ``p < free_thresh``, unknown otherwise. Grey 205 gives ``p = 0.19608 > 0.196``: unknown.

Every problem with a file raises :class:`~habc_gym.errors.MapError` whose message is one line naming
the file, the bad value and what was expected; a bad keyword argument raises
:class:`~habc_gym.errors.InputError`. The loader never resizes (see :mod:`habc_gym.grid.resize`).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from habc_gym.errors import InputError, MapError
from habc_gym.grid.gridmap import GridMap

__all__ = [
    "DEFAULT_FREE_THRESH",
    "DEFAULT_MAX_CELLS",
    "DEFAULT_OCCUPIED_THRESH",
    "IMAGE_SUFFIXES",
    "MAP_SUFFIXES",
    "Scenario",
    "load_map",
    "load_scen",
    "resolve_map",
    "save_map_png",
]

DEFAULT_OCCUPIED_THRESH = 0.65
"""map_server's default ``occupied_thresh``."""
DEFAULT_FREE_THRESH = 0.196
"""map_server's default ``free_thresh``."""
DEFAULT_MAX_CELLS = 25_000_000
"""Refuse maps with more cells than this (5000 x 5000) unless told otherwise."""

IMAGE_SUFFIXES = (".png", ".pgm", ".ppm", ".pnm", ".bmp", ".jpg", ".jpeg")
YAML_SUFFIXES = (".yaml", ".yml")
MAP_SUFFIXES = (*YAML_SUFFIXES, *IMAGE_SUFFIXES, ".map", ".npy")
"""Every extension :func:`load_map` reads."""

UNKNOWN_MODES = ("occupied", "free")
ROS_MODES = ("trinary", "scale", "raw")

# Moving AI terrain: passable / blocked characters (SPEC "Map formats").
_PASSABLE = b".GS"
_BLOCKED = b"@OTW"
# Byte -> 0 passable, 1 blocked, 2 invalid.
_MAI_TABLE = np.full(256, 2, dtype=np.uint8)
_MAI_TABLE[np.frombuffer(_PASSABLE, dtype=np.uint8)] = 0
_MAI_TABLE[np.frombuffer(_BLOCKED, dtype=np.uint8)] = 1

# Bytes read first to find an image's size (and a Moving AI header's slack).
_HEADER_BYTES = 1 << 16

# Values save_map_png writes.
PNG_OCCUPIED, PNG_FREE, PNG_UNKNOWN = 0, 254, 205


# --------------------------------------------------------------------------------------------------
# Small helpers


def _one_line(text: object, limit: int = 300) -> str:
    """Collapse any text (an exception message, a repr) onto one short line."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


def _fail(path: Path | str, what: str) -> MapError:
    """A :class:`MapError` whose single-line message starts with the file name."""
    return MapError(_one_line(f"{path}: {what}", limit=600))


def _check_file(path: Path) -> None:
    """Raise :class:`MapError` unless ``path`` names an existing regular file."""
    if not path.exists():
        raise _fail(path, "no such file, expected a map file")
    if path.is_dir():
        raise _fail(path, "is a directory, expected a map file")
    if not path.is_file():
        raise _fail(path, "is not a regular file, expected a map file")


def _read_bytes(path: Path, limit: int | None = None) -> bytes:
    """Read a file (its first ``limit`` bytes when given), turning OS errors into :class:`MapError`."""
    try:
        with path.open("rb") as fh:
            return fh.read() if limit is None else fh.read(limit)
    except OSError as exc:
        raise _fail(path, f"cannot be read ({exc.strerror or exc}), expected a readable map file") from exc


def _check_cells(path: Path, height: int, width: int, max_cells: int) -> None:
    """Reject empty and absurdly large maps before anything is allocated."""
    if height <= 0 or width <= 0:
        raise _fail(path, f"empty map ({width} x {height} px), expected at least 1 x 1")
    if height * width > max_cells:
        raise _fail(
            path,
            f"map is {width} x {height} = {height * width} cells, expected at most max_cells={max_cells}",
        )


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


# --------------------------------------------------------------------------------------------------
# Public API: maps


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
        unknown: ``"occupied"`` (default, SPEC) or ``"free"``: what unknown cells of an image map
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
    _check_file(path)
    suffix = path.suffix.lower()
    if suffix == ".map":
        return _load_movingai(path, max_cells)
    if suffix == ".npy":
        return _load_npy(path, max_cells)
    if suffix in YAML_SUFFIXES:
        meta = _read_ros_yaml(path)
        image_path = meta.image
        if not image_path.is_file():
            state = "is a directory" if image_path.is_dir() else "not found"
            raise _fail(path, f"image {str(image_path)!r} {state}, expected an image file (relative to the YAML)")
        if image_path.suffix.lower() not in IMAGE_SUFFIXES:
            raise _fail(
                path,
                f"image {str(image_path)!r} has extension {image_path.suffix!r}, expected one of "
                f"{', '.join(IMAGE_SUFFIXES)}",
            )
        resolution, origin = meta.resolution, meta.origin
        yaml_negate, yaml_occ, yaml_free = meta.negate, meta.occupied_thresh, meta.free_thresh
    elif suffix in IMAGE_SUFFIXES:
        image_path = path
        resolution, origin = 1.0, (0.0, 0.0, 0.0)
        yaml_negate, yaml_occ, yaml_free = False, DEFAULT_OCCUPIED_THRESH, DEFAULT_FREE_THRESH
    else:
        raise _fail(path, f"unknown map extension {path.suffix!r}, expected one of {', '.join(MAP_SUFFIXES)}")

    neg = yaml_negate if negate_arg is None else negate_arg
    occ_t = yaml_occ if occ_arg is None else occ_arg
    free_t = yaml_free if free_arg is None else free_arg
    if free_t > occ_t:
        raise _fail(path, f"free_thresh {free_t} > occupied_thresh {occ_t}, expected free_thresh <= occupied_thresh")

    value = _read_image(image_path, max_cells)
    p = value / 255.0 if neg else (255.0 - value) / 255.0
    occupied = p > occ_t
    free = p < free_t
    unknown_mask = ~(occupied | free)
    if unknown_occupied:
        occupied = occupied | unknown_mask
    return GridMap(occupied, resolution=resolution, origin=origin, source=str(path), unknown=unknown_mask)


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


def save_map_png(grid: GridMap, path: str | os.PathLike[str]) -> None:
    """Write a grid as an 8-bit grey PNG: 0 occupied, 254 free, 205 unknown.

    Read back with :func:`load_map` (bare-image rule) and the same ``unknown`` policy the grid was
    built with, the file gives the same ``occupied`` and ``unknown`` arrays. Resolution and origin
    are not stored (a PNG has no place for them).

    Args:
        grid: the map to write.
        path: the ``.png`` file to create or overwrite.

    Raises:
        InputError: ``path`` does not end in ``.png``.
        MapError: the file cannot be written.
    """
    import cv2

    path = Path(path)
    if path.suffix.lower() != ".png":
        raise InputError(f"{path}: save_map_png writes PNG files, expected a path ending in .png")
    image = np.full(grid.shape, PNG_FREE, dtype=np.uint8)
    image[grid.occupied] = PNG_OCCUPIED
    image[grid.unknown] = PNG_UNKNOWN
    ok, encoded = cv2.imencode(".png", image, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    if not ok:  # pragma: no cover - cv2 encodes any uint8 2D array
        raise _fail(path, "PNG encoding failed")
    try:
        path.write_bytes(encoded.tobytes())
    except OSError as exc:
        raise _fail(path, f"cannot be written ({exc.strerror or exc})") from exc


# --------------------------------------------------------------------------------------------------
# ROS YAML


@dataclass(frozen=True)
class _RosMeta:
    image: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _read_ros_yaml(path: Path) -> _RosMeta:
    """Parse and validate a map_server YAML (``yaml.safe_load`` only)."""
    import yaml

    text = _read_bytes(path)
    try:
        meta = yaml.safe_load(text.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise _fail(path, f"not UTF-8 text ({exc.reason} at byte {exc.start}), expected a YAML file") from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or exc
        raise _fail(path, f"invalid YAML{where} ({problem}), expected a map_server YAML mapping") from exc
    if meta is None:
        raise _fail(path, "empty YAML, expected a map_server mapping with an 'image' key")
    if not isinstance(meta, dict):
        raise _fail(path, f"YAML holds a {type(meta).__name__}, expected a mapping with an 'image' key")

    image = meta.get("image")
    if image is None:
        raise _fail(path, "YAML has no 'image' key, expected image: <file next to the YAML>")
    if not isinstance(image, str) or not image.strip():
        raise _fail(path, f"image {image!r}: expected a non-empty file name string")

    resolution = meta.get("resolution", 1.0)
    if not _is_number(resolution) or resolution <= 0:
        raise _fail(path, f"resolution {resolution!r}: expected a positive number (metres per pixel)")

    origin = meta.get("origin", [0.0, 0.0, 0.0])
    if not isinstance(origin, (list, tuple)) or len(origin) not in (2, 3) or not all(_is_number(v) for v in origin):
        raise _fail(path, f"origin {origin!r}: expected [x, y, yaw] numbers")
    origin3 = (float(origin[0]), float(origin[1]), float(origin[2]) if len(origin) == 3 else 0.0)

    negate = meta.get("negate", 0)
    if isinstance(negate, float) and negate in (0.0, 1.0):
        negate = int(negate)
    if negate not in (0, 1) or not isinstance(negate, (int, bool)):
        raise _fail(path, f"negate {negate!r}: expected 0 or 1")

    thresholds = {}
    for key, default in (("occupied_thresh", DEFAULT_OCCUPIED_THRESH), ("free_thresh", DEFAULT_FREE_THRESH)):
        value = meta.get(key, default)
        if not _is_number(value) or not 0.0 <= value <= 1.0:
            raise _fail(path, f"{key} {value!r}: expected a number in [0, 1]")
        thresholds[key] = float(value)

    mode = meta.get("mode", "trinary")
    if not isinstance(mode, str) or mode.lower() not in ROS_MODES:
        raise _fail(path, f"mode {mode!r}: expected one of {', '.join(ROS_MODES)}")

    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = path.parent / image_path
    return _RosMeta(
        image=image_path,
        resolution=float(resolution),
        origin=origin3,
        negate=bool(negate),
        occupied_thresh=thresholds["occupied_thresh"],
        free_thresh=thresholds["free_thresh"],
        mode=mode.lower(),
    )


# --------------------------------------------------------------------------------------------------
# Images


@dataclass(frozen=True)
class _ImageHeader:
    kind: str
    width: int
    height: int
    maxval: int | None = None  # PNM only


def _image_header(path: Path, data: bytes) -> _ImageHeader:
    """Width and height from the file's header, identified by its magic bytes, not its name."""
    if data.startswith(b"\x89PNG\r\n\x1a\n"):
        if len(data) < 24 or data[12:16] != b"IHDR":
            raise _fail(path, "corrupt PNG (no IHDR chunk), expected a readable image")
        width, height = struct.unpack(">II", data[16:24])
        return _ImageHeader("PNG", width, height)
    if len(data) >= 2 and data[:1] == b"P" and data[1:2] in b"123456":
        return _pnm_header(path, data)
    if data.startswith(b"BM"):
        if len(data) < 26:
            raise _fail(path, "corrupt BMP (header cut short), expected a readable image")
        (dib_size,) = struct.unpack("<I", data[14:18])
        if dib_size == 12:
            width, height = struct.unpack("<HH", data[18:22])
        else:
            width, height = struct.unpack("<ii", data[18:26])
        return _ImageHeader("BMP", abs(width), abs(height))
    if data.startswith(b"\xff\xd8"):
        return _jpeg_header(path, data)
    raise _fail(path, f"unrecognised image data (starts {data[:8]!r}), expected a PNG, PGM/PPM, BMP or JPEG image")


_PNM_TOKEN = re.compile(rb"(?:\s|#[^\n\r]*[\n\r])*([0-9]+)")


def _pnm_header(path: Path, data: bytes) -> _ImageHeader:
    pos = 2
    values = []
    count = 2 if data[1:2] in b"14" else 3
    for _ in range(count):
        match = _PNM_TOKEN.match(data, pos)
        if match is None:
            raise _fail(path, "corrupt PNM header, expected 'P5 <width> <height> <maxval>'")
        values.append(int(match.group(1)))
        pos = match.end()
    width, height = values[0], values[1]
    maxval = values[2] if count == 3 else 255  # cv2 decodes PBM bits to 0 / 255
    if count == 3 and not 0 < maxval < 65536:
        raise _fail(path, f"PNM maxval {maxval}, expected 1..65535")
    return _ImageHeader("PNM", width, height, maxval)


def _jpeg_header(path: Path, data: bytes) -> _ImageHeader:
    pos = 2
    while pos + 4 <= len(data):
        if data[pos] != 0xFF:
            break
        marker = data[pos + 1]
        if marker == 0xFF:  # fill byte
            pos += 1
            continue
        if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7:
            pos += 2
            continue
        (length,) = struct.unpack(">H", data[pos + 2 : pos + 4])
        if marker in (0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF):
            if pos + 9 > len(data):
                break
            height, width = struct.unpack(">HH", data[pos + 5 : pos + 9])
            return _ImageHeader("JPEG", width, height)
        pos += 2 + length
    raise _fail(path, "corrupt JPEG (no frame header), expected a readable image")


@contextlib.contextmanager
def _quiet_cv2(cv2: Any) -> Iterator[None]:
    """Silence OpenCV's own stderr logging while it decodes a possibly broken file."""
    logging = getattr(getattr(cv2, "utils", None), "logging", None)
    if logging is None or not hasattr(logging, "setLogLevel"):
        yield
        return
    previous = logging.getLogLevel()
    logging.setLogLevel(logging.LOG_LEVEL_SILENT)
    try:
        yield
    finally:
        logging.setLogLevel(previous)


def _read_image(path: Path, max_cells: int) -> np.ndarray:
    """Decode an image to float64 grey values on 0..255 (colour channels averaged)."""
    import cv2

    data = _read_bytes(path, _HEADER_BYTES)
    if not data:
        raise _fail(path, "empty file (0 bytes), expected an image")
    complete = len(data) < _HEADER_BYTES
    if data.startswith(b"\xff\xd8") and not complete:
        data, complete = _read_bytes(path), True  # a JPEG's frame header may follow long metadata
    header = _image_header(path, data)
    _check_cells(path, header.height, header.width, max_cells)
    if not complete:
        data = _read_bytes(path)
    flags = cv2.IMREAD_ANYDEPTH | cv2.IMREAD_ANYCOLOR | cv2.IMREAD_IGNORE_ORIENTATION
    try:
        with _quiet_cv2(cv2):
            image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), flags)
    except cv2.error as exc:
        raise _fail(path, f"corrupt {header.kind} image ({_one_line(exc, 120)}), expected a readable image") from exc
    if image is None:
        raise _fail(path, f"corrupt {header.kind} image (cannot be decoded), expected a readable image")
    if image.size == 0:
        raise _fail(path, f"empty image ({header.width} x {header.height} px), expected at least 1 x 1")
    # Full-scale sample value: cv2 hands back PNM samples unscaled (whatever maxval says) and
    # 16-bit PNG samples as uint16; bring both to the 0..255 range the thresholds assume.
    if header.kind == "PNM" and header.maxval is not None:
        full_scale = header.maxval
    else:
        full_scale = 65535 if image.dtype == np.uint16 else 255
    if image.ndim == 3:
        # BGR order does not matter for a plain average; a 4th channel is alpha: drop it.
        value = image[:, :, :3].astype(np.float64).sum(axis=2) / float(min(image.shape[2], 3))
    elif image.ndim == 2:
        value = image.astype(np.float64)
    else:  # pragma: no cover - cv2 returns 2D or 3D arrays
        raise _fail(path, f"image has shape {image.shape}, expected a 2D grey or colour image")
    if full_scale != 255:
        value = value * (255.0 / full_scale)
    return value


# --------------------------------------------------------------------------------------------------
# Moving AI .map


def _load_movingai(path: Path, max_cells: int) -> GridMap:
    # A map of max_cells cells takes at most 3 bytes a cell (1-cell rows ending in CRLF).
    size = path.stat().st_size
    if size > 3 * max_cells + _HEADER_BYTES:
        raise _fail(path, f"file is {size} bytes, too large for max_cells={max_cells}")
    data = _read_bytes(path)
    if not data.strip():
        raise _fail(path, "empty file, expected a Moving AI map ('type octile' header)")
    lines = data.split(b"\n")
    lines = [ln[:-1] if ln.endswith(b"\r") else ln for ln in lines]
    while lines and not lines[-1]:  # the final newline, and blank lines after the map
        lines.pop()

    # Header: 'type octile', then 'height H' and 'width W' (either order), then 'map'.
    fields: dict[str, int] = {}
    first = lines[0].split()
    if len(first) != 2 or first[0].lower() != b"type":
        raise _fail(path, f"line 1 is {_show(lines[0])}, expected 'type octile'")
    if first[1].lower() != b"octile":
        raise _fail(path, f"map type {_show(first[1])}, expected 'octile'")
    index = 1
    while True:
        if index >= len(lines):
            raise _fail(path, "header ends without a 'map' line, expected 'type', 'height', 'width', 'map'")
        parts = lines[index].split()
        index += 1
        if not parts:
            continue
        key = parts[0].lower()
        if key == b"map" and len(parts) == 1:
            break
        if key in (b"height", b"width") and len(parts) == 2:
            try:
                fields[key.decode()] = int(parts[1])
            except ValueError:
                raise _fail(path, f"line {index}: {key.decode()} {_show(parts[1])}, expected an integer") from None
            continue
        raise _fail(path, f"line {index} is {_show(lines[index - 1])}, expected 'height H', 'width W' or 'map'")
    for key in ("height", "width"):
        if key not in fields:
            raise _fail(path, f"header has no '{key}' line, expected 'type', 'height', 'width', 'map'")
    height, width = fields["height"], fields["width"]
    _check_cells(path, height, width, max_cells)

    rows = lines[index : index + height]
    extra = [i for i, ln in enumerate(lines[index + height :], start=index + height + 1) if ln.strip()]
    if len(rows) < height:
        raise _fail(path, f"has {len(rows)} map rows, expected height {height}")
    for r, row in enumerate(rows):
        if len(row) != width:
            raise _fail(path, f"map row {r} (line {index + r + 1}) has {len(row)} characters, expected width {width}")
    if extra:
        raise _fail(path, f"text after the {height} map rows at line {extra[0]}, expected exactly height {height} rows")

    codes = _MAI_TABLE[np.frombuffer(b"".join(rows), dtype=np.uint8)].reshape(height, width)
    bad = np.argwhere(codes == 2)
    if len(bad):
        r, c = (int(v) for v in bad[0])
        char = bytes([rows[r][c]]).decode("latin-1")
        raise _fail(
            path,
            f"row {r}, column {c}: character {char!r} ({len(bad)} bad cell(s) in all), expected one of "
            f"'.GS' (passable) or '@OTW' (blocked)",
        )
    return GridMap(codes == 1, source=str(path))


def _show(raw: bytes) -> str:
    """A short printable form of a header token or line."""
    return repr(raw[:60].decode("latin-1"))


# --------------------------------------------------------------------------------------------------
# .npy


def _load_npy(path: Path, max_cells: int) -> GridMap:
    try:
        with path.open("rb") as fh:
            version = np.lib.format.read_magic(fh)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
            else:
                shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
    except OSError as exc:
        raise _fail(path, f"cannot be read ({exc.strerror or exc}), expected a .npy file") from exc
    except (ValueError, EOFError, SyntaxError) as exc:
        raise _fail(path, f"not a valid .npy file ({_one_line(exc, 120)}), expected a 2D bool array") from exc
    if len(shape) != 2:
        raise _fail(path, f"array has shape {tuple(shape)}, expected a 2D array (rows, columns)")
    if dtype.hasobject or dtype.fields is not None:
        raise _fail(path, f"array dtype {dtype}, expected bool or 0/1 numbers")
    if dtype.kind not in "biuf":
        raise _fail(path, f"array dtype {dtype}, expected bool or 0/1 numbers")
    _check_cells(path, int(shape[0]), int(shape[1]), max_cells)
    try:
        array = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise _fail(path, f"corrupt .npy file ({_one_line(exc, 120)}), expected a 2D bool array") from exc
    if array.dtype.kind == "b":
        return GridMap(array, source=str(path))
    if array.dtype.kind == "f" and not np.isfinite(array).all():
        bad = tuple(int(v) for v in np.argwhere(~np.isfinite(array))[0])
        raise _fail(path, f"value {array[bad].item()} at (row, col) {bad}, expected finite 0/1 values")
    not_binary = (array != 0) & (array != 1)
    if not_binary.any():
        bad = tuple(int(v) for v in np.argwhere(not_binary)[0])
        raise _fail(path, f"value {array[bad].item()!r} at (row, col) {bad}, expected only 0 (free) and 1 (obstacle)")
    return GridMap(array == 1, source=str(path))


# --------------------------------------------------------------------------------------------------
# Moving AI .scen


@dataclass(frozen=True)
class Scenario:
    """One line of a Moving AI ``.scen`` file.

    Attributes:
        bucket: the file's difficulty bucket (may start at 0 or 1; lines need not be sorted).
        map_name: the map column as written (a bare name or a relative path).
        width: map width the line was made for (px).
        height: map height the line was made for (px).
        start: ``(x, y)`` = (column, row) of the start cell.
        goal: ``(x, y)`` of the goal cell.
        optimal_length: the file's 8-connected optimal length (no corner cutting).
    """

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[float, float]
    goal: tuple[float, float]
    optimal_length: float


_SCEN_VERSIONS = ("1", "1.0")


def load_scen(path: str | os.PathLike[str], grid: GridMap | None = None) -> list[Scenario]:
    """Read a Moving AI scenario file.

    Accepts the header ``version 1`` or ``version 1.0``, fields separated by tabs or spaces, CRLF
    or LF, blank lines anywhere.

    Args:
        path: the ``.scen`` file.
        grid: when given, lines whose start or goal lies on an occupied cell of ``grid`` are dropped
            (darkforest's old-format file has 15 lines with both ends on trees ``T``), and every
            line's map size must equal the grid's.

    Returns:
        The scenarios in file order.

    Raises:
        MapError: the file is missing, empty, has a bad header or a malformed line, or its map size
            differs from ``grid``'s.
    """
    path = Path(path)
    _check_file(path)
    raw = _read_bytes(path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _fail(path, f"not UTF-8 text (byte {exc.start}), expected a Moving AI .scen file") from exc
    lines = text.splitlines()
    numbered = [(i + 1, ln.split()) for i, ln in enumerate(lines) if ln.strip()]
    if not numbered:
        raise _fail(path, "empty file, expected 'version 1' and scenario lines")
    first_no, first = numbered[0]
    if len(first) != 2 or first[0].lower() != "version" or first[1] not in _SCEN_VERSIONS:
        raise _fail(path, f"line {first_no} is {' '.join(first)[:60]!r}, expected 'version 1' or 'version 1.0'")

    scenarios = []
    for line_no, parts in numbered[1:]:
        scenario = _parse_scen_line(path, line_no, parts)
        if grid is not None:
            if (scenario.width, scenario.height) != (grid.width, grid.height):
                raise _fail(
                    path,
                    f"line {line_no} is for a {scenario.width} x {scenario.height} map, expected the "
                    f"grid's {grid.width} x {grid.height}",
                )
            if grid.is_occupied(*scenario.start) or grid.is_occupied(*scenario.goal):
                continue
        scenarios.append(scenario)
    return scenarios


def _parse_scen_line(path: Path, line_no: int, parts: list[str]) -> Scenario:
    if len(parts) != 9:
        raise _fail(
            path,
            f"line {line_no} has {len(parts)} fields, expected 9 (bucket map width height start_x start_y "
            "goal_x goal_y optimal_length)",
        )
    try:
        bucket, width, height = int(parts[0]), int(parts[2]), int(parts[3])
        sx, sy, gx, gy, length = (float(v) for v in parts[4:9])
    except ValueError:
        raise _fail(path, f"line {line_no}: {' '.join(parts)[:120]!r}, expected integers and numbers") from None
    values = (sx, sy, gx, gy, length)
    if not all(math.isfinite(v) for v in values) or length < 0 or bucket < 0 or width <= 0 or height <= 0:
        raise _fail(path, f"line {line_no}: {' '.join(parts)[:120]!r}, expected non-negative finite values")
    for name, x, y in (("start", sx, sy), ("goal", gx, gy)):
        if not (0 <= x < width and 0 <= y < height):
            raise _fail(path, f"line {line_no}: {name} ({x:g}, {y:g}) lies off the {width} x {height} map")
    return Scenario(bucket, parts[1], width, height, (sx, sy), (gx, gy), length)
