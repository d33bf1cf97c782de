"""Planner settings (the paper preset, strict keys and values) and budgets."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig, preset
from habc_gym.errors import InputError
from habc_gym.objective import Weights

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "configs" / "planner" / "paper.yml"


def test_paper_preset_file_holds_the_papers_settings() -> None:
    cfg = PlannerConfig.from_yaml(PAPER)
    assert cfg.pop_size == 20
    assert cfg.p_c == 0.6
    assert cfg.p_m == 0.8
    assert cfg.stag_max == 15
    assert (cfg.weights.length, cfg.weights.safety, cfg.weights.smoothness) == (0.002, 7.65, 1.0)
    assert cfg.min_clearance == 1.0 and cfg.min_segment == 0.0
    assert cfg.onlooker_metric == "worst"
    assert cfg.restart_candidates == 5


def test_paper_preset_by_name_and_defaults_agree() -> None:
    by_name, defaults = preset("paper"), PlannerConfig()
    for key in ("pop_size", "p_c", "p_m", "stag_max", "weights", "min_clearance", "onlooker_metric"):
        assert getattr(by_name, key) == getattr(defaults, key) == getattr(PlannerConfig.from_yaml(PAPER), key)


def test_fast_preset_differs_from_the_paper_in_the_restart_rrt_corridor_polish_and_simplify_only() -> None:
    paper, fast = preset("paper").to_dict(), preset("fast").to_dict()
    keys = ("restart_candidates", "restart_roadmap_share", "rrt_bidirectional", "rrt_medial_share",
            "init_attempts", "init_fallback", "init_coarse", "polish", "simplify_tolerance", "vertex_density",
            "corridor_seeds", "restart_corridor_share", "polish_max_vertices")
    assert tuple(fast.pop(k) for k in keys) == (1, 1.0, True, 0.8, 4, "roadmap", True, True, 1e-6, 1.0, 4, 0.5,
                                                8000)
    assert tuple(paper.pop(k) for k in keys) == (5, 0.0, False, 0.0, None, "none", False, False, 0.0, None, 0, 0.0,
                                                 3000)
    assert fast == paper


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "planner.yml"
    path.write_text(text)
    return path


def test_unknown_key_is_named(tmp_path) -> None:
    with pytest.raises(InputError) as info:
        PlannerConfig.from_yaml(write(tmp_path, "pop_size: 20\npopsize: 30\n"))
    msg = str(info.value)
    assert "'popsize'" in msg and "\n" not in msg and "planner.yml" in msg
    with pytest.raises(InputError, match="'colour'"):
        PlannerConfig.from_dict({"colour": "red"})
    with pytest.raises(InputError, match="'bogus'"):
        PlannerConfig().replace(bogus=1)


@pytest.mark.parametrize(("text", "key"), [
    ("p_c: 1.5", "p_c"),
    ("p_m: -0.2", "p_m"),
    ("p_c: .nan", "p_c"),
    ("pop_size: 2.5", "pop_size"),
    ("pop_size: 1", "pop_size"),
    ("pop_size: '20'", "pop_size"),
    ("stag_max: 2.5", "stag_max"),
    ("stag_max: -1", "stag_max"),
    ("stag_max: true", "stag_max"),
    ("min_clearance: 0", "min_clearance"),
    ("min_clearance: .inf", "min_clearance"),
    ("min_segment: -1", "min_segment"),
    ("onlooker_metric: best", "onlooker_metric"),
    ("restart_candidates: 0", "restart_candidates"),
    ("rrt_iterations: 0", "rrt_iterations"),
    ("weights: {length: -1, safety: 7.65, smoothness: 1.0}", "length"),
    ("weights: {length: 0.002, safty: 7.65}", "weights"),
    ("weights: [0.002, 7.65]", "weights"),
])
def test_bad_value_is_named(text, key, tmp_path) -> None:
    with pytest.raises(InputError) as info:
        PlannerConfig.from_yaml(write(tmp_path, text + "\n"))
    msg = str(info.value)
    assert key in msg and "\n" not in msg


def test_weights_as_mapping_or_triple() -> None:
    a = PlannerConfig.from_dict({"weights": {"length": 0.01, "safety": 5.0, "smoothness": 2.0}})
    b = PlannerConfig.from_dict({"weights": [0.01, 5.0, 2.0]})
    assert a.weights == b.weights == Weights(0.01, 5.0, 2.0)


def test_bad_yaml_and_missing_file(tmp_path) -> None:
    with pytest.raises(InputError, match="YAML"):
        PlannerConfig.from_yaml(write(tmp_path, "p_c: [1, 2\n"))
    with pytest.raises(InputError, match="cannot read"):
        PlannerConfig.from_yaml(tmp_path / "missing.yml")
    with pytest.raises(InputError, match="mapping"):
        PlannerConfig.from_yaml(write(tmp_path, "- 1\n- 2\n"))
    assert PlannerConfig.from_yaml(write(tmp_path, "")) == PlannerConfig()


def test_replace_validates_and_keeps_the_rest() -> None:
    cfg = PlannerConfig().replace(p_c=0.3, pop_size=8)
    assert (cfg.p_c, cfg.pop_size, cfg.p_m, cfg.stag_max) == (0.3, 8, 0.8, 15)
    with pytest.raises(InputError, match="p_m"):
        PlannerConfig().replace(p_m=2)


def test_the_old_restart_source_key_names_the_share_that_replaced_it() -> None:
    with pytest.raises(InputError, match="mine.yml: unknown planner setting 'restart_source': the restart source is"):
        PlannerConfig.from_dict({"restart_source": "roadmap"}, source="mine.yml")


@pytest.mark.parametrize("value", ["grid", None, True])
def test_init_fallback_must_be_named(value) -> None:
    with pytest.raises(InputError, match="init_fallback"):
        PlannerConfig(init_fallback=value)


@pytest.mark.parametrize("value", [1, "yes", None])
def test_polish_must_be_a_boolean(value) -> None:
    with pytest.raises(InputError, match="polish="):
        PlannerConfig(polish=value)


@pytest.mark.parametrize("value", [-0.1, 1.0, float("nan"), "half"])
def test_rrt_medial_share_must_lie_in_zero_one(value) -> None:
    with pytest.raises(InputError, match="rrt_medial_share"):
        PlannerConfig(rrt_medial_share=value)


@pytest.mark.parametrize("value", [1, "yes", None])
def test_rrt_bidirectional_must_be_a_boolean(value) -> None:
    with pytest.raises(InputError, match="rrt_bidirectional"):
        PlannerConfig(rrt_bidirectional=value)


def test_unknown_preset_lists_the_available_ones() -> None:
    with pytest.raises(InputError, match="paper"):
        preset("no_such_preset")
    with pytest.raises(InputError):
        preset("../paper")


# -- budget ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs", [{}, {"generations": 5, "evaluations": 100},
                                    {"generations": 5, "seconds": 1.0},
                                    {"generations": 5, "evaluations": 100, "seconds": 1.0}])
def test_budget_requires_exactly_one_kind(kwargs) -> None:
    with pytest.raises(InputError, match="exactly one"):
        Budget(**kwargs)


@pytest.mark.parametrize("kwargs", [{"generations": 0}, {"generations": 2.5}, {"generations": True},
                                    {"evaluations": -1}, {"seconds": 0.0}, {"seconds": math.nan},
                                    {"seconds": math.inf}])
def test_budget_rejects_bad_values(kwargs) -> None:
    with pytest.raises(InputError) as info:
        Budget(**kwargs)
    assert next(iter(kwargs)) in str(info.value)


def test_budget_fraction_and_spent() -> None:
    b = Budget(generations=4)
    assert b.kind == "generations" and b.deterministic and b.to_dict() == {"generations": 4}
    assert b.fraction(1, 999, 999.0) == 0.25
    assert not b.spent(3, 0, 0.0) and b.spent(4, 0, 0.0) and b.fraction(9, 0, 0.0) == 1.0
    e = Budget(evaluations=100)
    assert e.fraction(99, 50, 0.0) == 0.5 and not e.spent(0, 99, 0.0) and e.spent(0, 100, 0.0)
    s = Budget(seconds=2.0)
    assert not s.deterministic and s.fraction(0, 0, 1.0) == 0.5 and s.spent(0, 0, 2.0)


def test_a_preset_file_may_name_its_base(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import habc_gym._paths as paths

    folder = tmp_path / "planner"
    folder.mkdir()
    (folder / "paper.yml").write_text("")
    (folder / "one.yml").write_text("pop_size: 30\np_c: 0.5\n")
    (folder / "two.yml").write_text("base: one\np_c: 0.2\n")
    (folder / "loop_a.yml").write_text("base: loop_b\n")
    (folder / "loop_b.yml").write_text("base: loop_a\n")
    (folder / "bad.yml").write_text("base: [one]\n")
    monkeypatch.setattr(paths, "configs_dir", lambda: tmp_path)
    assert preset("two") == PlannerConfig(pop_size=30, p_c=0.2), "the base's settings, then the file's"
    assert PlannerConfig.from_yaml(folder / "two.yml") == preset("two"), "a --config file may name a base too"
    with pytest.raises(InputError, match="loop_a -> loop_b -> loop_a"):
        preset("loop_a")
    with pytest.raises(InputError, match="bad.yml: base"):
        preset("bad")
    (folder / "three.yml").write_text("base: missing\n")
    with pytest.raises(InputError, match="preset 'missing' not found"):
        preset("three")


def test_tuned_is_a_delta_from_the_default_preset() -> None:
    from habc_gym.defaults import PLAN_PRESET

    tuned, default = preset("tuned"), preset(PLAN_PRESET)
    for key in ("init_fallback", "init_coarse", "init_attempts", "polish"):
        assert getattr(tuned, key) == getattr(default, key), key
