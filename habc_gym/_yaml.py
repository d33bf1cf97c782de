"""Reading the project's YAML files (instances, splits, presets, SB3 configs) with one-line errors."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from habc_gym.errors import InputError


def read_yaml(path: Path, what: str) -> Any:
    """``yaml.safe_load`` of a file.

    Args:
        path: the file.
        what: how messages name it, e.g. ``"instances file"``.

    Raises:
        InputError: the file is missing, unreadable, not UTF-8, or not valid YAML (one line).
    """
    import yaml

    if not path.is_file():
        raise InputError(f"{path}: cannot read {what}: file not found, expected a YAML file")
    try:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise InputError(f"{path}: {what} cannot be read as YAML ({' '.join(str(exc).split())[:200]})") from None
