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
from habc_gym.envs.control import PaperPolicy, RandomPolicy, StaticPolicy, paper_settings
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


def test_a_policy_plays_under_every_budget() -> None:
    """Evaluations and checks are reproducible under a policy, exactly as for the preset alone;
    under seconds the observation's budget_used is the share of the time spent."""
    inst = get_instance(NAME)
    grid = instance_grid(NAME)
    for budget in (Budget(evaluations=400), Budget(checks=3_000_000)):
        got = plan_with_policy(PaperPolicy("full"), grid, inst.start, inst.goal, preset("paper"), budget, seed=2)
        want = plan(instance=NAME, preset="paper", seed=2, **budget.to_dict())
        assert np.array_equal(got.path, want.path) and got.objective == want.objective
        assert got.generations == want.generations > 1 and got.checks == want.checks
    timed = plan(instance=NAME, preset="paper", seconds=0.5, seed=2, policy=PaperPolicy())
    assert timed.feasible and timed.generations >= 1 and len(timed.settings["schedule"]) == timed.generations
    env = gym.make(ENV_ID, instances=[NAME], budget={"seconds": 0.5})
    obs, _ = env.reset(seed=1)
    obs, *_ = env.step(env.action_space.sample() * 0)
    assert 0.0 < obs[0] < 1.0  # budget_used: time spent / 0.5 s
    env.close()


def test_an_initial_population_that_spends_the_budget_leaves_no_generation() -> None:
    """As ``HABCGA.run``: a checks budget that the initialisation spends runs no generation, under
    a policy too (so a policy playing a preset's settings returns the preset's result)."""
    inst = get_instance(NAME)
    got = plan_with_policy(PaperPolicy("full", preset="fast"), instance_grid(NAME), inst.start, inst.goal,
                           preset("fast"), Budget(checks=1_000), seed=3)
    want = plan(instance=NAME, preset="fast", checks=1_000, seed=3)
    assert got.generations == want.generations == 0 and got.settings["schedule"] == []
    assert np.array_equal(got.path, want.path) and got.objective == want.objective


@pytest.mark.skipif(not SHIPPED_MODEL.is_file(), reason="no shipped policy")
def test_the_policy_algorithm_is_plan_with_that_policy() -> None:
    inst = get_instance(NAME)
    problem = Problem(instance_grid(NAME), inst.start, inst.goal)
    got = run_algorithm("HABC-GA+policy:learned", problem, Budget(generations=5), seed=2)
    want = plan(instance=NAME, generations=5, seed=2, policy="learned")
    assert np.array_equal(got.path, want.path) and got.objective == want.objective
    assert got.settings["schedule"] == want.settings["schedule"] and got.settings["policy"] == "learned"
    assert got.algorithm == "HABC-GA+policy:learned"


def test_the_random_algorithm_is_a_seeded_random_policy() -> None:
    inst = get_instance(NAME)
    problem = Problem(instance_grid(NAME), inst.start, inst.goal)
    got = run_algorithm("HABC-GA+random", problem, Budget(generations=5), seed=3)
    want = plan(instance=NAME, generations=5, seed=3, policy=RandomPolicy(seed=3))
    assert np.array_equal(got.path, want.path) and got.objective == want.objective
    assert got.settings["schedule"] == want.settings["schedule"] and got.settings["policy"] == "random"
    # random actions: the schedule is not the paper's constant one and differs between seeds
    other = run_algorithm("HABC-GA+random", problem, Budget(generations=5), seed=4)
    assert len({tuple(s.values()) for s in got.settings["schedule"]}) > 1
    assert got.settings["schedule"] != other.settings["schedule"]
    with pytest.raises(InputError, match="expected an action set"):
        run_algorithm("HABC-GA+random:huge", problem, Budget(generations=2), seed=3)
    with pytest.raises(InputError, match="unknown preset|not found|expected"):
        run_algorithm("HABC-GA+random:full:nope", problem, Budget(generations=2), seed=3)
    # :SET:PRESET: random actions of the full set over another preset's other settings
    tuned = run_algorithm("HABC-GA+random:full:fast", problem, Budget(generations=4), seed=3)
    want = plan(instance=NAME, generations=4, seed=3, preset="fast", policy=RandomPolicy(seed=3, source="full"))
    assert tuned.objective == want.objective and tuned.settings["pop_size"] == preset("fast").pop_size
    assert set(tuned.settings["schedule"][0]) == {p.name for p in RandomPolicy(source="full").params}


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
