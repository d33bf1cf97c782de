"""A trained policy's card: ``NAME.json`` beside ``NAME.zip``, what the policy was trained for.

``agents/train.py`` writes it (:func:`write_card`) next to the final and the best model;
:mod:`habc_gym.cards` reads it (:func:`read_card`, re-exported here). It records the env the policy
learned on: the planner preset and its overrides (the settings the policy does not set), the
budget (kind and size: the horizon its ``budget_used`` observation measured), the action set,
the reward and the instances, plus the algorithm, seed, timesteps and training time. Under that
policy, :func:`habc_gym.plan` and ``habc-gym plan --policy`` take the card's preset and budget
when the caller names none, so a policy runs by default under the conditions it was trained for.

A model without a card (an SB3 ``.zip`` saved elsewhere) runs under the defaults of
:mod:`habc_gym.defaults`.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from habc_gym.cards import card_path, read_card

__all__ = ["card_path", "env_card", "read_card", "write_card"]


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
