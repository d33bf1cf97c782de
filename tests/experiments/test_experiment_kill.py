"""A real kill: SIGKILL the ``habc-gym experiment`` process mid-run, rerun the same command, and
get exactly the runs of an uninterrupted experiment (generation budget: bit for bit)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from exp_helpers import by_key, deterministic, make_maps, write_config

from habc_gym.experiments import load_config, run_experiment


@pytest.fixture
def maps(tmp_path: Path) -> Path:
    return make_maps(tmp_path)


REPO = Path(__file__).resolve().parents[2]


def command(config: Path, out: Path) -> list[str]:
    return [sys.executable, "-m", "habc_gym", "experiment", str(config), "--out", str(out), "--workers", "1"]


def stored(path: Path) -> int:
    return path.read_bytes().count(b"\n") if path.exists() else 0


@pytest.mark.slow
def test_sigkill_mid_run_then_resume(tmp_path: Path, maps: Path) -> None:
    config_path = write_config(tmp_path, seeds=6, budget={"generations": 8})
    config = load_config(config_path)
    out = tmp_path / "killed"
    runs = out / "runs.jsonl"
    log = open(tmp_path / "stderr.txt", "wb")  # a file, not a pipe: the progress bar never blocks
    proc = subprocess.Popen(command(config_path, out), cwd=REPO, stdout=subprocess.DEVNULL, stderr=log,
                            start_new_session=True)
    deadline = time.monotonic() + 600
    try:
        while stored(runs) < 1 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        if proc.poll() is not None:
            pytest.fail(f"the experiment ended before it was killed: {(tmp_path / 'stderr.txt').read_text()[-2000:]}")
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
        log.close()
    assert proc.returncode == -signal.SIGKILL  # it was killed, it did not finish
    before = stored(runs)
    assert 1 <= before < len(config.runs)

    resumed = subprocess.run(command(config_path, out), cwd=REPO, capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{len(config.runs) - before} new" in resumed.stdout
    records = [json.loads(line) for line in runs.read_text().splitlines()]
    assert len(records) == len(config.runs) == len(by_key(records))  # nothing lost, nothing twice

    run_experiment(config, tmp_path / "whole", workers=1, progress=False)
    whole = [json.loads(line) for line in (tmp_path / "whole" / "runs.jsonl").read_text().splitlines()]
    assert {k: deterministic(v) for k, v in by_key(records).items()} == {
        k: deterministic(v) for k, v in by_key(whole).items()}
