#!/usr/bin/env python3
"""Write ``configs/instances.yml``: the paper's 24 instances (Table 1) on our 500 x 500 maps.

    python scripts/make_instances.py [--maps maps] [--out configs/instances.yml]
    python scripts/make_instances.py --clear        # writes configs/instances_clear.yml

``--clear`` writes the second instance set, ``A_MD_clear`` ... ``F_VA_clear``: the same 24 Table 1
endpoints placed with ``--min-clearance`` (default ``CLEAR_CLEARANCE`` = 5 px) instead of 2 px. Most
of the main set's endpoints sit 2 px from an obstacle, and since ``mindis`` of a path is at most the
clearance of its endpoints, the safety term ``w2 / mindis`` is then the same 3.825 for every
algorithm; the clear set lets the safety term tell the algorithms apart.

Deterministic. For each endpoint of Table 1 (``(x, y)`` = column, row): compute the clearance field
(Euclidean distance from each pixel centre to the nearest occupied pixel centre, with a ring of
virtual occupied pixels just outside the image) and the largest 4-connected component of free pixels.
If the Table 1 pixel is outside that component or its clearance is below ``MIN_CLEARANCE`` px, move
it to the nearest pixel of the component with clearance >= ``MIN_CLEARANCE`` (Euclidean; ties broken
by row, then column) and record the move. Run ``scripts/make_maps.py`` first.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
if str(REPO_ROOT) not in sys.path:  # run as a plain script from a checkout
    sys.path.insert(0, str(REPO_ROOT))

import numpy as np  # noqa: E402
from scipy import ndimage  # noqa: E402

from habc_gym.geometry.distance import ClearanceField  # noqa: E402
from habc_gym.grid import load_map  # noqa: E402

MIN_CLEARANCE = 2.0
CLEAR_CLEARANCE = 5.0
CLEAR_SUFFIX = "_clear"

MAPS = {
    "A": ("A_irregular.png", "irregular"),
    "B": ("B_street.png", "street"),
    "C": ("C_forest.png", "forest"),
    "D": ("D_indoor.png", "indoor"),
    "E": ("E_laser_intel.png", "laser"),
    "F": ("F_laser_willow.png", "laser"),
}

# Table 1 of the paper: (start, target) as (x, y). Its Map F rows are right (Table 9's are not).
TABLE1 = {
    "A_MD": ((30, 30), (470, 460)),
    "A_SD": ((445, 45), (75, 480)),
    "A_HA": ((235, 25), (250, 485)),
    "A_VA": ((25, 265), (465, 280)),
    "B_MD": ((15, 15), (445, 455)),
    "B_SD": ((415, 15), (55, 470)),
    "B_HA": ((245, 20), (255, 485)),
    "B_VA": ((15, 235), (480, 265)),
    "C_MD": ((17, 61), (443, 479)),
    "C_SD": ((477, 67), (23, 440)),
    "C_HA": ((248, 18), (216, 478)),
    "C_VA": ((18, 265), (451, 238)),
    "D_MD": ((40, 40), (455, 450)),
    "D_SD": ((455, 45), (48, 458)),
    "D_HA": ((228, 24), (235, 470)),
    "D_VA": ((37, 245), (459, 259)),
    "E_MD": ((75, 60), (400, 440)),
    "E_SD": ((370, 80), (105, 440)),
    "E_HA": ((220, 60), (220, 445)),
    "E_VA": ((105, 275), (380, 275)),
    "F_MD": ((90, 110), (320, 415)),
    "F_SD": ((400, 90), (115, 409)),
    "F_HA": ((244, 90), (230, 415)),
    "F_VA": ((100, 285), (420, 280)),
}


def largest_component(free: np.ndarray) -> np.ndarray:
    """Mask of the largest 4-connected component of ``free`` (ties: lowest label)."""
    labels, count = ndimage.label(free, structure=ndimage.generate_binary_structure(2, 1))
    if count == 0:
        raise SystemExit("map has no free pixel")
    sizes = np.bincount(labels.ravel())[1:]
    return labels == (int(np.argmax(sizes)) + 1)


def place(point: tuple[int, int], ok: np.ndarray) -> tuple[tuple[int, int], float]:
    """``point`` if ``ok`` there, else the nearest ``ok`` pixel (ties: row, then column)."""
    x, y = point
    if ok[y, x]:
        return (x, y), 0.0
    rows, cols = np.nonzero(ok)
    d2 = (rows - y) ** 2 + (cols - x) ** 2
    best = np.lexsort((cols, rows, d2))[0]
    return (int(cols[best]), int(rows[best])), math.sqrt(float(d2[best]))


def fmt(point: tuple[int, int]) -> str:
    """``[x, y]``."""
    return f"[{point[0]}, {point[1]}]"


def main(argv: list[str] | None = None) -> int:
    """Compute the instances and write the YAML; print a table of the moves."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", type=Path, default=REPO_ROOT / "maps")
    parser.add_argument("--out", type=Path, help="output file (default configs/instances.yml, with --clear "
                        "configs/instances_clear.yml)")
    parser.add_argument("--clear", action="store_true",
                        help=f"the clear set: names with {CLEAR_SUFFIX!r}, clearance >= --min-clearance")
    parser.add_argument("--min-clearance", type=float, help=f"endpoint clearance in px (default {MIN_CLEARANCE:g}, "
                        f"with --clear {CLEAR_CLEARANCE:g})")
    args = parser.parse_args(argv)
    min_clearance = args.min_clearance or (CLEAR_CLEARANCE if args.clear else MIN_CLEARANCE)
    suffix = CLEAR_SUFFIX if args.clear else ""
    out = args.out or REPO_ROOT / "configs" / ("instances_clear.yml" if args.clear else "instances.yml")

    if args.clear:
        lines = [
            "# The clear instance set: the paper's 24 Table 1 endpoints on our 500 x 500 stand-in maps, each",
            f"# at a pixel with clearance >= {min_clearance:g} px (configs/instances.yml asks for 2 px only).",
            f"# Generated by scripts/make_instances.py --clear --min-clearance {min_clearance:g}; do not edit by hand.",
            "# (x, y) = (column, row) pixels, origin at the centre of the top-left pixel.",
            "# start/goal: what we use. *_paper: Table 1. *_moved_px: how far we moved it, because the",
            "# Table 1 pixel was outside the map's largest 4-connected free component or had clearance",
            f"# < {min_clearance:g} px (distance to the nearest occupied pixel centre, image border = occupied).",
            "instances:",
        ]
    else:
        lines = [
            "# The paper's 24 test instances (Table 1) on our 500 x 500 stand-in maps.",
            "# Generated by scripts/make_instances.py; do not edit by hand.",
            "# (x, y) = (column, row) pixels, origin at the centre of the top-left pixel.",
            "# start/goal: what we use. *_paper: Table 1. *_moved_px: how far we moved it, because the",
            "# Table 1 pixel was outside the map's largest 4-connected free component or had clearance",
            f"# < {min_clearance:g} px (distance to the nearest occupied pixel centre, image border = occupied).",
            "instances:",
        ]
    for letter, (map_name, kind) in MAPS.items():
        grid = load_map(args.maps / map_name)
        clearance = ClearanceField(grid.occupied).map_clearance
        ok = largest_component(~grid.occupied) & (clearance >= min_clearance)
        for direction in ("MD", "SD", "HA", "VA"):
            name = f"{letter}_{direction}"
            entry = [f"  {name}{suffix}:", f"    map: {map_name}", f"    kind: {kind}"]
            moves = []
            for role, paper in zip(("start", "goal"), TABLE1[name], strict=True):
                used, moved = place(paper, ok)
                entry.append(f"    {role}: {fmt(used)}")
                entry.append(f"    {role}_paper: {fmt(paper)}")
                entry.append(f"    {role}_moved_px: {moved:.3f}")
                entry.append(f"    {role}_clearance_px: {clearance[used[1], used[0]]:.3f}")
                moves.append(f"{role} {fmt(paper)} -> {fmt(used)} ({moved:.2f} px)" if moved else f"{role} kept")
            lines.extend(entry)
            print(f"{name}{suffix}: {'; '.join(moves)}")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
