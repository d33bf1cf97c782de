"""Trained policies as ``HABCGA-v0`` controllers: loading a saved model and reading its card.

- :func:`resolve_policy`: ``"learned"`` (:data:`SHIPPED_MODEL`), a ``.zip`` path or an object with
  SB3's ``predict``, as a policy for ``habc_gym.plan(..., policy=...)``;
- :func:`load_model`: one ``.zip`` (PPO, A2C or SAC, detected by :func:`detect_algo`), its spaces
  checked against an env;
- :func:`read_card`, :func:`policy_card`: what a policy was trained for (``NAME.json`` beside
  ``NAME.zip``: the preset and its overrides, the budget, the action set ...), read by
  :mod:`habc_gym.cards` and re-exported here. The settings and budget a run under it gets follow
  from the card in :mod:`habc_gym.defaults`.

Training, tuning and evaluation (which write cards and models) live in the training package;
this module needs none of it. Importing it does not import torch or SB3; loading a model does.
"""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path
from typing import Any

from habc_gym.cards import SHIPPED_MODEL, card_path, policy_card, read_card
from habc_gym.envs.spaces import check_spaces
from habc_gym.errors import InputError

__all__ = ["ALGOS", "SHIPPED_MODEL", "algo_class", "card_path", "detect_algo", "load_model", "policy_card",
           "read_card", "resolve_policy"]

ALGOS = ("ppo", "sac", "a2c")
"""Algorithms a policy may be saved by, by their rl-zoo names."""


def algo_class(name: str) -> type:
    """The SB3 class of an algorithm name (``"ppo"``, ``"sac"``, ``"a2c"``).

    Raises:
        InputError: unknown name.
    """
    if not isinstance(name, str) or name.lower() not in ALGOS:
        raise InputError(f"algo {name!r}: expected one of {', '.join(ALGOS)}")
    import stable_baselines3 as sb3

    return {"ppo": sb3.PPO, "sac": sb3.SAC, "a2c": sb3.A2C}[name.lower()]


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
