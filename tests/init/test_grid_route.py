"""The pulled grid route: feasible where sampling fails, short, and what bridges the roadmap."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from habc_gym.api import resolve_map
from habc_gym.bound import lower_bound
from habc_gym.grid.gridmap import GridMap
from habc_gym.init import Roadmap, RRTStar
from habc_gym.init.roadmap import grid_route
from habc_gym.problem import Problem

REPO_ROOT = Path(__file__).resolve().parents[2]
#: (map, start, goal, the scenario's optimal length: 8-connected, no corner cutting)
NARROW = [("maze512-1-0.map", (161, 461), (166, 475), 401.0), ("random512-35-1.map", (75, 60), (507, 258), 627.421)]


def test_the_route_through_a_one_pixel_corridor_is_feasible_and_exact_at_the_ends(maps, checker) -> None:
    occ = maps.maze_map()
    start = (maps.MAZE_ROW_X[0], maps.MAZE_ROW)
    goal = (maps.MAZE_COL, maps.MAZE_COL_Y[1])
    problem = Problem(GridMap(occ), start, goal)
    path = grid_route(problem)
    assert path is not None and path[0].tolist() == list(start) and path[-1].tolist() == list(goal)
    assert checker.check(occ, {"path": path.tolist()})["feasible"]
    # pulled taut: an L corridor is two segments
    assert len(path) == 3


@pytest.mark.parametrize(("name", "start", "goal", "optimal"), NARROW)
def test_on_narrow_maps_the_route_is_feasible_and_no_longer_than_the_grid_optimum(name: str, start, goal,
                                                                                  optimal: float) -> None:
    problem = Problem(resolve_map(REPO_ROOT / "maps" / name), start, goal)
    rrt = RRTStar(rrt_iterations=4000, rrt_bidirectional=True, rrt_medial_share=0.8)
    assert rrt(problem, np.random.default_rng(0)) is None
    path = grid_route(problem)
    assert path is not None and problem.path_feasible(path)
    length = float(np.hypot(*np.diff(path, axis=0).T).sum())
    # the scenario's optimal chain is one of the chains searched (its diagonals clear 1 px), and
    # pulling only shortens
    assert lower_bound(problem).length <= length <= optimal + 1e-6
    roadmap = Roadmap(problem, spacing=10.0, radius=25.0)
    assert roadmap.connected
    shortest = roadmap.shortest(roadmap.lengths)
    assert float(np.hypot(*np.diff(shortest, axis=0).T).sum()) <= length + 1e-9  # the route is in the roadmap


def test_no_route_when_no_chain_of_clear_cells_exists() -> None:
    occ = np.zeros((20, 20), dtype=bool)
    occ[:, 10] = True
    occ[7, 10] = False  # a gap whose centre clears 1 px, but its neighbours' do not: 0 px either side
    occ[7, 9] = occ[7, 11] = True
    assert grid_route(Problem(GridMap(occ), (3, 3), (16, 16))) is None


def test_the_route_keeps_a_larger_min_clearance(maps) -> None:
    occ = maps.random_map(seed=2, density=0.06)
    problem = Problem(GridMap(occ), maps.RANDOM_START, maps.RANDOM_GOAL, min_clearance=1.5)
    path = grid_route(problem)
    assert path is not None
    assert problem.mindis_exact(path) >= 1.5 - 1e-12
    assert math.dist(path[0], problem.start) == 0.0 and math.dist(path[-1], problem.goal) == 0.0


@pytest.mark.parametrize(("name", "start", "goal", "optimal"), NARROW)
def test_under_a_deadline_the_route_and_the_roadmap_are_the_same_or_none(name: str, start, goal, optimal: float,
                                                                          monkeypatch) -> None:
    """Under a deadline the grid route is searched a slice at a time and the roadmap's pairs are
    checked a slice at a time: the same route, the same roadmap, the same cost tally; a deadline
    that passes stops them (RoadmapTimeout), and a source then has a roadmap joining nothing,
    keeping none for the next runs."""
    import time

    from habc_gym.init import RoadmapRestart
    from habc_gym.init import roadmap as roadmap_module

    problem = Problem(resolve_map(REPO_ROOT / "maps" / name), start, goal)
    monkeypatch.setattr(roadmap_module, "GRID_POPS_PER_CALL", 777)
    monkeypatch.setattr(roadmap_module, "PAIRS_PER_CALL", 50)
    whole = grid_route(problem)
    np.testing.assert_array_equal(grid_route(problem, time.perf_counter() + 600), whole)
    with pytest.raises(roadmap_module.RoadmapTimeout):
        grid_route(problem, time.perf_counter() - 1)
    plain = Roadmap(problem, 10.0, 25.0)
    late = Roadmap(problem, 10.0, 25.0, deadline=time.perf_counter() + 600)
    np.testing.assert_array_equal(plain.edges, late.edges)
    np.testing.assert_array_equal(plain.xy, late.xy)
    np.testing.assert_array_equal(plain.tally, late.tally)
    fresh = Problem(resolve_map(REPO_ROOT / "maps" / name), start, goal)
    source = RoadmapRestart(RRTStar(), deadline=time.perf_counter() - 1)
    cut = source.roadmap(fresh)
    assert not cut.connected and len(cut.edges) == 0 and not source.built(fresh)
    assert source.draw(fresh, np.random.default_rng(0)) is None
