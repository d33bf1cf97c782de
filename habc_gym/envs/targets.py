"""The instances an ``HABCGA-v0`` env plays: its ``instances`` argument parsed into :class:`Target`s.

A target is a repository instance (by name, see :mod:`habc_gym.instances`) or a map (file, GridMap
or boolean array) with start and goal; :func:`load_problem` builds its :class:`Problem`. The entry
``"generated"`` stands for a fresh random map per episode (:mod:`habc_gym.grid.generate`), drawn as
its :class:`GeneratedSpec` says.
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

__all__ = ["GENERATED", "GeneratedSpec", "Target", "load_problem", "repo_target", "resolve_generated",
           "resolve_targets"]

GENERATED = "generated"
"""The ``instances`` entry that stands for a fresh generated map per episode."""
DEFAULT_SHARE = 0.5
"""Probability of a generated map per episode when fixed instances are configured beside it."""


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


@dataclass(frozen=True)
class GeneratedSpec:
    """Which random maps an env draws (:func:`habc_gym.grid.generate.generate_instance`).

    Attributes:
        kinds: the map kinds drawn from, uniformly (default: all six of
            :data:`habc_gym.grid.generate.KINDS`).
        sides: ``(low, high)``: the map's side in px, an integer drawn uniformly in ``[low, high]``
            (default ``(200, 1000)``, the paper's sizes; ``low == high`` fixes it).
        share: probability that an episode plays a generated map when fixed instances are also
            configured (default :data:`DEFAULT_SHARE`); 1.0 when only generated maps are.
    """

    kinds: tuple[str, ...]
    sides: tuple[int, int]
    share: float

    def draw(self, rng: np.random.Generator) -> Any:
        """A :class:`~habc_gym.grid.generate.GeneratedInstance`: kind, side, map and endpoints, all
        drawn from ``rng`` (no draw for a single kind or a fixed side)."""
        from habc_gym.grid.generate import generate_instance

        kind = self.kinds[int(rng.integers(len(self.kinds)))] if len(self.kinds) > 1 else self.kinds[0]
        low, high = self.sides
        side = int(rng.integers(low, high + 1)) if high > low else low
        return generate_instance(kind=kind, side=side, rng=rng)


def resolve_generated(generated: Any, mixed: bool) -> GeneratedSpec:
    """Parse the env's ``generated`` argument: None (defaults) or a dict with optional ``kinds`` (a
    kind or a list of kinds), ``sides`` (an integer or ``[low, high]``) and ``share`` (a probability
    in (0, 1], only when ``mixed``: fixed instances are configured too).

    Raises:
        InputError: an unknown key, kind, a side outside [64, 8192], a bad range or share.
    """
    from habc_gym.grid.generate import KINDS, MAX_SIDE, MIN_SIDE

    spec = {} if generated is None else generated
    if not isinstance(spec, Mapping):
        raise InputError(f"generated={generated!r}: expected None or a dict with keys kinds, sides, share")
    unknown = sorted(set(spec) - {"kinds", "sides", "share"})
    if unknown:
        raise InputError(f"generated: unknown key {unknown[0]!r}, expected kinds, sides or share")
    kinds = spec.get("kinds", KINDS)
    kinds = [kinds] if isinstance(kinds, str) else kinds
    if (not isinstance(kinds, (list, tuple)) or not kinds or any(k not in KINDS for k in kinds)
            or len(set(kinds)) != len(kinds)):
        raise InputError(f"generated: kinds={spec.get('kinds')!r}, expected distinct names among {', '.join(KINDS)}")
    sides = spec.get("sides", (MIN_SIDE, MAX_SIDE))
    if isinstance(sides, (int, np.integer)) and not isinstance(sides, bool):
        sides = (sides, sides)
    ok = (isinstance(sides, (list, tuple)) and len(sides) == 2
          and all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and 64 <= v <= 8192 for v in sides)
          and sides[0] <= sides[1])
    if not ok:
        raise InputError(f"generated: sides={spec.get('sides')!r}, expected a side or [low, high], integers "
                         "with 64 <= low <= high <= 8192 (px)")
    if "share" in spec:
        share = spec["share"]
        if not mixed:
            raise InputError("generated: share applies only when fixed instances are configured beside "
                             "'generated' (e.g. instances=['train', 'generated'])")
        if isinstance(share, bool) or not isinstance(share, (int, float)) or not 0 < share <= 1:
            raise InputError(f"generated: share={share!r}, expected a probability in (0, 1]")
    else:
        share = DEFAULT_SHARE if mixed else 1.0
    return GeneratedSpec(tuple(kinds), (int(sides[0]), int(sides[1])), float(share))


def repo_target(name: str) -> Target:
    from habc_gym.instances import get_instance

    return Target(get_instance(name).name, instance=name)


def resolve_targets(instances: Any) -> tuple[tuple[Target, ...], bool]:
    """The fixed targets of the env's ``instances`` argument, and whether ``"generated"`` is among them.

    Raises:
        InputError: an unknown name, a malformed entry, an empty list, a name listed twice.
    """
    from habc_gym.envs.splits import load_splits
    from habc_gym.instances import INSTANCE_NAMES, check_set_name

    generated = False
    if instances is None:
        targets = [repo_target(name) for name in INSTANCE_NAMES]
    elif isinstance(instances, str):
        splits = load_splits()
        if instances == GENERATED:
            targets, generated = [], True
        elif instances in splits:
            targets = [repo_target(name) for name in splits[instances]]
        elif instances in INSTANCE_NAMES:
            targets = [repo_target(instances)]
        else:
            check_set_name(instances)
            raise InputError(f"instances={instances!r}: expected a split name ({', '.join(splits)}), an instance "
                             f"name ({INSTANCE_NAMES[0]} ... {INSTANCE_NAMES[-1]}), 'generated' or a list of them")
    elif isinstance(instances, Mapping):
        targets = [_custom(0, instances)]
    elif isinstance(instances, (list, tuple)):
        if not instances:
            raise InputError("instances=[]: expected at least one instance")
        splits = load_splits()
        targets = []
        for i, item in enumerate(instances):
            if isinstance(item, str) and item == GENERATED:
                if generated:
                    raise InputError("instances: 'generated' is listed twice")
                generated = True
            elif isinstance(item, str) and item in splits and item not in INSTANCE_NAMES:
                targets.extend(repo_target(name) for name in splits[item])
            else:
                targets.append(repo_target(item) if isinstance(item, str) else _custom(i, item))
    else:
        raise InputError(f"instances={instances!r}: expected None, a split name, 'generated', or a list of instance "
                         "or split names, 'generated', {'map', 'start', 'goal'} dicts or (map, start, goal) tuples")
    names = [t.name for t in targets]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InputError(f"instances: {twice[0]!r} is listed twice (give custom maps distinct 'name's)")
    return tuple(targets), generated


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
