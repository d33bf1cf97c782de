"""``habc_gym.envs.rollout``: the one rollout behind ``plan(policy=...)``, ``HABC-GA+policy`` and
``agents/evaluate.py``; and the layering it restores (no face imports another in a circle)."""

from __future__ import annotations

import ast
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from habc_gym.algorithms import run_algorithm
from habc_gym.api import plan
from habc_gym.budget import Budget
from habc_gym.config import preset
from habc_gym.envs import ENV_ID
from habc_gym.envs.control import PaperPolicy, StaticPolicy, paper_settings
from habc_gym.envs.rollout import plan_with_policy, run_episode
from habc_gym.errors import InputError
from habc_gym.instances import get_instance, instance_grid
from habc_gym.problem import Problem
from habc_gym.rl import SHIPPED_MODEL

PACKAGE = Path(__file__).resolve().parents[2] / "habc_gym"
NAME = "B_HA"


def test_episode_records_the_curve_and_the_schedule() -> None:
    env = gym.make(ENV_ID, instances=[NAME], generations=6)
    policy = StaticPolicy(0.3, 0.5, 7, source=env)
    episode = run_episode(env, policy, seed=4)
    env.close()
    assert episode.instance == NAME and episode.seed == 4
    assert episode.schedule == [{"p_c": 0.3, "p_m": 0.5, "stag_max": 7}] * 6
    curve = np.array(episode.curve)
    assert curve.shape == (7,) and curve[0] == 1.0 and np.all(np.diff(curve) <= 0)
    assert episode.result.generations == 6
    assert [h["objective"] / episode.f0 for h in episode.result.history] == episode.curve


def test_plan_with_the_paper_policy_is_plan_bit_for_bit() -> None:
    inst = get_instance(NAME)
    got = plan_with_policy(PaperPolicy(), instance_grid(NAME), inst.start, inst.goal, preset("paper"),
                           Budget(generations=7), seed=3, name=NAME)
    want = plan(instance=NAME, preset="paper", generations=7, seed=3)
    assert np.array_equal(got.path, want.path) and got.objective == want.objective
    assert got.evaluations == want.evaluations and got.instance == NAME
    assert got.settings["policy"] == "PaperPolicy" and got.settings["schedule"] == [paper_settings()] * 7


def test_a_learned_policy_needs_a_generation_budget_before_anything_is_loaded(tmp_path: Path) -> None:
    inst = get_instance(NAME)
    problem = Problem(instance_grid(NAME), inst.start, inst.goal)
    with pytest.raises(InputError, match=r"policy '.*missing\.zip': only a generation or checks budget .*"
                       r"evaluations=50"):
        run_algorithm(f"HABC-GA+policy:{tmp_path / 'missing.zip'}", problem, Budget(evaluations=50))
    with pytest.raises(InputError, match="only a generation or checks budget .*seconds=1"):
        plan(instance=NAME, seconds=1.0, policy=tmp_path / "missing.zip")


@pytest.mark.skipif(not SHIPPED_MODEL.is_file(), reason="no shipped policy")
def test_the_policy_algorithm_is_plan_with_that_policy() -> None:
    inst = get_instance(NAME)
    problem = Problem(instance_grid(NAME), inst.start, inst.goal)
    got = run_algorithm("HABC-GA+policy:learned", problem, Budget(generations=5), seed=2)
    want = plan(instance=NAME, generations=5, seed=2, policy="learned")
    assert np.array_equal(got.path, want.path) and got.objective == want.objective
    assert got.settings["schedule"] == want.settings["schedule"] and got.settings["policy"] == "learned"
    assert got.algorithm == "HABC-GA+policy:learned"


def _imports(module: Path) -> set[str]:
    """The habc_gym modules a file imports, at the top or inside functions."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(module.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("habc_gym"):
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names if a.name.startswith("habc_gym"))
    return names


def test_faces_import_downward_only() -> None:
    """The env and the grid never import ``api``, ``cli`` or ``rl``; ``api`` and ``algorithms`` reach
    the rollout through ``envs``, not through each other or ``rl.evaluate``."""
    faces = {"habc_gym.api", "habc_gym.cli", "habc_gym.rl.evaluate", "habc_gym.rl.train"}
    for path in [*(PACKAGE / "envs").glob("*.py"), *(PACKAGE / "grid").glob("*.py"), PACKAGE / "instances.py"]:
        bad = {m for m in _imports(path) if m in faces or m.startswith("habc_gym.rl")}
        assert not bad, f"{path.name} imports {sorted(bad)}"
    assert not _imports(PACKAGE / "algorithms.py") & faces
    assert not _imports(PACKAGE / "api.py") & {"habc_gym.rl.evaluate", "habc_gym.cli"}
