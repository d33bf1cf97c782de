"""Shared fixtures: a seeded generator, tiny maps built in code, a Problem factory, the checker.

Maps are boolean arrays (True = obstacle), indexed ``[y, x]``; points are ``(x, y)``.
"""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
import reference_geometry

from habc_gym.grid.gridmap import GridMap
from habc_gym.individual import Individual
from habc_gym.init import RRTStar, grow_population
from habc_gym.problem import Problem

REPO_ROOT = Path(__file__).resolve().parents[1]
#: An external folder holding an independent path checker (``tools/check_path.py``) and the public
#: source maps (``maps/``), named by the environment variable ``HABC_GYM_EXTERNAL``; unset in a
#: plain clone, where the ``external`` comparisons are deselected.
EXTERNAL_DIR = Path(os.environ["HABC_GYM_EXTERNAL"]) if os.environ.get("HABC_GYM_EXTERNAL") else None
CHECKER_PATH = EXTERNAL_DIR / "tools" / "check_path.py" if EXTERNAL_DIR else None

# -- maps ---------------------------------------------------------------------------------------
#: The gap map: a wall at column GAP_WALL_X with a one-pixel gap at row GAP_ONE_Y and a five-pixel
#: gap at rows GAP_FIVE_ROWS; start and goal on either side at row 20.
GAP_WALL_X = 20
GAP_ONE_Y = 10
GAP_FIVE_ROWS = (26, 30)
GAP_START = (5.0, 20.0)
GAP_GOAL = (35.0, 20.0)

#: The boxed-goal maps: a goal at BOX_GOAL inside a closed box; the corridor variant opens a
#: one-pixel corridor at column BOX_CORRIDOR_X through a three-pixel-thick top wall.
BOX_START = (5.0, 5.0)
BOX_GOAL = (30.0, 30.0)
BOX_CORRIDOR_X = 30

#: The maze: everything occupied except a one-pixel L corridor: row MAZE_ROW for x in MAZE_ROW_X,
#: then column MAZE_COL for y in MAZE_COL_Y.
MAZE_ROW, MAZE_ROW_X = 5, (3, 15)
MAZE_COL, MAZE_COL_Y = 15, (5, 15)

RANDOM_START = (2.0, 2.0)
RANDOM_GOAL = (57.0, 57.0)


def empty_map(size: int = 40) -> np.ndarray:
    """An empty square map."""
    return np.zeros((size, size), dtype=bool)


def gap_map() -> np.ndarray:
    """40x40 with a vertical wall at x=20 holding a 1-px gap (y=10) and a 5-px gap (y=26..30)."""
    occ = np.zeros((40, 40), dtype=bool)
    occ[:, GAP_WALL_X] = True
    occ[GAP_ONE_Y, GAP_WALL_X] = False
    occ[GAP_FIVE_ROWS[0]:GAP_FIVE_ROWS[1] + 1, GAP_WALL_X] = False
    return occ


def blocked_goal_map() -> np.ndarray:
    """40x40 with the goal (30, 30) inside a closed one-pixel-thick box (walls at 25 and 35)."""
    occ = np.zeros((40, 40), dtype=bool)
    occ[25:36, 25] = occ[25:36, 35] = occ[25, 25:36] = occ[35, 25:36] = True
    return occ


def corridor_goal_map() -> np.ndarray:
    """40x40: the goal (30, 30) in a box with 3-px walls (22..24, 36..38), joined to the outside by
    a 1-px corridor at x=30 through the top wall (rows 22..24)."""
    occ = np.zeros((40, 40), dtype=bool)
    occ[22:39, 22:39] = True
    occ[25:36, 25:36] = False
    occ[22:25, BOX_CORRIDOR_X] = False
    return occ


def maze_map() -> np.ndarray:
    """21x21, all occupied but a 1-px L-shaped corridor: (3..15, 5) then (15, 5..15)."""
    occ = np.ones((21, 21), dtype=bool)
    occ[MAZE_ROW, MAZE_ROW_X[0]:MAZE_ROW_X[1] + 1] = False
    occ[MAZE_COL_Y[0]:MAZE_COL_Y[1] + 1, MAZE_COL] = False
    return occ


def random_map(seed: int = 7, size: int = 60, density: float = 0.08) -> np.ndarray:
    """A random size x size map with ~density obstacles; the corners around start/goal are free."""
    occ = np.random.default_rng(seed).random((size, size)) < density
    occ[:5, :5] = False
    occ[-5:, -5:] = False
    return occ


def as_grid(occ: np.ndarray | GridMap, source: str = "<test>") -> GridMap:
    """A GridMap from a boolean array (a GridMap passes through)."""
    return occ if isinstance(occ, GridMap) else GridMap(np.asarray(occ, dtype=bool), source=source)


def make_problem_fn(occ: np.ndarray | GridMap, start: tuple[float, float], goal: tuple[float, float],
                    **kw: float) -> Problem:
    """A Problem on ``occ`` (boolean array or GridMap)."""
    return Problem(as_grid(occ), start, goal, **kw)


def population_fn(problem: Problem, size: int, seed: int, iterations: int = 2000) -> list[Individual]:
    """``size`` fresh Individuals from seeded RRT* runs."""
    paths = grow_population(problem, RRTStar(rrt_iterations=iterations), size, np.random.default_rng(seed))[0]
    return [Individual.build(problem, p) for p in paths]


# -- fixtures -----------------------------------------------------------------------------------
@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator, fresh for each test."""
    return np.random.default_rng(20240611)


@pytest.fixture(scope="session")
def empty40() -> np.ndarray:
    return empty_map(40)


@pytest.fixture(scope="session")
def gap40() -> np.ndarray:
    return gap_map()


@pytest.fixture(scope="session")
def blocked40() -> np.ndarray:
    return blocked_goal_map()


@pytest.fixture(scope="session")
def corridor40() -> np.ndarray:
    return corridor_goal_map()


@pytest.fixture(scope="session")
def maze21() -> np.ndarray:
    return maze_map()


@pytest.fixture(scope="session")
def random60() -> np.ndarray:
    return random_map()


@pytest.fixture(scope="session")
def make_problem() -> Callable[..., Problem]:
    """Factory: ``make_problem(occ, start, goal, **problem_kwargs)``."""
    return make_problem_fn


@pytest.fixture(scope="session")
def random_problem(random60: np.ndarray) -> Problem:
    return make_problem_fn(random60, RANDOM_START, RANDOM_GOAL)


@pytest.fixture(scope="session")
def gap_problem(gap40: np.ndarray) -> Problem:
    return make_problem_fn(gap40, GAP_START, GAP_GOAL)


@pytest.fixture(scope="session")
def make_population() -> Callable[..., list[Individual]]:
    """Factory: ``make_population(problem, size, seed)`` -> fresh RRT* Individuals."""
    return population_fn


def load_checker() -> ModuleType | None:
    """The external folder's ``tools/check_path.py``, or None where it is absent (a plain clone)."""
    if CHECKER_PATH is None or not CHECKER_PATH.is_file():
        return None
    spec = importlib.util.spec_from_file_location("habc_check_path", CHECKER_PATH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def checker() -> ModuleType:
    """The independent judge of paths: the suite's own brute-force reference, ``tests/reference_geometry.py``
    (``check``, ``exact_mindis``, ``max_turn``, ``obstacle_points``, ``load_grid``); present in every clone."""
    return reference_geometry


@pytest.fixture(scope="session")
def external_checker() -> ModuleType:
    """The external folder's ``tools/check_path.py``, for the tests that compare the reference with it;
    they skip where it is absent."""
    module = load_checker()
    if module is None:
        pytest.skip(f"no external checker ({CHECKER_PATH}; set HABC_GYM_EXTERNAL)")
    return module


@pytest.fixture(scope="session")
def maps() -> ModuleType:
    """This module: the map builders and their constants (``maps.gap_map()``, ``maps.GAP_START`` ...)."""
    import sys

    return sys.modules[__name__]


# -- the external folder ------------------------------------------------------------------------


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Without the external folder (``HABC_GYM_EXTERNAL``; a plain clone), the ``external`` tests
    (extra comparisons with its checker and its source maps) are deselected, not skipped: every
    other test, the geometry against the project's own reference included, runs in any clone."""
    if EXTERNAL_DIR is not None and EXTERNAL_DIR.is_dir():
        return
    keep = [item for item in items if item.get_closest_marker("external") is None]
    dropped = [item for item in items if item.get_closest_marker("external") is not None]
    if dropped:
        config.hook.pytest_deselected(items=dropped)
        items[:] = keep


def pytest_report_header(config: pytest.Config) -> str:
    """Say whether the extra comparisons with the external folder run."""
    if EXTERNAL_DIR is not None and EXTERNAL_DIR.is_dir():
        return f"external folder: {EXTERNAL_DIR} (the 'external' comparisons run)"
    return "external folder: none (HABC_GYM_EXTERNAL unset; the 'external' comparisons are deselected)"
