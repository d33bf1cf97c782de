"""Command-line plumbing shared by ``agents/train.py`` and ``agents/evaluate.py``.

- :class:`ArgParser` and :func:`run_main`: a bad argument or any :class:`~habc_gym.errors.HabcError`
  ends the script with one line ``error: ...`` on stderr and exit status 2, never a traceback.
- :func:`int_at_least`: the one integer argument type of both scripts. It accepts an integer
  written in digits (``10000``, ``10_000``, ``-3``) or in scientific notation whose value is a
  whole number (``1e4``, ``2.5e3``: handy for ``-n 1e6`` timesteps, as rl-zoo users write them);
  anything else (``1.5``, ``1e-1``, ``10.0``, ``inf``, ``ten``) is an error naming the text and the
  expected range. Scientific notation is read exactly (as a decimal), so ``1e30`` is 10**30, up
  to ``1e100`` (larger ones are refused rather than expanded).
- :func:`parse_kwargs_tokens`: ``--env-kwargs`` and ``-params`` tokens (YAML mappings or
  ``key:value`` pairs).
- :func:`next_folder`: the next free numbered output folder (``logs/eval/3``, ``logs/ppo/HABCGA-v0_2``).
"""

from __future__ import annotations

import argparse
import decimal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import yaml

from habc_gym.errors import HabcError, InputError

__all__ = ["ArgParser", "int_at_least", "next_folder", "parse_int", "parse_kwargs_tokens", "run_main"]


class ArgParser(argparse.ArgumentParser):
    """argparse whose errors raise :class:`InputError` (one line, exit 2 through :func:`run_main`)."""

    def error(self, message: str) -> NoReturn:
        """Raise instead of printing usage and exiting."""
        raise InputError(f"{self.prog}: {message}")


def run_main(body: Callable[[list[str]], int], argv: Sequence[str] | None) -> int:
    """Run a script body; a user error prints one line ``error: ...`` to stderr and returns 2."""
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        return body(args)
    except HabcError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


_MAX_EXPONENT = 100


def parse_int(text: str) -> int | None:
    """``text`` as an integer (see the module docstring for what is accepted), or None."""
    try:
        return int(text)
    except ValueError:
        pass
    if "e" not in text.lower():
        return None
    try:
        value = decimal.Decimal(text.strip())
    except decimal.InvalidOperation:
        return None
    if not value.is_finite() or value.adjusted() > _MAX_EXPONENT or value != value.to_integral_value():
        return None
    return int(value)


def int_at_least(low: int) -> Callable[[str], int]:
    """An argparse ``type``: an integer (see the module docstring) that is at least ``low``."""

    def parse(text: str) -> int:
        value = parse_int(text)
        if value is None or value < low:
            raise argparse.ArgumentTypeError(f"{text!r}: expected an integer >= {low}")
        return value

    return parse


def parse_kwargs_tokens(tokens: Sequence[str] | None, what: str) -> dict[str, Any]:
    """Merge tokens that are YAML mappings (``"{a: 1, b: [x]}"``) or ``key:value`` pairs (value read as YAML).

    Parsed with ``yaml.safe_load``, never evaluated.

    Raises:
        InputError: a token that is neither.
    """
    out: dict[str, Any] = {}
    for token in tokens or ():
        try:
            value = yaml.safe_load(token)
        except yaml.YAMLError as exc:
            raise InputError(f"{what} {token!r}: not valid YAML ({' '.join(str(exc).split())[:120]})") from None
        if isinstance(value, dict):
            bad = [k for k in value if not isinstance(k, str)]
            if bad:
                raise InputError(f"{what} {token!r}: key {bad[0]!r} is not a name")
            out.update(value)
            continue
        if isinstance(token, str) and ":" in token and not token.lstrip().startswith(("{", "[")):
            key, text = token.split(":", 1)
            if key.strip().isidentifier():
                try:
                    out[key.strip()] = yaml.safe_load(text) if text.strip() else None
                except yaml.YAMLError:
                    raise InputError(f"{what} {token!r}: the value is not valid YAML") from None
                continue
        raise InputError(f"{what} {token!r}: expected a YAML mapping such as \"{{generations: 10}}\" or key:value")
    return out


def next_folder(root: Path, prefix: str = "") -> Path:
    """Create and return ``root/<prefix><n>``, ``n`` one more than the largest taken (from 1).

    Safe against a concurrent run taking the same number (the folder is created exclusively).
    """
    root.mkdir(parents=True, exist_ok=True)
    taken = [int(p.name[len(prefix):]) for p in root.iterdir()
             if p.is_dir() and p.name.startswith(prefix) and p.name[len(prefix):].isdigit()]
    n = max(taken, default=0) + 1
    while True:
        folder = root / f"{prefix}{n}"
        try:
            folder.mkdir()
            return folder
        except FileExistsError:
            n += 1
