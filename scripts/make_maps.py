#!/usr/bin/env python3
"""Build the six shipped 500 x 500 maps (paper maps A-F) and copy the shipped originals.

    python scripts/make_maps.py SOURCE_DIR [--out maps]

SOURCE_DIR holds the public source maps: the originals that ship in ``maps/`` and ``random512-10-0.map``
(``maps/README.md`` names the repository, commit and licence of each). Deterministic: the same sources
give byte-identical outputs. ``maps/README.md`` records what this does to each file.

* B, C (Moving AI, 512 x 512): crop the 500 x 500 window holding the most free pixels
  (ties: smallest row, then column offset); no resampling.
* A (random512-10-0, 10 % single-pixel noise) and D (8room_000, 7 px rooms with 1 px doors):
  at 1 px per cell these are mazes in which a path of clearance >= 1 px must run exactly along
  pixel rows (a sampling planner finds none), unlike the paper's maps A and D. We take the
  ``ceil(500 / k)`` square window holding the most free pixels (same tie rule) and enlarge it
  ``k`` times with nearest-neighbour (each cell becomes a k x k block: nothing opens or closes),
  then keep the top-left 500 x 500: A with k = 5 (scattered 5 px blocks, a chaotic field), D with
  k = 8 (56 px rooms, 8 px walls and doors).
* E (intel.pgm, bare image, ROS defaults) and F (willow YAML): unknown counts as occupied (willow's
  walls are mid-grey, i.e. unknown); crop to the bounding box of known cells plus a margin of
  ``MARGIN`` px (clipped to the image), pad to a square with occupied pixels (centred), downscale to
  500 with the any-occupied rule.
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
if str(REPO_ROOT) not in sys.path:  # run as a plain script from a checkout
    sys.path.insert(0, str(REPO_ROOT))

import numpy as np  # noqa: E402

from habc_gym.grid import GridMap, ResizePlan, load_map, plan_standardise, save_map_png  # noqa: E402
from habc_gym.grid.resize import apply_plan  # noqa: E402

SIZE = 500
MARGIN = 10
"""Pixels of margin kept around the known cells of the laser maps."""

# output name, source file, how
BUILT = (
    ("A_irregular.png", "random512-10-0.map", "upscale5"),
    ("B_street.png", "Berlin_0_512.map", "crop"),
    ("C_forest.png", "darkforest.map", "crop"),
    ("D_indoor.png", "8room_000.map", "upscale8"),
    ("E_laser_intel.png", "intel.pgm", "laser"),
    ("F_laser_willow.png", "willow-2010-02-18-0.10.yaml", "laser"),
)
COPIED = (
    "maze512-1-0.map",
    "random512-10-0.map.scen",
    "willow-2010-02-18-0.10.pgm",
    "willow-2010-02-18-0.10.yaml",
    "turtlebot3_world.pgm",
    "turtlebot3_world.yaml",
)


def known_bbox(grid: GridMap, margin: int) -> tuple[int, int, int, int]:
    """``(row0, row1, col0, col1)`` (inclusive) of the cells that are not unknown, plus ``margin``
    pixels, clipped to the image."""
    rows = np.flatnonzero((~grid.unknown).any(axis=1))
    cols = np.flatnonzero((~grid.unknown).any(axis=0))
    if rows.size == 0:
        raise SystemExit(f"{grid.source}: no known cells")
    return (
        max(0, int(rows[0]) - margin),
        min(grid.height - 1, int(rows[-1]) + margin),
        max(0, int(cols[0]) - margin),
        min(grid.width - 1, int(cols[-1]) + margin),
    )


def build(source: Path, how: str) -> tuple[GridMap, str]:
    """The standardised grid and a one-line account of what was done."""
    grid = load_map(source, unknown="occupied")
    steps = []
    if how == "laser":
        r0, r1, c0, c1 = known_bbox(grid, MARGIN)
        steps.append(
            f"{grid.width}x{grid.height} -> crop to known-cell bounding box + {MARGIN} px margin: "
            f"rows {r0}..{r1}, columns {c0}..{c1} ({c1 - c0 + 1}x{r1 - r0 + 1})"
        )
        grid = GridMap(
            grid.occupied[r0 : r1 + 1, c0 : c1 + 1],
            grid.resolution,
            grid.origin,
            grid.source,
            grid.unknown[r0 : r1 + 1, c0 : c1 + 1],
        )
        plan = plan_standardise(grid, SIZE, method="scale")
    elif how.startswith("upscale"):
        return upscale(grid, int(how.removeprefix("upscale")))
    else:
        plan = plan_standardise(grid, SIZE, method="crop")
    out = apply_plan(grid, plan)
    check_no_wall_opened(grid, out, plan)
    steps.append(plan.describe())
    return out, "; ".join(steps)


def upscale(grid: GridMap, k: int) -> tuple[GridMap, str]:
    """The most-free ``ceil(SIZE / k)`` window, each cell enlarged to ``k x k``, cut to SIZE."""
    side = -(-SIZE // k)
    free = np.pad((~grid.occupied).astype(np.int64).cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    counts = free[side:, side:] - free[:-side, side:] - free[side:, :-side] + free[:-side, :-side]
    r0, c0 = (int(v) for v in np.unravel_index(np.argmax(counts), counts.shape))  # first max: row, then col
    occ = grid.occupied[r0 : r0 + side, c0 : c0 + side]
    unk = grid.unknown[r0 : r0 + side, c0 : c0 + side]
    big = np.kron(occ, np.ones((k, k), dtype=bool))[:SIZE, :SIZE]
    big_unk = np.kron(unk, np.ones((k, k), dtype=bool))[:SIZE, :SIZE]
    # the block of source cell (r, c) covers target rows r*k .. r*k + k - 1: nothing opens
    corners = big[::k, ::k]
    assert np.array_equal(corners, occ[: corners.shape[0], : corners.shape[1]])
    account = (f"{grid.width}x{grid.height} -> window rows {r0}..{r0 + side - 1}, columns {c0}..{c0 + side - 1} "
               f"({side}x{side}, most free), each cell enlarged to {k}x{k} (nearest neighbour), top-left "
               f"{SIZE}x{SIZE} kept")
    return GridMap(big, grid.resolution / k, grid.origin, grid.source, big_unk), account


def check_no_wall_opened(src: GridMap, out: GridMap, plan: ResizePlan) -> None:
    """Every occupied source pixel inside the result's extent lands on an occupied pixel."""
    rows, cols = np.nonzero(src.occupied)
    xt, yt = plan.to_target(cols.astype(float), rows.astype(float))  # type: ignore[arg-type]
    ct, rt = np.floor(xt + 0.5).astype(int), np.floor(yt + 0.5).astype(int)
    inside = (rt >= 0) & (rt < out.height) & (ct >= 0) & (ct < out.width)
    if not out.occupied[rt[inside], ct[inside]].all():
        raise SystemExit(f"{src.source}: standardising opened a wall (bug)")


def sha256(path: Path) -> str:
    """Hex digest of a file."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def main(argv: list[str] | None = None) -> int:
    """Build and copy; print one line per output."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", type=Path, help="the folder of the public source maps (maps/README.md names them)")
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "maps")
    args = parser.parse_args(argv)
    if not args.source.is_dir():
        print(f"error: source folder {args.source} not found", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    for name, src_name, how in BUILT:
        grid, account = build(args.source / src_name, how)
        target = args.out / name
        save_map_png(grid, target)
        back = load_map(target)
        assert np.array_equal(back.occupied, grid.occupied) and np.array_equal(back.unknown, grid.unknown)
        print(
            f"{name}: from {src_name}: {account}; free {100 * (~grid.occupied).mean():.2f} %, "
            f"unknown {100 * grid.unknown.mean():.2f} %, {target.stat().st_size} bytes"
        )
    for name in COPIED:
        shutil.copyfile(args.source / name, args.out / name)
        if sha256(args.source / name) != sha256(args.out / name):
            raise SystemExit(f"copy of {name} differs from its source")
        print(f"{name}: copied byte-for-byte, sha256 {sha256(args.out / name)[:16]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
