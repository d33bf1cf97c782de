"""Helpers of the agent tests and the ``trained_run`` fixture: one tiny run of the real ``agents/train.py``.

Not a ``conftest.py``: the test modules import from here (``from rl_helpers import ...``), and a
second ``conftest`` module would shadow ``tests/conftest.py`` in ``sys.modules``. Each test module
wraps :func:`trained_run_folder` in a ``trained_run`` fixture; the run is cached here, so it happens
once per session.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
ENV_ID = "HABCGA-v0"
#: A tiny problem: map B's HA instance (fast RRT*), 8 generations per episode.
#: Every key the shipped config sets is named, so the tiny run does not take the shipped run's
#: checks budget, preset or generated maps.
TINY_ENV_KWARGS = ("{instances: [B_HA], generations: 8, budget: null, generated: null, preset: paper, "
                   "action_set: basic, reward: improvement}")
TINY_HYPERPARAMS = ("-params", "n_steps:128", "batch_size:64", "n_epochs:2", "learning_rate:lin_1e-3")


def run_script(script: str, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """``python agents/<script> ARGS`` from the repository root."""
    return subprocess.run([sys.executable, str(REPO / "agents" / script), *args], capture_output=True, text=True,
                          cwd=REPO, timeout=timeout)


def one_line_error(proc: subprocess.CompletedProcess) -> str:
    """Assert exit 2 with exactly one ``error: ...`` line on stderr and no traceback; return the line."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert "Traceback" not in proc.stderr
    return lines[0]


_RUNS: dict[int, Path] = {}


def trained_run_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Run folder of a 256-step PPO run on B_HA (evaluation and checkpoints every 128 steps), once per session."""
    key = id(tmp_path_factory)
    if key not in _RUNS:
        _RUNS[key] = _train(tmp_path_factory.mktemp("logs"))
    return _RUNS[key]


def _train(logs: Path) -> Path:
    proc = run_script("train.py", "--algo", "ppo", "-n", "256", "-f", str(logs), "--env-kwargs", TINY_ENV_KWARGS,
                      "--n-envs", "1", *TINY_HYPERPARAMS, "--eval-freq", "128", "--eval-episodes", "2",
                      "--save-freq", "128", "--seed", "1", "--verbose", "0")
    assert proc.returncode == 0, proc.stderr[-3000:]
    run = logs / "ppo" / f"{ENV_ID}_1"
    assert run.is_dir(), sorted(p.name for p in (logs / "ppo").iterdir())
    return run
