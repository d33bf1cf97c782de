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
from habc_gym.budget import SEARCH_SHARE
from habc_gym.envs.control import PaperPolicy
from habc_gym.errors import InputError
from habc_gym.experiments import load_config, read_runs
from habc_gym.rl import SHIPPED_MODEL, detect_algo, load_model


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shared tiny training run (see rl_helpers)."""
    return trained_run_folder(tmp_path_factory)


@pytest.mark.slow
def test_evaluate_is_an_experiment_config_and_its_report(trained_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "eval"
    model = trained_run / f"{ENV_ID}.zip"
    proc = run_script("evaluate.py", "--model", str(model), "--instances", "B_HA", "E_VA", "--seeds", "2",
                      "--generations", "8", "--static", "0.6", "0.8", "15", "--workers", "1", "--out", str(out),
                      "--compare", "learned", "paper", "random", "static")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "static setting: p_c=0.6 p_m=0.8 stag_max=15 (given)" in proc.stdout
    # the evaluation is one experiment config of the runner
    config = load_config(out / "rl_eval.yaml")
    learned = f"HABC-GA+policy:{model.resolve()}"
    assert config.algorithms == (learned, "HABC-GA", "HABC-GA+random", "HABC-GA+static:0.6,0.8,15")
    assert [i.name for i in config.instances] == ["B_HA", "E_VA"] and config.seeds == (0, 1)
    assert config.budget.generations == 8
    records = read_runs(out / "runs" / "runs.jsonl")
    assert len(records) == 2 * 4 * 2 and all(r["feasible"] and r["generations"] == 8 for r in records)
    # paired: the same seed gives every policy the same initial population
    f0 = {}
    for r in records:
        f0.setdefault((r["instance"], r["seed"]), set()).add(r["history"]["objective"][0])
    assert all(len(v) == 1 for v in f0.values())
    # the paper policy's runs are the paper's planner runs, bit for bit; the learned ones plan(policy=model)
    for r in records:
        if r["algorithm"] == "HABC-GA":
            assert r["objective"] == plan(instance=r["instance"], preset="paper", generations=8,
                                          seed=r["seed"]).objective
        if r["algorithm"] == learned and r["seed"] == 0:
            assert r["objective"] == plan(instance=r["instance"], generations=8, seed=0, policy=model).objective
    table = (out / "table.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| ")]
    assert [r.split(" | ")[0] for r in rows[1:]] == ["| learned", "| paper", "| random", "| static"]
    assert "learned vs paper over 4 paired (instance, seed) runs" in table and "Wilcoxon signed-rank p" in table
    md = (out / "report" / "report.md").read_text()
    assert "## Paired comparisons" in md and f"A = `{learned}`" in md
    png = (out / "report" / "convergence.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000
    # the same command resumes: nothing runs again
    again = run_script("evaluate.py", "--model", str(model), "--instances", "B_HA", "E_VA", "--seeds", "2",
                       "--generations", "8", "--static", "0.6", "0.8", "15", "--workers", "1", "--out", str(out),
                       "--compare", "learned", "paper", "random", "static", "--no-figures", "--quiet")
    assert again.returncode == 0, again.stderr[-3000:]
    assert len(read_runs(out / "runs" / "runs.jsonl")) == 16


@pytest.mark.slow
def test_evaluate_at_a_checks_budget_on_generated_maps(trained_run: Path, tmp_path: Path) -> None:
    """--budget KIND=N and --generated K: the default policies (learned, paper, tuned, fast,
    random) on a test instance and unseen generated maps saved beside the runs."""
    out = tmp_path / "eval"
    model = trained_run / f"{ENV_ID}.zip"
    proc = run_script("evaluate.py", "--model", str(model), "--instances", "B_HA", "--generated", "1",
                      "--seeds", "1", "--budget", "checks=1500000", "--workers", "1", "--out", str(out),
                      "--no-figures", "--quiet")
    assert proc.returncode == 0, proc.stderr[-3000:]
    config = load_config(out / "rl_eval.yaml")
    assert config.budget.checks == 1_500_000
    assert config.algorithms == (f"HABC-GA+policy:{model.resolve()}", "HABC-GA", "HABC-GA:tuned", "HABC-GA:fast",
                                 "HABC-GA+random")
    names = [i.name for i in config.instances]
    assert names[0] == "B_HA" and names[1].startswith("gen-irregular-") and names[1].endswith("-900000")
    assert (out / "maps" / f"{names[1]}.npy").is_file()
    records = read_runs(out / "runs" / "runs.jsonl")
    assert len(records) == 2 * 5 and all(r["feasible"] for r in records)
    # the search stops at its share of the checks (the polish spends the rest; paper does not polish)
    assert all(r["checks"] >= SEARCH_SHARE * 1_500_000 or r["generations"] == 0 for r in records)
    rows = [line for line in (out / "table.md").read_text().splitlines() if line.startswith("| ")]
    assert [r.split(" | ")[0] for r in rows[1:]] == ["| learned", "| paper", "| tuned", "| fast", "| random"]
    line = one_line_error(run_script("evaluate.py", "--budget", "hours=3", "--out", str(tmp_path / "o")))
    assert "hours=3" in line


@pytest.mark.slow
def test_evaluate_errors(tmp_path: Path) -> None:
    line = one_line_error(run_script("evaluate.py", "--model", str(tmp_path / "none.zip"), "--instances", "B_HA",
                                     "--out", str(tmp_path / "o")))
    assert "none.zip" in line
    one_line_error(run_script("evaluate.py", "--compare", "paper", "--instances", "NOPE", "--out", str(tmp_path)))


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
    timed = tmp_path / "timed.json"
    proc = cli("plan", "--instance", "B_HA", "--seconds", "1", "--out", str(timed),
               "--policy", str(trained_run / "best_model.zip"))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(timed.read_text())
    assert data["feasible"] and data["budget"] == {"seconds": 1.0} and data["generations"] >= 1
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
    """The shipped policy has a card, its spaces are the env's of the card's action set, and a
    plan under it takes the card's preset and budget."""
    from habc_gym.config import preset
    from habc_gym.rl.card import read_card

    card = read_card(SHIPPED_MODEL)
    assert card is not None and set(card["budget"]) == {"checks"}
    env = gym.make(ENV_ID, action_set=card["action_set"], preset=card["preset"])
    model = load_model(SHIPPED_MODEL, env=env)
    assert model.observation_space == env.observation_space and model.action_space == env.action_space
    assert SHIPPED_MODEL.stat().st_size < 500_000
    result = plan(instance="B_HA", seed=0, policy="learned")
    assert result.feasible and result.settings["policy"] == "learned"
    # the search stops at its share of the checks, the polish spends the rest
    assert result.budget == card["budget"] and result.checks >= SEARCH_SHARE * card["budget"]["checks"]
    assert result.settings["pop_size"] == preset(card["preset"]).pop_size


@pytest.mark.slow
def test_the_policy_card_sets_the_defaults_of_a_run(trained_run: Path, tmp_path: Path) -> None:
    """agents/train.py writes NAME.json beside the model: the preset, budget and action set it was
    trained for; plan under that policy takes the card's preset and budget unless told otherwise."""
    import shutil

    from habc_gym.config import preset
    from habc_gym.rl.card import read_card, write_card

    card = read_card(trained_run / f"{ENV_ID}.zip")
    assert card is not None and card["budget"] == {"generations": 8} and card["preset"] == "paper"
    assert card["action_set"] == "basic" and card["num_timesteps"] == 256 and card["seed"] == 1
    assert read_card(trained_run / "best_model.zip") == card
    model = tmp_path / "m.zip"
    shutil.copy(trained_run / f"{ENV_ID}.zip", model)
    write_card(model, {**card, "preset": "fast", "config": {"pop_size": 12}, "budget": {"generations": 3}})
    result = plan(instance="B_HA", seed=1, policy=model)
    assert result.generations == 3 and result.settings["pop_size"] == 12
    assert result.settings["polish"] == preset("fast").polish != preset("paper").polish
    told = plan(instance="B_HA", seed=1, policy=model, preset="paper", generations=2)
    assert told.generations == 2 and told.settings["pop_size"] == preset("paper").pop_size
    (tmp_path / "m.json").write_text('{"budget": {"hours": 1}, "preset": "fast"}')
    with pytest.raises(InputError, match=r"m\.json: .*budget"):
        plan(instance="B_HA", seed=1, policy=model)
    (tmp_path / "m.json").write_text("{not json")
    with pytest.raises(InputError, match=r"m\.json: unreadable policy card"):
        plan(instance="B_HA", seed=1, policy=model)


def test_compare_names_what_is_compared_and_policies_is_its_former_spelling(capsys: pytest.CaptureFixture) -> None:
    """``--compare`` takes the contenders (a learned policy, presets, random, static); ``--policies``,
    its former spelling, still parses, with one warning line, and is left out of ``--help``."""
    from habc_gym.rl.evaluate import CONTENDERS, DEFAULT_CONTENDERS, build_parser

    parser = build_parser()
    assert parser.parse_args([]).compare == list(DEFAULT_CONTENDERS)
    assert parser.parse_args(["--compare", "learned", "tuned"]).compare == ["learned", "tuned"]
    assert capsys.readouterr().err == ""
    assert parser.parse_args(["--policies", "paper", "fast"]).compare == ["paper", "fast"]
    assert capsys.readouterr().err.splitlines() == ["warning: --policies is deprecated, use --compare"]
    text = parser.format_help()
    assert "--compare" in text and "--policies" not in text and set(CONTENDERS) >= set(DEFAULT_CONTENDERS)
