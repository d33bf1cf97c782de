"""``habc_gym.rl.hyperparams``: rl-zoo YAML entries, ``lin_`` schedules and safe ``policy_kwargs`` parsing."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch.nn as nn
from stable_baselines3.common.utils import LinearSchedule

from habc_gym import _paths
from habc_gym.errors import InputError
from habc_gym.rl.hyperparams import (
    ALGOS,
    parse_policy_kwargs,
    parse_schedule,
    read_hyperparams,
    split_hyperparams,
)


@pytest.mark.parametrize("algo", ALGOS)
def test_shipped_configs_resolve(algo: str) -> None:
    raw, key = read_hyperparams(_paths.configs_dir() / f"{algo}.yml", "HABCGA-v0")
    assert key == "HABCGA-v0"
    meta, kwargs = split_hyperparams(algo, raw)
    instances = meta["env_kwargs"]["instances"]
    assert "train" in ([instances] if isinstance(instances, str) else instances)  # never the test split
    assert "test" not in instances and isinstance(meta["n_timesteps"], int)
    assert meta["policy"] == "MlpPolicy"
    _, fallback = read_hyperparams(_paths.configs_dir() / f"{algo}.yml", "Pendulum-v1")
    assert fallback == "default"


def test_float_tag_and_schedules(tmp_path: Path) -> None:
    conf = tmp_path / "c.yml"
    conf.write_text("HABCGA-v0:\n  n_timesteps: !!float 2e3\n  learning_rate: lin_1e-3\n  clip_range: lin_0.2\n")
    meta, kwargs = split_hyperparams("ppo", read_hyperparams(conf, "HABCGA-v0")[0])
    assert meta["n_timesteps"] == 2000
    for key, start in (("learning_rate", 1e-3), ("clip_range", 0.2)):
        schedule = kwargs[key]
        assert isinstance(schedule, LinearSchedule)
        assert schedule(1.0) == pytest.approx(start) and schedule(0.5) == pytest.approx(start / 2)
        assert schedule(0.0) == 0.0
    assert parse_schedule("learning_rate", 3e-4) == 3e-4
    with pytest.raises(InputError, match="lin_<number>"):
        parse_schedule("learning_rate", "lin_fast")


def test_policy_kwargs_string_and_mapping() -> None:
    parsed = parse_policy_kwargs("dict(net_arch=dict(pi=[64, 64], vf=[32]), activation_fn=nn.Tanh, "
                                 "log_std_init=-0.5, ortho_init=False, optimizer_class=th.optim.AdamW)")
    assert parsed["net_arch"] == {"pi": [64, 64], "vf": [32]} and parsed["activation_fn"] is nn.Tanh
    assert parsed["log_std_init"] == -0.5 and parsed["ortho_init"] is False
    assert parse_policy_kwargs({"net_arch": [8], "activation_fn": "nn.ReLU"}) == {"net_arch": [8],
                                                                                   "activation_fn": nn.ReLU}
    assert parse_policy_kwargs("{'net_arch': [16, 16]}") == {"net_arch": [16, 16]}
    for bad in ("__import__('os').system('true')", "dict(a=open('x'))", "dict(**x)", "lambda: 1", "[1, 2]",
                "dict(a=nn.Module)", "dict(a=1 + 2)"):
        with pytest.raises(InputError):
            parse_policy_kwargs(bad)


def test_sac_accepts_auto_entropy() -> None:
    _, kwargs = split_hyperparams("sac", {"ent_coef": "auto_0.1", "learning_rate": "lin_3e-4"})
    assert kwargs["ent_coef"] == "auto_0.1" and isinstance(kwargs["learning_rate"], LinearSchedule)
    with pytest.raises(InputError, match="unknown key 'clip_range'"):
        split_hyperparams("sac", {"clip_range": 0.2})
