"""``habc_gym.defaults``: the one table of what a run gets, pinned, equal to docs/defaults.md and
to what every entry point does."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import habc_gym
from habc_gym.algorithms import lookup
from habc_gym.budget import EPISODE_GENERATIONS, RUN_GENERATIONS, Budget
from habc_gym.config import PlannerConfig, preset
from habc_gym.defaults import DEFAULTS, ENTRIES, defaults_table, run_settings
from habc_gym.envs.habcga_env import HABCGAEnv
from habc_gym.errors import InputError
from habc_gym.grid.gridmap import GridMap
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem

DOC = Path(__file__).resolve().parents[1] / "docs" / "defaults.md"


def test_the_table_of_defaults_is_pinned() -> None:
    got = {d.entry: (d.preset, None if d.budget is None else d.budget.to_dict()) for d in DEFAULTS}
    assert got == {"plan": ("fast", {"generations": 500}), "env": ("paper", {"generations": 100}),
                   "algorithm": ("paper", None), "planner": ("paper", {"generations": 500})}
    assert (RUN_GENERATIONS, EPISODE_GENERATIONS) == (500, 100)


def test_docs_defaults_md_is_the_table_of_the_code() -> None:
    assert DOC.read_text(encoding="utf-8") == defaults_table(), (
        "docs/defaults.md differs from habc_gym.defaults: regenerate it with "
        "python -c 'import habc_gym.defaults as d; print(d.defaults_table(), end=\"\")' > docs/defaults.md")


def _problem() -> Problem:
    occ = np.zeros((24, 24), dtype=bool)
    occ[4:20, 11:13] = True
    return Problem(GridMap(occ), (3, 12), (20, 12))


def test_every_entry_point_does_what_the_table_says() -> None:
    planner = HABCGA(_problem())
    assert planner.config == PlannerConfig() == preset(ENTRIES["planner"].preset)
    assert planner.budget == ENTRIES["planner"].budget
    env = HABCGAEnv(instances=["A_MD"])
    assert env.config == preset(ENTRIES["env"].preset) and env.budget == ENTRIES["env"].budget
    algo, arg = lookup("HABC-GA")
    assert run_settings("algorithm", preset=arg or None).config == preset(ENTRIES["algorithm"].preset)
    run = run_settings("plan")
    assert (run.config, run.budget, run.origin) == (preset("fast"), Budget(generations=500), "default")
    result = habc_gym.plan(_problem().grid, (3, 12), (20, 12), generations=1, pop_size=4)
    assert result.settings == preset(ENTRIES["plan"].preset).replace(pop_size=4).to_dict()


def _model_with_card(tmp_path: Path, card: dict | None) -> Path:
    model = tmp_path / "m.zip"
    model.write_bytes(b"")  # never loaded: the card alone decides the defaults
    if card is not None:
        (tmp_path / "m.json").write_text(json.dumps(card))
    return model


def test_a_policy_card_comes_after_a_named_preset_and_before_the_default(tmp_path: Path) -> None:
    model = _model_with_card(tmp_path, {"preset": "tuned", "config": {"pop_size": 10}, "budget": {"checks": 1000}})
    run = run_settings("plan", policy=model)
    assert (run.config, run.budget, run.origin) == (preset("tuned").replace(pop_size=10), Budget(checks=1000), "card")
    named = run_settings("plan", policy=model, preset="paper", overrides={"pop_size": 8})
    assert (named.config, named.budget) == (preset("paper").replace(pop_size=8), Budget(checks=1000))
    given = run_settings("plan", policy=model, budget=Budget(generations=3))
    assert given.budget == Budget(generations=3)
    assert run_settings("algorithm", policy=model).config == preset("tuned").replace(pop_size=10)


def test_a_policy_without_a_card_runs_under_the_cardless_defaults(tmp_path: Path) -> None:
    run = run_settings("plan", policy=_model_with_card(tmp_path, None))
    assert (run.config, run.budget, run.preset) == (preset("paper"), Budget(generations=500), "paper")


def test_an_unknown_entry_is_a_one_line_error() -> None:
    with pytest.raises(InputError, match="entry 'nope': expected one of plan, env, algorithm, planner"):
        run_settings("nope")


def test_the_env_and_its_registration_hold_no_defaults_of_their_own() -> None:
    """The env's preset and budget have one home, the resolver: the signature leaves them None and
    the registered id passes no keyword arguments."""
    import inspect

    import gymnasium as gym

    params = inspect.signature(HABCGAEnv.__init__).parameters
    assert params["preset"].default is None and params["generations"].default is None
    assert params["budget"].default is None
    assert gym.registry["HABCGA-v0"].kwargs == {}
    env = gym.make("HABCGA-v0", instances=["A_MD"])
    assert (env.unwrapped.preset, env.unwrapped.budget) == (ENTRIES["env"].preset, ENTRIES["env"].budget)
    env.close()


def test_the_cli_leaves_the_resolving_to_plan_which_reads_the_card_once(monkeypatch, capsys) -> None:
    """``habc-gym plan --policy learned``: one call of the resolver (in ``plan``), one card read."""
    import habc_gym.api
    import habc_gym.defaults
    from habc_gym.cli import main

    calls = {"resolve": 0, "card": 0}
    real_resolve, real_card = habc_gym.defaults.run_settings, habc_gym.defaults.policy_card

    def resolve(*args, **kwargs):
        calls["resolve"] += 1
        return real_resolve(*args, **kwargs)

    def card(policy):
        calls["card"] += 1
        return real_card(policy)

    monkeypatch.setattr(habc_gym.api, "run_settings", resolve)
    monkeypatch.setattr(habc_gym.defaults, "policy_card", card)
    assert main(["plan", "--instance", "B_HA", "--policy", "learned", "--generations", "1", "--quiet"]) == 0
    assert calls == {"resolve": 1, "card": 1}
    assert "run_settings" not in (Path(habc_gym.api.__file__).parent / "cli.py").read_text(encoding="utf-8")


def test_plan_takes_every_planner_setting_as_a_keyword_without_clashes() -> None:
    """The CLI hands ``--set KEY=VALUE`` to ``plan(**settings)``: a planner setting shares its name
    with a parameter of ``plan`` only where that parameter is the setting itself (``weights``)."""
    import inspect

    named = set(inspect.signature(habc_gym.plan).parameters) - {"settings"}
    assert named & set(PlannerConfig.keys()) == {"weights"}


def _numeric(node: object) -> bool:
    import ast

    return isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool)


def min_clearance_literals(source: str) -> list[int]:
    """Lines where a default of ``min_clearance`` is a number written out (instead of the one constant)."""
    import ast

    names = ("min_clearance", "--min-clearance")
    lines = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            args = node.args.args + node.args.kwonlyargs
            defaults = [None] * (len(node.args.args) - len(node.args.defaults)) + node.args.defaults
            defaults += node.args.kw_defaults
            lines += [node.lineno for a, d in zip(args, defaults, strict=True) if a.arg == names[0] and _numeric(d)]
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            if node.target.id == names[0] and _numeric(node.value):
                lines.append(node.lineno)
        elif isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant) \
                and node.args[0].value in names:
            is_get = isinstance(node.func, ast.Attribute) and node.func.attr == "get"
            if (is_get and len(node.args) > 1 and _numeric(node.args[1])) \
                    or any(k.arg == "default" and _numeric(k.value) for k in node.keywords):
                lines.append(node.lineno)
    return sorted(lines)


def test_the_minimum_clearance_default_is_written_once() -> None:
    from habc_gym.defaults import MIN_CLEARANCE

    assert min_clearance_literals('def f(min_clearance: float = 1.0): pass\nx.get("min_clearance", 1)\n'
                                  'p.add_argument("--min-clearance", default=1.0)\nmin_clearance: float = 2\n'
                                  'Param("min_clearance", 0.0, default=1.0)') == [1, 2, 3, 4, 5]
    assert min_clearance_literals('Param("min_clearance", 0.0, default=MIN_CLEARANCE)') == []
    package = Path(habc_gym.__file__).parent
    found = {str(p.relative_to(package)): min_clearance_literals(p.read_text(encoding="utf-8"))
             for p in sorted(package.rglob("*.py"))}
    bad = {name: lines for name, lines in found.items() if lines}
    assert not bad, f"min_clearance defaults written as numbers (use habc_gym.defaults.MIN_CLEARANCE): {bad}"
    assert PlannerConfig().min_clearance == MIN_CLEARANCE == _problem().min_clearance
