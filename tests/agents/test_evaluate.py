"""``agents/evaluate.py`` and the trained policy as a product: ``plan(..., policy=...)``, ``--policy``."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from rl_helpers import ENV_ID, REPO, one_line_error, run_script, trained_run_folder
from stable_baselines3 import PPO

import habc_gym  # noqa: F401 - registers HABCGA-v0
from habc_gym.api import plan
from habc_gym.envs.control import PaperPolicy
from habc_gym.errors import InputError
from habc_gym.rl import SHIPPED_MODEL, detect_algo, load_model


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shared tiny training run (see rl_helpers)."""
    return trained_run_folder(tmp_path_factory)


@pytest.mark.slow
def test_evaluate_writes_table_results_and_figure(trained_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "eval"
    proc = run_script("evaluate.py", "--model", str(trained_run / f"{ENV_ID}.zip"), "--instances", "B_HA", "E_VA",
                      "--seeds", "1", "--generations", "8", "--static", "0.6", "0.8", "15", "--out", str(out))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "static setting: p_c=0.6 p_m=0.8 stag_max=15 (given)" in proc.stdout
    table = (out / "table.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| ")]
    assert rows[0].startswith("| Instance | learned mean | learned best | learned RPI | paper mean")
    assert [r.split(" | ")[0] for r in rows[1:]] == ["| B_HA", "| E_VA", "| **mean**"]
    assert "Wilcoxon signed-rank, learned vs paper over 2 paired" in table
    data = json.loads((out / "results.json").read_text())
    assert set(data["runs"]) == {"learned", "paper", "random", "static"}
    for runs in data["runs"].values():
        assert [(r["instance"], r["seed"]) for r in runs] == [("B_HA", 0), ("E_VA", 0)]
        assert all(r["generations"] == 8 and len(r["curve"]) == 9 and r["curve"][0] == 1.0 for r in runs)
    # paired: the same seed gives every policy the same initial population
    f0 = {name: [r["f0"] for r in runs] for name, runs in data["runs"].items()}
    assert len({tuple(v) for v in f0.values()}) == 1
    # the paper policy's runs are the paper's planner runs, bit for bit
    for run in data["runs"]["paper"]:
        assert run["objective"] == plan(instance=run["instance"], preset="paper", generations=8,
                                         seed=run["seed"]).objective
    png = (out / "convergence.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000


@pytest.mark.slow
def test_evaluate_errors(tmp_path: Path) -> None:
    line = one_line_error(run_script("evaluate.py", "--model", str(tmp_path / "none.zip"), "--instances", "B_HA",
                                     "--out", str(tmp_path / "o")))
    assert "none.zip" in line
    one_line_error(run_script("evaluate.py", "--policies", "paper", "--instances", "NOPE", "--out", str(tmp_path)))


@pytest.mark.slow
def test_plan_with_a_trained_policy(trained_run: Path) -> None:
    model = trained_run / f"{ENV_ID}.zip"
    result = plan(instance="B_HA", generations=8, seed=5, policy=model)
    assert result.feasible and result.generations == 8 and result.instance == "B_HA"
    assert result.settings["policy"] == str(model) and len(result.settings["schedule"]) == 8
    assert np.array_equal(result.path[[0, -1]], np.array([result.start, result.goal]))
    again = plan(instance="B_HA", generations=8, seed=5, policy=str(model))
    assert np.array_equal(result.path, again.path) and result.objective == again.objective
    loaded = load_model(model)
    assert plan(instance="B_HA", generations=8, seed=5, policy=loaded).objective == result.objective
    occ = np.zeros((40, 40), dtype=bool)
    occ[:, 20] = True
    occ[24:31, 20] = False
    on_map = plan(occ, (5, 20), (35, 20), generations=5, seed=1, policy=model)
    assert on_map.feasible and on_map.instance is None


def test_paper_policy_is_the_default_bit_for_bit() -> None:
    default = plan(instance="B_HA", preset="paper", generations=15, seed=2)
    named = plan(instance="B_HA", preset="paper", generations=15, seed=2, policy="paper")
    through_env = plan(instance="B_HA", generations=15, seed=2, policy=PaperPolicy())  # a policy: paper preset
    for other in (named, through_env):
        assert np.array_equal(default.path, other.path) and default.objective == other.objective
        assert [h["objective"] for h in default.history] == [h["objective"] for h in other.history]
        assert default.evaluations == other.evaluations
    assert "policy" not in default.settings and through_env.settings["policy"] == "PaperPolicy"


def test_policy_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not found"):
        plan(instance="B_HA", generations=3, policy=tmp_path / "missing.zip")
    with pytest.raises(InputError, match="only a generation or checks budget"):
        plan(instance="B_HA", seconds=1.0, policy=PaperPolicy())
    with pytest.raises(InputError, match="expected 'paper', 'learned'"):
        plan(instance="B_HA", generations=3, policy=42)
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"not a zip")
    with pytest.raises(InputError, match="not a Stable-Baselines3 model zip"):
        plan(instance="B_HA", generations=3, policy=bad)
    other = tmp_path / "pendulum.zip"
    PPO("MlpPolicy", gym.make("Pendulum-v1"), n_steps=64, device="cpu").save(other)
    assert detect_algo(other) == "ppo"
    with pytest.raises(InputError, match=r"pendulum\.zip: observation space Box\(3,\) does not match the env's "
                                         r"Box\(25,\)"):
        plan(instance="B_HA", generations=3, policy=other)


@pytest.mark.slow
def test_cli_policy(trained_run: Path, tmp_path: Path) -> None:
    def cli(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "habc_gym", *args], capture_output=True, text=True, cwd=REPO,
                              timeout=300)

    line = one_line_error(cli("plan", "--instance", "B_HA", "--generations", "3", "--policy", "missing.zip"))
    assert "missing.zip" in line
    one_line_error(cli("plan", "--instance", "B_HA", "--seconds", "1", "--policy", str(trained_run / "best_model.zip")))
    out = tmp_path / "r.json"
    proc = cli("plan", "--instance", "B_HA", "--generations", "8", "--seed", "5", "--out", str(out),
               "--policy", str(trained_run / f"{ENV_ID}.zip"))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["policy"] == str(trained_run / f"{ENV_ID}.zip") and data["feasible"] and data["generations"] == 8
    assert data["objective"] == plan(instance="B_HA", generations=8, seed=5,
                                     policy=trained_run / f"{ENV_ID}.zip").objective


@pytest.mark.skipif(not SHIPPED_MODEL.is_file(), reason="no shipped policy")
def test_shipped_policy_loads_and_matches_the_env() -> None:
    env = gym.make(ENV_ID)
    model = load_model(SHIPPED_MODEL, env=env)
    assert model.observation_space == env.observation_space and model.action_space == env.action_space
    assert SHIPPED_MODEL.stat().st_size < 500_000
    result = plan(instance="B_HA", generations=5, seed=0, policy="learned")
    assert result.feasible and result.settings["policy"] == "learned"
