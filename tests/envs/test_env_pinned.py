"""``HABCGA-v0`` episodes pinned bit for bit: seeded episodes with fixed actions give the observations,
rewards and infos recorded in ``tests/data/env_episodes.json`` (every default, the preset
controller, the paired reward under a checks budget, a generated map, another preset and the full
action set). A change of the env, its defaults or the planner under it that moves an episode fails
here. Regenerate on purpose with ``python tests/envs/test_env_pinned.py --write`` and say why in
the commit.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

FILE = Path(__file__).resolve().parents[1] / "data" / "env_episodes.json"

#: (name, gym.make keyword arguments, reset seed, steps at most)
CASES: list[tuple[str, dict[str, Any], int, int]] = [
    ("defaults", {"instances": ["B_HA"]}, 0, 12),
    ("preset-controller", {"instances": ["C_MD"], "generations": 6, "controller": "preset"}, 2, 6),
    ("full-tuned", {"instances": ["A_SD"], "generations": 5, "action_set": "full", "preset": "tuned"}, 3, 5),
    ("paired-checks", {"instances": ["A_MD"], "budget": {"checks": 1_500_000}, "reward": "paired",
                       "action_set": "extended"}, 4, 8),
    ("generated", {"instances": "generated", "generated": {"sides": [200, 240]}, "generations": 4,
                   "reward": "log_improvement"}, 5, 4),
    ("fast-final", {"instances": ["E_VA"], "generations": 5, "preset": "fast", "reward": "final",
                    "config": {"pop_size": 12}}, 6, 5),
]


def _digest(array: Any) -> str:
    return hashlib.sha1(np.ascontiguousarray(array).tobytes()).hexdigest()


def _info(info: dict[str, Any]) -> dict[str, Any]:
    """An info as plain data: floats in hex (bit for bit), the path by digest, wall times left out."""
    out: dict[str, Any] = {}
    for key, value in sorted(info.items()):
        if key in ("seconds", "init_seconds"):
            continue
        if key == "best_path":
            out[key] = _digest(np.asarray(value, dtype=np.float64))
        elif isinstance(value, float):
            out[key] = value.hex()
        elif isinstance(value, dict):
            out[key] = {k: v.hex() if isinstance(v, float) else v for k, v in sorted(value.items())}
        else:
            out[key] = value if isinstance(value, (int, str, bool)) else repr(value)
    return out


def run_case(kwargs: dict[str, Any], seed: int, steps: int) -> dict[str, Any]:
    """One seeded episode under uniform actions drawn from ``default_rng(seed)``, as plain data."""
    import gymnasium as gym

    import habc_gym  # noqa: F401 - registers HABCGA-v0

    env = gym.make("HABCGA-v0", **kwargs)
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    record: dict[str, Any] = {"preset": env.unwrapped.preset, "budget": env.unwrapped.budget.to_dict(),
                              "obs": [_digest(obs)], "rewards": [], "infos": [_info(info)]}
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, env.action_space.shape)
                                                            .astype(np.float32))
        record["obs"].append(_digest(obs))
        record["rewards"].append(float(reward).hex())
        record["infos"].append(_info(info))
        if terminated or truncated:
            record["end"] = {"terminated": bool(terminated), "truncated": bool(truncated)}
            break
    env.close()
    return record


@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_episode_is_pinned(case: tuple[str, dict[str, Any], int, int]) -> None:
    name, kwargs, seed, steps = case
    assert run_case(kwargs, seed, steps) == json.loads(FILE.read_text())[name]


def test_every_case_is_pinned() -> None:
    assert sorted(json.loads(FILE.read_text())) == sorted(c[0] for c in CASES)


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/envs/test_env_pinned.py --write")
    FILE.write_text(json.dumps({n: run_case(k, s, t) for n, k, s, t in CASES}, indent=1, sort_keys=True) + "\n")
    print(f"wrote {FILE} ({len(CASES)} episodes)")
