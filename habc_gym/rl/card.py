"""A trained policy's card: ``NAME.json`` beside ``NAME.zip``, what the policy was trained for.

``agents/train.py`` writes it next to the final and the best model. It records the env the policy
learned on: the planner preset and its overrides (the settings the policy does not set), the
budget (kind and size: the horizon its ``budget_used`` observation measured), the action set,
the reward and the instances, plus the algorithm, seed, timesteps and training time. Under that
policy, :func:`habc_gym.plan` and ``habc-gym plan --policy`` take the card's preset and budget
when the caller names none, so a policy runs by default under the conditions it was trained for.

A model without a card (an SB3 ``.zip`` saved elsewhere) runs under :data:`~habc_gym.config.POLICY_PRESET`
and :data:`~habc_gym.budget.DEFAULT_GENERATIONS` generations, as before cards existed.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from habc_gym.errors import InputError

__all__ = ["card_path", "env_card", "read_card", "write_card"]


def card_path(model: str | os.PathLike) -> Path:
    """The card of a model file: the same name with ``.json``."""
    return Path(model).with_suffix(".json")


def env_card(env: Any) -> dict[str, Any]:
    """The card fields an ``HABCGA-v0`` env (unwrapped) defines: preset, overrides, budget, action
    set, reward, instances and the generated-map spec; ``{}`` for another env."""
    from habc_gym.config import preset as load_preset
    from habc_gym.envs.habcga_env import HABCGAEnv

    if not isinstance(env, HABCGAEnv):
        return {}
    return {"preset": env.preset, "config": env.config.delta(load_preset(env.preset)),
            "budget": env.budget.to_dict(), "action_set": env.action_set, "reward": env.reward_name,
            "instances": list(env.instance_names),
            "generated": None if env.generated is None else {"kinds": list(env.generated.kinds),
                                                              "sides": list(env.generated.sides),
                                                              "share": env.generated.share}}


def write_card(model: str | os.PathLike, card: dict[str, Any]) -> Path:
    """Write ``card`` beside ``model``; returns the card's path."""
    path = card_path(model)
    path.write_text(json.dumps(card, indent=2, sort_keys=False, default=str) + "\n", encoding="utf-8")
    return path


def read_card(model: str | os.PathLike) -> dict[str, Any] | None:
    """The card beside ``model``, or None when there is none.

    Raises:
        InputError: a card that is not a JSON object with a valid ``budget`` and ``preset``.
    """
    from habc_gym.budget import Budget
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
    from habc_gym.budget import KINDS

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
