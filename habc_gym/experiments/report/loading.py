"""Reading run directories for the report: one directory's config and records, or several put side by side."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from habc_gym.errors import InputError
from habc_gym.experiments.config import ExperimentConfig, config_from_resolved
from habc_gym.experiments.store import CONFIG_FILE, RUNS_FILE, read_runs, require_unique

__all__ = ["combine_experiments", "load_experiment"]


def load_experiment(folder: str | Path) -> tuple[ExperimentConfig, list[dict[str, Any]]]:
    """The config and the records of a run directory (read only; a torn last line is ignored).

    Raises:
        InputError: not a run directory, a malformed record, or a run stored twice.
    """
    folder = Path(folder)
    path = folder / CONFIG_FILE
    if not path.is_file():
        raise InputError(f"{folder}: not a run directory (no {CONFIG_FILE}); expected the --out DIR of "
                         "habc-gym experiment")
    try:
        config = config_from_resolved(json.loads(path.read_text(encoding="utf-8"))["config"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"{path}: cannot be read as a run directory's config ({exc})") from None
    records = read_runs(folder / RUNS_FILE)
    require_unique(folder / RUNS_FILE, records)
    return config, records


#: What run directories must share to be reported side by side.
_SHARED = ("instances", "seeds", "budget", "min_clearance")


def combine_experiments(folders: Sequence[str | Path], algorithms: Sequence[str] | None = None
                        ) -> tuple[ExperimentConfig, list[dict[str, Any]]]:
    """One config and the records of several run directories of the same instances (names, grids,
    start, goal), seeds, budget and ``min_clearance``: the algorithms of all of them (each from the
    first directory that lists it), restricted to and ordered as ``algorithms`` when given.

    Raises:
        InputError: no directory, a directory that is not a run directory, directories of
            different instances, seeds, budget or clearance, or an algorithm none of them holds.
    """
    from dataclasses import replace

    from habc_gym.experiments.config import fingerprint

    if not folders:
        raise InputError("report: expected at least one run directory")
    loaded = [(Path(f), *load_experiment(f)) for f in folders]
    first_dir, first, _ = loaded[0]
    base = fingerprint(first.resolved())
    source: dict[str, Path] = {}
    for folder, config, _ in loaded:
        other = fingerprint(config.resolved())
        differ = [k for k in _SHARED if other[k] != base[k]]
        if differ:
            raise InputError(f"{folder}: its {', '.join(differ)} differ from those of {first_dir}; expected run "
                             "directories of the same instances, seeds, budget and min_clearance")
        for alg in config.algorithms:
            source.setdefault(alg, folder)
    chosen = list(source) if algorithms is None else list(algorithms)
    missing = [a for a in chosen if a not in source]
    if missing or not chosen or len(set(chosen)) != len(chosen):
        raise InputError(f"report: algorithms {','.join(chosen) or '(none)'}: expected distinct names among those "
                         f"of the run directories ({', '.join(source)})")
    records = [r for folder, _, runs in loaded for r in runs
               if r["algorithm"] in chosen and source[r["algorithm"]] == folder]
    notes = [c.note.strip() for _, c, _ in loaded if c.note.strip()]
    config = replace(first, algorithms=tuple(chosen), note="\n\n".join(dict.fromkeys(notes)))
    return config, records
