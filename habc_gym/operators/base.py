"""Operators as small pluggable units that declare their tunable parameters with bounds.

The declarations (:class:`Param`) are the single list the Gymnasium environment builds its
action space from, and what the planner validates new settings against.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

from habc_gym._checks import is_number
from habc_gym.errors import InputError


@dataclass(frozen=True)
class Param:
    """A tunable setting: name, closed bounds, default, and whether it is an integer."""

    name: str
    low: float
    high: float
    default: float
    integer: bool = False
    doc: str = ""

    def validate(self, value: Any) -> float | int:
        """The value if it is a finite number within bounds (an int for integer params), else InputError."""
        if not is_number(value) or not math.isfinite(float(value)):
            raise InputError(f"{self.name}={value!r}: expected a finite number in [{self.low:g}, {self.high:g}]")
        if not self.low <= float(value) <= self.high:
            raise InputError(f"{self.name}={value!r}: expected a value in [{self.low:g}, {self.high:g}]")
        if self.integer:
            if float(value) != int(value):
                raise InputError(f"{self.name}={value!r}: expected an integer in [{self.low:g}, {self.high:g}]")
            return int(value)
        return float(value)


class Operator:
    """Base class: a name and the parameters the operator (or phase) exposes for control."""

    name: ClassVar[str] = "operator"
    params: ClassVar[tuple[Param, ...]] = ()
    #: True when the result depends on the input path alone (no random draws).
    deterministic: ClassVar[bool] = False
