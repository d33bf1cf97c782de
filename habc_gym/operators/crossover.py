"""Path crossover (Algorithm 3)."""

from __future__ import annotations

import numpy as np

from habc_gym.individual import Individual
from habc_gym.operators._crossover_kernels import best_link, join_paths
from habc_gym.operators.base import Operator
from habc_gym.problem import Problem


class PathCrossover(Operator):
    """Exchange path segments between ``zeta_i`` and a partner ``zeta_r``.

    Draw ``k`` on ``zeta_i`` and ``l`` on ``zeta_r`` so that nodes ``k-1`` and ``k+2`` (resp.
    ``l-1``, ``l+2``) exist (endpoints allowed), try the four links ``(k-1, l-1)``,
    ``(k-1, l+2)``, ``(k+2, l-1)``, ``(k+2, l+2)``, take the shortest collision-free one, build
    both children of Algorithm 3 lines 12-13 and return the one with the lower objective. With no
    free link (or a path of fewer than four nodes) ``zeta_i`` itself is returned.

    The child carries the clearances of the parent segments it reuses, so only the new link is
    checked against the map. Returns ``(child, evaluations)``.
    """

    name = "path_crossover"

    def __call__(self, problem: Problem, zi: Individual, zr: Individual,
                 rng: np.random.Generator) -> tuple[Individual, int]:
        a, b = zi.points, zr.points
        if len(a) < 4 or len(b) < 4:
            return zi, 0
        k = int(rng.integers(1, len(a) - 2))
        l = int(rng.integers(1, len(b) - 2))
        i, j, c = best_link(problem.geometry.args, a, b, k, l)
        if i < 0:
            return zi, 0
        one = _join(problem, zi, i, zr, j, c)
        two = _join(problem, zr, j, zi, i, c)
        child = one if one.objective <= two.objective else two
        return child.inherit(zi), 2


def _join(problem: Problem, head: Individual, i: int, tail: Individual, j: int, link_clear: float) -> Individual:
    """``head[:i+1] + tail[j:]`` joined by the link head[i]-tail[j] (dropped if it has length 0)."""
    pts, clear, length, smoothness, mindis = join_paths(head.points, head.clear, i, tail.points, tail.clear, j,
                                                         link_clear)
    return Individual.from_stats(problem, pts, clear, length, smoothness, mindis)
