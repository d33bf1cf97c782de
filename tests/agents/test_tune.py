"""``agents/tune.py``: the search space from the declarations, the paired objective, the study's outputs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml
from rl_helpers import one_line_error, run_script

from habc_gym.budget import Budget
from habc_gym.config import PER_GENERATION, PlannerConfig, declared, preset
from habc_gym.errors import InputError
from habc_gym.rl import tune

TINY = ("--instances", "B_HA", "--seeds", "1", "--budget", "generations=2", "--trials", "3")


def read_log(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / "trials.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 3-trial study on one small instance at 2 generations, in this process."""
    out = tmp_path_factory.mktemp("tune") / "study"
    assert tune.main([*TINY, "--workers", "1", "--out", str(out)]) == 0
    return out


def test_the_space_is_the_declarations() -> None:
    space = tune.search_space()
    names = [p.name for _, p in space]
    by_name = {p.name: p for p in declared()}
    assert len(set(names)) == len(names)
    assert {p.name for p in PER_GENERATION} <= set(names), "every per-generation knob is searched"
    assert not {"weights", "min_clearance", "min_segment"} & set(names), "objective and feasibility stay put"
    for knob, param in space:
        assert param is by_name[knob.name]
        if param.kind in ("float", "int"):
            low, high = tune._bounds(knob, param)
            assert param._in_bounds(low) and param._in_bounds(high) and low < high
        else:
            assert param.kind in ("bool", "choice")
    # the paper's and fast's values lie in the space, so both can start a study
    for name in ("paper", "fast"):
        values = tune.space_values(preset(name), space)
        for knob, param in space:
            if param.kind in ("float", "int"):
                low, high = tune._bounds(knob, param)
                assert low <= values[param.name] <= high, (name, param.name)


def test_a_range_outside_the_declaration_or_an_unknown_knob_is_refused() -> None:
    by_name = {p.name: p for p in declared()}
    with pytest.raises(InputError, match="outside the declared range"):
        tune._bounds(tune.Knob("p_c", 0.0, 2.0), by_name["p_c"])
    with pytest.raises(InputError, match="no finite range"):
        tune.search_space(["safety_snap"])  # declared [0, inf), no range in SPACE
    with pytest.raises(InputError, match="not a planner setting"):
        tune.search_space(["p_x"])
    with pytest.raises(InputError, match="cannot be searched"):
        tune.search_space(["safety_steps"])


def test_budget_text() -> None:
    assert tune.parse_budget("generations=7") == Budget(generations=7)
    assert tune.parse_budget("evaluations=1e3") == Budget(evaluations=1000)
    for bad in ("seconds=1", "generations=0", "generations", "gens=3", "generations=1.5"):
        with pytest.raises(InputError, match="--budget"):
            tune.parse_budget(bad)


def test_study_log_and_preset(study: Path) -> None:
    log = read_log(study)
    assert [r["trial"] for r in log] == [0, 1, 2]
    assert log[0]["settings"] == {} and log[0]["value"] == 1.0, "the base's own trial is exactly 1 (paired runs)"
    for r in log:
        assert math.isclose(r["value"], tune.geo_mean(r["ratios"].values()), rel_tol=1e-12)
        assert list(r["ratios"]) == ["B_HA/1000"]
    best = min(log, key=lambda r: r["value"])
    text = (study / "tuned.yml").read_text()
    header = [line for line in text.splitlines() if line.startswith("#")]
    assert f"# trials: 3; best value {best['value']:.4f} (trial {best['trial']})" in header
    assert any(line.startswith("# budget: generations=2; instances (1): B_HA") for line in header)
    settings = yaml.safe_load(text)
    assert settings.pop("base") == "fast", "a study changes the default preset unless --base says otherwise"
    assert settings == best["settings"]
    fast = preset("fast")
    config = PlannerConfig.from_yaml(study / "tuned.yml")
    assert config.delta(fast) == settings, "a preset lists only what differs from its base"
    assert set(settings) <= {p.name for p in declared()}
    reference = json.loads((study / "reference.json").read_text())
    assert reference["budget"] == {"generations": 2} and list(reference["f"]) == ["B_HA/1000"]
    assert reference["settings"] == json.loads(json.dumps(fast.to_dict()))


def test_a_study_is_reproducible_and_reuses_the_reference_runs(study: Path, tmp_path: Path) -> None:
    again = tmp_path / "again"
    again.mkdir()
    stored = json.loads((study / "reference.json").read_text())
    stored["f"]["B_HA/1000"] *= 2.0  # a reused reference halves every ratio: proof it was read, not rerun
    (again / "reference.json").write_text(json.dumps(stored))
    assert tune.main([*TINY, "--workers", "1", "--out", str(again)]) == 0
    first, second = read_log(study), read_log(again)
    assert [r["settings"] for r in first] == [r["settings"] for r in second]
    assert [r["value"] / 2.0 for r in first] == pytest.approx([r["value"] for r in second], rel=1e-12)


def test_a_study_on_paper_and_a_generated_map(tmp_path: Path) -> None:
    out = tmp_path / "paper_base"
    argv = ["--instances", "B_HA", "--generated", "1", "--seeds", "1", "--budget", "generations=2", "--trials", "2",
            "--base", "paper", "--workers", "1", "--out", str(out)]
    assert tune.main(argv) == 0
    log = read_log(out)
    maps = sorted((out / "maps").glob("*.npy"))
    assert len(maps) == 1 and maps[0].stem.startswith("gen-irregular-")
    assert list(log[0]["ratios"]) == ["B_HA/1000", f"{maps[0].stem}/1000"]
    assert log[0]["value"] == 1.0 and log[0]["settings"] == {}
    loaded = PlannerConfig.from_yaml(out / "tuned.yml")
    best = min(log, key=lambda r: r["value"])
    assert loaded == preset("paper").replace(**best["settings"])


def test_compare_pairs_presets_with_paper() -> None:
    results = tune.compare(["paper"], ["B_HA"], [0, 1], Budget(generations=2), workers=1)
    assert results["paper"]["geo_ratio"] == 1.0
    assert results["paper"]["wins"] == results["paper"]["losses"] == 0


@pytest.mark.slow
def test_the_script_over_two_processes_matches_one(study: Path, tmp_path: Path) -> None:
    out = tmp_path / "pool"
    proc = run_script("tune.py", *TINY, "--workers", "2", "--out", str(out), timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "best " in proc.stdout
    assert [r["value"] for r in read_log(out)] == [r["value"] for r in read_log(study)]


def test_bad_arguments_are_one_line() -> None:
    assert "seconds" in one_line_error(run_script("tune.py", "--budget", "seconds=3", "--trials", "1"))
    assert "p_x" in one_line_error(run_script("tune.py", "--knobs", "p_x", "--trials", "1"))
    assert "no_such" in one_line_error(run_script("tune.py", "--enqueue", "no_such", "--trials", "1"))
