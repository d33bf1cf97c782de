"""``HABCGA-v0`` on generated maps (``instances="generated"``, mixes, the ``generated`` spec) and the
paired reward (``reward="paired"``: relative to the paper policy on the same episode)."""

from __future__ import annotations

import math
import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from habc_gym.envs import ENV_ID
from habc_gym.envs import cache as env_cache
from habc_gym.envs.splits import get_split
from habc_gym.errors import InputError
from habc_gym.grid.generate import KINDS

SMALL_MAPS = {"sides": [200, 240]}


def make(**kwargs: object) -> gym.Env:
    base = dict(instances="generated", generated=SMALL_MAPS, generations=4, preset="fast")
    if isinstance(kwargs.get("instances"), list) and "generated" not in kwargs["instances"]:
        base["generated"] = None  # the spec is only for envs that draw generated maps
    return gym.make(ENV_ID, **{**base, **kwargs})


def occupancy(env: gym.Env) -> np.ndarray:
    return env.unwrapped.planner.problem.grid.occupied


def kind_and_side(name: str) -> tuple[str, int]:
    match = re.fullmatch(r"gen-([a-z]+)-(\d+)(-s\d+)?(-r\d+)?", name)
    assert match, name
    return match.group(1), int(match.group(2))


def play(env: gym.Env, seed: int, action: np.ndarray) -> tuple[list[np.ndarray], list[float], list[dict]]:
    obs, info = env.reset(seed=seed)
    observations, rewards, infos = [obs], [], [info]
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        done = terminated or truncated
    return observations, rewards, infos


# -- generated maps -------------------------------------------------------------------------------
def test_same_seed_same_map_and_fresh_maps_across_resets() -> None:
    env = make()
    obs_a, info_a = env.reset(seed=11)
    maps = [occupancy(env).copy()]
    for _ in range(3):  # unseeded resets go on drawing from the generator: a fresh map each time
        env.reset()
        maps.append(occupancy(env).copy())
    assert all(maps[i].shape != maps[j].shape or not np.array_equal(maps[i], maps[j])
               for i in range(len(maps)) for j in range(i))
    obs_b, info_b = env.reset(seed=11)  # history does not matter
    assert info_b["instance"] == info_a["instance"] and np.array_equal(obs_a, obs_b)
    assert np.array_equal(occupancy(env), maps[0])
    obs_c, info_c = make().reset(seed=11)  # nor the env
    assert info_c["best_path"] == info_a["best_path"] and np.array_equal(obs_a, obs_c)
    _, info_d = env.reset(seed=12)
    assert not np.array_equal(occupancy(env), maps[0]) or info_d["instance"] != info_a["instance"]


def test_seeded_map_is_the_specs_draw_from_the_seeded_generator() -> None:
    from gymnasium.utils.seeding import np_random

    env = make()
    env.reset(seed=5)
    inst = env.unwrapped.generated.draw(np_random(5)[0])
    assert np.array_equal(occupancy(env), inst.grid.occupied)
    problem = env.unwrapped.planner.problem
    assert tuple(problem.start) == inst.start and tuple(problem.goal) == inst.goal


@pytest.mark.parametrize(("spec", "kinds", "low", "high"), [
    ({"kinds": ["maze", "indoor"], "sides": [200, 230]}, {"maze", "indoor"}, 200, 230),
    ({"kinds": "street", "sides": 210}, {"street"}, 210, 210),
    ({"sides": [200, 220]}, set(KINDS), 200, 220),
])
def test_kinds_and_sides_restrictions_are_respected(spec, kinds, low, high) -> None:
    env = make(generated=spec)
    seen = set()
    for seed in range(8):
        _, info = env.reset(seed=seed)
        kind, side = kind_and_side(info["instance"])
        assert kind in kinds and low <= side <= high and occupancy(env).shape == (side, side)
        seen.add(kind)
    assert len(seen) >= min(len(kinds), 2)  # more than one kind drawn where allowed


def test_mix_of_fixed_instances_and_generated_maps() -> None:
    env = make(instances=["B_MD", "generated"], generated={"sides": 200, "share": 0.5})
    assert env.unwrapped.instance_names == ("B_MD", "generated")
    names = [env.reset(seed=s)[1]["instance"] for s in range(10)]
    assert "B_MD" in names and any(n.startswith("gen-") for n in names)
    only = make(instances=["B_MD", "generated"], generated={"sides": 200, "share": 1.0})
    assert all(only.reset(seed=s)[1]["instance"].startswith("gen-") for s in range(3))
    train = make(instances=["train", "generated"])
    assert train.unwrapped.instance_names == (*get_split("train"), "generated")
    assert train.unwrapped.generated.share == 0.5


def test_reset_option_picks_a_generated_map_in_any_env() -> None:
    env = gym.make(ENV_ID, instances=["B_MD"], generations=3)
    _, info = env.reset(seed=0, options={"instance": "generated"})
    assert info["instance"].startswith("gen-") and env.unwrapped.generated is None
    assert env.reset(seed=0)[1]["instance"] == "B_MD"


def test_generated_problems_fill_no_cache() -> None:
    env = make()
    env.reset(seed=0)
    before = dict(env_cache._SHARED)
    for seed in range(1, 4):
        env.reset(seed=seed)
    assert dict(env_cache._SHARED) == before and env.unwrapped._local == {}


@pytest.mark.parametrize(("kwargs", "what"), [
    (dict(generated={"kinds": ["ocean"]}), "kinds"),
    (dict(generated={"kinds": []}), "kinds"),
    (dict(generated={"kinds": ["maze", "maze"]}), "kinds"),
    (dict(generated={"sides": [600, 200]}), "sides"),
    (dict(generated={"sides": 10}), "sides"),
    (dict(generated={"sides": [200.5, 300]}), "sides"),
    (dict(generated={"sides": True}), "sides"),
    (dict(generated={"size": 200}), "'size'"),
    (dict(generated={"share": 0.5}), "share"),
    (dict(instances=["B_MD", "generated"], generated={"share": 0}), "share"),
    (dict(instances=["B_MD", "generated"], generated={"share": 1.5}), "share"),
    (dict(generated=[200, 300]), "generated"),
    (dict(instances=["B_MD"], generated={"sides": 200}), "generated"),
    (dict(instances=["generated", "generated"]), "twice"),
    (dict(instances="generate"), "generate"),
])
def test_bad_generated_specs_are_one_line(kwargs, what) -> None:
    with pytest.raises(InputError) as err:
        make(**kwargs)
    message = str(err.value)
    assert "\n" not in message and what in message


def test_checkers_pass_on_generated_maps() -> None:
    gym_check_env(make().unwrapped)
    sb3_check_env(make(instances=["B_MD", "generated"], generated={"sides": 200}))


# -- the paired reward ----------------------------------------------------------------------------
@pytest.mark.parametrize("instances", [["B_MD"], "generated"])
def test_paired_return_is_zero_at_every_step_under_the_paper_policy(instances) -> None:
    env = make(instances=instances, reward="paired", controller="preset", generations=6)
    for seed in (0, 1):
        _, rewards, infos = play(env, seed, env.action_space.sample())
        assert rewards == [0.0] * 6
        assert all(i["paper_objective"] == i["best_objective"] for i in infos)
        assert infos[-1]["paper_final"] == infos[-1]["best_objective"]


@pytest.mark.parametrize("instances", [["B_MD"], "generated"])
def test_paired_return_telescopes_to_the_log_ratio_of_finals(instances) -> None:
    action = np.array([0.9, -0.8, -1.0], dtype=np.float32)  # p_c 0.95, p_m 0.1, stag_max 1
    # without corridor seeds: their polished path is rarely beaten within 8 generations, so every
    # setting would pay 0 and the episodes could not differ
    env = make(instances=instances, reward="paired", generations=8, config={"corridor_seeds": 0})
    nonzero = 0
    for seed in (0, 1, 2):
        _, rewards, infos = play(env, seed, action)
        last = infos[-1]
        assert math.isclose(sum(rewards), math.log(last["paper_final"] / last["best_objective"]), rel_tol=0,
                            abs_tol=1e-12)
        nonzero += any(r != 0.0 for r in rewards)
    assert nonzero  # another setting is not the paper's: the episodes differ somewhere


@pytest.mark.parametrize("instances", [["B_MD"], "generated"])
def test_paired_shadow_is_the_paper_policy_episode(instances) -> None:
    """The shadow run shares the initial population and the draws of ``controller="preset"`` on the
    same seed, and leaves the agent's own episode exactly as with another reward."""
    action = np.array([0.2, 0.5, -0.3], dtype=np.float32)
    paired = make(instances=instances, reward="paired", generations=6)
    _, _, infos = play(paired, 4, action)
    _, _, paper_infos = play(make(instances=instances, controller="preset", generations=6), 4, action)
    assert [i["paper_objective"] for i in infos] == [i["best_objective"] for i in paper_infos]
    assert infos[0]["best_objective"] == paper_infos[0]["best_objective"]
    assert infos[0]["best_path"] == paper_infos[0]["best_path"]  # the same initial population
    obs_paired, _, infos_paired = play(paired, 4, action)
    obs_plain, _, infos_plain = play(make(instances=instances, generations=6), 4, action)
    assert all(np.array_equal(a, b) for a, b in zip(obs_paired, obs_plain, strict=True))
    assert [i["best_path"] for i in infos_paired] == [i["best_path"] for i in infos_plain]


def test_paired_checkers_pass() -> None:
    gym_check_env(make(reward="paired").unwrapped)
    sb3_check_env(make(instances=["B_MD"], reward="paired"))


def test_pickled_env_draws_the_same_maps_and_paper_runs() -> None:
    import pickle

    env = make(reward="paired")
    _, info = env.reset(seed=8)
    clone = pickle.loads(pickle.dumps(env.unwrapped))
    _, again = clone.reset(seed=8)
    assert again["instance"] == info["instance"] and again["best_path"] == info["best_path"]
    assert again["paper_final"] == info["paper_final"]


def reference_action(env: gym.Env) -> np.ndarray:
    from habc_gym.envs.control import settings_to_action

    unwrapped = env.unwrapped
    return settings_to_action(unwrapped.action_knobs, {p.name: getattr(unwrapped.config, p.name)
                                                        for p in unwrapped.action_knobs})


@pytest.mark.parametrize("checks", [4_000_000, 1_000])
def test_paired_reward_is_zero_for_the_reference_settings_under_a_checks_budget(checks: int) -> None:
    """An agent that plays the reference's own settings plays the reference's episode: the fork
    pays the restart roadmap as the agent's run does, and when the initialisation alone spends the
    budget (``checks=1000``) both runs make the one generation an episode always has."""
    env = make(instances=["B_MD"], reward="paired", action_set="full", budget={"checks": checks},
               config={"stag_max": 3, "corridor_seeds": 0})
    for seed in (0, 1):
        _, rewards, infos = play(env, seed, reference_action(env))
        assert rewards == [0.0] * len(rewards)
        assert infos[-1]["paper_final"] == infos[-1]["best_objective"]
        assert (len(rewards) == 1) == (checks == 1_000)
