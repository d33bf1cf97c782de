"""``agents/headroom.py``: the rows' runs, the paired table against global tuned, resuming."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from habc_gym.config import preset
from habc_gym.errors import InputError
from habc_gym.rl import headroom


def test_problem_kinds() -> None:
    assert headroom.instance_kind("A_MD") == "irregular"
    assert headroom.instance_kind("E_HA") == "slam", "the laser maps count as the generator's slam kind"
    assert headroom.instance_kind({"name": "gen-maze-512-900004"}) == "maze"
    with pytest.raises(InputError, match="kind"):
        headroom.instance_kind({"name": "gen-cave-512-1"})


def test_schedule_values_become_phases() -> None:
    values = {"p_c@0": 0.3, "stag_max@0": 9, "p_c@1": 0.7, "stag_max@1": 4, "b1": 0.4}
    assert headroom.schedule_phases(values) == {"bounds": [0.4], "phases": [{"p_c": 0.3, "stag_max": 9},
                                                                            {"p_c": 0.7, "stag_max": 4}]}


def test_the_table_pairs_every_row_with_tuned() -> None:
    records = []
    for seed, (ft, fa) in enumerate([(2.0, 1.0), (4.0, 4.0), (3.0, None), (1.0, 2.0)]):
        records += [{"budget": "b", "row": "tuned", "problem": "A_MD", "seed": seed, "f": ft},
                    {"budget": "b", "row": "paper", "problem": "A_MD", "seed": seed, "f": fa}]
    rows = {r["row"]: r for r in headroom.table(records, ["A_MD"], ["paper", "tuned"])}
    paper = rows["paper"]
    assert (paper["runs"], paper["no_path"], paper["pairs"]) == (4, 1, 3), "a run without a path leaves its pair out"
    assert (paper["a_better"], paper["ties"], paper["b_better"]) == (1, 1, 1)
    assert math.isclose(paper["ratio"], (0.5 * 1.0 * 2.0) ** (1 / 3))
    assert rows["tuned"]["ratio"] == 1.0 and rows["tuned"]["set"] == "test split"
    text = headroom.markdown(list(rows.values()))
    assert "| paper | 1.000 |" in text and "1 / 1" in text


def test_a_small_table_end_to_end_and_resumed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    import habc_gym.envs.splits as splits

    split = splits.get_split
    monkeypatch.setattr(splits, "get_split", lambda name: split(name)[:1])  # one instance of each split
    monkeypatch.setattr(headroom, "BUDGET", 300_000)
    monkeypatch.setattr(headroom, "STUDY_MAPS", 1)
    argv = ["--out", str(tmp_path), "--workers", "1", "--seeds", "2", "--seeds-10x", "1", "--generated", "1",
            "--instance-trials", "2", "--schedule-trials", "2", "--rows", "per-instance", "schedule", "learned"]
    assert headroom.main(argv) == 0
    first = capsys.readouterr()
    runs = [json.loads(line) for line in (tmp_path / "runs.jsonl").read_text().splitlines()]
    # rows tuned (always, the reference), per-instance, schedule, learned; 2 problems; 2 + 1 seeds
    assert len(runs) == 4 * 2 * 3
    assert {r["row"] for r in runs} == {"tuned", "per-instance", "schedule", "learned"}
    inst = json.loads((tmp_path / "instance" / "A_VA" / "settings.json").read_text())
    assert inst["settings"] == json.loads(json.dumps(preset("tuned").replace(**inst["changes"]).to_dict()))
    sched = json.loads((tmp_path / "schedule" / "settings.json").read_text())
    assert len(sched["policy"]["phases"]) == headroom.PHASES and len(sched["policy"]["bounds"]) == headroom.PHASES - 1
    table = json.loads((tmp_path / "table.json").read_text())
    assert {(r["set"], r["budget"]) for r in table} == {(s, b) for s in ("test split", "unseen generated maps")
                                                         for b in ("checks=300,000", "checks=3,000,000 (10x)")}
    assert all(r["ratio"] == 1.0 for r in table if r["row"] == "tuned")
    assert headroom.main(argv) == 0, "the same command on the same folder resumes"
    again = capsys.readouterr()
    assert "0 to run" in again.err and again.out == first.out
    assert len((tmp_path / "runs.jsonl").read_text().splitlines()) == len(runs)


def test_bad_rows_are_one_line() -> None:
    with pytest.raises(InputError, match="--rows 'oracle'"):
        headroom._main(["--rows", "oracle"])
