"""Shared initial populations: a run that takes its population from another run's identical
call ends exactly as a run that built it (path, objective, evaluations, checks)."""

from __future__ import annotations

import time

import numpy as np
import pytest

from habc_gym.algorithms import run_algorithm
from habc_gym.budget import Budget
from habc_gym.init import population
from habc_gym.instances import get_instance, instance_grid
from habc_gym.problem import Problem

#: The protocol's algorithms that start from the paper's RRT* population, in a config's order.
SHARING = ("HABC-GA", "PSO-SA", "IMOABC", "HABC-GA_NB", "HABC-GA_ND")


def run(name: str, algorithm: str, seed: int) -> tuple:
    inst = get_instance(name)
    r = run_algorithm(algorithm, Problem(instance_grid(name), inst.start, inst.goal), Budget(evaluations=400), seed)
    return (float(r.objective).hex(), r.evaluations, r.checks, r.generations, np.asarray(r.path).tobytes())


@pytest.fixture
def sharing():
    population.share_initial_populations(True)
    yield population.shared_stats
    population.share_initial_populations(False)


def test_shared_runs_are_the_runs_that_built_their_own(sharing) -> None:
    population.share_initial_populations(False)
    alone = [run("B_SD", a, s) for s in (0, 1) for a in SHARING]
    population.share_initial_populations(True)
    shared = [run("B_SD", a, s) for s in (0, 1) for a in SHARING]
    assert shared == alone
    # each seed's population built once, then taken four times
    assert population.shared_stats == {"hits": 8, "misses": 2}


def test_a_call_that_differs_is_not_shared(sharing) -> None:
    """Another seed, map or population size is another call; a deadline or seeds are never kept."""
    inst = get_instance("A_SD")
    problem = Problem(instance_grid("A_SD"), inst.start, inst.goal)
    from habc_gym.baselines.encoding import paper_rrt

    rrt = paper_rrt()
    first, _ = population.grow_population(problem, rrt, 4, np.random.default_rng(0))
    again, _ = population.grow_population(problem, rrt, 4, np.random.default_rng(0))
    assert population.shared_stats == {"hits": 1, "misses": 1}
    assert all(a is not b and np.array_equal(a, b) for a, b in zip(first, again, strict=True))
    population.grow_population(problem, rrt, 4, np.random.default_rng(1))
    population.grow_population(problem, rrt, 5, np.random.default_rng(0))
    population.grow_population(problem, rrt, 4, np.random.default_rng(0), deadline=time.perf_counter() + 600)
    population.grow_population(problem, rrt, 4, np.random.default_rng(0), seeded=[first[0]])
    assert population.shared_stats == {"hits": 1, "misses": 3}
    rng = np.random.default_rng(0)
    population.grow_population(problem, rrt, 4, rng)
    alone = np.random.default_rng(0)
    population.share_initial_populations(False)
    population.grow_population(problem, rrt, 4, alone)
    assert rng.bit_generator.state == alone.bit_generator.state  # the generator left as the call leaves it
