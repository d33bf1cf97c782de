"""The four ablations of the paper's Sections 5.4-5.6: one phase of HABC-GA swapped for another.

Each is a :class:`~habc_gym.phases.base.Phase` given to :class:`~habc_gym.planner.HABCGA`
through its ``employed=``, ``onlooker=`` or ``scout=`` argument
(:func:`habc_gym.algorithms.ablation_phases` wires them for the experiments); the rest of the
planner is unchanged. The phases read no planner configuration: their own knobs are declared
``params``, and what they share with the planner (RRT*'s step) is handed to their constructors.
Every operator here keeps paths feasible: a candidate whose new segments are not exactly feasible
(``Problem.segment_check``) is dropped, never returned. As in HABC-GA, one evaluation is one new
feasible path scored.

* ``HABC-GA_NG`` (:class:`ABCNeighbourEmployed`): the original ABC employed bee. For each path
  ``x_i`` a random other path ``x_k`` and a random inner waypoint ``x_ij``;
  ``v_ij = x_ij + phi (x_ij - x_kj)``, ``phi ~ U(-1, 1)``, where ``x_kj`` is the point of ``x_k``
  at the same fraction of its length as ``x_ij`` is of ``x_i``'s (paths have different vertex
  counts, so "dimension j" is matched by arc length). Greedy selection: ``v`` replaces ``x_i`` when
  feasible and of lower ``f``.
* ``HABC-GA_WO`` (:class:`StandardGAEmployed`): a standard GA (the paper's ref. [39] is not
  available). Parents by binary tournament; with probability ``p_c`` one-point crossover at a
  common index ``c`` (``1 <= c <= min(n1, n2) - 2``): ``p1[:c+1] + p2[c+1:]`` and
  ``p2[:c+1] + p1[c+1:]``, a child kept only when its junction segment is feasible (else the parent
  is copied); each child with probability ``p_m`` gets a random single-point mutation
  (:class:`RandomPointMutation`); the next population is the best path (elitism) plus binary
  tournaments over parents and children.
* ``HABC-GA_NB`` (:class:`RandomMutationOnlooker`): the onlooker applies one random single-point
  mutation to each path and keeps it when ``f`` improves (the same acceptance as the
  objective-guided strategy, so only the operator differs).
* ``HABC-GA_ND`` (:class:`RandomRestartScout`): every path whose stagnation counter exceeds
  ``stag_max`` is replaced by one randomly generated path, with no mutation of the top half and
  no best-of-5. "Randomly generated" is read as the paper's scout of the original ABC reads it, a
  solution drawn at random from the whole search space, made feasible: a *loop-erased random
  walk* from start to goal on the problem's medial-axis roadmap (:mod:`habc_gym.init.roadmap`,
  every edge an exactly checked segment), a uniformly random simple path of that graph rather
  than a shortest or RRT* one. Where the roadmap does not join start and goal, or the walk has not
  reached the goal after ``max_steps`` steps, the path is kept as it was (its counter reset).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from habc_gym.individual import Individual
from habc_gym.init import RoadmapRestart, RRTStar
from habc_gym.operators.base import Mutation, Operator
from habc_gym.params import Param
from habc_gym.phases.base import Phase, PhaseContext
from habc_gym.phases.employed import GeneticEmployed
from habc_gym.phases.scout import DualRestartScout
from habc_gym.problem import Problem


def move_point(problem: Problem, z: Individual, k: int, point: np.ndarray) -> Individual | None:
    """``z`` with inner node ``k`` moved to ``point``, scored, or None when a new segment is infeasible."""
    pts = z.points
    c1 = problem.segment_check(pts[k - 1], point)
    if c1 < 0.0:
        return None
    c2 = problem.segment_check(point, pts[k + 1])
    if c2 < 0.0:
        return None
    points = pts.copy()
    points[k] = point
    clear = z.clear.copy()
    clear[k - 1], clear[k] = c1, c2
    return Individual.build(problem, points, clear).inherit(z)


def point_at_fraction(points: np.ndarray, t: float) -> np.ndarray:
    """The point at fraction ``t`` of a polyline's length."""
    seg = np.hypot(*np.diff(points, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = t * cum[-1]
    i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg) - 1)
    u = 0.0 if seg[i] == 0 else (s - cum[i]) / seg[i]
    return points[i] + u * (points[i + 1] - points[i])


class RandomPointMutation(Operator):
    """Traditional single-point mutation: a random inner node is replaced by a point drawn
    uniformly in the square of half-side ``radius * max(width, height)`` around it (clipped to the
    map); kept when both new segments are feasible. Returns ``(path, evaluations)``.

    A :class:`~habc_gym.operators.base.Mutation`; ``radius`` is its one setting (not a planner
    knob: only the ablations use it)."""

    name = "random_point_mutation"
    params = (Param("radius", 0.0, 1.0, 0.05, open_low=True,
                    doc="half-side of the square a moved node is drawn from, as a share of the larger map side"),)
    radius: float

    def __call__(self, problem: Problem, z: Individual, rng: np.random.Generator) -> tuple[Individual, int]:
        if len(z.points) < 3:
            return z, 0
        k = int(rng.integers(1, len(z.points) - 1))
        half = self.radius * max(problem.grid.width, problem.grid.height)
        p = z.points[k] + rng.uniform(-half, half, 2)
        p = np.clip(p, 0.0, [problem.grid.width - 1.0, problem.grid.height - 1.0])
        new = move_point(problem, z, k, p)
        return (z, 0) if new is None else (new, 1)


class ABCNeighbourEmployed(Phase):
    """The original ABC employed-bee search (``HABC-GA_NG``; see the module docstring)."""

    name = "abc_employed"

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        rng, problem = ctx.rng, ctx.problem
        out = list(pop)
        for i, xi in enumerate(pop):
            k = int(rng.integers(len(pop) - 1))
            k += k >= i
            if len(xi.points) < 3:
                continue
            j = int(rng.integers(1, len(xi.points) - 1))
            phi = float(rng.uniform(-1.0, 1.0))
            seg = np.hypot(*np.diff(xi.points, axis=0).T)
            t = float(seg[:j].sum() / seg.sum())
            xkj = point_at_fraction(pop[k].points, t)
            v = xi.points[j] + phi * (xi.points[j] - xkj)
            v = np.clip(v, 0.0, [problem.grid.width - 1.0, problem.grid.height - 1.0])
            new = move_point(problem, xi, j, v)
            ctx.evaluations += new is not None
            better = new is not None and new.objective < xi.objective
            ctx.record("abc_neighbour", better)
            if better:
                out[i] = new
        return out


class StandardGAEmployed(Phase):
    """A standard GA as the employed phase (``HABC-GA_WO``; see the module docstring)."""

    name = "standard_ga_employed"
    params = GeneticEmployed.params[:2]  # p_c, p_m

    p_c: float
    p_m: float

    def __init__(self, mutation: Mutation | None = None, tournament: int = 2, **settings: object) -> None:
        self.configure(settings)
        self.mutation = mutation or RandomPointMutation()
        self.tournament = tournament

    def _pick(self, pop: list[Individual], rng: np.random.Generator) -> Individual:
        idx = rng.integers(len(pop), size=self.tournament)
        return min((pop[int(i)] for i in idx), key=lambda ind: ind.objective)

    @staticmethod
    def _cross(problem: Problem, a: Individual, b: Individual, c: int) -> Individual | None:
        link = problem.segment_check(a.points[c], b.points[c + 1])
        if link < 0.0:
            return None
        points = np.concatenate([a.points[:c + 1], b.points[c + 1:]])
        clear = np.concatenate([a.clear[:c], [link], b.clear[c + 1:]])
        return Individual.build(problem, points, clear).inherit(a)

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        rng, problem = ctx.rng, ctx.problem
        p_c, p_m = self.p_c, self.p_m
        children: list[Individual] = []
        while len(children) < len(pop):
            a, b = self._pick(pop, rng), self._pick(pop, rng)
            pair = [a, b]
            top = min(len(a.points), len(b.points)) - 2
            if rng.random() < p_c and top >= 1:
                c = int(rng.integers(1, top + 1))
                for n, (x, y) in enumerate(((a, b), (b, a))):
                    child = self._cross(problem, x, y, c)
                    ctx.evaluations += child is not None
                    ctx.record("crossover", child is not None)
                    if child is not None:
                        pair[n] = child
            for child in pair:
                if rng.random() < p_m:
                    new, evals = self.mutation(problem, child, rng)
                    ctx.evaluations += evals
                    ctx.record("mutation", new is not child)
                    child = new
                children.append(child)
        pool = pop + children[:len(pop)]
        best = min(pool, key=lambda ind: ind.objective)
        return [best.copy()] + [self._pick(pool, rng).copy() for _ in range(ctx.pop_size - 1)]


class RandomMutationOnlooker(Phase):
    """The onlooker phase as one random mutation per path, kept when ``f`` improves (``HABC-GA_NB``)."""

    name = "random_mutation_onlooker"

    def __init__(self, mutation: Mutation | None = None) -> None:
        self.mutation = mutation or RandomPointMutation()

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        out: list[Individual] = []
        for ind in pop:
            new, evals = self.mutation(ctx.problem, ind, ctx.rng)
            ctx.evaluations += evals
            better = new is not ind and new.objective < ind.objective
            ctx.record("onlooker", better)
            out.append(new if better else ind)
        return out


@njit(cache=True)
def _walk(indptr, target, nxt, v, goal, u):
    """Random-walk steps from node ``v`` (one uniform each), recording in ``nxt`` the successor of
    every node at its last exit; returns the node reached (``goal`` when it got there)."""
    for s in range(u.shape[0]):
        if v == goal:
            return v
        deg = indptr[v + 1] - indptr[v]
        w = target[indptr[v] + min(int(u[s] * deg), deg - 1)]
        nxt[v] = w
        v = w
    return v


class RandomRestartScout(Phase):
    """Replace every stagnant path by one random path (``HABC-GA_ND``; see the module docstring)."""

    name = "random_restart_scout"
    params = DualRestartScout.params[:1]  # stag_max

    stag_max: int

    def __init__(self, rrt: RRTStar | None = None, max_steps: int = 2_000_000, chunk: int = 65_536,
                 **settings: object) -> None:
        self.configure(settings)
        self.roadmaps = RoadmapRestart(rrt or RRTStar())
        self.max_steps = max_steps
        self.chunk = chunk
        self._graph: tuple[object, tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None

    def _csr(self, problem: Problem) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        roadmap = self.roadmaps.roadmap(problem)
        if not roadmap.connected:
            return None
        if self._graph is None or self._graph[0] is not roadmap:
            e = roadmap.edges
            tails = np.concatenate([e[:, 0], e[:, 1]])
            order = np.argsort(tails, kind="stable")
            target = np.concatenate([e[:, 1], e[:, 0]])[order].astype(np.int64)
            indptr = np.searchsorted(tails[order], np.arange(len(roadmap.xy) + 1)).astype(np.int64)
            self._graph = (roadmap, (indptr, target, roadmap.xy))
        return self._graph[1]

    def random_path(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        """A loop-erased random walk from start (node 0) to goal (node 1) on the roadmap, or None."""
        graph = self._csr(problem)
        if graph is None:
            return None
        indptr, target, xy = graph
        nxt = np.full(len(xy), -1, dtype=np.int64)
        v, steps = 0, 0
        while v != 1 and steps < self.max_steps:
            n = min(self.chunk, self.max_steps - steps)
            v = int(_walk(indptr, target, nxt, v, 1, rng.random(n)))
            steps += n
        if v != 1:
            return None
        chain = [0]
        while chain[-1] != 1:
            chain.append(int(nxt[chain[-1]]))
        path = xy[chain].copy()
        path[0], path[-1] = problem.start, problem.goal
        return path

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        stag_max = self.stag_max
        out = list(pop)
        for i, ind in enumerate(pop):
            if ind.stagnation <= stag_max:
                continue
            path = self.random_path(ctx.problem, ctx.rng)
            new = ind.copy() if path is None else Individual.build(ctx.problem, path)
            ctx.evaluations += path is not None
            ctx.record("restart", path is not None)
            new.stagnation = 0
            new.reference = new.objective
            out[i] = new
        return out


#: The ablations' names and the phase each replaces.
ABLATIONS = {
    "HABC-GA_NG": "the original ABC neighbour search as the employed phase",
    "HABC-GA_WO": "a standard GA (one-point crossover, random single-point mutation, tournament) as the employed phase",
    "HABC-GA_NB": "a random mutation as the onlooker phase",
    "HABC-GA_ND": "stagnant paths replaced by random paths (loop-erased random walks) in the scout phase",
}


__all__ = ["ABLATIONS", "ABCNeighbourEmployed", "RandomMutationOnlooker", "RandomPointMutation",
           "RandomRestartScout", "StandardGAEmployed"]
