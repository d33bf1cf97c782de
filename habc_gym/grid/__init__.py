"""Map formats in, :class:`GridMap` out. Knows nothing of paths."""

from habc_gym.grid.gridmap import GridMap
from habc_gym.grid.io import Scenario, load_map, load_scen, resolve_map, save_map_png
from habc_gym.grid.resize import ResizePlan, plan_standardise, standardise

__all__ = [
    "GridMap",
    "ResizePlan",
    "Scenario",
    "load_map",
    "load_scen",
    "plan_standardise",
    "resolve_map",
    "save_map_png",
    "standardise",
]
