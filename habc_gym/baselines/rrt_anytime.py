"""``RRT*``: HABC-GA's initialiser run alone, as an anytime planner.

The tree of :mod:`habc_gym.init.rrt_star` (the paper preset's settings: uniform sampling over the
free cells, 5 % goal bias, the Karaman-Frazzoli near radius capped at the steering length) is
grown with the same extend and rewire kernels, but a connection to the goal no longer ends the
run: every node that joins the goal within one step is remembered, and the tree keeps growing and
rewiring until the budget is spent, so the best path improves as the rewiring shortens the tree.

One generation is ``batch`` samples. After each, the path through the goal-joined node of least
cost-to-goal (tree cost plus the final segment, i.e. the shortest path in the tree) is extracted
and scored by the objective. RRT* itself never evaluates ``f``: its candidates are the samples
(each one steered, collision-checked and rewired into the tree), so each sample counts as one
evaluation, ``batch`` per generation, the extracted path's scoring included; a generation before
the goal is joined counts its samples too, and so does one after the straight segment was found
feasible, so an evaluation budget is the same number of candidates for RRT* as for the
population algorithms (one evaluation per candidate path built and scored) and always ends.
The best path by ``f`` over all generations is reported, raw as the tree gives it. The straight
segment start-goal is tried first, as the initialiser does. The node arrays grow by
doubling up to ``max_nodes``; a full tree stops growing and the remaining generations only report.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from habc_gym.baselines.encoding import Peer, Search, paper_rrt, score_path
from habc_gym.geometry.kernels import T_ALLOC, T_ITERS, segment_feasible
from habc_gym.init._rrt_kernels import _extend, _extract, _rewire, _sample  # the initialiser's kernels
from habc_gym.params import Param
from habc_gym.problem import Problem


@njit(cache=True)
def _grow_anytime(geo, xs, ys, parent, cost, first_child, next_sib, head, link, state,
                  u, gx, gy, x0, y0, span_x, span_y, cell_x, cell_y, step, shrink, goal_bias, gamma,
                  near_buf, key_buf, stack_buf, joined):
    """Grow the tree for the samples ``u`` (``(n, 3)`` uniforms) without stopping at the goal;
    ``joined[k]`` is set for each new node ``k`` whose segment to the goal is feasible and at
    most one step long. ``state`` as in :func:`habc_gym.init._rrt_kernels._grow`. Returns the number
    of samples used (fewer than ``n`` when the node arrays are full)."""
    capacity = xs.shape[0]
    box = state[2:7]
    n = state[0]
    step2 = step * step
    for it in range(u.shape[0]):
        if n >= capacity:
            state[0] = n
            return it
        if u[it, 2] < goal_bias:
            qx = gx
            qy = gy
        else:
            qx, qy = _sample(u, it, cell_x, cell_y, cell_x[:0], cell_y[:0], 0.0, x0, y0, span_x, span_y)
        k = n
        m = _extend(geo, xs, ys, parent, cost, first_child, next_sib, head, link, box, k,
                    qx, qy, step, shrink, gamma, near_buf, key_buf)
        if m < 0:
            continue
        n += 1
        ex = gx - xs[k]
        ey = gy - ys[k]
        d2 = ex * ex + ey * ey
        if d2 == 0.0 or (d2 <= step2 and segment_feasible(geo, xs[k], ys[k], gx, gy)):
            joined[k] = True
        _rewire(geo, xs, ys, parent, cost, first_child, next_sib, k, m, near_buf, stack_buf)
    state[0] = n
    return u.shape[0]


class AnytimeRRTStar(Peer):
    """Anytime RRT* (see the module docstring)."""

    algorithm = "RRT*"
    params = (
        Param("batch", 1, 1_000_000, 500, integer=True, doc="samples per generation"),
        Param("initial_nodes", 2, 100_000_000, 8192, integer=True, doc="initial capacity of the node arrays"),
        Param("max_nodes", 2, 100_000_000, 2_000_000, integer=True, doc="largest tree"),
    )

    def settings(self) -> dict[str, float]:
        rrt = paper_rrt()
        return super().settings() | {"goal_bias": rrt.rrt_goal_bias, "rewire_factor": rrt.rrt_rewire_factor,
                                   "shrink": rrt.rrt_shrink}

    def _run(self, problem: Problem, search: Search, rng: np.random.Generator) -> dict[str, Any]:
        problem.require_reachable()
        rrt = paper_rrt()
        grid = problem.grid
        step = rrt.step_for(problem)
        gamma = rrt.rrt_rewire_factor * 2.0 * math.sqrt(1.5) * math.sqrt(grid.width * grid.height / math.pi)
        cell_y, cell_x = problem.sampling_cells
        shape = (int(grid.height // step) + 1, int(grid.width // step) + 1)
        gx, gy = float(problem.goal[0]), float(problem.goal[1])
        sx, sy = float(problem.start[0]), float(problem.start[1])
        cap = int(self.initial_nodes)
        arrays = {"xs": np.empty(cap), "ys": np.empty(cap), "parent": np.empty(cap, np.int64), "cost": np.empty(cap),
                  "first_child": np.empty(cap, np.int64), "next_sib": np.empty(cap, np.int64),
                  "link": np.empty(cap, np.int64), "joined": np.zeros(cap, bool)}
        a = arrays
        a["xs"][0], a["ys"][0], a["parent"][0], a["cost"][0] = sx, sy, -1, 0.0
        a["first_child"][0] = a["next_sib"][0] = a["link"][0] = -1
        head = np.full(shape, -1, dtype=np.int64)
        b0, c0 = min(int((sy + 0.5) // step), shape[0] - 1), min(int((sx + 0.5) // step), shape[1] - 1)
        head[b0, c0] = 0
        state = np.array([1, 0, b0, b0, c0, c0, 1], dtype=np.int64)
        straight = score_path(problem, np.array([problem.start, problem.goal]))
        search.evaluations += 1
        search.offer_individual(straight)
        search.end_init()
        while not search.spent():
            if straight is None:
                n = int(state[0])
                if n + self.batch > cap and cap < self.max_nodes:  # grow the node arrays
                    new_cap = min(2 * cap, self.max_nodes)
                    for key, arr in arrays.items():
                        grown = np.zeros(new_cap, arr.dtype) if key == "joined" else np.empty(new_cap, arr.dtype)
                        grown[:n] = arr[:n]
                        arrays[key] = grown
                    cap = new_cap
                a = arrays
                bufs = (np.empty(cap, np.int64), np.empty(cap), np.empty(cap, np.int64))
                u = rng.random((self.batch, 3))
                _grow_anytime(problem.geometry.args, a["xs"], a["ys"], a["parent"], a["cost"],
                              a["first_child"], a["next_sib"], head, a["link"], state, u, gx, gy, -0.5, -0.5,
                              float(grid.width), float(grid.height), cell_x, cell_y, step, int(rrt.rrt_shrink),
                              float(rrt.rrt_goal_bias), gamma, *bufs, a["joined"])
                problem.geometry.charge(T_ITERS, self.batch)
                problem.geometry.charge(T_ALLOC, self.batch)
                n = int(state[0])
                ids = np.flatnonzero(a["joined"][:n])
                search.evaluations += self.batch  # one per sample (see the module docstring)
                if len(ids):
                    to_goal = a["cost"][ids] + np.hypot(gx - a["xs"][ids], gy - a["ys"][ids])
                    leaf = int(ids[int(np.argmin(to_goal))])
                    xy = np.column_stack((a["xs"][:n], a["ys"][:n]))
                    path = _extract(xy, a["parent"][:n], leaf, gx, gy)
                    path[0], path[-1] = problem.start, problem.goal
                    if search.offer_individual(score_path(problem, path)):
                        search.count("improved")
            else:
                search.evaluations += self.batch  # the straight segment is optimal: nothing left to grow
            search.end_generation()
        search.counters["nodes"] = int(state[0])
        return {}
