"""``habc_gym.plan``: the one-call entry point (map + start + goal in, :class:`PlanResult` out)."""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from habc_gym._checks import is_integer
from habc_gym.budget import SEARCH_SHARE, Budget, Clock
from habc_gym.config import PlannerConfig
from habc_gym.config import preset as load_preset
from habc_gym.defaults import is_learned, run_settings
from habc_gym.errors import InputError
from habc_gym.grid.gridmap import GridMap
from habc_gym.grid.io import resolve_map
from habc_gym.objective import Weights
from habc_gym.problem import Problem
from habc_gym.result import PlanResult


def make_budget(generations: int | None = None, evaluations: int | None = None,
                seconds: float | None = None, checks: int | None = None) -> Budget | None:
    """A Budget from at most one of the four, or None when none is given (the run's default then
    comes from :func:`habc_gym.defaults.run_settings`)."""
    if generations is None and evaluations is None and seconds is None and checks is None:
        return None
    return Budget(generations=generations, evaluations=evaluations, seconds=seconds, checks=checks)


def plan(map: str | os.PathLike | GridMap | np.ndarray | None = None, start: Sequence[float] | None = None,
         goal: Sequence[float] | None = None, *, instance: str | None = None, preset: str | None = None,
         config: PlannerConfig | None = None, generations: int | None = None, evaluations: int | None = None,
         seconds: float | None = None, checks: int | None = None, seed: int | None = 0,
         weights: Weights | None = None, unknown: str = "occupied", policy: Any = "paper",
         callback: Callable[[Any], None] | None = None, certify: bool = False, **settings: Any) -> PlanResult:
    """Plan a path with HABC-GA.

    Args:
        map: a map file (PNG/PGM/BMP, ROS YAML, Moving AI ``.map``, ``.npy``), a GridMap or an array.
        start, goal: pixel coordinates ``(x, y)`` (``x`` column, ``y`` row).
        instance: a built-in instance name (``"A_MD"`` ... ``"F_VA"``) giving map, start and goal.
        preset: planner preset name (``configs/planner/<name>.yml``); ignored when ``config`` is given.
            Default (:mod:`habc_gym.defaults`): ``fast``, the best measured (``"paper"``
            reproduces the paper); under a learned ``policy`` the preset it was trained with (its
            card), else ``paper``.
        config: explicit settings.
        generations, evaluations, seconds, checks: the budget (at most one; default
            :data:`~habc_gym.budget.RUN_GENERATIONS` generations, or under a learned
            ``policy`` the budget it was trained with, from its card: :mod:`habc_gym.defaults`); ``checks`` is the
            deterministic cost budget (:class:`~habc_gym.budget.Budget`). ``seconds`` is the whole
            wall time of this call: reading the map and building the problem, the initial
            population, the search and the polish.
        seed: seed of the run (same seed and generation/evaluation/checks budget: same result, bit
            for bit).
        weights: objective weights (Eq. 9), overriding the preset's.
        unknown: ``"occupied"`` (default) or ``"free"``: how unknown cells of ROS maps count.
        policy: the policy that sets the per-generation knobs (``p_c``, ``p_m``, ``stag_max``,
            and with a larger action set the elite, onlooker and restart knobs) each generation:
            ``"paper"`` (default: the preset's fixed settings, no environment involved),
            ``"learned"`` (the shipped trained policy ``agents/policies/ppo_habcga.zip``), a path
            to a ``.zip`` saved by ``agents/train.py`` (PPO, A2C or SAC, detected), or an object with
            SB3's ``predict`` (an SB3 model, ``habc_gym.envs.control.StaticPolicy``...). Any policy but
            ``"paper"`` runs through ``HABCGA-v0`` on this one problem (the same observations it was
            trained on, deterministic actions) under any budget (with ``seconds`` its
            ``budget_used`` observation is the share of the time spent); the result's
            ``settings`` then hold ``policy`` (its label) and ``schedule`` (the settings applied at
            each generation).
        callback: called with the planner after its initial population and after every generation
            (:class:`~habc_gym.planner.HABCGA`'s ``callback``: progress displays); not called under a
            ``policy`` other than ``"paper"``.
        certify: after the run, outside its budget, compute the problem's lower bound of ``f``
            (:func:`habc_gym.bound.lower_bound`) and attach it with the gap to it: the result's
            ``certificate``, ``lower_bound`` and ``gap`` (:func:`certify_result`).
        **settings: any :class:`PlannerConfig` field, overriding the preset (e.g. ``pop_size=30``),
            among them ``max_vertices`` (return at most that many vertices) and
            ``simplify_tolerance``.

    Raises:
        InputError, MapError: bad input (one-line message), or a policy file that is missing or
            does not match the env's spaces.
        NoFeasiblePath: the goal is unreachable or no path was found.
    """
    from habc_gym.planner import HABCGA

    started = time.perf_counter()
    if seed is not None and not (is_integer(seed) and seed >= 0):
        raise InputError(f"seed={seed!r}: expected an integer >= 0 or None")
    if config is not None and not isinstance(config, PlannerConfig):
        raise InputError(f"config={config!r}: expected a PlannerConfig (or preset='name')")
    if unknown not in ("occupied", "free"):
        raise InputError(f"unknown={unknown!r}: expected 'occupied' or 'free'")
    if not isinstance(certify, bool):
        raise InputError(f"certify={certify!r}: expected True or False")
    if callback is not None and not callable(callback):
        raise InputError(f"callback={callback!r}: expected a callable or None")
    name = None
    if instance is not None:
        from habc_gym.instances import get_instance, instance_grid

        inst = get_instance(instance)
        name = inst.name
        grid = instance_grid(inst.name) if map is None else resolve_map(map, unknown)
        start = inst.start if start is None else start
        goal = inst.goal if goal is None else goal
    else:
        if map is None:
            raise InputError("plan: expected a map (or instance=...)")
        grid = resolve_map(map, unknown)
    if start is None or goal is None:
        raise InputError("plan: expected both start and goal (x, y)")
    if weights is not None:
        settings["weights"] = weights
    run = run_settings("plan", preset=preset, config=config, policy=policy,
                       budget=make_budget(generations, evaluations, seconds, checks), overrides=settings)
    cfg, budget = run.config, run.budget
    assert budget is not None
    if is_learned(policy):
        from habc_gym.envs.policy import resolve_policy
        from habc_gym.envs.rollout import plan_with_policy

        model, label = resolve_policy(policy)
        result = plan_with_policy(model, grid, start, goal, cfg, budget, seed, label=label, name=name,
                                  started=started)
        if certify:
            certify_result(result, Problem(grid, start, goal, weights=cfg.weights, min_clearance=cfg.min_clearance,
                                           min_segment=cfg.min_segment))
        return result
    problem = Problem(grid, start, goal, weights=cfg.weights, min_clearance=cfg.min_clearance,
                      min_segment=cfg.min_segment, deadline=Clock(budget, started).at(SEARCH_SHARE))
    result = HABCGA(problem, cfg, budget, seed=seed, callback=callback, started=started).run()
    result.instance = name
    if certify:
        certify_result(result, problem)
    return result


def certify_result(result: PlanResult, problem: Problem) -> PlanResult:
    """Attach to ``result`` (a path on ``problem``) its certificate: the problem's lower bound of
    ``f`` (:func:`habc_gym.bound.lower_bound`, the corridor bound), the gap ``f / bound - 1`` and
    the seconds the bound took (the result's ``seconds`` leave them out). Returns ``result``."""
    from habc_gym.bound import lower_bound

    started = time.perf_counter()
    bound = lower_bound(problem)
    seconds = time.perf_counter() - started
    gap = result.objective / bound.objective - 1.0 if bound.objective > 0 else math.inf
    result.certificate = {"lower_bound": bound.objective, "gap": gap, "seconds": seconds, "bound": bound.to_dict()}
    return result


def warm_up() -> None:
    """Load every compiled kernel the planner uses (both presets, the roadmap, RRT*, the polish)
    by planning once on a tiny map, so that the first :func:`plan` of a process does not pay for
    it (numba loads each kernel from its cache on first use: about a second in all, which a
    seconds budget would otherwise count). The CLI calls it before ``plan``; results never
    depend on it."""
    from habc_gym.individual import Individual
    from habc_gym.planner import HABCGA

    occ = np.zeros((24, 24), dtype=bool)
    occ[4:20, 11:13] = True  # a wall between start and goal: RRT* and the roadmap both run
    problem = Problem(GridMap(occ), (3, 12), (20, 12), deadline=time.perf_counter() + 60.0)  # the banded field
    for name in ("paper", "fast"):
        cfg = load_preset(name).replace(pop_size=4)
        result = HABCGA(problem, cfg, Budget(generations=3), seed=0).run()
    frozen = np.array(result.path)  # an Individual's points are read-only: numba compiles for those apart
    frozen.setflags(write=False)
    Individual.build(problem, frozen)
    HABCGA(problem, load_preset("fast").replace(pop_size=4, init_attempts=1, rrt_iterations=1,
                                                  rrt_max_iterations=1), Budget(seconds=0.05), seed=0).run()
    from habc_gym.init.coarse import LevelRoutes, coarse_routes
    from habc_gym.init.roadmap import Roadmap, grid_route

    grid_route(problem)
    Roadmap(problem, 30.0, 2.0, deadline=time.perf_counter() + 60.0)  # the sliced grid route and pair checks
    occ = np.zeros((48, 48), dtype=bool)
    occ[:36, 24] = True  # a wall to go round: the coarse grids' searches run
    around = Problem(GridMap(occ), (5, 5), (42, 5))
    coarse_routes(around)
    coarse_routes(around, block=40)  # no margin joins there: the finer grids
    LevelRoutes(min_cells=0).paths(around, time.perf_counter() + 60.0)
    around.segment_check_capped(around.start, around.goal)
