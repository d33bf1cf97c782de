"""Benchmark cases on the shipped maps (``maps/``), shared by ``bench_budget.py``, ``bench_maps.py``
and ``bench_corridor.py``.

A case is a name: a built-in instance (``A_MD`` ... ``F_VA``, ``habc-gym instances``), a key of
:data:`MAP_CASES` (a shipped map file with a start and goal) or of :data:`GENERATED_CASES` (a
seeded generated map with a start and goal). :func:`case` turns it into ``(grid, start, goal)``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from habc_gym.api import resolve_map
from habc_gym.grid.generate import maze_map
from habc_gym.grid.gridmap import GridMap
from habc_gym.instances import get_instance, instance_grid

MAPS = Path(__file__).resolve().parents[1] / "maps"
#: name -> (map file in maps/, start, goal). The maze and random scenarios come from the maps'
#: Moving AI .scen files; willow's and turtlebot3's endpoints were picked in free space far apart
#: (turtlebot3: the arena's left and right corners, the straight line between them blocked by
#: the middle row of pillars; clearance 8.5 and 5 px). The ``-w1`` / ``-w2`` cases (:data:`WIDE`)
#: were picked by ``benchmarks/pick_wide.py``: far apart along the free space, both endpoints
#: clearing 6 px. The 8room cases were picked the same way, but no point of that map clears more
#: than 4.1 px and its doors are 1 px wide, so they stand with the narrow cases.
MAP_CASES = {
    "maze-1": ("maze512-1-0.map", (161, 461), (166, 475)),
    "maze-2": ("maze512-1-0.map", (49, 375), (32, 435)),
    "random35-1": ("random512-35-1.map", (75, 60), (507, 258)),
    "random35-2": ("random512-35-1.map", (388, 193), (24, 500)),
    "willow": ("willow-2010-02-18-0.10.yaml", (172, 9), (349, 569)),
    "turtlebot3": ("turtlebot3_world.yaml", (152, 184), (242, 184)),
    "forest-w1": ("darkforest.map", (73, 66), (433, 449)),
    "forest-w2": ("darkforest.map", (451, 159), (60, 404)),
    "city-w1": ("Berlin_0_512.map", (5, 5), (506, 506)),
    "city-w2": ("Berlin_0_512.map", (501, 5), (81, 506)),
    "8room-1": ("8room_000.map", (508, 508), (4, 4)),
    "8room-2": ("8room_000.map", (500, 4), (4, 508)),
    "turtlebot3-w1": ("turtlebot3_world.yaml", (218, 139), (182, 228)),
    "turtlebot3-w2": ("turtlebot3_world.yaml", (159, 167), (244, 196)),
    "willow-w1": ("willow-2010-02-18-0.10.yaml", (174, 12), (346, 567)),
    "willow-w2": ("willow-2010-02-18-0.10.yaml", (127, 390), (553, 174)),
    "intel-w1": ("intel.pgm", (247, 758), (611, 195)),
    "intel-w2": ("intel.pgm", (767, 611), (107, 238)),
}
#: the narrow-passage scenarios (bottleneck clearance 1 px)
NARROW = ("maze-1", "maze-2", "random35-1", "random35-2")
#: wide endpoints (clearing 6 px) far apart on the real maps: forest, city, indoor (turtlebot3), SLAM
#: (willow, intel)
WIDE = ("forest-w1", "forest-w2", "city-w1", "city-w2", "turtlebot3-w1", "turtlebot3-w2",
        "willow-w1", "willow-w2", "intel-w1", "intel-w2")


def maze4() -> GridMap:
    """A 512 x 512 corridor maze (``habc_gym.grid.generate``'s kind, seed 4) with 4 px corridors
    between 1 px walls: a corridor's middle clears 2 px (a junction's up to 2.8)."""
    return GridMap(maze_map(512, np.random.default_rng(4), 5, 1), source="<generated maze 512, 4 px, seed 4>")


def willow2x() -> GridMap:
    """``willow-2010-02-18-0.10.yaml`` enlarged twice (each pixel a 2 x 2 block: no wall opens):
    1216 x 1132, a SLAM map of more than a million cells, as ROS maps at 0.05 m often are."""
    grid = resolve_map(MAPS / "willow-2010-02-18-0.10.yaml")
    occ = np.kron(grid.occupied, np.ones((2, 2), dtype=bool))
    return GridMap(occ, source="<willow-2010-02-18-0.10 enlarged 2x>")


#: name -> (map maker, start, goal); the endpoints were picked by ``benchmarks/pick_wide.py``
#: (willow2x: willow-w1's, doubled)
GENERATED_CASES = {
    "maze4": (maze4, (487, 463), (2, 47)),
    "willow2x-w1": (willow2x, (348, 24), (692, 1134)),
}


def case(name: str) -> tuple[object, tuple[float, float], tuple[float, float]]:
    """``(grid, start, goal)`` of a case name (an instance name or a key of :data:`MAP_CASES` or
    :data:`GENERATED_CASES`)."""
    if name in MAP_CASES:
        file, start, goal = MAP_CASES[name]
        return resolve_map(MAPS / file), start, goal
    if name in GENERATED_CASES:
        make, start, goal = GENERATED_CASES[name]
        return make(), start, goal
    inst = get_instance(name)
    return instance_grid(name), inst.start, inst.goal
