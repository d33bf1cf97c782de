"""The examples of the Extending page run as printed, and do what the page says."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from habc_gym import PlannerConfig, preset
from habc_gym.algorithms import _REGISTRY

PAGE = Path(__file__).resolve().parents[1] / "docs" / "extending.md"


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", PAGE.read_text(encoding="utf-8"), flags=re.S)


@pytest.fixture
def registry():
    before = dict(_REGISTRY)
    yield
    _REGISTRY.clear()
    _REGISTRY.update(before)


def test_the_python_examples_run_and_use_what_they_plug_in(registry, capsys) -> None:
    code = blocks("python")
    assert len(code) == 2
    scope: dict = {}
    exec(compile(code[0], f"{PAGE}:crossover", "exec"), scope)
    planner = scope["planner"]
    assert planner.counters["crossover.attempts"] > 0 and planner.generation == 20
    assert type(planner.employed.crossover).__name__ == "MidpointSwap"
    exec(compile(code[1], f"{PAGE}:register", "exec"), scope)
    result = scope["result"]
    assert result.algorithm == "HABC-GA-greedy" and result.evaluations >= 2000
    assert result.settings["p_c"] == 0.9 and result.settings["p_m"] == 0.3
    printed = capsys.readouterr().out.split("\n")
    assert printed[1].startswith("HABC-GA-greedy ")


def test_the_preset_example_is_a_delta_from_its_base(tmp_path: Path) -> None:
    (yaml_text,) = blocks("yaml")
    path = tmp_path / "my_preset.yml"
    path.write_text(yaml_text, encoding="utf-8")
    mine = PlannerConfig.from_yaml(path)
    assert mine == preset("fast").replace(p_c=0.8, stag_max=10)
