"""PSO-MFB: particle swarm optimisation hybridised with a modified-frequency bat algorithm.

Re-implemented from the published description (Ajeil et al., Applied Soft Computing 2020, the
paper's ref. [20]); not the authors' code. Each generation every particle makes two moves from
where it stands, both on the shared waypoint encoding (:mod:`habc_gym.baselines.encoding`:
waypoints repaired onto free space, infeasible segments penalised):

* the PSO move: ``v = w v + c1 r1 (pbest - x) + c2 r2 (gbest - x)``, ``w`` falling linearly from
  ``w_max`` to ``w_min`` over the budget;
* the bat move: frequency ``f_i = (f_min + (f_max - f_min) beta) * (1 - fraction)``, ``beta ~ U(0, 1)``
  (our reading of the "modified" frequency: it shrinks as the budget is used, from global to local
  steps), ``u = u + (x - gbest) f_i``, ``x_b = x + u``; with probability ``1 - pulse_i`` the bat
  instead walks locally around ``gbest``: ``x_b = gbest + eps * loudness_mean * local * span``,
  ``eps ~ U(-1, 1)``;

and keeps the better of the two (the hybrid's selection). A bat move that improves the particle's
best is accepted only with probability ``loudness_i``; then ``loudness_i *= alpha`` and
``pulse_i = pulse0 (1 - exp(-gamma t))``. Two evaluations per particle and generation.
The published obstacle-detection module becomes the encoding's waypoint repair.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from habc_gym.baselines.encoding import Peer, Search, initial_solutions, pso_move
from habc_gym.baselines.pso_sa import PSO_PARAMS
from habc_gym.params import Param
from habc_gym.problem import Problem


class PSOMFB(Peer):
    """PSO-MFB with its settings (keyword arguments; the defaults are the run's)."""

    algorithm = "PSO-MFB"
    params = (
        *PSO_PARAMS,
        Param("f_min", 0.0, 10.0, 0.0, doc="lowest bat frequency"),
        Param("f_max", 0.0, 10.0, 1.0, doc="highest bat frequency"),
        Param("loudness", 0.0, 1.0, 0.9, doc="initial loudness A_i"),
        Param("alpha", 0.0, 1.0, 0.95, doc="loudness decay on an accepted bat move"),
        Param("pulse0", 0.0, 1.0, 0.5, doc="final pulse rate r_0"),
        Param("gamma", 0.0, 10.0, 0.05, doc="pulse-rate growth"),
        Param("local", 0.0, 1.0, 0.01, doc="local walk around the best, in map spans"),
    )

    def _run(self, problem: Problem, search: Search, rng: np.random.Generator) -> dict[str, Any]:
        enc, x, fx, _ = initial_solutions(problem, search, self.swarm, self.k_min, rng)
        search.end_init()
        n = len(x)
        vmax = self.vmax * enc.span
        v = np.zeros_like(x)
        u = np.zeros_like(x)
        pbest, fp = x.copy(), fx.copy()
        loud = np.full(n, self.loudness)
        pulse = np.zeros(n)
        while not search.spent():
            frac = search.fraction
            w = self.w_max - (self.w_max - self.w_min) * frac
            g = pbest[int(np.argmin(fp))].copy()
            for i in range(n):
                xp, v[i] = pso_move(x[i], v[i], pbest[i], g, w, self.c1, self.c2, vmax, rng)
                xp = enc.repair(xp)
                sp, _ = enc.score(xp)
                freq = (self.f_min + (self.f_max - self.f_min) * rng.random()) * (1.0 - frac)
                u[i] = np.clip(u[i] + (x[i] - g) * freq, -vmax, vmax)
                if rng.random() > pulse[i]:
                    xb = g + rng.uniform(-1.0, 1.0, x[i].shape) * loud.mean() * self.local * enc.span
                else:
                    xb = x[i] + u[i]
                xb = enc.repair(xb)
                sb, _ = enc.score(xb)
                bat = sb < sp
                if bat and sb < fp[i] and rng.random() >= loud[i]:
                    bat = False  # the bat's improvement is not accepted (loudness)
                elif bat and sb < fp[i]:
                    loud[i] *= self.alpha
                    pulse[i] = self.pulse0 * (1.0 - math.exp(-self.gamma * (search.generation + 1)))
                x[i], fx[i] = (xb, sb) if bat else (xp, sp)
                search.count("bat" if bat else "pso")
                if fx[i] < fp[i]:
                    pbest[i], fp[i] = x[i].copy(), fx[i]
            search.end_generation()
        return {"waypoints": enc.k}
