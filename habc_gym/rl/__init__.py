"""Stable-Baselines3 agents for ``HABCGA-v0``: training, evaluation and loading trained policies.

- :mod:`habc_gym.rl.train` (``agents/train.py``, ``habc-gym train``): rl-zoo style training.
- :mod:`habc_gym.rl.evaluate` (``agents/evaluate.py``, ``habc-gym evaluate``): learned vs paper,
  random and the best static setting on held-out instances.
- :mod:`habc_gym.rl.hyperparams`: ``configs/<algo>.yml`` reading.
- :mod:`habc_gym.rl.args`: the scripts' shared argument types and error handling.
- :func:`load_model`: a saved ``.zip`` as a policy for ``habc_gym.plan(..., policy=...)``;
  :func:`policy_card`, :func:`policy_config`, :func:`policy_budget`: what it was trained for
  (:mod:`habc_gym.rl.card`), the defaults of a run under it.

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

__all__ = ["SHIPPED_MODEL", "ArgParser", "check_spaces", "detect_algo", "load_model", "policy_budget", "policy_card",
           "policy_config", "resolve_policy", "run_main"]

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
    except Exception as exc:
        raise InputError(f"{file}: cannot be loaded as {cls.__name__} ({type(exc).__name__}: "
                         f"{' '.join(str(exc).split())[:160]})") from None
    if env is not None:
        check_spaces(model, env, file)
    return model


_LOADED: dict[tuple[str, int, int], Any] = {}


def _load_cached(file: Path) -> Any:
    """:func:`load_model`, once per file version in a process (a policy's ``predict`` keeps no
    state between calls): the CLI loads the model before a seconds budget's clock starts, and an
    experiment's runs under one policy share it."""
    stat = file.stat()
    key = (str(file.resolve()), stat.st_mtime_ns, stat.st_size)
    if key not in _LOADED:
        _LOADED[key] = load_model(file)
    return _LOADED[key]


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
        return _load_cached(SHIPPED_MODEL), "learned"
    if isinstance(policy, (str, os.PathLike)):
        file = Path(policy)
        if not file.is_file():
            raise InputError(f"policy {str(policy)!r}: file not found, expected 'paper', 'learned' or a .zip "
                             "saved by agents/train.py")
        return _load_cached(file), str(policy)
    if callable(getattr(policy, "predict", None)):
        return policy, type(policy).__name__
    raise InputError(f"policy {policy!r}: expected 'paper', 'learned', a .zip path or an object with predict()")


def policy_card(policy: Any) -> dict[str, Any] | None:
    """The card (:mod:`habc_gym.rl.card`) of ``"learned"`` (the shipped model) or of a ``.zip``
    path; None for a policy object, a missing file or a model saved without one.

    Raises:
        InputError: an unreadable or invalid card.
    """
    from habc_gym.rl.card import read_card

    if isinstance(policy, str) and policy == "learned":
        return read_card(SHIPPED_MODEL)
    if isinstance(policy, (str, os.PathLike)) and Path(policy).is_file():
        return read_card(policy)
    return None


def policy_config(policy: Any) -> Any:
    """The planner settings a policy was trained under (its card's preset and overrides), or None
    without a card: the settings of a run under it when the caller names no preset."""
    from habc_gym.config import preset

    card = policy_card(policy)
    if card is None:
        return None
    base = preset(card["preset"])
    return base.replace(**card["config"]) if card.get("config") else base


def policy_budget(policy: Any) -> Any:
    """The budget a policy was trained with (its card's), or None without a card: the budget of a
    run under it when the caller gives none."""
    from habc_gym.budget import Budget

    card = policy_card(policy)
    return None if card is None else Budget(**card["budget"])
