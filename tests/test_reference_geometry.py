"""The suite's own reference (``tests/reference_geometry.py``): right on hand-made cases, its pruning changes
nothing, and it agrees with an external ``tools/check_path.py`` (in the folder ``HABC_GYM_EXTERNAL``
names) on many random paths where that is given (those comparisons are deselected in a plain clone;
everything else runs everywhere)."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
import reference_geometry as ref
from conftest import REPO_ROOT, empty_map, gap_map, maze_map, random_map

SQRT_HALF = math.sqrt(0.5)


def random_paths(rng: np.random.Generator, shape: tuple[int, int], n: int) -> Iterator[np.ndarray]:
    """Random polylines inside the map's extent: uniform, on the quarter-pixel grid (exact tangencies are
    common there), axis-aligned through pixel centres or edges, short jitters and zero-length segments."""
    h, w = shape
    lo, hi = np.array([-0.5, -0.5]), np.array([w - 0.5, h - 0.5])
    for i in range(n):
        k = int(rng.integers(2, 7))
        kind = i % 5
        if kind == 0:
            path = rng.uniform(lo, hi, size=(k, 2))
        elif kind == 1:
            path = np.round(rng.uniform(lo, hi, size=(k, 2)) * 4) / 4
        elif kind == 2:
            path = np.round(rng.uniform(lo, hi, size=(k, 2)) * 2) / 2
            path[1:, i % 2] = path[0, i % 2]
        elif kind == 3:
            path = np.clip(rng.uniform(lo, hi, 2) + np.cumsum(rng.normal(0, 1.5, size=(k, 2)), axis=0), lo, hi)
        else:
            path = rng.uniform(lo, hi, size=(k, 2))
            path[1] = path[0]
        yield path


MAPS = {"random60": random_map(), "dense30": random_map(seed=3, size=30, density=0.3), "maze21": maze_map(),
        "gap40": gap_map(), "empty12": empty_map(12)}


# -- the reference alone --------------------------------------------------------------------------------
def test_obstacles_are_the_occupied_centres_and_the_ring_outside() -> None:
    occ = np.zeros((2, 3), dtype=bool)
    occ[1, 2] = True
    got = {tuple(p) for p in ref.obstacle_points(occ).tolist()}
    ring = {(x, y) for x in range(-1, 4) for y in range(-1, 3) if x in (-1, 3) or y in (-1, 2)}
    assert len(ref.obstacle_points(occ)) == len(ring) + 1
    assert got == ring | {(2.0, 1.0)}


@pytest.mark.parametrize(
    "path, expected",
    [
        ([(0, 0), (2, 0)], 1.0),  # along the top row, the ring one pixel above
        ([(1, 1), (1, 1)], 1.0),  # a point beside the occupied pixel (2, 1) and the ring row below
        ([(0, 0.5), (2, 0.5)], 0.5),  # ends half a pixel above the occupied centre (2, 1)
        ([(1.25, 0.5), (1.25, 0.5)], math.hypot(0.75, 0.5)),  # to (2, 1), nearer than the ring
        ([(1.5, -0.5), (2.5, 0.5)], SQRT_HALF),  # half-way between ring and pixel centres
    ],
)
def test_exact_mindis_on_hand_made_cases(path: list, expected: float) -> None:
    occ = np.zeros((2, 3), dtype=bool)
    occ[1, 2] = True
    assert ref.exact_mindis(np.array(path, float), ref.obstacle_points(occ)) == pytest.approx(expected, abs=1e-12)


def test_a_segment_grazing_a_centre_at_its_interior_is_measured_there() -> None:
    """The nearest point may lie inside the segment, far from both ends: a long segment passing one
    obstacle at 1.25 px while its ends are 5 px or more from everything."""
    occ = np.zeros((41, 41), dtype=bool)
    occ[20, 20] = True
    pts = ref.obstacle_points(occ)
    path = np.array([[10.0, 21.25], [30.0, 21.25]])
    assert ref.exact_mindis(path, pts) == pytest.approx(1.25, abs=1e-12)
    assert ref.exact_mindis(path[:1], pts) == pytest.approx(math.hypot(10, 1.25), abs=1e-12)
    tilted = np.array([[10.0, 10.0], [30.0, 30.0]])  # straight through the centre
    assert ref.exact_mindis(tilted, pts) == 0.0
    assert math.isinf(ref.check(occ, {"path": tilted.tolist()})["objective"])


@pytest.mark.parametrize("name", sorted(MAPS))
def test_pruned_mindis_equals_the_unpruned_brute_force(name: str) -> None:
    occ = MAPS[name]
    pts = ref.obstacle_points(occ)
    rng = np.random.default_rng(len(name) * 7919)
    for path in random_paths(rng, occ.shape, 200):
        assert ref.exact_mindis(path, pts) == ref.brute_mindis(path, pts), path


def test_check_judges_feasibility_endpoints_and_reported_figures() -> None:
    occ = gap_map()
    through_gap = [[5.0, 10.0], [35.0, 10.0]]  # the 1-px gap at y = 10: exactly 1 px from its sides
    report = ref.check(occ, {"path": through_gap, "start": [5.0, 10.0], "goal": [35.0, 10.0]})
    assert report["ok"] and report["feasible"] and report["mindis"] == 1.0
    assert report["length"] == 30.0 and report["smoothness"] == 0.0
    assert report["objective"] == pytest.approx(0.002 * 30 + 7.65, abs=1e-12)
    assert not ref.check(occ, {"path": through_gap}, min_clearance=1.5)["feasible"]
    assert not ref.check(occ, {"path": [[5.0, 12.0], [35.0, 12.0]]})["feasible"]  # through the wall
    wrong = ref.check(occ, {"path": through_gap, "goal": [35.0, 11.0], "objective": report["objective"] + 1e-6})
    assert not wrong["ok"] and wrong["feasible"] and len(wrong["problems"]) == 2
    assert not ref.check(occ, {"path": [[5.0, 10.0], [math.nan, 10.0]]})["feasible"]
    assert not ref.check(occ, {"path": [[5.0, 10.0]]})["ok"]


def test_max_turn_drops_repeated_points_and_measures_the_sharpest_turn() -> None:
    assert ref.max_turn(np.array([[0, 0], [1, 0], [1, 0], [2, 0]], float)) == 0.0
    assert ref.max_turn(np.array([[0, 0], [1, 0], [1, 1], [2, 2]], float)) == pytest.approx(math.pi / 2)
    assert ref.max_turn(np.array([[0, 0], [1, 0], [0, 0]], float)) == pytest.approx(math.pi)
    assert ref.max_turn(np.array([[0, 0], [3, 4]], float)) == 0.0


def test_load_grid_reads_each_format(tmp_path: Path) -> None:
    import cv2

    occ = np.array([[False, True, False], [True, False, False]])
    np.save(tmp_path / "m.npy", occ)
    assert np.array_equal(ref.load_grid(tmp_path / "m.npy"), occ)
    (tmp_path / "m.map").write_bytes(b"type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n.TG\r\n@S.\r\n")
    assert np.array_equal(ref.load_grid(tmp_path / "m.map"), occ)
    grey = np.array([[254, 0, 205], [89, 90, 206]], dtype=np.uint8)  # free, occupied, unknown / occ, unk, free
    cv2.imwrite(str(tmp_path / "m.png"), grey)
    assert ref.load_grid(tmp_path / "m.png").tolist() == [[False, True, True], [True, True, False]]
    assert ref.load_grid(tmp_path / "m.png", unknown_occupied=False).tolist() == [[False, True, False],
                                                                                [True, False, False]]
    (tmp_path / "m.yaml").write_text("image: m.png\nnegate: 1\noccupied_thresh: 0.5\nfree_thresh: 0.1\n")
    # negate: p = v / 255 -> 254 and 205 occupied, 0 free, 89 / 90 unknown (0.35), 206 occupied
    assert ref.load_grid(tmp_path / "m.yaml", unknown_occupied=False).tolist() == [[True, False, True],
                                                                                 [False, False, True]]


# -- against the external checker, where it is given ----------------------------------------------------
@pytest.mark.external
@pytest.mark.parametrize("name", sorted(MAPS))
def test_reference_agrees_with_the_external_checker_on_random_paths(name: str, external_checker: ModuleType) -> None:
    occ = MAPS[name]
    pts = ref.obstacle_points(occ)
    assert {tuple(p) for p in pts.tolist()} == {tuple(p) for p in external_checker.obstacle_points(occ).tolist()}
    rng = np.random.default_rng(len(name) * 104729)
    for path in random_paths(rng, occ.shape, 300):
        ours, theirs = ref.check(occ, {"path": path.tolist()}), external_checker.check(occ, {"path": path.tolist()})
        assert ours["mindis"] == pytest.approx(theirs["mindis"], abs=1e-9), path
        assert ours["feasible"] == theirs["feasible"], path
        assert ours["smoothness"] == pytest.approx(theirs["smoothness"], abs=1e-12), path
        assert ours["length"] == pytest.approx(theirs["length"], abs=1e-12), path
        if theirs["mindis"] > 1e-6:  # through an obstacle centre, rounding decides between 1e-16 and 0
            assert ours["objective"] == pytest.approx(theirs["objective"], rel=1e-9), path


@pytest.mark.external
def test_reference_reads_the_shipped_maps_like_the_external_checker(external_checker: ModuleType) -> None:
    for path in sorted((REPO_ROOT / "maps").iterdir()):
        if path.suffix in (".map", ".png", ".pgm", ".yaml", ".npy"):
            for unknown in (True, False):
                assert np.array_equal(ref.load_grid(path, unknown), external_checker.load_grid(path, unknown)), path
