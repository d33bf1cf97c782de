"""Scout bees: the dual exploration restart strategy (Algorithm 7)."""

from __future__ import annotations

from habc_gym.individual import Individual
from habc_gym.init import best_of_counted
from habc_gym.operators.base import Mutation, PathSource
from habc_gym.operators.mutation import ObstacleAwareMutation
from habc_gym.params import Param
from habc_gym.phases.base import Phase, PhaseContext

ROADMAP_SHARE = Param("restart_roadmap_share", 0.0, 1.0, 0.0, per_generation=True,
                      doc="share of scout restarts drawn from the roadmap instead of RRT* (0: the paper; "
                          "1: always the roadmap, preset fast)")
CANDIDATES = Param("restart_candidates", 1, 5, 5, integer=True, per_generation=True,
                   doc="new paths drawn per scout restart; the best replaces the path (5: the paper; 1: fast)")


class DualRestartScout(Phase):
    """Restart every path whose stagnation counter exceeds ``stag_max``: paths ranked in the top
    half by objective get one obstacle-aware mutation, the rest are replaced by the best of
    ``restart_candidates`` new paths (kept as they were if all fail). Restarted counters reset to 0.

    The new paths of one restart come from one source: ``source`` (RRT* in the paper) or
    ``roadmap`` (a :class:`~habc_gym.init.roadmap.RoadmapRestart`). ``restart_roadmap_share``
    (a per-generation knob, read every generation) is the probability that a restart uses the roadmap:
    at 0 every restart uses ``source`` and at 1 every restart the roadmap, with no random number
    drawn, so both ends reproduce a run with that single source bit for bit; strictly between
    them each restart draws one uniform from the generator. A scout built without ``roadmap``
    ignores the share (every restart uses ``source``).

    ``restart_candidates`` (a per-generation knob, 1-5) is the number of paths drawn per restart; each
    one found is charged as one evaluation (a candidate whose RRT* run fails scores nothing and is
    not counted, as every other operator's infeasible outcome).

    Args:
        source: the paper's restart source (RRT* runs).
        mutation: the mutation of the top half (default: the paper's obstacle-aware mutation).
        roadmap: the source drawn with probability ``restart_roadmap_share`` instead of ``source``.
        **settings: ``stag_max``, ``restart_roadmap_share``, ``restart_candidates`` (``params``; the
            planner sets them every generation).
    """

    name = "dual_restart_scout"
    params = (
        Param("stag_max", 1, 50, 15, integer=True, per_generation=True,
              doc="restart threshold: a path restarts when its stagnation counter exceeds it"),
        ROADMAP_SHARE,
        CANDIDATES,
    )

    stag_max: int
    restart_roadmap_share: float
    restart_candidates: int

    def __init__(self, source: PathSource, mutation: Mutation | None = None,
                 roadmap: PathSource | None = None, **settings: object) -> None:
        self.source = source
        self.roadmap = roadmap
        self.mutation = mutation or ObstacleAwareMutation()
        self.configure(settings)

    def pick_source(self, ctx: PhaseContext) -> PathSource:
        """The source of one restart's new paths (see the class docstring)."""
        share = self.restart_roadmap_share
        if self.roadmap is None or share <= 0.0:
            return self.source
        if share >= 1.0:
            return self.roadmap
        return self.roadmap if ctx.rng.random() < share else self.source

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        stag_max = self.stag_max
        candidates = self.restart_candidates
        order = sorted(range(len(pop)), key=lambda i: pop[i].objective)
        rank = {i: r for r, i in enumerate(order)}
        out = list(pop)
        for i, ind in enumerate(pop):
            if ind.stagnation <= stag_max:
                continue
            if rank[i] < ctx.pop_size * 0.5:
                new, evals = self.mutation(ctx.problem, ind, ctx.rng)
            else:
                source = self.pick_source(ctx)
                path, evals = best_of_counted(ctx.problem, source, candidates, ctx.rng)
                new = ind if path is None else Individual.build(ctx.problem, path)
            ctx.evaluations += evals
            ctx.record("restart", new is not ind)
            if new is ind:
                new = ind.copy()
            new.stagnation = 0
            new.reference = new.objective
            out[i] = new
        return out
