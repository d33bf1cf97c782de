"""HABC-GA as a stepping object: one call of :meth:`HABCGA.step` is one generation.

Algorithm 1 of the paper: an RRT* initial population, then per generation the employed phase
(genetic augmented exploration), the onlooker phase (objective-guided optimisation) and the scout
phase (dual exploration restart). ``p_c``, ``p_m`` and ``stag_max`` may change before any
generation (:meth:`HABCGA.set_per_generation`), which is how the Gymnasium environment drives it.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from habc_gym.budget import (
    INIT_SHARE,
    JOIN_SHARE,
    POLISH_SHARE,
    RUN_GENERATIONS,
    SEARCH_SHARE,
    SIMPLIFY_SHARE,
    Budget,
    Clock,
    Deadline,
    affords,
    passed,
)
from habc_gym.config import PlannerConfig
from habc_gym.errors import InputError
from habc_gym.geometry.kernels import N_TALLY, T_EVALS
from habc_gym.geometry.model import checks_of
from habc_gym.individual import Individual
from habc_gym.init import RRTStar, Sources, grow_population
from habc_gym.init.coarse import LEVEL_CELLS, coarse_routes
from habc_gym.init.population import QUICK_CELLS
from habc_gym.operators.base import Crossover, Mutation, Refiner, Selection
from habc_gym.operators.metric import LengthShortcut, SafetyPush, SmoothnessCut
from habc_gym.operators.mutation import ObstacleAwareMutation
from habc_gym.operators.polish import BandPolish, PolishJob, polish_returned, route_score
from habc_gym.operators.simplify import reduce_vertices, simplify, thin
from habc_gym.params import Param
from habc_gym.phases import DualRestartScout, GeneticEmployed, ObjectiveGuidedOnlooker, Phase, PhaseContext
from habc_gym.problem import Problem
from habc_gym.result import PlanResult

#: On a map of a million cells or more whose corridors come first, the restart roadmap may take
#: this share of the time left before the seeds' deadline (:meth:`HABCGA._roadmap_in_time`).
ROADMAP_SHARE = 0.5


@dataclass
class Spent:
    """What one counted stretch of work cost apart from the run's search (the polish, the vertex
    reduction): filled in when its :meth:`CostMeter.apart` block ends."""

    checks: int = 0


class CostMeter:
    """A run's cost in checks (:class:`~habc_gym.budget.Budget`): the difference of the problem's
    geometry tally across the run's own work, so runs sharing a problem never see each other's
    checks.

    :meth:`counting` adds a stretch of work to the run's cost (initialisation, generations);
    :meth:`apart` measures one without adding it (the polish and the vertex reduction, reported
    in the result's ``polish``/``simplify`` records and its total ``checks``)."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem  # its geometry is read at each use: a fork of the planner shares the problem
        self.cost = np.zeros(N_TALLY, dtype=np.int64)
        self.checks = 0

    @contextmanager
    def counting(self) -> Iterator[None]:
        """Add what the problem's tally counts inside the block to the run's cost."""
        geometry = self.problem.geometry
        before = geometry.snapshot()
        try:
            yield
        finally:
            self.cost += geometry.tally - before
            self.checks = checks_of(self.cost)

    @contextmanager
    def apart(self) -> Iterator[Spent]:
        """Measure the block's checks on top of the run's cost, without adding them to it."""
        geometry = self.problem.geometry
        before = geometry.snapshot()
        spent = Spent()
        try:
            yield spent
        finally:
            spent.checks = checks_of(self.cost + geometry.tally - before) - self.checks

    def reaching(self, limit: float) -> Deadline:
        """A deadline (:data:`~habc_gym.budget.Deadline`) that passes once the run's checks (those
        counted so far and what the problem's tally counts from this call on) reach ``limit``:
        the same point of the work on every machine."""
        base, tally = self.cost.copy(), self.problem.geometry.tally
        start = tally.copy()
        return lambda: checks_of(base + tally - start) >= limit


class HABCGA:
    """The planner.

    Args:
        problem: what to solve.
        config: settings (the paper preset by default).
        budget: when :meth:`has_next` turns False (default :data:`~habc_gym.budget.RUN_GENERATIONS`).
        seed: seed of the planner's own generator; ignored when ``rng`` is given.
        rng: the generator every random draw comes from.
        sources: where new paths come from (:class:`~habc_gym.init.sources.Sources`; default
            built from ``config``, each source ending by the search's deadline under a seconds
            budget): RRT* runs, the roadmap, seed sources for the initial population and the
            scout's alternative restart source.
        crossover, mutation, selection: the employed phase's operators (and ``mutation`` the
            scout's too; default: the paper's, built from ``config``): any object with the call of
            its kind (:mod:`habc_gym.operators.base`), as pymoo's ``GA(crossover=...)``.
        refiners: the onlooker's length, safety and smoothness operators (default: the paper's).
        employed, onlooker, scout: phase objects, replaceable for ablations (they then bring
            their own operators).
        callback: called as ``callback(planner)`` by :meth:`run` after the initial population and
            after every generation (a progress display; it must not change the planner, and
            draws nothing from its generator, so results do not depend on it).
        started: the ``time.perf_counter()`` value a seconds budget counts from (default: now;
            :func:`habc_gym.plan` passes the time of its call, so that building the problem
            counts too). A seconds budget is the whole wall time to the result: initialisation,
            search and polish (:class:`~habc_gym.budget.Clock`).

    Attributes:
        population: the current paths (after the last generation).
        best: best path found so far (by the search's objective).
        best_route: with ``config.polish``, the path of lowest ``f`` less its smoothness term found
            so far (the polish's second candidate; None otherwise).
        generation, evaluations: counters; ``seconds`` is wall time spent in the planner (with a
            seconds budget: since ``started``).
        checks: the cost of the search so far in checks (:class:`~habc_gym.budget.Budget`): the
            difference of the problem's geometry tally across the planner's own work
            (initialisation, generations; the polish apart), every evaluation adding one
            ``T_EVALS``, so runs sharing a problem never see each other's checks.
        counters: cumulative attempts/successes per operator; ``last_stats`` the last generation's.
        history: best objective after each generation (entry 0: the initial population).
    """

    algorithm = "HABC-GA"

    def __init__(self, problem: Problem, config: PlannerConfig | None = None, budget: Budget | None = None, *,
                 seed: int | None = None, rng: np.random.Generator | None = None, sources: Sources | None = None,
                 crossover: Crossover | None = None, mutation: Mutation | None = None,
                 selection: Selection | None = None, refiners: Sequence[Refiner] | None = None,
                 employed: Phase | None = None, onlooker: Phase | None = None, scout: Phase | None = None,
                 callback: Callable[[HABCGA], None] | None = None, started: float | None = None) -> None:
        self.problem = problem
        self.callback = callback
        self.config = config or PlannerConfig()
        self.budget = budget or Budget(generations=RUN_GENERATIONS)
        self.clock = Clock(self.budget, started)
        self._last_generation = 0.0
        self.seed = seed
        self.rng = rng if rng is not None else np.random.default_rng(seed)
        cfg = self.config
        self.sources = sources or Sources.from_config(cfg, deadline=self.clock.at(SEARCH_SHARE))
        self.employed = employed or GeneticEmployed.from_config(
            cfg, crossover=crossover, mutation=mutation or ObstacleAwareMutation.from_config(cfg), selection=selection)
        self.onlooker = onlooker or ObjectiveGuidedOnlooker.from_config(
            cfg, refiners=tuple(refiners) if refiners is not None else (
                LengthShortcut(), SafetyPush.from_config(cfg), SmoothnessCut.from_config(cfg)))
        self.scout = scout or DualRestartScout.from_config(cfg, source=self.sources.rrt, roadmap=self.sources.restarts,
                                                           mutation=mutation or ObstacleAwareMutation.from_config(cfg))
        self.polisher = BandPolish.from_config(cfg)
        self.phases: tuple[Phase, ...] = (self.employed, self.onlooker, self.scout)
        self._params = {p.name: getattr(cfg, p.name, p.default) for p in self.per_generation}
        self.population: list[Individual] = []
        self.best: Individual | None = None
        self.generation = 0
        self.evaluations = 0
        self.meter = CostMeter(problem)
        self.seconds = 0.0
        self.init_seconds = 0.0
        self.counters: Counter = Counter()
        self.last_stats: Counter = Counter()
        self.history: list[dict[str, float]] = []
        self.best_route: Individual | None = None
        #: the early polish of the best seed (its job and the copy of its result that became the
        #: best): the final polish resumes it where a deadline cut it short
        self._early: tuple[PolishJob, Individual] | None = None
        self._polished: tuple[Individual, Individual | None, Individual, dict[str, Any]] | None = None
        self._simplified: tuple[Individual, np.ndarray, dict[str, Any]] | None = None
        # on a large map under a seconds budget the seed sources (the corridors, whose roadmap costs
        # about as much as the distance field there) join before the first generation, after the
        # first paths
        self._deferred = (self.clock.seconds is not None and bool(self.sources.seeds)
                          and problem.grid.height * problem.grid.width >= QUICK_CELLS)

    @property
    def rrt(self) -> RRTStar:
        """The RRT* configuration in force (after the initial population: the level it reached)."""
        return self.sources.rrt.rrt

    @property
    def checks(self) -> int:
        """The cost of the search so far in checks (:class:`CostMeter`)."""
        return self.meter.checks

    # -- per-generation knobs -------------------------------------------------------------------
    @property
    def per_generation(self) -> tuple[Param, ...]:
        """The knobs the phases read every generation (declared ``per_generation``; the environment's
        action space is built from these)."""
        return tuple(p for phase in self.phases for p in phase.params if p.per_generation)

    @property
    def generation_settings(self) -> dict[str, float]:
        """The values of the per-generation knobs the next generation will use."""
        return dict(self._params)

    def set_per_generation(self, **values: float) -> None:
        """Change ``p_c``, ``p_m``, ``stag_max`` (or any per-generation knob) before the next generation."""
        known = {p.name: p for p in self.per_generation}
        for name, value in values.items():
            if name not in known:
                raise InputError(f"unknown planner parameter {name!r}: expected one of {sorted(known)}")
            self._params[name] = known[name].validate(value)

    # -- stepping -------------------------------------------------------------------------------
    @property
    def initialised(self) -> bool:
        """True once the initial population exists."""
        return bool(self.population)

    def initialise(self) -> None:
        """Build the initial population: the seed sources' paths, then RRT* runs (raises
        NoFeasiblePath when none can be found)."""
        if self.initialised:
            return
        t0 = time.perf_counter()
        cfg, sources = self.config, self.sources
        deadline = self.clock.at(SEARCH_SHARE)
        with self.meter.counting():
            if not self._deferred:
                seeded = sources.seed_paths(self.problem, cfg.pop_size, self._until(INIT_SHARE))
                early = self._polish_early(seeded)
            elif self._seeds_first() and self._roadmap_in_time():
                # a map too small for the level routes, whose roadmap was built in the time it was
                # deemed affordable for: the corridors first (the coarse first path would take the
                # time of their polish); the coarse path only where they give none in time
                join = self._until(JOIN_SHARE)
                seeded = sources.seed_paths(self.problem, cfg.pop_size, join)
                self._deferred = not seeded
                # the coarse first path joins them where time is left (on a map dense with small
                # obstacles it can be the better route: the corridors keep to the roadmap's)
                coarse = (coarse_routes(self.problem, time.perf_counter(), deadline)[:1]
                          if seeded and cfg.init_coarse and affords(join, self.problem.field_seconds) else [])
                early = self._polish_early(seeded, SEARCH_SHARE)  # None without seeds
                seeded = [*seeded[:cfg.pop_size - len(coarse)], *coarse]  # kept when the seeds fill it
            else:
                seeded, early = [], None
            paths, rrt = grow_population(self.problem, sources.rrt.rrt, cfg.pop_size, self.rng,
                                         max_attempts=cfg.init_attempts, max_iterations=cfg.rrt_max_iterations,
                                         fallback=sources.roadmap.seeds() if cfg.init_fallback == "roadmap" else None,
                                         soft_deadline=self.clock.at(INIT_SHARE), deadline=deadline,
                                         quick=coarse_routes if cfg.init_coarse else None, seeded=seeded)
            sources.rrt.keep_level(rrt)
            if (self._params.get("restart_roadmap_share", 0.0) > 0.0 and not self._deferred
                    and self.clock.left(SEARCH_SHARE) > 0 and sources.roadmap.affordable(self.problem)):
                # built here (once per problem), not inside a generation, when restarts will use it from
                # the start; a share raised later (set_per_generation) builds it at the first roadmap restart;
                # a seconds budget with less time left than the distance field took never builds it
                # (its restarts keep their paths); on a large map it waits for the first paths
                sources.roadmap.roadmap(self.problem)
            self.population = [Individual.build(self.problem, p) for p in paths]
            self.evaluations += len(self.population)
            self.problem.geometry.charge(T_EVALS, len(self.population))
            self._update_best()
            self._take(early)
        self.init_seconds = time.perf_counter() - t0
        self.seconds = self.clock.elapsed() if self.clock.seconds is not None else self.seconds + self.init_seconds
        self._log()

    def _seeds_first(self) -> bool:
        """On a large map under a seconds budget (the seeds deferred): True when the map is below
        :data:`~habc_gym.init.coarse.LEVEL_CELLS` (the level routes do not serve it, so the seeds are
        the corridors alone) and its roadmap is built or affordable before the search's deadline
        (:meth:`~habc_gym.init.roadmap.RoadmapRestart.affordable`): on a 1.4 M-cell SLAM map at
        0.25 s the field, the roadmap, the corridors and the polish of the best take about 0.045 s
        each, and the coarse first path (0.035 s) left the polish too little."""
        problem = self.problem
        return (problem.grid.height * problem.grid.width < LEVEL_CELLS
                and self.sources.roadmap.affordable(problem))

    def _roadmap_in_time(self) -> bool:
        """The restart roadmap built in the time the corridors-first start can give it:
        :data:`ROADMAP_SHARE` of the time left before the seeds' deadline (the corridors and their
        polish need the rest), or :data:`~habc_gym.init.roadmap.ROADMAP_FIELDS` times the distance
        field's seconds where that is more (what :meth:`_seeds_first` deemed it affordable for).
        True when it was (or was built before). Where it was not (a maze of a million cells: the
        grid route joining its medial nodes took 11 fields), the run keeps no roadmap (its
        restarts fall back to RRT*) and takes the coarse first path at once, whose polish then has
        the time the corridors would have spent. The limit is read here, not imported with the
        module, so that a test can set it."""
        from habc_gym.init.roadmap import ROADMAP_FIELDS

        now, join = time.perf_counter(), self.clock.at(JOIN_SHARE)
        cap = now + max(ROADMAP_SHARE * (join - now), ROADMAP_FIELDS * self.problem.field_seconds)
        self.sources.roadmap.roadmap(self.problem, min(cap, join))
        return self.sources.roadmap.built(self.problem)

    def _until(self, share: float) -> Deadline:
        """When a stage that ends at ``share`` of the budget must stop: the clock's time under a
        seconds budget; under a checks budget, once the run's checks reach ``share`` of it
        (:meth:`CostMeter.reaching`); else never."""
        if self.clock.seconds is not None:
            return self.clock.at(share)
        if self.budget.checks is None:
            return None
        return self.meter.reaching(share * self.budget.checks)

    def _polish_early(self, seeded: list[np.ndarray], share: float = INIT_SHARE) -> Individual | None:
        """The seed path of best route score (a corridor, :mod:`habc_gym.init.corridor`) polished at
        once, so that a good polished path exists from the start and the search improves on it
        (None without seeds or without ``polish``). Its evaluations and checks are the run's; it
        stops at :data:`~habc_gym.budget.INIT_SHARE` of a seconds or checks budget with what it
        reached."""
        if not (seeded and self.config.polish):
            return None
        seed = min((Individual.build(self.problem, p) for p in seeded), key=partial(route_score, self.problem))
        job = self.polisher.start(self.problem, seed)
        job.advance(self._until(share))
        self.evaluations += len(seeded) + job.evaluations
        self.problem.geometry.charge(T_EVALS, len(seeded) + job.evaluations)
        out = job.best.copy()
        self._early = (job, out)
        return out

    def _take(self, early: Individual | None) -> None:
        """The early-polished seed becomes the best path when it beats the best so far (the final
        polish refines it again: a second polish still gains)."""
        assert self.best is not None
        if early is not None and early.objective < self.best.objective:
            self.best = early

    def _join_seeds(self) -> None:
        """The seed sources' paths deferred by :meth:`initialise` on a large map: they replace the
        worst paths of the population, and the best of them is polished. Where they give none in
        time (a budget too short for the roadmap), the population's best path (the coarse first
        path) is polished at once instead: its polish goes on at the end (:class:`PolishJob`), so a
        short budget still returns a polished route, not the coarse grid's corners."""
        self._deferred = False
        deadline = self._until(JOIN_SHARE)
        if passed(deadline):
            return
        seeded = self.sources.seed_paths(self.problem, self.config.pop_size, deadline)
        if not seeded:
            if self.config.polish and self.best is not None and self._early is None:
                self._take(self._polish_early([np.array(self.best.points)], SEARCH_SHARE))
            return
        early = self._polish_early(seeded, SEARCH_SHARE)
        self.population.sort(key=lambda ind: ind.objective)
        self.population[len(self.population) - len(seeded):] = [Individual.build(self.problem, p) for p in seeded]
        self.evaluations += len(seeded)
        self.problem.geometry.charge(T_EVALS, len(seeded))
        self._update_best()
        self._take(early)

    def has_next(self) -> bool:
        """True while the budget allows another generation (with a seconds budget: while one more
        generation, as long as the last one, ends before the search's share of it; with a checks
        budget and the polish on: while the search has spent less than its share,
        :data:`~habc_gym.budget.SEARCH_SHARE`, leaving the rest to the polish)."""
        if self.clock.seconds is not None:
            left = self.clock.left(SEARCH_SHARE)
            return left > 0 and (not self.initialised or left > self._last_generation)
        if self.budget.checks is not None and self.config.polish:
            return self.checks < SEARCH_SHARE * self.budget.checks
        return not self.budget.spent(self.generation, self.evaluations, self.seconds, self.checks)

    def step(self, **params: float) -> Counter:
        """Run one generation (initialising first if needed); returns that generation's operator stats."""
        if params:
            self.set_per_generation(**params)
        self.initialise()
        if self._deferred:  # charged to the run, but not timed as this generation's length (has_next)
            with self.meter.counting():
                self._join_seeds()
            if self.clock.left(SEARCH_SHARE) <= 0:  # the seeds and their polish took the search's time
                return Counter()
        t0 = time.perf_counter()
        with self.meter.counting():
            for ind in self.population:
                ind.reference = ind.objective
            epsilon = self.budget.fraction(self.generation + 1, self.evaluations, self.seconds, self.checks)
            ctx = PhaseContext(self.problem, self.rng, epsilon=epsilon, pop_size=self.config.pop_size,
                               deadline=self.clock.at(SEARCH_SHARE))
            for phase in self.phases:
                phase.set_per_generation(self._params)
            pop = self.employed(self.population, ctx)
            pop = self.onlooker(pop, ctx)
            for ind in pop:
                ind.stagnation = 0 if ind.objective < ind.reference else ind.stagnation + 1
            pop = self.scout(pop, ctx)
            self.population = pop
            self.generation += 1
            self.evaluations += ctx.evaluations
            self.problem.geometry.charge(T_EVALS, ctx.evaluations)
            self.counters.update(ctx.stats)
            self.last_stats = ctx.stats
            self._update_best()
        self._last_generation = time.perf_counter() - t0
        self.seconds = self.clock.elapsed() if self.clock.seconds is not None else self.seconds + self._last_generation
        self._log()
        return ctx.stats

    def run(self) -> PlanResult:
        """Initialise, step until the budget is spent, return the result."""
        self.initialise()
        if self.callback is not None:
            self.callback(self)
        while self.has_next():
            self.step()
            if self.callback is not None:
                self.callback(self)
        return self.result()

    # -- results --------------------------------------------------------------------------------
    def _update_best(self) -> None:
        cand = min(self.population, key=lambda ind: ind.objective)
        if self.best is None or cand.objective < self.best.objective:
            self.best = cand.copy()
        if self.config.polish:  # the polish's second candidate: the best route, turns not counted
            score = partial(route_score, self.problem)
            route = min(self.population, key=score)
            if self.best_route is None or score(route) < score(self.best_route):
                self.best_route = route.copy()

    def _log(self) -> None:
        assert self.best is not None
        self.history.append({"generation": self.generation, "evaluations": self.evaluations,
                             "checks": self.checks, "seconds": self.seconds, "objective": self.best.objective})

    def result(self) -> PlanResult:
        """The best path found so far with its exact metrics; with ``config.polish`` the better of
        the best path and the best route, each refined by
        :class:`~habc_gym.operators.polish.BandPolish` (:func:`~habc_gym.operators.polish.polish_returned`;
        once per pair; its time is in ``seconds``, the search's alone in ``history``)."""
        if self.best is None:
            self.initialise()
        assert self.best is not None
        best, polish = self._polish()
        path, simplified = self._simplify(best, polish["checks"] if polish is not None else 0)
        exact = self.problem.exact_metrics(path)
        assert exact is not None, "the planner's best path must be feasible"
        return PlanResult(
            start=(float(self.problem.start[0]), float(self.problem.start[1])),
            goal=(float(self.problem.goal[0]), float(self.problem.goal[1])),
            path=path, objective=exact.objective, length=exact.length, mindis=exact.mindis,
            smoothness=exact.smoothness, feasible=True, generations=self.generation,
            evaluations=self.evaluations,
            seconds=self.clock.elapsed() if self.clock.seconds is not None else self.seconds + sum(
                step["seconds"] for step in (polish, simplified) if step is not None),
            seed=self.seed, history=list(self.history), counters=dict(self.counters),
            settings=self._settings_record(), budget=self.budget.to_dict(), map=self.problem.grid.source,
            algorithm=self.algorithm, init_seconds=self.init_seconds, polish=polish, simplify=simplified,
            checks=self.checks + sum(step["checks"] for step in (polish, simplified) if step is not None),
            budget_note=self._budget_note())

    def _budget_note(self) -> str | None:
        """Under a checks budget that the initial population alone overran (its seeds, RRT* runs and
        early polish cost more than the budget), a sentence saying so; else None (a run then stays
        within its budget plus one generation's cost)."""
        limit = self.budget.checks
        first = self.history[0]["checks"] if self.history else 0
        if limit is None or first <= limit:
            return None
        return (f"the checks budget {limit} was overrun: the initial population alone cost {first} checks "
                f"({self.generation} generations followed)")

    def _simplify(self, best: Individual, polished: int = 0) -> tuple[np.ndarray, dict[str, Any] | None]:
        """The returned path's points after ``config.simplify_tolerance`` and ``config.max_vertices``
        (:mod:`habc_gym.operators.simplify`; once per path) and what they did (None when both are off).
        Under a seconds budget the reduction by ``simplify_tolerance`` starts only before
        :data:`~habc_gym.budget.POLISH_SHARE` and starts no pass after
        :data:`~habc_gym.budget.SIMPLIFY_SHARE`; under a checks budget it starts only while the
        search and the polish (``polished`` checks) have spent less than that share."""
        cfg = self.config
        if cfg.simplify_tolerance <= 0.0 and cfg.max_vertices is None and cfg.vertex_density is None:
            return np.array(best.points), None
        if self._simplified is None or self._simplified[0] is not best:
            t0 = time.perf_counter()
            with self.meter.apart() as spent:
                path = np.array(best.points)
                room = self.budget.checks is None or self.checks + polished < POLISH_SHARE * self.budget.checks
                if cfg.vertex_density is not None:  # always: the path a controller can follow
                    path = thin(self.problem, path, cfg.vertex_density, cfg.simplify_tolerance,
                                deadline=self.clock.at(SIMPLIFY_SHARE), max_rise=cfg.vertex_max_rise)
                elif room and self.clock.left(POLISH_SHARE) > 0:  # a polish that used its whole share leaves no time
                    path = simplify(self.problem, path, cfg.simplify_tolerance,
                                    deadline=self.clock.at(SIMPLIFY_SHARE))
                if cfg.max_vertices is not None:
                    path = reduce_vertices(self.problem, path, cfg.max_vertices)
            record = {"objective_before": best.objective, "vertices_before": len(best.points),
                      "tolerance": cfg.simplify_tolerance, "vertex_density": cfg.vertex_density,
                      "vertex_max_rise": cfg.vertex_max_rise,
                      "max_vertices": cfg.max_vertices,
                      "checks": spent.checks, "seconds": time.perf_counter() - t0}
            self._simplified = (best, path, record)
        return self._simplified[1].copy(), dict(self._simplified[2])

    def _polish(self) -> tuple[Individual, dict[str, Any] | None]:
        """The path to return and, when polishing, what the polish did (None otherwise)."""
        assert self.best is not None
        if not self.config.polish:
            return self.best, None
        if self._polished is None or self._polished[0] is not self.best or self._polished[1] is not self.best_route:
            t0 = time.perf_counter()
            with self.meter.apart() as spent:
                resume = None
                if self._early is not None and self._early[1] is self.best and not self._early[0].done:
                    resume = self._early[0]  # the early polish, cut short: resumed, not begun again
                new, source, evals = polish_returned(self.problem, self.best, self.best_route, self.polisher,
                                                     deadline=self._until(POLISH_SHARE), resume=resume)
                self.problem.geometry.charge(T_EVALS, evals)
            record = {"objective_before": self.best.objective, "vertices_before": len(self.best.points),
                      "polished": source, "evaluations": evals, "checks": spent.checks,
                      "seconds": time.perf_counter() - t0}
            self._polished = (self.best, self.best_route, new, record)
        return self._polished[2], dict(self._polished[3])

    def _settings_record(self) -> dict[str, Any]:
        """Every knob that shaped the run: the config, with the per-generation knobs' current values."""
        record = self.config.to_dict()
        record.update(self._params)
        return record
