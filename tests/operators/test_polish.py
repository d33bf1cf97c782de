"""The elastic-band polish: the kernel against its plain reference, what the operator promises
(clearance kept, f never worse, segment and vertex limits), and the planner's ``polish`` switch."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig, preset
from habc_gym.errors import InputError, NoFeasiblePath
from habc_gym.geometry import reference
from habc_gym.individual import Individual
from habc_gym.init import RRTStar, grow_population
from habc_gym.operators._polish_kernels import relax_band, relax_band_reference, widen_band, widen_band_reference
from habc_gym.operators.polish import BandPolish, polish_returned, raise_clearance, resample, route_score
from habc_gym.planner import HABCGA


@pytest.fixture(scope="module")
def random_world(maps):
    occ = maps.random_map()
    prob = maps.make_problem_fn(occ, maps.RANDOM_START, maps.RANDOM_GOAL)
    return prob, occ, maps.population_fn(prob, 6, seed=11)


def test_relax_band_matches_the_plain_reference(random_world) -> None:
    prob, _, pop = random_world
    for z in pop:
        pts = resample(np.array(z.points), 2.0)
        for sweeps in (1, 3, 50):
            fast = pts.copy()
            moves = relax_band(prob.geometry.args, fast, z.mindis, sweeps, 0.5)
            slow = relax_band_reference(prob.geometry, pts, z.mindis, sweeps, 0.5)
            np.testing.assert_array_equal(fast, slow)
            assert moves > 0
            assert (fast[0] == pts[0]).all() and (fast[-1] == pts[-1]).all()
            assert prob.path_clearances(fast).min() >= z.mindis


def test_widen_band_matches_the_plain_reference(random_world) -> None:
    prob, _, pop = random_world
    for z in pop:
        pts = resample(np.array(z.points), 2.0)
        before = prob.path_clearances(pts)
        for extra, sweeps in ((0.3, 1), (0.3, 30), (3.0, 30)):
            target = z.mindis + extra
            fast, clear = pts.copy(), before.copy()
            low, _ = widen_band(prob.geometry.args, fast, clear, target, sweeps, np.inf)
            slow, slow_clear = widen_band_reference(prob.geometry, pts, target, sweeps)
            np.testing.assert_array_equal(fast, slow)
            np.testing.assert_array_equal(clear, slow_clear)  # the cached clearances are the exact ones
            assert low == clear.min() > z.mindis
            assert (fast[0] == pts[0]).all() and (fast[-1] == pts[-1]).all()
            # no segment got worse unless it stays at or above the target
            assert (clear >= np.minimum(before, target)).all()


def test_widen_band_with_capped_clearances_moves_the_same_points(random_world) -> None:
    """Clearances capped at what the endpoints clear (the polish's) order and compare as the exact
    ones wherever a push depends on them: the same points, the same clearances capped."""
    prob, _, pop = random_world
    cap = prob.end_clearance
    for z in pop:
        pts = resample(np.array(z.points), 2.0)
        for extra in (0.3, 3.0):
            target = min(cap, z.mindis + extra)
            exact, exact_clear = pts.copy(), prob.path_clearances(pts)
            capped, capped_clear = pts.copy(), prob.path_clearances_capped(pts, cap)
            low, _ = widen_band(prob.geometry.args, exact, exact_clear, target, 30, np.inf)
            assert widen_band(prob.geometry.args, capped, capped_clear, target, 30, cap)[0] == low
            np.testing.assert_array_equal(capped, exact)
            np.testing.assert_array_equal(capped_clear, np.minimum(exact_clear, cap))


def test_five_generations_on_an_empty_map_cost_little(maps) -> None:
    """Open space: the polish measures every segment no further than the endpoints' clearance (an
    exact check of a segment 200 px from any wall scanned 160,000 cells, and the polished diagonal
    of an empty 500 x 500 map cost 357 M checks)."""
    prob = maps.make_problem_fn(np.zeros((500, 500), dtype=bool), (10.0, 10.0), (490.0, 490.0))
    result = HABCGA(prob, preset("fast"), Budget(generations=5), seed=1).run()
    assert result.checks < 5_000_000
    assert result.vertices == 2 and result.mindis == pytest.approx(10.0)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 10_000), density=st.sampled_from([0.03, 0.08, 0.15]), extra=st.floats(0.05, 4.0))
def test_hypothesis_widening_keeps_every_promise(seed, density, extra, maps) -> None:
    occ = maps.random_map(seed=seed, density=density)
    prob = maps.make_problem_fn(occ, maps.RANDOM_START, maps.RANDOM_GOAL)
    try:
        path = grow_population(prob, RRTStar(rrt_iterations=1500), 1, np.random.default_rng(seed))[0][0]
    except NoFeasiblePath:
        return  # a map with no path (dense maps block the corners): nothing to widen
    pts = resample(path, 2.0)
    before = prob.path_clearances(pts)
    out, clear = pts.copy(), before.copy()
    target = before.min() + extra
    low, _ = widen_band(prob.geometry.args, out, clear, target, 30, np.inf)
    # judged by the brute-force distance to every obstacle centre, not by the kernels
    assert reference.path_mindis(out, occ) == pytest.approx(low, abs=1e-9)
    assert low >= before.min() and low >= prob.min_clearance
    assert (clear >= np.minimum(before, target)).all()
    assert (out[0] == pts[0]).all() and (out[-1] == pts[-1]).all()
    raised, raised_clear = raise_clearance(prob, pts)
    assert reference.path_mindis(raised, occ) == pytest.approx(raised_clear.min(), abs=1e-9)
    assert raised_clear.min() >= before.min()


def test_raise_clearance_centres_a_path_that_hugs_a_corridor_wall(maps, checker) -> None:
    # free rows 11..19 between walls whose cell centres lie on y=10 and y=20: the centre line y=15
    # clears 5 px, and so do the endpoints
    occ = np.ones((30, 100), dtype=bool)
    occ[11:20, :] = False
    prob = maps.make_problem_fn(occ, (10.0, 15.0), (90.0, 15.0))
    hug = np.array([[10.0, 15.0], [20.0, 12.5], [80.0, 12.5], [90.0, 15.0]])
    z = Individual.build(prob, hug)
    assert z.mindis == pytest.approx(2.5)
    pts, clear = raise_clearance(prob, resample(hug, 2.0))
    assert clear.min() > 4.9 and (pts[0] == hug[0]).all() and (pts[-1] == hug[-1]).all()
    np.testing.assert_array_equal(clear, prob.path_clearances(pts))
    report = checker.check(occ, {"path": pts.tolist()})
    assert report["feasible"] and report["mindis"] == pytest.approx(clear.min(), abs=1e-9)
    # the polish widens the same way, then pulls the path straight along the centre line
    out, _ = BandPolish()(prob, z, None)
    assert out.mindis > 4.9 and out.objective < z.objective - 7.65 * (1 / 2.5 - 1 / 4.9)
    assert BandPolish(polish_widen=False)(prob, z, None)[0].mindis < 2.6  # the band alone keeps the wall it hugs


def test_raise_clearance_stops_at_the_endpoints_clearance(maps) -> None:
    occ = np.ones((30, 100), dtype=bool)
    occ[11:20, :] = False
    prob = maps.make_problem_fn(occ, (10.0, 13.0), (90.0, 15.0))  # the start clears 3 px only
    pts, clear = raise_clearance(prob, resample(np.array([[10.0, 13.0], [50.0, 12.0], [90.0, 15.0]]), 2.0))
    assert 2.9 < clear.min() <= prob.clearance((10.0, 13.0)) + 1e-12


def test_resample_keeps_the_polyline_and_bounds_the_spacing() -> None:
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 3.0]])
    out = resample(pts, 2.0)
    seg = np.hypot(*np.diff(out, axis=0).T)
    assert len(out) == 1 + 5 + 2 and seg.max() <= 2.0 + 1e-12
    assert seg.sum() == pytest.approx(13.0)
    assert (out[0] == pts[0]).all() and (out[-1] == pts[-1]).all() and [10.0, 0.0] in out.tolist()


def test_a_right_angle_in_open_space_is_rounded(maps) -> None:
    prob = maps.make_problem_fn(maps.empty_map(40), (5.0, 5.0), (35.0, 35.0))
    z = Individual.build(prob, np.array([[5.0, 5.0], [5.0, 35.0], [35.0, 35.0]]))
    assert z.smoothness == pytest.approx(math.pi / 2)
    out, evals = BandPolish()(prob, z, np.random.default_rng(0))
    assert out is not z and evals >= 1
    assert out.smoothness < 0.1 < z.smoothness
    assert out.length < z.length
    assert out.mindis >= z.mindis and out.objective < z.objective


def test_polish_keeps_mindis_and_never_worsens_f(random_world, checker) -> None:
    prob, occ, pop = random_world
    improved = 0
    for z in pop:
        out, _ = BandPolish()(prob, z, np.random.default_rng(0))
        assert out.objective <= z.objective
        assert prob.mindis_exact(out.points) >= prob.mindis_exact(z.points) - 1e-9
        report = checker.check(occ, {"path": out.points.tolist()})
        assert report["feasible"], report["problems"]
        assert report["objective"] == pytest.approx(out.objective, rel=1e-9)
        improved += out is not z
    assert improved == len(pop)  # raw RRT* paths always have corners to round


def test_polish_respects_min_segment_and_max_vertices(maps) -> None:
    occ = maps.random_map()
    prob = maps.make_problem_fn(occ, maps.RANDOM_START, maps.RANDOM_GOAL, min_segment=3.0)
    paths = grow_population(prob, RRTStar(rrt_iterations=2000, rrt_step=6.0), 4, np.random.default_rng(2))[0]
    pop = [Individual.build(prob, p) for p in paths]
    for z in pop:
        out, _ = BandPolish()(prob, z, np.random.default_rng(0))
        assert np.hypot(*np.diff(out.points, axis=0).T).min() >= 3.0
        capped, _ = BandPolish(polish_max_vertices=60)(prob, z, np.random.default_rng(0))
        assert len(capped.points) <= max(60, len(z.points))


def test_a_path_too_long_for_the_vertex_cap_is_polished_more_coarsely(maps) -> None:
    occ = np.zeros((60, 2000), dtype=bool)
    prob = maps.make_problem_fn(occ, (10.0, 10.0), (1990.0, 50.0))
    steps = np.array([[10.0, 10.0], [1000.0, 10.0], [1000.0, 50.0], [1990.0, 50.0]])  # 2020 px
    z = Individual.build(prob, steps)
    assert len(resample(steps, 2.0)) > 1000
    out, _ = BandPolish(polish_max_vertices=1000)(prob, z, None)
    assert out is not z and len(out.points) <= 1000
    assert out.smoothness < 0.5 * z.smoothness and out.mindis >= z.mindis  # the corners are rounded
    assert BandPolish(polish_max_vertices=3)(prob, z, None)[0] is z  # not even one piece per segment fits


@pytest.mark.parametrize("kw", [{"polish_spacing": 0.0}, {"polish_spacing": float("nan")}, {"polish_rounds": -1},
                                {"polish_sweeps": 1.5}, {"polish_max_vertices": 2}])
def test_bad_polish_settings_are_refused(kw) -> None:
    key = next(iter(kw))
    with pytest.raises(InputError, match=f"{key}=") as err:
        BandPolish(**kw)
    if key == "polish_max_vertices":
        assert "expected an integer >= 3" in str(err.value)


def test_the_planner_polishes_its_best_path_only_when_asked(random_world, checker) -> None:
    prob, occ, _ = random_world
    config = preset("paper").replace(rrt_iterations=2000)
    plain = HABCGA(prob, config, Budget(generations=30), seed=4).run()
    polished_planner = HABCGA(prob, config.replace(polish=True), Budget(generations=30), seed=4)
    polished = polished_planner.run()
    assert plain.polish is None and plain.objective == pytest.approx(plain.history[-1]["objective"])
    # the search is the same; only the returned path differs
    assert [h["objective"] for h in polished.history] == [h["objective"] for h in plain.history]
    assert polished.polish["objective_before"] == plain.history[-1]["objective"]
    assert polished.polish["vertices_before"] == plain.vertices
    assert polished.objective < plain.objective and polished.mindis >= plain.mindis - 1e-9
    assert polished.seconds >= polished.polish["seconds"] > 0
    assert checker.check(occ, polished.to_dict())["feasible"]
    again = polished_planner.result()
    np.testing.assert_array_equal(again.path, polished.path)
    twin = HABCGA(prob, config.replace(polish=True), Budget(generations=30), seed=4).run()
    np.testing.assert_array_equal(twin.path, polished.path)
    assert twin.objective == polished.objective


def test_fast_preset_polishes_and_paper_does_not() -> None:
    assert preset("fast").polish is True
    assert preset("paper").polish is False is PlannerConfig().polish


def test_polish_returned_prefers_the_better_route_when_it_polishes_lower(maps) -> None:
    prob = maps.make_problem_fn(maps.empty_map(40), (5.0, 20.0), (35.0, 20.0))
    detour = Individual.build(prob, np.array([[5.0, 20.0], [20.0, 8.0], [35.0, 20.0]]))
    hairpin = Individual.build(prob, np.array([[5.0, 20.0], [20.0, 20.0], [19.0, 20.5], [20.5, 20.2],
                                               [35.0, 20.0]]))
    assert detour.objective < hairpin.objective  # the search would keep the detour
    assert route_score(prob, hairpin) < route_score(prob, detour)
    out, source, evals = polish_returned(prob, detour, hairpin)
    assert source == "route" and evals >= 2
    assert out.objective < BandPolish()(prob, detour, None)[0].objective
    alone, source, _ = polish_returned(prob, detour, None)
    assert source == "best"
    np.testing.assert_array_equal(alone.points, BandPolish()(prob, detour, None)[0].points)
    # a route no better than the best is not polished at all
    _, source, evals_same = polish_returned(prob, hairpin, detour)
    assert source == "best" and evals_same == BandPolish()(prob, hairpin, None)[1]


def test_the_planner_tracks_its_best_route_only_when_polishing(random_world) -> None:
    prob, _, _ = random_world
    config = preset("paper").replace(rrt_iterations=2000)
    plain = HABCGA(prob, config, Budget(generations=20), seed=1)
    plain.run()
    assert plain.best_route is None
    polishing = HABCGA(prob, config.replace(polish=True), Budget(generations=20), seed=1)
    result = polishing.run()
    assert route_score(prob, polishing.best_route) <= route_score(prob, polishing.best)
    assert result.polish["polished"] in ("best", "route")
    assert result.objective <= BandPolish()(prob, polishing.best, None)[0].objective + 1e-12
