"""PSO-SA: particle swarm optimisation with simulated-annealing acceptance and cooling.

Re-implemented from the published description (Lin et al., AGV path planning with a hybrid
PSO-SA, the paper's ref. [23]); not the authors' code. On the shared waypoint encoding
(:mod:`habc_gym.baselines.encoding`):

* the canonical PSO move, ``w`` falling linearly from ``w_max`` to ``w_min`` over the budget;
* a particle's personal best follows the Metropolis rule: a better position always replaces it,
  a worse *feasible* one with probability ``exp(-(f_new - f_best) / T)`` (an infeasible one never
  replaces a feasible best), which keeps the swarm from collapsing early;
* then ``sa_steps`` annealing moves of a walker started at the swarm's best: one random waypoint
  shifted by a Gaussian step of ``sigma * span * T / T0``, accepted by the same rule;
* the temperature cools geometrically, ``T = T0 * cooling ** generation``, with ``T0`` the spread
  (standard deviation) of the initial swarm's ``f`` (1 when it is 0).

The best feasible path ever seen is what is reported, whatever the Metropolis rule discarded.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from habc_gym.baselines.encoding import K_MIN, PENALTY, Peer, Search, initial_solutions, pso_move
from habc_gym.params import Param
from habc_gym.problem import Problem


def metropolis(new: float, old: float, temperature: float, rng: np.random.Generator) -> bool:
    """Accept ``new`` over ``old`` (lower is better): always when better; a worse feasible score with
    probability ``exp(-(new - old) / T)``; a worse infeasible one never. Draws one number only when
    the rule is random."""
    if new < old:
        return True
    if new >= PENALTY or temperature <= 0.0:
        return False
    return bool(rng.random() < math.exp(-(new - old) / temperature))


#: The particle swarm's settings, shared by PSO-SA and PSO-MFB.
PSO_PARAMS = (
        Param("swarm", 2, 1000, 20, integer=True, doc="particles"),
        K_MIN,
        Param("w_max", 0.0, 2.0, 0.9, doc="inertia weight at the start"),
        Param("w_min", 0.0, 2.0, 0.4, doc="inertia weight at the end of the budget"),
        Param("c1", 0.0, 4.0, 1.5, doc="cognitive coefficient"),
        Param("c2", 0.0, 4.0, 1.5, doc="social coefficient"),
        Param("vmax", 0.001, 1.0, 0.05, doc="largest velocity per coordinate, in map spans"),
)


class PSOSA(Peer):
    """PSO-SA with its settings (keyword arguments; the defaults are the run's)."""

    algorithm = "PSO-SA"
    params = (
        *PSO_PARAMS,
        Param("cooling", 0.5, 1.0, 0.97, doc="temperature factor per generation"),
        Param("sa_steps", 0, 1000, 5, integer=True, doc="annealing moves from the best per generation"),
        Param("sigma", 0.0, 1.0, 0.02, doc="annealing step at T0, in map spans"),
    )

    def _run(self, problem: Problem, search: Search, rng: np.random.Generator) -> dict[str, Any]:
        enc, x, fx, _ = initial_solutions(problem, search, self.swarm, self.k_min, rng)
        search.end_init()
        feasible = fx[fx < PENALTY]
        t0 = float(np.std(feasible)) if len(feasible) > 1 and np.std(feasible) > 0 else 1.0
        vmax = self.vmax * enc.span
        v = np.zeros_like(x)
        pbest, fp = x.copy(), fx.copy()
        while not search.spent():
            temp = t0 * self.cooling ** search.generation
            w = self.w_max - (self.w_max - self.w_min) * search.fraction
            g = pbest[int(np.argmin(fp))].copy()
            for i in range(len(x)):
                x[i], v[i] = pso_move(x[i], v[i], pbest[i], g, w, self.c1, self.c2, vmax, rng)
                x[i] = enc.repair(x[i])
                fx[i], _ = enc.score(x[i])
                if metropolis(fx[i], fp[i], temp, rng):
                    search.count("pbest.worse" if fx[i] >= fp[i] else "pbest.better")
                    pbest[i], fp[i] = x[i].copy(), fx[i]
            # annealing walk from the swarm's best
            j = int(np.argmin(fp))
            walker, fw = pbest[j].copy(), fp[j]
            for _ in range(self.sa_steps):
                cand = walker.copy()
                k = int(rng.integers(enc.k))
                cand[k] += rng.normal(0.0, self.sigma * temp / t0, 2) * enc.span
                cand = enc.repair(cand)
                fc, _ = enc.score(cand)
                if metropolis(fc, fw, temp, rng):
                    walker, fw = cand, fc
                    if fw < fp[j]:
                        pbest[j], fp[j] = walker.copy(), fw
            search.end_generation()
        return {"waypoints": enc.k}
