"""What every peer shares: the budget and history bookkeeping, and the continuous peers' encoding.

**Bookkeeping** (:class:`Search`). One *generation* is one iteration of an algorithm's main loop;
one *evaluation* is one candidate path scored by the objective (feasible or not), the way
HABC-GA counts them (every new path it builds and scores is one). ``seconds`` is wall time since
the run began, initialisation included. The budget is checked between generations, as HABC-GA's
is, so the last generation may overrun an evaluation budget by one generation's evaluations.
``history`` gets one entry after every generation once a feasible path is known (the best ``f``
so far with the generations, evaluations and seconds spent by then), like HABC-GA's. Only
feasible paths are ever reported: a run that found none raises :class:`NoFeasiblePath`.

**The waypoint encoding** (:class:`WaypointEncoding`) of the continuous peers (PSO-MFB, PSO-SA,
IMOABC, SPSFA): a solution is ``K`` free waypoints ``(K, 2)`` between the fixed start and goal;
the path is ``[S, w_1, ..., w_K, T]``. Waypoints are clipped to the map and *repaired*: one lying
where no feasible point can be (a pixel whose centre is closer than ``min_clearance`` to an
obstacle, plus half a pixel diagonal) moves to the centre of the nearest pixel that is clear by
that margin. Segments are *penalised*: an infeasible path scores ``PENALTY + violation``
(``violation`` = infeasible segments + the waypoints' clearance deficits in units of
``min_clearance``), so every feasible path beats every infeasible one and among infeasible paths
the less violating wins (Deb's feasibility rules as one number). A feasible path scores its
``f`` (Problem's objective, per-segment exact clearances).

**Initialisation** (:func:`initial_solutions`). A random set of ``K`` waypoints almost never gives
a feasible path on these maps (corridors, doors), so the continuous peers start, as HABC-GA does,
from RRT* paths of the project's RRT* (the paper preset's settings), each shortened by the
onlooker phase's line-of-sight shortcut (which keeps the path's ``mindis``) so that it fits in
``K`` waypoints, then subdivided (the longest segment split at its midpoint, repeatedly) to exactly
``K`` inner points. ``K`` is ``max(k_min, the largest number of inner points among the shortened
initial paths)``, fixed for the run. Subdividing a feasible polyline keeps it feasible, so every
peer's initial population is feasible, and the run's comparison with HABC-GA is about the search
that follows, not about who finds a first path. The initial RRT* escalates its per-run
iterations after each failed run as HABC-GA's initialisation does, and later RRT* runs of the
peer (IMOABC's scouts, :meth:`WaypointEncoding.fresh`) keep the level it reached, as HABC-GA's
scout restarts do.
"""

from __future__ import annotations

import math
import time
from functools import cached_property
from typing import Any, ClassVar

import numpy as np
from scipy import ndimage

from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig
from habc_gym.errors import InputError, NoFeasiblePath
from habc_gym.geometry.kernels import T_EVALS
from habc_gym.geometry.model import checks_of
from habc_gym.individual import Individual
from habc_gym.init import RRTStar, grow_population
from habc_gym.operators.metric import LengthShortcut
from habc_gym.params import Param
from habc_gym.problem import Problem
from habc_gym.result import PlanResult

#: Score offset of an infeasible path: above any feasible path's ``f``.
PENALTY = 1.0e6
#: The continuous peers' setting of the encoding: the fewest waypoints ``K`` may have.
K_MIN = Param("k_min", 1, 200, 6, integer=True, doc="fewest waypoints of the encoding")
#: Half a pixel diagonal: a point within it of a pixel centre whose clearance is ``>= r + HALF_DIAG``
#: has clearance ``>= r`` (clearance is 1-Lipschitz).
HALF_DIAG = math.sqrt(0.5) + 1e-9


class Peer:
    """Base of the peers: a name and declared settings (:class:`~habc_gym.operators.base.Param`,
    with bounds), given as keyword arguments and validated; ``run(problem, budget, seed)``.

    A peer implements :meth:`_run`, the search itself; :meth:`run` gives it the run's bookkeeping
    and its one random generator, and builds the result.
    """

    algorithm: ClassVar[str] = "peer"
    params: ClassVar[tuple[Param, ...]] = ()

    def __init__(self, **values: float) -> None:
        known = {p.name: p for p in self.params}
        for name in values:
            if name not in known:
                raise InputError(f"{self.algorithm} setting {name!r}: expected one of {', '.join(known)}")
        for p in self.params:
            setattr(self, p.name, p.validate(values.get(p.name, p.default)))

    def settings(self) -> dict[str, Any]:
        """The settings in force (recorded in the result)."""
        return {p.name: getattr(self, p.name) for p in self.params}

    def run(self, problem: Problem, budget: Budget, seed: int | None) -> PlanResult:
        """One run on ``problem`` within ``budget``: every random draw from one generator seeded with
        ``seed``; the best feasible path found, with the settings in force.

        Raises:
            NoFeasiblePath: the run found no feasible path.
        """
        rng = np.random.default_rng(seed)
        search = Search(problem, budget, seed, self.algorithm)
        extra = self._run(problem, search, rng)
        return search.result(self.settings() | extra)

    def _run(self, problem: Problem, search: Search, rng: np.random.Generator) -> dict[str, Any]:  # pragma: no cover
        """The search: mark the end of its initialisation (:meth:`Search.end_init`), loop ``while not
        search.spent()`` ending each generation with :meth:`Search.end_generation`, and return what the
        result records besides the settings (``{}`` for nothing)."""
        raise NotImplementedError


class Search:
    """Budget, counters, best feasible path and history of one run of a peer.

    ``offer`` a feasible path (with its ``f``) whenever one is found; call :meth:`end_generation`
    after each iteration of the main loop; loop ``while not search.spent()``; finish with
    :meth:`result`.
    """

    def __init__(self, problem: Problem, budget: Budget, seed: int | None, algorithm: str) -> None:
        self.problem = problem
        self.budget = budget
        self.seed = seed
        self.algorithm = algorithm
        self.t0 = time.perf_counter()
        self._tally0 = problem.geometry.snapshot()
        self.generation = 0
        self.evaluations = 0
        self.best_points: np.ndarray | None = None
        self.best_f = math.inf
        self.history: list[dict[str, float]] = []
        self.counters: dict[str, int] = {}
        self.init_seconds = 0.0

    @property
    def seconds(self) -> float:
        """Wall time since the run began (s)."""
        return time.perf_counter() - self.t0

    @property
    def checks(self) -> int:
        """The run's cost in checks (:class:`~habc_gym.budget.Budget`): what the problem's geometry
        counted since the run began, plus the evaluations at their weight, as HABC-GA counts."""
        spent = self.problem.geometry.tally - self._tally0
        spent[T_EVALS] += self.evaluations
        return checks_of(spent)

    def spent(self) -> bool:
        """True when no further generation should run."""
        return self.budget.spent(self.generation, self.evaluations, self.seconds, self.checks)

    @property
    def fraction(self) -> float:
        """Fraction of the budget used, in [0, 1] (for schedules such as inertia or cooling)."""
        return self.budget.fraction(self.generation, self.evaluations, self.seconds, self.checks)

    def count(self, key: str, n: int = 1) -> None:
        """Add ``n`` to counter ``key`` (operator attempts, restarts ...)."""
        self.counters[key] = self.counters.get(key, 0) + n

    def offer(self, points: np.ndarray, f: float) -> bool:
        """Keep ``points`` (a feasible path scoring ``f``) if it is the best so far."""
        if f < self.best_f:
            self.best_f = float(f)
            self.best_points = np.array(points, dtype=np.float64)
            return True
        return False

    def offer_individual(self, ind: Individual | None) -> bool:
        """:meth:`offer` for a scored individual (None: nothing to offer)."""
        return ind is not None and self.offer(ind.points, ind.objective)

    def end_init(self) -> None:
        """Mark the end of initialisation (its time is ``init_seconds``); logs entry 0."""
        self.init_seconds = self.seconds
        self._log()

    def end_generation(self) -> None:
        """Count one generation and log the best so far."""
        self.generation += 1
        self._log()

    def _log(self) -> None:
        if self.best_points is not None:
            self.history.append({"generation": self.generation, "evaluations": self.evaluations,
                                 "checks": self.checks, "seconds": self.seconds, "objective": self.best_f})

    def result(self, settings: dict[str, Any] | None = None) -> PlanResult:
        """The best feasible path with its exact metrics; NoFeasiblePath when none was found."""
        p = self.problem
        if self.best_points is None:
            raise NoFeasiblePath(
                f"{self.algorithm} found no feasible path on {p.grid.source} from start ({p.start[0]:g}, "
                f"{p.start[1]:g}) to goal ({p.goal[0]:g}, {p.goal[1]:g}) within the budget {self.budget.to_dict()}")
        path = self.best_points
        exact = p.evaluate(path, exact=True)
        if exact is None:  # pragma: no cover - every offered path was checked
            raise AssertionError(f"{self.algorithm} offered an infeasible path")
        return PlanResult(
            start=(float(p.start[0]), float(p.start[1])), goal=(float(p.goal[0]), float(p.goal[1])),
            path=path, objective=exact.objective, length=exact.length, mindis=exact.mindis,
            smoothness=exact.smoothness, feasible=True, generations=self.generation,
            evaluations=self.evaluations, seconds=self.seconds, seed=self.seed, history=list(self.history),
            counters=dict(self.counters), settings=dict(settings or {}), budget=self.budget.to_dict(),
            map=p.grid.source, algorithm=self.algorithm, init_seconds=self.init_seconds, checks=self.checks)


def score_path(problem: Problem, path: np.ndarray) -> Individual | None:
    """The scored individual of a polyline, or None when it is infeasible (no evaluation counted)."""
    clear = problem.path_clearances(path)
    if len(clear) == 0 or (clear < 0).any():
        return None
    return Individual.build(problem, path, clear)


def paper_rrt() -> RRTStar:
    """The RRT* of the paper preset (the initialiser HABC-GA uses)."""
    c = PlannerConfig()
    return RRTStar(rrt_iterations=c.rrt_iterations, rrt_step=c.rrt_step, rrt_goal_bias=c.rrt_goal_bias,
                   rrt_time_cap=c.rrt_time_cap, rrt_bidirectional=c.rrt_bidirectional,
                   rrt_medial_share=c.rrt_medial_share)


def rrt_paths(problem: Problem, n: int, rng: np.random.Generator) -> tuple[list[np.ndarray], RRTStar]:
    """``n`` raw RRT* paths (the paper preset's RRT*, escalating as HABC-GA's initialisation does;
    NoFeasiblePath when it fails) and the RRT* configuration reached, which later RRT* runs keep
    (HABC-GA's scouts do the same)."""
    c = PlannerConfig()
    return grow_population(problem, paper_rrt(), n, rng, max_attempts=c.init_attempts,
                           max_iterations=c.rrt_max_iterations)


def shortened(problem: Problem, path: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """``path`` after the line-of-sight shortcut of the onlooker phase (keeps its ``mindis``)."""
    ind = Individual.build(problem, path)
    new, _ = LengthShortcut()(problem, ind, rng)
    return np.array(new.points)


def subdivide(path: np.ndarray, inner: int) -> np.ndarray:
    """Split the longest segment at its midpoint until the path has ``inner`` inner points
    (deterministic; ties to the first segment). A path with more inner points is returned as it is."""
    pts = [np.asarray(p, dtype=np.float64) for p in path]
    while len(pts) - 2 < inner:
        seg = [float(np.hypot(*(pts[i + 1] - pts[i]))) for i in range(len(pts) - 1)]
        i = int(np.argmax(seg))
        pts.insert(i + 1, 0.5 * (pts[i] + pts[i + 1]))
    return np.array(pts)


class WaypointEncoding:
    """``K`` waypoints between the start and the goal (see the module docstring).

    Args:
        problem: the problem.
        k: waypoints per solution.
        search: the run's bookkeeping (every :meth:`score` counts one evaluation there and
            offers feasible paths to it).
    """

    def __init__(self, problem: Problem, k: int, search: Search, rrt: RRTStar | None = None) -> None:
        self.problem = problem
        self.k = int(k)
        self.search = search
        self.rrt = paper_rrt() if rrt is None else rrt
        self.low = np.array([0.0, 0.0])
        self.high = np.array([problem.grid.width - 1.0, problem.grid.height - 1.0])
        self.span = self.high - self.low

    @cached_property
    def _free(self) -> tuple[np.ndarray, np.ndarray]:
        """Per pixel: whether it is clear by ``min_clearance + HALF_DIAG``; and the row/column of
        the nearest such pixel (a distance transform of the complement)."""
        clear = self.problem.field.map_clearance >= self.problem.min_clearance + HALF_DIAG
        if not clear.any():
            clear = self.problem.field.map_clearance >= self.problem.min_clearance
        _, (rows, cols) = ndimage.distance_transform_edt(~clear, return_indices=True)
        return clear, np.stack([cols, rows], axis=-1).astype(np.float64)

    def repair(self, x: np.ndarray) -> np.ndarray:
        """Clip waypoints ``(..., K, 2)`` to the map and move those in the obstacle margin to the
        nearest clear pixel centre (a new array)."""
        x = np.clip(x, self.low, self.high)
        clear, nearest = self._free
        col = np.floor(x[..., 0] + 0.5).astype(np.int64)
        row = np.floor(x[..., 1] + 0.5).astype(np.int64)
        bad = ~clear[row, col]
        if bad.any():
            x = x.copy()
            x[bad] = nearest[row[bad], col[bad]]
        return x

    def decode(self, x: np.ndarray) -> np.ndarray:
        """The path ``[S, w_1, ..., w_K, T]``."""
        return np.vstack([self.problem.start, x, self.problem.goal])

    def score(self, x: np.ndarray) -> tuple[float, Individual | None]:
        """``(score, individual)`` of waypoints ``x``: ``f`` and the scored path when feasible,
        else ``PENALTY + violation`` and None. One evaluation; a feasible path is offered."""
        self.search.evaluations += 1
        path = self.decode(x)
        clear = self.problem.path_clearances(path)
        if (clear >= 0).all():
            ind = Individual.build(self.problem, path, clear)
            self.search.offer(ind.points, ind.objective)
            return ind.objective, ind
        col = np.floor(x[:, 0] + 0.5).astype(np.int64)
        row = np.floor(x[:, 1] + 0.5).astype(np.int64)
        deficit = np.maximum(0.0, self.problem.min_clearance - self.problem.field.map_clearance[row, col])
        return PENALTY + float((clear < 0).sum()) + float(deficit.sum()) / self.problem.min_clearance, None

    def score_all(self, xs: np.ndarray) -> np.ndarray:
        """Scores of a population ``(n, K, 2)``."""
        return np.array([self.score(x)[0] for x in xs])

    def from_path(self, path: np.ndarray) -> np.ndarray | None:
        """The ``K`` waypoints of a feasible path with at most ``K`` inner points (subdivided), or None."""
        if len(path) - 2 > self.k:
            return None
        return subdivide(path, self.k)[1:-1].copy()

    def fresh(self, rng: np.random.Generator) -> np.ndarray | None:
        """One new solution: a run of :attr:`rrt` (the level the initial population's RRT* reached),
        shortened and subdivided to ``K`` (None if it does not fit in ``K`` waypoints or RRT*
        failed). Not counted: its :meth:`score` is."""
        path = self.rrt(self.problem, rng)
        if path is None:
            return None
        return self.from_path(shortened(self.problem, path, rng))


def initial_solutions(problem: Problem, search: Search, n: int, k_min: int,
                      rng: np.random.Generator
                      ) -> tuple[WaypointEncoding, np.ndarray, np.ndarray, list[Individual | None]]:
    """The encoding and ``n`` initial solutions ``(n, K, 2)`` with their scores and scored paths
    (see the module docstring; ``n`` evaluations). Raises NoFeasiblePath when RRT* finds no path."""
    raw, rrt = rrt_paths(problem, n, rng)
    paths = [shortened(problem, p, rng) for p in raw]
    k = max(int(k_min), max(len(p) - 2 for p in paths))
    enc = WaypointEncoding(problem, k, search, rrt)
    xs = np.array([enc.from_path(p) for p in paths])
    scored = [enc.score(x) for x in xs]
    return enc, xs, np.array([s for s, _ in scored]), [ind for _, ind in scored]


def pso_move(x: np.ndarray, v: np.ndarray, pbest: np.ndarray, gbest: np.ndarray, w: float, c1: float, c2: float,
             vmax: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The canonical PSO step of the two PSO peers, per coordinate:
    ``v = w v + c1 r1 (pbest - x) + c2 r2 (gbest - x)`` clipped to ``+-vmax``; ``x = x + v``.
    Returns the new ``(x, v)`` (not yet repaired)."""
    r1 = rng.random(x.shape)
    r2 = rng.random(x.shape)
    v = np.clip(w * v + c1 * r1 * (pbest - x) + c2 * r2 * (gbest - x), -vmax, vmax)
    return x + v, v
