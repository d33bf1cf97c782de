"""Moving AI benchmark files: ``.map`` grids and ``.scen`` scenario lists."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from habc_gym.grid.gridmap import GridMap
from habc_gym.grid.io.files import HEADER_BYTES, check_cells, check_file, fail, read_bytes

__all__ = ["Scenario", "load_movingai", "load_scen"]

# Moving AI terrain: passable / blocked characters.
_PASSABLE = b".GS"
_BLOCKED = b"@OTW"
# Byte -> 0 passable, 1 blocked, 2 invalid.
_MAI_TABLE = np.full(256, 2, dtype=np.uint8)
_MAI_TABLE[np.frombuffer(_PASSABLE, dtype=np.uint8)] = 0
_MAI_TABLE[np.frombuffer(_BLOCKED, dtype=np.uint8)] = 1


def load_movingai(path: Path, max_cells: int) -> GridMap:
    """A Moving AI ``.map`` file (see :mod:`habc_gym.grid.io`): its blocked cells are the occupied ones."""
    # A map of max_cells cells takes at most 3 bytes a cell (1-cell rows ending in CRLF).
    size = path.stat().st_size
    if size > 3 * max_cells + HEADER_BYTES:
        raise fail(path, f"file is {size} bytes, too large for max_cells={max_cells}")
    data = read_bytes(path)
    if not data.strip():
        raise fail(path, "empty file, expected a Moving AI map ('type octile' header)")
    lines = data.split(b"\n")
    lines = [ln[:-1] if ln.endswith(b"\r") else ln for ln in lines]
    while lines and not lines[-1]:  # the final newline, and blank lines after the map
        lines.pop()

    # Header: 'type octile', then 'height H' and 'width W' (either order), then 'map'.
    fields: dict[str, int] = {}
    first = lines[0].split()
    if len(first) != 2 or first[0].lower() != b"type":
        raise fail(path, f"line 1 is {_show(lines[0])}, expected 'type octile'")
    if first[1].lower() != b"octile":
        raise fail(path, f"map type {_show(first[1])}, expected 'octile'")
    index = 1
    while True:
        if index >= len(lines):
            raise fail(path, "header ends without a 'map' line, expected 'type', 'height', 'width', 'map'")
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
                raise fail(path, f"line {index}: {key.decode()} {_show(parts[1])}, expected an integer") from None
            continue
        raise fail(path, f"line {index} is {_show(lines[index - 1])}, expected 'height H', 'width W' or 'map'")
    for key in ("height", "width"):
        if key not in fields:
            raise fail(path, f"header has no '{key}' line, expected 'type', 'height', 'width', 'map'")
    height, width = fields["height"], fields["width"]
    check_cells(path, height, width, max_cells)

    rows = lines[index : index + height]
    extra = [i for i, ln in enumerate(lines[index + height :], start=index + height + 1) if ln.strip()]
    if len(rows) < height:
        raise fail(path, f"has {len(rows)} map rows, expected height {height}")
    for r, row in enumerate(rows):
        if len(row) != width:
            raise fail(path, f"map row {r} (line {index + r + 1}) has {len(row)} characters, expected width {width}")
    if extra:
        raise fail(path, f"text after the {height} map rows at line {extra[0]}, expected exactly height {height} rows")

    codes = _MAI_TABLE[np.frombuffer(b"".join(rows), dtype=np.uint8)].reshape(height, width)
    bad = np.argwhere(codes == 2)
    if len(bad):
        r, c = (int(v) for v in bad[0])
        char = bytes([rows[r][c]]).decode("latin-1")
        raise fail(
            path,
            f"row {r}, column {c}: character {char!r} ({len(bad)} bad cell(s) in all), expected one of "
            f"'.GS' (passable) or '@OTW' (blocked)",
        )
    return GridMap(codes == 1, source=str(path))


def _show(raw: bytes) -> str:
    """A short printable form of a header token or line."""
    return repr(raw[:60].decode("latin-1"))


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
    check_file(path)
    raw = read_bytes(path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise fail(path, f"not UTF-8 text (byte {exc.start}), expected a Moving AI .scen file") from exc
    lines = text.splitlines()
    numbered = [(i + 1, ln.split()) for i, ln in enumerate(lines) if ln.strip()]
    if not numbered:
        raise fail(path, "empty file, expected 'version 1' and scenario lines")
    first_no, first = numbered[0]
    if len(first) != 2 or first[0].lower() != "version" or first[1] not in _SCEN_VERSIONS:
        raise fail(path, f"line {first_no} is {' '.join(first)[:60]!r}, expected 'version 1' or 'version 1.0'")

    scenarios = []
    for line_no, parts in numbered[1:]:
        scenario = _parse_scen_line(path, line_no, parts)
        if grid is not None:
            if (scenario.width, scenario.height) != (grid.width, grid.height):
                raise fail(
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
        raise fail(
            path,
            f"line {line_no} has {len(parts)} fields, expected 9 (bucket map width height start_x start_y "
            "goal_x goal_y optimal_length)",
        )
    try:
        bucket, width, height = int(parts[0]), int(parts[2]), int(parts[3])
        sx, sy, gx, gy, length = (float(v) for v in parts[4:9])
    except ValueError:
        raise fail(path, f"line {line_no}: {' '.join(parts)[:120]!r}, expected integers and numbers") from None
    values = (sx, sy, gx, gy, length)
    if not all(math.isfinite(v) for v in values) or length < 0 or bucket < 0 or width <= 0 or height <= 0:
        raise fail(path, f"line {line_no}: {' '.join(parts)[:120]!r}, expected non-negative finite values")
    for name, x, y in (("start", sx, sy), ("goal", gx, gy)):
        if not (0 <= x < width and 0 <= y < height):
            raise fail(path, f"line {line_no}: {name} ({x:g}, {y:g}) lies off the {width} x {height} map")
    return Scenario(bucket, parts[1], width, height, (sx, sy), (gx, gy), length)
