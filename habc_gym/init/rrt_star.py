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
from numba import njit

from habc_gym.geometry.kernels import T_ALLOC, T_ITERS, T_NODES, T_RUNS, charge, min_clearance, segment_feasible
from habc_gym.params import Configurable, Param
from habc_gym.problem import Problem

#: Iterations per kernel call when a wall-clock cap is set (the cap is checked between chunks).
_CHUNK = 128

#: The kernel's verdicts besides a goal leaf index ``>= 0``.
_NOT_YET = -1
_TREE_FULL = -2


@njit(cache=True)
def _nearest(xs, ys, head, link, box, qx, qy, bucket):
    """``(node, squared distance, visits)`` of the tree node nearest to q: the bucket grid is
    searched ring by ring, only where the tree has buckets (``box[0]..box[1]`` x
    ``box[2]..box[3]``), until no farther ring can hold a closer node. Ties go to the lowest index,
    as a linear scan's would. ``visits`` counts the buckets and nodes looked at (the cost tally's
    ``T_NODES``)."""
    n_by, n_bx = head.shape
    lo_i = box[0]
    hi_i = box[1]
    lo_j = box[2]
    hi_j = box[3]
    bi = min(max(int((qy + 0.5) / bucket), 0), n_by - 1)
    bj = min(max(int((qx + 0.5) / bucket), 0), n_bx - 1)
    best = -1
    best_d2 = np.inf
    ring = max(lo_i - bi, bi - hi_i, lo_j - bj, bj - hi_j, 0)
    last = max(hi_i - bi, bi - lo_i, hi_j - bj, bj - lo_j)
    visits = 0
    while True:
        for ri in range(max(bi - ring, lo_i), min(bi + ring, hi_i) + 1):
            edge = ri == bi - ring or ri == bi + ring
            rj = bj - ring
            while rj <= bj + ring:
                if lo_j <= rj <= hi_j:
                    j = head[ri, rj]
                    visits += 1
                    while j >= 0:
                        visits += 1
                        ex = xs[j] - qx
                        ey = ys[j] - qy
                        d2 = ex * ex + ey * ey
                        if d2 < best_d2 or (d2 == best_d2 and j < best):
                            best_d2 = d2
                            best = j
                        j = link[j]
                rj = rj + 1 if edge or rj == bj + ring else bj + ring
        reach = ring * bucket
        if best_d2 < reach * reach or ring >= last:
            return best, best_d2, visits
        ring += 1


@njit(cache=True)
def _extend(geo, xs, ys, parent, cost, first_child, next_sib, head, link, box, k,
            qx, qy, step, shrink, gamma, near_buf, key_buf):
    """One RRT* extension of the tree toward q: steer from its nearest node, choose the parent
    among the near nodes and add the new node as index ``k``. ``box[4]`` counts the tree's nodes.

    Returns:
        The number of near nodes left in ``near_buf`` for :func:`_rewire`, or -1 when no node
        was added (q is a node already, or every shortened edge collides).
    """
    bucket = step
    n_by, n_bx = head.shape
    best, best_d2, visits = _nearest(xs, ys, head, link, box, qx, qy, bucket)
    if best_d2 == 0.0:
        charge(geo, T_NODES, visits)
        return -1
    # -- steer
    if best_d2 > step * step:
        d = math.sqrt(best_d2)
        nx = xs[best] + (qx - xs[best]) * (step / d)
        ny = ys[best] + (qy - ys[best]) * (step / d)
        d_best = step
    else:
        nx = qx
        ny = qy
        d_best = math.sqrt(best_d2)
    # -- the steered edge first; when it collides, retry at half the length (``shrink`` times,
    # never below 2 r): narrow passages stay reachable. Still infeasible: discard the sample.
    ok = segment_feasible(geo, xs[best], ys[best], nx, ny)
    tries = 0
    r = min_clearance(geo)
    while not ok and tries < shrink and d_best * 0.5 >= 2.0 * r:
        tries += 1
        nx = xs[best] + (nx - xs[best]) * 0.5
        ny = ys[best] + (ny - ys[best]) * 0.5
        d_best *= 0.5
        ok = segment_feasible(geo, xs[best], ys[best], nx, ny)
    if not ok:
        charge(geo, T_NODES, visits)
        return -1
    # -- near nodes, with the cost of reaching the new node through each
    count = box[4]
    radius = step
    if count > 1:
        rg = gamma * math.sqrt(math.log(count) / count)
        if rg < radius:
            radius = rg
    radius2 = radius * radius
    m = 0
    ci = min(max(int((ny + 0.5) / bucket), 0), n_by - 1)
    cj = min(max(int((nx + 0.5) / bucket), 0), n_bx - 1)
    for ri in range(max(ci - 1, 0), min(ci + 2, n_by)):
        for rj in range(max(cj - 1, 0), min(cj + 2, n_bx)):
            j = head[ri, rj]
            while j >= 0:
                visits += 1
                ex = xs[j] - nx
                ey = ys[j] - ny
                d2 = ex * ex + ey * ey
                if d2 <= radius2 and j != best and d2 > 0.0:
                    near_buf[m] = j
                    key_buf[m] = cost[j] + math.sqrt(d2)
                    m += 1
                j = link[j]
    charge(geo, T_NODES, visits + m)
    # -- choose parent: the cheapest feasible near node (cost-to-come through it, ties to the
    # lower index), the nearest node as the fallback. Candidates are picked lazily in cost
    # order, since the first or second is usually feasible; a tried one gets key +inf.
    par = best
    c_new = cost[best] + d_best
    while True:
        pick = -1
        pk = c_new
        pj = -1
        for a in range(m):
            kk = key_buf[a]
            if kk < pk or (kk == pk and pick >= 0 and near_buf[a] < pj):
                pick = a
                pk = kk
                pj = near_buf[a]
        if pick < 0:
            break
        key_buf[pick] = np.inf
        if segment_feasible(geo, xs[pj], ys[pj], nx, ny):
            par = pj
            c_new = pk
            break
    # -- add the node
    xs[k] = nx
    ys[k] = ny
    parent[k] = par
    cost[k] = c_new
    first_child[k] = -1
    next_sib[k] = first_child[par]
    first_child[par] = k
    link[k] = head[ci, cj]
    head[ci, cj] = k
    box[0] = min(box[0], ci)
    box[1] = max(box[1], ci)
    box[2] = min(box[2], cj)
    box[3] = max(box[3], cj)
    box[4] = count + 1
    return m


@njit(cache=True)
def _rewire(geo, xs, ys, parent, cost, first_child, next_sib, k, m, near_buf, stack_buf):
    """Rewire the near nodes ``near_buf[:m]`` through the new node ``k`` where that is cheaper,
    propagating the cost change to their subtrees."""
    nx = xs[k]
    ny = ys[k]
    c_new = cost[k]
    par = parent[k]
    for a in range(m):
        j = near_buf[a]
        if j == par:
            continue
        ex = xs[j] - nx
        ey = ys[j] - ny
        c_via = c_new + math.sqrt(ex * ex + ey * ey)
        if c_via >= cost[j]:
            continue
        if not segment_feasible(geo, nx, ny, xs[j], ys[j]):
            continue
        # unlink j from its old parent's child list
        old = parent[j]
        prev = -1
        c = first_child[old]
        while c != j:
            prev = c
            c = next_sib[c]
        if prev < 0:
            first_child[old] = next_sib[j]
        else:
            next_sib[prev] = next_sib[j]
        parent[j] = k
        next_sib[j] = first_child[k]
        first_child[k] = j
        # propagate the cost change to j's subtree
        delta = c_via - cost[j]
        cost[j] = c_via
        top = 0
        c = first_child[j]
        while c >= 0:
            stack_buf[top] = c
            top += 1
            c = next_sib[c]
        while top > 0:
            top -= 1
            c = stack_buf[top]
            cost[c] += delta
            g = first_child[c]
            while g >= 0:
                stack_buf[top] = g
                top += 1
                g = next_sib[g]


@njit(cache=True)
def _sample(u, it, cell_x, cell_y, med_x, med_y, share, x0, y0, span_x, span_y):
    """A uniform sample over the free cells (a uniform cell index plus a uniform offset inside the
    cell, both from one uniform), or over the whole map when no cells are given. With ``share > 0``
    a uniform below ``share`` picks among the medial-axis cells ``med_x``/``med_y`` instead (the
    same one uniform, rescaled)."""
    v = u[it, 0]
    xs = cell_x
    ys = cell_y
    n_medial = med_x.shape[0]
    if n_medial > 0 and share > 0.0:
        if v < share:
            v = v / share
            xs = med_x
            ys = med_y
        else:
            v = (v - share) / (1.0 - share)
    count = xs.shape[0]
    if count > 0:
        pick = v * count
        c = min(int(pick), count - 1)
        return xs[c] - 0.5 + (pick - c), ys[c] - 0.5 + u[it, 1]
    return x0 + v * span_x, y0 + u[it, 1] * span_y


@njit(cache=True)
def _grow(geo, xs, ys, parent, cost, first_child, next_sib, head, link, state,
          u, i0, i1, gx, gy, x0, y0, span_x, span_y, cell_x, cell_y, med_x, med_y, share, step, shrink, goal_bias,
          gamma, near_buf, key_buf, stack_buf):
    """Grow the tree for iterations ``i0 .. i1 - 1``; return the goal leaf, -1 or -2.

    The tree lives in preallocated arrays (``state[0]`` is the node count, ``state[1]`` the
    iterations consumed, ``state[2:7]`` the tree's bucket box and node count, see
    :func:`_extend`); a call continues where the previous one stopped, so a run may be split into
    chunks without changing it.

    Returns:
        The index of the node whose segment to the goal is feasible (it may be a node placed
        exactly on the goal), ``-1`` when no connection was made in these iterations, ``-2``
        when the node arrays are full.
    """
    capacity = xs.shape[0]
    box = state[2:7]
    n = state[0]
    step2 = step * step
    for it in range(i0, i1):
        if n >= capacity:
            state[0] = n
            state[1] = it
            return -2
        if u[it, 2] < goal_bias:  # goal-biased sampling
            qx = gx
            qy = gy
        else:
            qx, qy = _sample(u, it, cell_x, cell_y, med_x, med_y, share, x0, y0, span_x, span_y)
        k = n
        m = _extend(geo, xs, ys, parent, cost, first_child, next_sib, head, link, box, k, qx, qy, step, shrink, gamma,
                    near_buf, key_buf)
        if m < 0:
            continue
        n += 1
        # -- goal connection ends the run (rewiring cannot change the path root..k)
        ex = gx - xs[k]
        ey = gy - ys[k]
        if (ex == 0.0 and ey == 0.0) or (ex * ex + ey * ey <= step2 and segment_feasible(geo, xs[k], ys[k], gx, gy)):
            state[0] = n
            state[1] = it + 1
            return k
        _rewire(geo, xs, ys, parent, cost, first_child, next_sib, k, m, near_buf, stack_buf)
    state[0] = n
    state[1] = i1
    return -1


@njit(cache=True)
def _grow_bi(geo, xs, ys, parent, cost, first_child, next_sib, head_a, head_b, link, state,
             u, i0, i1, x0, y0, span_x, span_y, cell_x, cell_y, med_x, med_y, share, step, shrink, goal_bias, gamma,
             near_buf, key_buf, stack_buf):
    """Bidirectional RRT*: a tree from the start (root node 0) and one from the goal (root node 1)
    take turns to extend (even iterations the start's); after each extension the new node tries
    to join the other tree's nearest node within one step. ``goal_bias`` samples the other root.

    ``state``: node count, iterations consumed, the start tree's box and size (``[2:7]``), the
    goal tree's (``[7:12]``), and once joined the two nodes of the bridge (``[12]`` in the start
    tree, ``[13]`` in the goal tree). Chunked calls continue a run, as :func:`_grow`'s do.

    Returns:
        The bridge's node in the start tree (>= 0) once the trees are joined, -1 when not yet,
        -2 when the node arrays are full.
    """
    capacity = xs.shape[0]
    box_a = state[2:7]
    box_b = state[7:12]
    n = state[0]
    step2 = step * step
    for it in range(i0, i1):
        if n >= capacity:
            state[0] = n
            state[1] = it
            return -2
        from_goal = it % 2 == 1
        if u[it, 2] < goal_bias:  # the other tree's root
            qx = xs[0] if from_goal else xs[1]
            qy = ys[0] if from_goal else ys[1]
        else:
            qx, qy = _sample(u, it, cell_x, cell_y, med_x, med_y, share, x0, y0, span_x, span_y)
        k = n
        if from_goal:
            m = _extend(geo, xs, ys, parent, cost, first_child, next_sib, head_b, link, box_b,
                        k, qx, qy, step, shrink, gamma, near_buf, key_buf)
        else:
            m = _extend(geo, xs, ys, parent, cost, first_child, next_sib, head_a, link, box_a,
                        k, qx, qy, step, shrink, gamma, near_buf, key_buf)
        if m < 0:
            continue
        n += 1
        # -- join the other tree's nearest node (within one step, a feasible segment)
        if from_goal:
            j, d2, visits = _nearest(xs, ys, head_a, link, box_a, xs[k], ys[k], step)
        else:
            j, d2, visits = _nearest(xs, ys, head_b, link, box_b, xs[k], ys[k], step)
        charge(geo, T_NODES, visits)
        if d2 <= step2 and (d2 == 0.0 or segment_feasible(geo, xs[k], ys[k], xs[j], ys[j])):
            state[12] = j if from_goal else k
            state[13] = k if from_goal else j
            state[0] = n
            state[1] = it + 1
            return state[12]
        _rewire(geo, xs, ys, parent, cost, first_child, next_sib, k, m, near_buf, stack_buf)
    state[0] = n
    state[1] = i1
    return -1


@njit(cache=True)
def _extract_bi(xy, parent, ka, kb):
    """The path root_a..ka then kb..root_b of a joined bidirectional run (one copy of a shared point)."""
    da = 0
    c = ka
    while c >= 0:
        da += 1
        c = parent[c]
    db = 0
    c = kb
    while c >= 0:
        db += 1
        c = parent[c]
    same = xy[ka, 0] == xy[kb, 0] and xy[ka, 1] == xy[kb, 1]
    if same:
        kb = parent[kb]
        db -= 1
    out = np.empty((da + db, 2))
    c = ka
    for i in range(da - 1, -1, -1):
        out[i, 0] = xy[c, 0]
        out[i, 1] = xy[c, 1]
        c = parent[c]
    c = kb
    for i in range(da, da + db):
        out[i, 0] = xy[c, 0]
        out[i, 1] = xy[c, 1]
        c = parent[c]
    return out


@njit(cache=True)
def _extract(xy, parent, leaf, gx, gy):
    """The tree path root..leaf, with the goal appended unless the leaf lies on it."""
    depth = 0
    c = leaf
    while c >= 0:
        depth += 1
        c = parent[c]
    on_goal = xy[leaf, 0] == gx and xy[leaf, 1] == gy
    total = depth if on_goal else depth + 1
    out = np.empty((total, 2))
    c = leaf
    for i in range(depth - 1, -1, -1):
        out[i, 0] = xy[c, 0]
        out[i, 1] = xy[c, 1]
        c = parent[c]
    out[total - 1, 0] = gx
    out[total - 1, 1] = gy
    return out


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
        common = (cell_x, cell_y, med_x, med_y, float(self.rrt_medial_share), step, int(self.rrt_shrink),
                  float(self.rrt_goal_bias), gamma, near_buf, key_buf, stack_buf)
        box = (-0.5, -0.5, float(grid.width), float(grid.height))
        arrays = (problem.geometry.args, xs, ys, parent, cost, first_child, next_sib, *heads, link, state)
        if self.rrt_bidirectional:
            def kernel(i0: int, i1: int) -> int:
                return int(_grow_bi(*arrays, u, i0, i1, *box, *common))
        else:
            gx, gy = float(problem.goal[0]), float(problem.goal[1])

            def kernel(i0: int, i1: int) -> int:
                return int(_grow(*arrays, u, i0, i1, gx, gy, *box, *common))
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
