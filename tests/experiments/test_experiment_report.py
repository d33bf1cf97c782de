"""The report on a small hand-made runs.jsonl: RPI, ANOVA, Tukey and gaps against values computed
by hand from the definitions (Eq. 12; one-way ANOVA's sums of squares; Tukey's studentized range)."""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

import numpy as np
import pytest
from exp_helpers import make_maps, write_config
from scipy import stats

from habc_gym.bound import lower_bound
from habc_gym.budget import SEARCH_SHARE
from habc_gym.cli import main
from habc_gym.experiments import RunStore, load_config
from habc_gym.experiments.config import load_grid
from habc_gym.experiments.report import curve
from habc_gym.problem import Problem


@pytest.fixture
def maps(tmp_path: Path) -> Path:
    return make_maps(tmp_path)


ALGOS = ["A", "B", "C"]
#: f of seeds 0, 1, 2 (None: no path found).
VALUES = {
    "wall_low": {"A": [2.0, 2.2, 2.4], "B": [2.5, 2.6, 2.7], "C": [3.0, 3.3, 3.6]},
    "wall_high": {"A": [4.0, 4.0, 4.4], "B": [3.9, 4.0, 4.1], "C": [None, 5.0, 5.2]},
}


def record(config, inst: str, alg: str, seed: int, f: float | None) -> dict:
    spec = config.instance(inst)
    path = [list(spec.start), [30.0, 52.0], list(spec.goal)]
    base = {"instance": inst, "algorithm": alg, "seed": seed, "feasible": f is not None, "objective": f,
            "length": None if f is None else 100.0, "mindis": None if f is None else 2.0,
            "smoothness": None if f is None else 0.5, "vertices": 3 if f else 0, "path": path if f else None,
            "reason": None if f else "no path", "seconds": 1.0, "evaluations": 100, "generations": 10, "checks": 123,
            "workers": 2, "backend": "local", "versions": {"habc-gym": "0"}, "config": config.resolved(),
            "history": {"generation": [0, 5, 10], "evaluations": [20, 60, 100], "seconds": [0.1, 0.5, 1.0],
                        "objective": [] if f is None else [f + 1.0, f + 0.5, f]}}
    return base


@pytest.fixture
def run_dir(tmp_path: Path, maps: Path):
    # the config check validates names through the registry; the fixture's runs name A, B, C
    config = load_config(write_config(tmp_path, budget={"seconds": 1}, seeds=3))
    config = type(config)(config.instances, tuple(ALGOS), config.seeds, config.budget, config.min_clearance,
                          "fixture note")
    folder = tmp_path / "runs"
    with RunStore.open(folder, config.resolved()) as store:
        for inst, by_alg in VALUES.items():
            for alg, values in by_alg.items():
                for seed, f in enumerate(values):
                    store.append(record(config, inst, alg, seed, f))
    return config, folder


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_rpi_anova_tukey_and_gaps_match_hand_computation(run_dir, tmp_path: Path) -> None:
    config, folder = run_dir
    out = tmp_path / "report"
    assert main(["report", str(folder), "--out", str(out), "--no-figures"]) == 0
    summary = {(r["instance"], r["algorithm"]): r for r in read_csv(out / "summary.csv")}

    # Eq. 12 against the best mean: wall_low means 2.2, 2.6, 3.3; wall_high 4.1333, 4.0, 5.1 (C: 2 of 3 runs)
    hand_rpi = {("wall_low", "A"): 0.0, ("wall_low", "B"): 100 * 0.4 / 2.2, ("wall_low", "C"): 100 * 1.1 / 2.2,
                ("wall_high", "A"): 100 * (12.4 / 3 - 4.0) / 4.0, ("wall_high", "B"): 0.0,
                ("wall_high", "C"): 100 * 1.1 / 4.0}
    for key, value in hand_rpi.items():
        assert float(summary[key]["rpi"]) == pytest.approx(value, abs=1e-9)
    assert summary["wall_high", "C"]["with_path"] == "2" and summary["wall_high", "C"]["runs"] == "3"
    assert float(summary["wall_high", "C"]["min_f"]) == 5.0
    assert float(summary["wall_low", "C"]["std_f"]) == pytest.approx(0.3)

    # ANOVA on wall_low: grand mean 2.7; SSB = 3 (0.5^2 + 0.1^2 + 0.6^2) = 1.86; SSW = 0.08 + 0.02 + 0.18 = 0.28
    anova = {r["instance"]: r for r in read_csv(out / "anova.csv")}
    f_hand = (1.86 / 2) / (0.28 / 6)
    assert float(anova["wall_low"]["F"]) == pytest.approx(f_hand, rel=1e-9)
    assert float(anova["wall_low"]["p"]) == pytest.approx(stats.f.sf(f_hand, 2, 6), rel=1e-9)
    assert anova["wall_high"]["df_within"] == str(8 - 3)  # C's run without a path is left out

    # Tukey A - B on wall_low: q = |diff| / sqrt(MSE / n), MSE = SSW / (N - k), n = 3 per group
    tukey = {(r["instance"], r["a"], r["b"]): r for r in read_csv(out / "tukey.csv")}
    row = tukey["wall_low", "A", "B"]
    assert float(row["diff"]) == pytest.approx(-0.4)
    q = 0.4 / math.sqrt((0.28 / 6) / 3)
    assert float(row["p"]) == pytest.approx(stats.studentized_range.sf(q, 3, 6), rel=1e-6)
    half = stats.studentized_range.ppf(0.95, 3, 6) * math.sqrt((0.28 / 6) / 3)
    assert float(row["low"]) == pytest.approx(-0.4 - half, rel=1e-6)

    # the pooled row: every run's RPI against its instance's best mean
    pooled = [100 * (f - 2.2) / 2.2 for f in (2.0, 2.2, 2.4)] + [100 * (f - 4.0) / 4.0 for f in (4.0, 4.0, 4.4)]
    runs = [r for r in read_csv(out / "runs.csv") if r["algorithm"] == "A"]
    assert sorted(float(r["rpi"]) for r in runs) == pytest.approx(sorted(pooled))
    for column in ("instance", "algorithm", "seed", "feasible", "objective", "generations", "evaluations", "checks",
                   "seconds"):
        assert column in runs[0]
    assert {r["checks"] for r in runs} == {"123"}  # the records' own count

    # gap to the lower bound
    spec = config.instance("wall_low")
    lb = lower_bound(Problem(load_grid(spec), spec.start, spec.goal)).objective
    assert float(summary["wall_low", "A"]["bound"]) == pytest.approx(lb)
    assert float(summary["wall_low", "A"]["gap_min_pct"]) == pytest.approx(100 * (2.0 - lb) / lb)

    md = (out / "report.md").read_text()
    assert "fixture note" in md and "Timings are noisy" in md  # seconds budget, 2 workers
    low = next(line for line in md.splitlines() if line.startswith("| wall_low | 2.0000"))
    assert low.split(" | ")[1:3] == ["2.0000†", "**2.2000**"]  # best min and best mean marked
    high = next(line for line in md.splitlines() if line.startswith("| wall_high | 4.0000"))
    assert "5.0000 (2/3)" in high
    means = [line for line in md.splitlines() if line.startswith("| Means |")][1]
    rpi_means = [(hand_rpi["wall_low", a] + hand_rpi["wall_high", a]) / 2 for a in ALGOS]
    marked = [f"**{v:.2f}**" if v == min(rpi_means) else f"{v:.2f}" for v in rpi_means]
    assert means.rstrip(" |").split(" | ")[-3:] == marked


def test_figures_are_written(run_dir, tmp_path: Path) -> None:
    _, folder = run_dir
    out = tmp_path / "report"
    assert main(["report", str(folder), "--out", str(out)]) == 0
    pngs = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.png"))
    assert pngs == ["anova.png", "convergence.png", "convergence/wall_high.png", "convergence/wall_low.png"] + sorted(
        f"paths/{i}__{a}.png" for i in VALUES for a in ALGOS) + ["tukey.png"]
    assert all((out / p).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)


def test_constant_groups_give_no_statistics_instead_of_nan(tmp_path: Path, maps: Path) -> None:
    from habc_gym.experiments.report import anova, tukey

    same = {"A": np.array([2.0, 2.0]), "B": np.array([3.0, 3.0])}
    res = anova(same)
    assert res["F"] is None and "variance" in res["reason"] and tukey(same) == []
    assert anova({"A": np.array([1.0, 2.0])})["F"] is None


def test_curve_is_the_best_so_far_step_function() -> None:
    grid = np.array([0.0, 1.0, 1.5, 2.0, 9.0])
    got = curve([1.0, 2.0], [5.0, 4.0], grid)
    assert np.isnan(got[0]) and got[1:].tolist() == [5.0, 5.0, 4.0, 4.0]


def test_report_of_an_empty_or_missing_dir_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["report", str(tmp_path / "nothing"), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a run directory" in err


def test_a_checks_budget_is_stored_and_reported_against_checks(tmp_path) -> None:
    from habc_gym.experiments.report import load_experiment, write_report
    from habc_gym.experiments.runner import run_experiment

    make_maps(tmp_path)
    config = load_config(write_config(tmp_path, algorithms=["HABC-GA:fast"], seeds=1, budget={"checks": 4_000_000}))
    run_experiment(config, tmp_path / "run", workers=1, progress=False)
    _, records = load_experiment(tmp_path / "run")
    assert len(records) == 2
    for record in records:
        checks = record["history"]["checks"]
        # the search stops at its share of the budget, the polish spends the rest
        assert checks == sorted(checks) and checks[-2 if len(checks) > 1 else -1] < SEARCH_SHARE * 4_000_000
        assert SEARCH_SHARE * 4_000_000 <= record["checks"] <= 4_000_000 + max(np.diff(checks), default=0)
    write_report(tmp_path / "run", tmp_path / "report", figures=True)
    assert "against checks" in (tmp_path / "report" / "report.md").read_text()


def _split_dir(tmp_path: Path, config, name: str, algorithms: list[str], values: dict, seeds=None) -> Path:
    """A run directory of ``algorithms`` only, their runs from ``values`` (instance -> alg -> f list)."""
    part = type(config)(config.instances, tuple(algorithms), config.seeds if seeds is None else seeds, config.budget,
                        config.min_clearance, f"{name} note")
    folder = tmp_path / name
    with RunStore.open(folder, part.resolved()) as store:
        for inst, by_alg in values.items():
            for alg in algorithms:
                for seed, f in enumerate(by_alg[alg][:len(part.seeds)]):
                    store.append(record(part, inst, alg, seed, f))
    return folder


def test_several_run_directories_report_as_one(run_dir, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    config, whole = run_dir
    peers = _split_dir(tmp_path, config, "peers", ["A", "B"], VALUES)
    shifted = {i: {**v, "A": [f + 10.0 if f is not None else None for f in v["A"]]} for i, v in VALUES.items()}
    extra = _split_dir(tmp_path, config, "extra", ["C", "A"], shifted)  # its A is ignored: peers holds A
    assert main(["report", str(whole), "--out", str(tmp_path / "one"), "--no-figures"]) == 0
    assert main(["report", str(peers), str(extra), "--out", str(tmp_path / "two"), "--no-figures"]) == 0
    for name in ("summary.csv", "runs.csv", "paired.csv", "anova.csv"):
        assert read_csv(tmp_path / "one" / name) == read_csv(tmp_path / "two" / name), name
    md = (tmp_path / "two" / "report.md").read_text()
    assert "peers note" in md and "extra note" in md

    # --algorithms picks and orders the columns; the first is the paired reference
    assert main(["report", str(peers), str(extra), "--out", str(tmp_path / "cb"), "--no-figures",
                 "--algorithms", "C,B"]) == 0
    rows = read_csv(tmp_path / "cb" / "summary.csv")
    assert [r["algorithm"] for r in rows[:2]] == ["C", "B"] and {r["algorithm"] for r in rows} == {"C", "B"}
    assert {(r["a"], r["b"]) for r in read_csv(tmp_path / "cb" / "paired.csv")} == {("C", "B")}
    capsys.readouterr()

    # directories that do not fit together, or a name none holds: one line each
    fewer = _split_dir(tmp_path, config, "fewer", ["C"], VALUES, seeds=(0, 1))
    for argv, words in ((["report", str(peers), str(fewer)], "seeds differ"),
                        (["report", str(peers), "--algorithms", "A,Z"], "expected distinct names")):
        assert main(argv + ["--out", str(tmp_path / "bad"), "--no-figures"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and words in err, err


def test_path_figures_only_on_the_instances_asked(run_dir, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    _, folder = run_dir
    out = tmp_path / "report"
    assert main(["report", str(folder), "--out", str(out), "--path-instances", "wall_high"]) == 0
    drawn = sorted(p.name for p in (out / "paths").iterdir())
    assert drawn and all(name.startswith("wall_high__") for name in drawn)
    assert sorted(p.name for p in (out / "convergence").iterdir()) == ["wall_high.png", "wall_low.png"]
    assert main(["report", str(folder), "--out", str(out), "--path-instances", "nowhere"]) == 2
    assert "path instance 'nowhere'" in capsys.readouterr().err


def test_report_refuses_a_run_stored_twice(run_dir, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """A runs.jsonl whose line was copied ("13 of 12 runs", the copy in every mean): refused with one
    line naming the file and the run, as ``habc-gym experiment`` refuses the same directory."""
    _, folder = run_dir
    runs = folder / "runs.jsonl"
    lines = runs.read_text().splitlines(keepends=True)
    runs.write_text("".join(lines) + lines[3])
    assert main(["report", str(folder), "--out", str(tmp_path / "rep"), "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "stored twice" in err and str(runs) in err
    assert not (tmp_path / "rep" / "report.md").exists()


def test_a_runs_file_replaced_under_a_running_store_gets_the_next_runs(tmp_path: Path, maps: Path) -> None:
    """A checkout or a copy put back replaces runs.jsonl while an experiment runs: the runs stored
    after it land in the file at the path, not in the unlinked one."""
    from habc_gym.experiments.store import read_runs

    config = load_config(write_config(tmp_path, budget={"seconds": 1}, seeds=3))
    config = type(config)(config.instances, tuple(ALGOS), config.seeds, config.budget, config.min_clearance, "x")
    folder = tmp_path / "runs"
    inst = next(iter(VALUES))
    with RunStore.open(folder, config.resolved()) as store:
        store.append(record(config, inst, ALGOS[0], 0, 5.0))
        copy = folder / "copy.jsonl"
        copy.write_bytes((folder / "runs.jsonl").read_bytes())
        os.replace(copy, folder / "runs.jsonl")
        store.append(record(config, inst, ALGOS[0], 1, 6.0))
    stored = read_runs(folder / "runs.jsonl")
    assert [(r["seed"], r["objective"]) for r in stored] == [(0, 5.0), (1, 6.0)]
