"""The corridor ladder (habc_gym.init.corridor): which corridor it picks, what it keeps, what it costs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from habc_gym import planner as planner_module
from habc_gym.budget import Budget
from habc_gym.config import preset
from habc_gym.grid.gridmap import GridMap
from habc_gym.init import RRTStar
from habc_gym.init.corridor import _CORRIDORS, CorridorRestart, Corridors, CorridorSource, _same
from habc_gym.init.roadmap import RoadmapRestart
from habc_gym.objective import Weights
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem

#: Two doors in a wall at x = 60 of a 120 x 90 room: a 3 px door on the straight line (y 44..46)
#: and a 21 px door far below it (y 66..86). Start and goal are 12 px clear of everything.
WALL_X, NARROW, WIDE = 60, (44, 46), (66, 86)
START, GOAL = (20.0, 45.0), (100.0, 45.0)


def doors() -> np.ndarray:
    occ = np.zeros((90, 120), dtype=bool)
    occ[:, WALL_X - 1:WALL_X + 2] = True
    occ[NARROW[0]:NARROW[1] + 1, WALL_X - 1:WALL_X + 2] = False
    occ[WIDE[0]:WIDE[1] + 1, WALL_X - 1:WALL_X + 2] = False
    return occ


def problem(weights: Weights | None = None) -> Problem:
    return Problem(GridMap(doors()), START, GOAL, weights=weights)


def source(seeds: int = 4, **settings: object) -> CorridorSource:
    cfg = preset("fast")
    return CorridorSource.from_config(cfg.replace(corridor_seeds=seeds, **settings),
                                      roadmaps=RoadmapRestart.from_config(cfg, fallback=RRTStar.from_config(cfg)))


def through(path: np.ndarray, rows: tuple[int, int]) -> bool:
    """True when the polyline crosses the wall's line x = WALL_X between ``rows``."""
    for a, b in zip(path[:-1], path[1:], strict=True):
        if (a[0] - WALL_X) * (b[0] - WALL_X) <= 0 and a[0] != b[0]:
            y = a[1] + (WALL_X - a[0]) / (b[0] - a[0]) * (b[1] - a[1])
            if rows[0] - 0.5 <= y <= rows[1] + 0.5:
                return True
    return False


def test_the_safety_term_picks_the_wide_door_and_the_length_term_the_narrow_one() -> None:
    wide = source().corridors(problem())
    assert through(wide[0].path, WIDE) and wide[0].mindis > 5.0
    # a length weight that makes the 40 px detour dearer than the safety it buys picks the short door
    short = source().corridors(problem(Weights(length=1.0, safety=7.65, smoothness=1.0)))
    assert through(short[0].path, NARROW) and not through(short[0].path, WIDE)
    # both doors are among the corridors kept, each once
    assert any(through(c.path, NARROW) for c in wide) and any(through(c.path, WIDE) for c in wide)


def test_corridors_are_feasible_scored_exactly_distinct_and_best_first() -> None:
    prob = problem()
    found = source().corridors(prob)
    assert 2 <= len(found) <= 4
    w = prob.weights
    for c in found:
        assert prob.path_feasible(c.path)
        assert np.array_equal(c.path[0], prob.start) and np.array_equal(c.path[-1], prob.goal)
        clear = prob.path_clearances(c.path)
        length = float(np.hypot(*np.diff(c.path, axis=0).T).sum())
        assert c.mindis == float(clear.min()) and math.isclose(c.length, length, rel_tol=1e-12)
        assert math.isclose(c.score, w.length * length + w.safety / c.mindis, rel_tol=1e-12)
        assert c.mindis <= min(prob.clearance(prob.start), prob.clearance(prob.goal)) + 1e-9
    assert [c.score for c in found] == sorted(c.score for c in found)
    for i, a in enumerate(found):
        for b in found[i + 1:]:
            assert not _same(a.path, b.path, 3.0 + 0.5 * min(a.mindis, b.mindis))


def test_the_same_problem_gives_the_same_corridors_and_a_cached_set_is_shared() -> None:
    a, b = source().corridors(problem()), source().corridors(problem())
    assert len(a) == len(b) and all(np.array_equal(x.path, y.path) for x, y in zip(a, b, strict=True))
    prob = problem()
    first = source()
    assert not first.built(prob)
    found = first.corridors(prob)
    assert first.built(prob) and source().corridors(prob) is found


def test_every_source_pays_the_corridors_once_whether_or_not_it_computed_them() -> None:
    prob = problem()
    costs = []
    for src in (source(), source()):
        before = prob.geometry.snapshot()
        src.corridors(prob)
        costs.append(prob.geometry.tally - before)
        again = prob.geometry.snapshot()
        src.corridors(prob)
        assert np.array_equal(prob.geometry.tally, again)  # paid once per source
    assert np.array_equal(costs[0], costs[1]) and costs[0].sum() > 0


def test_ladder_runs_from_the_cap_down_to_the_minimum_clearance() -> None:
    levels = Corridors.ladder(8.0, 1.0, 10)
    wide = Corridors.ladder(100.0, 1.0, 24)  # 24 rungs of 5 % would stop at 32: spread to reach 1
    assert wide[0] == 100.0 and wide[-1] == 1.0 and len(wide) == 24 and wide[-2] < 1.3
    assert levels[0] == 8.0 and levels[-1] == 1.0
    assert all(a > b for a, b in zip(levels, levels[1:], strict=False))
    assert Corridors.ladder(8.0, 1.0, 1) == [1.0]


def test_a_restart_drawn_along_a_corridor_clears_its_level() -> None:
    prob = problem()
    src = source(restart_corridor_share=1.0)
    found = src.corridors(prob)
    levels = {c.level for c in found}
    restart = CorridorRestart(src, src.roadmaps)
    rng = np.random.default_rng(3)
    for _ in range(10):
        path = restart(prob, rng)
        assert path is not None and prob.path_feasible(path)
        assert prob.path_mindis(path) >= min(levels) - 0.75  # the ladder's estimate is a cell centre's
    # share 0 never draws along a corridor and takes no random number for it
    plain = CorridorRestart(source(restart_corridor_share=0.0), src.roadmaps)
    r1, r2 = np.random.default_rng(5), np.random.default_rng(5)
    assert np.array_equal(plain(prob, r1), src.roadmaps(prob, r2))


def test_fast_seeds_its_population_with_the_corridors_and_starts_from_a_polished_one() -> None:
    prob = problem()
    planner = HABCGA(prob, preset("fast").replace(pop_size=8), Budget(generations=3), seed=0)
    planner.initialise()
    found = planner.sources.corridors.corridors(prob)
    k = min(4, len(found))
    for ind, c in zip(planner.population[:k], found, strict=False):
        assert np.array_equal(ind.points, c.path)
    # the best path after the initial population is the best corridor polished: no worse than any seed
    assert planner.history[0]["objective"] <= min(ind.objective for ind in planner.population[:k])
    assert planner.best.mindis >= found[0].mindis - 1e-9
    result = planner.run()
    assert result.simplify["objective_before"] <= planner.history[0]["objective"]  # polished, before the thinning
    again = HABCGA(problem(), preset("fast").replace(pop_size=8), Budget(generations=3), seed=0).run()
    assert np.array_equal(again.path, result.path) and again.objective == result.objective


def test_the_paper_preset_computes_no_corridor() -> None:
    prob = problem()
    HABCGA(prob, preset("paper").replace(pop_size=4), Budget(generations=2), seed=0).run()
    assert prob not in _CORRIDORS


@pytest.mark.parametrize("seeds", [1, 4])
def test_corridor_seeds_reach_a_path_on_a_map_where_rrt_fails(seeds: int) -> None:
    """With every RRT* run failing (no iterations to speak of), the corridors alone fill the population."""
    cfg = preset("fast").replace(pop_size=6, corridor_seeds=seeds, rrt_iterations=1, rrt_max_iterations=1,
                                 init_attempts=1, init_fallback="none")
    result = HABCGA(problem(), cfg, Budget(generations=2), seed=0).run()
    assert result.feasible and result.mindis > 1.0


# -- a checks budget charges the corridors, the RRT* runs and both polishes ------------------------
@pytest.mark.parametrize("checks", [3_000_000, 12_000_000])
def test_a_checks_budget_holds_the_whole_run_within_it_plus_one_generation(checks: int) -> None:
    runs = [HABCGA(problem(), preset("fast").replace(pop_size=8), Budget(checks=checks), seed=s).run() for s in (0, 0)]
    result = runs[0]
    steps = np.diff([h["checks"] for h in result.history])
    one_generation = int(steps.max()) if len(steps) else 0
    assert result.history[0]["checks"] <= checks and result.budget_note is None
    assert result.checks <= checks + one_generation
    assert result.checks >= result.history[-1]["checks"] + result.polish["checks"]  # the polish is paid too
    assert result.to_dict()["budget_note"] is None
    # the checks are counted, not timed: the same seed gives the same run
    assert np.array_equal(runs[1].path, result.path) and runs[1].checks == result.checks


def test_a_checks_budget_the_initial_population_overruns_says_so() -> None:
    result = HABCGA(problem(), preset("fast").replace(pop_size=8), Budget(checks=1_000), seed=0).run()
    note = result.to_dict()["budget_note"]
    assert note is not None and "1000" in note and "initial population" in note
    assert result.feasible and result.generations == 0


def _block_map() -> Problem:
    occ = np.zeros((1000, 1000), dtype=bool)
    occ[300:700, 480:520] = True  # one block between the endpoints
    return Problem(GridMap(occ), (100.0, 500.0), (900.0, 500.0))


def test_on_a_map_of_the_level_routes_size_the_corridors_join_after_the_first_paths(monkeypatch) -> None:
    """A map the level routes serve (here: a million cells counted as such): the initial population
    is the first coarse route, copied (no roadmap, no corridors yet); they join before the first
    generation when the budget affords them."""
    monkeypatch.setattr(planner_module, "LEVEL_CELLS", 1_000_000)
    prob = _block_map()
    # a budget long enough that no deadline passes here (the test only initialises and steps once)
    planner = HABCGA(prob, preset("fast"), Budget(seconds=600.0), seed=0)
    planner.initialise()
    assert not planner.sources.corridors.built(prob) and not planner.sources.roadmap.built(prob)
    assert len({ind.points.tobytes() for ind in planner.population}) == 1
    planner.step()
    assert planner.sources.corridors.built(prob)
    found = planner.sources.corridors.corridors(prob)
    assert found[0].mindis > 50.0  # around the block at a distance, not skimming it
    assert planner.history[1]["objective"] < planner.history[0]["objective"]
    assert planner.best.mindis >= found[0].mindis - 1e-9


def test_on_a_million_cells_with_time_for_the_roadmap_the_corridors_come_first() -> None:
    """Below the level routes' size with the roadmap affordable: the initial population holds the
    corridors and the coarse route, and its best is the best corridor polished."""
    prob = _block_map()
    planner = HABCGA(prob, preset("fast"), Budget(seconds=600.0), seed=0)
    planner.initialise()
    assert planner.sources.corridors.built(prob) and planner.sources.roadmap.built(prob)
    found = planner.sources.corridors.corridors(prob)
    assert found[0].mindis > 50.0
    assert len({ind.points.tobytes() for ind in planner.population}) >= 2  # corridors and the coarse route
    assert planner.best.mindis >= found[0].mindis - 1e-9


def test_the_coarse_route_joins_the_corridors_even_when_they_fill_the_population() -> None:
    """With as many corridor seeds as the population holds, the coarse route takes the last seed's
    place: it can be the better route on a map dense with small obstacles."""
    from habc_gym.init.coarse import coarse_routes

    prob = _block_map()
    cfg = preset("fast").replace(pop_size=3, corridor_seeds=3)
    planner = HABCGA(prob, cfg, Budget(seconds=600.0), seed=0)
    planner.initialise()
    assert len(planner.sources.corridors.corridors(prob)) >= 3  # the seeds alone would fill it
    coarse = coarse_routes(prob)[0]
    assert any(np.array_equal(ind.points, coarse) for ind in planner.population)


def test_a_roadmap_slower_than_it_was_deemed_affordable_for_gives_way_to_the_coarse_route(monkeypatch) -> None:
    """Corridors first only where the roadmap is built within ROADMAP_SHARE of the time to the
    seeds' deadline or ROADMAP_FIELDS distance fields (here neither: both set to none, in a budget
    that has time for everything): else the population is the coarse route at once, as on the
    larger maps, and this run keeps no roadmap (its restarts fall back to RRT*)."""
    from habc_gym.init import roadmap as roadmap_module
    from habc_gym.init.coarse import coarse_routes

    monkeypatch.setattr(roadmap_module, "ROADMAP_FIELDS", 0.0)
    monkeypatch.setattr(planner_module, "ROADMAP_SHARE", 0.0)
    prob = _block_map()
    planner = HABCGA(prob, preset("fast"), Budget(seconds=600.0), seed=0)
    planner.initialise()
    assert not planner.sources.roadmap.built(prob) and not planner.sources.corridors.built(prob)
    assert all(np.array_equal(ind.points, coarse_routes(prob)[0]) for ind in planner.population)
    planner.step()  # the deferred seeds join: none without a roadmap
    assert not planner.sources.roadmap.built(prob)
