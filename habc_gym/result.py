"""What a run returns: the best path, its exact metrics, counters and the convergence history."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class PlanResult:
    """Outcome of one planner run.

    ``objective``, ``length``, ``mindis``, ``safety`` and ``smoothness`` are the exact values of
    the returned path (``mindis`` exact: the minimum of exact point-segment distances). ``history``
    holds, after each generation (entry 0 is the initial population), the best objective found
    so far (exact, like the search's own scores), with the evaluations, checks and seconds spent
    by then. ``checks`` is the run's whole cost in checks (:class:`~habc_gym.budget.Budget`), the
    polish's included (the polish record holds its share).
    ``polish`` is None unless the run polished its best path (``PlannerConfig.polish``); then it
    holds the search's own best ``objective_before`` and ``vertices_before``, which path was
    ``polished`` into the result (``"best"`` or ``"route"``), and the ``evaluations`` and
    ``seconds`` the polish took (included in ``seconds``, not in
    ``evaluations``, which is the search's budgeted count). ``simplify`` is None unless vertices
    were dropped after the polish (``PlannerConfig.simplify_tolerance``, ``max_vertices``): then it
    holds the ``objective_before`` and ``vertices_before`` of the path handed to that step, its
    ``tolerance`` and ``max_vertices``, and the ``seconds`` it took (included in ``seconds``).
    ``budget_note`` says when a checks budget was overrun by the initial population alone
    (otherwise a run uses at most its checks plus one generation's cost); None otherwise.
    ``certificate`` is None unless the run was certified (``plan(..., certify=True)``, ``habc-gym
    plan --certify``): then it holds ``lower_bound`` (the corridor bound of
    :func:`habc_gym.bound.lower_bound`: no feasible path has a lower ``f``), ``gap`` (``objective /
    lower_bound - 1``: at most how much better any path could be), the ``seconds`` it took (after
    the run, outside its budget and not in ``seconds``) and the bound's parts (``bound``).
    """

    start: tuple[float, float]
    goal: tuple[float, float]
    path: np.ndarray
    objective: float
    length: float
    mindis: float
    smoothness: float
    feasible: bool
    generations: int
    evaluations: int
    seconds: float
    seed: int | None
    history: list[dict[str, float]] = field(default_factory=list)
    counters: dict[str, int] = field(default_factory=dict)
    settings: dict[str, Any] = field(default_factory=dict)
    budget: dict[str, Any] = field(default_factory=dict)
    map: str = ""
    instance: str | None = None
    algorithm: str = "HABC-GA"
    init_seconds: float = 0.0
    polish: dict[str, Any] | None = None
    simplify: dict[str, Any] | None = None
    checks: int = 0
    budget_note: str | None = None
    certificate: dict[str, Any] | None = None

    @property
    def lower_bound(self) -> float | None:
        """The certified lower bound of ``f`` (None when the run was not certified)."""
        return None if self.certificate is None else self.certificate["lower_bound"]

    @property
    def gap(self) -> float | None:
        """``objective / lower_bound - 1`` (None when the run was not certified)."""
        return None if self.certificate is None else self.certificate["gap"]

    @property
    def safety(self) -> float:
        """Eq. 5: ``1 / mindis``."""
        return 1.0 / self.mindis if self.mindis > 0 else math.inf

    @property
    def vertices(self) -> int:
        """Points of the path, start and goal included."""
        return int(len(self.path))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (the CLI's RESULT.json)."""
        return {
            "algorithm": self.algorithm,
            "map": self.map,
            "instance": self.instance,
            "start": [float(v) for v in self.start],
            "goal": [float(v) for v in self.goal],
            "path": [[float(x), float(y)] for x, y in np.asarray(self.path)],
            "objective": self.objective,
            "length": self.length,
            "mindis": self.mindis,
            "safety": self.safety,
            "smoothness": self.smoothness,
            "vertices": self.vertices,
            "feasible": self.feasible,
            "generations": self.generations,
            "evaluations": self.evaluations,
            "checks": self.checks,
            "seconds": self.seconds,
            "init_seconds": self.init_seconds,
            "seed": self.seed,
            "budget": self.budget,
            "settings": self.settings,
            "counters": self.counters,
            "history": self.history,
            "polish": self.polish,
            "simplify": self.simplify,
            "budget_note": self.budget_note,
            "lower_bound": self.lower_bound,
            "gap": self.gap,
            "certificate": self.certificate,
        }
