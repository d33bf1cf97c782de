"""The paper's 24 test instances (Table 1): six 500 x 500 maps x four start/goal directions.

Names are ``<map>_<direction>``: maps ``A`` (irregular) ``B`` (street) ``C`` (forest) ``D``
(indoor) ``E`` ``F`` (laser SLAM); directions ``MD`` ``SD`` ``HA`` ``VA`` as in Table 1. The data
live in ``configs/instances.yml`` (written by ``scripts/make_instances.py``): Table 1's start and
goal, moved to the nearest well-clear pixel of the main free component where our stand-in map blocks
them, with both the used and the paper coordinates recorded. Coordinates are ``(x, y)`` = (column,
row) pixels.

A second set, the *clear* instances ``A_MD_clear`` ... ``F_VA_clear`` (``configs/instances_clear.yml``,
written by ``scripts/make_instances.py --clear``), places the same 24 Table 1 endpoints at pixels
with clearance >= 5 px instead of 2 px. Most main-set endpoints sit 2 px from an obstacle; a path's
``mindis`` cannot exceed its endpoints' clearance, so there the safety term ``w2 / mindis`` is 3.825
for every algorithm and only length and smoothness tell them apart. :func:`get_instance` finds the
names of both sets; :func:`load_instances` and :data:`INSTANCE_NAMES` are the main set alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from habc_gym import _paths
from habc_gym._yaml import read_yaml
from habc_gym.errors import InputError
from habc_gym.grid.gridmap import GridMap
from habc_gym.grid.io import load_map

__all__ = [
    "DIRECTIONS",
    "CLEAR_INSTANCE_NAMES",
    "CLEAR_SUFFIX",
    "INSTANCE_NAMES",
    "INSTANCE_SETS",
    "PAPER_SET",
    "RETIRED_SET_NAMES",
    "KINDS",
    "MAPS",
    "Instance",
    "check_set_name",
    "get_instance",
    "instance_grid",
    "load_clear_instances",
    "load_instances",
]

MAPS = ("A", "B", "C", "D", "E", "F")
"""Map letters of the paper (Fig. 2)."""
DIRECTIONS = ("MD", "SD", "HA", "VA")
"""Start/goal directions of Table 1, in its order."""
INSTANCE_NAMES: tuple[str, ...] = tuple(f"{m}_{d}" for m in MAPS for d in DIRECTIONS)
"""All 24 names in Table 1's order: ``A_MD, A_SD, A_HA, A_VA, B_MD, ..., F_VA``."""
KINDS = ("irregular", "street", "forest", "indoor", "laser")
"""Environment kinds an instance may declare."""

CLEAR_SUFFIX = "_clear"
"""Suffix of the clear set's names (``A_MD_clear``)."""
CLEAR_INSTANCE_NAMES: tuple[str, ...] = tuple(n + CLEAR_SUFFIX for n in INSTANCE_NAMES)
"""The clear set's 24 names, in Table 1's order."""

INSTANCES_FILE = "instances.yml"
CLEAR_INSTANCES_FILE = "instances_clear.yml"
PAPER_SET = "paper"
"""The name of the set of Table 1's 24 instances, wherever a set is named: experiment configs,
the env's ``instances`` (beside the ``train`` and ``test`` splits), ``habc-gym bound --instance``."""
INSTANCE_SETS = {PAPER_SET: INSTANCE_NAMES, "clear": CLEAR_INSTANCE_NAMES}
"""The instance sets by name: ``paper`` (``configs/instances.yml``) and ``clear``
(``configs/instances_clear.yml``)."""
RETIRED_SET_NAMES = {"all": PAPER_SET}
"""Former names of a set, and its name now: refused with one line that names the new one (one
name for one thing, no alias)."""


def check_set_name(name: object) -> None:
    """Refuse a retired set name (:data:`RETIRED_SET_NAMES`) with one line naming the set's name now.

    Raises:
        InputError: ``name`` is ``"all"``.
    """
    if isinstance(name, str) and name in RETIRED_SET_NAMES:
        raise InputError(f"instance set {name!r}: the paper's 24 instances are the set {RETIRED_SET_NAMES[name]!r} "
                         f"(sets: {', '.join(INSTANCE_SETS)})")


@dataclass(frozen=True)
class Instance:
    """One test instance.

    Attributes:
        name: e.g. ``"A_MD"``.
        map_path: the map file (a ``maps/`` PNG for the shipped instances).
        start: ``(x, y)`` pixel coordinates used (Table 1's, or moved to a clear pixel).
        goal: ``(x, y)`` used.
        kind: one of :data:`KINDS`.
        paper_start: Table 1's start.
        paper_goal: Table 1's goal.
    """

    name: str
    map_path: Path
    start: tuple[float, float]
    goal: tuple[float, float]
    kind: str
    paper_start: tuple[float, float]
    paper_goal: tuple[float, float]

    @property
    def start_moved(self) -> float:
        """Distance (px) between the start used and Table 1's."""
        return math.dist(self.start, self.paper_start)

    @property
    def goal_moved(self) -> float:
        """Distance (px) between the goal used and Table 1's."""
        return math.dist(self.goal, self.paper_goal)


def load_instances(path: str | Path | None = None, maps_dir: str | Path | None = None) -> dict[str, Instance]:
    """Read an instances file.

    Args:
        path: a YAML file with a top-level ``instances:`` mapping of name -> entry (keys ``map``,
            ``kind``, ``start``, ``goal``, optional ``start_paper``, ``goal_paper``). Default: the
            repository's ``configs/instances.yml`` (or ``$HABC_GYM_DATA/configs/``).
        maps_dir: folder that relative ``map`` entries are resolved against. Default: ``maps/`` of
            the repository (or ``$HABC_GYM_DATA/maps/``).

    Returns:
        Instances by name, in file order.

    Raises:
        InputError: the file or a data folder is missing, or the file is malformed.
    """
    if path is None:
        config = _paths.configs_dir() / INSTANCES_FILE
        folder = Path(maps_dir) if maps_dir is not None else _paths.maps_dir()
        return dict(_load_cached(str(config), str(folder)))
    folder = Path(maps_dir) if maps_dir is not None else _paths.maps_dir()
    return _load(Path(path), folder)


def get_instance(name: str) -> Instance:
    """One of the repository's instances by name.

    Args:
        name: e.g. ``"C_HA"``.

    Returns:
        The instance.

    Raises:
        InputError: ``name`` is not an instance; the message lists the valid names.
    """
    instances = load_instances()
    if name in instances:
        return instances[name]
    check_set_name(name)
    if isinstance(name, str) and name.endswith(CLEAR_SUFFIX):
        clear = load_clear_instances()
        if name in clear:
            return clear[name]
    raise InputError(f"instance {name!r} does not exist: expected one of {', '.join(instances)} "
                     f"(or the same name with {CLEAR_SUFFIX!r}: the clear set)")


def load_clear_instances() -> dict[str, Instance]:
    """The clear set (``configs/instances_clear.yml``, see the module docstring), by name.

    Raises:
        InputError: the file is missing or malformed.
    """
    config = _paths.configs_dir() / CLEAR_INSTANCES_FILE
    return dict(_load_cached(str(config), str(_paths.maps_dir())))


def instance_grid(name: str) -> GridMap:
    """The map of a repository instance, loaded once per map file (unknown counts as occupied).

    Args:
        name: an instance name.

    Returns:
        The shared, read-only grid.

    Raises:
        InputError: unknown name.
        MapError: the map file cannot be read.
    """
    return _grid_cached(str(get_instance(name).map_path))


@lru_cache(maxsize=32)
def _grid_cached(map_path: str) -> GridMap:
    return load_map(map_path)


@lru_cache(maxsize=8)
def _load_cached(config: str, folder: str) -> dict[str, Instance]:
    return _load(Path(config), Path(folder))


def _load(path: Path, maps_dir: Path) -> dict[str, Instance]:
    data = read_yaml(path, "instances file")
    if not isinstance(data, dict) or not isinstance(data.get("instances"), dict) or not data["instances"]:
        raise InputError(f"{path}: expected a top-level 'instances:' mapping of name -> entry")
    result = {}
    for name, entry in data["instances"].items():
        if not isinstance(name, str) or not isinstance(entry, dict):
            raise InputError(f"{path}: instance {name!r} must map a name to a mapping of its keys")
        result[name] = _entry(path, maps_dir, name, entry)
    return result


def _entry(path: Path, maps_dir: Path, name: str, entry: dict[str, Any]) -> Instance:
    where = f"{path}: instance {name}"
    map_name = entry.get("map")
    if not isinstance(map_name, str) or not map_name:
        raise InputError(f"{where}: map {map_name!r}, expected a file name under maps/")
    kind = entry.get("kind")
    if kind not in KINDS:
        raise InputError(f"{where}: kind {kind!r}, expected one of {', '.join(KINDS)}")
    start = _point(where, "start", entry.get("start"))
    goal = _point(where, "goal", entry.get("goal"))
    paper_start = _point(where, "start_paper", entry.get("start_paper", list(start)))
    paper_goal = _point(where, "goal_paper", entry.get("goal_paper", list(goal)))
    map_path = Path(map_name)
    if not map_path.is_absolute():
        map_path = maps_dir / map_path
    return Instance(name, map_path, start, goal, kind, paper_start, paper_goal)


def _point(where: str, key: str, value: Any) -> tuple[float, float]:
    ok = (
        isinstance(value, (list, tuple))
        and len(value) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    )
    if not ok:
        raise InputError(f"{where}: {key} {value!r}, expected [x, y] finite numbers")
    return float(value[0]), float(value[1])
