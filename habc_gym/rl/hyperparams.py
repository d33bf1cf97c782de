"""rl-zoo style hyperparameter files: ``configs/<algo>.yml`` keyed by env id, with a ``default`` fallback.

A file maps an env id (``HABCGA-v0``) or ``default`` to one algorithm's settings::

    HABCGA-v0:
      n_timesteps: !!float 5e4        # YAML 1.1 reads a bare 5e4 as a string: tag it
      policy: MlpPolicy
      n_envs: 4
      env_kwargs: {instances: train, generations: 100}
      learning_rate: lin_3e-4         # linear decay to 0 over training
      policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh)"

Keys other than :data:`META_KEYS` are keyword arguments of the algorithm's constructor and are
checked against its signature, so a misspelt key fails before any environment is built.
``callback`` names callbacks by import path, as rl-zoo's files do (a path, a ``{path: kwargs}``
mapping, or a list of them): ``callback: habc_gym.rl.callbacks.StartAtReference`` starts the
policy at the env preset's settings, in ``agents/train.py`` and in ``python -m rl_zoo3.train``
alike, so the shipped files load in rl-zoo itself.
``lin_<x>`` is accepted for the keys of :data:`SCHEDULE_KEYS` and becomes SB3's
``LinearSchedule(x, 0, 1)``. ``policy_kwargs`` is a mapping or the rl-zoo string ``"dict(...)"``;
the string is parsed with :mod:`ast` against a short list of allowed names (``nn.Tanh``,
``th.optim.Adam``...), never evaluated.
"""

from __future__ import annotations

import ast
import inspect
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from habc_gym._yaml import read_yaml
from habc_gym.envs.policy import ALGOS, algo_class
from habc_gym.errors import InputError

__all__ = [
    "ALGOS",
    "DEFAULT_KEY",
    "META_KEYS",
    "RENAMED_KEYS",
    "RESERVED_KEYS",
    "SCHEDULE_KEYS",
    "algo_class",
    "parse_callbacks",
    "parse_policy_kwargs",
    "parse_schedule",
    "read_hyperparams",
    "split_hyperparams",
    "starts_at_reference",
]

DEFAULT_KEY = "default"
"""Top-level key used when a file has no entry for the env id."""
META_KEYS = ("n_timesteps", "policy", "n_envs", "env_kwargs", "callback")
"""Keys read by the training script itself (not passed to the algorithm); rl-zoo reads the same."""
RENAMED_KEYS = {"action_init": "callback: habc_gym.rl.callbacks.StartAtReference"}
"""Keys of earlier files and what says the same now (one line names it: rl-zoo knows no such key)."""
REFERENCE_CALLBACK = "habc_gym.rl.callbacks.StartAtReference"
"""The import path of the callback that starts a policy at the env preset's settings."""
RESERVED_KEYS = ("env", "seed", "device", "verbose", "tensorboard_log", "_init_setup_model")
"""Constructor arguments set from the command line; a config file may not set them."""
SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")
"""Hyperparameters that accept a ``lin_<x>`` schedule."""

#: Names a ``policy_kwargs`` string may use (the rl-zoo spellings), resolved lazily to torch objects.
_ALLOWED_NAMES = {
    **{f"{prefix}{name}": ("torch.nn", name)
       for prefix in ("nn.", "th.nn.", "torch.nn.")
       for name in ("Tanh", "ReLU", "ELU", "LeakyReLU", "GELU", "SiLU", "Sigmoid", "Identity")},
    **{f"{prefix}{name}": ("torch.optim", name)
       for prefix in ("optim.", "th.optim.", "torch.optim.")
       for name in ("Adam", "AdamW", "RMSprop", "SGD")},
}


def read_hyperparams(path: str | Path, env_id: str) -> tuple[dict[str, Any], str]:
    """The settings of ``env_id`` in a YAML file (``yaml.safe_load``), or of its ``default`` entry.

    Returns:
        ``(settings, key)``: a copy of the entry and the top-level key it came from.

    Raises:
        InputError: missing or unreadable file, not a mapping, or neither key present.
    """
    file = Path(path)
    data = read_yaml(file, "config file")
    if not isinstance(data, dict):
        raise InputError(f"config file {file}: expected a mapping of env id -> settings")
    for key in (env_id, DEFAULT_KEY):
        if key in data:
            entry = data[key]
            if entry is None:
                entry = {}
            if not isinstance(entry, dict):
                raise InputError(f"config file {file}: entry {key!r} is not a mapping of settings")
            return dict(entry), key
    raise InputError(f"config file {file}: no entry for {env_id!r} and no {DEFAULT_KEY!r} entry "
                     f"(keys: {', '.join(map(str, data)) or 'none'})")


def parse_schedule(key: str, value: Any) -> Any:
    """``lin_<x>`` -> ``LinearSchedule(x, 0, 1)``; numbers pass through as floats.

    Raises:
        InputError: a malformed value, or a schedule on a key that takes none.
    """
    if isinstance(value, str) and value.startswith("lin_"):
        if key not in SCHEDULE_KEYS:
            raise InputError(f"config key {key}: {value!r} is a schedule, which only "
                             f"{', '.join(SCHEDULE_KEYS)} accept")
        try:
            start = float(value[len("lin_"):])
        except ValueError:
            raise InputError(f"config key {key}: {value!r}, expected lin_<number> (e.g. lin_3e-4)") from None
        if not math.isfinite(start):
            raise InputError(f"config key {key}: {value!r}, expected a finite start value")
        from stable_baselines3.common.utils import LinearSchedule

        return LinearSchedule(start, 0.0, 1.0)
    return value


def _resolve_name(dotted: str, where: str) -> Any:
    target = _ALLOWED_NAMES.get(dotted)
    if target is None:
        raise InputError(f"{where}: name {dotted!r} is not allowed, expected one of "
                         f"{', '.join(n for n in _ALLOWED_NAMES if n.startswith('nn.') or n.startswith('th.optim.'))}")
    import importlib

    return getattr(importlib.import_module(target[0]), target[1])


def _dotted(node: ast.AST) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        head = _dotted(node.value)
        return None if head is None else f"{head}.{node.attr}"
    return None


def _literal(node: ast.AST, where: str) -> Any:
    """A Python literal, ``dict(k=v, ...)`` call, or an allowed dotted name; nothing else."""
    if isinstance(node, ast.Constant):
        return node.value
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)) \
            and isinstance(node.operand, ast.Constant) and isinstance(node.operand.value, (int, float)):
        return -node.operand.value if isinstance(node.op, ast.USub) else node.operand.value
    if isinstance(node, (ast.List, ast.Tuple)):
        items = [_literal(e, where) for e in node.elts]
        return items if isinstance(node, ast.List) else tuple(items)
    if isinstance(node, ast.Dict):
        if any(k is None for k in node.keys):
            raise InputError(f"{where}: '**' unpacking is not supported")
        return {_literal(k, where): _literal(v, where) for k, v in zip(node.keys, node.values, strict=True)}
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict" and not node.args:
        if any(kw.arg is None for kw in node.keywords):
            raise InputError(f"{where}: '**' unpacking is not supported")
        return {kw.arg: _literal(kw.value, where) for kw in node.keywords}
    dotted = _dotted(node)
    if dotted is not None:
        return _resolve_name(dotted, where)
    raise InputError(f"{where}: unsupported expression {ast.unparse(node)!r}, expected literals, dict(...) "
                     "and names such as nn.Tanh")


def parse_policy_kwargs(value: Any) -> dict[str, Any]:
    """``policy_kwargs`` from a mapping or an rl-zoo string (``"dict(net_arch=[64], activation_fn=nn.Tanh)"``).

    In a mapping, string values of ``activation_fn`` and ``optimizer_class`` may name allowed
    classes (``"nn.ReLU"``).

    Raises:
        InputError: anything but literals, ``dict(...)`` and allowed names.
    """
    where = "config key policy_kwargs"
    if value is None:
        return {}
    if isinstance(value, str):
        try:
            tree = ast.parse(value.strip(), mode="eval")
        except SyntaxError:
            raise InputError(f"{where}: {value!r} is not a Python expression") from None
        result = _literal(tree.body, where)
    elif isinstance(value, Mapping):
        result = {}
        for key, item in value.items():
            if key in ("activation_fn", "optimizer_class") and isinstance(item, str):
                item = _resolve_name(item, where)
            result[key] = item
    else:
        raise InputError(f"{where}: {value!r}, expected a mapping or a 'dict(...)' string")
    if not isinstance(result, dict) or not all(isinstance(k, str) for k in result):
        raise InputError(f"{where}: {value!r} does not give a mapping of names to values")
    return result


def _import_callback(path: Any, where: str) -> type:
    """The callback class an import path names (``package.module.Class``)."""
    from stable_baselines3.common.callbacks import BaseCallback

    module, _, name = path.rpartition(".") if isinstance(path, str) else ("", "", "")
    if not module or not name:
        raise InputError(f"{where}: callback {path!r}, expected an import path such as {REFERENCE_CALLBACK}")
    import importlib

    try:
        cls = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        raise InputError(f"{where}: callback {path!r} cannot be imported ({type(exc).__name__}: "
                         f"{' '.join(str(exc).split())[:120]})") from None
    if not (isinstance(cls, type) and issubclass(cls, BaseCallback)):
        raise InputError(f"{where}: callback {path!r} is not a stable-baselines3 BaseCallback class")
    return cls


def parse_callbacks(value: Any, where: str = "config") -> list[tuple[type, dict[str, Any]]]:
    """rl-zoo's ``callback`` key: an import path, a one-entry ``{path: kwargs}`` mapping, or a list
    of them (None: none). Returns ``(class, kwargs)`` pairs, in order, classes imported and checked.

    Raises:
        InputError: a malformed entry, a path that does not import, or not a ``BaseCallback``.
    """
    if value is None:
        return []
    out = []
    for entry in value if isinstance(value, list) else [value]:
        kwargs: Any = {}
        if isinstance(entry, Mapping):
            if len(entry) != 1:
                raise InputError(f"{where}: callback {dict(entry)!r}, expected one import path with its kwargs")
            ((entry, kwargs),) = entry.items()
            kwargs = {} if kwargs is None else kwargs
            if not isinstance(kwargs, Mapping):
                raise InputError(f"{where}: callback {entry!r}: kwargs {kwargs!r}, expected a mapping")
        out.append((_import_callback(entry, where), dict(kwargs)))
    return out


def starts_at_reference(callbacks: list[tuple[type, dict[str, Any]]]) -> bool:
    """Whether parsed callbacks (:func:`parse_callbacks`) include the reference start
    (:class:`habc_gym.rl.callbacks.StartAtReference`)."""
    if not callbacks:
        return False
    from habc_gym.rl.callbacks import StartAtReference

    return any(issubclass(cls, StartAtReference) for cls, _ in callbacks)


def split_hyperparams(algo: str, hyperparams: Mapping[str, Any], where: str = "config") -> tuple[dict, dict]:
    """Split a config entry into the training script's settings and the algorithm's keyword arguments.

    Checks every key against :data:`META_KEYS` and the algorithm's constructor (and
    ``policy_kwargs`` keys against the policy class), and converts schedules and ``policy_kwargs``.

    Returns:
        ``(meta, algo_kwargs)``: ``meta`` holds ``n_timesteps`` (int), ``policy`` (str),
        ``n_envs`` (int), ``env_kwargs`` (dict) and ``callback`` (``(class, kwargs)`` pairs, see
        :func:`parse_callbacks`), with defaults 1e6, ``MlpPolicy``, 1, ``{}``, ``[]``.

    Raises:
        InputError: an unknown or reserved key, or a bad value (one line naming the key).
    """
    cls = algo_class(algo)
    accepted = set(inspect.signature(cls.__init__).parameters) - {"self", "policy", "env"}
    meta: dict[str, Any] = {"n_timesteps": 1_000_000, "policy": "MlpPolicy", "n_envs": 1, "env_kwargs": {},
                            "callback": None}
    kwargs: dict[str, Any] = {}
    for key, value in hyperparams.items():
        if key in META_KEYS:
            meta[key] = value
        elif key in RENAMED_KEYS:
            raise InputError(f"{where}: key {key!r} is now {RENAMED_KEYS[key]!r} (a callback rl-zoo runs too)")
        elif key in RESERVED_KEYS:
            raise InputError(f"{where}: key {key!r} is set on the command line, not in the config")
        elif key not in accepted:
            raise InputError(f"{where}: unknown key {key!r} for {algo} (expected {', '.join(META_KEYS)} or "
                             f"an argument of {cls.__name__}: {', '.join(sorted(accepted - set(RESERVED_KEYS)))})")
        elif key == "policy_kwargs":
            kwargs[key] = parse_policy_kwargs(value)
        else:
            kwargs[key] = parse_schedule(key, value)

    n = meta["n_timesteps"]
    if isinstance(n, bool) or not isinstance(n, (int, float)) or not math.isfinite(n) or n < 1 or n != int(n):
        raise InputError(f"{where}: n_timesteps {n!r}, expected a whole number >= 1 (write !!float 5e4 in YAML)")
    meta["n_timesteps"] = int(n)
    n_envs = meta["n_envs"]
    if isinstance(n_envs, bool) or not isinstance(n_envs, int) or n_envs < 1:
        raise InputError(f"{where}: n_envs {n_envs!r}, expected an integer >= 1")
    if not isinstance(meta["env_kwargs"], Mapping):
        raise InputError(f"{where}: env_kwargs {meta['env_kwargs']!r}, expected a mapping")
    meta["env_kwargs"] = dict(meta["env_kwargs"])
    meta["callback"] = parse_callbacks(meta["callback"], where)
    if algo == "sac" and starts_at_reference(meta["callback"]):
        raise InputError(f"{where}: callback {REFERENCE_CALLBACK} needs a Gaussian policy head (ppo, a2c), not sac")
    policy = meta["policy"]
    if not isinstance(policy, str) or policy not in cls.policy_aliases:
        raise InputError(f"{where}: policy {policy!r}, expected one of {', '.join(cls.policy_aliases)}")
    policy_kwargs = kwargs.get("policy_kwargs")
    if policy_kwargs:
        policy_accepted = set(inspect.signature(cls.policy_aliases[policy].__init__).parameters)
        policy_accepted -= {"self", "observation_space", "action_space", "lr_schedule"}
        unknown = sorted(set(policy_kwargs) - policy_accepted)
        if unknown:
            raise InputError(f"{where}: policy_kwargs key {unknown[0]!r} is not an argument of {policy} "
                             f"(expected one of {', '.join(sorted(policy_accepted))})")
    for key in ("learning_rate", "gamma", "ent_coef", "gae_lambda", "vf_coef", "max_grad_norm"):
        value = kwargs.get(key)
        if value is not None and not callable(value) and not (key == "ent_coef" and isinstance(value, str)) \
                and (isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value)):
            raise InputError(f"{where}: {key} {value!r}, expected a finite number")
    return meta, kwargs
