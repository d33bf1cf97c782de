"""standardise: crops and any-occupied downscaling that never free an occupied pixel."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import EXTERNAL_DIR
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from habc_gym.errors import InputError
from habc_gym.grid import GridMap, load_map, plan_standardise, standardise
from habc_gym.grid.resize import apply_plan

REPO_ROOT = Path(__file__).resolve().parents[2]
MAPS = REPO_ROOT / "maps"
EXTERNAL_MAPS = EXTERNAL_DIR / "maps" if EXTERNAL_DIR else Path("/nonexistent")


def reference_downscale(mask: np.ndarray, size: int) -> np.ndarray:
    """Slow any-of rule, straight from the definition, for a square mask of side n."""
    n = mask.shape[0]
    s = n / size
    out = np.zeros((size, size), dtype=bool)
    for i in range(size):
        r0, r1 = math.floor(i * s + 1e-12), math.ceil((i + 1) * s - 1e-12)
        for j in range(size):
            c0, c1 = math.floor(j * s + 1e-12), math.ceil((j + 1) * s - 1e-12)
            out[i, j] = mask[r0:r1, c0:c1].any()
    return out


def padded(grid: GridMap, plan) -> tuple[np.ndarray, np.ndarray]:
    top, bottom, left, right = plan.pad
    occ = np.pad(grid.occupied, ((top, bottom), (left, right)), constant_values=True)
    unk = np.pad(grid.unknown, ((top, bottom), (left, right)), constant_values=False)
    return occ, unk


grids = st.tuples(st.integers(1, 24), st.integers(1, 24)).flatmap(
    lambda hw: st.tuples(
        arrays(bool, hw, elements=st.booleans()),
        arrays(bool, hw, elements=st.booleans()),
    )
)


@settings(max_examples=150, deadline=None)
@given(grids, st.integers(1, 20), st.sampled_from(["auto", "crop", "scale"]), st.booleans())
def test_never_frees_an_occupied_pixel(
    masks: tuple[np.ndarray, np.ndarray], size: int, method: str, unknown_occupied: bool
) -> None:
    obstacle, unknown = masks
    unknown = unknown & ~obstacle
    occupied = obstacle | unknown if unknown_occupied else obstacle
    grid = GridMap(occupied, unknown=unknown)
    plan = plan_standardise(grid, size, method=method)
    out = apply_plan(grid, plan)
    assert out.shape == (size, size)
    rows, cols = np.nonzero(occupied)
    xt, yt = plan.to_target(cols.astype(float), rows.astype(float))
    ct, rt = np.floor(xt + 0.5).astype(int), np.floor(yt + 0.5).astype(int)
    inside = (rt >= 0) & (rt < size) & (ct >= 0) & (ct < size)
    if plan.method == "scale":
        assert inside.all()  # scaling keeps everything
    assert out.occupied[rt[inside], ct[inside]].all()
    # unknown stays unknown, after occupied; the grid's policy is kept
    occ_p, unk_p = padded(grid, plan)
    if plan.method == "scale":
        assert np.array_equal(out.occupied, reference_downscale(occ_p, size))
        expected_unknown = reference_downscale(unk_p, size) & ~reference_downscale(occ_p & ~unk_p, size)
        assert np.array_equal(out.unknown, expected_unknown)
    else:
        r, c = plan.window
        assert np.array_equal(out.occupied, occ_p[r : r + size, c : c + size])
        assert np.array_equal(out.unknown, unk_p[r : r + size, c : c + size])
    if unknown_occupied:
        assert not (out.unknown & ~out.occupied).any()
    else:
        assert not (out.unknown & out.occupied).any()


def test_crop_512_to_500_picks_the_most_free_window() -> None:
    occupied = np.zeros((512, 512), dtype=bool)
    occupied[:30, :] = True  # a band along the top: the best window starts at row 12
    occupied[:, 500:] = True  # and along the right: it starts at column 0
    grid = GridMap(occupied)
    plan = plan_standardise(grid)
    assert plan.method == "crop" and plan.window == (12, 0) and plan.pad == (0, 0, 0, 0)
    out = apply_plan(grid, plan)
    assert out.shape == (500, 500)
    assert np.array_equal(out.occupied, occupied[12:, :500])
    assert out.resolution == grid.resolution


def test_crop_ties_go_to_top_left_and_keep_points_constrain() -> None:
    grid = GridMap(np.zeros((20, 20), dtype=bool))
    assert plan_standardise(grid, 16).method == "scale"  # 25 % larger: auto scales
    assert plan_standardise(grid, 16, method="crop").window == (0, 0)
    assert plan_standardise(grid, 16, keep=[(19, 19)], method="crop").window == (4, 4)
    assert plan_standardise(grid, 16, keep=[(2, 18)], method="crop").window == (3, 0)
    with pytest.raises(InputError, match="no 16x16 window"):
        plan_standardise(grid, 16, keep=[(0, 0), (19, 19)], method="crop")
    with pytest.raises(InputError, match="keep point"):
        plan_standardise(grid, 16, keep=[(25, 0)], method="crop")


def test_scale_non_integer_factor_and_padding() -> None:
    occupied = np.zeros((30, 45), dtype=bool)
    occupied[14, 21] = True  # one obstacle pixel
    grid = GridMap(occupied, resolution=0.1, origin=(2.0, 3.0, 0.0))
    plan = plan_standardise(grid, 20)
    assert plan.method == "scale" and plan.side == 45 and plan.pad == (7, 8, 0, 0)
    out = apply_plan(grid, plan)
    assert out.shape == (20, 20)
    assert out.resolution == pytest.approx(0.1 * 45 / 20)
    # padding rows are occupied: target rows covering padded rows 0..6 and 37..44
    assert out.occupied[0].all() and out.occupied[-1].all()
    # the obstacle (padded row 21, col 21; s = 2.25) lies only in target row 9 (covers rows
    # 20..22) and column 9 (columns 20..22); column 10 covers 22..24, row 8 covers 18..20
    inner = out.occupied[4:16]
    assert inner.sum() == 1 and out.occupied[9, 9]
    # one on the seam between two target pixels marks both
    seam = occupied.copy()
    seam[14, 22] = True
    assert apply_plan(GridMap(seam), plan).occupied[4:16].sum() == 2
    # world coordinates are kept: an obstacle's world point lies in the target pixel holding it
    wx, wy = grid.pixel_to_world(21, 14)
    tx, ty = out.world_to_pixel(wx, wy)
    assert (round(tx), round(ty)) == (9, 9)


def rotated_world(grid: GridMap, x: float, y: float) -> tuple[float, float]:
    """ROS world point of pixel (x, y), the origin's yaw included."""
    ox, oy, yaw = grid.origin
    dx, dy = (x + 0.5) * grid.resolution, (grid.height - 0.5 - y) * grid.resolution
    return ox + math.cos(yaw) * dx - math.sin(yaw) * dy, oy + math.sin(yaw) * dx + math.cos(yaw) * dy


@pytest.mark.parametrize("yaw", [0.0, 0.3])
@pytest.mark.parametrize("method, size", [("crop", 25), ("crop", 45), ("scale", 25), ("scale", 60)])
def test_world_frame_is_kept(method: str, size: int, yaw: float) -> None:
    grid = GridMap(np.zeros((40, 30), dtype=bool), resolution=0.5, origin=(1.0, -2.0, yaw))
    plan = plan_standardise(grid, size, method=method)
    out = apply_plan(grid, plan)
    for x, y in [(0.0, 0.0), (13.0, 20.0), (29.0, 39.0), (-0.5, 39.5)]:
        assert rotated_world(out, *plan.to_target(x, y)) == pytest.approx(rotated_world(grid, x, y))
        if yaw == 0.0:
            assert out.pixel_to_world(*plan.to_target(x, y)) == pytest.approx(grid.pixel_to_world(x, y))


def test_identity_and_small_maps_are_padded() -> None:
    occupied = np.random.default_rng(3).random((50, 50)) < 0.3
    grid = GridMap(occupied)
    same = standardise(grid, 50)
    assert np.array_equal(same.occupied, occupied)
    small = GridMap(np.zeros((10, 6), dtype=bool))
    out = standardise(small, 12)
    assert out.shape == (12, 12)
    assert out.occupied.sum() == 12 * 12 - 60  # only the padding is occupied
    assert not out.occupied[1:11, 3:9].any()


def test_bad_arguments() -> None:
    grid = GridMap(np.zeros((4, 4), dtype=bool))
    for kwargs in ({"size": 0}, {"size": 2.5}, {"method": "nearest"}, {"crop_tolerance": -1}):
        with pytest.raises(InputError):
            standardise(grid, **kwargs)
    plan = plan_standardise(grid, 2)
    with pytest.raises(InputError):
        apply_plan(GridMap(np.zeros((5, 4), dtype=bool)), plan)


# --------------------------------------------------------------------------------------------------
# The shipped maps are what scripts/make_maps.py makes from the sources


def _make_maps() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_maps", REPO_ROOT / "scripts" / "make_maps.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.external
@pytest.mark.skipif(not EXTERNAL_MAPS.is_dir(), reason=f"source maps folder {EXTERNAL_MAPS} is absent")
def test_shipped_maps_rebuild_identically() -> None:
    make_maps = _make_maps()
    for name, source, how in make_maps.BUILT:
        built, account = make_maps.build(EXTERNAL_MAPS / source, how)
        shipped = load_map(MAPS / name)
        assert np.array_equal(built.occupied, shipped.occupied), name
        assert np.array_equal(built.unknown, shipped.unknown), name
        assert "500x500" in account
    for name in make_maps.COPIED:
        assert (MAPS / name).read_bytes() == (EXTERNAL_MAPS / name).read_bytes(), name
