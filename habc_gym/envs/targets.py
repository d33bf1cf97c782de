"""The instances an ``HABCGA-v0`` env plays: its ``instances`` argument parsed into :class:`Target`s.

A target is a repository instance (by name, see :mod:`habc_gym.instances`) or a map (file, GridMap
or boolean array) with start and goal; :func:`load_problem` builds its :class:`Problem`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from habc_gym.config import PlannerConfig
from habc_gym.errors import InputError
from habc_gym.grid.gridmap import GridMap
from habc_gym.problem import Problem

__all__ = ["Target", "load_problem", "repo_target", "resolve_targets"]


@dataclass(frozen=True)
class Target:
    """One configured instance: a repository instance (``instance``) or a map with start and goal."""

    name: str
    instance: str | None = None
    map: Any = None
    start: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None

    @property
    def key(self) -> tuple | None:
        """Hashable identity for the shared cache (None for in-memory maps)."""
        if self.instance is not None:
            return ("instance", self.instance)
        if isinstance(self.map, (str, os.PathLike)):
            return ("file", str(Path(self.map).resolve()), self.start, self.goal)
        return None


def _point(value: Any, what: str) -> tuple[float, float]:
    ok = (isinstance(value, (list, tuple, np.ndarray)) and len(value) == 2
          and all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) and math.isfinite(v)
                  for v in value))
    if not ok:
        raise InputError(f"{what} {value!r}: expected (x, y), two finite numbers")
    return float(value[0]), float(value[1])


def _custom(index: int, item: Any) -> Target:
    where = f"instances[{index}]"
    if isinstance(item, Mapping):
        unknown = sorted(set(item) - {"map", "start", "goal", "name"})
        if unknown or not {"map", "start", "goal"} <= set(item):
            raise InputError(f"{where}: keys {sorted(item)}, expected map, start, goal (and optional name)")
        map_, start, goal, name = item["map"], item["start"], item["goal"], item.get("name")
    elif isinstance(item, (tuple, list)) and len(item) == 3:
        (map_, start, goal), name = item, None
    else:
        raise InputError(f"{where} = {item!r}: expected an instance name, {{'map', 'start', 'goal'}} or "
                         "(map, start, goal)")
    if not isinstance(map_, (str, os.PathLike, GridMap, np.ndarray)):
        raise InputError(f"{where}: map {map_!r}, expected a map file path, a GridMap or a boolean array")
    start, goal = _point(start, f"{where}: start"), _point(goal, f"{where}: goal")
    if name is None:
        stem = Path(map_).stem if isinstance(map_, (str, os.PathLike)) else "map"
        name = f"{stem}:{start[0]:g},{start[1]:g}->{goal[0]:g},{goal[1]:g}"
    if not isinstance(name, str) or not name:
        raise InputError(f"{where}: name {name!r}, expected a non-empty string")
    return Target(name, map=map_, start=start, goal=goal)


def repo_target(name: str) -> Target:
    from habc_gym.instances import get_instance

    return Target(get_instance(name).name, instance=name)


def resolve_targets(instances: Any) -> tuple[Target, ...]:
    from habc_gym.envs.splits import load_splits
    from habc_gym.instances import INSTANCE_NAMES

    if instances is None:
        targets = [repo_target(name) for name in INSTANCE_NAMES]
    elif isinstance(instances, str):
        splits = load_splits()
        if instances in splits:
            targets = [repo_target(name) for name in splits[instances]]
        elif instances in INSTANCE_NAMES:
            targets = [repo_target(instances)]
        else:
            raise InputError(f"instances={instances!r}: expected a split name ({', '.join(splits)}), an instance "
                             f"name ({INSTANCE_NAMES[0]} ... {INSTANCE_NAMES[-1]}) or a list of them")
    elif isinstance(instances, Mapping):
        targets = [_custom(0, instances)]
    elif isinstance(instances, (list, tuple)):
        if not instances:
            raise InputError("instances=[]: expected at least one instance")
        targets = [repo_target(item) if isinstance(item, str) else _custom(i, item)
                   for i, item in enumerate(instances)]
    else:
        raise InputError(f"instances={instances!r}: expected None, a split name, or a list of instance names, "
                         "{'map', 'start', 'goal'} dicts or (map, start, goal) tuples")
    names = [t.name for t in targets]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InputError(f"instances: {twice[0]!r} is listed twice (give custom maps distinct 'name's)")
    return tuple(targets)


def load_problem(target: Target, config: PlannerConfig) -> Problem:
    """The target's problem under ``config``'s weights, ``min_clearance`` and ``min_segment``.

    Raises:
        MapError: the target's map file cannot be read.
    """
    if target.instance is not None:
        from habc_gym.instances import get_instance, instance_grid

        inst = get_instance(target.instance)
        grid, start, goal = instance_grid(inst.name), inst.start, inst.goal
    else:
        from habc_gym.grid.io import resolve_map

        grid, start, goal = resolve_map(target.map), target.start, target.goal
    return Problem(grid, start, goal, weights=config.weights, min_clearance=config.min_clearance,
                   min_segment=config.min_segment)
