"""Each operator's own contract (Algorithms 3, 4 and 6 as docs/paper.md reads them)."""

from __future__ import annotations

import math
from types import ModuleType

import numpy as np
import pytest

from habc_gym.geometry import kernels, reference
from habc_gym.grid.gridmap import GridMap
from habc_gym.individual import Individual
from habc_gym.operators import (
    DynamicEliteSelection,
    LengthShortcut,
    ObstacleAwareMutation,
    PathCrossover,
    SafetyPush,
    SmoothnessCut,
)
from habc_gym.problem import Problem


class ScriptedRng:
    """A stand-in generator whose ``integers`` returns scripted values (and records its bounds)."""

    def __init__(self, ints: list[int]) -> None:
        self.ints = list(ints)
        self.calls: list[tuple[int, int]] = []

    def integers(self, low: int, high: int) -> int:
        self.calls.append((low, high))
        value = self.ints.pop(0)
        assert low <= value < high, f"scripted {value} outside [{low}, {high})"
        return value


def build(prob: Problem, pts) -> Individual:
    pts = np.array(pts, dtype=np.float64)
    assert prob.path_feasible(pts), f"test path is infeasible: {pts}"
    return Individual.build(prob, pts)


# -- crossover -------------------------------------------------------------------------------------
def wall_problem() -> Problem:
    """40x40 with a horizontal wall (y = 19..21, x = 8..32) between start (3, 20) and goal (37, 20)."""
    occ = np.zeros((40, 40), dtype=bool)
    occ[19:22, 8:33] = True
    return Problem(GridMap(occ), (3.0, 20.0), (37.0, 20.0))


ABOVE = [(3, 20), (10, 12), (14, 10), (20, 10), (28, 10), (34, 12), (37, 20)]  # 7 nodes over the wall
BELOW = [(3, 20), (10, 28), (14, 30), (20, 30), (28, 30), (34, 28), (37, 20)]  # 7 nodes under it


def test_crossover_returns_zeta_i_itself_for_short_paths(gap_problem) -> None:
    short = build(gap_problem, [gap_problem.start, (20, 28), gap_problem.goal])
    long = build(gap_problem, [gap_problem.start, (12, 27), (20, 28), (28, 28), gap_problem.goal])
    rng = np.random.default_rng(0)
    for zi, zr in ((short, long), (long, short), (short, short)):
        child, evals = PathCrossover()(gap_problem, zi, zr, rng)
        assert child is zi and evals == 0


def test_crossover_returns_zeta_i_itself_when_no_link_is_free() -> None:
    prob = wall_problem()
    zi, zr = build(prob, ABOVE), build(prob, BELOW)
    # k = l = 2: the links (1, 1), (1, 4), (4, 1), (4, 4) all cross the wall
    rng = ScriptedRng([2, 2])
    child, evals = PathCrossover()(prob, zi, zr, rng)
    assert child is zi and evals == 0
    assert rng.calls == [(1, len(ABOVE) - 2), (1, len(BELOW) - 2)]  # k in [1, n-3]: k-1 and k+2 exist


#: Hand-made cases of Algorithm 3 on the wall problem: (partner, k, l, the child worked out by hand, the other
#: child). Links are tried between nodes k-1, k+2 of zeta_i = ABOVE and l-1, l+2 of the partner.
CROSSOVER_CASES = {
    # links (1,2) 6.0, (1,5) 23.2, (4,2) 18.4, (4,5) 5.1, all free: join ABOVE[:5] to partner[5:]; the other
    # child doubles back at (33, 9) -> (28, 10) -> (34, 12)
    "shortest link": ([(3, 20), (5, 14), (10, 6), (18, 5), (26, 6), (33, 9), (36, 15), (37, 20)], 2, 3,
                      [(3, 20), (10, 12), (14, 10), (20, 10), (28, 10), (33, 9), (36, 15), (37, 20)],
                      [(3, 20), (5, 14), (10, 6), (18, 5), (26, 6), (33, 9), (28, 10), (34, 12), (37, 20)]),
    # the shortest link (2,2) (14,10)-(14,24), 14 px, crosses the wall; (5,5) (34,12)-(34,28), 16 px, passes
    # 2 px beside its end: the two children then share their worst turn and the first is shorter
    "shortest free link": ([(3, 20), (10, 28), (14, 24), (20, 30), (28, 30), (34, 28), (37, 20)], 3, 3,
                           [(3, 20), (10, 12), (14, 10), (20, 10), (28, 10), (34, 12), (34, 28), (37, 20)],
                           [(3, 20), (10, 28), (14, 24), (20, 30), (28, 30), (34, 28), (34, 12), (37, 20)]),
    # the partner passes through ABOVE's node 4: link (4,3) has length 0 and the node is not doubled
    "shared node": ([(3, 20), (6, 13), (12, 7), (28, 10), (35, 14), (37, 20)], 2, 1,
                    [(3, 20), (10, 12), (14, 10), (20, 10), (28, 10), (35, 14), (37, 20)],
                    [(3, 20), (6, 13), (12, 7), (28, 10), (34, 12), (37, 20)]),
}


@pytest.mark.parametrize("case", sorted(CROSSOVER_CASES))
def test_crossover_child_is_algorithm_3(case: str, checker: ModuleType) -> None:
    partner, k, l, child_by_hand, other_child = CROSSOVER_CASES[case]
    prob = wall_problem()
    occ = np.asarray(prob.grid.occupied)
    truth = [checker.check(occ, {"path": c}) for c in (child_by_hand, other_child)]
    assert truth[0]["feasible"] and truth[1]["feasible"] and truth[0]["objective"] < truth[1]["objective"]
    zi, zr = build(prob, ABOVE), build(prob, partner)
    zi.stagnation, zi.reference = 4, 99.0
    zr.stagnation, zr.reference = 9, 1.0
    child, evals = PathCrossover()(prob, zi, zr, ScriptedRng([k, l]))
    assert evals == 2  # both children are scored
    np.testing.assert_array_equal(child.points, np.array(child_by_hand, dtype=np.float64))
    assert child.objective == pytest.approx(truth[0]["objective"], rel=1e-12)
    assert child.stagnation == 4 and child.reference == 99.0  # continues zeta_i's lineage


def test_crossover_children_come_from_the_parents(random_problem, make_population) -> None:
    pop = make_population(random_problem, 6, seed=8)
    rng = np.random.default_rng(9)
    crossed = 0
    for t in range(60):
        zi, zr = pop[t % 6], pop[(t * 5 + 1) % 6]
        child, _ = PathCrossover()(random_problem, zi, zr, rng)
        if child is zi:
            continue
        crossed += 1
        pool_i = [tuple(p) for p in zi.points]
        pool_r = [tuple(p) for p in zr.points]
        pts = [tuple(p) for p in child.points]
        assert all(p in pool_i or p in pool_r for p in pts)
        # the child is a prefix of one parent followed by a suffix of the other
        ok = False
        for head, tail in ((pool_i, pool_r), (pool_r, pool_i)):
            for cut in range(1, len(pts)):
                if pts[:cut] == head[:cut] and pts[cut:] == tail[len(tail) - (len(pts) - cut):]:
                    ok = True
        assert ok, "child is not head[:i+1] + tail[j:]"
    assert crossed > 5


# -- mutation --------------------------------------------------------------------------------------
def test_mutation_moves_one_intermediate_node_by_half_its_clearance(random_problem, random60,
                                                                    make_population, checker) -> None:
    pop = make_population(random_problem, 4, seed=2)
    pts_obs = checker.obstacle_points(random60)
    rng = np.random.default_rng(3)
    moved_at: set[int] = set()
    short = pop[0]
    for t in range(200):
        z = pop[t % 4] if t % 2 else short
        out, evals = ObstacleAwareMutation()(random_problem, z, rng)
        if out is z:
            assert evals == 0
            continue
        assert out.points.shape == z.points.shape
        diff = np.flatnonzero(np.any(out.points != z.points, axis=1))
        assert len(diff) == 1
        k = int(diff[0])
        assert 0 < k < len(z.points) - 1
        old = z.points[k]
        clearance = checker.exact_mindis(np.array([old, old]), pts_obs)
        assert np.hypot(*(out.points[k] - old)) == pytest.approx(0.5 * clearance, abs=1e-9)
        if z is short:
            moved_at.add(k)
    assert moved_at == set(range(1, len(short.points) - 1)) or len(moved_at) > 0.6 * (len(short.points) - 2)


def test_mutation_ratio_parameter(random_problem, make_population) -> None:
    z = make_population(random_problem, 1, seed=4)[0]
    rng = np.random.default_rng(5)
    for _ in range(50):
        out, _ = ObstacleAwareMutation(mutation_ratio=0.25)(random_problem, z, rng)
        if out is not z:
            k = int(np.flatnonzero(np.any(out.points != z.points, axis=1))[0])
            expected = 0.25 * random_problem.clearance(z.points[k])
            assert np.hypot(*(out.points[k] - z.points[k])) == pytest.approx(expected, abs=1e-9)


def test_mutation_leaves_two_node_paths_alone(make_problem, empty40) -> None:
    prob = make_problem(empty40, (5.0, 5.0), (30.0, 30.0))
    z = build(prob, [prob.start, prob.goal])
    out, evals = ObstacleAwareMutation()(prob, z, np.random.default_rng(0))
    assert out is z and evals == 0


# -- selection -------------------------------------------------------------------------------------
def expected_selection(merged: list[Individual], p_size: int, epsilon: float, metric: int) -> set[bytes]:
    """Algorithm 5 written out, for one metric: the keys of the paths it keeps."""
    unique = list({ind.key(): ind for ind in reversed(merged)}.values())[::-1]
    ranked = sorted(unique, key=lambda ind: ind.objective)
    n_elite = min(p_size, max(1, math.ceil(p_size * epsilon)))
    values = np.array([ind.metric(metric) for ind in ranked])
    median = np.median(values)
    rest = sorted(ranked[n_elite:], key=lambda ind: -abs(ind.metric(metric) - median))
    return {ind.key() for ind in ranked[:n_elite] + rest[: p_size - n_elite]}


@pytest.fixture(scope="module")
def big_pop(maps) -> list[Individual]:
    prob = maps.make_problem_fn(maps.random_map(), maps.RANDOM_START, maps.RANDOM_GOAL)
    pop = maps.population_fn(prob, 16, seed=12)
    assert len({ind.key() for ind in pop}) == 16
    return pop


@pytest.mark.parametrize(("epsilon", "n_elite"), [(0.0, 1), (0.05, 1), (0.1, 1), (0.25, 3), (0.5, 5),
                                                  (0.75, 8), (0.95, 10), (1.0, 10), (1.5, 10)])
def test_selection_elite_count_and_fill(epsilon, n_elite, big_pop) -> None:
    p_size = 10
    merged = big_pop + big_pop[:5] + [ind.copy() for ind in big_pop[3:9]]  # duplicates, as in POP + children
    for seed in range(6):
        out = DynamicEliteSelection()(merged, p_size, epsilon, np.random.default_rng(seed))
        keys = [ind.key() for ind in out]
        assert len(out) == p_size
        assert len(set(keys)) == p_size, "duplicate geometry kept although 16 distinct paths exist"
        best = sorted(big_pop, key=lambda ind: ind.objective)
        assert {ind.key() for ind in best[:n_elite]} <= set(keys), "an elite is missing"
        assert best[0].key() in keys
        candidates = [expected_selection(merged, p_size, epsilon, m) for m in range(3)]
        assert set(keys) in candidates


@pytest.mark.parametrize("p_size", [1, 3, 16])
def test_selection_keeps_p_size_and_the_best(p_size, big_pop) -> None:
    for seed in range(5):
        out = DynamicEliteSelection()(list(big_pop), p_size, 0.0, np.random.default_rng(seed))
        assert len(out) == p_size
        assert min(big_pop, key=lambda ind: ind.objective).key() in {ind.key() for ind in out}


def test_selection_repeats_best_as_independent_copies_when_few_distinct(big_pop) -> None:
    merged = big_pop[:3] * 4
    out = DynamicEliteSelection()(merged, 8, 0.2, np.random.default_rng(0))
    assert len(out) == 8
    assert len({id(ind) for ind in out}) == 8, "a repeated path must be an independent object"
    assert {ind.key() for ind in out} == {ind.key() for ind in big_pop[:3]}
    best = min(big_pop[:3], key=lambda ind: ind.objective)
    assert sum(ind.key() == best.key() for ind in out) >= 2


# -- length shortcut -------------------------------------------------------------------------------
def test_length_shortcut_on_an_empty_map_goes_straight(make_problem, empty40) -> None:
    prob = make_problem(empty40, (5.0, 5.0), (30.0, 30.0))
    z = build(prob, [prob.start, (10, 20), (20, 10), (25, 28), prob.goal])
    out, evals = LengthShortcut()(prob, z, np.random.default_rng(0))
    np.testing.assert_array_equal(out.points, [prob.start, prob.goal])
    assert evals == 1 and out.length == pytest.approx(25 * math.sqrt(2))


def is_subsequence(sub: np.ndarray, seq: np.ndarray) -> bool:
    it = iter(map(tuple, seq))
    return all(any(p == q for q in it) for p in map(tuple, sub))


def test_length_shortcut_never_lengthens_nor_lowers_mindis(random_problem, gap_problem, make_population) -> None:
    shortened = 0
    for prob in (random_problem, gap_problem):
        for z in make_population(prob, 10, seed=13):
            out, evals = LengthShortcut()(prob, z, np.random.default_rng(0))
            if out is z:
                continue
            shortened += 1
            assert is_subsequence(out.points, z.points)
            assert out.length < z.length
            assert out.mindis >= z.mindis
            assert prob.mindis_exact(out.points) >= prob.mindis_exact(z.points) - 1e-12
            again, _ = LengthShortcut()(prob, out, np.random.default_rng(0))
            assert again.length <= out.length
    assert shortened >= 10


def test_length_shortcut_keeps_mindis_through_the_one_pixel_gap(maps, make_problem) -> None:
    prob = make_problem(maps.gap_map(), maps.GAP_START, maps.GAP_GOAL)
    z = build(prob, [prob.start, (10, 14), (15, 10), (20, 10), (25, 10), (30, 14), prob.goal])
    out, _ = LengthShortcut()(prob, z, np.random.default_rng(0))
    assert prob.path_feasible(out.points)
    assert out.length <= z.length and out.mindis >= z.mindis


# -- safety push -----------------------------------------------------------------------------------
def test_safety_push_moves_away_from_the_nearest_obstacle() -> None:
    occ = np.zeros((40, 40), dtype=bool)
    occ[20, 20] = True
    prob = Problem(GridMap(occ), (5.0, 21.5), (35.0, 21.5))
    z = build(prob, [prob.start, prob.goal])
    assert z.mindis == 1.5
    out, evals = SafetyPush()(prob, z, np.random.default_rng(0))
    assert evals == 1 and len(out.points) == 3
    new = out.points[1]
    assert new[0] == pytest.approx(20.0) and new[1] > 21.5  # pushed straight away from (20, 20)
    assert out.mindis > 1.5
    assert prob.mindis_exact(out.points) > 1.5


def test_safety_push_strictly_raises_mindis_when_it_changes_the_path(random_problem, gap_problem,
                                                                      make_population) -> None:
    changed = 0
    for prob in (random_problem, gap_problem):
        pop = make_population(prob, 10, seed=14)
        for z in pop:
            for _ in range(3):  # push repeatedly
                out, evals = SafetyPush()(prob, z, np.random.default_rng(0))
                if out is z:
                    assert evals == 0
                    break
                changed += 1
                assert len(out.points) in (len(z.points), len(z.points) + 1)
                assert out.mindis > z.mindis
                assert prob.mindis_exact(out.points) > prob.mindis_exact(z.points)
                z = out
    assert changed >= 10


def test_safety_push_gives_up_when_another_segment_is_as_close() -> None:
    occ = np.zeros((40, 40), dtype=bool)
    occ[20, 10] = occ[20, 30] = True
    prob = Problem(GridMap(occ), (5.0, 22.0), (35.0, 22.0))
    z = build(prob, [prob.start, (20.0, 22.0), prob.goal])  # both segments pass 2 px from an obstacle
    out, evals = SafetyPush()(prob, z, np.random.default_rng(0))
    assert out is z and evals == 0


# -- smoothness cut --------------------------------------------------------------------------------
def test_smoothness_cut_on_a_right_angle(make_problem, empty40) -> None:
    prob = make_problem(empty40, (5.0, 5.0), (20.0, 20.0))
    z = build(prob, [prob.start, (20, 5), prob.goal])
    out, evals = SmoothnessCut()(prob, z, np.random.default_rng(0))
    assert evals == 1
    np.testing.assert_allclose(out.points, [(5, 5), (16.25, 5), (20, 8.75), (20, 20)], atol=1e-12)
    assert out.smoothness == pytest.approx(math.pi / 4, abs=1e-12)


def test_smoothness_cut_lowers_the_sharpest_turn_and_stays_feasible(random_problem, gap_problem,
                                                                   make_population, checker) -> None:
    cut = 0
    for prob in (random_problem, gap_problem):
        for z in make_population(prob, 10, seed=15):
            out, evals = SmoothnessCut()(prob, z, np.random.default_rng(0))
            if out is z:
                assert evals == 0
                continue
            cut += 1
            angles = kernels.turn_angles(z.points)
            k = int(np.argmax(angles)) + 1
            new_angles = kernels.turn_angles(out.points)
            assert len(out.points) == len(z.points) + 1
            np.testing.assert_array_equal(out.points[:k], z.points[:k])
            np.testing.assert_array_equal(out.points[k + 2:], z.points[k + 1:])
            assert new_angles[k - 1] < angles[k - 1] and new_angles[k] < angles[k - 1]
            assert out.smoothness <= z.smoothness
            assert prob.path_feasible(out.points)
            # the two new points lie on the two old segments
            for q, end in ((out.points[k], z.points[k - 1]), (out.points[k + 1], z.points[k + 1])):
                assert reference.segment_distance(z.points[k], end, q[None]) < 1e-9
    assert cut >= 10


def test_smoothness_cut_at_a_u_turn(make_problem, empty40) -> None:
    prob = make_problem(empty40, (5.0, 20.0), (10.0, 20.0))
    z = build(prob, [prob.start, (30.0, 20.0), prob.goal])
    assert z.smoothness == pytest.approx(math.pi)
    out, evals = SmoothnessCut()(prob, z, np.random.default_rng(0))
    assert out is z and evals == 0  # both cut points fall on (25, 20): an exact U-turn has no corner to cut
    bent = build(prob, [prob.start, (30.0, 20.0), (10.0, 22.0), prob.goal])  # a U-turn 2 px short of exact
    assert bent.smoothness > 3.0
    out, evals = SmoothnessCut()(prob, bent, np.random.default_rng(0))
    assert evals == 1 and len(out.points) == len(bent.points) + 1 and out.smoothness < bent.smoothness
    np.testing.assert_array_equal(out.points[[0, -1]], bent.points[[0, -1]])


def test_smoothness_cut_sees_corners_with_duplicate_points(make_problem, empty40) -> None:
    prob = make_problem(empty40, (5.0, 5.0), (20.0, 20.0))
    z = build(prob, [prob.start, (20, 5), (20, 5), prob.goal])
    assert z.smoothness == pytest.approx(math.pi / 2)
    out, _ = SmoothnessCut()(prob, z, np.random.default_rng(0))
    assert out.smoothness < z.smoothness
