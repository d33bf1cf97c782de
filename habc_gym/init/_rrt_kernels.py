"""The numba kernels of RRT* (:mod:`habc_gym.init.rrt_star`): the nearest-node search over the
tree's bucket grid, the extend and rewire steps, the sampling, the growth loop (one tree or two)
and the path extraction. A tree lives in preallocated arrays that the caller builds (see
:meth:`habc_gym.init.rrt_star.RRTStar.grow`); the kernels only fill them, so a run is
deterministic given its block of uniforms.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from habc_gym.geometry.kernels import T_NODES, charge, min_clearance, segment_feasible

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
def _grow(geo, xs, ys, parent, cost, first_child, next_sib, head_a, head_b, link, state,
          u, i0, i1, gx, gy, x0, y0, span_x, span_y, cell_x, cell_y, med_x, med_y, share, step, shrink, goal_bias,
          gamma, near_buf, key_buf, stack_buf, bidirectional):
    """Grow the tree for iterations ``i0 .. i1 - 1``; return the goal leaf, -1 or -2.

    One tree (``bidirectional`` False): the tree from the start (root node 0, bucket grid
    ``head_a``; ``head_b`` is not used) grows until a new node's segment to the goal ``(gx, gy)``,
    at most one step long, is feasible; ``goal_bias`` samples the goal.

    Two trees (bidirectional RRT*): a tree from the start (root node 0, ``head_a``) and one from
    the goal (root node 1 at ``(gx, gy)``, ``head_b``) take turns to extend (even iterations the
    start's); after each extension the new node tries to join the other tree's nearest node
    within one step. ``goal_bias`` samples the other tree's root.

    The trees live in preallocated arrays; ``state`` holds the node count, the iterations
    consumed, the start tree's bucket box and size (``[2:7]``, see :func:`_extend`) and, with two
    trees, the goal tree's (``[7:12]``) and once joined the two nodes of the bridge (``[12]`` in
    the start tree, ``[13]`` in the goal tree). A call continues where the previous one stopped,
    so a run may be split into chunks without changing it.

    Returns:
        One tree: the index of the node whose segment to the goal is feasible (it may be a node
        placed exactly on the goal). Two trees: the bridge's node in the start tree. ``-1`` when
        no connection was made in these iterations, ``-2`` when the node arrays are full.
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
        from_goal = bidirectional and it % 2 == 1
        if u[it, 2] < goal_bias:  # goal-biased sampling: the goal, or the other tree's root
            qx = xs[0] if from_goal else gx
            qy = ys[0] if from_goal else gy
        else:
            qx, qy = _sample(u, it, cell_x, cell_y, med_x, med_y, share, x0, y0, span_x, span_y)
        k = n
        m = _extend(geo, xs, ys, parent, cost, first_child, next_sib, head_b if from_goal else head_a, link,
                    box_b if from_goal else box_a, k, qx, qy, step, shrink, gamma, near_buf, key_buf)
        if m < 0:
            continue
        n += 1
        # -- a connection ends the run (rewiring cannot change the tree paths to k)
        if bidirectional:
            # the other tree's nearest node, within one step by a feasible segment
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
        else:
            # the goal, within one step by a feasible segment
            ex = gx - xs[k]
            ey = gy - ys[k]
            if (ex == 0.0 and ey == 0.0) or (ex * ex + ey * ey <= step2
                                             and segment_feasible(geo, xs[k], ys[k], gx, gy)):
                state[0] = n
                state[1] = it + 1
                return k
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
