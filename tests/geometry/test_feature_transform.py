"""The numba feature transform, cell lists and start component against scipy/numpy, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from habc_gym.geometry import distance
from habc_gym.geometry.distance import ClearanceField, _feature_transform, cells_where, component_of, joins


def _grid(seed: int, h: int, w: int, density: float, blocks: bool) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if blocks:  # block-shaped obstacles: many equidistant obstacles, so many ties
        occ = np.kron(rng.random((h // 3 + 1, w // 3 + 1)) < density, np.ones((3, 3), dtype=bool))[:h, :w]
    else:
        occ = rng.random((h, w)) < density
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True  # the field's padding ring
    return np.ascontiguousarray(occ)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), h=st.integers(2, 45), w=st.integers(2, 45),
       density=st.floats(0.0, 0.7), blocks=st.booleans())
def test_feature_transform_is_scipys_bit_for_bit(seed: int, h: int, w: int, density: float, blocks: bool) -> None:
    occ = _grid(seed, h, w, density, blocks)
    dist, (near_y, near_x) = ndimage.distance_transform_edt(~occ, return_indices=True)
    got_dist, got_y, got_x = _feature_transform(occ)
    assert np.array_equal(got_y, near_y) and np.array_equal(got_x, near_x)  # same nearest obstacle, ties too
    assert np.array_equal(got_dist, dist)
    assert got_y.dtype == got_x.dtype == np.int16 and got_dist.dtype == np.float64


def test_the_features_take_int32_where_int16_cannot_hold_them(monkeypatch) -> None:
    """Up to 32767 a side the feature indices are int16; beyond, int32 (the same values: here the
    int32 kernels forced on a small grid, the field and every kernel that reads it alike)."""
    assert distance.feature_dtype(32767, 10) is np.int16 and distance.feature_dtype(10, 32768) is np.int32
    occ = _grid(3, 40, 33, 0.3, True)
    small = ClearanceField(occ[1:-1, 1:-1])
    monkeypatch.setattr(distance, "feature_dtype", lambda h, w: np.int32)
    wide = ClearanceField(occ[1:-1, 1:-1])
    assert wide.near_y.dtype == np.int32 and small.near_y.dtype == np.int16
    for name in ("dist", "near_y", "near_x"):
        assert np.array_equal(getattr(wide, name), getattr(small, name))
    assert np.array_equal(wide.medial_axis(), small.medial_axis())


def test_clearance_field_matches_the_scipy_construction() -> None:
    occ = _grid(3, 70, 90, 0.1, False)[1:-1, 1:-1]
    field = ClearanceField(occ)
    padded = np.ones((occ.shape[0] + 2, occ.shape[1] + 2), dtype=bool)
    padded[1:-1, 1:-1] = occ
    dist, (near_y, near_x) = ndimage.distance_transform_edt(~padded, return_indices=True)
    assert np.array_equal(field.dist, dist) and np.array_equal(field.near_y, near_y)
    assert np.array_equal(field.near_x, near_x) and np.array_equal(field.occ, padded.astype(np.uint8))
    assert not field.dist.flags.writeable


@pytest.mark.parametrize("seed", range(5))
def test_medial_axis_is_the_numpy_formula(seed: int) -> None:
    occ = _grid(seed, 50, 40, 0.15, seed % 2 == 0)[1:-1, 1:-1]
    field = ClearanceField(occ)
    ny = field.near_y[1:-1, 1:-1].astype(np.int64)
    nx = field.near_x[1:-1, 1:-1].astype(np.int64)
    h, w = ny.shape
    for gap in (2.0 * np.sqrt(2.0), 1.0, 3.5):
        want = np.zeros((h, w), dtype=bool)
        for dy, dx in ((0, 1), (1, 0)):
            jump = (ny[:h - dy, :w - dx] - ny[dy:, dx:]) ** 2 + (nx[:h - dy, :w - dx] - nx[dy:, dx:]) ** 2 > gap * gap
            want[:h - dy, :w - dx] |= jump
            want[dy:, dx:] |= jump
        want &= field.map_clearance > 0
        assert np.array_equal(field.medial_axis(gap), want)


@pytest.mark.parametrize("seed", range(5))
def test_cells_where_and_component_of_agree_with_numpy_and_ndimage(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mask = rng.random((37, 53)) < 0.55
    rows, cols = cells_where(mask)
    want_r, want_c = np.nonzero(mask)
    assert np.array_equal(rows, want_r) and np.array_equal(cols, want_c) and rows.dtype == np.int32
    labels, _ = ndimage.label(mask, structure=np.ones((3, 3), dtype=int))
    for r, c in zip(rows[::97], cols[::97], strict=True):
        assert np.array_equal(component_of(mask, r, c), labels == labels[r, c])
    off = np.argwhere(~mask)[0]
    assert not component_of(mask, *off).any()


@pytest.mark.parametrize("seed", range(5))
def test_joins_is_whether_the_second_cell_is_in_the_first_ones_component(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mask = rng.random((41, 29)) < 0.5 + 0.03 * seed  # near the percolation threshold: some join
    labels, _ = ndimage.label(mask, structure=np.ones((3, 3), dtype=int))
    cells = rng.integers(0, (41, 29), (60, 2))
    answers = set()
    for (r0, c0), (r1, c1) in zip(cells[::2], cells[1::2], strict=True):
        want = bool(mask[r0, c0] and mask[r1, c1] and labels[r0, c0] == labels[r1, c1])
        assert joins(mask, r0, c0, r1, c1) == want == bool(component_of(mask, r0, c0)[r1, c1])
        answers.add(want)
    assert answers == {True, False}  # both answers were asked for
    assert joins(np.eye(9, dtype=bool), 0, 0, 8, 8)  # corners touch
    apart = np.ones((9, 9), dtype=bool)
    apart[:, 4] = False  # a wall between the halves: no corner joins them
    assert not joins(apart, 0, 0, 8, 8) and joins(apart, 0, 0, 8, 3)


@pytest.mark.parametrize("shape", [(1, 41), (41, 1), (2, 2), (64, 7)])
def test_component_of_on_thin_masks_joins_diagonal_neighbours(shape: tuple[int, int]) -> None:
    rng = np.random.default_rng(sum(shape))
    mask = rng.random(shape) < 0.6
    mask.flat[0] = True
    labels, _ = ndimage.label(mask, structure=np.ones((3, 3), dtype=int))
    assert np.array_equal(component_of(mask, 0, 0), labels == labels[0, 0])
    stair = np.eye(9, dtype=bool)  # cells touching only at corners: one 8-connected component
    assert component_of(stair, 0, 0).sum() == 9


def test_the_banded_transform_under_a_deadline_is_the_same_and_stops_at_it(monkeypatch) -> None:
    """Under a deadline the field is computed a band of rows at a time (the same arrays, bit for
    bit, whatever the band); a deadline that passes makes it raise, and a Problem says "none
    within the time budget"."""
    import time

    from habc_gym.errors import NoFeasiblePath
    from habc_gym.geometry import distance
    from habc_gym.grid.gridmap import GridMap
    from habc_gym.problem import Problem

    occ = np.random.default_rng(3).random((67, 45)) < 0.2
    whole = ClearanceField(occ)
    for band in (45, 47 * 3, 10_000):
        monkeypatch.setattr(distance, "FIELD_BAND_CELLS", band)
        banded = ClearanceField(occ, deadline=time.perf_counter() + 600)
        for name in ("dist", "near_y", "near_x", "occ"):
            np.testing.assert_array_equal(getattr(banded, name), getattr(whole, name))
    with pytest.raises(distance.FieldTimeout):
        ClearanceField(occ, deadline=time.perf_counter() - 1)
    occ[:5, :5] = occ[-5:, -5:] = False
    with pytest.raises(NoFeasiblePath, match="time budget.*distance field of 67 x 45"):
        Problem(GridMap(occ), (2, 2), (42, 64), deadline=time.perf_counter() - 1)
