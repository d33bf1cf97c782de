"""What a phase receives: the problem, the generator, the settings of this generation, counters."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from habc_gym.individual import Individual
from habc_gym.params import Configurable, Param
from habc_gym.problem import Problem


@dataclass
class PhaseContext:
    """Per-generation inputs and outputs shared by the phases.

    Attributes:
        settings: current values of every control knob (``p_c``, ``p_m``, ``stag_max`` ...).
        epsilon: fraction of the budget used, for the dynamic elite selection.
        evaluations: objective evaluations spent in this generation (phases add to it).
        stats: attempts and successes of each operator in this generation.
    """

    problem: Problem
    rng: np.random.Generator
    settings: dict[str, float]
    epsilon: float
    pop_size: int
    evaluations: int = 0
    stats: Counter = field(default_factory=Counter)

    def record(self, operator: str, success: bool) -> None:
        """Count one attempt of ``operator`` and whether it succeeded."""
        keys = _KEYS.get(operator)
        if keys is None:
            keys = _KEYS[operator] = (f"{operator}.attempts", f"{operator}.successes")
        self.stats[keys[0]] += 1
        if success:
            self.stats[keys[1]] += 1


#: ``operator -> (attempts key, successes key)`` of :meth:`PhaseContext.record` (built once per name).
_KEYS: dict[str, tuple[str, str]] = {}


class Phase(Configurable):
    """A phase maps a population to a population; it declares the knobs it reads: its settings,
    fixed when it is built, and its ``control`` knobs, read from ``ctx.settings`` every generation
    (:class:`~habc_gym.params.Configurable`)."""

    name: ClassVar[str] = "phase"
    params: ClassVar[tuple[Param, ...]] = ()

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:  # pragma: no cover
        raise NotImplementedError
