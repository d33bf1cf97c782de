"""habc-gym: HABC-GA path planning on occupancy grids, as a library, a CLI and a Gymnasium env."""

from __future__ import annotations

__version__ = "0.1.0"

from habc_gym.api import plan, warm_up
from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig, preset
from habc_gym.errors import ActionError, HabcError, InputError, MapError, NoFeasiblePath
from habc_gym.grid.gridmap import GridMap
from habc_gym.objective import Weights
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem
from habc_gym.result import PlanResult

__all__ = [
    "HABCGA", "ActionError", "Budget", "GridMap", "HabcError", "InputError", "MapError", "NoFeasiblePath",
    "PlanResult", "PlannerConfig", "Problem", "Weights", "__version__", "plan", "preset", "register_envs",
    "warm_up",
]
from habc_gym.envs.registration import register_envs

register_envs()
