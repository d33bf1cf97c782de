"""Where the repository's data folders are: ``maps/`` and ``configs/``.

By default they sit in the repository root (the folder above the package). Set the environment
variable ``HABC_GYM_DATA`` to a folder holding ``maps/`` and ``configs/`` to use another copy (an
installed package, a read-only data volume). :func:`maps_dir` and :func:`configs_dir` read the
variable at each call.
"""

from __future__ import annotations

import os
from pathlib import Path

from habc_gym.errors import InputError

__all__ = ["DATA_ENV", "REPO_ROOT", "configs_dir", "data_root", "maps_dir"]

REPO_ROOT = Path(__file__).resolve().parent.parent
"""The checkout's root folder (holds ``habc_gym/``, ``maps/``, ``configs/``)."""
DATA_ENV = "HABC_GYM_DATA"
"""Environment variable naming a folder that holds ``maps/`` and ``configs/``."""


def data_root() -> Path:
    """``$HABC_GYM_DATA`` when set and non-empty, else :data:`REPO_ROOT`."""
    value = os.environ.get(DATA_ENV, "").strip()
    return Path(value).expanduser() if value else REPO_ROOT


def _existing(name: str) -> Path:
    root = data_root()
    folder = root / name
    if not folder.is_dir():
        origin = f"${DATA_ENV}={root}" if os.environ.get(DATA_ENV, "").strip() else f"the repository root {root}"
        raise InputError(f"data folder {folder} not found: expected {name}/ under {origin}")
    return folder


def maps_dir() -> Path:
    """The ``maps/`` folder.

    Raises:
        InputError: it does not exist.
    """
    return _existing("maps")


def configs_dir() -> Path:
    """The ``configs/`` folder.

    Raises:
        InputError: it does not exist.
    """
    return _existing("configs")

