"""Budgets: generations, evaluations, checks or seconds. ``epsilon`` of the elite selection follows it."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from habc_gym._checks import is_integer, is_number
from habc_gym.errors import InputError

RUN_GENERATIONS = 500
"""The generation budget of a run when none is given: ``habc_gym.plan``, ``habc-gym plan`` and
:class:`~habc_gym.planner.HABCGA` alike (:mod:`habc_gym.defaults`)."""

EPISODE_GENERATIONS = 100
"""The generation budget of one ``HABCGA-v0`` episode when none is given. Shorter than
:data:`RUN_GENERATIONS` on purpose: training runs thousands of episodes, and the shipped
policy was trained (and is evaluated) on 100-generation episodes; its observations
(``budget_used``) and the elite schedule are fractions of the episode, so a policy trained at one
length is only tested at that length."""


#: The kinds of budget, in the order messages list them.
KINDS = ("generations", "evaluations", "seconds", "checks")


@dataclass(frozen=True)
class Budget:
    """Exactly one of ``generations``, ``evaluations``, ``seconds``, ``checks``.

    With a generation, evaluation or checks budget the run is bit-identical for the same seed; a
    budget in seconds (the paper's protocol: 50 s) depends on the machine. An evaluation or checks
    budget is checked between generations, so the last generation may overrun it by one
    generation's worth.

    ``checks`` is a deterministic stand-in for time: the weighted count of the segment checks (and
    the few other costly steps) made by every part of a run (RRT*, the roadmap, the operators, the
    restarts, the polish), see :data:`habc_gym.geometry.model.CHECK_WEIGHTS`.

    A budget in seconds is the whole wall time from the call to the result: the initial
    population (RRT* runs, the roadmap), the search and the final polish all run against one
    :class:`Clock`, and the planner returns within about 5 % of it (see :data:`INIT_SHARE`,
    :data:`POLISH_SHARE`). Deadlines apply to seconds budgets only: under a generation, evaluation
    or checks budget nothing looks at the clock, so those runs stay bit-identical.
    """

    generations: int | None = None
    evaluations: int | None = None
    seconds: float | None = None
    checks: int | None = None

    def __post_init__(self) -> None:
        given = [k for k in KINDS if getattr(self, k) is not None]
        if len(given) != 1:
            raise InputError(
                f"budget: expected exactly one of {', '.join(KINDS)}; got {given or 'none'}")
        for key in ("generations", "evaluations", "checks"):
            value = getattr(self, key)
            if value is not None and (not is_integer(value) or value < 1):
                raise InputError(f"{key}={value!r}: expected an integer >= 1")
        if self.seconds is not None and (not is_number(self.seconds) or not math.isfinite(self.seconds)
                                         or self.seconds <= 0):
            raise InputError(f"seconds={self.seconds!r}: expected a finite number > 0")

    @property
    def kind(self) -> str:
        """``"generations"``, ``"evaluations"``, ``"seconds"`` or ``"checks"``."""
        for key in KINDS:
            if getattr(self, key) is not None:
                return key
        raise AssertionError("unreachable")

    @property
    def deterministic(self) -> bool:
        """True unless the budget is wall-clock time."""
        return self.seconds is None

    def fraction(self, generations: int, evaluations: int, seconds: float, checks: int = 0) -> float:
        """Fraction of the budget used, in [0, 1]."""
        if self.generations is not None:
            used = generations / self.generations
        elif self.evaluations is not None:
            used = evaluations / self.evaluations
        elif self.checks is not None:
            used = checks / self.checks
        else:
            used = seconds / float(self.seconds)  # type: ignore[arg-type]
        return min(1.0, max(0.0, used))

    def spent(self, generations: int, evaluations: int, seconds: float, checks: int = 0) -> bool:
        """True when no further generation should run."""
        return self.fraction(generations, evaluations, seconds, checks) >= 1.0

    def to_dict(self) -> dict[str, float]:
        """``{kind: value}``."""
        return {self.kind: getattr(self, self.kind)}


#: With a seconds budget, the share of it after which the initial population stops drawing new
#: RRT* paths once it holds at least one (the rest is filled from the roadmap, or with copies of
#: the paths found); with none found yet, RRT* keeps trying until :data:`SEARCH_SHARE`.
INIT_SHARE = 0.4
#: On a large map under a seconds budget (a million cells or more), the seed sources wait for the
#: first path (:data:`~habc_gym.init.population.QUICK_CELLS`): they then run until this share of
#: the budget (the distance field alone may have taken :data:`INIT_SHARE` of it), and the early
#: polish of their best path until :data:`SEARCH_SHARE` at most (a generation of the search on
#: such a map gains less than the polish of its chosen route; what the polish leaves goes on at the end).
JOIN_SHARE = 0.7
#: The share of a seconds budget by which the search stops (no generation starts that would end
#: after it, by the last generation's duration): the rest belongs to the polish and the result.
SEARCH_SHARE = 0.85
#: The share by which the final polish stops (checked between its kernel calls, which are kept
#: short under a deadline); the vertex reduction and the exact evaluation of the returned path follow.
POLISH_SHARE = 0.90
#: The share after which the vertex reduction starts no further pass: ``simplify_tolerance`` alone
#: starts at all only when the polish ended before :data:`POLISH_SHARE`; ``vertex_density`` always
#: makes its first pass towards the density (one exact check per vertex of the polished path), so
#: that the returned path has the vertices a controller can follow. The exact evaluation of the
#: returned path follows.
SIMPLIFY_SHARE = 0.95


#: When a stage of a run must stop: a ``time.perf_counter()`` value (a seconds budget), a callable
#: that says whether the stage's share of a checks budget is spent (it reads the run's cost tally,
#: so the stop falls at the same point on every machine), or None (never).
Deadline = float | Callable[[], bool] | None


def passed(deadline: Deadline) -> bool:
    """True once ``deadline`` (:data:`Deadline`) has passed; None never passes."""
    if deadline is None:
        return False
    if callable(deadline):
        return bool(deadline())
    return time.perf_counter() >= deadline


def affords(deadline: float | None, seconds: float) -> bool:
    """True without a deadline (generation, evaluation and checks budgets: no clock is read), else
    when more than ``seconds`` are left before ``deadline`` (a ``time.perf_counter()`` value)."""
    return deadline is None or deadline - time.perf_counter() > seconds


class Clock:
    """The wall clock of one run: ``started`` (a ``time.perf_counter()`` value) and, for a seconds
    budget, the deadlines of its stages (``None`` for the other budgets: no stage ever looks at
    the time then)."""

    def __init__(self, budget: Budget, started: float | None = None) -> None:
        self.started = time.perf_counter() if started is None else float(started)
        self.seconds = budget.seconds

    def elapsed(self) -> float:
        """Seconds since ``started``."""
        return time.perf_counter() - self.started

    def at(self, share: float) -> float | None:
        """The ``perf_counter`` time at which ``share`` of the budget is spent (None: no deadline)."""
        return None if self.seconds is None else self.started + share * float(self.seconds)

    def left(self, share: float = 1.0) -> float:
        """Seconds left until ``share`` of the budget (``inf`` without a seconds budget)."""
        deadline = self.at(share)
        return math.inf if deadline is None else deadline - time.perf_counter()
