"""SPSFA stand-in: a shuffled frog-leaping algorithm on the shared waypoint encoding.

The paper's ref. [37] ("SPSFA") could not be identified, so this is a **labelled stand-in**: the
classic shuffled frog-leaping algorithm (Eusuff & Lansey 2003) with the shared encoding
(:mod:`habc_gym.baselines.encoding`), not a re-implementation of SPSFA.

Each generation the frogs are sorted by score and dealt into ``memeplexes`` (frog ``r`` of the
ranking into memeplex ``r mod m``). In each memeplex, ``leaps`` times: the worst frog ``X_w`` leaps
towards the memeplex's best, ``X_w + r (X_b - X_w)`` with ``r ~ U(0, 1)`` per coordinate and the step
clipped to ``d_max * span``, on one random waypoint and each other with probability ``share``
(leaping all ``2K`` coordinates at once almost never keeps a path feasible); if that does not
improve it, towards the global best; if that does not either, it is replaced by a random frog:
the memeplex's best with one random waypoint moved by a Gaussian step of ``d_max * span`` (our
choice: a uniformly random frog is infeasible on these maps, and a fresh RRT* path costs about a
hundred leaps). Then the memeplexes are shuffled back together.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from habc_gym.baselines.encoding import K_MIN, Peer, Search, initial_solutions
from habc_gym.params import Param
from habc_gym.problem import Problem


class SPSFA(Peer):
    """The shuffled frog-leaping stand-in with its settings (keyword arguments)."""

    algorithm = "SPSFA"
    params = (
        Param("frogs", 2, 1000, 20, integer=True, doc="frogs"),
        K_MIN,
        Param("memeplexes", 1, 100, 4, integer=True, doc="memeplexes"),
        Param("leaps", 1, 1000, 5, integer=True, doc="leaps per memeplex and generation"),
        Param("d_max", 0.0, 1.0, 0.05, doc="longest leap per coordinate, in map spans"),
        Param("share", 0.0, 1.0, 0.2, doc="probability that a waypoint besides the drawn one leaps"),
    )

    def _run(self, problem: Problem, search: Search, rng: np.random.Generator) -> dict[str, Any]:
        enc, x, fx, _ = initial_solutions(problem, search, self.frogs, self.k_min, rng)
        search.end_init()
        dmax = self.d_max * enc.span

        def leap(frm: np.ndarray, to: np.ndarray) -> tuple[np.ndarray, float]:
            new = frm.copy()
            j = rng.random(enc.k) < self.share
            j[int(rng.integers(enc.k))] = True
            new[j] += np.clip(rng.random((int(j.sum()), 2)) * (to[j] - frm[j]), -dmax, dmax)
            new = enc.repair(new)
            return new, enc.score(new)[0]

        while not search.spent():
            order = np.argsort(fx, kind="stable")
            g, fg = x[order[0]].copy(), fx[order[0]]
            for m in range(self.memeplexes):
                members = list(order[m::self.memeplexes])
                for _ in range(self.leaps):
                    members.sort(key=lambda i: fx[i])
                    b, w = members[0], members[-1]
                    new, s = leap(x[w], x[b])
                    how = "leap.memeplex"
                    if s >= fx[w]:
                        new, s = leap(x[w], g)
                        how = "leap.global"
                    if s >= fx[w]:  # a random frog near the memeplex's best
                        new = x[b].copy()
                        new[int(rng.integers(enc.k))] += rng.normal(0.0, 1.0, 2) * dmax
                        new = enc.repair(new)
                        s = enc.score(new)[0]
                        how = "random"
                    x[w], fx[w] = new, s
                    search.count(how)
                    if s < fg:
                        g, fg = new.copy(), s
            search.end_generation()
        return {"waypoints": enc.k}
