"""One parameter system: the declared knobs make the config, the presets, the result's settings
and the environment's action space."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from habc_gym._yaml import read_yaml
from habc_gym.budget import Budget
from habc_gym.config import OWNERS, PER_GENERATION, PlannerConfig, declared, owner_of, preset
from habc_gym.envs.control import BASIC_NAMES, action_knobs
from habc_gym.envs.spaces import action_space
from habc_gym.errors import InputError
from habc_gym.grid.gridmap import GridMap
from habc_gym.init import RoadmapRestart
from habc_gym.objective import Weights
from habc_gym.operators import SafetyPush
from habc_gym.params import Param, plain
from habc_gym.phases import GeneticEmployed
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem

REPO = Path(__file__).resolve().parents[1]
PRESETS = REPO / "configs" / "planner"


def other_value(p: Param):
    """A valid value of ``p`` that differs from its default."""
    d = p.default
    if p.kind == "bool":
        return not d
    if p.kind == "choice":
        return next(c for c in p.choices if c != d)
    if p.kind == "weights":
        return Weights(1.0, 2.0, 3.0)
    if p.kind == "floats":
        return tuple(v / 2 for v in d)
    if d is None:
        return int(p.low) + 1000 if p.kind == "int" else p.low + 1.5
    if p.kind == "int":
        return d + 1 if d + 1 <= p.high else d - 1
    if math.isfinite(p.high):
        return (d + p.high) / 2 if d < p.high else (p.low + d) / 2
    return d + 1.0


def bad_values(p: Param) -> list:
    """Values ``p`` must refuse."""
    out: list = [{"a": 1}] if p.kind != "weights" else [{"lenght": 1.0}, [1.0, 2.0]]
    if not p.optional:
        out.append(None)
    if p.kind in ("float", "int", "floats"):
        wrap = (lambda v: [v]) if p.kind == "floats" else (lambda v: v)
        out.append(wrap("1"))
        if math.isfinite(p.low):
            out.append(wrap(p.low - 1))
        if math.isfinite(p.high):
            out.append(wrap(p.high + 1))
        if p.kind == "int":
            out.append(p.low + 0.5 if math.isfinite(p.low) else 0.5)
    if p.kind == "choice":
        out.append("nonsense")
    if p.kind == "bool":
        out.extend(["maybe", 1])
    return out


def components(planner: HABCGA) -> dict[str, list]:
    """The built components of each owner (two mutations: the employed phase's and the scout's)."""
    ops = planner.onlooker.refiners
    return {"planner": [planner.config], "employed": [planner.employed],
            "mutation": [planner.employed.mutation, planner.scout.mutation], "onlooker": [planner.onlooker],
            "safety_push": [ops[1]], "smoothness_cut": [ops[2]], "scout": [planner.scout], "rrt": [planner.rrt],
            "roadmap": [planner.scout.roadmap], "corridor": [planner.sources.corridors], "polish": [planner.polisher]}


def open_problem(cfg: PlannerConfig) -> Problem:
    return Problem(GridMap(np.zeros((40, 40), dtype=bool)), (5.0, 5.0), (35.0, 30.0), weights=cfg.weights,
                   min_clearance=cfg.min_clearance, min_segment=cfg.min_segment)


# -- declarations -> config ---------------------------------------------------------------------
def test_config_keys_and_defaults_are_the_declarations() -> None:
    cfg = PlannerConfig()
    assert PlannerConfig.keys() == tuple(p.name for p in declared())
    for p in declared():
        assert getattr(cfg, p.name) == p.default, p.name
        assert p.doc and "\n" not in p.doc, p.name
    assert owner_of("rrt_rewire_factor") == "rrt" and owner_of("p_c") == "employed"
    assert set(OWNERS) == {owner_of(p.name) for p in declared()}


def test_the_papers_settings_are_the_declared_defaults() -> None:
    cfg = PlannerConfig()
    assert (cfg.p_c, cfg.p_m, cfg.stag_max, cfg.pop_size, cfg.restart_candidates) == (0.6, 0.8, 15, 20, 5)
    basic = {p.name: p.default for p in PER_GENERATION if p.name in BASIC_NAMES}
    assert basic == {"p_c": 0.6, "p_m": 0.8, "stag_max": 15}


@pytest.mark.parametrize("changed", [False, True])
def test_config_round_trips_through_plain_data_and_yaml(changed: bool, tmp_path: Path) -> None:
    cfg = PlannerConfig()
    if changed:
        cfg = cfg.replace(**{p.name: other_value(p) for p in declared() if p.name != "rrt_time_cap"})
    assert PlannerConfig.from_dict(cfg.to_dict()) == cfg
    path = tmp_path / "all.yml"
    path.write_text(yaml.safe_dump(cfg.to_dict()))
    assert PlannerConfig.from_yaml(path) == cfg
    assert PlannerConfig.from_dict(cfg.delta()) == cfg
    assert (cfg.delta() == {}) is (not changed)
    json.dumps(cfg.to_dict())  # plain data


@pytest.mark.parametrize("param", declared(), ids=lambda p: p.name)
def test_every_knob_reaches_its_component_and_the_result(param: Param, tmp_path: Path) -> None:
    value = other_value(param)
    extra = {"restart_roadmap_share": 1.0} if owner_of(param.name) == "roadmap" else {}
    path = tmp_path / "knob.yml"
    path.write_text(yaml.safe_dump({param.name: plain(value), **extra}))
    cfg = PlannerConfig.from_yaml(path)
    assert getattr(cfg, param.name) == value
    planner = HABCGA(open_problem(cfg), cfg, Budget(generations=1), seed=0)
    if param.per_generation:
        assert planner.generation_settings[param.name] == value
    else:
        for component in components(planner)[owner_of(param.name)]:
            assert getattr(component, param.name) == value, type(component).__name__
    result = json.loads(json.dumps(planner.run().to_dict()))
    assert result["settings"][param.name] == plain(value)
    assert set(result["settings"]) >= set(PlannerConfig.keys())


def test_settings_record_the_control_knobs_as_applied() -> None:
    cfg = PlannerConfig(pop_size=4)
    planner = HABCGA(open_problem(cfg), cfg, Budget(generations=2), seed=0)
    planner.step(elite_power=2.0, stag_max=3)
    settings = planner.result().settings
    assert (settings["elite_power"], settings["stag_max"], settings["p_c"]) == (2.0, 3, 0.6)


# -- validation ------------------------------------------------------------------------------------
@pytest.mark.parametrize("param", declared(), ids=lambda p: p.name)
def test_bad_values_are_one_line_errors_naming_key_value_and_expected(param: Param, tmp_path: Path) -> None:
    for bad in bad_values(param):
        path = tmp_path / "bad.yml"
        path.write_text(yaml.safe_dump({param.name: bad}))
        with pytest.raises(InputError) as info:
            PlannerConfig.from_yaml(path)
        msg = str(info.value)
        assert "\n" not in msg and "bad.yml" in msg and "expected" in msg, msg
        assert (param.name in msg) or (param.kind == "weights" and "length" in msg), msg
        with pytest.raises(InputError):
            PlannerConfig().replace(**{param.name: bad})


def test_cross_key_bound_and_unknown_keys() -> None:
    with pytest.raises(InputError, match="rrt_max_iterations=100: .*rrt_iterations"):
        PlannerConfig(rrt_iterations=200, rrt_max_iterations=100)
    with pytest.raises(InputError) as info:
        PlannerConfig.from_dict({"rrt_rewire": 1.0}, source="my.yml")
    assert str(info.value).startswith("my.yml: unknown planner setting 'rrt_rewire' (did you mean "
                                      "'rrt_rewire_factor'?)")
    with pytest.raises(InputError, match="SafetyPush: unknown setting 'step'"):
        SafetyPush(step=(1.0,))
    with pytest.raises(InputError, match="safety_snap=-1"):
        SafetyPush(safety_snap=-1)


def test_components_take_their_settings_from_the_config() -> None:
    cfg = PlannerConfig(roadmap_noise=0.0, roadmap_spacing=4.0, safety_steps=[2.0])
    source = RoadmapRestart.from_config(cfg, fallback=None)
    assert (source.roadmap_noise, source.roadmap_spacing, source.roadmap_radius) == (0.0, 4.0, None)
    assert SafetyPush.from_config(cfg).safety_steps == (2.0,) and SafetyPush().safety_steps == (1.0, 0.5, 0.25)


# -- presets ---------------------------------------------------------------------------------------
def test_paper_preset_is_the_defaults_and_its_file_holds_no_settings() -> None:
    assert preset("paper") == PlannerConfig()
    assert not read_yaml(PRESETS / "paper.yml", "preset")


def test_presets_are_deltas_from_their_base() -> None:
    for path in PRESETS.glob("*.yml"):
        values = dict(read_yaml(path, "preset") or {})
        base = values.pop("base", "paper")
        cfg = preset(path.stem)
        assert cfg.delta(preset(base)) == values, path.name  # every listed key differs from the base
    fast = read_yaml(PRESETS / "fast.yml", "preset")
    assert fast and preset("fast") == preset("paper").replace(**fast)


# -- per-generation knobs -> action space -------------------------------------------------------------
def test_the_per_generation_knobs_make_the_action_space() -> None:
    planner = HABCGA(open_problem(PlannerConfig()))
    assert planner.per_generation == PER_GENERATION == tuple(p for p in declared() if p.per_generation)
    basic, extended, full = action_knobs("basic"), action_knobs("extended"), action_knobs("full")
    assert [p.name for p in basic] == list(BASIC_NAMES)
    assert extended[:3] == basic and full[:5] == extended and len(extended) == 5
    assert set(full) == set(PER_GENERATION) and len(full) == len(PER_GENERATION)
    assert action_space(full).shape == (len(PER_GENERATION),)
    assert all(math.isfinite(p.low) and math.isfinite(p.high) and p.low < p.high for p in PER_GENERATION)


class _TunedEmployed(GeneticEmployed):
    params = (*GeneticEmployed.params, Param("employed_boost", 0.0, 2.0, 1.0, per_generation=True, doc="a test knob"))
    seen: list

    def __call__(self, pop, ctx):
        self.seen.append(self.employed_boost)
        return super().__call__(pop, ctx)


def test_one_control_declaration_makes_a_settable_tunable_and_an_action_entry() -> None:
    employed = _TunedEmployed()
    employed.seen = []
    planner = HABCGA(open_problem(PlannerConfig(pop_size=4)), PlannerConfig(pop_size=4), Budget(generations=2),
                     seed=0, employed=employed)
    assert "employed_boost" in [p.name for p in planner.per_generation]
    extended = action_knobs("full", planner.per_generation)
    assert "employed_boost" in [p.name for p in extended] and action_space(extended).shape == (len(PER_GENERATION) + 1,)
    planner.step(employed_boost=1.5)
    assert employed.seen == [1.5] and planner.result().settings["employed_boost"] == 1.5
    with pytest.raises(InputError, match="employed_boost=3"):
        planner.set_per_generation(employed_boost=3)


def test_control_knobs_need_number_bounds() -> None:
    with pytest.raises(ValueError, match="per-generation"):
        Param("x", default=1.0, per_generation=True)
    with pytest.raises(InputError, match="x=5"):
        Param("x", 0.0, 1.0, 5)  # a default outside its own bounds
