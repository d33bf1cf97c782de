"""``agents/train.py`` as a user runs it: the run folder, resuming, one-line errors (rl-zoo style tests)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from rl_helpers import ENV_ID, one_line_error, run_script, trained_run_folder

from habc_gym.cli import main as cli_main
from habc_gym.rl.train import main as train_main


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shared tiny training run (see rl_helpers)."""
    return trained_run_folder(tmp_path_factory)


@pytest.mark.slow
def test_run_folder_holds_model_config_args_command(trained_run: Path) -> None:
    for name in (f"{ENV_ID}.zip", "best_model.zip", "evaluations.npz", "config.yml", "args.yml", "command.txt",
                 "progress.csv", "rl_model_128_steps.zip", "rl_model_256_steps.zip"):
        assert (trained_run / name).is_file(), name
    assert list(trained_run.glob("events.out.tfevents.*")), "no TensorBoard events"
    assert list((trained_run / "monitor").glob("*.monitor.csv"))
    config = yaml.safe_load((trained_run / "config.yml").read_text())
    resolved = config[ENV_ID]
    assert resolved["n_timesteps"] == 256 and resolved["n_envs"] == 1 and resolved["n_steps"] == 128
    assert resolved["env_kwargs"]["instances"] == ["B_HA"] and resolved["env_kwargs"]["generations"] == 8
    assert str(resolved["learning_rate"]).startswith("lin_")  # schedules stay in their rl-zoo spelling
    args = yaml.safe_load((trained_run / "args.yml").read_text())
    assert args["seed"] == 1 and args["algo"] == "ppo" and args["num_timesteps"] == 256
    assert "train.py" in (trained_run / "command.txt").read_text()
    progress = (trained_run / "progress.csv").read_text().splitlines()[0].split(",")
    for key in ("habcga/best_objective", "habcga/relative_improvement", "habcga/p_c", "eval/mean_reward",
                "eval/best_objective"):
        assert key in progress, key


@pytest.mark.slow
def test_resume_keeps_the_timestep_counter(trained_run: Path) -> None:
    """``-i`` continues the saved model in a new run folder; ``-conf`` accepts a run's config.yml."""
    logs = trained_run.parent.parent
    proc = run_script("train.py", "--algo", "ppo", "-n", "128", "-f", str(logs),
                      "-i", str(trained_run / f"{ENV_ID}.zip"), "-conf", str(trained_run / "config.yml"),
                      "--eval-freq", "-1", "--seed", "2", "--verbose", "0")
    assert proc.returncode == 0, proc.stderr[-3000:]
    resumed = trained_run.parent / f"{ENV_ID}_2"
    assert (resumed / f"{ENV_ID}.zip").is_file() and not (resumed / "best_model.zip").exists()
    args = yaml.safe_load((resumed / "args.yml").read_text())
    assert args["num_timesteps"] == 256 + 128


@pytest.mark.slow
def test_bad_algo_is_a_one_line_error(tmp_path: Path) -> None:
    line = one_line_error(run_script("train.py", "--algo", "dqn", "-f", str(tmp_path)))
    assert "dqn" in line and "ppo" in line
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(("env_kwargs", "fragment"), [
    ("{generations: 0}", "generations=0"),
    ("{bogus: 1}", "bogus"),
    ("{instances: [NOPE]}", "NOPE"),
    ("[1, 2", "not valid YAML"),
    ("42", "expected a YAML mapping"),
])
def test_bad_env_kwargs(tmp_path: Path, capsys: pytest.CaptureFixture, env_kwargs: str, fragment: str) -> None:
    assert train_main(["-n", "64", "-f", str(tmp_path), "--env-kwargs", env_kwargs, "--verbose", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and fragment in err[0], err
    assert not (tmp_path / "ppo").exists()


@pytest.mark.slow
def test_bad_env_kwargs_through_the_script(tmp_path: Path) -> None:
    one_line_error(run_script("train.py", "-n", "64", "-f", str(tmp_path), "--env-kwargs", "{reward: nope}"))


@pytest.mark.parametrize(("body", "fragment"), [
    ("HABCGA-v0: {n_stepz: 64}\n", "unknown key 'n_stepz'"),
    ("HABCGA-v0: {seed: 3}\n", "command line"),
    ("HABCGA-v0: {n_timesteps: 1e4}\n", "!!float"),  # YAML 1.1: a bare 1e4 is a string
    ("HABCGA-v0: {ent_coef: lin_0.1}\n", "schedule"),
    ("HABCGA-v0: {policy_kwargs: \"dict(net_arch=__import__('os'))\"}\n", "unsupported expression"),
    ("HABCGA-v0: {policy_kwargs: \"dict(activation_fn=os.system)\"}\n", "not allowed"),
    ("HABCGA-v0: {policy_kwargs: {net_archh: [8]}}\n", "net_archh"),
    ("other-v0: {n_steps: 8}\n", "no entry for 'HABCGA-v0'"),
    ("HABCGA-v0: [1, 2]\n", "not a mapping"),
    ("HABCGA-v0: {action_init: reference}\n", "habc_gym.rl.callbacks.StartAtReference"),
    ("HABCGA-v0: {callback: habc_gym.rl.nope.Start}\n", "cannot be imported"),
    ("HABCGA-v0: {callback: habc_gym.config.PlannerConfig}\n", "not a stable-baselines3 BaseCallback"),
    ("HABCGA-v0: {callback: Start}\n", "import path"),
    ("HABCGA-v0: {callback: [{habc_gym.rl.callbacks.StartAtReference: 3}]}\n", "expected a mapping"),
    ("HABCGA-v0: {callback: {habc_gym.rl.callbacks.StartAtReference: {colour: red}}}\n", "colour"),
])
def test_bad_config(tmp_path: Path, capsys: pytest.CaptureFixture, body: str, fragment: str) -> None:
    conf = tmp_path / "conf.yml"
    conf.write_text(body)
    assert train_main(["-conf", str(conf), "-f", str(tmp_path / "logs"), "--verbose", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and fragment in err[0], err


def test_the_reference_start_is_refused_for_sac(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    conf = tmp_path / "sac.yml"
    conf.write_text("HABCGA-v0: {callback: habc_gym.rl.callbacks.StartAtReference}\n")
    assert train_main(["--algo", "sac", "-conf", str(conf), "-f", str(tmp_path / "logs"), "--verbose", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Gaussian policy head" in err[0] and not (tmp_path / "logs").exists(), err


def test_missing_conf_file_and_bad_params(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert train_main(["-conf", str(tmp_path / "none.yml"), "-f", str(tmp_path)]) == 2
    assert "not found" in capsys.readouterr().err
    assert train_main(["-params", "n_stepz:4", "-f", str(tmp_path)]) == 2
    assert "unknown key 'n_stepz'" in capsys.readouterr().err
    assert train_main(["--env", "NoSuchEnv-v0", "-f", str(tmp_path)]) == 2
    assert "NoSuchEnv-v0" in capsys.readouterr().err
    assert train_main(["-i", str(tmp_path / "missing.zip"), "-f", str(tmp_path)]) == 2
    assert "missing.zip" in capsys.readouterr().err


def test_cli_dispatches_train_and_evaluate(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert cli_main(["train", "--algo", "nope", "-f", str(tmp_path)]) == 2
    assert "nope" in capsys.readouterr().err
    assert cli_main(["evaluate", "--seeds", "0"]) == 2
    assert "--seeds" in capsys.readouterr().err


def test_start_at_reference_makes_the_preset_the_policy_mean() -> None:
    """``start_at_reference`` (what the ``StartAtReference`` callback does): before any training the
    deterministic action is the preset's action to within 1e-3 (the shrunk weights still see the
    observation), whatever the observation; an untouched policy's is not."""
    import gymnasium as gym
    import numpy as np
    from stable_baselines3 import PPO

    from habc_gym.config import preset
    from habc_gym.envs.control import action_to_settings, settings_to_action
    from habc_gym.rl.callbacks import start_at_reference

    env = gym.make(ENV_ID, instances=["B_HA"], generations=2, action_set="full", preset="fast")
    params = env.unwrapped.action_knobs
    want = {p.name: getattr(preset("fast"), p.name) for p in params}
    model = PPO("MlpPolicy", env, n_steps=64, device="cpu", seed=0)

    target = settings_to_action(params, want)
    start_at_reference(model, target)
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs = rng.uniform(env.observation_space.low, env.observation_space.high).astype(np.float32)
        action, _ = model.predict(obs, deterministic=True)
        assert np.abs(action - target).max() < 1e-3
        got = action_to_settings(params, np.clip(action, -1, 1))
        assert got["stag_max"] == want["stag_max"] and got["restart_candidates"] == want["restart_candidates"]
    untouched = PPO("MlpPolicy", env, n_steps=64, device="cpu", seed=0)
    action, _ = untouched.predict(obs, deterministic=True)
    assert np.abs(action - target).max() > 0.1


def test_the_reference_callback_starts_a_new_model_as_start_at_reference_does() -> None:
    """``callback: habc_gym.rl.callbacks.StartAtReference`` (what configs/ppo.yml names, for
    agents/train.py and rl-zoo alike) leaves the weights exactly as ``start_at_reference`` with the
    env preset's action does; a model already updated keeps its own; an env without preset
    settings and a head that is not Gaussian are one clear error."""
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO, SAC

    from habc_gym.rl.callbacks import StartAtReference, reference_action, start_at_reference

    env = gym.make(ENV_ID, instances=["B_HA"], generations=2, action_set="full", preset="tuned")
    direct = PPO("MlpPolicy", env, n_steps=64, device="cpu", seed=3)
    start_at_reference(direct, reference_action(env))
    through = PPO("MlpPolicy", env, n_steps=64, device="cpu", seed=3)
    StartAtReference().init_callback(through)
    want, got = direct.policy.state_dict(), through.policy.state_dict()
    assert all(torch.equal(want[k], got[k]) for k in want)
    trained = PPO("MlpPolicy", env, n_steps=64, device="cpu", seed=3)
    trained._n_updates = 10
    before = {k: v.clone() for k, v in trained.policy.state_dict().items()}
    StartAtReference().init_callback(trained)
    assert all(torch.equal(before[k], v) for k, v in trained.policy.state_dict().items())
    other = PPO("MlpPolicy", gym.make("Pendulum-v1"), n_steps=64, device="cpu", seed=0)
    with pytest.raises(ValueError, match="no preset settings"):
        StartAtReference().init_callback(other)
    with pytest.raises(ValueError, match="Gaussian actor head"):
        StartAtReference().init_callback(SAC("MlpPolicy", env, device="cpu", seed=0))
    env.close()


@pytest.mark.slow
def test_sigterm_stops_training_and_keeps_the_model(tmp_path: Path) -> None:
    """SIGTERM stops training early, also in a process that inherited SIGINT as ignored (a
    background job of a non-interactive shell): the model, its card and args.yml are written."""
    import json
    import signal
    import subprocess
    import sys
    import time

    from rl_helpers import REPO, TINY_ENV_KWARGS, TINY_HYPERPARAMS

    logs = tmp_path / "logs"
    proc = subprocess.Popen(
        [sys.executable, str(REPO / "agents" / "train.py"), "--algo", "ppo", "-n", "1000000", "-f", str(logs),
         "--env-kwargs", TINY_ENV_KWARGS, "--n-envs", "1", *TINY_HYPERPARAMS, "--eval-freq", "0", "--seed", "2",
         "--verbose", "0"],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    run = logs / "ppo" / f"{ENV_ID}_1"
    deadline = time.monotonic() + 240
    def rollouts() -> int:
        progress = run / "progress.csv"
        return len(progress.read_text().splitlines()) - 1 if progress.is_file() else 0

    while time.monotonic() < deadline and rollouts() < 1 and proc.poll() is None:
        time.sleep(0.5)  # wait until the first rollout is logged: learning has begun
    assert rollouts() >= 1, proc.stderr.read() if proc.poll() is not None else "no rollout in time"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err[-2000:]
    assert "interrupted: saving the model" in err
    assert (run / f"{ENV_ID}.zip").is_file()
    steps = yaml.safe_load((run / "args.yml").read_text())["num_timesteps"]
    assert 0 < steps < 1_000_000
    assert json.loads((run / f"{ENV_ID}.json").read_text())["num_timesteps"] == steps
