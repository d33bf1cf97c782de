"""The onlooker phase's three metric operators (Algorithm 6; docs/paper.md, "Onlooker operators").

Reference [36] of the paper, which describes them, is not available; these are the project's
own, within the paper's stated complexity: Length O(n^2), Safety O(n), Smoothness O(n). Each
returns a feasible path (possibly the input itself) and the number of objective evaluations it
spent; the onlooker strategy keeps the result only if it lowers ``f``.
"""

from __future__ import annotations

import math

import numpy as np

from habc_gym.individual import Individual
from habc_gym.operators._metric_kernels import cut_corner, shortcut
from habc_gym.operators.base import Operator
from habc_gym.params import Param
from habc_gym.problem import Problem


class LengthShortcut(Operator):
    """Greedy line-of-sight shortcut: from each anchor, jump to the farthest node whose direct
    segment is feasible and keeps the path's current ``mindis``."""

    name = "length_shortcut"
    deterministic = True

    def __call__(self, problem: Problem, z: Individual, rng: np.random.Generator) -> tuple[Individual, int]:
        if len(z.points) < 3:
            return z, 0
        idx, clear = shortcut(problem.geometry.args, z.points, z.clear, z.mindis)
        if len(idx) == len(z.points):
            return z, 0
        return Individual.build(problem, z.points[idx], clear).inherit(z), 1


class SafetyPush(Operator):
    """At the point of least clearance, push the nearest node (or a node inserted there) away from
    the nearest obstacle, i.e. along the distance field's gradient, trying ``safety_steps`` (multiples of
    the current ``mindis``); keep the first feasible candidate with a larger ``mindis``."""

    name = "safety_push"
    deterministic = True
    params = (
        Param("safety_steps", 0.0, 10.0, (1.0, 0.5, 0.25), kind="floats", open_low=True,
              doc="push lengths tried in turn, as multiples of the path's mindis"),
        Param("safety_snap", 0.0, default=1.0,
              doc="push an existing vertex when it lies within this many px (at least mindis) of the closest "
                  "approach, else insert one there"),
    )
    safety_steps: tuple[float, ...]
    safety_snap: float

    def __call__(self, problem: Problem, z: Individual, rng: np.random.Generator) -> tuple[Individual, int]:
        pts, clear = z.points, z.clear
        s = int(np.argmin(clear))
        a, b = pts[s], pts[s + 1]
        _, t, qx, qy = problem.geometry.nearest_feature(a, b)
        where = a + t * (b - a)
        seg_len = float(np.hypot(*(b - a)))
        # push the segment's intermediate end nearest to the closest approach when it lies within
        # ``safety_snap`` px of it (at least the current mindis); otherwise insert a node there and push that
        reach = max(self.safety_snap, z.mindis)
        ends = [(t * seg_len, s), ((1.0 - t) * seg_len, s + 1)]
        ends = [(gap, k) for gap, k in ends if 0 < k < len(pts) - 1 and gap <= reach]
        if ends:
            k, insert = min(ends)[1], False
        else:
            k, insert = s + 1, True
        if insert:
            base_pts = np.concatenate([pts[: s + 1], where[None], pts[s + 1:]])
            base_clear = np.concatenate([clear[:s], [clear[s], clear[s]], clear[s + 1:]])
        else:
            base_pts, base_clear = pts, clear
        node = base_pts[k]
        away = node - np.array([qx, qy])
        norm = float(np.hypot(*away))
        if norm == 0.0:
            return z, 0
        away /= norm
        others = np.delete(base_clear, [k - 1, k]).min(initial=math.inf)
        if others <= z.mindis:
            return z, 0  # another segment is just as close: no gain possible here
        for step in self.safety_steps:
            cand = node + step * z.mindis * away
            c1 = problem.segment_check(base_pts[k - 1], cand)
            if c1 <= z.mindis:
                continue
            c2 = problem.segment_check(cand, base_pts[k + 1])
            if c2 <= z.mindis:
                continue
            points = base_pts.copy()
            points[k] = cand
            new_clear = base_clear.copy()
            new_clear[k - 1] = c1
            new_clear[k] = c2
            return Individual.build(problem, points, new_clear).inherit(z), 1
        return z, 0


class SmoothnessCut(Operator):
    """Cut the sharpest corner: replace its vertex by two points at ``lam * min(adjacent segment
    lengths)`` along the two segments, trying each ``lam`` of ``smoothness_lams`` in turn."""

    name = "smoothness_cut"
    deterministic = True
    params = (Param("smoothness_lams", 0.0, 0.5, (0.25, 0.125), kind="floats", open_low=True,
                    doc="corner cut depths tried in turn, as fractions of the shorter adjacent segment"),)
    smoothness_lams: tuple[float, ...]

    def __call__(self, problem: Problem, z: Individual, rng: np.random.Generator) -> tuple[Individual, int]:
        pts = z.points
        if len(pts) < 3:
            return z, 0
        for lam in self.smoothness_lams:
            k, q1x, q1y, q2x, q2y, c0, c1, c2 = cut_corner(problem.geometry.args, pts, lam)
            if k < 0:
                return z, 0
            if c0 < 0.0:
                continue
            points = np.concatenate([pts[:k], [[q1x, q1y], [q2x, q2y]], pts[k + 1:]])
            clear = np.concatenate([z.clear[: k - 1], [c0, c1, c2], z.clear[k + 1:]])
            return Individual.build(problem, points, clear).inherit(z), 1
        return z, 0
