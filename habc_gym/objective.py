"""The paper's model (Eq. 3-9): Length, Safety = 1/mindis, Smoothness = max turn, and ``f``."""

from __future__ import annotations

import math
from dataclasses import dataclass

from habc_gym._checks import is_number
from habc_gym.errors import InputError


@dataclass(frozen=True)
class Weights:
    """Weights of Eq. 9; the paper's Table 2 values by default."""

    length: float = 0.002
    safety: float = 7.65
    smoothness: float = 1.0

    def __post_init__(self) -> None:
        for name in ("length", "safety", "smoothness"):
            value = getattr(self, name)
            if not (is_number(value) and math.isfinite(value) and value >= 0):
                raise InputError(f"weight {name}={value!r}: expected a finite number >= 0")

    def objective(self, length: float, mindis: float, smoothness: float) -> float:
        """``f = w1*Length + w2/mindis + w3*Smoothness``; infinite where ``mindis`` is 0."""
        if mindis <= 0.0:
            return math.inf
        return self.length * length + self.safety / mindis + self.smoothness * smoothness


@dataclass(frozen=True)
class Metrics:
    """The three metrics of one path and its objective value."""

    length: float
    mindis: float
    smoothness: float
    objective: float

    @property
    def safety(self) -> float:
        """Eq. 5: ``1 / mindis``."""
        return 1.0 / self.mindis if self.mindis > 0 else math.inf
