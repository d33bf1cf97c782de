"""Named instance splits (``configs/splits.yml``): which instances train a policy, which test it.

``get_split("train")`` and ``get_split("test")`` read the committed file; ``"paper"`` is every
instance of :data:`habc_gym.instances.INSTANCE_NAMES` (the set of that name that experiment
configs use too; its former name ``"all"`` is refused with one line). The file is checked when
read: known instance names only, no duplicates, and ``train`` and ``test`` disjoint.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from habc_gym import _paths
from habc_gym._yaml import read_yaml
from habc_gym.errors import InputError
from habc_gym.instances import INSTANCE_NAMES, PAPER_SET, RETIRED_SET_NAMES, check_set_name

__all__ = ["SPLITS_FILE", "get_split", "load_splits"]

SPLITS_FILE = "splits.yml"
"""File name under ``configs/``."""


def load_splits(path: str | Path | None = None) -> dict[str, tuple[str, ...]]:
    """Read a splits file: a top-level ``splits:`` mapping of split name -> list of instance names.

    Args:
        path: the YAML file (default ``configs/splits.yml``).

    Returns:
        Splits by name, in file order, plus ``"paper"`` (every instance).

    Raises:
        InputError: the file is missing or malformed, names an unknown instance or repeats one, or
            its ``train`` and ``test`` splits overlap.
    """
    file = Path(path) if path is not None else _paths.configs_dir() / SPLITS_FILE
    return dict(_load_cached(str(file)))


@lru_cache(maxsize=4)
def _load_cached(file: str) -> dict[str, tuple[str, ...]]:
    path = Path(file)
    data = read_yaml(path, "splits file")
    if not isinstance(data, dict) or not isinstance(data.get("splits"), dict) or not data["splits"]:
        raise InputError(f"{path}: expected a top-level 'splits:' mapping of split name -> list of instances")
    known = set(INSTANCE_NAMES)
    splits: dict[str, tuple[str, ...]] = {}
    for name, members in data["splits"].items():
        if not isinstance(name, str) or name == PAPER_SET or name in RETIRED_SET_NAMES:
            raise InputError(f"{path}: split name {name!r}: expected a string other than {PAPER_SET!r} (built in: "
                             f"every instance) and {', '.join(map(repr, RETIRED_SET_NAMES))} (its former name)")
        if not isinstance(members, list) or not members:
            raise InputError(f"{path}: split {name}: expected a non-empty list of instance names")
        for member in members:
            if member not in known:
                raise InputError(f"{path}: split {name}: unknown instance {member!r}, expected one of "
                                 f"{', '.join(INSTANCE_NAMES)}")
        if len(set(members)) != len(members):
            twice = next(m for m in members if members.count(m) > 1)
            raise InputError(f"{path}: split {name}: instance {twice!r} is listed twice")
        splits[name] = tuple(members)
    overlap = sorted(set(splits.get("train", ())) & set(splits.get("test", ())))
    if overlap:
        raise InputError(f"{path}: instances {', '.join(overlap)} are in both train and test")
    splits[PAPER_SET] = INSTANCE_NAMES
    return splits


def get_split(name: str) -> tuple[str, ...]:
    """The instance names of a split.

    Args:
        name: ``"train"``, ``"test"``, ``"paper"`` or another split of the file.

    Raises:
        InputError: unknown split (the message lists the valid names), or the retired ``"all"``.
    """
    check_set_name(name)
    splits = load_splits()
    if not isinstance(name, str) or name not in splits:
        raise InputError(f"split {name!r} does not exist: expected one of {', '.join(splits)}")
    return splits[name]
