"""What every map format's reader shares: one-line :class:`~habc_gym.errors.MapError` messages that
name the file, reading bytes, and the size limit checked before pixels are decoded."""

from __future__ import annotations

from pathlib import Path

from habc_gym.errors import MapError

__all__ = ["HEADER_BYTES", "check_cells", "check_file", "fail", "one_line", "read_bytes"]

#: Bytes read first to find an image's size (and a Moving AI header's slack).
HEADER_BYTES = 1 << 16


def one_line(text: object, limit: int = 300) -> str:
    """Collapse any text (an exception message, a repr) onto one short line."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


def fail(path: Path | str, what: str) -> MapError:
    """A :class:`MapError` whose single-line message starts with the file name."""
    return MapError(one_line(f"{path}: {what}", limit=600))


def check_file(path: Path) -> None:
    """Raise :class:`MapError` unless ``path`` names an existing regular file."""
    if not path.exists():
        raise fail(path, "no such file, expected a map file")
    if path.is_dir():
        raise fail(path, "is a directory, expected a map file")
    if not path.is_file():
        raise fail(path, "is not a regular file, expected a map file")


def read_bytes(path: Path, limit: int | None = None) -> bytes:
    """Read a file (its first ``limit`` bytes when given), turning OS errors into :class:`MapError`."""
    try:
        with path.open("rb") as fh:
            return fh.read() if limit is None else fh.read(limit)
    except OSError as exc:
        raise fail(path, f"cannot be read ({exc.strerror or exc}), expected a readable map file") from exc


def check_cells(path: Path, height: int, width: int, max_cells: int) -> None:
    """Reject empty and absurdly large maps before anything is allocated."""
    if height <= 0 or width <= 0:
        raise fail(path, f"empty map ({width} x {height} px), expected at least 1 x 1")
    if height * width > max_cells:
        raise fail(
            path,
            f"map is {width} x {height} = {height * width} cells, expected at most max_cells={max_cells}",
        )
