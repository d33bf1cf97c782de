"""Problem: feasibility against the independent checker, min_segment, endpoint validation and the
provable-unreachability test."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from habc_gym.errors import InputError, NoFeasiblePath
from habc_gym.grid.gridmap import GridMap
from habc_gym.problem import Problem


# -- path_feasible never contradicts the checker --------------------------------------------------
def checker_feasible(checker, occ, path, min_clearance=1.0) -> bool:
    return bool(checker.check(occ, {"path": np.asarray(path).tolist()}, min_clearance)["feasible"])


def perturbed_corridor_path(rng: np.random.Generator, cells: list[tuple[float, float]], jitter: float) -> np.ndarray:
    """A path through some of ``cells`` (in order), each moved by a multiple of 1/8 px up to ``jitter``."""
    inner = sorted(rng.choice(np.arange(1, len(cells) - 1), size=int(rng.integers(0, 5)), replace=False))
    pts = [cells[0]] + [cells[i] for i in inner] + [cells[-1]]
    path = np.array(pts, dtype=np.float64)
    path[1:-1] += np.round(rng.uniform(-jitter, jitter, size=(len(path) - 2, 2)) * 8) / 8
    return path


def test_path_feasible_agrees_with_checker_in_the_maze(maps, make_problem, checker) -> None:
    occ = maps.maze_map()
    prob = make_problem(occ, (3.0, 5.0), (15.0, 15.0))
    cells = [(float(x), 5.0) for x in range(3, 16)] + [(15.0, float(y)) for y in range(6, 16)]
    rng = np.random.default_rng(0)
    verdicts = []
    for i in range(300):
        path = perturbed_corridor_path(rng, cells, jitter=0.0 if i % 3 == 0 else 0.25)
        ours = prob.path_feasible(path)
        truth = checker.check(occ, {"path": path.tolist()})
        verdicts.append(ours)
        if ours:
            assert truth["feasible"], path
        elif truth["mindis"] >= 1.0 + 1e-9:
            pytest.fail(f"path_feasible rejects a path the checker accepts with mindis {truth['mindis']}: {path}")
    assert any(verdicts) and not all(verdicts)  # both kinds were seen


def test_path_feasible_agrees_with_checker_through_the_one_pixel_gap(maps, make_problem, checker) -> None:
    occ = maps.gap_map()
    prob = make_problem(occ, maps.GAP_START, maps.GAP_GOAL)
    rng = np.random.default_rng(1)
    n_ok = 0
    for _ in range(300):
        # enter and leave the 1-px gap at (20, 10) on the row, or slightly off it (grazing)
        dy = float(rng.choice([0.0, 0.0, 1 / 64, -1 / 64, 1e-9]))
        path = np.array([maps.GAP_START, (rng.uniform(8, 16), 10.0 + dy), (rng.uniform(24, 32), 10.0 + dy),
                         maps.GAP_GOAL])
        ours = prob.path_feasible(path)
        if ours:
            n_ok += 1
            assert checker_feasible(checker, occ, path)
            assert prob.mindis_exact(path) == pytest.approx(1.0, abs=1e-12)
        else:
            assert checker.check(occ, {"path": path.tolist()})["mindis"] < 1.0 + 1e-9
    assert n_ok > 50


eighths = st.integers(2 * 8, 16 * 8).map(lambda v: v / 8.0)
maze_point = st.tuples(eighths, st.integers(4 * 8, 16 * 8).map(lambda v: v / 8.0))


@settings(max_examples=120, deadline=None)
@given(inner=st.lists(maze_point, max_size=4))
def test_hypothesis_path_feasible_implies_checker_feasible(inner, maps, make_problem, checker) -> None:
    occ = maps.maze_map()
    prob = make_problem(occ, (3.0, 5.0), (15.0, 15.0))
    path = np.array([(3.0, 5.0), *inner, (15.0, 15.0)], dtype=np.float64)
    if prob.path_feasible(path):
        assert checker_feasible(checker, occ, path)
        assert prob.evaluate(path) is not None


@settings(max_examples=100, deadline=None)
@given(inner=st.lists(st.tuples(st.floats(-0.5, 59.5), st.floats(-0.5, 59.5)), max_size=5))
def test_hypothesis_random_map_path_feasible_implies_checker(inner, random_problem, random60, checker) -> None:
    path = np.array([random_problem.start, *inner, random_problem.goal], dtype=np.float64)
    ours = random_problem.path_feasible(path)
    truth = checker.check(random60, {"path": path.tolist()})
    if ours:
        assert truth["feasible"]
    else:
        assert truth["mindis"] < 1.0 + 1e-9


def test_path_feasible_requires_exact_endpoints(gap_problem) -> None:
    path = np.array([gap_problem.start, (20.0, 28.0), gap_problem.goal])
    assert gap_problem.path_feasible(path)
    moved = path.copy()
    moved[-1, 0] += 1e-9
    assert not gap_problem.path_feasible(moved)
    assert not gap_problem.path_feasible(path[::-1])
    assert not gap_problem.path_feasible(path[:1])
    assert not gap_problem.path_feasible(np.zeros((3, 3)))


def test_path_through_wall_is_infeasible(gap_problem, gap40, checker) -> None:
    path = np.array([gap_problem.start, gap_problem.goal])
    assert not gap_problem.path_feasible(path)
    assert not checker_feasible(checker, gap40, path)
    assert gap_problem.evaluate(path) is None


def test_min_clearance_above_one(make_problem, gap40) -> None:
    prob = make_problem(gap40, (5.0, 20.0), (35.0, 20.0), min_clearance=1.5)
    assert not prob.path_feasible(np.array([prob.start, (15.0, 10.0), (25.0, 10.0), prob.goal]))  # 1-px gap
    assert prob.path_feasible(np.array([prob.start, (20.0, 28.0), prob.goal]))  # 5-px gap, clearance 3


# -- min_segment ---------------------------------------------------------------------------------
def test_min_segment_makes_short_segments_infeasible(make_problem, empty40) -> None:
    prob = make_problem(empty40, (5.0, 5.0), (30.0, 5.0), min_segment=2.0)
    assert not prob.segment_feasible((10.0, 5.0), (11.0, 5.0))
    assert not prob.segment_feasible((10.0, 5.0), (11.4, 6.4))  # 1.98 px
    assert prob.segment_feasible((10.0, 5.0), (12.0, 5.0))
    assert prob.segment_feasible((10.0, 5.0), (10.0, 5.0))  # a zero-length segment is exempt
    assert not prob.path_feasible(np.array([prob.start, (6.0, 5.0), prob.goal]))
    assert prob.evaluate(np.array([prob.start, (6.0, 5.0), prob.goal])) is None
    assert prob.path_feasible(np.array([prob.start, (8.0, 5.0), prob.goal]))
    paper = make_problem(empty40, (5.0, 5.0), (30.0, 5.0))  # default 0: the paper's model
    assert paper.path_feasible(np.array([paper.start, (5.001, 5.0), paper.goal]))


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_bad_min_segment_and_min_clearance_raise(bad, empty40) -> None:
    grid = GridMap(empty40)
    with pytest.raises(InputError, match="min_segment"):
        Problem(grid, (5, 5), (30, 30), min_segment=bad)
    with pytest.raises(InputError, match="min_clearance"):
        Problem(grid, (5, 5), (30, 30), min_clearance=bad)
    with pytest.raises(InputError, match="min_clearance"):
        Problem(grid, (5, 5), (30, 30), min_clearance=0.0)


# -- endpoint validation ---------------------------------------------------------------------------
BAD_POINTS = [
    pytest.param((-3.0, 5.0), "off the map", "-3", id="off-left"),
    pytest.param((5.0, 45.0), "off the map", "45", id="off-bottom"),
    pytest.param((20.0, 15.0), "inside an obstacle", "20", id="in-wall"),
    pytest.param((19.0, 15.0), "clearance", "19", id="too-close"),  # 1 px from the wall, min 1.5
    pytest.param((math.nan, 5.0), "finite", "nan", id="nan"),
    pytest.param((math.inf, 5.0), "finite", "inf", id="inf"),
    pytest.param((1.0, 2.0, 3.0), "two", "3", id="three-numbers"),
]


@pytest.mark.parametrize("which", ["start", "goal"])
@pytest.mark.parametrize(("point", "phrase", "value"), BAD_POINTS)
def test_bad_endpoint_raises_one_line_input_error(which, point, phrase, value, gap40) -> None:
    good = (5.0, 20.0) if which == "goal" else (35.0, 20.0)
    kwargs = {"start": point, "goal": good} if which == "start" else {"start": good, "goal": point}
    with pytest.raises(InputError) as info:
        Problem(GridMap(gap40, source="gap.npy"), min_clearance=1.5, **kwargs)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(which)
    assert phrase in msg
    assert value in msg
    assert "expected" in msg


def test_endpoint_exactly_at_min_clearance_is_accepted(gap40) -> None:
    prob = Problem(GridMap(gap40), (19.0, 15.0), (0.0, 0.0))  # both exactly 1 px from an obstacle
    assert prob.clearance(prob.start) == 1.0 and prob.clearance(prob.goal) == 1.0
    assert not prob.start.flags.writeable and not prob.goal.flags.writeable


# -- provable unreachability ------------------------------------------------------------------------
def test_walled_off_goal_is_provably_unreachable(maps, make_problem) -> None:
    prob = make_problem(maps.blocked_goal_map(), maps.BOX_START, maps.BOX_GOAL)
    assert prob.provably_unreachable()
    with pytest.raises(NoFeasiblePath, match="unreachable"):
        prob.require_reachable()


def test_one_pixel_corridor_is_not_unreachable(maps, make_problem, checker) -> None:
    occ = maps.corridor_goal_map()
    prob = make_problem(occ, maps.BOX_START, maps.BOX_GOAL)
    assert not prob.provably_unreachable()
    prob.require_reachable()
    # the corridor really is usable: a path along x = 30 has mindis exactly 1
    path = np.array([maps.BOX_START, (30.0, 5.0), maps.BOX_GOAL])
    assert prob.path_feasible(path)
    assert checker.check(occ, {"path": path.tolist()})["mindis"] == pytest.approx(1.0, abs=1e-12)
    # ... and a clearance of 1.5 px cannot pass it, nor be proved impossible by the over-approximation
    wide = make_problem(occ, maps.BOX_START, maps.BOX_GOAL, min_clearance=1.5)
    assert not wide.path_feasible(path)


def test_same_component_is_not_unreachable(make_problem, empty40, gap40) -> None:
    assert not make_problem(empty40, (1.0, 1.0), (38.0, 38.0)).provably_unreachable()
    assert not make_problem(gap40, (5.0, 20.0), (35.0, 20.0)).provably_unreachable()


def test_large_clearance_closes_the_gaps(make_problem, gap40) -> None:
    # the 5-px gap leaves at most 3 px of clearance: with 4 px nothing can pass
    prob = make_problem(gap40, (5.0, 20.0), (35.0, 20.0), min_clearance=4.0)
    assert prob.provably_unreachable()


@pytest.mark.parametrize("start", [(39.5, 20.0), (20.0, 39.5)])
def test_unreachable_check_at_the_far_map_edge(start, make_problem, empty40) -> None:
    prob = make_problem(empty40, start, (5.0, 5.0), min_clearance=0.5)
    assert prob.clearance(prob.start) == 0.5
    assert not prob.provably_unreachable()


@pytest.mark.parametrize("waypoint", [(math.nan, 10.0), (math.inf, 10.0), (10.0, -math.inf), (1e300, 10.0)],
                         ids=["nan", "inf", "-inf", "1e300"])
def test_non_finite_or_far_off_map_waypoint_is_infeasible(waypoint, make_problem, empty40, checker) -> None:
    prob = make_problem(empty40, (5.0, 5.0), (30.0, 30.0))
    path = np.array([prob.start, waypoint, prob.goal])
    if not np.isfinite(path).all():
        assert not checker.check(empty40, {"path": path.tolist()})["feasible"]
    assert prob.segment_check(prob.start, waypoint) == -1.0
    assert not prob.path_feasible(path)
    assert prob.evaluate(path) is None


def test_far_off_map_waypoint_is_infeasible(make_problem, empty40) -> None:
    prob = make_problem(empty40, (5.0, 5.0), (30.0, 30.0))
    for waypoint in [(50.0, 10.0), (-1.0, 10.0), (10.0, 39.6), (1e6, 10.0)]:
        assert prob.segment_check(prob.start, waypoint) == -1.0
        assert not prob.path_feasible(np.array([prob.start, waypoint, prob.goal]))
