"""The paired reward's baseline: the preset's own run of an episode, played once at its reset.

``HABCGAEnv(reward="paired")`` rewards the agent relative to the preset's fixed settings on the
same episode (same problem, initial population and random draws): :class:`PairedBaseline` forks
the freshly initialised planner and runs it to the budget with the config's settings, recording
its best ``f`` against the budget used, and the env's reward is the change of the potential
``log(f_preset(b) / f_agent)`` at the agent's budget used ``b`` (a shaped reward whose sum over
an episode is the log ratio of the two finals). The budget used is :func:`budget_used`, the
observation's first feature.
"""

from __future__ import annotations

import copy
import math
from bisect import bisect_right

from habc_gym.planner import HABCGA

__all__ = ["PairedBaseline", "budget_used"]


def budget_used(planner: HABCGA) -> float:
    """Fraction of its budget the planner has used, in [0, 1] (the budget's own measure: the
    observation's ``budget_used`` and the time axis of the paired reward)."""
    return planner.budget.fraction(planner.generation, planner.evaluations, planner.seconds, planner.checks)


class PairedBaseline:
    """The preset's run of an episode, from ``planner`` just initialised.

    A fork of the planner (the same problem object, population and generator state, so the same
    initial population and the same draws as an env with ``controller="preset"`` and this seed)
    runs to the budget with the config's settings. Like an episode, it runs at least one
    generation, also when the initialisation alone spent the budget. The planner handed in is
    left as it was.

    Attributes:
        used: the budget used after the initial population and after each generation.
        best: the fork's best ``f`` at those points.
    """

    def __init__(self, planner: HABCGA) -> None:
        shadow = copy.deepcopy(planner, {id(planner.problem): planner.problem})
        assert shadow.best is not None
        self.used, self.best = [budget_used(shadow)], [shadow.best.objective]
        while True:  # at least one generation, as an episode has at least one step
            shadow.step()
            self.used.append(budget_used(shadow))
            self.best.append(shadow.best.objective)
            if not shadow.has_next():
                break

    @property
    def final(self) -> float:
        """The preset's best ``f`` at the end of its run."""
        return self.best[-1]

    def best_at(self, used: float) -> float:
        """The preset's best ``f`` once it had used ``used`` of the budget (a step function)."""
        return self.best[max(0, bisect_right(self.used, used) - 1)]

    def potential(self, planner: HABCGA) -> float:
        """``log(f_preset(b) / f_agent)`` at the agent's budget used ``b``."""
        assert planner.best is not None
        return (math.log(max(self.best_at(budget_used(planner)), 1e-300))
                - math.log(max(planner.best.objective, 1e-300)))
