"""The path sources of one planner, built once from its settings and its deadline.

:class:`Sources` is what :class:`~habc_gym.planner.HABCGA` draws new paths from: the RRT* runs
(the initial population and the paper's scout restarts), the medial-axis roadmap (the restart
alternative of ``restart_roadmap_share`` and the ``init_fallback``), the seed sources whose paths
come first in the initial population, and the scout's alternative restart source. A new source
is one object handed in (``Sources(..., seeds=(mine,))`` or ``restarts=mine``); the planner's
loop does not change.

Under a seconds budget each source gets the search's deadline when it is built: RRT* runs are
capped to end by it and none starts after it (:class:`RRTRuns`); the roadmap draws only when it
is built or affordable (:meth:`~habc_gym.init.roadmap.RoadmapRestart.affordable`). Under the
other budgets the deadline is None and no source reads the clock.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from habc_gym.budget import Deadline, affords
from habc_gym.init.coarse import LevelRoutes
from habc_gym.init.corridor import CorridorRestart, CorridorSource
from habc_gym.init.roadmap import RoadmapRestart
from habc_gym.init.rrt_star import RRTStar
from habc_gym.operators.base import PathSource, SeedSource
from habc_gym.problem import Problem

__all__ = ["RRTRuns", "Sources"]


class RRTRuns:
    """RRT* runs as a path source: one run of ``rrt`` per call, ending by ``deadline``.

    ``rrt`` is the configuration in force: the initial population may escalate the per-run
    iteration budget (:func:`~habc_gym.init.population.grow_population`), and the restarts keep
    the level it reached (:meth:`keep_level`). With a ``deadline`` (``time.perf_counter()``), each
    run is capped to the time left, none starts after it, nor one that would first build the
    problem's sampling arrays with less time left than the distance field took (it returns None
    at once).
    """

    def __init__(self, rrt: RRTStar, deadline: float | None = None) -> None:
        self.rrt = rrt
        self.deadline = deadline

    def keep_level(self, rrt: RRTStar) -> None:
        """Run ``rrt`` from now on (the configuration the initial population reached)."""
        self.rrt = rrt

    def step_for(self, problem: Problem) -> float:
        """The steering length of the runs on ``problem`` (px)."""
        return self.rrt.step_for(problem)

    def ready(self, problem: Problem) -> bool:
        """True when a run on ``problem`` pays only for itself (:meth:`RRTStar.ready`)."""
        return self.rrt.ready(problem)

    def __call__(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        if self.deadline is None:
            return self.rrt(problem, rng)
        left = self.deadline - time.perf_counter()
        if left <= 0 or not (self.rrt.ready(problem) or affords(self.deadline, problem.field_seconds)):
            return None
        cap = left if self.rrt.rrt_time_cap is None else min(self.rrt.rrt_time_cap, left)
        return self.rrt.replace(rrt_time_cap=cap)(problem, rng)

    def __repr__(self) -> str:
        """The configuration and the deadline."""
        return f"RRTRuns({self.rrt!r}, deadline={self.deadline!r})"


@dataclass
class Sources:
    """Where one planner's new paths come from.

    Attributes:
        rrt: the RRT* runs (initial population; the scout's restarts at ``restart_roadmap_share`` 0).
        roadmap: the medial-axis roadmap (``init_fallback: roadmap``; built before the first
            generation when restarts will use it).
        seeds: sources whose paths (:meth:`~habc_gym.operators.base.SeedSource.paths`) come first in
            the initial population, in order, before RRT* fills the rest (none by default; from a
            config with ``corridor_seeds``: the corridors, after the level routes of
            :class:`~habc_gym.init.coarse.LevelRoutes` where ``init_coarse`` is on, which serve
            large maps under a seconds budget only).
        restarts: the scout's restart source drawn with probability ``restart_roadmap_share``
            instead of RRT* (default: ``roadmap``).
        corridors: the corridor source built from the config (:mod:`habc_gym.init.corridor`),
            among ``seeds`` and inside ``restarts`` where its knobs put it (None when not built
            from a config).
    """

    rrt: RRTRuns
    roadmap: RoadmapRestart
    seeds: tuple[SeedSource, ...] = ()
    restarts: PathSource | None = None
    corridors: CorridorSource | None = None

    def __post_init__(self) -> None:
        self.seeds = tuple(self.seeds)
        if self.restarts is None:
            self.restarts = self.roadmap

    @classmethod
    def from_config(cls, config: Any, deadline: float | None = None) -> Sources:
        """The sources of a :class:`~habc_gym.config.PlannerConfig`, each ending by ``deadline``:
        with ``corridor_seeds`` above 0 the corridors seed the initial population, and with
        ``restart_corridor_share`` above 0 that share of the roadmap restarts follows them
        (:mod:`habc_gym.init.corridor`)."""
        rrt = RRTRuns(RRTStar.from_config(config), deadline)
        roadmap = RoadmapRestart.from_config(config, fallback=rrt, deadline=deadline)
        corridors = CorridorSource.from_config(config, roadmaps=roadmap)
        seeds: tuple[SeedSource, ...] = (corridors,) if corridors.corridor_seeds > 0 else ()
        if seeds and getattr(config, "init_coarse", False):  # large maps under a seconds budget: the cells' levels
            seeds = (LevelRoutes(), *seeds)
        restarts = CorridorRestart(corridors, roadmap) if corridors.restart_corridor_share > 0 else None
        return cls(rrt, roadmap, seeds, restarts, corridors)

    def seed_paths(self, problem: Problem, size: int, deadline: Deadline) -> list[np.ndarray]:
        """The first ``size`` paths of the seed sources, in order."""
        paths: list[np.ndarray] = []
        for source in self.seeds:
            if len(paths) >= size:
                break
            paths.extend(source.paths(problem, deadline))
        return paths[:size]
