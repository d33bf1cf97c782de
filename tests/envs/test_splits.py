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
    assert sorted(train + test) == sorted(INSTANCE_NAMES) and get_split("all") == INSTANCE_NAMES
    for letter in MAPS:
        assert any(n.startswith(letter) for n in train) and any(n.startswith(letter) for n in test), letter
    assert {"train", "test", "all"} <= set(load_splits())


def test_unknown_split() -> None:
    with pytest.raises(InputError) as err:
        get_split("validation")
    assert "\n" not in str(err.value) and "train" in str(err.value) and "test" in str(err.value)


@pytest.mark.parametrize("body, fragment", [
    ("splits:\n  train: [B_MD, C_SD]\n  test: [C_SD]\n", "both train and test"),
    ("splits:\n  train: [B_MD, Q_QQ]\n", "Q_QQ"),
    ("splits:\n  train: [B_MD, B_MD]\n", "twice"),
    ("splits:\n  all: [B_MD]\n", "built in"),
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
