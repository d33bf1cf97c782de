"""The shipped hyperparameter files in rl-zoo itself: ``python -m rl_zoo3.train`` reads
``configs/ppo.yml`` (``a2c.yml``, ``sac.yml``), trains ``HABCGA-v0`` and saves a model that starts
at the env preset's settings, as ``agents/train.py`` does (the reference start is a callback both
run). rl-zoo3 is in the test extra; without it these tests are skipped."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from rl_helpers import ENV_ID, REPO

pytest.importorskip("rl_zoo3", reason="rl-zoo3 (the test extra) is not installed")


def zoo_train(algo: str, folder: Path, *args: str) -> Path:
    """``python -m rl_zoo3.train`` on ``configs/<algo>.yml`` as its README says to run it; returns the run folder."""
    command = [sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", ENV_ID, "--gym-packages", "habc_gym",
               "-conf", str(REPO / "configs" / f"{algo}.yml"), "-f", str(folder), "--seed", "0", "--eval-freq", "-1",
               "--num-threads", "1", "--verbose", "0", *args]
    proc = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = folder / algo / f"{ENV_ID}_1"
    assert (run / f"{ENV_ID}.zip").is_file(), sorted(p.name for p in run.iterdir())
    return run


@pytest.mark.slow
def test_rl_zoo_trains_ppo_from_the_shipped_file_and_starts_at_the_reference(tmp_path: Path) -> None:
    """The shipped ``configs/ppo.yml`` unchanged (its env kwargs, callback, ``policy_kwargs`` string),
    rollouts shortened to 64 steps: 256 steps, two updates. The checkpoint taken at step 128 (end of
    the first rollout, before any update) acts at ``tuned``'s settings for every observation; the
    final model loads, matches the env's spaces, has been trained, and acts near them still."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    import habc_gym  # noqa: F401 - registers HABCGA-v0
    from habc_gym.rl import check_spaces
    from habc_gym.rl.callbacks import reference_action

    run = zoo_train("ppo", tmp_path, "-n", "256", "--save-freq", "128", "-params", "n_steps:64", "batch_size:64")
    saved = (run / ENV_ID / "config.yml").read_text()  # rl-zoo's record of the hyperparameters (an OrderedDict)
    assert "- callback\n    - habc_gym.rl.callbacks.StartAtReference\n" in saved, saved

    shipped = yaml.safe_load((REPO / "configs" / "ppo.yml").read_text())[ENV_ID]["env_kwargs"]
    env = gym.make(ENV_ID, **{**shipped, "instances": ["B_HA"], "generated": None})
    reference = reference_action(env)
    rng = np.random.default_rng(0)
    observations = [rng.uniform(env.observation_space.low, env.observation_space.high).astype(np.float32)
                    for _ in range(4)] + [env.reset(seed=0)[0]]

    def deviation(model: PPO) -> float:
        return max(float(np.abs(model.predict(o, deterministic=True)[0] - reference).max()) for o in observations)

    assert np.abs(reference).max() > 0.5  # tuned's settings are far from the middle of the ranges
    untouched = PPO("MlpPolicy", env, device="cpu", seed=0)
    assert deviation(untouched) > 0.5
    start = PPO.load(run / "rl_model_128_steps.zip", device="cpu")
    assert start._n_updates == 0 and deviation(start) < 1e-3
    final = PPO.load(run / f"{ENV_ID}.zip", device="cpu")
    check_spaces(final, env, run / f"{ENV_ID}.zip")
    assert final.num_timesteps == 256 and final._n_updates > 0
    moved = [k for k, v in final.policy.state_dict().items() if not np.array_equal(v, start.policy.state_dict()[k])]
    assert "action_net.bias" in moved
    assert deviation(final) < 0.25
    env.close()


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["a2c", "sac"])
def test_rl_zoo_trains_from_the_other_shipped_files(tmp_path: Path, algo: str) -> None:
    """``configs/a2c.yml`` and ``configs/sac.yml`` load and train in rl-zoo too (64 steps, one env)."""
    from stable_baselines3 import A2C, SAC

    run = zoo_train(algo, tmp_path, "-n", "64", "-params", "n_envs:1")
    model = {"a2c": A2C, "sac": SAC}[algo].load(run / f"{ENV_ID}.zip", device="cpu")
    assert model.num_timesteps == 64
