"""Scout bees: the dual exploration restart strategy (Algorithm 7)."""

from __future__ import annotations

from habc_gym.individual import Individual
from habc_gym.init import best_of
from habc_gym.init.population import PathSource
from habc_gym.operators.base import Param
from habc_gym.operators.mutation import ObstacleAwareMutation
from habc_gym.phases.base import Phase, PhaseContext


class DualRestartScout(Phase):
    """Restart every path whose stagnation counter exceeds ``stag_max``: paths ranked in the top
    half by objective get one obstacle-aware mutation, the rest are replaced by the best of
    ``candidates`` new paths from ``source`` (RRT* runs in the paper; kept as they were if all
    fail). Restarted counters reset to 0."""

    name = "dual_restart_scout"
    params = (
        Param("stag_max", 1, 50, 15, integer=True, control=True,
              doc="restart threshold: a path restarts when its stagnation counter exceeds it"),
        Param("restart_candidates", 1, 1000, 5, integer=True, attr="candidates",
              doc="new paths drawn per scout restart; the best replaces the path"),
    )
    candidates: int

    def __init__(self, source: PathSource, mutation: ObstacleAwareMutation | None = None, **settings: object) -> None:
        self.source = source
        self.mutation = mutation or ObstacleAwareMutation()
        self.configure(settings)

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        stag_max = ctx.settings["stag_max"]
        order = sorted(range(len(pop)), key=lambda i: pop[i].objective)
        rank = {i: r for r, i in enumerate(order)}
        out = list(pop)
        for i, ind in enumerate(pop):
            if ind.stagnation <= stag_max:
                continue
            if rank[i] < ctx.pop_size * 0.5:
                new, evals = self.mutation(ctx.problem, ind, ctx.rng)
            else:
                path = best_of(ctx.problem, self.source, self.candidates, ctx.rng)
                evals = self.candidates
                new = ind if path is None else Individual.build(ctx.problem, path)
            ctx.evaluations += evals
            ctx.record("restart", new is not ind)
            if new is ind:
                new = ind.copy()
            new.stagnation = 0
            new.reference = new.objective
            out[i] = new
        return out
