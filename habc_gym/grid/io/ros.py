"""ROS map_server YAML: the metadata of an image map (its image, resolution, origin, thresholds, mode)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from habc_gym.grid.io.files import fail, read_bytes
from habc_gym.grid.io.image import DEFAULT_FREE_THRESH, DEFAULT_OCCUPIED_THRESH, IMAGE_SUFFIXES

__all__ = ["ROS_MODES", "YAML_SUFFIXES", "RosMeta", "read_ros_yaml"]

YAML_SUFFIXES = (".yaml", ".yml")
ROS_MODES = ("trinary", "scale", "raw")


@dataclass(frozen=True)
class RosMeta:
    """A map_server YAML's values, validated, with the defaults filled in; ``image`` resolved."""

    image: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def read_ros_yaml(path: Path) -> RosMeta:
    """Parse and validate a map_server YAML (``yaml.safe_load`` only), and check that the image it
    names is a file of an image extension."""
    import yaml

    text = read_bytes(path)
    try:
        meta = yaml.safe_load(text.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise fail(path, f"not UTF-8 text ({exc.reason} at byte {exc.start}), expected a YAML file") from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or exc
        raise fail(path, f"invalid YAML{where} ({problem}), expected a map_server YAML mapping") from exc
    if meta is None:
        raise fail(path, "empty YAML, expected a map_server mapping with an 'image' key")
    if not isinstance(meta, dict):
        raise fail(path, f"YAML holds a {type(meta).__name__}, expected a mapping with an 'image' key")

    image = meta.get("image")
    if image is None:
        raise fail(path, "YAML has no 'image' key, expected image: <file next to the YAML>")
    if not isinstance(image, str) or not image.strip():
        raise fail(path, f"image {image!r}: expected a non-empty file name string")

    resolution = meta.get("resolution", 1.0)
    if not _is_number(resolution) or resolution <= 0:
        raise fail(path, f"resolution {resolution!r}: expected a positive number (metres per pixel)")

    origin = meta.get("origin", [0.0, 0.0, 0.0])
    if not isinstance(origin, (list, tuple)) or len(origin) not in (2, 3) or not all(_is_number(v) for v in origin):
        raise fail(path, f"origin {origin!r}: expected [x, y, yaw] numbers")
    origin3 = (float(origin[0]), float(origin[1]), float(origin[2]) if len(origin) == 3 else 0.0)

    negate = meta.get("negate", 0)
    if isinstance(negate, float) and negate in (0.0, 1.0):
        negate = int(negate)
    if negate not in (0, 1) or not isinstance(negate, (int, bool)):
        raise fail(path, f"negate {negate!r}: expected 0 or 1")

    thresholds = {}
    for key, default in (("occupied_thresh", DEFAULT_OCCUPIED_THRESH), ("free_thresh", DEFAULT_FREE_THRESH)):
        value = meta.get(key, default)
        if not _is_number(value) or not 0.0 <= value <= 1.0:
            raise fail(path, f"{key} {value!r}: expected a number in [0, 1]")
        thresholds[key] = float(value)

    mode = meta.get("mode", "trinary")
    if not isinstance(mode, str) or mode.lower() not in ROS_MODES:
        raise fail(path, f"mode {mode!r}: expected one of {', '.join(ROS_MODES)}")

    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = path.parent / image_path
    if not image_path.is_file():
        state = "is a directory" if image_path.is_dir() else "not found"
        raise fail(path, f"image {str(image_path)!r} {state}, expected an image file (relative to the YAML)")
    if image_path.suffix.lower() not in IMAGE_SUFFIXES:
        raise fail(
            path,
            f"image {str(image_path)!r} has extension {image_path.suffix!r}, expected one of "
            f"{', '.join(IMAGE_SUFFIXES)}",
        )
    return RosMeta(
        image=image_path,
        resolution=float(resolution),
        origin=origin3,
        negate=bool(negate),
        occupied_thresh=thresholds["occupied_thresh"],
        free_thresh=thresholds["free_thresh"],
        mode=mode.lower(),
    )
