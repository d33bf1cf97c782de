"""The exact neck (habc_gym.geometry.voronoi): values known by construction, an independent fine-sampled
estimate, the two triangulations agreeing, and the Delaunay check catching a bad one."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import ndimage
from scipy.spatial import cKDTree

from habc_gym.bound import neck
from habc_gym.geometry import voronoi
from habc_gym.geometry.kernels import HALF_DIAG
from habc_gym.geometry.voronoi import Voronoi, boundary_sites, exact_neck
from habc_gym.grid.gridmap import GridMap
from habc_gym.problem import Problem


def two_rooms(gap_rows: tuple[int, int], wall_x: int = 30, size: tuple[int, int] = (41, 61)) -> np.ndarray:
    """Two rooms split by a wall in column ``wall_x``, open at rows ``gap_rows[0] .. gap_rows[1]``
    (the door's jambs are the wall pixels just outside, ``gap_rows[1] - gap_rows[0] + 2`` apart)."""
    occ = np.zeros(size, dtype=bool)
    occ[:, wall_x] = True
    occ[gap_rows[0]:gap_rows[1] + 1, wall_x] = False
    return occ


def corridor(rows: tuple[int, int], cols: tuple[int, int] = (20, 40), size: tuple[int, int] = (41, 61)) -> np.ndarray:
    """Two rooms joined by a straight corridor: columns ``cols`` blocked but for rows strictly
    between the wall rows ``rows``."""
    occ = np.zeros(size, dtype=bool)
    occ[:, cols[0]:cols[1] + 1] = True
    occ[rows[0] + 1:rows[1], cols[0]:cols[1] + 1] = False
    return occ


def problem(occ: np.ndarray, start=(10.0, 20.0), goal=(50.0, 20.0)) -> Problem:
    return Problem(GridMap(occ), start, goal)


def test_a_one_pixel_door_caps_mindis_at_exactly_one() -> None:
    prob = problem(two_rooms((20, 20)))
    caps = neck(prob)
    assert caps.how == "voronoi"
    assert caps.exact == 1.0
    assert caps.grid == pytest.approx(1.0 + HALF_DIAG)  # the cell-centre argument's slack


@pytest.mark.parametrize("gap", [2, 3, 5, 8])
def test_two_jambs_2d_apart_give_d(gap: int) -> None:
    # the door's jambs are the wall pixels at rows 19 and 20 + gap: 2d = gap + 1 apart
    prob = problem(two_rooms((20, 19 + gap)))
    d = (gap + 1) / 2
    assert neck(prob).exact == pytest.approx(d, abs=1e-12)


@pytest.mark.parametrize("walls", [(15, 20), (15, 21), (14, 22)])
def test_a_corridor_of_known_width(walls: tuple[int, int]) -> None:
    # corridor rows strictly between the walls: its middle clears half the walls' distance
    prob = problem(corridor(walls), start=(8.0, 18.0), goal=(52.0, 18.0))
    caps = neck(prob)
    assert caps.exact == pytest.approx((walls[1] - walls[0]) / 2, abs=1e-12)
    assert caps.exact <= caps.grid


def test_the_endpoints_decide_when_they_clear_less_than_the_route() -> None:
    prob = problem(two_rooms((15, 25)), start=(2.0, 20.0), goal=(50.0, 20.0))  # start 3 px off the ring
    caps = neck(prob)
    assert caps.how == "endpoints" and caps.exact == prob.clearance(prob.start) == 3.0


def test_boundary_sites_are_the_obstacle_centres_next_to_free_pixels() -> None:
    occ = np.zeros((6, 7), dtype=bool)
    occ[1:5, 1:5] = True  # a 4 x 4 block: its 12 rim pixels are sites, its 4 core pixels are not
    sites = {tuple(p) for p in boundary_sites(occ)}
    assert (2.0, 2.0) not in sites and (1.0, 1.0) in sites and (4.0, 2.0) in sites
    ring = {(x, y) for x in range(-1, 8) for y in (-1, 6)} | {(x, y) for y in range(-1, 7) for x in (-1, 7)}
    ring -= {(-1.0, -1.0), (7.0, -1.0), (-1.0, 6.0), (7.0, 6.0)}  # the ring's corners touch no free pixel
    assert ring <= sites
    assert len(sites) == 12 + len(ring)


def fine_neck(occ: np.ndarray, start, goal, step: float = 0.125) -> float:
    """An independent estimate: the widest 8-connected chain of samples ``step`` apart over the
    image, by their exact clearance to every obstacle centre (ring included); within ``0.71 step``
    of the neck (each continuous path passes within that of a sample chain)."""
    h, w = occ.shape
    padded = np.ones((h + 2, w + 2), dtype=bool)
    padded[1:-1, 1:-1] = occ
    ys, xs = np.nonzero(padded)
    tree = cKDTree(np.column_stack([xs - 1.0, ys - 1.0]))
    gx = np.arange(-0.5, w - 0.5 + 1e-9, step)
    gy = np.arange(-0.5, h - 0.5 + 1e-9, step)
    px, py = np.meshgrid(gx, gy)
    clear = tree.query(np.column_stack([px.ravel(), py.ravel()]))[0].reshape(px.shape)
    s = (int(round((start[1] + 0.5) / step)), int(round((start[0] + 0.5) / step)))
    g = (int(round((goal[1] + 0.5) / step)), int(round((goal[0] + 0.5) / step)))
    levels = np.unique(clear[clear <= min(clear[s], clear[g])])
    lo, hi = 0, len(levels) - 1
    while lo < hi:
        mid = (lo + hi + 1) // 2
        labels, _ = ndimage.label(clear >= levels[mid], structure=np.ones((3, 3)))
        if labels[s] and labels[s] == labels[g]:
            lo = mid
        else:
            hi = mid - 1
    return float(levels[lo])


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), density=st.floats(0.02, 0.15))
def test_the_neck_agrees_with_a_fine_sampled_estimate(seed: int, density: float) -> None:
    rng = np.random.default_rng(seed)
    occ = rng.random((24, 28)) < density
    occ[1:5, 1:5] = occ[-5:-1, -5:-1] = False
    start, goal = (3.0, 3.0), (24.0, 20.0)
    vor = Voronoi(occ)
    clear = cKDTree(np.vstack([np.argwhere(np.pad(occ, 1, constant_values=True))[:, ::-1] - 1.0]))
    cs, cg = clear.query(start)[0], clear.query(goal)[0]
    exact = exact_neck(vor, np.array(start), np.array(goal), cs, cg)
    estimate = fine_neck(occ, start, goal)
    if estimate > HALF_DIAG + 0.1:
        assert abs(exact - estimate) <= 0.71 * 0.125 + 1e-9


def _ridge_set(vor: Voronoi) -> set[tuple[int, int, float, float, float, float]]:
    """The ridges of positive length, by their site pair and their end points (rounded)."""
    out = set()
    for (p, q), (a, b) in zip(vor.ridge_sites, vor.ridges, strict=True):
        va, vb = vor.vertices[a], vor.vertices[b]
        if np.hypot(*(va - vb)) > 1e-9:
            ends = sorted([tuple(np.round(va, 6)), tuple(np.round(vb, 6))])
            out.add((tuple(vor.points[p]), tuple(vor.points[q]), *ends[0], *ends[1]))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_opencv_and_qhull_give_the_same_diagram(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    occ = np.random.default_rng(seed).random((30, 40)) < 0.1
    mine = Voronoi(occ)
    assert mine.backend == "opencv"
    monkeypatch.setattr(voronoi, "_triangulate_opencv", voronoi._triangulate_qhull)
    theirs = Voronoi(occ)
    assert _ridge_set(mine) == _ridge_set(theirs)
    start, goal = np.array([1.0, 1.0]), np.array([37.0, 27.0])
    assert mine.neck(start, goal) == pytest.approx(theirs.neck(start, goal), rel=1e-12)


def test_a_triangulation_that_is_not_delaunay_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    occ = np.random.default_rng(3).random((20, 20)) < 0.15

    def flipped(points: np.ndarray, lookup: np.ndarray) -> np.ndarray:
        """Qhull's triangulation with one edge flipped between two non-cocircular triangles."""
        tri = voronoi._triangulate_qhull(points, lookup)
        oriented, pairs, faces, across, _ = voronoi._structure(points, tri)
        for (t0, t1), (a, b), (p, q) in zip(faces, across, pairs, strict=True):
            if t1 < 0:
                continue
            cand = oriented.copy()
            cand[t0], cand[t1] = (a, b, p), (a, b, q)
            o2, _, f2, x2, status = voronoi._structure(points, cand)
            if status == 0 and voronoi._in_circle_violations(points, o2, f2, x2) > 0:
                return cand
        raise AssertionError("no edge to flip")

    monkeypatch.setattr(voronoi, "_triangulate_opencv", flipped)
    vor = Voronoi(occ)
    assert vor.backend == "qhull"  # the flipped one failed the check, Qhull's passed


def test_landing_moves_a_point_away_from_its_nearest_site_onto_a_ridge() -> None:
    occ = two_rooms((20, 20))
    vor = Voronoi(occ)
    rng = np.random.default_rng(0)
    for point in rng.uniform([2, 2], [58, 38], (30, 2)):
        site, dist = vor.nearest_site(point)
        land = vor.land(point)
        a, b = vor.vertices[vor.ridges[land.ridge]]
        p, q = vor.points[vor.ridge_sites[land.ridge]]
        assert land.site == site
        # on the ridge's segment, equally far from both its sites, and no nearer to any site
        assert np.hypot(*(land.point - p)) == pytest.approx(np.hypot(*(land.point - q)), rel=1e-9, abs=1e-9)
        cross = (b - a)[0] * (land.point - a)[1] - (b - a)[1] * (land.point - a)[0]
        assert abs(cross) <= 1e-6 * max(1.0, np.hypot(*(b - a)))
        nearest = np.min(np.hypot(*(vor.sites - land.point).T))
        assert nearest == pytest.approx(np.hypot(*(land.point - p)), rel=1e-9)
        assert nearest >= dist - 1e-12  # moving away from the nearest site never lowers the clearance


def test_the_diagram_is_computed_once_per_map() -> None:
    prob = problem(two_rooms((20, 22)))
    first = voronoi.diagram(prob.field, prob.grid.occupied)
    assert voronoi.diagram(prob.field, prob.grid.occupied) is first
    assert math.isfinite(first.clearance.max())


def _all_obstacles(occ: np.ndarray) -> cKDTree:
    """Every obstacle centre, the ring's included."""
    return cKDTree(np.argwhere(np.pad(occ, 1, constant_values=True))[:, ::-1] - 1.0)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), density=st.floats(0.02, 0.3), high=st.floats(2.0, 12.0))
def test_cell_max_clearance_is_never_below_a_point_of_the_cell(seed: int, density: float, high: float) -> None:
    occ = np.random.default_rng(seed).random((22, 26)) < density
    occ[:3, :3] = False
    prob = Problem(GridMap(occ), (1.0, 1.0), (24.0, 20.0)) if not occ[20, 24] else None
    if prob is None:
        return
    field = prob.field
    cells = voronoi.cell_max_clearance(voronoi.diagram(field, occ), field.near_y, field.near_x,
                                       field.map_clearance, 1.0, high)
    assert (cells <= field.map_clearance + HALF_DIAG + 1e-12).all() and (cells >= field.map_clearance).all()
    u = np.linspace(-0.5, 0.5, 15)
    dy, dx = np.meshgrid(u, u, indexing="ij")
    rows, cols = np.mgrid[0:occ.shape[0], 0:occ.shape[1]]
    pts = np.column_stack([(cols[..., None, None] + dx).ravel(), (rows[..., None, None] + dy).ravel()])
    sampled = _all_obstacles(occ).query(pts)[0].reshape(occ.shape[0], occ.shape[1], -1).max(axis=2)
    matters = (sampled >= 1.0) & (field.map_clearance < high)  # the levels the values are exact for
    assert (sampled[matters] <= cells[matters] + 1e-12).all()
    # and tight: the samples come within the grid's spacing of the value (the worst of the cells)
    assert (cells[matters] - sampled[matters]).max() <= HALF_DIAG * (u[1] - u[0]) + 1e-9


def test_cell_max_clearance_of_a_door_pixel_is_its_edges_middle() -> None:
    prob = problem(two_rooms((20, 20)))
    field = prob.field
    cells = voronoi.cell_max_clearance(voronoi.diagram(field, prob.grid.occupied), field.near_y, field.near_x,
                                       field.map_clearance, 1.0)
    # the 1 px door's pixel: its centre clears 1, the middles of its left and right edges sqrt(1.25)
    # (the jambs are the nearest obstacles), its corners 0.71; the centres' cap says 1.71
    assert cells[20, 30] == pytest.approx(math.sqrt(1.25), abs=1e-12)
    assert field.map_clearance[20, 30] + HALF_DIAG == pytest.approx(1.0 + HALF_DIAG)


def test_a_failing_triangulation_falls_back_to_qhull(monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(points: np.ndarray, lookup: np.ndarray) -> np.ndarray:
        raise RuntimeError("a vertex that is not an input point")

    monkeypatch.setattr(voronoi, "_triangulate_opencv", broken)
    occ = two_rooms((20, 20))
    vor = Voronoi(occ)
    assert vor.backend == "qhull"
    assert exact_neck(vor, np.array([10.0, 20.0]), np.array([50.0, 20.0]), 10.0, 10.0) == 1.0


def test_the_diagram_and_the_bound_are_the_same_every_time() -> None:
    from habc_gym.bound import lower_bound

    occ = np.random.default_rng(11).random((40, 50)) < 0.12
    occ[:4, :4] = occ[-4:, -4:] = False
    first, second = Voronoi(occ), Voronoi(occ)
    for name in ("sites", "vertices", "ridges", "ridge_sites", "clearance"):
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name))
    bounds = [lower_bound(Problem(GridMap(occ), (1.0, 1.0), (48.0, 38.0))).to_dict() for _ in range(2)]
    assert bounds[0] == bounds[1]
