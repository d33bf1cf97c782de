"""Invariants every operator of ``habc_gym.operators.REGISTRY`` keeps, checked on RRT* populations:
endpoints kept exactly, feasible in -> feasible out (Problem and the independent checker), inputs
untouched and read-only, same seed -> same output, cached clearances and metrics equal to a fresh
computation, and evaluations counted only for new paths."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from habc_gym.individual import Individual
from habc_gym.operators import REGISTRY
from habc_gym.problem import Problem

ALL_OPERATORS = sorted(REGISTRY)
PATH_OPERATORS = [n for n in ALL_OPERATORS if n != "dynamic_elite_selection"]


def apply(name: str, problem: Problem, pop: list[Individual], i: int,
          rng: np.random.Generator) -> tuple[list[Individual], int | None, list[Individual]]:
    """Run operator ``name`` once: ``(outputs, evaluations or None, the inputs it was given)``."""
    op = REGISTRY[name]()
    if name == "path_crossover":
        zi, zr = pop[i % len(pop)], pop[(i + 1 + i // len(pop)) % len(pop)]
        child, evals = op(problem, zi, zr, rng)
        return [child], evals, [zi, zr]
    if name == "dynamic_elite_selection":
        merged = pop + pop[: i % len(pop)] + [ind.copy() for ind in pop[:2]]
        p_size = 2 + i % (len(pop) - 1)
        return op(merged, p_size, (i % 5) / 4, rng), None, merged
    if name in ("obstacle_aware_mutation", "length_shortcut", "safety_push", "smoothness_cut", "band_polish"):
        z = pop[i % len(pop)]
        out, evals = op(problem, z, rng)
        return [out], evals, [z]
    raise AssertionError(f"operator {name!r} is new: teach tests/operators/test_operator_invariants.py to call it")


def snapshot(ind: Individual) -> tuple:
    return (ind.points.copy(), ind.clear.copy(), ind.length, ind.mindis, ind.smoothness, ind.objective,
            ind.stagnation, ind.reference, ind.exhausted)


def assert_same_snapshot(a: tuple, b: tuple) -> None:
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert a[2:] == b[2:]


@pytest.fixture(scope="module", params=["random60", "gap40"])
def world(request, maps) -> tuple[Problem, np.ndarray, list[Individual]]:
    if request.param == "random60":
        occ = maps.random_map()
        prob = maps.make_problem_fn(occ, maps.RANDOM_START, maps.RANDOM_GOAL)
    else:
        occ = maps.gap_map()
        prob = maps.make_problem_fn(occ, maps.GAP_START, maps.GAP_GOAL)
    return prob, occ, maps.population_fn(prob, 8, seed=5)


@pytest.fixture
def fresh_pop(world) -> Callable[[], list[Individual]]:
    """Independent Individuals over the world's (read-only, shared) paths."""
    prob, _, base = world

    def make() -> list[Individual]:
        return [Individual(b.points, b.clear, b.length, b.mindis, b.smoothness, b.objective, stagnation=i,
                           reference=b.objective + i) for i, b in enumerate(base)]

    return make


N_CALLS = 24


def test_registry_lists_the_six_operators_and_the_polish() -> None:
    assert set(REGISTRY) == {"path_crossover", "obstacle_aware_mutation", "dynamic_elite_selection",
                             "length_shortcut", "safety_push", "smoothness_cut", "band_polish"}
    for name, cls in REGISTRY.items():
        assert cls.name == name


@pytest.mark.parametrize("name", ALL_OPERATORS)
def test_outputs_keep_endpoints_and_feasibility(name, world, fresh_pop, checker) -> None:
    prob, occ, _ = world
    pop = fresh_pop()
    rng = np.random.default_rng(1)
    changed = 0
    for i in range(N_CALLS):
        outs, _, inputs = apply(name, prob, pop, i, rng)
        for out in outs:
            changed += all(out is not x for x in inputs)
            assert np.array_equal(out.points[0], prob.start) and np.array_equal(out.points[-1], prob.goal)
            assert prob.path_feasible(out.points)
            report = checker.check(occ, {"path": out.points.tolist()})
            assert report["feasible"], report["problems"]
    if name != "dynamic_elite_selection":
        assert changed > 0, f"{name} never produced a new path: the invariants were not exercised"


@pytest.mark.parametrize("name", ALL_OPERATORS)
def test_inputs_are_not_mutated_and_arrays_are_read_only(name, world, fresh_pop) -> None:
    prob, _, _ = world
    pop = fresh_pop()
    rng = np.random.default_rng(2)
    for i in range(N_CALLS):
        before = {id(ind): snapshot(ind) for ind in pop}
        outs, _, inputs = apply(name, prob, pop, i, rng)
        for ind in inputs:
            if id(ind) in before:  # (selection also gets copies made by ``apply``)
                assert_same_snapshot(before[id(ind)], snapshot(ind))
            assert not ind.points.flags.writeable and not ind.clear.flags.writeable
        for out in outs:
            assert not out.points.flags.writeable and not out.clear.flags.writeable
            with pytest.raises(ValueError):
                out.points[0, 0] = -1.0


@pytest.mark.parametrize("name", ALL_OPERATORS)
def test_same_seed_gives_identical_output(name, world, fresh_pop) -> None:
    prob, _, _ = world
    runs = []
    for _ in range(2):
        pop = fresh_pop()
        rng = np.random.default_rng(3)
        runs.append([apply(name, prob, pop, i, rng)[:2] for i in range(N_CALLS)])
    for (outs_a, ev_a), (outs_b, ev_b) in zip(*runs, strict=True):
        assert ev_a == ev_b
        assert len(outs_a) == len(outs_b)
        for a, b in zip(outs_a, outs_b, strict=True):
            np.testing.assert_array_equal(a.points, b.points)
            np.testing.assert_array_equal(a.clear, b.clear)
            assert a.objective == b.objective


@pytest.mark.parametrize("name", PATH_OPERATORS)
def test_different_seeds_give_different_outputs_for_random_operators(name, world, fresh_pop) -> None:
    prob, _, _ = world
    outs = []
    for seed in (10, 11):
        pop = fresh_pop()
        rng = np.random.default_rng(seed)
        outs.append([apply(name, prob, pop, i, rng)[0][0].points for i in range(N_CALLS)])
    differ = any(a.shape != b.shape or not np.array_equal(a, b) for a, b in zip(*outs, strict=True))
    assert differ == (not REGISTRY[name].deterministic)


@pytest.mark.parametrize("name", ALL_OPERATORS)
def test_cached_clearances_and_metrics_match_a_fresh_build(name, world, fresh_pop) -> None:
    prob, _, _ = world
    pop = fresh_pop()
    rng = np.random.default_rng(4)
    for i in range(N_CALLS):
        outs, _, _ = apply(name, prob, pop, i, rng)
        for out in outs:
            assert out.clear.shape == (len(out.points) - 1,)
            exact = prob.path_clearances(out.points)
            if name == "band_polish":  # its clearances are capped where no path's mindis reaches
                exact = np.minimum(exact, prob.end_clearance)
            np.testing.assert_allclose(out.clear, exact, rtol=0, atol=1e-9)
            fresh = Individual.build(prob, out.points)
            for attr in ("length", "mindis", "smoothness", "objective"):
                assert getattr(out, attr) == pytest.approx(getattr(fresh, attr), abs=1e-9), attr


@pytest.mark.parametrize("name", PATH_OPERATORS)
def test_evaluations_are_counted_for_new_paths_only(name, world, fresh_pop) -> None:
    prob, _, _ = world
    pop = fresh_pop()
    rng = np.random.default_rng(5)
    for i in range(N_CALLS):
        (out,), evals, inputs = apply(name, prob, pop, i, rng)
        assert isinstance(evals, int) and evals >= 0
        if out is inputs[0] and name != "band_polish":  # the polish scores candidates that may all lose
            assert evals == 0
        else:
            assert evals >= 1


@pytest.mark.parametrize("name", PATH_OPERATORS)
def test_children_continue_the_lineage_of_their_first_input(name, world, fresh_pop) -> None:
    prob, _, _ = world
    pop = fresh_pop()
    rng = np.random.default_rng(6)
    for i in range(N_CALLS):
        (out,), _, inputs = apply(name, prob, pop, i, rng)
        assert out.stagnation == inputs[0].stagnation
        assert out.reference == inputs[0].reference
