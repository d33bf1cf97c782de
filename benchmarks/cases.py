"""Benchmark cases on the shipped maps (``maps/``), shared by ``bench_budget.py`` and ``bench_maps.py``.

A case is a name: a built-in instance (``A_MD`` ... ``F_VA``, ``habc-gym instances``) or a key of
:data:`MAP_CASES` (a shipped map file with a start and goal). :func:`case` turns it into
``(grid, start, goal)``.
"""

from __future__ import annotations

from pathlib import Path

from habc_gym.api import resolve_map
from habc_gym.instances import get_instance, instance_grid

MAPS = Path(__file__).resolve().parents[1] / "maps"
#: name -> (map file in maps/, start, goal). The maze and random scenarios come from the maps'
#: Moving AI .scen files; willow's and turtlebot3's endpoints were picked in free space far apart
#: (turtlebot3: the arena's left and right corners, the straight line between them blocked by
#: the middle row of pillars; clearance 8.5 and 5 px).
MAP_CASES = {
    "maze-1": ("maze512-1-0.map", (161, 461), (166, 475)),
    "maze-2": ("maze512-1-0.map", (49, 375), (32, 435)),
    "random35-1": ("random512-35-1.map", (75, 60), (507, 258)),
    "random35-2": ("random512-35-1.map", (388, 193), (24, 500)),
    "willow": ("willow-2010-02-18-0.10.yaml", (172, 9), (349, 569)),
    "turtlebot3": ("turtlebot3_world.yaml", (152, 184), (242, 184)),
}
#: the narrow-passage scenarios (bottleneck clearance 1 px)
NARROW = ("maze-1", "maze-2", "random35-1", "random35-2")


def case(name: str) -> tuple[object, tuple[float, float], tuple[float, float]]:
    """``(grid, start, goal)`` of a case name (an instance name or a key of :data:`MAP_CASES`)."""
    if name in MAP_CASES:
        file, start, goal = MAP_CASES[name]
        return resolve_map(MAPS / file), start, goal
    inst = get_instance(name)
    return instance_grid(name), inst.start, inst.goal
