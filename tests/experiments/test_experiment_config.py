"""Experiment configs: what a config resolves to, and one-line errors before anything runs."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from exp_helpers import make_maps, write_config

from habc_gym.cli import main
from habc_gym.errors import InputError
from habc_gym.experiments.config import load_config
from habc_gym.instances import get_instance


@pytest.fixture
def maps(tmp_path: Path) -> Path:
    return make_maps(tmp_path)


def test_resolves_names_relative_maps_and_seed_counts(tmp_path: Path, maps: Path) -> None:
    path = write_config(tmp_path, instances=["B_VA", {"name": "w", "map": "maps/wall.npy", "start": [5, 5],
                                                      "goal": [55, 5]}], seeds=[3, 7])
    config = load_config(path)
    builtin, own = config.instances
    paper = get_instance("B_VA")
    assert (builtin.name, builtin.start, builtin.goal) == ("B_VA", paper.start, paper.goal)
    assert Path(own.map) == (maps / "wall.npy").resolve()  # relative to the config's folder, not the cwd
    assert config.seeds == (3, 7)
    assert config.runs[:2] == [("B_VA", "HABC-GA", 3), ("B_VA", "HABC-GA", 7)]
    assert len(config.runs) == 2 * 2 * 2
    assert load_config(write_config(tmp_path, seeds=4)).seeds == (0, 1, 2, 3)


def test_fingerprint_ignores_paths_but_not_the_map_content(tmp_path: Path, maps: Path) -> None:
    first = load_config(write_config(tmp_path)).fingerprint()
    moved = tmp_path / "elsewhere"
    moved.mkdir()
    (moved / "maps").mkdir()
    (moved / "maps" / "wall.npy").write_bytes((maps / "wall.npy").read_bytes())
    assert load_config(write_config(moved)).fingerprint() == first
    import numpy as np

    occ = np.load(maps / "wall.npy")
    occ[50, 50] = True
    np.save(maps / "wall.npy", occ)
    assert load_config(write_config(tmp_path)).fingerprint() != first


BAD = [
    ({"colour": "red"}, "unknown key 'colour'"),
    ({"algorithms": ["HABC-GA", "NO-SUCH-ALGO"]}, "algorithm 'NO-SUCH-ALGO'"),
    ({"algorithms": ["HABC-GA", "HABC-GA"]}, "listed twice"),
    ({"instances": ["Z_MD"]}, "instance 'Z_MD' does not exist"),
    ({"instances": [{"name": "x", "map": "maps/none.npy", "start": [5, 5], "goal": [55, 5]}]}, "none.npy"),
    ({"instances": [{"name": "x", "map": "maps/wall.npy", "start": [30, 5], "goal": [55, 5]}]}, "start (30, 5)"),
    ({"instances": [{"name": "x", "map": "maps/wall.npy", "start": [5], "goal": [55, 5]}]}, "start [5]"),
    ({"budget": {"minutes": 3}}, "budget key 'minutes'"),
    ({"budget": {"generations": 0}}, "generations=0"),
    ({"budget": {"generations": 5, "seconds": 2}}, "budget"),
    ({"seeds": 0}, "seeds 0"),
    ({"seeds": [1, 1]}, "repeat a seed"),
    ({"min_clearance": -1}, "min_clearance -1"),
]


@pytest.mark.parametrize(("change", "expected"), BAD)
def test_config_errors_are_one_line_and_nothing_runs(tmp_path: Path, maps: Path, capsys: pytest.CaptureFixture,
                                                    change: dict, expected: str) -> None:
    path = write_config(tmp_path, **change)
    out = tmp_path / "out"
    assert main(["experiment", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert expected in err and str(path) in err
    assert not out.exists()  # checked before anything runs


def test_missing_key_and_not_a_mapping(tmp_path: Path) -> None:
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({"instances": ["A_MD"], "algorithms": ["HABC-GA"], "seeds": 1}))
    with pytest.raises(InputError, match="missing key 'budget'"):
        load_config(path)
    path.write_text("- just\n- a list\n")
    with pytest.raises(InputError, match="expected a mapping"):
        load_config(path)


def test_set_names_expand_and_clear_instances_load_by_name(tmp_path: Path, maps: Path) -> None:
    from habc_gym.instances import CLEAR_INSTANCE_NAMES, INSTANCE_NAMES

    config = load_config(write_config(tmp_path, instances=["clear", "B_VA"], seeds=1), check_problems=False)
    assert [i.name for i in config.instances] == list(CLEAR_INSTANCE_NAMES) + ["B_VA"]
    twin = config.instance("B_VA_clear")
    assert (twin.start, twin.goal) == (get_instance("B_VA_clear").start, get_instance("B_VA_clear").goal)
    assert twin.builtin and twin.map == config.instance("B_VA").map
    both = load_config(write_config(tmp_path, instances=["paper", "clear"], seeds=1), check_problems=False)
    assert [i.name for i in both.instances] == list(INSTANCE_NAMES) + list(CLEAR_INSTANCE_NAMES)
    with pytest.raises(InputError, match="listed twice"):
        load_config(write_config(tmp_path, instances=["paper", "A_MD"], seeds=1))


def test_shipped_configs_load_and_rl_eval_is_the_test_split() -> None:
    from habc_gym.envs.splits import get_split

    folder = Path(__file__).resolve().parents[2] / "configs" / "experiments"
    configs = {p.stem: load_config(p, check_problems=False) for p in sorted(folder.glob("*.yaml"))}
    assert {"quick", "table9", "ablations", "rl_eval", "readme_peers", "readme_peers_clear",
            "readme_ablations"} <= set(configs)
    rl = configs["rl_eval"]
    assert tuple(i.name for i in rl.instances) == get_split("test") and len(rl.seeds) == 10
    assert rl.algorithms[0] == "HABC-GA+policy:learned" and "HABC-GA:tuned" in rl.algorithms
    assert "HABC-GA+random:full:tuned" in rl.algorithms and rl.budget.checks == 12_500_000
