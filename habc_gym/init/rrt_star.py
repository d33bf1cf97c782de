"""RRT* for the initial population (paper Section 4.1; docs/paper.md, "RRT*").

One run grows an RRT* tree from the start and stops as soon as a feasible connection to the goal
is made (the paper's first termination condition). The paper's second condition, 0.01 s of
MATLAB, becomes a deterministic iteration budget with an optional wall-clock cap. The raw,
tortuous tree path is returned unsmoothed: it feeds the population's diversity.

Every random number a run uses is drawn up front from the caller's ``numpy.random.Generator``
as one ``(iterations, 3)`` block of uniforms and handed to a numba kernel that does the whole
run, so the same seed gives a bit-identical path (when ``time_cap`` is None).

Near radius. We use the standard RRT* radius of Karaman & Frazzoli (2011) in 2D::

    r_n = min(step, rewire_factor * gamma_star * sqrt(log(n) / n)),
    gamma_star = 2 * sqrt(1 + 1/2) * sqrt(area / pi),

with ``area`` the map's area (an over-approximation of the free area, which only enlarges the
radius before the cap). ``rewire_factor > 1`` keeps the asymptotic-optimality condition
``gamma > gamma_star``; ``rewire_factor = 0`` turns the run into plain RRT (no choose-parent, no
rewiring). For the budgets used here (n up to ~1e4 on maps of 60 px and more) the cap ``step``
binds, so the near set is the nodes within one steering length of the new node.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from habc_gym.geometry.kernels import T_ALLOC, T_ITERS, T_RUNS
from habc_gym.init._rrt_kernels import (
    _NOT_YET,
    _TREE_FULL,
    _extend,
    _extract,
    _extract_bi,
    _grow,
    _nearest,
    _rewire,
    _sample,
)
from habc_gym.params import Configurable, Param
from habc_gym.problem import Problem

#: What this module holds: the run's class and its tree, and (for the callers that grow trees of
#: their own) the kernels of :mod:`habc_gym.init._rrt_kernels`.
__all__ = ["RRTStar", "Tree", "_NOT_YET", "_TREE_FULL", "_extend", "_extract", "_extract_bi", "_grow", "_nearest",
           "_rewire", "_sample"]

#: Iterations per kernel call when a wall-clock cap is set (the cap is checked between chunks).
_CHUNK = 128


@dataclass(frozen=True)
class Tree:
    """The tree one run grew (for tests and diagnostics).

    Attributes:
        xy: float64 ``(n, 2)`` node positions; node 0 is the start.
        parent: int64 ``(n,)``; -1 at the root.
        cost: float64 ``(n,)`` cost-to-come along the tree (px).
        goal_leaf: index of the node joined to the goal, or -1 when the run failed (with
            ``bidirectional``: the start tree's end of the bridge between the two trees).
        iterations: iterations actually used.
        bridge: with ``bidirectional``, the goal tree's end of the bridge (node 1 is the goal
            tree's root); -1 otherwise.
    """

    xy: np.ndarray
    parent: np.ndarray
    cost: np.ndarray
    goal_leaf: int
    iterations: int
    bridge: int = -1


class RRTStar(Configurable):
    """One RRT* run per call; stops at the first feasible connection to the goal.

    Settings (``params``; the same names as in :class:`~habc_gym.config.PlannerConfig`),
    immutable once built; :meth:`replace` makes a changed copy:
        rrt_iterations: samples drawn per run (the deterministic budget).
        rrt_step: steering length (px); None means ``max(0.04 * max(width, height),
            2 * min_clearance, min_segment)``.
        rrt_goal_bias: probability that a sample is the goal itself.
        rrt_rewire_factor: multiplier of ``gamma_star`` in the near radius (see the module docstring);
            0 gives plain RRT.
        rrt_max_nodes: node capacity of the tree; None means ``rrt_iterations + 1`` (never binding).
            A run whose tree fills up fails.
        rrt_time_cap: optional wall-clock cap per run (s); when None the result depends only on the
            generator's state.
        rrt_sample_free: draw samples uniformly over the cells that can hold a feasible point
            (``Problem.sampling_cells``) instead of over the whole map: the usual RRT* sampling
            of X_free, and far fewer wasted iterations on maps that are mostly walls or unknown.
        rrt_shrink: how many times a colliding steered edge is halved and retried (never below
            ``2 * min_clearance``) before the sample is discarded; 0 is the textbook extend step.
            Cluttered maps (salt noise, narrow doors) need it: a fixed 20 px step almost always
            collides there.
        rrt_bidirectional: grow a second tree from the goal, the two taking turns, and stop when a
            new node of one joins the other within one step (bidirectional RRT*); ``rrt_goal_bias``
            then samples the other tree's root. Far fewer iterations through doors and corridors;
            not the paper's RRT*.
        rrt_medial_share: probability that a sample is drawn from the medial-axis cells among the
            sampling cells (``Problem.medial_cells``: corridor centres, doors) instead of from all
            of them; 0 is uniform sampling (the paper). Doors and thin channels get far more
            samples, so fewer iterations are needed to pass them (medial-axis-biased RRT).
    """

    params = (
        Param("rrt_iterations", 1, 1_000_000, 4000, integer=True,
              doc="iteration budget of one RRT* run (the first; see rrt_max_iterations)"),
        Param("rrt_step", 0.0, default=None, open_low=True, optional=True,
              doc="RRT* steering length in px (null: 4% of the larger map side)"),
        Param("rrt_goal_bias", 0.0, 1.0, 0.05, doc="probability of sampling the goal"),
        Param("rrt_rewire_factor", 0.0, default=1.5,
              doc="multiplier of gamma* in the RRT* near radius (0: plain RRT, no rewiring)"),
        Param("rrt_max_nodes", 2, default=None, integer=True, optional=True,
              doc="node capacity of an RRT* tree; a run whose tree fills up fails (null: never binding)"),
        Param("rrt_time_cap", 0.0, default=None, open_low=True, optional=True,
              doc="wall-clock cap per RRT* run in s (null: none, runs stay seed-deterministic)"),
        Param("rrt_sample_free", default=True, kind="bool",
              doc="sample RRT* points over the cells that can hold a feasible point, not the whole map"),
        Param("rrt_shrink", 0, 64, 3, integer=True,
              doc="times a colliding steered RRT* edge is halved and retried (0: the textbook extend)"),
        Param("rrt_bidirectional", default=False, kind="bool",
              doc="grow RRT* from start and goal at once, stop when the trees meet (false: the paper's)"),
        Param("rrt_medial_share", 0.0, 1.0, 0.0, open_high=True,
              doc="share of RRT* samples drawn from the medial axis of free space (0: uniform, the paper)"),
    )
    rrt_iterations: int
    rrt_step: float | None
    rrt_goal_bias: float
    rrt_rewire_factor: float
    rrt_max_nodes: int | None
    rrt_time_cap: float | None
    rrt_sample_free: bool
    rrt_shrink: int
    rrt_bidirectional: bool
    rrt_medial_share: float

    def __init__(self, **settings: Any) -> None:
        """Validate and store the settings (by name, e.g. ``RRTStar(rrt_iterations=1500, rrt_step=6.0)``)."""
        self.configure(settings)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"RRTStar is immutable: use rrt.replace({name}=...)")

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other._values() == self._values()  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash(self._values())

    def step_for(self, problem: Problem) -> float:
        """The steering length used on ``problem`` (px)."""
        if self.rrt_step is not None:
            return float(self.rrt_step)
        size = max(problem.grid.width, problem.grid.height)
        return max(0.04 * size, 2.0 * problem.min_clearance, problem.min_segment)

    def ready(self, problem: Problem) -> bool:
        """True when the per-problem arrays a run samples from (``Problem.sampling_cells``, and
        ``Problem.medial_cells`` with ``medial_share``) are built, so that a run pays only for
        itself."""
        if not self.rrt_sample_free:
            return True
        return problem.built("sampling_cells") and (self.rrt_medial_share <= 0 or problem.built("medial_cells"))

    def grow(self, problem: Problem, rng: np.random.Generator) -> Tree:
        """Grow one tree (two with ``bidirectional``) until it joins the goal or the budget runs out
        (no straight-line try).

        Args:
            problem: the planning problem.
            rng: the source of every random number of the run.

        Returns:
            The tree, with ``goal_leaf`` >= 0 when the goal was joined.
        """
        grid = problem.grid
        iters = int(self.rrt_iterations)
        u = rng.random((iters, 3))
        roots = 2 if self.rrt_bidirectional else 1
        cap = self.rrt_max_nodes
        capacity = iters + roots if cap is None else max(min(int(cap), iters + roots), roots)
        xs = np.empty(capacity)
        ys = np.empty(capacity)
        parent = np.empty(capacity, dtype=np.int64)
        cost = np.empty(capacity)
        first_child = np.empty(capacity, dtype=np.int64)
        next_sib = np.empty(capacity, dtype=np.int64)
        near_buf = np.empty(capacity, dtype=np.int64)
        key_buf = np.empty(capacity)
        stack_buf = np.empty(capacity, dtype=np.int64)
        link = np.empty(capacity, dtype=np.int64)
        area = float(grid.width * grid.height)
        gamma = self.rrt_rewire_factor * 2.0 * math.sqrt(1.5) * math.sqrt(area / math.pi)
        step = self.step_for(problem)
        if self.rrt_sample_free:
            cell_y, cell_x = problem.sampling_cells
        else:
            cell_y = cell_x = np.empty(0, dtype=np.int32)
        med_y = med_x = np.empty(0, dtype=np.int32)
        if self.rrt_medial_share > 0 and self.rrt_sample_free:
            med_y, med_x = problem.medial_cells
        shape = (int(grid.height // step) + 1, int(grid.width // step) + 1)
        # nodes, iterations; per tree: bucket rows and columns spanned, size; the bridge (bidirectional)
        state = np.array([roots, 0] + [0, 0, 0, 0, 1] * roots + [-1, -1] * (roots - 1), dtype=np.int64)
        heads = []
        for t, point in enumerate((problem.start, problem.goal)[:roots]):
            x, y = float(point[0]), float(point[1])
            xs[t], ys[t], parent[t], cost[t], first_child[t], next_sib[t], link[t] = x, y, -1, 0.0, -1, -1, -1
            head = np.full(shape, -1, dtype=np.int64)
            b0 = min(int((y + 0.5) // step), shape[0] - 1)
            c0 = min(int((x + 0.5) // step), shape[1] - 1)
            head[b0, c0] = t
            state[2 + 5 * t:6 + 5 * t] = (b0, b0, c0, c0)
            heads.append(head)
        # the goal as the kernel's target: the goal tree's root (node 1) with two trees
        gx, gy = float(problem.goal[0]), float(problem.goal[1])
        arrays = (problem.geometry.args, xs, ys, parent, cost, first_child, next_sib, heads[0], heads[-1], link, state)
        rest = (gx, gy, -0.5, -0.5, float(grid.width), float(grid.height), cell_x, cell_y, med_x, med_y,
                float(self.rrt_medial_share), step, int(self.rrt_shrink), float(self.rrt_goal_bias), gamma,
                near_buf, key_buf, stack_buf, bool(self.rrt_bidirectional))

        def kernel(i0: int, i1: int) -> int:
            return int(_grow(*arrays, u, i0, i1, *rest))

        if self.rrt_time_cap is None:
            leaf = kernel(0, iters)
        else:
            deadline = time.perf_counter() + self.rrt_time_cap
            leaf = _NOT_YET
            while state[1] < iters and leaf == _NOT_YET:
                leaf = kernel(int(state[1]), min(int(state[1]) + _CHUNK, iters))
                if time.perf_counter() >= deadline:
                    break
        problem.geometry.charge(T_RUNS, 1)
        problem.geometry.charge(T_ITERS, int(state[1]))
        problem.geometry.charge(T_ALLOC, iters)
        n = int(state[0])
        xy = np.column_stack((xs[:n], ys[:n]))
        bridge = int(state[13]) if self.rrt_bidirectional and leaf >= 0 else -1
        return Tree(xy, parent[:n].copy(), cost[:n].copy(), max(leaf, -1), int(state[1]), bridge)

    def __call__(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        """One RRT* run.

        Tries the straight segment start-goal first; otherwise grows a tree (see :meth:`grow`).

        Args:
            problem: the planning problem.
            rng: the source of every random number of the run.

        Returns:
            The raw tree path, float64 ``(n, 2)``, whose first row is ``problem.start`` and last
            row ``problem.goal`` exactly; None when the budget (or time cap) ran out.
        """
        if problem.segment_check(problem.start, problem.goal) >= 0.0:
            return np.array([problem.start, problem.goal], dtype=np.float64)
        tree = self.grow(problem, rng)
        if tree.goal_leaf < 0:
            return None
        if self.rrt_bidirectional:
            path = _extract_bi(tree.xy, tree.parent, tree.goal_leaf, tree.bridge)
        else:
            path = _extract(tree.xy, tree.parent, tree.goal_leaf, float(problem.goal[0]), float(problem.goal[1]))
        path[0] = problem.start
        path[-1] = problem.goal
        return path
