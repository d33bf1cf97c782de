"""No algorithm of the registry and no preset finds a feasible path below the lower bound, nor a ``mindis`` above
its exact neck, which is never above the cell centres' cap (property tests on random, generated and the shipped
real maps)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from habc_gym import plan, preset
from habc_gym.algorithms import run_algorithm
from habc_gym.bound import lower_bound
from habc_gym.budget import Budget
from habc_gym.errors import NoFeasiblePath
from habc_gym.grid.generate import generate_instance, pick_endpoints
from habc_gym.grid.gridmap import GridMap
from habc_gym.grid.io import resolve_map
from habc_gym.problem import Problem

ALGORITHMS = ("HABC-GA", "HABC-GA:fast", "HABC-GA_NG", "HABC-GA_WO", "HABC-GA_NB", "HABC-GA_ND", "PSO-MFB", "PSO-SA",
              "IAACO", "IMOABC", "SPSFA", "RRT*")


def random_problem(seed: int, density: float) -> Problem | None:
    """A 48 x 48 map of random square obstacles with distant, clear endpoints (None if it has none)."""
    rng = np.random.default_rng(seed)
    occ = np.zeros((48, 48), dtype=bool)
    for _ in range(int(density * 60)):
        y, x = rng.integers(0, 46, 2)
        s = int(rng.integers(1, 5))
        occ[y:y + s, x:x + s] = True
    ends = pick_endpoints(occ, 1.5, rng, min_fraction=0.5)
    return None if ends is None else Problem(GridMap(occ), ends[0], ends[1])


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), density=st.floats(0.1, 1.0))
@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_no_algorithm_beats_the_lower_bound(algorithm: str, seed: int, density: float) -> None:
    problem = random_problem(seed, density)
    if problem is None:
        return
    bound = lower_bound(problem)
    try:
        result = run_algorithm(algorithm, problem, Budget(evaluations=150), seed=seed)
    except NoFeasiblePath:
        return
    assert result.feasible and result.mindis >= problem.min_clearance
    assert result.length >= bound.length - 1e-9
    assert result.mindis <= bound.clearance + 1e-9 and bound.clearance <= bound.grid_clearance + 1e-12
    assert result.objective >= bound.objective - 1e-12


def generated_problem(seed: int, kind: str, clearance: float, config) -> Problem | None:
    """A small generated map of ``kind`` with endpoints clearing ``clearance`` (None if it has none),
    under ``config``'s weights and ``min_clearance``."""
    try:
        inst = generate_instance(seed, kind=kind, side=72, endpoint_clearance=clearance, attempts=3)
    except RuntimeError:
        return None
    return Problem(inst.grid, inst.start, inst.goal, weights=config.weights, min_clearance=config.min_clearance)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), kind=st.sampled_from(["irregular", "street", "forest", "indoor", "maze"]),
       clearance=st.floats(1.5, 5.0))
@pytest.mark.parametrize("name", ["paper", "fast", "tuned"])
def test_no_preset_beats_the_corridor_bound(name: str, seed: int, kind: str, clearance: float) -> None:
    config = preset(name)
    problem = generated_problem(seed, kind, clearance, config)
    if problem is None:
        return
    bound = lower_bound(problem)
    assert bound.objective >= bound.simple
    assert bound.clearance <= bound.grid_clearance + 1e-12
    try:
        result = plan(problem.grid, problem.start, problem.goal, preset=name, evaluations=150, seed=seed)
    except NoFeasiblePath:
        return
    assert result.mindis <= bound.clearance + 1e-9
    assert result.objective >= bound.objective - 1e-12


MAPS = Path(__file__).resolve().parents[1] / "maps"
#: the shipped real maps (the built 500 x 500 stand-ins and the originals of each format)
REAL_MAPS = ("A_irregular.png", "B_street.png", "C_forest.png", "D_indoor.png", "E_laser_intel.png",
             "F_laser_willow.png", "8room_000.map", "Berlin_0_512.map", "darkforest.map", "maze512-1-0.map",
             "random512-35-1.map", "turtlebot3_world.yaml", "willow-2010-02-18-0.10.yaml", "intel.pgm")


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(REAL_MAPS), seed=st.integers(0, 10_000), clearance=st.floats(1.0, 6.0),
       algorithm=st.sampled_from(["HABC-GA:fast", "HABC-GA", "RRT*", "PSO-SA"]))
def test_no_path_on_a_real_map_beats_the_neck_or_the_bound(name: str, seed: int, clearance: float,
                                                           algorithm: str) -> None:
    grid = resolve_map(MAPS / name)
    ends = pick_endpoints(grid.occupied, clearance, np.random.default_rng(seed), min_fraction=0.3)
    if ends is None:
        return
    problem = Problem(grid, ends[0], ends[1])
    if problem.provably_unreachable():
        return
    bound = lower_bound(problem)
    assert bound.clearance <= bound.grid_clearance + 1e-12
    try:
        result = run_algorithm(algorithm, problem, Budget(evaluations=120), seed=seed)
    except NoFeasiblePath:
        return
    assert result.feasible
    assert result.mindis <= bound.clearance + 1e-9
    assert result.objective >= bound.objective - 1e-12
