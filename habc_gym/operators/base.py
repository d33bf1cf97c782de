"""Operators as small pluggable units that declare their knobs (:class:`Param`) once.

The declarations are what :class:`habc_gym.config.PlannerConfig` is built from, and the knobs
marked ``control`` are the list the Gymnasium environment builds its action space from
(:mod:`habc_gym.params`).
"""

from __future__ import annotations

from typing import ClassVar

from habc_gym.params import Configurable, Param

__all__ = ["Operator", "Param"]


class Operator(Configurable):
    """Base class: a name and the knobs the operator declares (:class:`~habc_gym.params.Configurable`)."""

    name: ClassVar[str] = "operator"
    params: ClassVar[tuple[Param, ...]] = ()
    #: True when the result depends on the input path alone (no random draws).
    deterministic: ClassVar[bool] = False

    def __init__(self, **settings: object) -> None:
        """Validate and store the declared settings (see :class:`~habc_gym.params.Configurable`)."""
        self.configure(settings)
