"""Every shipped way to plan finds a path wherever the default does.

The ways: the default preset (no preset named: ``fast``), the preset ``tuned`` and the shipped
learned policy (``policy="learned"``, which runs under the preset and budget of its card). The
maps are the narrow ones where a way without the default's failure handling (the roadmap
fallback after the RRT* attempts, the coarse start) reports "no feasible path": the 1 px maze
``maze512-1-0``, the 1 px gaps of ``random512-35-1`` and a generated maze with 4 px corridors
(the cases ``maze-1``, ``random35-1`` and ``maze4`` of ``benchmarks/cases.py``).

Each run has a small generation budget (the initial population is where these maps fail, so a
few generations decide it), and its path is judged on a freshly built problem of the case with
the project's geometry: it joins start to goal, every segment clears the obstacles, its exact
``mindis`` is positive and equals the reported one.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import habc_gym
from benchmarks.cases import case
from habc_gym.cli import EXIT_OK, main
from habc_gym.config import preset
from habc_gym.defaults import run_settings
from habc_gym.errors import NoFeasiblePath
from habc_gym.problem import Problem
from habc_gym.result import PlanResult

CASES = ("maze-1", "random35-1", "maze4")
#: way -> the keyword arguments of habc_gym.plan that select it
WAYS = {"default": {}, "tuned": {"preset": "tuned"}, "learned": {"policy": "learned"}}
GENERATIONS = 3
SEED = 0
#: the settings that decide whether a hard map gets a path at all
FAILURE_HANDLING = ("init_fallback", "init_coarse", "init_attempts")


def plan_case(name: str, way: str) -> PlanResult:
    grid, start, goal = case(name)
    return habc_gym.plan(grid, start, goal, generations=GENERATIONS, seed=SEED, **WAYS[way])


def assert_feasible(name: str, way: str, result: PlanResult) -> None:
    grid, start, goal = case(name)  # a fresh grid and problem: nothing shared with the run
    problem = Problem(grid, start, goal)
    path = np.asarray(result.path, dtype=np.float64)
    assert problem.path_feasible(path), f"{way} on {name}: the returned path is not feasible on the map"
    mindis = problem.mindis_exact(path)
    assert mindis > 0, f"{way} on {name}: mindis {mindis}"
    assert mindis >= problem.min_clearance - 1e-9
    assert result.mindis == pytest.approx(mindis, rel=1e-9, abs=1e-12)
    assert result.feasible


@pytest.fixture(scope="module", params=CASES)
def solved_by_default(request: pytest.FixtureRequest) -> str:
    """A case the default solves (the premise of the other ways' tests)."""
    name = request.param
    try:
        result = plan_case(name, "default")
    except NoFeasiblePath as exc:
        pytest.fail(f"the default preset finds no path on {name}: {exc}")
    assert_feasible(name, "default", result)
    return name


@pytest.mark.parametrize("way", ["tuned", "learned"])
def test_every_way_solves_what_the_default_solves(solved_by_default: str, way: str) -> None:
    name = solved_by_default
    try:
        result = plan_case(name, way)
    except NoFeasiblePath as exc:
        pytest.fail(f"{way} reports no feasible path on {name}, where the default finds one: {exc}")
    assert_feasible(name, way, result)
    if way == "learned":
        assert result.settings["policy"] == "learned"


def test_tuned_and_the_learned_policy_keep_the_default_failure_handling() -> None:
    fast = preset("fast")
    assert fast.init_fallback == "roadmap" and fast.init_coarse  # what the others must keep
    for label, cfg in (("preset tuned", preset("tuned")),
                       ("the learned policy's settings", run_settings("plan", policy="learned").config)):
        got = {k: getattr(cfg, k) for k in FAILURE_HANDLING}
        assert got == {k: getattr(fast, k) for k in FAILURE_HANDLING}, f"{label} changes the failure handling"


@pytest.mark.parametrize("way", [["--preset", "tuned"], ["--policy", "learned"]])
def test_the_command_exits_0_with_a_feasible_path(tmp_path: Path, way: list[str]) -> None:
    """``habc-gym plan`` on random512-35-1 (no path there used to exit 3, EXIT_NO_PATH)."""
    grid, start, goal = case("random35-1")
    out = tmp_path / "r.json"
    argv = ["plan", str(Path(__file__).resolve().parents[1] / "maps" / "random512-35-1.map"),
            "--start", *map(str, start), "--goal", *map(str, goal), *way,
            "--generations", str(GENERATIONS), "--seed", str(SEED), "--out", str(out), "--quiet"]
    assert main(argv) == EXIT_OK
    data = json.loads(out.read_text())
    problem = Problem(grid, start, goal)
    assert data["feasible"] and problem.path_feasible(np.asarray(data["path"])) and data["mindis"] > 0
