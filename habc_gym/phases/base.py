"""What a phase receives: the problem, the generator, the budget's progress, counters."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from habc_gym.budget import Deadline
from habc_gym.individual import Individual
from habc_gym.params import Configurable, Param
from habc_gym.problem import Problem


@dataclass
class PhaseContext:
    """Per-generation inputs and outputs shared by the phases.

    The settings of the generation (``p_c``, ``p_m``, ``stag_max`` ...) are the phases' own
    attributes (:meth:`~habc_gym.params.Configurable.set_per_generation`), not part of the context.

    Attributes:
        epsilon: fraction of the budget used, for the dynamic elite selection.
        evaluations: objective evaluations spent in this generation (phases add to it).
        stats: attempts and successes of each operator in this generation.
        deadline: a seconds budget's search deadline (:data:`~habc_gym.budget.Deadline`; None
            under the other budgets): past it the onlooker leaves the paths it has not reached
            as they are (one length shortcut of a long path on a large map costs tens of ms).
    """

    problem: Problem
    rng: np.random.Generator
    epsilon: float
    pop_size: int
    evaluations: int = 0
    stats: Counter = field(default_factory=Counter)
    deadline: Deadline = None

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
    """A phase maps a population to a population; it declares the knobs it reads, all of them
    attributes: its settings, fixed when it is built, and its per-generation (``per_generation``) knobs,
    set by the planner before every generation (:class:`~habc_gym.params.Configurable`). Its
    operators are constructor arguments typed by their contracts (:mod:`habc_gym.operators.base`)."""

    name: ClassVar[str] = "phase"
    params: ClassVar[tuple[Param, ...]] = ()

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:  # pragma: no cover
        raise NotImplementedError
