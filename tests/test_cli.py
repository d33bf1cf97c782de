"""The ``habc-gym`` command as a user runs it: exit codes, one-line errors, the result file."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from habc_gym.cli import main

REPO = Path(__file__).resolve().parents[1]


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "habc_gym", *args], capture_output=True, text=True, cwd=REPO,
                          timeout=600)


@pytest.fixture
def gap_map(tmp_path: Path) -> Path:
    occ = np.zeros((60, 60), dtype=bool)
    occ[:, 30] = True
    occ[26:34, 30] = False
    path = tmp_path / "gap.npy"
    np.save(path, occ)
    return path


@pytest.mark.slow
def test_plan_writes_result_and_figure(tmp_path: Path, gap_map: Path, checker: ModuleType) -> None:
    out, fig = tmp_path / "r.json", tmp_path / "p.png"
    proc = run_cli("plan", str(gap_map), "--start", "5", "5", "--goal", "55", "50", "--generations", "30",
                   "--seed", "3", "--out", str(out), "--figure", str(fig))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    for key in ("start", "goal", "path", "objective", "length", "mindis", "safety", "smoothness", "vertices",
                "feasible", "generations", "evaluations", "seconds", "seed", "history"):
        assert key in data, key
    assert data["feasible"] is True and data["generations"] == 30 and data["seed"] == 3
    assert data["path"][0] == [5.0, 5.0] and data["path"][-1] == [55.0, 50.0]
    assert len(data["history"]) == 31 and all("evaluations" in h and "seconds" in h for h in data["history"])
    assert fig.stat().st_size > 1000 and fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = checker.check(checker.load_grid(gap_map), data)
    assert report["ok"], report["problems"]


def test_same_seed_same_json(tmp_path: Path, gap_map: Path) -> None:
    outs = []
    for name in ("a.json", "b.json"):
        out = tmp_path / name
        assert main(["plan", str(gap_map), "--start", "5", "5", "--goal", "55", "50", "--generations", "20",
                     "--seed", "7", "--out", str(out), "--quiet"]) == 0
        data = json.loads(out.read_text())
        outs.append((data["path"], data["objective"], [h["objective"] for h in data["history"]]))
    assert outs[0] == outs[1]


@pytest.mark.parametrize(("args", "needle"), [
    (["plan", "missing.png", "--start", "1", "1", "--goal", "2", "2"], "missing.png"),
    (["plan", "{gap}", "--start", "500", "5", "--goal", "55", "50"], "off the map"),
    (["plan", "{gap}", "--start", "30", "5", "--goal", "55", "50"], "inside an obstacle"),
    (["plan", "{gap}", "--start", "5", "5", "--goal", "55", "50", "--generations", "0"], "--generations"),
    (["plan", "{gap}", "--start", "5", "5", "--goal", "55", "50", "--set", "pop_sise=3"], "pop_sise"),
    (["plan", "{gap}", "--start", "5", "5", "--goal", "55", "50", "--set", "p_c=2"], "p_c"),
    (["plan", "--instance", "Z_ZZ"], "Z_ZZ"),
    (["plan", "{gap}", "--start", "5", "5"], "--goal"),
    (["plan", "{gap}", "--start", "5", "5", "--goal", "55", "50", "--seconds", "1", "--generations", "3"],
     "not allowed"),
    (["plan", "{gap}", "--start", "5", "5", "--goal", "55", "50", "--out", "/nonexistent/dir/r.json"], "/nonexistent"),
])
def test_bad_input_is_one_line_exit_2(args: list[str], needle: str, gap_map: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    args = [a.replace("{gap}", str(gap_map)) for a in args]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert needle in err


def test_unreachable_goal_exit_3(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    occ = np.zeros((40, 40), dtype=bool)
    occ[:, 20] = True
    path = tmp_path / "wall.npy"
    np.save(path, occ)
    out = tmp_path / "r.json"
    assert main(["plan", str(path), "--start", "5", "5", "--goal", "35", "35", "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert err.startswith("no feasible path: ") and err.count("\n") == 1
    data = json.loads(out.read_text())
    assert data["feasible"] is False and data["path"] is None


@pytest.mark.slow
def test_console_entry_point_runs_without_traceback(tmp_path: Path) -> None:
    proc = run_cli("plan", str(tmp_path / "nope.map"), "--start", "1", "1", "--goal", "2", "2")
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1


def test_plan_takes_start_and_goal_from_a_moving_ai_scenario(tmp_path: Path) -> None:
    rows = ["." * 40] * 40
    (tmp_path / "room.map").write_text("type octile\nheight 40\nwidth 40\nmap\n" + "\n".join(rows) + "\n")
    (tmp_path / "room.map.scen").write_text("version 1\n0\troom.map\t40\t40\t3\t4\t30\t33\t40.0\n"
                                            "0\troom.map\t40\t40\t35\t5\t6\t36\t41.0\n")
    out = tmp_path / "r.json"
    assert main(["plan", str(tmp_path / "room.map"), "--scen", str(tmp_path / "room.map.scen"), "--scen-index", "1",
                 "--generations", "3", "--out", str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert data["start"] == [35.0, 5.0] and data["goal"] == [6.0, 36.0]
    assert main(["plan", str(tmp_path / "room.map"), "--scen", str(tmp_path / "room.map.scen"),
                 "--scen-index", "2", "--quiet"]) == 2
    (tmp_path / "other.map").write_text((tmp_path / "room.map").read_text())
    assert main(["plan", str(tmp_path / "other.map"), "--scen", str(tmp_path / "room.map.scen"), "--quiet"]) == 2
    assert main(["plan", str(tmp_path / "room.map"), "--scen", str(tmp_path / "room.map.scen"),
                 "--start", "1", "1", "--quiet"]) == 2
