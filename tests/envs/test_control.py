"""``habc_gym.envs.control``: the action <-> settings mapping and the fixed policies."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from habc_gym.api import plan
from habc_gym.budget import Budget
from habc_gym.config import PER_GENERATION, preset
from habc_gym.envs.control import (
    PaperPolicy,
    RandomPolicy,
    SchedulePolicy,
    StaticPolicy,
    action_knobs,
    action_layout,
    action_to_settings,
    paper_settings,
    settings_to_action,
)
from habc_gym.errors import ActionError, InputError
from habc_gym.grid.gridmap import GridMap
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem


def gap_grid() -> GridMap:
    occ = np.zeros((40, 40), dtype=bool)
    occ[:, 20] = True
    occ[24:31, 20] = False
    return GridMap(occ, source="<gap>")


def test_the_default_action_knobs_are_the_planners_per_generation_knobs() -> None:
    planner = HABCGA(Problem(gap_grid(), (5, 20), (35, 20)))
    assert PER_GENERATION == planner.per_generation and set(action_knobs("full")) == set(PER_GENERATION)
    assert [p.name for p in action_knobs("basic")] == ["p_c", "p_m", "stag_max"]
    assert [p.name for p in action_knobs("extended")] == ["p_c", "p_m", "stag_max", "elite_power", "onlooker_greedy"]
    with pytest.raises(InputError, match="'both'"):
        action_knobs("both")


def test_round_trip_is_exact_on_round_settings() -> None:
    params = action_knobs("extended")
    for param in params:
        values = (range(int(param.low), int(param.high) + 1) if param.integer
                  else np.round(np.linspace(param.low, param.high, 41), 6).tolist())
        for value in values:
            action = settings_to_action(params, {param.name: value})
            assert action.dtype == np.float32 and np.all(np.abs(action) <= 1)
            assert action_to_settings(params, action)[param.name] == value, (param.name, value)
    ends = action_to_settings(params, np.array([-1, 1, -1, 1, -1], np.float32))
    assert ends == {"p_c": 0.0, "p_m": 1.0, "stag_max": 1, "elite_power": 4.0, "onlooker_greedy": 0.0}
    assert all(type(v) is (int if p.integer else float) for p, v in zip(params, ends.values(), strict=True))


def test_mapping_errors() -> None:
    with pytest.raises(ActionError, match=r"action\[2\] \(stag_max\) = 1.25"):
        action_to_settings("basic", [0, 0, 1.25])
    with pytest.raises(InputError, match="'q'"):
        settings_to_action("basic", {"q": 1})
    with pytest.raises(InputError):
        action_layout(42)


def test_action_layout_from_envs() -> None:
    kwargs = dict(instances=["B_MD"], generations=2, action_set="extended")
    env = gym.make("HABCGA-v0", **kwargs)
    assert action_layout(env) == action_layout(env.unwrapped) == action_knobs("extended")
    venv = DummyVecEnv([lambda: gym.make("HABCGA-v0", **kwargs)])
    assert action_layout(venv) == action_knobs("extended")
    vec = gym.make_vec("HABCGA-v0", num_envs=1, vectorization_mode="sync", **kwargs)
    assert action_layout(vec) == action_knobs("extended")
    vec.close()


def test_policies() -> None:
    paper = PaperPolicy()
    assert paper.settings() == {"p_c": 0.6, "p_m": 0.8, "stag_max": 15} == paper_settings()
    batch, state = paper.predict(np.zeros((4, 25), np.float32), state="s")
    assert batch.shape == (4, 3) and batch.dtype == np.float32 and state == "s"
    assert PaperPolicy("extended").settings()["elite_power"] == 1.0
    static = StaticPolicy(0.3, 0.9, 7, source="extended", elite_power=2.0)
    assert static.settings() == {"p_c": 0.3, "p_m": 0.9, "stag_max": 7, "elite_power": 2.0, "onlooker_greedy": 1.0}
    with pytest.raises(InputError, match="stag_max"):
        StaticPolicy(stag_max=80)
    with pytest.raises(InputError, match="elite_power"):
        StaticPolicy(elite_power=2.0)  # not in the basic action
    a, b = RandomPolicy(seed=3), RandomPolicy(seed=3)
    actions = [a.predict(None)[0] for _ in range(20)]
    assert all(np.array_equal(x, b.predict(None)[0]) for x in actions)
    assert all(x.dtype == np.float32 and np.all(np.abs(x) <= 1) for x in actions)


def test_paper_policy_drives_the_planner_like_plan() -> None:
    problem = Problem(gap_grid(), (5, 20), (35, 20))
    planner = HABCGA(problem, preset("paper"), Budget(generations=15), seed=9)
    planner.initialise()
    policy = PaperPolicy()
    while planner.has_next():
        planner.step(**policy.settings())
    result = plan(gap_grid(), (5, 20), (35, 20), preset="paper", generations=15, seed=9)
    assert np.array_equal(planner.result().path, result.path) and planner.result().objective == result.objective


def test_sb3_evaluate_policy_accepts_policies() -> None:
    venv = DummyVecEnv([lambda: Monitor(gym.make("HABCGA-v0", instances=["B_MD"], generations=3))])
    venv.seed(0)
    rewards, lengths = evaluate_policy(PaperPolicy(venv), venv, n_eval_episodes=2, return_episode_rewards=True)
    assert lengths == [3, 3] and all(r >= 0 for r in rewards)


def test_a_schedule_changes_its_settings_where_the_budget_share_passes_its_bounds() -> None:
    policy = SchedulePolicy([{"p_c": 0.35, "stag_max": 7}, {"p_m": 0.2}, {"p_c": 0.9}], [0.25, 0.6])
    obs = np.zeros(29, dtype=np.float32)
    seen = []
    for used in (0.0, 0.2499, 0.25, 0.59, 0.6, 1.0):
        obs[0] = used
        seen.append(policy.settings(obs))
    assert [s["p_c"] for s in seen] == [0.35, 0.35, 0.35, 0.35, 0.9, 0.9]
    assert [s["p_m"] for s in seen] == [0.8, 0.8, 0.2, 0.2, 0.2, 0.2], "a knob a phase leaves out keeps its value"
    assert {s["stag_max"] for s in seen} == {7}
    batch, _ = policy.predict(np.stack([obs, np.zeros(29, dtype=np.float32)]))
    assert batch.shape == (2, 7) and not np.array_equal(batch[0], batch[1])
    for phases, bounds in (([{}], [0.5]), ([{}, {}], [1.0]), ([{}, {}, {}], [0.6, 0.3]), ([], [])):
        with pytest.raises(InputError, match="schedule"):
            SchedulePolicy(phases, bounds)
    with pytest.raises(InputError, match="p_c"):
        SchedulePolicy([{"p_c": 2.0}])


def test_a_schedule_of_equal_phases_plays_the_preset_exactly() -> None:
    tuned = preset("tuned")
    values = {p.name: getattr(tuned, p.name) for p in action_knobs("full")}
    policy = SchedulePolicy([values, values], [0.5])
    want = plan(gap_grid(), (5, 20), (35, 20), config=tuned, generations=6, seed=4)
    got = plan(gap_grid(), (5, 20), (35, 20), config=tuned, generations=6, seed=4, policy=policy)
    assert got.objective == want.objective and np.array_equal(got.path, want.path)
    other = SchedulePolicy([values, {**values, "p_m": 0.05, "p_c": 0.05, "stag_max": 1}], [0.01])
    changed = plan(gap_grid(), (5, 20), (35, 20), config=tuned, generations=6, seed=4, policy=other)
    assert [s["stag_max"] for s in changed.settings["schedule"]][-1] == 1
