"""The ablation phases: swapped into HABC-GA through its constructor, feasible paths only (judged by
brute force), and each keeping its own contract."""

from __future__ import annotations

import numpy as np
import pytest

from habc_gym.algorithms import ablation_phases, run_algorithm
from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig
from habc_gym.individual import Individual
from habc_gym.phases import PhaseContext
from habc_gym.phases.ablations import (
    ABCNeighbourEmployed,
    RandomMutationOnlooker,
    RandomPointMutation,
    RandomRestartScout,
    StandardGAEmployed,
    point_at_fraction,
)
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem

POP = 10


def brute_mindis(problem: Problem, path: np.ndarray) -> float:
    """Exact distance of a polyline to every obstacle centre (the image's ring included), by brute force."""
    occ = problem.grid.occupied
    h, w = occ.shape
    rows, cols = np.nonzero(np.pad(occ, 1, constant_values=True))
    obs = np.column_stack([cols - 1, rows - 1]).astype(np.float64)
    best = np.inf
    for a, b in zip(path[:-1], path[1:], strict=True):
        d = b - a
        n2 = float(d @ d)
        t = np.zeros(len(obs)) if n2 == 0 else np.clip(((obs - a) @ d) / n2, 0.0, 1.0)
        best = min(best, float(np.min(np.hypot(*(a + t[:, None] * d - obs).T))))
    return best


def assert_all_feasible(problem: Problem, pop: list[Individual]) -> None:
    for ind in pop:
        assert np.array_equal(ind.points[0], problem.start) and np.array_equal(ind.points[-1], problem.goal)
        assert brute_mindis(problem, ind.points) >= problem.min_clearance - 1e-9
        assert ind.objective == pytest.approx(problem.evaluate(ind.points).objective, rel=1e-9)


def context(problem: Problem, seed: int = 0) -> PhaseContext:
    """A generation's context; the phases carry their settings (``StandardGAEmployed(p_c=...)``)."""
    return PhaseContext(problem, np.random.default_rng(seed), epsilon=0.3, pop_size=POP)


@pytest.fixture
def pop(random_problem, make_population) -> list[Individual]:
    return make_population(random_problem, POP, seed=11)


def test_abc_neighbour_search_is_greedy_and_feasible(random_problem, pop) -> None:
    for seed in range(5):
        ctx = context(random_problem, seed)
        out = ABCNeighbourEmployed()(pop, ctx)
        assert len(out) == POP
        assert all(new.objective <= old.objective for new, old in zip(out, pop, strict=True))
        assert_all_feasible(random_problem, out)
        assert ctx.stats["abc_neighbour.attempts"] == POP
        assert ctx.evaluations >= ctx.stats["abc_neighbour.successes"]
        pop = out


def test_abc_neighbour_search_improves_over_generations(random_problem, pop) -> None:
    phase, before = ABCNeighbourEmployed(), min(ind.objective for ind in pop)
    for seed in range(20):
        pop = phase(pop, context(random_problem, seed))
    assert min(ind.objective for ind in pop) < before


def test_point_at_fraction_walks_the_polyline() -> None:
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    assert np.allclose(point_at_fraction(pts, 0.0), [0, 0])
    assert np.allclose(point_at_fraction(pts, 0.25), [5, 0])
    assert np.allclose(point_at_fraction(pts, 0.75), [10, 5])
    assert np.allclose(point_at_fraction(pts, 1.0), [10, 10])


def test_standard_ga_keeps_the_best_size_and_feasibility(random_problem, pop) -> None:
    best = min(ind.objective for ind in pop)
    ctx = context(random_problem, 3)
    out = StandardGAEmployed(p_c=1.0, p_m=1.0)(pop, ctx)
    assert len(out) == POP
    assert min(ind.objective for ind in out) <= best
    assert_all_feasible(random_problem, out)
    assert ctx.stats["crossover.attempts"] > 0 and ctx.stats["mutation.attempts"] > 0
    assert len({id(ind) for ind in out}) == POP  # no individual twice (stagnation counters stay per path)


def test_standard_ga_one_point_crossover_joins_at_a_common_index(random_problem, pop) -> None:
    a, b = pop[0], pop[1]
    for c in range(1, min(len(a.points), len(b.points)) - 1):
        child = StandardGAEmployed._cross(random_problem, a, b, c)
        if child is None:
            assert random_problem.segment_check(a.points[c], b.points[c + 1]) < 0
            continue
        assert np.array_equal(child.points[:c + 1], a.points[:c + 1])
        assert np.array_equal(child.points[c + 1:], b.points[c + 1:])


def test_random_mutation_onlooker_never_worsens(random_problem, pop) -> None:
    ctx = context(random_problem, 4)
    out = RandomMutationOnlooker()(pop, ctx)
    assert all(new.objective <= old.objective for new, old in zip(out, pop, strict=True))
    assert_all_feasible(random_problem, out)
    assert ctx.stats["onlooker.attempts"] == POP


def test_random_point_mutation_moves_one_node_or_nothing(random_problem, pop) -> None:
    rng = np.random.default_rng(0)
    for ind in pop:
        new, evals = RandomPointMutation()(random_problem, ind, rng)
        moved = np.any(new.points != ind.points, axis=1) if len(new.points) == len(ind.points) else None
        assert (new is ind and evals == 0) or (moved is not None and moved.sum() <= 1 and evals == 1)


def test_random_restart_replaces_exactly_the_stagnant_paths(random_problem, pop) -> None:
    for i, ind in enumerate(pop):
        ind.stagnation = 20 if i % 2 else 3
    ctx = context(random_problem, 6)
    out = RandomRestartScout()(pop, ctx)
    for i, (new, old) in enumerate(zip(out, pop, strict=True)):
        if i % 2:
            assert new is not old and new.stagnation == 0
        else:
            assert new is old
    assert ctx.stats["restart.attempts"] == POP // 2
    assert_all_feasible(random_problem, out)


def test_random_paths_are_simple_loop_erased_walks(random_problem) -> None:
    scout = RandomRestartScout()
    rng = np.random.default_rng(1)
    paths = [scout.random_path(random_problem, rng) for _ in range(5)]
    for path in paths:
        assert path is not None
        assert len({tuple(p) for p in path}) == len(path)  # no vertex twice: the loops are erased
        assert brute_mindis(random_problem, path) >= random_problem.min_clearance - 1e-9
    assert len({p.tobytes() for p in paths}) > 1


@pytest.mark.parametrize("name", ("HABC-GA_NG", "HABC-GA_WO", "HABC-GA_NB", "HABC-GA_ND"))
def test_each_ablation_is_the_planner_with_one_phase_swapped(random_problem, name) -> None:
    config = PlannerConfig(pop_size=POP)
    phases = ablation_phases(name, config)
    planner = HABCGA(random_problem, config, Budget(generations=20), seed=0, **phases)
    assert type(planner).__name__ == "HABCGA"
    swapped = {"employed": planner.employed, "onlooker": planner.onlooker, "scout": planner.scout}
    for role, phase in phases.items():
        assert swapped[role] is phase
    result = planner.run()
    assert brute_mindis(random_problem, result.path) >= random_problem.min_clearance - 1e-9
    named = run_algorithm(name, random_problem, Budget(generations=2), seed=0)
    assert named.algorithm == name


def test_an_ablation_takes_a_preset(random_problem) -> None:
    result = run_algorithm("HABC-GA_NB:fast", random_problem, Budget(generations=2), seed=0)
    assert result.settings["restart_roadmap_share"] == 1.0
