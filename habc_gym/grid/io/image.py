"""Image maps (PNG, PGM/PPM/PNM, BMP, JPEG): the size from the header, the grey values, the occupancy
rule of ROS map_server, and writing a grid as a PNG."""

from __future__ import annotations

import contextlib
import os
import re
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from habc_gym.errors import InputError
from habc_gym.grid.gridmap import GridMap
from habc_gym.grid.io.files import HEADER_BYTES, check_cells, fail, one_line, read_bytes

__all__ = ["DEFAULT_FREE_THRESH", "DEFAULT_OCCUPIED_THRESH", "IMAGE_SUFFIXES", "PNG_FREE", "PNG_OCCUPIED",
           "PNG_UNKNOWN", "image_map", "read_image", "save_map_png"]

DEFAULT_OCCUPIED_THRESH = 0.65
"""map_server's default ``occupied_thresh``."""
DEFAULT_FREE_THRESH = 0.196
"""map_server's default ``free_thresh``."""

IMAGE_SUFFIXES = (".png", ".pgm", ".ppm", ".pnm", ".bmp", ".jpg", ".jpeg")

# Values save_map_png writes.
PNG_OCCUPIED, PNG_FREE, PNG_UNKNOWN = 0, 254, 205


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
            raise fail(path, "corrupt PNG (no IHDR chunk), expected a readable image")
        width, height = struct.unpack(">II", data[16:24])
        return _ImageHeader("PNG", width, height)
    if len(data) >= 2 and data[:1] == b"P" and data[1:2] in b"123456":
        return _pnm_header(path, data)
    if data.startswith(b"BM"):
        if len(data) < 26:
            raise fail(path, "corrupt BMP (header cut short), expected a readable image")
        (dib_size,) = struct.unpack("<I", data[14:18])
        if dib_size == 12:
            width, height = struct.unpack("<HH", data[18:22])
        else:
            width, height = struct.unpack("<ii", data[18:26])
        return _ImageHeader("BMP", abs(width), abs(height))
    if data.startswith(b"\xff\xd8"):
        return _jpeg_header(path, data)
    raise fail(path, f"unrecognised image data (starts {data[:8]!r}), expected a PNG, PGM/PPM, BMP or JPEG image")


_PNM_TOKEN = re.compile(rb"(?:\s|#[^\n\r]*[\n\r])*([0-9]+)")


def _pnm_header(path: Path, data: bytes) -> _ImageHeader:
    pos = 2
    values = []
    count = 2 if data[1:2] in b"14" else 3
    for _ in range(count):
        match = _PNM_TOKEN.match(data, pos)
        if match is None:
            raise fail(path, "corrupt PNM header, expected 'P5 <width> <height> <maxval>'")
        values.append(int(match.group(1)))
        pos = match.end()
    width, height = values[0], values[1]
    maxval = values[2] if count == 3 else 255  # cv2 decodes PBM bits to 0 / 255
    if count == 3 and not 0 < maxval < 65536:
        raise fail(path, f"PNM maxval {maxval}, expected 1..65535")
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
    raise fail(path, "corrupt JPEG (no frame header), expected a readable image")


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


def read_image(path: Path, max_cells: int) -> np.ndarray:
    """Decode an image to float64 grey values on 0..255 (colour channels averaged)."""
    import cv2

    data = read_bytes(path, HEADER_BYTES)
    if not data:
        raise fail(path, "empty file (0 bytes), expected an image")
    complete = len(data) < HEADER_BYTES
    if data.startswith(b"\xff\xd8") and not complete:
        data, complete = read_bytes(path), True  # a JPEG's frame header may follow long metadata
    header = _image_header(path, data)
    check_cells(path, header.height, header.width, max_cells)
    if not complete:
        data = read_bytes(path)
    flags = cv2.IMREAD_ANYDEPTH | cv2.IMREAD_ANYCOLOR | cv2.IMREAD_IGNORE_ORIENTATION
    try:
        with _quiet_cv2(cv2):
            image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), flags)
    except cv2.error as exc:
        raise fail(path, f"corrupt {header.kind} image ({one_line(exc, 120)}), expected a readable image") from exc
    if image is None:
        raise fail(path, f"corrupt {header.kind} image (cannot be decoded), expected a readable image")
    if image.size == 0:
        raise fail(path, f"empty image ({header.width} x {header.height} px), expected at least 1 x 1")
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
        raise fail(path, f"image has shape {image.shape}, expected a 2D grey or colour image")
    if full_scale != 255:
        value = value * (255.0 / full_scale)
    return value


def image_map(path: Path, image_path: Path, *, resolution: float, origin: tuple[float, float, float], negate: bool,
              occupied_thresh: float, free_thresh: float, unknown_occupied: bool, max_cells: int) -> GridMap:
    """The grid of an image by map_server's rule (:mod:`habc_gym.grid.io`): ``path`` is the file asked
    for (a YAML, or the image itself), ``image_path`` the image; ``unknown_occupied`` counts unknown
    pixels as occupied. The thresholds and ``negate`` are the ones in force (the YAML's, the
    defaults or the caller's)."""
    if free_thresh > occupied_thresh:
        raise fail(path, f"free_thresh {free_thresh} > occupied_thresh {occupied_thresh}, expected free_thresh <= "
                         "occupied_thresh")
    value = read_image(image_path, max_cells)
    p = value / 255.0 if negate else (255.0 - value) / 255.0
    occupied = p > occupied_thresh
    free = p < free_thresh
    unknown_mask = ~(occupied | free)
    if unknown_occupied:
        occupied = occupied | unknown_mask
    return GridMap(occupied, resolution=resolution, origin=origin, source=str(path), unknown=unknown_mask)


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
        raise fail(path, "PNG encoding failed")
    try:
        path.write_bytes(encoded.tobytes())
    except OSError as exc:
        raise fail(path, f"cannot be written ({exc.strerror or exc})") from exc
