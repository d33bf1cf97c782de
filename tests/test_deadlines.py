"""Seconds budgets: one clock from the call to the result, stage deadlines, and no clock at all
under generation budgets. No test asserts a speed: each checks what a deadline makes the code do."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

import habc_gym
from habc_gym.budget import INIT_SHARE, POLISH_SHARE, SEARCH_SHARE, Budget, Clock
from habc_gym.config import preset
from habc_gym.errors import NoFeasiblePath
from habc_gym.grid.io import load_map
from habc_gym.individual import Individual
from habc_gym.init import RRTStar, grow_population
from habc_gym.operators import polish as polish_module
from habc_gym.operators.polish import BandPolish
from habc_gym.planner import HABCGA

MAZE = Path(__file__).resolve().parents[1] / "maps" / "maze512-1-0.map"


def test_the_clock_has_deadlines_only_for_seconds_budgets() -> None:
    assert Clock(Budget(generations=3)).at(0.5) is None
    assert Clock(Budget(generations=3)).left() == float("inf")
    clock = Clock(Budget(seconds=2.0), started=100.0)
    assert clock.at(INIT_SHARE) == 100.0 + 2.0 * INIT_SHARE
    assert 0 < INIT_SHARE < SEARCH_SHARE < POLISH_SHARE < 1


def test_a_passed_deadline_with_no_path_fails_at_once_naming_the_time_budget(gap_problem) -> None:
    past = time.perf_counter() - 1.0
    with pytest.raises(NoFeasiblePath, match="time budget"):
        grow_population(gap_problem, RRTStar(rrt_iterations=500), 5, np.random.default_rng(0),
                        soft_deadline=past, deadline=past)


def test_a_passed_deadline_draws_no_coarse_path_either(make_problem, empty40) -> None:
    from habc_gym.init.coarse import coarse_routes

    problem = make_problem(empty40, (2.0, 2.0), (37.0, 37.0))
    problem.field_seconds = 86400.0  # nothing affordable
    assert coarse_routes(problem)
    past = time.perf_counter() - 1.0
    with pytest.raises(NoFeasiblePath, match="time budget"):
        grow_population(problem, RRTStar(rrt_iterations=500), 5, np.random.default_rng(0),
                        soft_deadline=past, deadline=past, quick=coarse_routes)


def test_past_the_soft_deadline_the_population_is_completed_from_the_paths_found(random_problem) -> None:
    calls = []

    class Once(RRTStar):  # the first run gives a path; then the soft deadline has passed
        def __call__(self, problem, rng):
            calls.append(1)
            return super().__call__(problem, rng)

    soon = time.perf_counter() + 1e-6
    paths, _ = grow_population(random_problem, Once(rrt_iterations=3000), 6, np.random.default_rng(1),
                               soft_deadline=soon, deadline=time.perf_counter() + 60)
    assert len(paths) == 6 and len(calls) == 1
    assert all(random_problem.path_feasible(p) for p in paths)
    assert all(np.array_equal(p, paths[0]) for p in paths)  # no fallback: copies


def test_generation_budgets_never_read_the_deadlines(random_problem) -> None:
    """The same seed gives the same result whatever the clock says (no stage looks at it)."""
    cfg = preset("fast").replace(pop_size=8)
    a = HABCGA(random_problem, cfg, Budget(generations=6), seed=3).run()
    b = HABCGA(random_problem, cfg, Budget(generations=6), seed=3, started=time.perf_counter() - 1e6).run()
    assert np.array_equal(a.path, b.path) and a.objective == b.objective


def _polish_input(random_problem) -> Individual:
    planner = HABCGA(random_problem, preset("paper").replace(pop_size=6), Budget(generations=3), seed=2)
    planner.run()
    return planner.best


def test_a_polish_split_into_short_kernel_calls_gives_the_same_path(random_problem, monkeypatch) -> None:
    z = _polish_input(random_problem)
    whole, _ = BandPolish()(random_problem, z, None)
    monkeypatch.setattr(polish_module, "VISITS_PER_CALL", 7)  # one sweep per call
    split, _ = BandPolish(deadline=time.perf_counter() + 600)(random_problem, z, None)
    assert np.array_equal(whole.points, split.points) and whole.objective == split.objective


def test_a_polish_past_its_deadline_stops_with_a_feasible_path_no_worse(random_problem) -> None:
    z = _polish_input(random_problem)
    out, _ = BandPolish(deadline=time.perf_counter() - 1.0)(random_problem, z, None)
    assert random_problem.path_feasible(np.array(out.points)) and out.objective <= z.objective


def test_paper_says_no_within_a_seconds_budget_on_a_one_pixel_maze() -> None:
    start = time.perf_counter()
    with pytest.raises(NoFeasiblePath, match="within the time budget|RRT\\* runs"):
        habc_gym.plan(MAZE, (161, 461), (166, 475), preset="paper", seconds=0.5, seed=0)
    assert time.perf_counter() - start < 60  # not the 100 escalating RRT* runs of a generation budget


def test_fast_finds_a_path_in_the_one_pixel_maze_from_the_roadmap(checker) -> None:
    result = habc_gym.plan(MAZE, (161, 461), (166, 475), preset="fast", generations=5, seed=0)
    occ = load_map(MAZE).occupied
    report = checker.check(occ, {"path": np.asarray(result.path).tolist()})
    assert report["feasible"] and abs(report["objective"] - result.objective) <= 1e-9


def test_scout_restarts_stop_at_the_search_deadline_given_to_the_source(random_problem) -> None:
    from habc_gym.init import RRTRuns

    rrt = RRTStar(rrt_iterations=2000)
    assert RRTRuns(rrt, time.perf_counter() - 1.0)(random_problem, np.random.default_rng(0)) is None
    later = RRTRuns(rrt, time.perf_counter() + 60.0)
    assert later.step_for(random_problem) == rrt.step_for(random_problem)
    assert later(random_problem, np.random.default_rng(0)) is not None
    planner = HABCGA(random_problem, preset("paper").replace(pop_size=6, stag_max=1), Budget(seconds=30.0), seed=1)
    assert planner.scout.source is planner.sources.rrt
    assert planner.sources.rrt.deadline == planner.sources.roadmap.deadline == planner.clock.at(0.85)
    untimed = HABCGA(random_problem, preset("paper").replace(pop_size=6), Budget(generations=3), seed=1)
    assert untimed.sources.rrt.deadline is None and untimed.sources.roadmap.deadline is None


@pytest.mark.parametrize("density", [None, 1.0])
def test_past_the_polish_deadline_the_vertex_reduction_is_skipped(random_problem, density) -> None:
    """Past every deadline ``simplify_tolerance`` makes no pass; ``vertex_density`` still thins the
    path towards its density (the returned path stays one a controller can follow)."""
    def planner() -> HABCGA:
        p = HABCGA(random_problem, preset("fast").replace(pop_size=6, vertex_density=density),
                   Budget(seconds=600.0), seed=5)
        p.initialise()
        for _ in range(3):
            p.step()
        return p

    on_time = planner().result()
    assert on_time.simplify is not None and len(on_time.path) < on_time.simplify["vertices_before"]
    late = planner()
    late.clock.started -= 1e4  # every deadline has passed: no polish sweep, no reduction pass
    result = late.result()
    if density is None:
        assert len(result.path) == result.simplify["vertices_before"]
    else:
        assert len(result.path) <= max(2, math.ceil(result.length)) or \
            len(result.path) < result.simplify["vertices_before"]
    assert random_problem.path_feasible(np.asarray(result.path))


def test_past_its_deadline_the_onlooker_leaves_the_paths_as_they_are(random_problem) -> None:
    """A generation that reaches the search's deadline (a long shortcut on a large map) stops
    refining: the onlooker keeps the paths it has not reached, draws nothing and charges nothing."""
    from habc_gym.phases import ObjectiveGuidedOnlooker, PhaseContext

    planner = HABCGA(random_problem, preset("fast").replace(pop_size=6), Budget(generations=2), seed=4)
    planner.initialise()
    pop = list(planner.population)
    rng = np.random.default_rng(0)
    ctx = PhaseContext(random_problem, rng, epsilon=0.5, pop_size=6, deadline=time.perf_counter() - 1.0)
    out = ObjectiveGuidedOnlooker(onlooker_greedy=0.5)(pop, ctx)
    assert all(a is b for a, b in zip(out, pop, strict=True))
    assert ctx.evaluations == 0 and not ctx.stats
    assert rng.random() == np.random.default_rng(0).random()  # no draw was made


def test_a_polish_cut_by_deadlines_and_resumed_goes_on_from_where_it_stood(random_problem) -> None:
    """The polish is a job (PolishJob): cut by deadlines and advanced again it goes on from where it
    stood (a cut widening or relaxation starts its pushes or sweeps again from the path it left),
    its best never worse than before the cut, feasible, done in the end and about as good as an
    uncut polish."""
    z = _polish_input(random_problem)
    whole, _ = BandPolish()(random_problem, z, None)
    for cut in (40, 150, 600):
        job = BandPolish().start(random_problem, z)
        calls = [0]

        def soon(cut: int = cut, calls: list[int] = calls) -> bool:  # passes after `cut` looks
            calls[0] += 1
            return calls[0] > cut

        job.advance(soon)
        assert job.best.objective <= z.objective
        assert random_problem.path_feasible(np.array(job.best.points))
        best = job.best.objective
        for _ in range(10_000):
            if job.done:
                break
            calls[0] = 0
            job.advance(soon)
            assert job.best.objective <= best
            best = job.best.objective
        assert job.done and random_problem.path_feasible(np.array(job.best.points))
        assert job.best.objective <= 1.01 * whole.objective
