"""The coarse first path (habc_gym.init.coarse) and the laziness of the per-problem structures
under a seconds budget. No test asserts a speed: each checks a path's feasibility, what is built
and what stays bit-identical."""

from __future__ import annotations

import time

import numpy as np
import pytest

from habc_gym import planner as planner_module
from habc_gym.budget import Budget, affords
from habc_gym.config import preset
from habc_gym.errors import InputError
from habc_gym.grid.gridmap import GridMap
from habc_gym.init import RoadmapRestart, RRTStar, grow_population, population
from habc_gym.init.coarse import CoarseGrid, block_clearance, block_size, coarse_routes, pull_taut
from habc_gym.operators.simplify import simplify
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem


def dots_map(side: int = 240, seed: int = 0, count: int = 30, grow: int = 6) -> np.ndarray:
    """Random dots grown into discs (the kind of map benchmarks/bench_large.py generates)."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[:side, :side]
    occ = np.zeros((side, side), dtype=bool)
    for y, x in rng.integers(20, side - 20, (count, 2)):
        occ |= (yy - y) ** 2 + (xx - x) ** 2 <= grow * grow
    return occ


@pytest.fixture(scope="module")
def dots() -> Problem:
    return Problem(GridMap(dots_map()), (5.0, 5.0), (234.0, 233.0))


def test_block_clearance_is_the_least_clearance_of_each_block(dots: Problem) -> None:
    clear = dots.field.map_clearance
    got = block_clearance(clear, 7)
    assert got.shape == (35, 35)  # ceil(240 / 7): the edge blocks hold fewer cells
    for r, c in ((0, 0), (12, 30), (34, 34), (34, 3)):
        assert got[r, c] == clear[7 * r:7 * r + 7, 7 * c:7 * c + 7].min()
    assert block_size(4000, 4000) == 8 and block_size(100, 100) == 2


def test_coarse_paths_join_start_and_goal_and_are_feasible(dots: Problem, checker) -> None:
    paths = coarse_routes(dots)
    assert len(paths) >= 2
    for path in paths:
        assert dots.path_feasible(path)
        report = checker.check(dots.grid.occupied, {"path": path.tolist()})
        assert report["feasible"]
        assert abs(report["objective"] - dots.evaluate(path).objective) <= 1e-9
    # the widest margin first: its path clears more than the last one (margin 0)
    assert dots.evaluate(paths[0]).mindis > dots.evaluate(paths[-1]).mindis
    for k in ("may_be_free", "_start_component", "sampling_cells", "medial_cells"):
        assert not dots.built(k)  # it never needs RRT*'s arrays


def test_every_segment_of_a_margin_route_clears_the_margin_away_from_the_ends(dots: Problem) -> None:
    path = CoarseGrid(dots, 6).route(3.0)
    assert path is not None
    clear = dots.path_clearances(path)
    assert (clear[1:-1] >= dots.min_clearance + 3.0).all()  # the two end links need only be feasible
    assert (clear >= dots.min_clearance).all()


def test_a_straight_segment_is_the_whole_answer_on_an_empty_map() -> None:
    problem = Problem(GridMap(np.zeros((50, 50), dtype=bool)), (3.0, 4.0), (45.0, 40.0))
    (path,) = coarse_routes(problem)
    assert np.array_equal(path, [problem.start, problem.goal])


def test_a_passage_narrower_than_a_block_gives_the_cells_route(gap40, make_problem, checker) -> None:
    """No block passes a 1 px gap; the cells clearing min_clearance do (level_route), and a wall
    without a gap gives nothing."""
    wall = gap40.copy()
    wall[26:31, 20] = True  # only the 1 px gap is left
    problem = make_problem(wall, (5.0, 20.0), (35.0, 20.0))
    assert all(not CoarseGrid(problem, b).joins(0.0) for b in (2, 3))
    (path,) = coarse_routes(problem)
    report = checker.check(wall, {"start": [5.0, 20.0], "goal": [35.0, 20.0], "path": path.tolist()})
    assert report["feasible"] and report["mindis"] == pytest.approx(1.0)
    shut = wall.copy()
    shut[10, 20] = True
    assert coarse_routes(make_problem(shut, (5.0, 20.0), (35.0, 20.0))) == []


def test_pull_taut_keeps_the_ends_and_checks_every_segment(dots: Problem) -> None:
    path = CoarseGrid(dots, 4).route(0.0)
    assert path is not None
    dense = np.vstack([np.linspace(a, b, 9)[:-1] for a, b in zip(path[:-1], path[1:], strict=True)] + [path[-1:]])
    taut = pull_taut(dots, dense)
    assert np.array_equal(taut[0], dense[0]) and np.array_equal(taut[-1], dense[-1])
    assert all((dense == v).all(axis=1).any() for v in taut)  # a subsequence of the input's points
    assert len(taut) < len(dense) and (dots.path_clearances(taut) >= 0).all()


def test_structures_report_when_they_are_built(random_problem) -> None:
    problem = Problem(random_problem.grid, random_problem.start, random_problem.goal)
    rrt = RRTStar(rrt_iterations=500, rrt_medial_share=0.5)
    assert not problem.built("sampling_cells") and not rrt.ready(problem)
    problem.sampling_cells  # noqa: B018 - builds it
    assert problem.built("sampling_cells") and problem.built("_start_component") and not rrt.ready(problem)
    problem.medial_cells  # noqa: B018
    assert rrt.ready(problem)
    assert RRTStar(rrt_sample_free=False).ready(Problem(problem.grid, problem.start, problem.goal))
    with pytest.raises(InputError, match="structure"):
        problem.built("field")
    source = RoadmapRestart(fallback=rrt)
    assert not source.built(problem)
    source.roadmap(problem)
    assert source.built(problem)


def test_affords_reads_no_clock_without_a_deadline() -> None:
    assert affords(None, 1e9)
    assert affords(time.perf_counter() + 60.0, 1.0) and not affords(time.perf_counter() + 0.5, 1.0)


def _unaffordable(problem: Problem) -> Problem:
    """A copy of ``problem`` whose distance field claims to have taken a day: no seconds budget
    can afford its per-problem structures."""
    copy = Problem(problem.grid, problem.start, problem.goal)
    copy.field_seconds = 86400.0
    return copy


def test_an_unaffordable_deadline_starts_the_population_from_coarse_paths(dots: Problem) -> None:
    problem = _unaffordable(dots)
    soon = time.perf_counter() + 30.0
    paths, _ = grow_population(problem, RRTStar(rrt_iterations=3000), 6, np.random.default_rng(0),
                               soft_deadline=soon, deadline=soon + 30.0, quick=coarse_routes)
    found = coarse_routes(problem)
    assert len(paths) == 6 and all(problem.path_feasible(p) for p in paths)
    assert all(np.array_equal(a, b) for a, b in zip(paths, found, strict=False))  # the coarse paths first
    assert not problem.built("sampling_cells")  # no RRT* run: the rest are copies


def test_an_affordable_deadline_leaves_the_rrt_population_as_it_was(dots: Problem) -> None:
    problem = Problem(dots.grid, dots.start, dots.goal)
    far = time.perf_counter() + 600.0
    with_quick, _ = grow_population(problem, RRTStar(rrt_iterations=3000), 4, np.random.default_rng(0),
                                    soft_deadline=far, deadline=far, quick=coarse_routes)
    without, _ = grow_population(problem, RRTStar(rrt_iterations=3000), 4, np.random.default_rng(0))
    assert all(np.array_equal(a, b) for a, b in zip(with_quick, without, strict=True))


def test_a_large_map_starts_from_its_first_coarse_path_copied(dots: Problem, monkeypatch) -> None:
    """A large map: the first path at once (the widest margin's coarse route), copied; RRT*'s
    arrays are not built for it, however much time is left (the planner's restarts and corridors
    bring the rest after the first paths)."""
    monkeypatch.setattr(population, "QUICK_CELLS", dots.grid.height * dots.grid.width)  # dots counts as large
    problem = Problem(dots.grid, dots.start, dots.goal)
    far = time.perf_counter() + 600.0
    paths, _ = grow_population(problem, RRTStar(rrt_iterations=3000), 6, np.random.default_rng(0),
                               soft_deadline=far, deadline=far, quick=coarse_routes)
    first = coarse_routes(problem)[0]
    assert len(paths) == 6 and all(np.array_equal(p, first) for p in paths)
    assert problem.path_feasible(first) and not problem.built("sampling_cells")


def _population_holds(planner: HABCGA, path: np.ndarray) -> bool:
    return any(np.array_equal(ind.points, path) for ind in planner.population)


def test_a_large_map_whose_roadmap_is_affordable_starts_from_its_corridors_and_its_coarse_path(
        dots: Problem, monkeypatch) -> None:
    """Below the level routes' size, with time for the roadmap: the corridors come first (none
    deferred to the first generation), and the coarse first path joins them."""
    for module in (planner_module, population):  # dots counts as large
        monkeypatch.setattr(module, "QUICK_CELLS", dots.grid.height * dots.grid.width)
    problem = Problem(dots.grid, dots.start, dots.goal)
    planner = HABCGA(problem, preset("fast").replace(pop_size=8), Budget(seconds=60.0), seed=0)
    assert planner._deferred
    planner.initialise()
    assert not planner._deferred and planner.sources.roadmap.built(problem)
    corridors = planner.sources.corridors.paths(problem)
    assert corridors and all(_population_holds(planner, c) for c in corridors)
    assert _population_holds(planner, coarse_routes(problem)[0])


def test_a_large_map_whose_roadmap_is_not_affordable_starts_from_its_coarse_path_alone(
        dots: Problem, monkeypatch) -> None:
    for module in (planner_module, population):
        monkeypatch.setattr(module, "QUICK_CELLS", dots.grid.height * dots.grid.width)
    monkeypatch.setattr(RoadmapRestart, "affordable", lambda self, problem: False)
    problem = Problem(dots.grid, dots.start, dots.goal)
    planner = HABCGA(problem, preset("fast").replace(pop_size=8), Budget(seconds=60.0), seed=0)
    planner.initialise()
    first = coarse_routes(problem)[0]
    assert planner._deferred and not planner.sources.roadmap.built(problem)
    assert all(np.array_equal(ind.points, first) for ind in planner.population)


def test_a_seconds_budget_run_with_unaffordable_structures_builds_none_and_returns_a_feasible_path(
        dots: Problem, checker) -> None:
    problem = _unaffordable(dots)
    planner = HABCGA(problem, preset("fast").replace(pop_size=8, stag_max=1), Budget(seconds=3.0), seed=0)
    result = planner.run()
    assert result.generations > 0 and problem.path_feasible(np.asarray(result.path))
    report = checker.check(problem.grid.occupied, {"path": np.asarray(result.path).tolist()})
    assert report["feasible"] and abs(report["objective"] - result.objective) <= 1e-9
    for k in Problem.STRUCTURES:
        assert not problem.built(k)
    assert not planner.sources.roadmap.built(problem)  # restarts kept their paths instead
    assert planner.scout.roadmap is planner.sources.restarts and planner.sources.roadmap.deadline is not None


def test_the_paper_preset_never_draws_coarse_paths(dots: Problem) -> None:
    problem = _unaffordable(dots)
    HABCGA(problem, preset("paper").replace(pop_size=4), Budget(seconds=5.0), seed=0).initialise()
    assert problem.built("sampling_cells")


def test_laziness_changes_nothing_under_a_generation_budget(dots: Problem) -> None:
    cfg = preset("fast").replace(pop_size=8, stag_max=2)
    a = HABCGA(Problem(dots.grid, dots.start, dots.goal), cfg, Budget(generations=8), seed=4).run()
    b = HABCGA(_unaffordable(dots), cfg, Budget(generations=8), seed=4).run()
    assert np.array_equal(a.path, b.path) and a.objective == b.objective and a.checks == b.checks


def test_a_simplify_past_its_deadline_returns_the_input(random_problem) -> None:
    planner = HABCGA(random_problem, preset("fast").replace(pop_size=6, simplify_tolerance=0.0, vertex_density=None),
                     Budget(generations=3), seed=2)
    path = np.asarray(planner.run().path)
    assert len(simplify(random_problem, path, 1e-6)) < len(path)
    assert np.array_equal(simplify(random_problem, path, 1e-6, deadline=time.perf_counter() - 1.0), path)
    assert np.array_equal(simplify(random_problem, path, 1e-6, deadline=time.perf_counter() + 600.0),
                          simplify(random_problem, path, 1e-6))


def _shortest_through_cells(problem: Problem, level: float) -> float:
    """Dijkstra over the cells whose centres clear ``level`` (8-connected, a diagonal step exactly
    checked), from the start to the goal through the cells next to each: the reference length of
    the level search."""
    import heapq

    from habc_gym.init.coarse import _ends

    clear = problem.field.map_clearance
    h, w = clear.shape
    dist = {}
    heap = [(float(c), int(k)) for k, c in zip(*_ends(problem, problem.start, level), strict=True)]
    heapq.heapify(heap)
    ends = dict(zip(*(a.tolist() for a in _ends(problem, problem.goal, level)), strict=True))
    best = np.inf
    while heap:
        d, k = heapq.heappop(heap)
        if k in dist:
            continue
        dist[k] = d
        if k in ends:
            best = min(best, d + ends[k])
        r, c = divmod(k, w)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr or dc) and 0 <= nr < h and 0 <= nc < w and clear[nr, nc] >= level \
                        and nr * w + nc not in dist \
                        and (not (dr and dc) or problem.segment_clears((c, r), (nc, nr), level)):
                    heapq.heappush(heap, (d + float(np.hypot(dr, dc)), nr * w + nc))
    return best


@pytest.mark.parametrize("tiles", [1, 64])
def test_the_level_search_is_shortest_at_weight_one_whatever_its_tile_pools_hold(make_problem, monkeypatch,
                                                                                tiles: int) -> None:
    """The level search keeps its cells' state in tiles made where it goes: from the fewest tiles
    (the pools grown many times; the start's cells on four) or from many, on a map whose sides are
    no multiple of a tile's, it finds
    the shortest route through the cells (a Dijkstra's length) at weight 1, its cells are
    8-connected steps through cells clearing the level, and the route is the same either way."""
    from habc_gym.init import coarse

    monkeypatch.setattr(coarse, "TILES_START", tiles)
    occ = dots_map(side=230, seed=4, count=60, grow=5)[:, :197]
    occ[56:72, 56:72] = False  # the start's cells on the corner of four tiles
    problem = make_problem(occ, (63.0, 64.0), (193.0, 226.0))
    level = 2.0
    cells, length = coarse.level_chain(problem, level, 1.0)
    assert length == pytest.approx(_shortest_through_cells(problem, level), abs=1e-3)
    clear = problem.field.map_clearance
    assert (clear[cells[:, 0], cells[:, 1]] >= level).all()
    assert (np.abs(np.diff(cells, axis=0)).max(axis=1) == 1).all()
    for weight in (1.2, 1.5):
        monkeypatch.setattr(coarse, "TILES_START", 1)
        few = coarse.level_chain(problem, level, weight)
        monkeypatch.setattr(coarse, "TILES_START", 1024)
        many = coarse.level_chain(problem, level, weight)
        assert np.array_equal(few[0], many[0]) and few[1] == many[1] <= weight * length + 1e-3


def test_level_routes_clear_their_level_and_the_neck_is_the_highest_joined(make_problem, checker) -> None:
    """A route through the cells clearing a level clears it (checked by the independent checker);
    the neck level is the highest at which such cells join start and goal; LevelRoutes serve
    seconds budgets on large maps alone."""
    import time

    from habc_gym.init.coarse import LevelRoutes, level_route, levels, neck_level

    occ = np.zeros((60, 80), dtype=bool)
    occ[:, 40] = True
    occ[10:13, 40] = False  # a 3 px door (its middle clears 2 px)
    occ[40:45, 40] = False  # a 5 px door (3 px)
    problem = make_problem(occ, (10.0, 30.0), (70.0, 30.0))
    assert levels(problem)[0] == pytest.approx(problem.end_clearance)
    top = neck_level(problem)
    assert top == pytest.approx(3.0)
    for level in (top, 2.0, 1.0):
        path = level_route(problem, level)
        report = checker.check(occ, {"start": [10.0, 30.0], "goal": [70.0, 30.0], "path": path.tolist()})
        assert report["feasible"] and report["mindis"] >= level - 1e-9
    assert level_route(problem, 3.2) is None
    far = time.perf_counter() + 60.0
    assert LevelRoutes().paths(problem, far) == []  # a small map: the corridors serve it
    assert LevelRoutes(min_cells=0).paths(problem, None) == []  # no seconds budget: none
    routes = LevelRoutes(min_cells=0).paths(problem, far)
    clear = [problem.exact_metrics(p).mindis for p in routes]
    assert 3 <= len(routes) <= 4 and max(clear) >= 3.0 - 1e-9 and all(m >= 1.0 for m in clear)
