"""Policy cards: what a trained policy was trained for, read from ``NAME.json`` beside ``NAME.zip``.

A card names the planner preset and its overrides, the budget, the action set and the reward a
policy learned under; :func:`habc_gym.defaults.run_settings` gives a run under that policy the
card's preset and budget when the caller names none. This module only reads cards: the training
package writes them, :mod:`habc_gym.envs.policy` loads the models beside them. It sits below both
(it needs no env, no SB3 and no torch), so the resolver reads a card without loading env code.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from habc_gym import _paths
from habc_gym.errors import InputError

__all__ = ["SHIPPED_MODEL", "card_path", "policy_card", "read_card"]

SHIPPED_MODEL = _paths.REPO_ROOT / "agents" / "policies" / "ppo_habcga.zip"
"""The trained policy shipped with the repository (``policy="learned"``)."""


def card_path(model: str | os.PathLike) -> Path:
    """The card of a model file: the same name with ``.json``."""
    return Path(model).with_suffix(".json")


def read_card(model: str | os.PathLike) -> dict[str, Any] | None:
    """The card beside ``model``, or None when there is none.

    Raises:
        InputError: a card that is not a JSON object with a valid ``budget`` and ``preset``.
    """
    from habc_gym.budget import KINDS, Budget
    from habc_gym.config import preset as load_preset

    path = card_path(model)
    if not path.is_file():
        return None
    try:
        card = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: unreadable policy card ({type(exc).__name__}); expected the JSON "
                         "written by agents/train.py") from None
    if not isinstance(card, dict):
        raise InputError(f"{path}: policy card {card!r}, expected a JSON object")
    budget = card.get("budget")
    if not isinstance(budget, dict) or len(budget) != 1 or not set(budget) <= set(KINDS):
        raise InputError(f"{path}: budget {budget!r}, expected one of {', '.join(KINDS)}, "
                         "e.g. {\"checks\": 12500000}")
    try:
        Budget(**budget)
    except InputError as exc:
        raise InputError(f"{path}: budget {exc}") from None
    if not isinstance(card.get("preset"), str):
        raise InputError(f"{path}: preset {card.get('preset')!r}, expected a preset name")
    load_preset(card["preset"])
    if not isinstance(card.get("config", {}), dict):
        raise InputError(f"{path}: config {card.get('config')!r}, expected a mapping of planner settings")
    return card


def policy_card(policy: Any) -> dict[str, Any] | None:
    """The card of ``"learned"`` (the shipped model) or of a ``.zip`` path; None for ``"paper"``,
    a policy object, a missing file or a model saved without one.

    Raises:
        InputError: an unreadable or invalid card.
    """
    if isinstance(policy, str) and policy == "paper":
        return None
    if isinstance(policy, str) and policy == "learned":
        return read_card(SHIPPED_MODEL)
    if isinstance(policy, (str, os.PathLike)) and Path(policy).is_file():
        return read_card(policy)
    return None
