"""Stable-Baselines3 agents for ``HABCGA-v0``: training, tuning and evaluation.

- :mod:`habc_gym.rl.train` (``agents/train.py``, ``habc-gym train``): rl-zoo style training.
- :mod:`habc_gym.rl.evaluate` (``agents/evaluate.py``, ``habc-gym evaluate``): learned vs
  ``paper``, ``tuned``, ``fast`` and random actions on held-out instances and unseen maps.
- :mod:`habc_gym.rl.headroom` (``agents/headroom.py``): what any controller could gain over ``tuned``.
- :mod:`habc_gym.rl.tune` (``agents/tune.py``; no ``habc-gym`` command): the best static setting by Optuna.
- :mod:`habc_gym.rl.hyperparams`: ``configs/<algo>.yml`` reading.
- :mod:`habc_gym.rl.args`: the scripts' shared argument types and error handling.

Loading a trained policy is :mod:`habc_gym.envs.policy` and reading its card :mod:`habc_gym.cards`
(``plan()`` needs them without this package); their names are re-exported here for the scripts.

Importing this package does not import torch or SB3; the functions do.
"""

from __future__ import annotations

from habc_gym.cards import SHIPPED_MODEL, policy_card
from habc_gym.envs.policy import detect_algo, load_model, resolve_policy
from habc_gym.envs.spaces import check_spaces
from habc_gym.rl.args import ArgParser, run_main

__all__ = ["SHIPPED_MODEL", "ArgParser", "check_spaces", "detect_algo", "load_model", "policy_card",
           "resolve_policy", "run_main"]
