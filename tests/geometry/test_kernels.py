"""The numba kernels against the brute-force reference and the independent checker.

Every distance the kernels call exact must equal ``reference.path_mindis`` and the checker's
``exact_mindis`` to 1e-9, near-grazing segments, zero-length segments and the map border (the
virtual ring of obstacles just outside the image) included. ``segment_check`` must give -1
exactly when the exact distance is below ``r``, and otherwise an upper bound that is (almost
always) tight.
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from habc_gym.geometry import kernels, reference
from habc_gym.geometry.distance import ClearanceField
from habc_gym.geometry.kernels import SAMPLE_STEP

TOL = 1e-9
H = SAMPLE_STEP


def field_args(occ: np.ndarray) -> ClearanceField:
    """The kernels' arrays of a map."""
    return ClearanceField(occ)


def geo(args: ClearanceField, r: float = 1.0, min_len: float = 0.0) -> tuple:
    """The kernels' geometry argument for clearance ``r`` and minimum segment ``min_len``."""
    return kernels.pack(args, r, min_len, H)


def k_exact(args: ClearanceField, a, b) -> float:
    return float(kernels.segment_mindis_exact(geo(args), float(a[0]), float(a[1]), float(b[0]), float(b[1])))


def k_check(args: ClearanceField, a, b, r: float, min_len: float = 0.0, need: float = 0.0) -> float:
    return float(kernels.segment_check(geo(args, r, min_len), float(a[0]), float(a[1]), float(b[0]), float(b[1]),
                                       need))


def ref_seg(occ: np.ndarray, a, b) -> float:
    return reference.path_mindis(np.array([a, b], dtype=np.float64), occ)


def random_segments(rng: np.random.Generator, shape: tuple[int, int], n: int, spread: float = 8.0):
    """Random segments inside the map: a uniform start, a normally distributed offset, a few
    axis-aligned, zero-length and quarter-pixel-grid ones (which graze obstacles often)."""
    h, w = shape
    lo, hi = np.array([-0.5, -0.5]), np.array([w - 0.5, h - 0.5])
    for i in range(n):
        a = rng.uniform(lo, hi)
        kind = i % 5
        if kind == 0:  # quarter-pixel grid: exact tangencies at integer distances are common
            a = np.round(a * 4) / 4
            b = np.round(np.clip(a + rng.normal(0, spread, 2), lo, hi) * 4) / 4
        elif kind == 1:  # axis-aligned through pixel centres or pixel edges
            a = np.round(a * 2) / 2
            b = a.copy()
            b[i % 2] = np.round(rng.uniform(lo[i % 2], hi[i % 2]) * 2) / 2
        elif kind == 2 and i % 10 == 2:
            b = a.copy()
        else:
            b = np.clip(a + rng.normal(0, spread, 2), lo, hi)
        yield a, b


@pytest.fixture(scope="module")
def maps_under_test(maps) -> dict[str, np.ndarray]:
    return {"random60": maps.random_map(), "maze21": maps.maze_map(), "gap40": maps.gap_map(),
            "empty40": maps.empty_map(40), "dense30": maps.random_map(seed=3, size=30, density=0.3)}


# -- exact distance: kernel == reference == checker -----------------------------------------------
@pytest.mark.parametrize("name", ["random60", "maze21", "gap40", "empty40", "dense30"])
def test_segment_mindis_exact_matches_reference_and_checker(name, maps_under_test, checker) -> None:
    occ = maps_under_test[name]
    args = field_args(occ)
    pts = checker.obstacle_points(occ)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    for a, b in random_segments(rng, occ.shape, 300):
        ref = ref_seg(occ, a, b)
        assert k_exact(args, a, b) == pytest.approx(ref, abs=TOL), (a, b)
        assert checker.exact_mindis(np.array([a, b]), pts) == pytest.approx(ref, abs=TOL), (a, b)


@pytest.mark.parametrize("name", ["random60", "maze21", "dense30"])
def test_path_mindis_exact_matches_reference_and_checker(name, maps_under_test, checker) -> None:
    occ = maps_under_test[name]
    args = field_args(occ)
    pts = checker.obstacle_points(occ)
    h, w = occ.shape
    rng = np.random.default_rng(11)
    for _ in range(60):
        n = int(rng.integers(1, 7))
        path = rng.uniform([-0.5, -0.5], [w - 0.5, h - 0.5], size=(n, 2))
        ref = reference.path_mindis(path, occ)
        assert float(kernels.path_mindis_exact(geo(args), path)) == pytest.approx(ref, abs=TOL)
        if n >= 2:
            assert checker.exact_mindis(path, pts) == pytest.approx(ref, abs=TOL)


@pytest.mark.parametrize("name", ["random60", "maze21", "dense30", "empty40"])
def test_upper_walk_bounds_the_clearance_from_above(name, maps_under_test) -> None:
    """The leaping walk's value is a true obstacle's distance (>= the exact clearance), and it
    stops below ``stop`` only for a segment whose exact clearance is below ``stop``."""
    occ = maps_under_test[name]
    args = field_args(occ)
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 5)
    early = 0
    for a, b in random_segments(rng, occ.shape, 300, spread=15.0):
        exact = k_exact(args, a, b)
        for stop in (0.0, 1.0, 3.0):
            got = float(kernels._upper_walk(args.dist, args.near_y, args.near_x, float(a[0]), float(a[1]), float(b[0]),
                                            float(b[1]), 4 * H, stop)[0])
            assert got >= exact - 1e-12, (a, b, stop)
            if got < stop:
                early += 1
                assert exact < stop
    assert early > 0


@pytest.mark.parametrize(("name", "r"), [("random60", 0.5), ("random60", 1.0), ("random60", 2.0), ("maze21", 0.5),
                                         ("dense30", 0.5), ("dense30", 1.0), ("empty40", 2.0)])
def test_path_min_clearance_is_the_minimum_of_path_check(name, r, maps_under_test) -> None:
    """One running radius over the whole path gives exactly (bit for bit) the smallest per-segment
    clearance, -1 exactly when some segment is infeasible, and with ``stop`` a value below
    ``stop`` exactly when the path clears less than ``stop``, else the exact value."""
    occ = maps_under_test[name]
    args = field_args(occ)
    h, w = occ.shape
    rng = np.random.default_rng(zlib.crc32(name.encode()) + int(4 * r))
    feasible = 0
    for i in range(150):
        n = int(rng.integers(2, 9))
        free = np.argwhere(~occ)
        start = free[rng.integers(len(free))][::-1].astype(float)
        steps = rng.normal(0, (0.5, 2.0, 6.0)[i % 3], size=(n - 1, 2))
        path = np.clip(np.vstack([start, start + np.cumsum(steps, axis=0)]), -0.5, [w - 0.5, h - 0.5])
        clear = kernels.path_check(geo(args, r), path)
        got = float(kernels.path_min_clearance(geo(args, r), path, 0.0))
        if (clear < 0).any():
            assert got == -1.0
            continue
        feasible += 1
        truth = float(clear.min())
        assert got == truth
        for stop in (truth * 0.5, truth, truth * 1.5, truth + 3.0):
            early = float(kernels.path_min_clearance(geo(args, r), path, stop))
            if truth < stop:
                assert r <= early < stop
            else:
                assert early == truth
    assert feasible >= 5


def pixel_walk(rng: np.random.Generator, occ: np.ndarray, n: int) -> np.ndarray:
    """A random 8-neighbour walk over free pixel centres, with sub-pixel start and goal points
    near its first and last pixels (as IAACO's ants give them)."""
    h, w = occ.shape
    free = np.argwhere(~occ)
    r, c = free[rng.integers(len(free))]
    cells = [(int(c), int(r))]
    for _ in range(n):
        for _ in range(20):
            dr, dc = rng.integers(-1, 2, size=2)
            nr, nc = cells[-1][1] + dr, cells[-1][0] + dc
            if (dr or dc) and 0 <= nr < h and 0 <= nc < w and not occ[nr, nc]:
                cells.append((int(nc), int(nr)))
                break
    pts = np.array(cells, dtype=np.float64)
    pts[0] += rng.uniform(-0.5, 0.5, 2)
    pts[-1] += rng.uniform(-0.5, 0.5, 2)
    return pts


@pytest.mark.parametrize(("name", "r", "min_len"), [("random60", 0.5, 0.0), ("random60", 1.0, 0.0),
                                                    ("maze21", 0.5, 0.0), ("dense30", 0.5, 0.0),
                                                    ("dense30", 1.0, 0.0), ("empty40", 2.0, 0.0),
                                                    ("random60", 0.5, 1.2)])
def test_pixel_path_mindis_is_path_min_clearance_bit_for_bit(name, r, min_len, maps_under_test) -> None:
    """IAACO's shortcut: on pixel walks it gives exactly path_min_clearance's number (the same
    root of the same squared distance), -1 exactly where that says infeasible."""
    occ = maps_under_test[name]
    args = field_args(occ)
    rng = np.random.default_rng(zlib.crc32(name.encode()) + int(4 * r))
    feasible = 0
    for i in range(200):
        pts = pixel_walk(rng, occ, int(rng.integers(1, (4, 30, 120)[i % 3])))
        want = float(kernels.path_min_clearance(geo(args, r, min_len), pts, 0.0))
        got = float(kernels.pixel_path_mindis(geo(args, r, min_len), pts))
        assert got == want, (i, pts.tolist())
        feasible += want >= 0
    assert feasible >= 20 and (min_len == 0 or feasible < 150)  # short steps refused where min_len asks


@pytest.mark.parametrize("name", ["random60", "maze21", "dense30", "gap40"])
def test_segment_clears_is_segment_checks_verdict(name, maps_under_test) -> None:
    """The verdict-only check agrees with ``segment_check(a, b, need) >= need`` everywhere, at
    ``need`` equal to the segment's own exact clearance (a tie) and just around it too."""
    occ = maps_under_test[name]
    args = field_args(occ)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    ties = 0
    for r in (0.5, 1.0):
        g = geo(args, r)
        for a, b in random_segments(rng, occ.shape, 300):
            exact = k_exact(args, a, b)
            needs = [r, r + 0.3, exact, np.nextafter(exact, 0.0), np.nextafter(exact, np.inf), exact + 1.0]
            for need in needs:
                if need < r:
                    continue
                want = k_check(args, a, b, r, need=need) >= need
                got = kernels.segment_clears(g, float(a[0]), float(a[1]), float(b[0]), float(b[1]), float(need))
                assert got == want, (a.tolist(), b.tolist(), need)
                ties += bool(need == exact and want)
    assert ties > 20  # the tie case was met, and held


quarter = st.integers(-2, 4 * 59 + 2).map(lambda v: v / 4.0)
anywhere = st.floats(-0.5, 59.5, allow_nan=False)
coord = st.one_of(quarter, anywhere)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ax=coord, ay=coord, bx=coord, by=coord, r=st.sampled_from([0.5, 1.0, 1.5, 2.0, 2.5]))
def test_hypothesis_segment_kernels_agree_with_reference(ax, ay, bx, by, r, random60) -> None:
    args = field_args(random60)
    a, b = (ax, ay), (bx, by)
    ref = ref_seg(random60, a, b)
    assert k_exact(args, a, b) == pytest.approx(ref, abs=TOL)
    c = k_check(args, a, b, r)
    if ref < r - 1e-12:
        assert c == -1.0
    elif ref > r + 1e-12:
        assert c >= ref - 1e-12, "segment_check must return an upper bound of the clearance"
        assert c >= r


@settings(max_examples=80, deadline=None)
@given(pts=st.lists(st.tuples(st.integers(0, 80).map(lambda v: v / 4.0), st.integers(0, 80).map(lambda v: v / 4.0)),
                    min_size=1, max_size=6))
def test_hypothesis_maze_paths_agree_with_reference(pts, maze21) -> None:
    args = field_args(maze21)
    path = np.array(pts, dtype=np.float64)
    ref = reference.path_mindis(path, maze21)
    assert float(kernels.path_mindis_exact(geo(args), path)) == pytest.approx(ref, abs=TOL)


# -- near-grazing, zero-length and border cases ---------------------------------------------------
def single_obstacle_map() -> np.ndarray:
    occ = np.zeros((40, 40), dtype=bool)
    occ[20, 20] = True
    return occ


@pytest.mark.parametrize(("a", "b", "toward"), [
    ((10.0, 21.0), (30.0, 21.0), (0.0, -1.0)),   # horizontal, tangent below the obstacle
    ((19.0, 5.0), (19.0, 35.0), (1.0, 0.0)),     # vertical, tangent left of it
    ((10.0, 20.0), (19.0, 20.0), (1.0, 0.0)),    # ends exactly 1 px before it
    ((21.0, 30.0), (21.0, 20.0), (-1.0, 0.0)),   # ends level with it, 1 px to the side
])
def test_axis_aligned_tangent_segment_has_mindis_exactly_one(a, b, toward, checker) -> None:
    occ = single_obstacle_map()
    args = field_args(occ)
    assert k_exact(args, a, b) == 1.0
    assert ref_seg(occ, a, b) == 1.0
    assert checker.exact_mindis(np.array([a, b], float), checker.obstacle_points(occ)) == 1.0
    assert k_check(args, a, b, 1.0) == 1.0, "distance exactly 1.0 is feasible at min_clearance 1"
    assert k_check(args, a, b, 1.0 + 1e-9) == -1.0
    # moved 1e-6 px towards the obstacle, it is infeasible
    shift = 1e-6 * np.array(toward)
    assert k_check(args, np.array(a) + shift, np.array(b) + shift, 1.0) == -1.0
    assert k_exact(args, np.array(a) + shift, np.array(b) + shift) == pytest.approx(1.0 - 1e-6, abs=TOL)


@pytest.mark.parametrize("direction", [(3.0, 4.0), (1.0, 1.0), (5.0, -12.0), (0.3, 1.0)])
def test_oblique_tangent_segment_matches_reference(direction) -> None:
    occ = single_obstacle_map()
    args = field_args(occ)
    u = np.array(direction) / np.hypot(*direction)
    normal = np.array([u[1], -u[0]])
    foot = np.array([20.0, 20.0]) + normal  # at distance 1 from the obstacle
    a, b = foot - 6 * u, foot + 7 * u
    ref = ref_seg(occ, a, b)
    assert ref == pytest.approx(1.0, abs=1e-12)
    assert k_exact(args, a, b) == pytest.approx(ref, abs=TOL)
    assert k_check(args, a, b, 1.0 - 1e-9) >= 1.0 - 1e-9
    assert k_check(args, a, b, 1.0 + 1e-9) == -1.0
    # the same line shifted 1e-4 px towards the obstacle is infeasible at r = 1
    assert k_check(args, a - 1e-4 * normal, b - 1e-4 * normal, 1.0) == -1.0


def test_maze_corridor_is_feasible_with_mindis_exactly_one(maps, make_problem, checker) -> None:
    occ = maps.maze_map()
    start, corner, goal = (3.0, 5.0), (15.0, 5.0), (15.0, 15.0)
    prob = make_problem(occ, start, goal)
    path = np.array([start, corner, goal])
    assert prob.path_feasible(path)
    assert prob.mindis_exact(path) == 1.0
    assert prob.evaluate(path).mindis == 1.0
    report = checker.check(occ, {"path": path.tolist(), "start": start, "goal": goal})
    assert report["feasible"] and report["mindis"] == pytest.approx(1.0, abs=TOL)
    # every single corridor step, cell to cell, is feasible with clearance exactly 1
    cells = [(x, 5.0) for x in range(3, 16)] + [(15.0, y) for y in range(6, 16)]
    for p, q in zip(cells[:-1], cells[1:], strict=True):
        assert prob.segment_check(p, q) == 1.0


@pytest.mark.parametrize(("a", "b"), [((14.0, 5.0), (15.0, 6.0)), ((15.0, 6.0), (14.0, 5.0)),
                                      ((13.0, 5.0), (15.0, 7.0))])
def test_maze_diagonal_step_between_corridor_cells_is_infeasible(a, b, maps, make_problem, checker) -> None:
    occ = maps.maze_map()
    prob = make_problem(occ, (3.0, 5.0), (15.0, 15.0))
    assert prob.segment_check(a, b) == -1.0
    assert not prob.segment_feasible(a, b)
    assert prob.mindis_exact(np.array([a, b])) == pytest.approx(ref_seg(occ, a, b), abs=TOL)
    assert prob.mindis_exact(np.array([a, b])) < 1.0
    path = np.array([(3.0, 5.0), (13.0, 5.0), a, b, (15.0, 15.0)]) if a[0] < b[0] else None
    if path is not None:
        assert not prob.path_feasible(path)
        assert not checker.check(occ, {"path": path.tolist()})["feasible"]


def test_zero_length_segment_is_the_point_clearance(maps) -> None:
    occ = maps.random_map()
    args = field_args(occ)
    rng = np.random.default_rng(5)
    for _ in range(200):
        p = rng.uniform(-0.5, 59.5, 2)
        ref = reference.path_mindis(p[None], occ)
        assert k_exact(args, p, p) == pytest.approx(ref, abs=TOL)
        assert float(kernels.path_mindis_exact(geo(args), p[None].copy())) == pytest.approx(ref, abs=TOL)
        c = k_check(args, p, p, 1.0, min_len=3.0)  # length 0 is exempt from min_segment
        assert (c == -1.0) == (ref < 1.0)
        if c >= 0:
            assert c == pytest.approx(ref, abs=1e-6)


@pytest.mark.parametrize(("a", "b", "expected"), [
    ((0.0, 20.0), (0.0, 20.0), 1.0),     # a point on the first column: the ring at x = -1
    ((0.0, 0.0), (0.0, 0.0), 1.0),       # the corner
    ((39.0, 39.0), (39.0, 39.0), 1.0),   # the far corner
    ((-0.5, 20.0), (-0.5, 20.0), 0.5),   # the map's very edge
    ((0.0, 5.0), (0.0, 30.0), 1.0),      # along the left border
    ((5.0, 39.0), (30.0, 39.0), 1.0),    # along the bottom border
    ((39.0, 0.0), (0.0, 39.0), 1.0),     # corner to corner (touches the ring at both ends)
    ((20.0, 20.0), (20.0, 20.0), 20.0),  # the centre: 20 px to the ring at x = 40 or y = 40
])
def test_virtual_ring_outside_the_map(a, b, expected, checker) -> None:
    occ = np.zeros((40, 40), dtype=bool)
    args = field_args(occ)
    assert k_exact(args, a, b) == pytest.approx(expected, abs=TOL)
    assert ref_seg(occ, a, b) == pytest.approx(expected, abs=TOL)
    pts = checker.obstacle_points(occ)
    assert checker.exact_mindis(np.array([a, b], float), pts) == pytest.approx(expected, abs=TOL)
    assert (k_check(args, a, b, 1.0) >= 0.0) == (expected >= 1.0)


def test_empty_map_clearance_field_is_distance_to_the_ring() -> None:
    occ = np.zeros((40, 30), dtype=bool)
    f = ClearanceField(occ)
    ys, xs = np.mgrid[0:40, 0:30]
    expected = np.minimum.reduce([xs + 1, ys + 1, 30 - xs, 40 - ys]).astype(float)
    np.testing.assert_array_equal(f.map_clearance, expected)
    assert not f.dist.flags.writeable


# -- segment_check: exact verdict, tight upper bound ----------------------------------------------
@pytest.mark.parametrize("name", ["random60", "dense30", "maze21"])
def test_segment_check_verdict_is_exact_and_bound_is_tight(name, maps_under_test) -> None:
    occ = maps_under_test[name]
    args = field_args(occ)
    rng = np.random.default_rng(2)
    n_feasible = n_loose = 0
    for a, b in random_segments(rng, occ.shape, 1500, spread=6.0):
        ref = ref_seg(occ, a, b)
        for r in (0.5, 1.0, 1.5, 2.0):
            c = k_check(args, a, b, r)
            assert (c == -1.0) == (ref < r), (a, b, r, ref, c)
            if c >= 0.0:
                assert c >= ref - 1e-12, "must be an upper bound"
                if np.any(a != b):  # a single point's bound may be loose: only segments count
                    n_feasible += 1
                    n_loose += c - ref > 1e-6
    assert n_feasible > 100
    assert n_loose <= 0.001 * n_feasible, f"{n_loose} of {n_feasible} bounds looser than 1e-6"


def test_segment_check_need_gives_up_only_below_need(maps) -> None:
    occ = maps.random_map()
    args = field_args(occ)
    rng = np.random.default_rng(3)
    for a, b in random_segments(rng, occ.shape, 500, spread=5.0):
        ref = ref_seg(occ, a, b)
        for need in (1.5, 2.5):
            c = k_check(args, a, b, 1.0, need=need)
            if c >= 0.0:
                assert c >= need
            else:
                assert ref < need + 1e-6  # -1 is never the answer for a segment clearing ``need``


def test_min_len_rejects_short_segments_only() -> None:
    args = field_args(np.zeros((40, 40), dtype=bool))
    assert k_check(args, (5, 5), (6, 5), 1.0, min_len=2.0) == -1.0
    assert k_check(args, (5, 5), (6.9, 5), 1.0, min_len=2.0) == -1.0
    assert k_check(args, (5, 5), (7.0, 5), 1.0, min_len=2.0) >= 0.0
    assert k_check(args, (5, 5), (5, 5), 1.0, min_len=2.0) >= 0.0  # length 0 is exempt


# -- length and turn ------------------------------------------------------------------------------
def test_length_and_turn_matches_reference_and_checker(checker) -> None:
    rng = np.random.default_rng(9)
    for _ in range(200):
        n = int(rng.integers(2, 8))
        path = rng.integers(0, 6, size=(n, 2)).astype(float)  # small grid: duplicates, U-turns, collinear
        length, smoothness = kernels.length_and_smoothness(path)
        ref_len, ref_smoothness = reference.length_and_smoothness(path)
        assert length == pytest.approx(ref_len, abs=1e-12)
        assert smoothness == pytest.approx(ref_smoothness, abs=1e-9)
        assert smoothness == pytest.approx(checker.max_turn(path), abs=1e-9)
        assert 0.0 <= smoothness <= math.pi


def tie_map() -> np.ndarray:
    """Three obstacles whose feature transform ties hide the nearest one from a segment's end."""
    occ = np.zeros((20, 20), dtype=bool)
    for x, y in [(9, 14), (10, 13), (9, 11)]:
        occ[y, x] = True
    return occ


def test_segment_check_bound_is_tight_at_a_feature_tie() -> None:
    occ = tie_map()
    args = field_args(occ)
    a, b = (5.0, 12.61), (8.95, 12.61)
    exact = ref_seg(occ, a, b)
    assert k_exact(args, a, b) == pytest.approx(exact, abs=TOL)  # the exact kernel is right
    assert k_check(args, a, b, 1.0) == pytest.approx(exact, abs=0.05)


def test_segment_check_bound_tight_on_short_random_segments(maps) -> None:
    occ = maps.random_map()
    args = field_args(occ)
    pts = reference.obstacle_points(occ)
    rng = np.random.default_rng(4)
    n_feasible = n_loose = 0
    for _ in range(6000):
        a = rng.uniform(-0.5, 59.5, 2)
        b = np.clip(a + rng.normal(0, 1.0, 2), -0.5, 59.5)
        c = k_check(args, a, b, 1.0)
        if c >= 0.0:
            n_feasible += 1
            n_loose += c - reference.segment_distance(a, b, pts) > 1e-6
    assert n_loose <= 0.001 * n_feasible, f"{n_loose} of {n_feasible} bounds looser than 1e-6"


# -- the capped and verdict-only checks of the polish, the corridors and the vertex reduction -----
@pytest.mark.parametrize(("name", "r"), [("random60", 1.0), ("maze21", 0.5), ("dense30", 1.0), ("empty40", 2.0),
                                         ("gap40", 1.0)])
def test_capped_check_is_the_exact_check_capped_and_clears_is_its_verdict(name, r, maps_under_test) -> None:
    """``segment_check_capped`` gives -1 exactly where ``segment_check`` does and otherwise
    ``min(clearance, cap)`` bit for bit; ``segment_clears`` is ``segment_check(need) >= need``;
    ``path_check_capped`` is the per-segment capped check; and open space costs them fewer cells."""
    occ = maps_under_test[name]
    g = geo(field_args(occ), r)
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 17)
    rejected = kept = 0
    for a, b in random_segments(rng, occ.shape, 300, spread=12.0):
        for need in (0.0, r + 0.25, r + 2.0):
            exact = float(kernels.segment_check(g, a[0], a[1], b[0], b[1], need))
            for cap in (0.0, r + 0.5, 3.0, 50.0):
                capped = float(kernels.segment_check_capped(g, a[0], a[1], b[0], b[1], need, cap))
                if exact < 0:
                    assert capped == -1.0
                else:
                    assert capped == min(exact, max(cap, r, need)), (a, b, need, cap)
            verdict = bool(kernels.segment_clears(g, a[0], a[1], b[0], b[1], need))
            assert verdict == (exact >= need and exact >= 0), (a, b, need)
            rejected += not verdict
            kept += verdict
    assert rejected > 10 and kept > 10
    path = np.array([a for a, _ in random_segments(rng, occ.shape, 12)])
    for cap in (1.5, 4.0):
        want = kernels.path_check(g, path)
        want = np.where(want < 0, -1.0, np.minimum(want, max(cap, r)))
        np.testing.assert_array_equal(kernels.path_check_capped(g, path, cap), want)


def test_capped_checks_scan_few_cells_in_open_space() -> None:
    """On an empty 400 x 400 map a segment through the middle clears about 150 px: the exact check
    scans every cell within that of its closest point, the capped and verdict checks none."""
    g = geo(field_args(np.zeros((400, 400), dtype=bool)), 1.0)
    tally = g[7]
    before = tally.copy()
    assert kernels.segment_check(g, 150.0, 200.0, 250.0, 201.0, 0.0) > 140
    exact_cells = tally[kernels.T_CELLS] - before[kernels.T_CELLS]
    before = tally.copy()
    assert kernels.segment_check_capped(g, 150.0, 200.0, 250.0, 201.0, 0.0, 5.0) == 5.0
    assert kernels.segment_clears(g, 150.0, 200.0, 250.0, 201.0, 5.0)
    assert exact_cells > 10_000 and tally[kernels.T_CELLS] - before[kernels.T_CELLS] == 0
