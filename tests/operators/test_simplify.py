"""Fewer vertices for the returned path: what :func:`simplify` and :func:`reduce_vertices` promise
(feasible, same endpoints, mindis kept, f within the tolerance; at most N vertices where shortcuts
allow), judged by exact scores and the independent checker, and the planner's settings."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig, preset
from habc_gym.errors import InputError
from habc_gym.individual import Individual
from habc_gym.init import RRTStar, grow_population
from habc_gym.operators.polish import BandPolish
from habc_gym.operators.simplify import reduce_vertices, simplify
from habc_gym.planner import HABCGA


def polished_paths(maps, occ: np.ndarray, seed: int, count: int = 3):
    prob = maps.make_problem_fn(occ, maps.RANDOM_START, maps.RANDOM_GOAL)
    paths = grow_population(prob, RRTStar(rrt_iterations=2000), count, np.random.default_rng(seed))[0]
    return prob, [BandPolish()(prob, Individual.build(prob, p), None)[0].points for p in paths]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), density=st.floats(0.0, 0.12), tol=st.sampled_from([1e-9, 1e-6, 1e-3]))
def test_hypothesis_simplify_keeps_every_promise(seed, density, tol, maps) -> None:
    occ = maps.random_map(seed=seed, density=density)
    prob, paths = polished_paths(maps, occ, seed)
    for path in paths:
        before = prob.evaluate(path, exact=True)
        out = simplify(prob, path, tol)
        after = prob.evaluate(out, exact=True)
        assert after is not None and len(out) <= len(path)
        assert np.array_equal(out[0], path[0]) and np.array_equal(out[-1], path[-1])
        assert after.mindis >= before.mindis
        assert after.objective <= before.objective + tol
        # every kept vertex is one of the input's, in order
        index = [int(np.flatnonzero((path == p).all(axis=1))[0]) for p in out]
        assert index == sorted(index)


def test_polished_paths_lose_most_of_their_vertices(maps, checker) -> None:
    occ = maps.random_map()
    prob, paths = polished_paths(maps, occ, seed=4)
    for path in paths:
        out = simplify(prob, path, 1e-6)
        assert len(out) < 0.8 * len(path)
        report = checker.check(occ, {"path": out.tolist()})
        assert report["feasible"], report["problems"]
        assert report["objective"] <= prob.evaluate(path).objective + 1e-6 + 1e-9


def test_collinear_vertices_go_and_a_corner_stays(maps) -> None:
    prob = maps.make_problem_fn(maps.empty_map(40), (5.0, 5.0), (35.0, 35.0))
    line = np.column_stack([np.linspace(5, 35, 61), np.linspace(5, 35, 61)])
    np.testing.assert_array_equal(simplify(prob, line, 1e-6), line[[0, -1]])
    corner = np.array([[5.0, 5.0], [20.0, 5.0], [35.0, 5.0], [35.0, 20.0], [35.0, 35.0]])
    prob2 = maps.make_problem_fn(maps.empty_map(40), (5.0, 5.0), (35.0, 35.0))
    out = simplify(prob2, corner, 1e-6)
    # dropping the corner would shorten the path but is a shortcut through open space: f drops, allowed
    assert prob2.evaluate(out).objective <= prob2.evaluate(corner).objective + 1e-6
    assert len(out) < len(corner)


def test_a_shortcut_that_would_lower_mindis_is_refused(maps) -> None:
    occ = maps.empty_map(40)
    occ[20, 19:22] = True  # a small block between start and goal
    prob = maps.make_problem_fn(occ, (5.0, 20.0), (35.0, 20.0))
    around = np.array([[5.0, 20.0], [20.0, 10.0], [35.0, 20.0]])
    m = prob.evaluate(around).mindis
    out = simplify(prob, around, 10.0)  # even a large tolerance keeps the clearance
    assert prob.evaluate(out) is not None and prob.evaluate(out).mindis >= m
    np.testing.assert_array_equal(out, around)


def test_zero_tolerance_returns_the_path_as_it_is(maps) -> None:
    prob, paths = polished_paths(maps, maps.random_map(), seed=1, count=1)
    np.testing.assert_array_equal(simplify(prob, paths[0], 0.0), paths[0])


@pytest.mark.parametrize("cap", [2, 5, 12, 40])
def test_reduce_vertices_stays_feasible_and_under_the_cap(cap, maps, checker) -> None:
    occ = maps.random_map(density=0.05)
    prob, paths = polished_paths(maps, occ, seed=3, count=2)
    for path in paths:
        out = reduce_vertices(prob, path, cap)
        assert prob.evaluate(out) is not None
        assert np.array_equal(out[0], path[0]) and np.array_equal(out[-1], path[-1])
        if len(out) > cap:  # then no vertex left can go: every shortcut over one is infeasible
            assert not any(prob.segment_feasible(out[i - 1], out[i + 1]) for i in range(1, len(out) - 1))
        if cap >= 12:
            assert len(out) <= cap
        assert checker.check(occ, {"path": out.tolist()})["feasible"]


def test_reduce_vertices_cannot_go_below_what_the_corridor_needs(maps) -> None:
    occ = maps.maze_map()
    start, goal = (3.0, 5.0), (15.0, 15.0)
    prob = maps.make_problem_fn(occ, start, goal)
    path = np.array([start, (9.0, 5.0), (15.0, 5.0), (15.0, 10.0), goal])
    out = reduce_vertices(prob, path, 2)
    np.testing.assert_array_equal(out, [start, (15.0, 5.0), goal])  # the L's corner must stay


@pytest.mark.parametrize(("key", "value"), [("simplify_tolerance", -1.0), ("simplify_tolerance", math.nan),
                                            ("simplify_tolerance", math.inf), ("max_vertices", 1),
                                            ("max_vertices", 2.5), ("max_vertices", True)])
def test_bad_settings_are_refused(key, value) -> None:
    with pytest.raises(InputError, match=key):
        PlannerConfig().replace(**{key: value})


def test_presets_simplify_in_fast_only() -> None:
    assert preset("fast").simplify_tolerance == 1e-6
    assert preset("paper").simplify_tolerance == 0.0 == PlannerConfig().simplify_tolerance
    assert preset("paper").max_vertices is None is preset("fast").max_vertices


def test_the_planner_simplifies_after_the_search_and_the_polish(maps, checker) -> None:
    occ = maps.random_map()
    prob = maps.make_problem_fn(occ, maps.RANDOM_START, maps.RANDOM_GOAL)
    config = preset("fast").replace(rrt_iterations=2000, vertex_density=None)
    plain = HABCGA(prob, config.replace(simplify_tolerance=0.0), Budget(generations=20), seed=2).run()
    planner = HABCGA(prob, config, Budget(generations=20), seed=2)
    simple = planner.run()
    assert plain.simplify is None and simple.simplify is not None
    assert [h["objective"] for h in simple.history] == [h["objective"] for h in plain.history]
    assert simple.polish == {**plain.polish, "seconds": simple.polish["seconds"]}
    assert simple.simplify["vertices_before"] == plain.vertices > simple.vertices
    assert simple.simplify["objective_before"] == plain.objective
    assert simple.objective <= plain.objective + 1e-6
    assert simple.mindis >= plain.mindis
    assert simple.seconds >= simple.simplify["seconds"] > 0
    report = checker.check(occ, simple.to_dict())
    assert report["ok"], report["problems"]
    np.testing.assert_array_equal(planner.result().path, simple.path)  # computed once, returned again
    capped = HABCGA(prob, config.replace(max_vertices=6), Budget(generations=20), seed=2).run()
    assert capped.vertices < simple.vertices and capped.simplify["max_vertices"] == 6
    if capped.vertices > 6:  # a greedy bound: then no single vertex can go
        out = capped.path
        assert not any(prob.segment_feasible(out[i - 1], out[i + 1]) for i in range(1, len(out) - 1))
    assert checker.check(occ, capped.to_dict())["ok"]
    # the default: about one vertex per px, f rising as little as that needs
    from habc_gym.operators.simplify import THIN_LAST

    thin = HABCGA(prob, config.replace(vertex_density=1.0), Budget(generations=20), seed=2).run()
    assert thin.simplify["vertex_density"] == 1.0 and thin.simplify["vertices_before"] == plain.vertices
    assert thin.vertices <= max(math.ceil(plain.length), simple.vertices)
    assert thin.objective <= plain.objective * (1 + THIN_LAST) + 1e-6
    assert checker.check(occ, thin.to_dict())["ok"]


# -- thin: about `density` vertices per px, f rising as little as that needs ----------------------
def test_drop_pass_is_the_plain_pass(maps) -> None:
    """The numba pass of ``thin`` keeps exactly the vertices the plain-Python pass keeps."""
    from habc_gym.operators._simplify_kernels import drop_pass
    from habc_gym.operators.simplify import _pass

    occ = maps.random_map(seed=5)
    prob, paths = polished_paths(maps, occ, seed=5)
    w = prob.weights
    for path in paths:
        clear = prob.path_clearances_capped(path)
        f0 = prob.evaluate(path).objective
        for rise, need, target in ((1e-6, float(clear.min()), 2), (1e-2, prob.min_clearance, 2),
                                   (5e-2, prob.min_clearance, len(path) // 3)):
            keep = drop_pass(prob.geometry.args, path, clear, f0 + rise, need, prob.end_clearance, target,
                             w.length, w.safety, w.smoothness)
            np.testing.assert_array_equal(path[keep], _pass(prob, path, clear, f0 + rise, need, target))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), density=st.floats(0.0, 0.12), per_px=st.sampled_from([0.2, 0.5, 1.0]))
def test_hypothesis_thin_keeps_every_promise(seed, density, per_px, maps, checker) -> None:
    from habc_gym.operators.simplify import THIN_CHEAP, THIN_LAST, thin

    occ = maps.random_map(seed=seed, density=density)
    prob, paths = polished_paths(maps, occ, seed)
    for path in paths:
        before = prob.evaluate(path, exact=True)
        out = thin(prob, path, per_px, floor=1e-6)
        after = prob.evaluate(out, exact=True)
        assert after is not None and len(out) <= len(path)
        assert np.array_equal(out[0], path[0]) and np.array_equal(out[-1], path[-1])
        index = [int(np.flatnonzero((path == p).all(axis=1))[0]) for p in out]
        assert index == sorted(index)  # a subset of the input's vertices, in order
        assert after.objective <= before.objective * (1 + THIN_LAST) + 1e-9
        if len(out) > max(2, math.ceil(per_px * before.length)):  # out of reach: nothing dear was paid
            assert after.objective <= before.objective * (1 + THIN_CHEAP) + 1e-6 + 1e-9
        report = checker.check(occ, {"path": out.tolist(), "objective": after.objective})
        assert report["feasible"], report["problems"]


def test_thin_reaches_the_density_on_a_densely_polished_path(maps) -> None:
    """A polished path sharing its turns among ten or more vertices per px comes down to about one
    per px when ``f`` may rise enough, by less than the largest turn would have to (its turning over
    the count); under the default ``max_rise`` (0.1 % of ``f``) it never rises more, and keeps at
    least as many vertices."""
    from habc_gym.geometry import kernels
    from habc_gym.operators.simplify import THIN_LAST, thin

    occ = maps.random_map(seed=2, density=0.04)
    prob, paths = polished_paths(maps, occ, seed=2)
    dense = max(paths, key=lambda p: len(p) / prob.evaluate(p).length)
    before = prob.evaluate(dense)
    assert len(dense) > 3 * before.length
    out = thin(prob, dense, 1.0, floor=1e-6, max_rise=0.05)
    after = prob.evaluate(out)
    assert len(out) <= math.ceil(before.length) + 1
    turning = float(kernels.turn_angles(dense).sum())
    assert after.objective - before.objective <= 2.0 * turning / len(out)
    default = thin(prob, dense, 1.0, floor=1e-6)
    assert THIN_LAST == 1e-3 and len(out) <= len(default) < len(dense)
    assert prob.evaluate(default).objective <= before.objective * (1 + THIN_LAST) + 1e-9
