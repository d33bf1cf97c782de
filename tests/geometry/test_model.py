"""The feasibility model (``Geometry``), the one door to the kernels: what it answers against the
brute-force reference, and that a Problem's geometry carries the problem's own model."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from habc_gym.geometry import SAMPLE_STEP, ClearanceField, Geometry, kernels, reference

TOL = 1e-9


def random_points(rng: np.random.Generator, shape: tuple[int, int], n: int) -> np.ndarray:
    h, w = shape
    return rng.uniform((-0.5, -0.5), (w - 0.5, h - 0.5), size=(n, 2))


@pytest.mark.parametrize(("r", "min_segment"), [(0.5, 0.0), (1.0, 0.0), (2.0, 0.0), (1.0, 4.0)])
def test_geometry_answers_as_the_brute_force_reference(r: float, min_segment: float, random60: np.ndarray) -> None:
    geo = Geometry(ClearanceField(random60), r, min_segment)
    obstacles = reference.obstacle_points(random60)
    rng = np.random.default_rng(zlib.crc32(f"{r} {min_segment}".encode()))
    verdicts = set()
    for _ in range(200):
        a = random_points(rng, random60.shape, 1)[0]
        b = np.clip(a + rng.normal(0.0, 6.0, size=2), -0.5, np.array(random60.shape[::-1]) - 0.5)  # on the map
        truth = reference.segment_distance(a, b, obstacles)
        short = 0.0 < float(np.hypot(*(b - a))) < min_segment
        got = geo.segment_check(a, b)
        if truth < r or short:
            assert got == -1.0, (a, b, truth)
        else:
            assert got == pytest.approx(truth, abs=TOL), (a, b)
        verdicts.add(got >= 0.0)
        assert geo.clearance(a) == pytest.approx(reference.segment_distance(a, a, obstacles), abs=TOL)
        c, t, qx, qy = geo.nearest_feature(a, b)  # an obstacle centre, as far from a-b as it says
        q = np.array([qx, qy])
        assert 0.0 <= t <= 1.0 and np.min(np.hypot(*(obstacles - q).T)) == 0.0
        assert c == pytest.approx(reference.segment_distance(a, b, q[None]), abs=TOL) and c >= truth - TOL
    assert verdicts == {True, False}  # both kinds of segment were seen
    path = np.vstack([random_points(rng, random60.shape, 1), random_points(rng, random60.shape, 1) * 0.1 + 20.0])
    assert geo.mindis_exact(path) == pytest.approx(reference.path_mindis(path, random60), abs=TOL)
    clear = geo.path_clearances(path)
    assert clear.shape == (1,) and clear[0] == geo.segment_check(path[0], path[1])
    assert geo.path_mindis(path) == clear[0]


def test_a_problem_geometry_carries_the_problem_model(maps, gap40: np.ndarray) -> None:  # noqa: ANN001
    prob = maps.make_problem_fn(gap40, maps.GAP_START, maps.GAP_GOAL, min_clearance=1.5, min_segment=0.25)
    geo = prob.geometry
    assert geo.field is prob.field
    assert geo.args[:4] == (prob.field.occ, prob.field.dist, prob.field.near_y, prob.field.near_x)
    assert geo.args[4:7] == (1.5, 0.25, SAMPLE_STEP)
    assert geo.args[7] is geo.tally and geo.tally.dtype == np.int64
    assert kernels.min_clearance(geo.args) == prob.min_clearance
    assert prob.geometry.args is geo.args  # packed once per problem
    # a looser model on the same field lets through a segment the problem's own model rejects
    loose = Geometry(prob.field, 0.5)
    rng = np.random.default_rng(3)
    seen = 0
    for _ in range(300):
        a = random_points(rng, gap40.shape, 1)[0]
        b = a + rng.normal(0.0, 5.0, size=2)
        mine, other = prob.segment_check(a, b), loose.segment_check(a, b)
        assert mine == geo.segment_check(a, b)
        if mine >= 0.0:
            assert other == mine  # the exact clearance does not depend on the model
        elif other >= 0.0:
            seen += 1
            assert 0.5 <= other < 1.5 or float(np.hypot(*(b - a))) < 0.25
    assert seen > 0
