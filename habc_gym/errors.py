"""User-facing errors: each one's ``str()`` is a single line naming the value and what was expected.

The CLI turns :class:`HabcError` into ``error: ...`` (exit 2) and :class:`NoFeasiblePath` into
``no feasible path: ...`` (exit 3); anything else is a bug and keeps its traceback.
"""

from __future__ import annotations


class HabcError(Exception):
    """Base class of every error caused by user input rather than by a bug."""


class MapError(HabcError, ValueError):
    """A map file is missing, unreadable, corrupt, empty or too large."""


class InputError(HabcError, ValueError):
    """A start/goal, option, config key or argument has a bad value."""


class ActionError(HabcError, ValueError):
    """An environment action lies outside the action space or is not finite."""


class NoFeasiblePath(HabcError):
    """The goal is unreachable, or no feasible path was found within the budget (Problem 1)."""
