"""Onlooker bees: the objective-guided optimisation strategy (Algorithm 6)."""

from __future__ import annotations

import numpy as np

from habc_gym.budget import passed
from habc_gym.individual import Individual
from habc_gym.operators.base import Refiner
from habc_gym.operators.metric import LengthShortcut, SafetyPush, SmoothnessCut
from habc_gym.params import Param
from habc_gym.phases.base import Phase, PhaseContext


def normalised_metrics(pop: list[Individual]) -> np.ndarray:
    """Eq. 11 per metric over the population, ``(n, 3)`` for (length, safety, smoothness); 0 where max = min."""
    values = np.array([[ind.length, ind.safety, ind.smoothness] for ind in pop])
    low, high = values.min(axis=0), values.max(axis=0)
    span = np.where(high > low, high - low, 1.0)
    return np.where(high > low, (values - low) / span, 0.0)


GREEDY = Param("onlooker_greedy", 0.0, 1.0, 1.0, per_generation=True,
               doc="probability of repairing the worst metric (else a random metric; 1: the paper)")


class ObjectiveGuidedOnlooker(Phase):
    """For each path, apply the operator of the metric where it is worst relative to the population
    (argmax of the normalised values; ``onlooker_metric="literal"`` takes the printed argmin) and keep the
    result only if ``f`` improves. Past the context's deadline (a seconds budget's) the paths not
    reached yet are kept as they are.

    ``onlooker_greedy`` (an extended per-generation knob; 1 in the paper) is the probability that a
    path gets the operator of its worst metric; otherwise a uniformly drawn metric's operator.
    At 1 no random number is drawn, so the paper's run is reproduced exactly.

    Args:
        refiners: the operators of length, safety and smoothness, in that order (default: the
            paper's :class:`~habc_gym.operators.metric.LengthShortcut`,
            :class:`~habc_gym.operators.metric.SafetyPush`, :class:`~habc_gym.operators.metric.SmoothnessCut`).
        **settings: ``onlooker_metric`` and ``onlooker_greedy`` (``params``).
    """

    name = "objective_guided_onlooker"
    params = (
        Param("onlooker_metric", default="worst", choices=("worst", "literal"),
              doc="repair each path's worst normalised metric (argmax, our reading) or the printed argmin"),
        GREEDY,
    )
    onlooker_metric: str
    onlooker_greedy: float

    def __init__(self, refiners: tuple[Refiner, Refiner, Refiner] | None = None, **settings: object) -> None:
        self.refiners = refiners or (LengthShortcut(), SafetyPush(), SmoothnessCut())
        self.configure(settings)

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        norm = normalised_metrics(pop)
        choice = norm.argmin(axis=1) if self.onlooker_metric == "literal" else norm.argmax(axis=1)
        greedy = self.onlooker_greedy
        out: list[Individual] = []
        for ind, which in zip(pop, choice, strict=True):
            if ctx.deadline is not None and passed(ctx.deadline):  # a seconds budget's search is over
                out.append(ind)
                continue
            if greedy < 1.0 and ctx.rng.random() >= greedy:
                which = ctx.rng.integers(3)
            op = self.refiners[int(which)]
            if op.name in ind.exhausted:  # a deterministic operator already failed on this path
                new, evals = ind, 0
            else:
                new, evals = op(ctx.problem, ind, ctx.rng)
            ctx.evaluations += evals
            better = new is not ind and new.objective < ind.objective
            ctx.record("onlooker", better)
            ctx.record(f"onlooker.{op.name}", better)
            if not better and op.deterministic:
                ind.exhausted = ind.exhausted | {op.name}
            out.append(new if better else ind)
        return out
