"""IMOABC: a multi-objective artificial bee colony with an external Pareto archive.

Re-implemented from the published description (Cui et al., the paper's ref. [33]); not the
authors' code. The three objectives are the paper's metrics (length, safety = 1/mindis,
smoothness), minimised together on the shared waypoint encoding
(:mod:`habc_gym.baselines.encoding`); the result reported is the archive member of lowest
weighted ``f`` (Problem's objective), as the experiments compare every algorithm by ``f``.

* Employed bees: for food source ``x_i`` a random other source ``x_k``, a random waypoint ``j``
  and a random archive member ``a`` (the "improved", archive-guided neighbour search):
  ``v_j = x_j + phi (x_j - x_kj) + psi (a_j - x_j)``, ``phi ~ U(-1, 1)``, ``psi ~ U(0, psi_max)``
  per coordinate. Greedy selection by Pareto dominance (feasible beats infeasible; among
  infeasible, the smaller violation); when neither dominates, the candidate is taken with
  probability 1/2.
* Onlooker bees: as many as sources, each picks a source by roulette on
  ``1 / (1 + number of sources dominating it)`` and searches its neighbourhood as above.
* Scout bees: a source not improved for ``limit`` trials is replaced by a fresh solution (a new
  RRT* path, shortened and subdivided to the encoding, as the initial ones are; its RRT* runs at
  the iteration level the initial population's escalation reached, as HABC-GA's restarts do).
* Archive: every feasible candidate enters unless an archive member dominates it, and evicts the
  members it dominates; above ``archive`` members, the most crowded (smallest crowding distance,
  NSGA-II's) goes, never the member of lowest ``f``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from habc_gym.baselines.encoding import K_MIN, Peer, Search, initial_solutions
from habc_gym.individual import Individual
from habc_gym.params import Param
from habc_gym.problem import Problem


def objectives(ind: Individual) -> np.ndarray:
    """``(length, safety, smoothness)``."""
    return np.array([ind.length, ind.safety, ind.smoothness])


def dominates(a: np.ndarray, b: np.ndarray) -> bool:
    """Pareto dominance (minimisation)."""
    return bool((a <= b).all() and (a < b).any())


def crowding(objs: np.ndarray) -> np.ndarray:
    """NSGA-II crowding distance of each row (boundary points infinite)."""
    n = len(objs)
    dist = np.zeros(n)
    for m in range(objs.shape[1]):
        order = np.argsort(objs[:, m], kind="stable")
        span = objs[order[-1], m] - objs[order[0], m]
        dist[order[0]] = dist[order[-1]] = np.inf
        if span > 0 and n > 2:
            dist[order[1:-1]] += (objs[order[2:], m] - objs[order[:-2], m]) / span
    return dist


class IMOABC(Peer):
    """IMOABC with its settings (keyword arguments; the defaults are the run's)."""

    algorithm = "IMOABC"
    params = (
        Param("sources", 2, 1000, 20, integer=True, doc="food sources (= employed bees = onlookers)"),
        K_MIN,
        Param("limit", 1, 10000, 20, integer=True, doc="trials without improvement before a scout"),
        Param("archive", 1, 10000, 30, integer=True, doc="largest Pareto archive"),
        Param("psi_max", 0.0, 4.0, 1.5, doc="largest pull towards the archive member"),
    )

    def _run(self, problem: Problem, search: Search, rng: np.random.Generator) -> dict[str, Any]:
        enc, x, fx, inds = initial_solutions(problem, search, self.sources, self.k_min, rng)
        n = len(x)
        objs: list[np.ndarray | None] = [None] * n
        arch_x: list[np.ndarray] = []
        arch_o: list[np.ndarray] = []
        arch_f: list[float] = []

        def archive(xi: np.ndarray, ind: Individual) -> None:
            o = objectives(ind)
            if any(dominates(a, o) or (a == o).all() for a in arch_o):
                return
            keep = [i for i, a in enumerate(arch_o) if not dominates(o, a)]
            arch_x[:] = [arch_x[i] for i in keep] + [xi.copy()]
            arch_o[:] = [arch_o[i] for i in keep] + [o]
            arch_f[:] = [arch_f[i] for i in keep] + [ind.objective]
            if len(arch_o) > self.archive:
                d = crowding(np.array(arch_o))
                d[int(np.argmin(arch_f))] = np.inf
                drop = int(np.argmin(d))
                for lst in (arch_x, arch_o, arch_f):
                    del lst[drop]

        for i, ind in enumerate(inds):
            objs[i] = None if ind is None else objectives(ind)
            if ind is not None:
                archive(x[i], ind)
        search.end_init()
        trials = np.zeros(n, dtype=np.int64)

        def better(si: float, oi: np.ndarray | None, sj: float, oj: np.ndarray | None) -> bool:
            """Does candidate (si, oi) replace source (sj, oj)?"""
            if oi is None or oj is None:
                return si < sj
            if dominates(oi, oj):
                return True
            if dominates(oj, oi) or (oi == oj).all():
                return False
            return bool(rng.random() < 0.5)

        def visit(i: int) -> None:
            k = int(rng.integers(n - 1))
            k += k >= i
            j = int(rng.integers(enc.k))
            v = x[i].copy()
            phi = rng.uniform(-1.0, 1.0, 2)
            psi = rng.uniform(0.0, self.psi_max, 2)
            a = arch_x[int(rng.integers(len(arch_x)))] if arch_x else x[i]
            v[j] = x[i][j] + phi * (x[i][j] - x[k][j]) + psi * (a[j] - x[i][j])
            v = enc.repair(v)
            sv, ind = enc.score(v)
            ov = None if ind is None else objectives(ind)
            if ind is not None:
                archive(v, ind)
            if better(sv, ov, fx[i], objs[i]):
                x[i], fx[i], objs[i], trials[i] = v, sv, ov, 0
                search.count("improved")
            else:
                trials[i] += 1

        while not search.spent():
            for i in range(n):
                visit(i)
            feas = [o for o in objs if o is not None]
            dom = np.array([sum(dominates(b, o) for b in feas) if o is not None else n + 1 for o in objs])
            fit = 1.0 / (1.0 + dom)
            for i in rng.choice(n, size=n, p=fit / fit.sum()):
                visit(int(i))
            for i in np.flatnonzero(trials > self.limit):
                new = enc.fresh(rng)
                trials[i] = 0
                if new is None:
                    continue
                s, ind = enc.score(new)
                x[i], fx[i], objs[i] = new, s, None if ind is None else objectives(ind)
                if ind is not None:
                    archive(new, ind)
                search.count("scout")
            search.end_generation()
        return {"waypoints": enc.k, "archive_size": len(arch_o)}

