"""Small experiment configs on tiny maps built in code (a wall with a gap; a boxed, unreachable goal)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml

#: Fields of a record that depend on the machine's clock, not on the seed and the budget.
TIMING = ("seconds", "init_seconds", "wall_seconds", "cpu_seconds", "finished", "workers", "backend", "host")


def wall_map() -> np.ndarray:
    occ = np.zeros((60, 60), dtype=bool)
    occ[:45, 30] = True
    return occ


def box_map() -> np.ndarray:
    occ = np.zeros((60, 60), dtype=bool)
    occ[40:51, 40] = occ[40:51, 50] = True
    occ[40, 40:51] = occ[50, 40:51] = True
    return occ


def make_maps(tmp_path: Path) -> Path:
    folder = tmp_path / "maps"
    folder.mkdir()
    np.save(folder / "wall.npy", wall_map())
    np.save(folder / "box.npy", box_map())
    return folder


def write_config(folder: Path, **overrides: Any) -> Path:
    """A config in ``folder`` whose maps are ``maps/wall.npy`` (relative, as a user writes them)."""
    data: dict[str, Any] = {
        "instances": [{"name": "wall_low", "map": "maps/wall.npy", "start": [5, 5], "goal": [55, 5]},
                      {"name": "wall_high", "map": "maps/wall.npy", "start": [5, 55], "goal": [55, 20]}],
        "algorithms": ["HABC-GA", "HABC-GA:fast"],
        "seeds": 2,
        "budget": {"generations": 6},
    }
    data.update(overrides)
    path = folder / "exp.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def deterministic(record: dict[str, Any]) -> dict[str, Any]:
    """A record without its clock-dependent fields (the history keeps its objective and evaluations)."""
    out = {k: v for k, v in record.items() if k not in TIMING}
    out["history"] = {k: v for k, v in record["history"].items() if k != "seconds"}
    out["polish"] = None if record.get("polish") is None else {
        k: v for k, v in record["polish"].items() if k != "seconds"}
    return out


def by_key(records: list[dict[str, Any]]) -> dict[tuple[str, str, int], dict[str, Any]]:
    return {(r["instance"], r["algorithm"], r["seed"]): r for r in records}
