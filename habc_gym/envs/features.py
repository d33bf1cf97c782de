"""Observation features of ``HABCGA-v0`` computed from the planner and the problem.

:func:`population_features` is the numba kernel behind the search-state features of the population;
:func:`instance_descriptors` the constant features of an instance. The environment scales and
assembles them (see :mod:`habc_gym.envs.spaces` for the layout).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from habc_gym.problem import Problem

__all__ = ["instance_descriptors", "population_features"]


@njit(cache=True)
def population_features(data, stag_max):
    """Observation features 2, 3 and 6-11 (see ``spaces.POPULATION_FEATURES``) from one row per
    path: objective, length, vertices, stagnation, centroid x and y of the inner vertices (NaN
    for a path without any). Objective values are returned raw (the caller scales them)."""
    n = data.shape[0]
    sums = np.zeros(3)
    for i in range(n):
        for c in range(3):
            sums[c] += data[i, c]
    means = sums / n
    sq = np.zeros(3)
    for i in range(n):
        for c in range(3):
            d = data[i, c] - means[c]
            sq[c] += d * d
    stds = np.sqrt(sq / n)
    f_min = np.inf
    stag_sum = 0.0
    stagnant = 0
    m = 0
    cx = 0.0
    cy = 0.0
    for i in range(n):
        f_min = min(f_min, data[i, 0])
        stag_sum += min(data[i, 3], stag_max)
        if data[i, 3] > 0.5 * stag_max:
            stagnant += 1
        if data[i, 4] == data[i, 4]:
            m += 1
            cx += data[i, 4]
            cy += data[i, 5]
    spread = 0.0
    if m > 1:
        cx /= m
        cy /= m
        for i in range(n):
            if data[i, 4] == data[i, 4]:
                spread += (data[i, 4] - cx) ** 2 + (data[i, 5] - cy) ** 2
        spread = math.sqrt(spread / m)
    near_best = 0
    for i in range(n):
        if data[i, 0] <= f_min * 1.01:
            near_best += 1
    out = np.empty(8)
    out[0] = means[0]
    out[1] = stds[0]
    out[2] = stag_sum / (stag_max * n)
    out[3] = stagnant / n
    out[4] = stds[1] / means[1] if means[1] > 0 else 0.0
    out[5] = stds[2] / means[2] if means[2] > 0 else 0.0
    out[6] = spread
    out[7] = near_best / n
    return out


def instance_descriptors(problem: Problem) -> np.ndarray:
    """Observation features 17-21 (see ``spaces.INSTANCE_FEATURES``), each clipped into [0, 1]."""
    grid = problem.grid
    start, goal = problem.start, problem.goal
    diagonal = math.hypot(grid.width - 1, grid.height - 1) or 1.0
    widest = float(problem.field.map_clearance.max()) or 1.0
    values = (
        1.0 - float(grid.occupied.mean()),
        math.dist(start, goal) / diagonal,
        1.0 if problem.segment_feasible(start, goal) else 0.0,
        problem.clearance(start) / widest,
        problem.clearance(goal) / widest,
    )
    return np.clip(np.array(values, dtype=np.float32), 0.0, 1.0)
