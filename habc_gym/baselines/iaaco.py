"""IAACO: an improved adaptive ant colony on the pixel grid, with angle guidance and adaptive
evaporation.

Re-implemented from the published description (the paper's ref. [25]); not the authors' code.

* **Grid.** Ants step between 8-neighbour pixel centres, and only along feasible segments. They
  keep to pixels clear by ``min_clearance`` plus half a pixel diagonal (every step between two
  such pixels is feasible: clearance is 1-Lipschitz); the steps out of the start's pixel and into
  the goal's are checked exactly from the start and to the goal themselves
  (``Problem.path_clearances``). Where those pixels do not join start and goal (1 px doors), every
  pixel clear by ``min_clearance`` is allowed, the steps next to obstacles checked exactly, once
  per run. The straight segment start-goal is scored first.
* **Transition.** From pixel ``c`` an ant picks an unvisited neighbour ``n`` with probability
  ``tau(n)^alpha * eta(n)^beta``, ``eta = (g + eps)(t + eps) / (d(n, goal) + 1)``, where the angle
  guidance is ``g = (1 + cos(angle between the move and the direction to the goal)) / 2`` and
  ``t = (1 + cos(turn from the previous move)) / 2``. An ant with no unvisited neighbour steps back
  (the dead end stays visited), so every ant reaches the goal when the grid joins it.
* **Scoring.** Each ant's pixel path is simplified by a greedy line-of-sight pass (from each
  anchor, the farthest following pixel reached by an exactly checked segment that keeps the pixel
  path's ``mindis``, found by doubling then bisection) and scored by the objective: one
  evaluation per ant.
* **Pheromone.** Node pheromone, MAX-MIN bounded in ``[tau_min, tau_max]``. After each iteration
  ``tau = (1 - rho) tau``, then the iteration's best ant and the best-so-far ant deposit
  ``q * f_0 / f`` on their pixels (``f_0`` the first best ``f``). **Adaptive evaporation:** ``rho``
  grows by the factor ``rho_up`` (up to ``rho_max``) after each iteration that does not improve the
  best path, which fades stale trails and widens the search, and falls back to ``rho_min`` when it
  improves.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from habc_gym.baselines.encoding import HALF_DIAG, Peer, Search, score_path
from habc_gym.geometry.kernels import pixel_path_mindis, segment_clears
from habc_gym.params import Param
from habc_gym.problem import Problem

#: The uniforms drawn for an ant's walk at first (see :meth:`IAACO._walk`).
FIRST_DRAW = 32_768

_DR = np.array([-1, -1, -1, 0, 0, 1, 1, 1], dtype=np.int64)
_DC = np.array([-1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)


@njit(cache=True)
def _ant(allowed, tau, dgoal, sr, sc, gr, gc, alpha, beta, eps, u, seen, stamp, pr, pc, dr, dc):
    """One ant's walk (see the module docstring); the path is ``pr[:n], pc[:n]`` for the returned
    ``n`` (0 when the ant failed within ``len(u)`` steps)."""
    top = 0
    pr[0] = sr
    pc[0] = sc
    seen[sr, sc] = stamp
    weights = np.empty(8)
    steps = 0
    while True:
        r = pr[top]
        c = pc[top]
        if r == gr and c == gc:
            return top + 1
        if steps >= u.shape[0]:
            return 0
        pdr = r - pr[top - 1] if top > 0 else 0
        pdc = c - pc[top - 1] if top > 0 else 0
        pn = math.sqrt(pdr * pdr + pdc * pdc)
        gdr = gr - r
        gdc = gc - c
        gn = math.sqrt(gdr * gdr + gdc * gdc)
        total = 0.0
        for d in range(8):
            nr = r + dr[d]
            nc = c + dc[d]
            weights[d] = 0.0
            if allowed[r, c, d] and seen[nr, nc] != stamp:
                ln = math.sqrt(dr[d] * dr[d] + dc[d] * dc[d])
                cg = (dr[d] * gdr + dc[d] * gdc) / (ln * gn) if gn > 0 else 1.0
                ct = (dr[d] * pdr + dc[d] * pdc) / (ln * pn) if pn > 0 else 1.0
                eta = ((1.0 + cg) * 0.5 + eps) * ((1.0 + ct) * 0.5 + eps) / (dgoal[nr, nc] + 1.0)
                weights[d] = tau[nr, nc] ** alpha * eta ** beta
                total += weights[d]
        steps += 1
        if total <= 0.0:
            top -= 1
            if top < 0:
                return 0
            continue
        x = u[steps - 1] * total
        pick = -1
        for d in range(8):
            if weights[d] > 0.0:
                pick = d
                x -= weights[d]
                if x <= 0.0:
                    break
        top += 1
        pr[top] = r + dr[pick]
        pc[top] = c + dc[pick]
        seen[pr[top], pc[top]] = stamp


@njit(cache=True)
def _joined(allowed, sr, sc, gr, gc, dr, dc):
    """Whether the allowed steps join pixel (sr, sc) to (gr, gc) (breadth-first search)."""
    h, w = allowed.shape[0], allowed.shape[1]
    seen = np.zeros((h, w), dtype=np.bool_)
    queue = np.empty(h * w, dtype=np.int64)
    queue[0] = sr * w + sc
    seen[sr, sc] = True
    head, tail = 0, 1
    while head < tail:
        r, c = queue[head] // w, queue[head] % w
        head += 1
        if r == gr and c == gc:
            return True
        for d in range(8):
            nr, nc = r + dr[d], c + dc[d]
            if allowed[r, c, d] and not seen[nr, nc]:
                seen[nr, nc] = True
                queue[tail] = nr * w + nc
                tail += 1
    return False


@njit(cache=True)
def _simplify(geo, pts):
    """The indices of ``pts`` that :func:`simplify` keeps (see there); empty when ``pts`` is
    infeasible."""
    need = pixel_path_mindis(geo, pts)
    n = pts.shape[0]
    keep = np.empty(n, dtype=np.int64)
    if need < 0.0:
        return keep[:0]
    keep[0] = 0
    m = 1
    i = 0
    while i < n - 1:
        lo, step, hi = i + 1, 1, -1
        ax, ay = pts[i, 0], pts[i, 1]
        while lo < n - 1:  # doubling: lo is reachable from i; look for an unreachable hi
            j = min(lo + step, n - 1)
            if not segment_clears(geo, ax, ay, pts[j, 0], pts[j, 1], need):
                hi = j
                break
            lo, step = j, 2 * step
        if hi >= 0:
            while hi - lo > 1:  # bisection between a reachable lo and an unreachable hi
                mid = (lo + hi) // 2
                if segment_clears(geo, ax, ay, pts[mid, 0], pts[mid, 1], need):
                    lo = mid
                else:
                    hi = mid
        keep[m] = lo
        m += 1
        i = lo
    return keep[:m]


def simplify(problem: Problem, pts: np.ndarray) -> np.ndarray | None:
    """Greedy line-of-sight simplification of an ant's polyline that keeps its ``mindis`` (see the
    module docstring); None when the polyline itself is infeasible.

    From each anchor, the farthest following point reached by a segment that clears the
    polyline's exact ``mindis`` (doubling, then bisection), found by verdict-only checks
    (:func:`~habc_gym.geometry.kernels.segment_clears`) in one compiled loop."""
    pts = np.ascontiguousarray(pts, dtype=np.float64)
    keep = _simplify(problem.geometry.args, pts)
    return pts[keep] if len(keep) else None


class IAACO(Peer):
    """IAACO with its settings (keyword arguments; the defaults are the run's)."""

    algorithm = "IAACO"
    params = (
        Param("ants", 1, 1000, 10, integer=True, doc="ants per iteration"),
        Param("alpha", 0.0, 10.0, 1.0, doc="pheromone exponent"),
        Param("beta", 0.0, 20.0, 4.0, doc="heuristic exponent"),
        Param("eps", 0.0, 1.0, 0.05, doc="floor of the angle factors"),
        Param("rho_min", 0.0, 1.0, 0.05, doc="evaporation after an improving iteration"),
        Param("rho_max", 0.0, 1.0, 0.5, doc="largest evaporation"),
        Param("rho_up", 1.0, 10.0, 1.2, doc="evaporation growth per stalled iteration"),
        Param("q", 0.0, 100.0, 1.0, doc="deposit scale"),
        Param("tau_min", 0.0, 1.0, 0.05, doc="pheromone floor"),
        Param("tau_max", 1.0, 1000.0, 20.0, doc="pheromone ceiling"),
        Param("max_steps", 1, 100_000_000, 2_000_000, integer=True, doc="longest walk of one ant (steps)"),
    )

    def _moves(self, problem: Problem) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
        """``allowed[row, col, d]``: the feasible steps the ants may take (see the module docstring)."""
        s, g = problem.cell(problem.start), problem.cell(problem.goal)
        clearance = problem.field.map_clearance
        r = problem.min_clearance
        h, w = clearance.shape
        pad = np.full((h + 2, w + 2), -1.0)
        pad[1:-1, 1:-1] = clearance
        for margin in (HALF_DIAG, 0.0):
            allowed = np.zeros((h, w, 8), dtype=bool)
            todo = []
            for d in range(8):
                dr, dc = int(_DR[d]), int(_DC[d])
                low = np.minimum(clearance, pad[1 + dr:h + 1 + dr, 1 + dc:w + 1 + dc])
                allowed[:, :, d] = low >= r + max(margin, 0.5 * math.hypot(dr, dc)) + 1e-9
                check = (low >= r + margin) & ~allowed[:, :, d]
                for row, col in (s, g):  # steps out of and into the endpoints' pixels
                    check[row, col] = True
                    if 0 <= row - dr < h and 0 <= col - dc < w:
                        check[row - dr, col - dc] = True
                rows, cols = np.nonzero(check & (pad[1 + dr:h + 1 + dr, 1 + dc:w + 1 + dc] >= 0))
                todo.append(np.column_stack([rows, cols, np.full_like(rows, d)]))
            moves = np.vstack(todo)
            if len(moves):  # one exact check of all of them: a polyline a0 b0 a1 b1 ..., row-major
                moves = moves[np.lexsort((moves[:, 2], moves[:, 1], moves[:, 0]))]
                a = moves[:, [1, 0]].astype(np.float64)
                b = a + np.column_stack([_DC[moves[:, 2]], _DR[moves[:, 2]]])
                a[(moves[:, 0] == s[0]) & (moves[:, 1] == s[1])] = problem.start  # the path starts at S
                b[(b[:, 1] == g[0]) & (b[:, 0] == g[1])] = problem.goal  # and ends at T
                chain = np.empty((2 * len(moves), 2))
                chain[0::2], chain[1::2] = a, b
                ok = problem.path_clearances(chain)[0::2] >= 0.0
                allowed[moves[:, 0], moves[:, 1], moves[:, 2]] = ok
            if _joined(allowed, s[0], s[1], g[0], g[1], _DR, _DC):
                break
        return allowed, s, g

    def _walk(self, rng: np.random.Generator, walk: int, allowed, tau, dgoal, sr, sc, gr, gc, seen, stamp,
              pr, pc) -> int:
        """One ant (:func:`_ant`) on ``walk`` uniforms of ``rng``. Most ants need a small part of
        them, so the first :data:`FIRST_DRAW` are drawn and the generator is advanced past the
        rest; an ant that runs out of them walks again on the whole draw (from the same state, so
        its first steps are the same). Either way the ant and the generator end as with one draw
        of ``walk`` numbers."""
        if walk <= FIRST_DRAW:
            u = rng.random(walk)
            return _ant(allowed, tau, dgoal, sr, sc, gr, gc, self.alpha, self.beta, self.eps, u, seen, stamp,
                        pr, pc, _DR, _DC)
        state = rng.bit_generator.state
        u = rng.random(FIRST_DRAW)
        n = _ant(allowed, tau, dgoal, sr, sc, gr, gc, self.alpha, self.beta, self.eps, u, seen, stamp,
                 pr, pc, _DR, _DC)
        if n > 0:
            rng.bit_generator.advance(walk - FIRST_DRAW)  # one uniform double is one 64-bit draw
            return n
        rng.bit_generator.state = state
        u = rng.random(walk)
        return _ant(allowed, tau, dgoal, sr, sc, gr, gc, self.alpha, self.beta, self.eps, u, seen, stamp + 1,
                    pr, pc, _DR, _DC)

    def _run(self, problem: Problem, search: Search, rng: np.random.Generator) -> dict[str, Any]:
        problem.require_reachable()
        allowed, (sr, sc), (gr, gc) = self._moves(problem)
        h, w = allowed.shape[:2]
        rows, cols = np.mgrid[0:h, 0:w]
        dgoal = np.hypot(rows - gr, cols - gc)
        tau = np.ones((h, w))
        seen = np.zeros((h, w), dtype=np.int64)
        pr = np.empty(h * w, dtype=np.int64)
        pc = np.empty(h * w, dtype=np.int64)
        rho = self.rho_min
        f0 = None
        best_cells: tuple[np.ndarray, np.ndarray] | None = None
        stamp = 0
        search.evaluations += 1  # the straight segment first, as RRT* tries it
        search.offer_individual(score_path(problem, np.array([problem.start, problem.goal])))
        search.end_init()
        walk = min(self.max_steps, 2 * h * w + 16)
        while not search.spent():
            it_best, it_cells = math.inf, None
            for _ in range(self.ants):
                stamp += 1
                n = self._walk(rng, walk, allowed, tau, dgoal, sr, sc, gr, gc, seen, stamp, pr, pc)
                stamp += 1
                search.evaluations += 1
                if n == 0:
                    search.count("ant.failed")
                    continue
                pts = np.column_stack((pc[:n], pr[:n])).astype(np.float64)
                pts[0], pts[-1] = problem.start, problem.goal
                path = simplify(problem, pts)
                ind = None if path is None else score_path(problem, path)
                if ind is None:
                    search.count("ant.infeasible")
                    continue
                if ind.objective < it_best:
                    it_best, it_cells = ind.objective, (pr[:n].copy(), pc[:n].copy())
                if search.offer_individual(ind):
                    best_cells = (pr[:n].copy(), pc[:n].copy())
                    search.count("improved")
            improved = best_cells is not None and it_cells is not None and it_best <= search.best_f
            rho = self.rho_min if improved else min(self.rho_max, rho * self.rho_up)
            tau *= 1.0 - rho
            if it_cells is not None:
                f0 = f0 or it_best
                tau[it_cells] += self.q * f0 / it_best
            if best_cells is not None and f0 is not None:
                tau[best_cells] += self.q * f0 / search.best_f
            np.clip(tau, self.tau_min, self.tau_max, out=tau)
            search.end_generation()
        return {}
