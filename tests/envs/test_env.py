"""``HABCGA-v0``: API checkers, seeding, paper-mode equality with ``plan`` and the CLI, vector envs,
pickling, errors, spaces, rewards and the fixed-policy mode.

Instances on maps B, C, E and tiny maps built in code only (maps A and D are being replaced).
"""

from __future__ import annotations

import functools
import json
import math
import pickle
import re
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import habc_gym
from habc_gym.api import plan
from habc_gym.envs import ENV_ID, register_envs
from habc_gym.envs.control import PaperPolicy, settings_to_action
from habc_gym.envs.habcga_env import CONTROLLERS, HABCGAEnv
from habc_gym.envs.spaces import observation_features
from habc_gym.errors import ActionError, InputError, NoFeasiblePath

REPO = Path(__file__).resolve().parents[2]
NAME = "B_MD"
SMALL = dict(instances=[NAME], generations=5)


def make(**kwargs: object) -> gym.Env:
    return gym.make(ENV_ID, **{**SMALL, **kwargs})


def rollout(env: gym.Env, seed: int, actions: np.ndarray) -> tuple[list, list, list]:
    """Observations, rewards and best paths of one seeded episode."""
    obs, info = env.reset(seed=seed)
    observations, rewards, paths = [obs], [], [np.asarray(info["best_path"])]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        paths.append(np.asarray(info["best_path"]))
        if terminated or truncated:
            break
    return observations, rewards, paths


def fixed_actions(n: int, k: int = 3, seed: int = 5) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, (n, k)).astype(np.float32)


def gap_occupancy() -> np.ndarray:
    occ = np.zeros((40, 40), dtype=bool)
    occ[:, 20] = True
    occ[24:31, 20] = False
    return occ


def boxed_goal_occupancy() -> np.ndarray:
    """The goal (30, 30) inside a closed box: provably unreachable, fails at once."""
    occ = np.zeros((40, 40), dtype=bool)
    occ[25:36, 25] = occ[25:36, 35] = occ[25, 25:36] = occ[35, 25:36] = True
    return occ


GAP = {"map": gap_occupancy(), "start": (5, 20), "goal": (35, 20), "name": "gap"}
BOXED = {"map": boxed_goal_occupancy(), "start": (5, 5), "goal": (30, 30), "name": "boxed"}


# -- registration and checkers --------------------------------------------------------------------
def test_registered_once_and_spec_to_json() -> None:
    assert ENV_ID in gym.registry and "register_envs" in habc_gym.__all__
    spec = gym.registry[ENV_ID]
    register_envs()
    assert gym.registry[ENV_ID] is spec
    assert spec.entry_point == "habc_gym.envs.habcga_env:HABCGAEnv" and spec.kwargs == {}  # defaults: the resolver's
    env = make()
    data = json.loads(env.spec.to_json())
    assert data["kwargs"] == {"instances": [NAME], "generations": 5} and env.unwrapped.preset == "paper"
    assert gym.envs.registration.EnvSpec.from_json(env.spec.to_json()).kwargs["instances"] == [NAME]


def test_make_without_arguments() -> None:
    env = gym.make(ENV_ID)
    base = env.unwrapped
    assert isinstance(base, HABCGAEnv) and len(base.instance_names) == 24 and base.generations == 100
    assert env.action_space == gym.spaces.Box(-1, 1, (3,), np.float32)
    assert env.observation_space.shape == (25,) and env.observation_space.dtype == np.float32


def test_gymnasium_check_env() -> None:
    gym_check_env(make().unwrapped)


def test_sb3_check_env() -> None:
    sb3_check_env(make())
    sb3_check_env(make(action_set="extended").unwrapped)


def test_docstring_table_matches_features() -> None:
    doc = HABCGAEnv.__doc__
    section = doc[doc.index("## Observation Space"):doc.index("## Rewards")]
    names = re.findall(r"^\s*\| (\d+)\s+\| `(\w+)`", section, flags=re.M)
    features = observation_features(())
    assert [(int(i), n) for i, n in names] == [(i, f.name) for i, f in enumerate(features)]
    actions = doc[doc.index("## Action Space"):doc.index("## Observation Space")]
    rows = re.findall(r"^\s*\| (\d+)\s+\| `(\w+)`", actions, flags=re.M)
    assert [n for _, n in rows] == [p.name for p in HABCGAEnv(instances=[GAP], action_set="full").action_knobs]


# -- seeding -------------------------------------------------------------------------------------
def test_same_seed_same_actions_identical() -> None:
    actions = fixed_actions(10)
    a = rollout(make(generations=10), 3, actions)
    env = make(generations=10)
    rollout(env, 99, actions)  # history must not matter
    b = rollout(env, 3, actions)
    for x, y in zip(a, b, strict=True):
        assert len(x) == len(y) and all(np.array_equal(u, v) for u, v in zip(x, y, strict=True))
    c = rollout(make(generations=10), 4, actions)
    assert not all(np.array_equal(u, v) for u, v in zip(a[0], c[0], strict=True))


def test_seeding_matches_default_rng() -> None:
    from gymnasium.utils.seeding import np_random

    assert np.array_equal(np_random(1234)[0].random(8), np.random.default_rng(1234).random(8))


_DIGEST = """
import hashlib
import gymnasium as gym
import numpy as np

def digest():
    env = gym.make("habc_gym:HABCGA-v0", instances=["B_MD", "C_SD", "E_VA"], generations=8)
    actions = np.random.default_rng(11).uniform(-1, 1, (8, 3)).astype(np.float32)
    h = hashlib.sha256()
    for seed in (21, 22):
        obs, info = env.reset(seed=seed)
        h.update(info["instance"].encode())
        r = 0.0
        for a in (None, *actions):
            if a is not None:
                obs, r, term, trunc, info = env.step(a)
            for part in (obs, np.float64(r), np.asarray(info["best_path"])):
                h.update(part.tobytes())
    return h.hexdigest()
"""


@pytest.mark.slow
def test_deterministic_across_processes() -> None:
    namespace: dict = {}
    exec(_DIGEST, namespace)
    local = namespace["digest"]()
    proc = subprocess.run([sys.executable, "-c", _DIGEST + "\nprint(digest())"], capture_output=True, text=True,
                          cwd=REPO, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == local


def test_instance_drawn_from_np_random_and_by_option() -> None:
    env = make(instances=["B_MD", "C_SD", "E_VA"])
    seen = {env.reset(seed=s)[1]["instance"] for s in range(12)}
    assert seen == {"B_MD", "C_SD", "E_VA"}
    assert env.reset(seed=0, options={"instance": "C_SD"})[1]["instance"] == "C_SD"
    assert env.reset(options={"instance": "E_MD"})[1]["instance"] == "E_MD"  # any repository instance
    picked = [make(instances=["B_MD", "C_SD", "E_VA"]).reset(seed=5)[1]["instance"] for _ in range(2)]
    assert picked[0] == picked[1]


# -- paper mode ------------------------------------------------------------------------------------
def paper_episode(seed: int, generations: int, actions: np.ndarray | None = None, **kwargs: object) -> dict:
    env = gym.make(ENV_ID, instances=[NAME], generations=generations, **kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(0)
    for t in range(generations):
        action = actions[t] if actions is not None else rng.uniform(-1, 1, 3).astype(np.float32)
        _, _, terminated, _, info = env.step(action)
    assert terminated
    return info


@pytest.mark.slow
def test_paper_mode_equals_plan_and_cli(tmp_path: Path) -> None:
    seed = 4
    info = paper_episode(seed, 50, controller="preset")
    result = plan(instance=NAME, preset="paper", generations=50, seed=seed)
    assert np.array_equal(np.asarray(info["best_path"]), result.path)
    assert info["best_objective"] == result.objective and info["length"] == result.length
    assert info["mindis"] == result.mindis and info["smoothness"] == result.smoothness
    assert info["evaluations"] == result.evaluations and info["generation"] == 50
    out = tmp_path / "R.json"
    proc = subprocess.run([sys.executable, "-m", "habc_gym", "plan", "--instance", NAME, "--preset", "paper",
                           "--generations", "50", "--seed", str(seed), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, cwd=REPO, timeout=300)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["path"] == [list(p) for p in info["best_path"]] and data["objective"] == info["best_objective"]


def test_the_paper_mode_ignores_actions_and_the_paper_policy_matches() -> None:
    a = paper_episode(2, 20, fixed_actions(20, seed=1), controller="preset")
    b = paper_episode(2, 20, -np.ones((20, 3), np.float32), controller="preset")
    assert a["best_path"] == b["best_path"] and a["best_objective"] == b["best_objective"]
    assert a["settings"] == {"p_c": 0.6, "p_m": 0.8, "stag_max": 15, "elite_power": 1.0, "onlooker_greedy": 1.0,
                             "restart_roadmap_share": 0.0, "restart_candidates": 5}
    env = gym.make(ENV_ID, instances=[NAME], generations=20)
    policy = PaperPolicy(env)
    actions = np.stack([policy.predict(None)[0]] * 20)
    c = paper_episode(2, 20, actions)
    assert a["best_path"] == c["best_path"] and a["settings"] == c["settings"]


# -- vector envs and pickling ----------------------------------------------------------------------
@pytest.mark.parametrize("mode", ["sync", pytest.param("async", marks=pytest.mark.slow)])  # async: subprocesses
def test_gym_make_vec(mode: str) -> None:
    envs = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode=mode, instances=["B_MD", "E_VA"], generations=3)
    try:
        obs, info = envs.reset(seed=[1, 2])
        assert obs.shape == (2, 25) and obs.dtype == np.float32 and set(info["instance"]) <= {"B_MD", "E_VA"}
        for _ in range(4):
            obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
            assert obs.shape == (2, 25) and reward.shape == (2,) and not truncated.any()
    finally:
        envs.close()


@pytest.mark.parametrize("vec_cls", [DummyVecEnv, pytest.param(SubprocVecEnv, marks=pytest.mark.slow)])
def test_sb3_vec_env(vec_cls: type) -> None:
    make_one = functools.partial(gym.make, "habc_gym:HABCGA-v0", instances=["B_MD", "C_SD"], generations=3)
    venv = vec_cls([make_one, make_one])
    try:
        venv.seed(7)
        obs = venv.reset()
        assert obs.shape == (2, 25)
        done_steps = []
        for t in range(4):
            obs, rewards, dones, infos = venv.step(np.zeros((2, 3), np.float32))
            assert obs.shape == (2, 25) and rewards.shape == (2,) and all("best_objective" in i for i in infos)
            if dones.all():
                done_steps.append(t)
                assert all(i["terminal_observation"].shape == (25,) for i in infos)
        assert done_steps == [2]
    finally:
        venv.close()


def test_pickle_round_trip() -> None:
    for env in (make(), make().unwrapped):
        env.reset(seed=8)
        copy = pickle.loads(pickle.dumps(env))
        obs_a, _ = env.reset()
        obs_b, _ = copy.reset()  # the generator state travelled with it
        assert np.array_equal(obs_a, obs_b)
        action = np.array([0.3, -0.2, 0.1], np.float32)
        a, b = env.step(action), copy.step(action)
        assert np.array_equal(a[0], b[0]) and a[1] == b[1] and a[4]["best_path"] == b[4]["best_path"]
    raw = make().unwrapped
    raw.reset(seed=0)
    fresh = pickle.loads(pickle.dumps(raw))
    with pytest.raises(ResetNeeded):
        fresh.step(np.zeros(3, np.float32))
    assert len(pickle.dumps(raw)) < 200_000  # no problem, planner or map picture inside


def test_pickle_with_in_memory_map() -> None:
    env = gym.make(ENV_ID, instances=[GAP], generations=3).unwrapped
    copy = pickle.loads(pickle.dumps(env))
    obs, info = copy.reset(seed=1)
    assert info["instance"] == "gap" and obs in copy.observation_space


# -- errors ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("action, fragment", [
    (np.array([np.nan, 0, 0], np.float32), "nan"),
    (np.array([0, np.inf, 0], np.float32), "inf"),
    (np.array([0, 0, 1.5], np.float32), "1.5"),
    (np.array([-1.0001, 0, 0], np.float64), "-1.0001"),
    (np.zeros(2, np.float32), "(2,)"),
    (np.zeros((1, 3), np.float32), "(1, 3)"),
    (["a", "b", "c"], "'a'"),
])
def test_bad_action_raises_action_error(action: object, fragment: str) -> None:
    for controller in CONTROLLERS:
        env = make(controller=controller)
        env.reset(seed=0)
        with pytest.raises(ActionError) as err:
            env.step(action)
        message = str(err.value)
        assert "\n" not in message and fragment in message and "[-1, 1]" in message


def test_action_within_tolerance_is_accepted() -> None:
    env = make()
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1 + 5e-7, -1 - 5e-7, 1.0], np.float64))
    assert info["settings"]["p_c"] == 1.0 and info["settings"]["p_m"] == 0.0 and info["settings"]["stag_max"] == 50


@pytest.mark.parametrize("kwargs, fragment", [
    ({"instances": ["Z_XX"]}, "Z_XX"),
    ({"instances": "validation"}, "validation"),
    ({"instances": []}, "at least one"),
    ({"instances": [{"map": "x.png", "start": (1, 1)}]}, "goal"),
    ({"reward": "speed"}, "speed"),
    ({"action_set": "complete"}, "complete"),
    ({"generations": 0}, "generations=0"),
    ({"generations": 2.5}, "generations=2.5"),
    ({"controller": "expert"}, "expert"),
    ({"controller": None}, "controller=None"),
    ({"config": {"pop_sizes": 3}}, "pop_sizes"),
    ({"preset": "nonexistent"}, "nonexistent"),
])
def test_bad_kwargs_raise_input_error(kwargs: dict, fragment: str) -> None:
    with pytest.raises(InputError) as err:
        gym.make(ENV_ID, **{**SMALL, **kwargs})
    assert "\n" not in str(err.value) and fragment in str(err.value)


def test_the_former_policy_argument_still_works_with_a_warning() -> None:
    """``policy=None`` / ``policy="paper"`` was the env's name for ``controller``: the same episodes,
    one ``FutureWarning`` naming the new spelling; a value or a pairing that means nothing is one line."""
    actions = fixed_actions(6, seed=3)

    def last_info(**kwargs: object) -> dict:
        info = paper_episode(1, 6, actions, **kwargs)
        return {k: v for k, v in info.items() if k != "seconds"}  # wall time: not part of the episode

    for old, new in ((None, "agent"), ("paper", "preset")):
        with pytest.warns(FutureWarning, match=f"controller={new!r}"):
            before = last_info(policy=old)
        assert before == last_info(controller=new)
    assert last_info(controller="preset") != last_info()
    for kwargs in ({"policy": "expert"}, {"policy": None, "controller": "preset"}):
        with pytest.raises(InputError) as err:
            gym.make(ENV_ID, **{**SMALL, **kwargs})
        assert "\n" not in str(err.value) and "controller" in str(err.value)


def test_bad_render_mode() -> None:
    with pytest.raises(InputError, match="ansi"):
        HABCGAEnv(instances=[GAP], render_mode="ansi")


def test_bad_reset_options_and_order() -> None:
    env = make().unwrapped
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(3, np.float32))
    for options, fragment in (({"instance": "Q_QQ"}, "Q_QQ"), ({"start": (1, 2)}, "start"),
                              ({"started": "now"}, "started='now'"), ({"started": float("nan")}, "started=nan")):
        with pytest.raises(InputError, match=re.escape(fragment)):
            env.reset(seed=0, options=options)


def test_started_option_moves_the_clock_of_a_seconds_budget() -> None:
    """``options={"started": t}``: a seconds budget counts from ``t``, so a start 10 s in the past
    leaves no time for even an initial population; under a generations budget the option changes
    nothing."""
    import time

    from habc_gym.errors import NoFeasiblePath

    env = gym.make(ENV_ID, instances=["B_HA"], budget={"seconds": 5.0}).unwrapped
    with pytest.raises(NoFeasiblePath, match="none within the time budget"):
        env.reset(seed=0, options={"started": time.perf_counter() - 10.0})
    env.reset(seed=0)
    assert env.planner.has_next()
    plain = make().unwrapped
    _, a = plain.reset(seed=3)
    _, b = plain.reset(seed=3, options={"started": time.perf_counter() - 10.0})
    assert a["best_path"] == b["best_path"] and plain.planner.has_next()


def test_infeasible_instances_are_skipped_deterministically() -> None:
    env = gym.make(ENV_ID, instances=[BOXED, GAP], generations=3)
    results = []
    for seed in range(6):
        obs, info = env.reset(seed=seed)
        assert info["instance"] == "gap" and info["skipped"] in ((), ("boxed",)) and obs in env.observation_space
        results.append((info["skipped"], info["best_path"]))
    assert any(skipped == ("boxed",) for skipped, _ in results)
    again = gym.make(ENV_ID, instances=[BOXED, GAP], generations=3)
    for seed in range(6):
        _, info = again.reset(seed=seed)
        assert info["skipped"] == results[seed][0] and info["best_path"] == results[seed][1]
    with pytest.raises(NoFeasiblePath, match="boxed"):
        env.reset(seed=0, options={"instance": "boxed"})
    with pytest.raises(NoFeasiblePath, match="boxed"):
        gym.make(ENV_ID, instances=[BOXED]).reset(seed=0)
    with pytest.raises(NoFeasiblePath, match="boxed, other|other, boxed"):
        gym.make(ENV_ID, instances=[BOXED, {**BOXED, "name": "other"}]).reset(seed=0)


def test_custom_map_file_and_tuple(tmp_path: Path) -> None:
    path = tmp_path / "gap.npy"
    np.save(path, gap_occupancy())
    env = gym.make(ENV_ID, instances=[(str(path), (5, 20), (35, 20))], generations=3)
    _, info = env.reset(seed=0)
    assert info["instance"] == "gap:5,20->35,20"
    assert json.loads(env.spec.to_json())["kwargs"]["instances"][0][0] == str(path)
    with pytest.raises(InputError, match="start"):
        gym.make(ENV_ID, instances=[{"map": str(path), "start": (20, 0), "goal": (35, 20)}])


# -- spaces, episode end, rewards, rendering -----------------------------------------------------------
@pytest.mark.parametrize("action_set", ["basic", "extended", "full"])
def test_observation_inside_space_over_an_episode(action_set: str) -> None:
    env = make(instances=["C_SD", "E_VA"], generations=20, action_set=action_set)
    k = env.action_space.shape[0]
    assert k == {"basic": 3, "extended": 5, "full": 7}[action_set] and env.observation_space.shape == (22 + k,)
    rng = np.random.default_rng(3)
    for seed in (0, 1):
        obs, info = env.reset(seed=seed)
        assert obs in env.observation_space
        for t in range(20):
            action = rng.choice([-1.0, 1.0], k) if t % 2 else rng.uniform(-1, 1, k)
            obs, _, terminated, truncated, info = env.step(action.astype(np.float32))
            assert obs in env.observation_space and obs.dtype == np.float32 and np.isfinite(obs).all()
        assert terminated and not truncated
    assert set(info["settings"]) >= {"p_c", "p_m", "stag_max", "elite_power", "onlooker_greedy"}


def test_terminated_exactly_after_budget() -> None:
    env = make(generations=7)
    _, info = env.reset(seed=1)
    assert info["generation"] == 0 and "seconds" not in info
    for t in range(1, 8):
        obs, _, terminated, truncated, info = env.step(env.action_space.sample())
        assert terminated == (t == 7) and truncated is False and info["generation"] == t
        assert ("seconds" in info) == terminated
    assert obs[0] == 1.0 and info["seconds"] > 0
    with pytest.raises(ResetNeeded):
        env.unwrapped.step(env.action_space.sample())


@pytest.mark.parametrize("reward", ["improvement", "log_improvement", "final"])
def test_reward_sums_to_the_relative_improvement(reward: str) -> None:
    env = make(generations=25, reward=reward)
    _, info = env.reset(seed=6)
    f0 = info["best_objective"]
    rewards = []
    for action in fixed_actions(25):
        _, r, terminated, _, info = env.step(action)
        assert r >= 0.0
        rewards.append(r)
    f_final = info["best_objective"]
    assert f_final < f0 and f_final == env.unwrapped.planner.best.objective
    expected = math.log(f0 / f_final) if reward == "log_improvement" else (f0 - f_final) / f0
    assert math.isclose(sum(rewards), expected, rel_tol=1e-12, abs_tol=1e-15)
    if reward == "final":
        assert all(r == 0.0 for r in rewards[:-1])


def test_info_keys() -> None:
    env = make(generations=2)
    _, info = env.reset(seed=0)
    assert {"skipped", "init_seconds"} <= set(info)
    _, _, _, _, info = env.step(np.zeros(3, np.float32))
    for key in ("best_objective", "best_path", "length", "mindis", "smoothness", "vertices",
                "evaluations", "generation", "instance", "settings"):
        assert key in info, key
    path = np.asarray(info["best_path"])
    assert isinstance(info["best_path"], tuple) and path.dtype == np.float64 and path.shape == (info["vertices"], 2)
    assert info["instance"] == NAME and np.array_equal(path, env.unwrapped.planner.best.points)
    assert info["settings"]["p_c"] == 0.5 and info["settings"]["stag_max"] == 26


def test_info_best_path_is_the_best_path_at_every_step_and_after_a_reset() -> None:
    """The info's tuple is built once per best path and reused while the best stays the same:
    it must follow the best at every change, within an episode and across resets."""
    env = make(generations=15)
    distinct = set()
    for seed in (0, 1):
        _, info = env.reset(seed=seed)
        infos = [info]
        for action in fixed_actions(15, seed=seed):
            infos.append(env.step(action)[4])
            assert np.array_equal(np.asarray(infos[-1]["best_path"]), env.unwrapped.planner.best.points)
        distinct.update(i["best_path"] for i in infos)
    assert len(distinct) > 2  # the best changed within the episodes, not only between them


def test_rgb_array_render() -> None:
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frame = env.render()
    assert frame.shape == (500, 500, 3) and frame.dtype == np.uint8
    small = make(render_mode="rgb_array", render_size=128)
    small.reset(seed=0)
    assert small.render().shape == (128, 128, 3)
    assert make().unwrapped.render() is None


def test_paper_action_round_trip_exact() -> None:
    action = settings_to_action("basic", {"p_c": 0.6, "p_m": 0.8, "stag_max": 15})
    env = make()
    env.reset(seed=0)
    assert env.step(action)[4]["settings"] == {"p_c": 0.6, "p_m": 0.8, "stag_max": 15, "elite_power": 1.0,
                                              "onlooker_greedy": 1.0, "restart_roadmap_share": 0.0,
                                              "restart_candidates": 5}


@pytest.mark.parametrize("seed", range(4))
def test_population_features_match_a_plain_numpy_computation(seed: int) -> None:
    """The numba kernel behind features 2, 3 and 6-11 against the textbook formulas."""
    from habc_gym.envs.features import population_features

    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 30))
    data = np.column_stack([rng.uniform(2, 9, n), rng.uniform(300, 900, n), rng.integers(2, 40, n),
                            rng.integers(0, 30, n), rng.uniform(0, 500, n), rng.uniform(0, 500, n)]).astype(float)
    data[rng.random(n) < 0.3, 4:] = np.nan  # paths without inner vertices
    data[0, 0] = data[:, 0].min() * 1.005  # a second path within 1 % of the best
    stag_max = float(rng.integers(1, 20))
    got = population_features(data, stag_max)
    f, length, verts, stag = data[:, 0], data[:, 1], data[:, 2], data[:, 3]
    c = data[~np.isnan(data[:, 4]), 4:]
    spread = math.sqrt(c.var(axis=0).sum()) if len(c) > 1 else 0.0
    want = [f.mean(), f.std(), np.minimum(stag, stag_max).sum() / (stag_max * n),
            np.count_nonzero(stag > 0.5 * stag_max) / n, length.std() / length.mean(), verts.std() / verts.mean(),
            spread, np.count_nonzero(f <= f.min() * 1.01) / n]
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
