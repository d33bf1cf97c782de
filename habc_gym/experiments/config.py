"""Experiment configs: which instances, algorithms and seeds, under which budget.

A config is a YAML mapping with the keys

``instances`` (required)
    a list; each entry a built-in instance name (``A_MD`` ... ``F_VA``, see ``habc-gym instances``;
    ``A_MD_clear`` ... ``F_VA_clear``: the clear set, the same endpoints with clearance >= 5 px), the
    name of a whole set (``paper``: the 24 of Table 1, ``clear``: the 24 clear ones), or a mapping
    ``{name, map, start: [x, y], goal: [x, y]}`` with optional ``unknown`` (``occupied``, the
    default, or ``free``: how unknown cells of ROS maps count). A relative
    ``map`` path is resolved against the folder of the config file.
``algorithms`` (required)
    a list of names of :mod:`habc_gym.algorithms` (``HABC-GA``, ``HABC-GA:fast``,
    ``HABC-GA+static:0.6,0.8,15`` and every registered name), validated by the registry.
``seeds`` (required)
    a count ``N`` (seeds ``0 .. N-1``) or a list of distinct integers ``>= 0``. Run ``i`` of an
    algorithm on an instance gets the seed itself (the same seed on every instance and algorithm, as
    ``habc-gym plan --seed``).
``budget`` (required)
    one of ``{seconds: S}`` (the paper's protocol; machine-dependent), ``{evaluations: N}`` or
    ``{generations: N}`` (reproducible bit for bit).
``min_clearance`` (optional, default :data:`habc_gym.defaults.MIN_CLEARANCE`, 1 px)
    the robot radius in px of every problem.
``note`` (optional)
    free text, copied into the report.

:func:`load_config` checks all of it, loads every map and builds every problem (so a bad start
or goal is reported before anything runs), and returns an :class:`ExperimentConfig` whose
:meth:`~ExperimentConfig.resolved` form is what the run directory keeps and every run record
carries. Two configs are the same experiment when their :meth:`~ExperimentConfig.fingerprint`
agree: instance names, grids (by content hash), start, goal and ``unknown``; algorithms; seeds;
budget; ``min_clearance``. Map paths and the note may change (a moved checkout resumes).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from habc_gym._checks import is_integer, is_number
from habc_gym._yaml import read_yaml
from habc_gym.budget import Budget
from habc_gym.defaults import MIN_CLEARANCE
from habc_gym.errors import HabcError, InputError
from habc_gym.grid.gridmap import GridMap

__all__ = ["ExperimentConfig", "InstanceSpec", "load_config", "config_from_dict", "config_digest", "grid_digest"]

KEYS = ("instances", "algorithms", "seeds", "budget", "min_clearance", "note")
REQUIRED = ("instances", "algorithms", "seeds", "budget")
INSTANCE_KEYS = ("name", "map", "start", "goal", "unknown")
FORMAT = 1


@dataclass(frozen=True)
class InstanceSpec:
    """One instance of an experiment: a name, a map file, start and goal (px)."""

    name: str
    map: str
    start: tuple[float, float]
    goal: tuple[float, float]
    unknown: str = "occupied"
    builtin: bool = False
    grid_sha256: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "map": self.map, "start": list(self.start), "goal": list(self.goal),
                "unknown": self.unknown, "builtin": self.builtin, "grid_sha256": self.grid_sha256}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> InstanceSpec:
        return cls(data["name"], data["map"], tuple(data["start"]), tuple(data["goal"]),  # type: ignore[arg-type]
                   data.get("unknown", "occupied"), bool(data.get("builtin", False)), data.get("grid_sha256", ""))


@dataclass(frozen=True)
class ExperimentConfig:
    """A checked experiment config (see the module docstring)."""

    instances: tuple[InstanceSpec, ...]
    algorithms: tuple[str, ...]
    seeds: tuple[int, ...]
    budget: Budget
    min_clearance: float = MIN_CLEARANCE
    note: str = ""
    source: str = ""

    @property
    def runs(self) -> list[tuple[str, str, int]]:
        """Every ``(instance, algorithm, seed)``, instance-major, in config order."""
        return [(i.name, a, s) for i in self.instances for a in self.algorithms for s in self.seeds]

    def instance(self, name: str) -> InstanceSpec:
        for spec in self.instances:
            if spec.name == name:
                return spec
        raise KeyError(name)

    def resolved(self) -> dict[str, Any]:
        """The JSON form kept in ``DIR/config.json`` and in every run record."""
        return {"format": FORMAT, "instances": [i.to_dict() for i in self.instances],
                "algorithms": list(self.algorithms), "seeds": list(self.seeds), "budget": self.budget.to_dict(),
                "min_clearance": self.min_clearance, "note": self.note}

    def fingerprint(self) -> dict[str, Any]:
        """What makes two configs the same experiment (no paths, no note)."""
        return fingerprint(self.resolved())


def fingerprint(resolved: dict[str, Any]) -> dict[str, Any]:
    """The comparable part of a :meth:`ExperimentConfig.resolved` dict."""
    return {
        "format": resolved.get("format"),
        "instances": [{k: i.get(k) for k in ("name", "start", "goal", "unknown", "grid_sha256")}
                      for i in resolved.get("instances", [])],
        "algorithms": resolved.get("algorithms"),
        "seeds": resolved.get("seeds"),
        "budget": resolved.get("budget"),
        "min_clearance": resolved.get("min_clearance"),
    }


def config_digest(resolved: dict[str, Any]) -> str:
    """SHA-256 of a resolved config's :func:`fingerprint` (what each run record names it by)."""
    return hashlib.sha256(json.dumps(fingerprint(resolved), sort_keys=True).encode()).hexdigest()


def config_from_resolved(resolved: dict[str, Any]) -> ExperimentConfig:
    """An :class:`ExperimentConfig` back from its resolved form (no checks, no map loading)."""
    return ExperimentConfig(tuple(InstanceSpec.from_dict(i) for i in resolved["instances"]),
                            tuple(resolved["algorithms"]), tuple(resolved["seeds"]), Budget(**resolved["budget"]),
                            float(resolved.get("min_clearance", MIN_CLEARANCE)), resolved.get("note", ""))


def grid_digest(grid: GridMap) -> str:
    """SHA-256 of a grid's shape and occupancy (what a run sees of its map)."""
    h = hashlib.sha256(f"{grid.height}x{grid.width}:".encode())
    h.update(grid.occupied.tobytes())
    return h.hexdigest()


def load_config(path: str | Path, *, check_problems: bool = True) -> ExperimentConfig:
    """Read and check an experiment config file (see the module docstring).

    Raises:
        InputError, MapError: one line naming the file, the key or value, and what was expected.
    """
    path = Path(path)
    data = read_yaml(path, "experiment config")
    return config_from_dict(data, base=path.parent, where=str(path), check_problems=check_problems)


def config_from_dict(data: Any, *, base: str | Path = ".", where: str = "<config>",
                     check_problems: bool = True) -> ExperimentConfig:
    """Check a config mapping (``base``: the folder relative map paths are resolved against)."""
    from habc_gym.algorithms import lookup

    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a mapping with keys {', '.join(REQUIRED)}")
    unknown = [k for k in data if k not in KEYS]
    if unknown:
        raise InputError(f"{where}: unknown key {unknown[0]!r}, expected one of {', '.join(KEYS)}")
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise InputError(f"{where}: missing key {missing[0]!r} (required: {', '.join(REQUIRED)})")

    algorithms = data["algorithms"]
    if not isinstance(algorithms, list) or not algorithms:
        raise InputError(f"{where}: algorithms {algorithms!r}, expected a non-empty list of names")
    for name in algorithms:
        try:
            lookup(name)
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None
    _no_duplicates(where, "algorithm", algorithms)

    seeds = _seeds(where, data["seeds"])
    budget = _budget(where, data["budget"])
    min_clearance = data.get("min_clearance", MIN_CLEARANCE)
    if not (is_number(min_clearance) and math.isfinite(min_clearance) and min_clearance > 0):
        raise InputError(f"{where}: min_clearance {min_clearance!r}, expected a number > 0 (px)")
    note = data.get("note", "")
    if not isinstance(note, str):
        raise InputError(f"{where}: note {note!r}, expected text")

    entries = data["instances"]
    if not isinstance(entries, list) or not entries:
        raise InputError(f"{where}: instances {entries!r}, expected a non-empty list of names or mappings")
    specs = [_instance(where, Path(base), entry) for entry in _expand_sets(entries)]
    _no_duplicates(where, "instance", [s.name for s in specs])
    specs = [_check_instance(where, s, float(min_clearance), check_problems) for s in specs]
    return ExperimentConfig(tuple(specs), tuple(algorithms), seeds, budget, float(min_clearance), note, where)


def _no_duplicates(where: str, what: str, names: list[str]) -> None:
    seen = set()
    for name in names:
        if name in seen:
            raise InputError(f"{where}: {what} {name!r} is listed twice, expected each once")
        seen.add(name)


def _seeds(where: str, value: Any) -> tuple[int, ...]:
    if is_integer(value):
        if value < 1:
            raise InputError(f"{where}: seeds {value!r}, expected a count >= 1 or a list of integers >= 0")
        return tuple(range(int(value)))
    if isinstance(value, list) and value and all(is_integer(v) and v >= 0 for v in value):
        seeds = tuple(int(v) for v in value)
        if len(set(seeds)) != len(seeds):
            raise InputError(f"{where}: seeds {value!r} repeat a seed, expected distinct integers")
        return seeds
    raise InputError(f"{where}: seeds {value!r}, expected a count >= 1 or a non-empty list of integers >= 0")


def _budget(where: str, value: Any) -> Budget:
    if not isinstance(value, dict) or len(value) != 1:
        raise InputError(f"{where}: budget {value!r}, expected one of {{seconds: S}}, {{evaluations: N}}, "
                         "{generations: N}, {checks: N}")
    (key, amount), = value.items()
    if key not in ("seconds", "evaluations", "generations", "checks"):
        raise InputError(f"{where}: budget key {key!r}, expected seconds, evaluations, generations or checks")
    try:
        return Budget(**{key: amount})
    except InputError as exc:
        raise InputError(f"{where}: budget {exc}") from None


def _expand_sets(entries: list[Any]) -> list[Any]:
    """The entries with each set name (``paper``, ``clear``) replaced by its instance names."""
    from habc_gym.instances import INSTANCE_SETS

    out: list[Any] = []
    for entry in entries:
        out.extend(INSTANCE_SETS[entry] if isinstance(entry, str) and entry in INSTANCE_SETS else [entry])
    return out


def _instance(where: str, base: Path, entry: Any) -> InstanceSpec:
    if isinstance(entry, str):
        from habc_gym.instances import get_instance

        try:
            inst = get_instance(entry)
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None
        return InstanceSpec(inst.name, str(inst.map_path), inst.start, inst.goal, builtin=True)
    if not isinstance(entry, dict):
        raise InputError(f"{where}: instance {entry!r}, expected a built-in name or "
                         "{name, map, start: [x, y], goal: [x, y]}")
    label = entry.get("name")
    bad = [k for k in entry if k not in INSTANCE_KEYS]
    if bad:
        raise InputError(f"{where}: instance {label!r}: unknown key {bad[0]!r}, expected {', '.join(INSTANCE_KEYS)}")
    if not isinstance(label, str) or not label.strip():
        raise InputError(f"{where}: instance {entry!r}: expected a 'name'")
    map_name = entry.get("map")
    if not isinstance(map_name, str) or not map_name:
        raise InputError(f"{where}: instance {label!r}: map {map_name!r}, expected a map file path")
    map_path = Path(map_name).expanduser()
    if not map_path.is_absolute():
        map_path = (base / map_path).resolve()
    unknown = entry.get("unknown", "occupied")
    if unknown not in ("occupied", "free"):
        raise InputError(f"{where}: instance {label!r}: unknown {unknown!r}, expected occupied or free")
    return InstanceSpec(label, str(map_path), _point(where, label, "start", entry.get("start")),
                        _point(where, label, "goal", entry.get("goal")), unknown)


def _point(where: str, label: str, key: str, value: Any) -> tuple[float, float]:
    if not (isinstance(value, list) and len(value) == 2 and all(is_number(v) and math.isfinite(v) for v in value)):
        raise InputError(f"{where}: instance {label!r}: {key} {value!r}, expected [x, y] (two finite numbers, px)")
    return float(value[0]), float(value[1])


def _check_instance(where: str, spec: InstanceSpec, min_clearance: float, check_problem: bool) -> InstanceSpec:
    """Load the map (its digest goes into the spec) and, if asked, build the problem."""
    from habc_gym.problem import Problem

    try:
        grid = load_grid(spec)
        if check_problem:
            Problem(grid, spec.start, spec.goal, min_clearance=min_clearance)
    except HabcError as exc:
        raise type(exc)(f"{where}: instance {spec.name!r}: {exc}") from None
    return InstanceSpec(spec.name, spec.map, spec.start, spec.goal, spec.unknown, spec.builtin, grid_digest(grid))


def load_grid(spec: InstanceSpec) -> GridMap:
    """The grid of an instance (built-in maps come from the shared cache)."""
    from habc_gym.grid.io import load_map
    from habc_gym.instances import _grid_cached

    if spec.builtin:
        # a built-in map is found in this installation's maps/ by its name, wherever the run
        # directory was written (a committed one is read from another clone); the digest checks it
        from habc_gym import _paths

        local = _paths.maps_dir() / Path(spec.map).name
        path = str(local) if local.exists() else spec.map
        if spec.unknown == "occupied":
            return _grid_cached(path)
        return load_map(path, unknown=spec.unknown)
    return load_map(spec.map, unknown=spec.unknown)
