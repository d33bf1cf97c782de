"""The runner in this process: records, resuming, torn lines, changed configs, runs without a path."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from exp_helpers import by_key, deterministic, make_maps, write_config

from habc_gym.cli import main
from habc_gym.errors import InputError
from habc_gym.experiments import load_config, read_runs, run_experiment
from habc_gym.experiments.config import config_digest
from habc_gym.experiments.runner import compact_history
from habc_gym.experiments.store import RunStore


@pytest.fixture
def maps(tmp_path: Path) -> Path:
    return make_maps(tmp_path)


FIELDS = ("algorithm", "instance", "seed", "objective", "feasible", "length", "mindis", "smoothness", "path",
          "history", "seconds", "wall_seconds", "cpu_seconds", "evaluations", "config_sha256", "versions")


def lines(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_every_run_stored_once_with_its_fields(tmp_path: Path, maps: Path) -> None:
    config = load_config(write_config(tmp_path))
    summary = run_experiment(config, tmp_path / "out", workers=1, progress=False)
    assert (summary.total, summary.new, summary.stored_before) == (8, 8, 0)
    records = lines(tmp_path / "out" / "runs.jsonl")
    assert sorted(by_key(records)) == sorted(config.runs)
    for r in records:
        assert all(k in r for k in FIELDS)
        assert r["feasible"] and r["reason"] is None
        assert "config" not in r and r["config_sha256"] == config_digest(config.resolved())
        assert 0 < r["cpu_seconds"] and r["seconds"] <= r["wall_seconds"]
        assert r["versions"]["habc-gym"] and r["versions"]["numpy"]
        h = r["history"]
        search_best = r["polish"]["objective_before"] if r["polish"] else r["objective"]
        assert h["objective"][-1] == pytest.approx(search_best, rel=1e-9)
        assert h["evaluations"][-1] == r["evaluations"] and h["objective"] == sorted(h["objective"], reverse=True)
        assert r["path"][0] == list(config.instance(r["instance"]).start)
    # the same command again: nothing new, nothing duplicated
    again = run_experiment(config, tmp_path / "out", workers=1, progress=False)
    assert (again.new, again.stored_before) == (0, 8)
    assert len(lines(tmp_path / "out" / "runs.jsonl")) == 8


def test_resume_after_torn_line_loses_and_duplicates_nothing(tmp_path: Path, maps: Path) -> None:
    config = load_config(write_config(tmp_path))
    full = tmp_path / "full"
    run_experiment(config, full, workers=1, progress=False)
    part = tmp_path / "part"
    part.mkdir()
    (part / "config.json").write_text((full / "config.json").read_text())
    text = (full / "runs.jsonl").read_text().splitlines(keepends=True)
    (part / "runs.jsonl").write_text("".join(text[:3]) + text[3][: len(text[3]) // 2])  # killed mid-write
    summary = run_experiment(config, part, workers=1, progress=False)
    assert (summary.stored_before, summary.new) == (3, 5)
    resumed = lines(part / "runs.jsonl")
    assert len(resumed) == 8
    assert {k: deterministic(v) for k, v in by_key(resumed).items()} == {
        k: deterministic(v) for k, v in by_key(lines(full / "runs.jsonl")).items()}


def test_changed_config_under_an_existing_dir_is_one_line(tmp_path: Path, maps: Path,
                                                          capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "out"
    run_experiment(load_config(write_config(tmp_path, seeds=1)), out, workers=1, progress=False)
    before = (out / "runs.jsonl").read_bytes()
    assert main(["experiment", str(write_config(tmp_path, seeds=2)), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "another config" in err and "seeds" in err
    assert (out / "runs.jsonl").read_bytes() == before


def test_run_without_a_path_is_recorded_with_its_reason(tmp_path: Path, maps: Path) -> None:
    path = write_config(tmp_path, instances=[{"name": "boxed", "map": "maps/box.npy", "start": [5, 5],
                                              "goal": [45, 45]}], algorithms=["HABC-GA"])
    run_experiment(load_config(path), tmp_path / "out", workers=1, progress=False)
    records = read_runs(tmp_path / "out" / "runs.jsonl")
    assert len(records) == 2
    for r in records:
        assert r["feasible"] is False and r["objective"] is None and r["path"] is None
        assert "unreachable" in r["reason"]


def test_a_second_runner_on_the_same_dir_is_refused(tmp_path: Path, maps: Path) -> None:
    config = load_config(write_config(tmp_path))
    with RunStore.open(tmp_path / "out", config.resolved()):
        with pytest.raises(InputError, match="another habc-gym experiment"):
            RunStore.open(tmp_path / "out", config.resolved())


def test_bad_input_during_a_run_stops_with_one_line(tmp_path: Path, maps: Path,
                                                   capsys: pytest.CaptureFixture) -> None:
    # a policy file that is not a model: only the run can tell
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"not a zip")
    path = write_config(tmp_path, algorithms=[f"HABC-GA+policy:{bad}"], budget={"evaluations": 50}, seeds=1)
    assert main(["experiment", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.zip" in err and "not a Stable-Baselines3 model zip" in err
    assert read_runs(tmp_path / "out" / "runs.jsonl") == []


@pytest.mark.slow
def test_process_pool_gives_the_results_of_one_worker(tmp_path: Path, maps: Path) -> None:
    config = load_config(write_config(tmp_path))
    run_experiment(config, tmp_path / "one", workers=1, progress=False)
    run_experiment(config, tmp_path / "two", workers=2, progress=False)
    one, two = by_key(lines(tmp_path / "one" / "runs.jsonl")), by_key(lines(tmp_path / "two" / "runs.jsonl"))
    assert {r["workers"] for r in two.values()} == {2}
    assert {k: deterministic(v) for k, v in one.items()} == {k: deterministic(v) for k, v in two.items()}


@pytest.fixture
def local_ray():
    """A Ray instance in this process (two CPUs), shut down after the test."""
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        yield ray
    finally:
        ray.shutdown()


@pytest.mark.slow
def test_ray_backend_on_a_local_ray_instance(tmp_path: Path, maps: Path, local_ray) -> None:
    config = load_config(write_config(tmp_path, seeds=1))
    run_experiment(config, tmp_path / "one", workers=1, progress=False)
    run_experiment(config, tmp_path / "ray", backend="ray", progress=False)
    one, on_ray = by_key(lines(tmp_path / "one" / "runs.jsonl")), by_key(lines(tmp_path / "ray" / "runs.jsonl"))
    assert {r["backend"] for r in on_ray.values()} == {"ray"}
    assert {k: deterministic(v) for k, v in one.items()} == {k: deterministic(v) for k, v in on_ray.items()}


@pytest.mark.slow
def test_an_evaluation_budget_gives_the_same_runs_csv_locally_and_on_ray(tmp_path: Path, maps: Path,
                                                                          local_ray) -> None:
    """The protocol's path: HABC-GA, a peer and RRT* under an evaluation budget, run on one local
    worker and on Ray, reported: the same runs.csv but for the clocks' columns."""
    import csv

    from habc_gym.experiments.report import write_report

    config = load_config(write_config(tmp_path, algorithms=["HABC-GA", "PSO-SA", "RRT*"],
                                      budget={"evaluations": 600}))
    tables = []
    for backend in ("local", "ray"):
        run_experiment(config, tmp_path / backend, backend=backend, workers=1 if backend == "local" else None,
                       progress=False)
        write_report(tmp_path / backend, tmp_path / f"{backend}-report", figures=False)
        with open(tmp_path / f"{backend}-report" / "runs.csv", newline="") as fh:
            rows = list(csv.DictReader(fh))
        tables.append([{k: v for k, v in row.items() if k not in ("seconds", "cpu_seconds")} for row in rows])
    assert len(tables[0]) == len(config.runs) == 12 and all(row["feasible"] == "True" for row in tables[0])
    assert tables[0] == tables[1]


def test_wall_clock_runs_load_the_kernels_once_before_their_clock(tmp_path: Path, maps: Path,
                                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    import habc_gym.api
    from habc_gym.experiments import runner

    calls = []
    monkeypatch.setattr(habc_gym.api, "warm_up", lambda: calls.append(1))
    monkeypatch.setattr(runner, "_WARM", False)
    config = load_config(write_config(tmp_path, algorithms=["HABC-GA"], seeds=1, budget={"generations": 2}))
    run_experiment(config, tmp_path / "gens", workers=1, progress=False)
    assert calls == []  # a deterministic budget never needs it
    config = load_config(write_config(tmp_path, algorithms=["HABC-GA"], seeds=2, budget={"seconds": 0.3}))
    run_experiment(config, tmp_path / "secs", workers=1, progress=False)
    assert calls == [1] and len(read_runs(tmp_path / "secs" / "runs.jsonl")) == 4


def test_seed_order_runs_seed_by_seed_with_the_same_results(tmp_path: Path, maps: Path) -> None:
    config = load_config(write_config(tmp_path))
    run_experiment(config, tmp_path / "config", workers=1, progress=False)
    run_experiment(config, tmp_path / "seed", workers=1, progress=False, order="seed")
    by_config, by_seed = lines(tmp_path / "config" / "runs.jsonl"), lines(tmp_path / "seed" / "runs.jsonl")
    assert [r["seed"] for r in by_seed] == sorted(r["seed"] for r in by_config)  # all of seed 0 first
    assert [r["seed"] for r in by_config] != [r["seed"] for r in by_seed]
    assert {k: deterministic(v) for k, v in by_key(by_config).items()} == {
        k: deterministic(v) for k, v in by_key(by_seed).items()}
    with pytest.raises(InputError, match="order"):
        run_experiment(config, tmp_path / "bad", workers=1, progress=False, order="random")


def test_compact_history_keeps_the_curve_to_its_step() -> None:
    values = [10.0, 9.0, 9.0, 8.99999, 8.9999, 8.5, 8.5, 8.49999999]
    history = [{"generation": g, "evaluations": 10 * g, "checks": 0, "seconds": 0.0123456 * g, "objective": v}
               for g, v in enumerate(values)]
    thin = compact_history(history, step=1e-5)
    assert thin["seconds"] == [round(0.0123456 * g, 4) for g in (0, 1, 4, 5, 7)]  # the clock to 0.1 ms
    # first, the falls of at least 1e-5 relative, the last: 8.99999 (-1.1e-6) is dropped, 8.9999 kept
    assert thin["objective"] == [10.0, 9.0, 8.9999, 8.5, 8.49999999]
    assert thin["generation"] == [0, 1, 4, 5, 7]
    assert compact_history(history, step=0)["objective"] == [10.0, 9.0, 8.99999, 8.9999, 8.5, 8.49999999]
    # between kept entries the best f never sits more than the step below the curve drawn
    for g, v in enumerate(values):
        drawn = thin["objective"][max(i for i, k in enumerate(thin["generation"]) if k <= g)]
        assert v <= drawn and drawn - v <= 1e-5 * drawn
