"""Stable-Baselines3 agents for ``HABCGA-v0``: training, evaluation and loading trained policies.

- :mod:`habc_gym.rl.train` (``agents/train.py``, ``habc-gym train``): rl-zoo style training.
- :mod:`habc_gym.rl.evaluate` (``agents/evaluate.py``, ``habc-gym evaluate``): learned vs paper,
  random and the best static setting on held-out instances.
- :mod:`habc_gym.rl.hyperparams`: ``configs/<algo>.yml`` reading.
- :mod:`habc_gym.rl.args`: the scripts' shared argument types and error handling.
- :func:`load_model`: a saved ``.zip`` as a policy for ``habc_gym.plan(..., policy=...)``.

Importing this package does not import torch or SB3; the functions do.
"""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path
from typing import Any

from habc_gym import _paths
from habc_gym.envs.spaces import check_spaces
from habc_gym.errors import InputError
from habc_gym.rl.args import ArgParser, run_main

__all__ = ["SHIPPED_MODEL", "ArgParser", "check_spaces", "detect_algo", "load_model", "resolve_policy", "run_main"]

SHIPPED_MODEL = _paths.REPO_ROOT / "agents" / "policies" / "ppo_habcga.zip"
"""The trained policy shipped with the repository (``policy="learned"``)."""


def detect_algo(path: str | os.PathLike) -> str:
    """The algorithm (``"ppo"``, ``"a2c"``, ``"sac"``) that saved an SB3 ``.zip``, read from its ``data`` entry.

    Raises:
        InputError: not a readable SB3 zip.
    """
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data").decode("utf-8"))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise InputError(f"{path}: not a Stable-Baselines3 model zip ({type(exc).__name__})") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: not a Stable-Baselines3 model zip (no data mapping)")
    if "clip_range" in data:
        return "ppo"
    if "learning_starts" in data or "tau" in data:
        return "sac"
    if "gae_lambda" in data:
        return "a2c"
    raise InputError(f"{path}: a model of an algorithm other than {', '.join(('ppo', 'sac', 'a2c'))}")


def load_model(path: str | os.PathLike, env: Any = None, algo: str | None = None, device: str = "cpu") -> Any:
    """Load a trained model (PPO, A2C or SAC, detected from the file) and check its spaces.

    Args:
        path: the ``.zip`` written by ``agents/train.py`` (or any SB3 ``save``).
        env: an env whose observation and action spaces the model must match (default: none checked).
        algo: skip detection.
        device: torch device (default cpu).

    Raises:
        InputError: missing or unreadable file, or spaces that do not match ``env`` (one line naming
            the file and what was expected).
    """
    from habc_gym.rl.hyperparams import algo_class

    file = Path(path)
    if not file.is_file():
        raise InputError(f"policy file {file} not found: expected a .zip saved by agents/train.py")
    cls = algo_class(algo or detect_algo(file))
    try:
        model = cls.load(file, device=device)
    except Exception as exc:  # noqa: BLE001 - any failure to unpickle is the file's fault
        raise InputError(f"{file}: cannot be loaded as {cls.__name__} ({type(exc).__name__}: "
                         f"{' '.join(str(exc).split())[:160]})") from None
    if env is not None:
        check_spaces(model, env, file)
    return model


def resolve_policy(policy: Any) -> tuple[Any, str]:
    """A policy for ``habc_gym.plan(..., policy=...)`` and its label.

    Args:
        policy: ``"learned"`` (:data:`SHIPPED_MODEL`), a path to a ``.zip`` saved by
            ``agents/train.py``, or an object with SB3's ``predict(obs, state, episode_start,
            deterministic)`` (an SB3 model, a ``habc_gym.envs.control`` policy). ``"paper"`` is handled
            by ``plan`` itself, without an env.

    Returns:
        ``(policy, label)``; ``label`` is ``"learned"``, the path as given, or the class name.

    Raises:
        InputError: a missing or unloadable file, or anything else.
    """
    if isinstance(policy, str) and policy == "learned":
        if not SHIPPED_MODEL.is_file():
            raise InputError(f"policy 'learned': the shipped model {SHIPPED_MODEL} is missing")
        return load_model(SHIPPED_MODEL), "learned"
    if isinstance(policy, (str, os.PathLike)):
        file = Path(policy)
        if not file.is_file():
            raise InputError(f"policy {str(policy)!r}: file not found, expected 'paper', 'learned' or a .zip "
                             "saved by agents/train.py")
        return load_model(file), str(policy)
    if callable(getattr(policy, "predict", None)):
        return policy, type(policy).__name__
    raise InputError(f"policy {policy!r}: expected 'paper', 'learned', a .zip path or an object with predict()")
