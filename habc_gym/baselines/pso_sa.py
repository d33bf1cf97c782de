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

import numpy as np

from habc_gym.baselines.encoding import PENALTY, Search, initial_solutions, pso_move
from habc_gym.budget import Budget
from habc_gym.problem import Problem
from habc_gym.result import PlanResult


def metropolis(new: float, old: float, temperature: float, rng: np.random.Generator) -> bool:
    """Accept ``new`` over ``old`` (lower is better): always when better; a worse feasible score with
    probability ``exp(-(new - old) / T)``; a worse infeasible one never. Draws one number only when
    the rule is random."""
    if new < old:
        return True
    if new >= PENALTY or temperature <= 0.0:
        return False
    return bool(rng.random() < math.exp(-(new - old) / temperature))


class PSOSA:
    """PSO-SA with its settings (constructor arguments; the defaults are the run's)."""

    algorithm = "PSO-SA"

    def __init__(self, swarm: int = 20, k_min: int = 6, w_max: float = 0.9, w_min: float = 0.4, c1: float = 1.5,
                 c2: float = 1.5, vmax: float = 0.05, cooling: float = 0.97, sa_steps: int = 5,
                 sigma: float = 0.02) -> None:
        self.swarm, self.k_min = swarm, k_min
        self.w_max, self.w_min, self.c1, self.c2, self.vmax = w_max, w_min, c1, c2, vmax
        self.cooling, self.sa_steps, self.sigma = cooling, sa_steps, sigma

    def settings(self) -> dict[str, float]:
        return dict(vars(self))

    def run(self, problem: Problem, budget: Budget, seed: int | None) -> PlanResult:
        rng = np.random.default_rng(seed)
        search = Search(problem, budget, seed, self.algorithm)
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
        return search.result(self.settings() | {"waypoints": enc.k})
