"""``configs/splits.yml`` and :func:`habc_gym.envs.splits.get_split`."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest

from habc_gym.envs.splits import get_split, load_splits
from habc_gym.errors import InputError
from habc_gym.instances import INSTANCE_NAMES, MAPS


def test_committed_split() -> None:
    train, test = get_split("train"), get_split("test")
    assert len(train) == 16 and len(test) == 8 and not set(train) & set(test)
    assert sorted(train + test) == sorted(INSTANCE_NAMES) and get_split("paper") == INSTANCE_NAMES
    for letter in MAPS:
        assert any(n.startswith(letter) for n in train) and any(n.startswith(letter) for n in test), letter
    assert {"train", "test", "paper"} <= set(load_splits()) and "all" not in load_splits()


def test_one_name_for_the_paper_instances() -> None:
    """``paper`` is the set of the 24 wherever a set is named; its former name ``all`` is one clear line."""
    from habc_gym.experiments.config import config_from_dict
    from habc_gym.instances import INSTANCE_SETS

    assert get_split("paper") == INSTANCE_SETS["paper"] == INSTANCE_NAMES
    assert gym.make("HABCGA-v0", instances="paper").unwrapped.instance_names == INSTANCE_NAMES
    calls = (lambda: get_split("all"), lambda: gym.make("HABCGA-v0", instances="all"),
             lambda: gym.make("HABCGA-v0", instances=["train", "all"]),
             lambda: config_from_dict({"instances": ["all"], "algorithms": ["HABC-GA"], "seeds": 1,
                                       "budget": {"generations": 1}}))
    for call in calls:
        with pytest.raises(InputError) as err:
            call()
        assert "\n" not in str(err.value) and "'all'" in str(err.value) and "'paper'" in str(err.value), err.value


def test_bound_names_the_set_paper(capsys: pytest.CaptureFixture) -> None:
    from habc_gym.cli import build_parser, main

    assert main(["bound", "--instance", "all"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'paper'" in err[0], err
    assert "paper" in next(a.help for a in build_parser()._subparsers._group_actions[0].choices["bound"]._actions
                           if "--instance" in a.option_strings)


def test_unknown_split() -> None:
    with pytest.raises(InputError) as err:
        get_split("validation")
    assert "\n" not in str(err.value) and "train" in str(err.value) and "test" in str(err.value)


@pytest.mark.parametrize("body, fragment", [
    ("splits:\n  train: [B_MD, C_SD]\n  test: [C_SD]\n", "both train and test"),
    ("splits:\n  train: [B_MD, Q_QQ]\n", "Q_QQ"),
    ("splits:\n  train: [B_MD, B_MD]\n", "twice"),
    ("splits:\n  paper: [B_MD]\n", "built in"),
    ("splits:\n  all: [B_MD]\n", "former name"),
    ("instances: {}\n", "splits:"),
])
def test_malformed_files(tmp_path: Path, body: str, fragment: str) -> None:
    path = tmp_path / "splits.yml"
    path.write_text(body)
    with pytest.raises(InputError, match=fragment):
        load_splits(path)


def test_env_uses_split() -> None:
    env = gym.make("HABCGA-v0", instances="test")
    assert env.unwrapped.instance_names == get_split("test")
