"""Run an experiment: every instance x algorithm x seed once, each finished run stored at once.

:func:`run_experiment` opens the run directory (:class:`~habc_gym.experiments.store.RunStore`),
skips the runs already stored, and runs the rest in config order (``order="config"``: instance by
instance) or seed by seed (``order="seed"``: every instance and algorithm under seed 0, then seed 1
..., so that an experiment stopped early holds the same seeds for every cell), on one process
(``workers=1``: the paper's setting), a local process pool (``workers=N``, default all cores) or
an existing Ray cluster (``backend="ray"``). Only the main process writes, so the store sees whole
records one at a time whatever the backend.

Each run builds its own :class:`~habc_gym.problem.Problem` and calls
:func:`habc_gym.algorithms.run_algorithm` with the config's budget and the run's seed, so with a
generation or evaluation budget a run's result does not depend on the backend, the number of
workers or which runs came before it. A run that finds no path (``NoFeasiblePath``) is stored with
``feasible: false`` and its ``reason``. Any other bad-input error (say a ``HABC-GA+policy`` name
under a seconds budget) stops the experiment with one line; the runs stored so far stay.

Record fields: ``instance algorithm seed feasible reason objective length mindis safety
smoothness vertices path generations evaluations checks seconds init_seconds wall_seconds cpu_seconds
history counters settings polish budget config_sha256 versions backend workers host finished``.
``seconds`` is the algorithm's own clock (the budget's), ``wall_seconds`` the whole run with the
problem set-up, ``cpu_seconds`` the CPU time (:func:`time.process_time`) of that same span: what
the run cost whatever else the machine ran. ``config_sha256`` names the experiment (the digest of
its fingerprint; the config itself is ``config.json``, once per directory). ``history`` is
column-wise (``generation``, ``evaluations``, ``checks``, ``seconds``, ``objective`` lists) and keeps
the first entry, the last one and every entry where the best ``f`` fell by at least
:data:`HISTORY_STEP` (relative) since the last one kept, its ``seconds`` to 0.1 ms: the best-so-far
curve to a hundredth of a percent, without the many smaller steps of a long search (a record
stays a few kB, so that a whole protocol's run directories can be kept in git).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import platform
import sys
import time
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from habc_gym.budget import Budget
from habc_gym.errors import HabcError, InputError, NoFeasiblePath
from habc_gym.experiments.config import ExperimentConfig, InstanceSpec, config_digest, grid_digest, load_grid
from habc_gym.experiments.store import RunStore
from habc_gym.grid.gridmap import GridMap

__all__ = ["ExperimentSummary", "default_workers", "execute", "run_experiment", "versions"]

BACKENDS = ("local", "ray")
ORDERS = ("config", "seed")
#: The relative fall of the best ``f`` that a kept history entry marks (:func:`compact_history`).
HISTORY_STEP = 1e-4
PACKAGES = ("habc-gym", "numpy", "scipy", "numba", "opencv-python-headless", "gymnasium", "stable-baselines3",
            "torch", "ray", "ompl")


@dataclass(frozen=True)
class ExperimentSummary:
    """What a call of :func:`run_experiment` did."""

    total: int
    stored_before: int
    new: int
    new_infeasible: int

    @property
    def done(self) -> int:
        return self.stored_before + self.new


def default_workers() -> int:
    """The local cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - macOS, Windows
        return max(1, os.cpu_count() or 1)


@lru_cache(maxsize=1)
def versions() -> dict[str, str]:
    """Python, platform and the versions of the packages a result depends on (those installed)."""
    from importlib import metadata

    found = {"python": platform.python_version(), "platform": platform.platform()}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return found


@lru_cache(maxsize=8)
def _grid(map_path: str, unknown: str, builtin: bool, digest: str) -> GridMap:
    spec = InstanceSpec("", map_path, (0.0, 0.0), (0.0, 0.0), unknown, builtin, digest)
    grid = load_grid(spec)
    if digest and grid_digest(grid) != digest:
        raise InputError(f"{map_path}: the map changed since the experiment was configured "
                         "(its content differs from the config's grid_sha256)")
    return grid


_WARM = False


def _warm_up_once() -> None:
    """Load the planner's compiled kernels once per process before the first wall-clock run, so
    that no run's seconds budget pays for it (:func:`habc_gym.api.warm_up`, as the CLI does)."""
    global _WARM
    if not _WARM:
        from habc_gym.api import warm_up

        warm_up()
        _WARM = True


def _share_once() -> None:
    """Share initial populations between this process's runs (the runs of one instance and seed
    that start from the same RRT* call build it once; every run's result stays the same:
    :mod:`habc_gym.init.population`)."""
    from habc_gym.init import population

    if population._shared is None:
        population.share_initial_populations(True)


def execute(task: dict[str, Any], grid: GridMap | None = None) -> dict[str, Any]:
    """Run one task (``instance`` spec dict, ``algorithm``, ``seed``, ``budget``, ``min_clearance``)
    and return its record (without the fields the main process adds)."""
    from habc_gym.algorithms import run_algorithm
    from habc_gym.problem import Problem

    if "seconds" in task["budget"]:
        _warm_up_once()
    _share_once()
    t0, c0 = time.perf_counter(), time.process_time()
    spec = InstanceSpec.from_dict(task["instance"])
    if grid is None:
        grid = _grid(spec.map, spec.unknown, spec.builtin, spec.grid_sha256)
    problem = Problem(grid, spec.start, spec.goal, min_clearance=task["min_clearance"])
    head = {"instance": spec.name, "algorithm": task["algorithm"], "seed": task["seed"]}
    try:
        result = run_algorithm(task["algorithm"], problem, Budget(**task["budget"]), task["seed"])
    except NoFeasiblePath as exc:
        return {**head, "feasible": False, "reason": str(exc), "objective": None, "length": None, "mindis": None,
                "safety": None, "smoothness": None, "vertices": 0, "path": None, "generations": None,
                "evaluations": None, "checks": None, "seconds": time.perf_counter() - t0, "init_seconds": None,
                "wall_seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
                "history": compact_history([]), "counters": {},
                "settings": {}, "polish": None, "budget": dict(task["budget"]), "versions": versions()}
    d = result.to_dict()
    record = {**head, "feasible": bool(result.feasible),
              "reason": None if result.feasible else "the algorithm returned an infeasible path"}
    for key in ("objective", "length", "mindis", "safety", "smoothness", "vertices", "path", "generations",
                "evaluations", "checks", "seconds", "init_seconds"):
        record[key] = d[key]
    record["wall_seconds"] = time.perf_counter() - t0
    record["cpu_seconds"] = time.process_time() - c0
    record["history"] = compact_history(d["history"])
    for key in ("counters", "settings", "polish"):
        record[key] = d[key]
    record["budget"] = dict(task["budget"])
    record["versions"] = versions()
    return jsonable(record)


def compact_history(history: list[dict[str, float]], step: float = HISTORY_STEP) -> dict[str, list[float]]:
    """Column-wise history: the first entry, the last, and each entry where ``objective`` fell by at
    least ``step`` (relative) below the last entry kept (``step=0``: every change)."""
    keys = ("generation", "evaluations", "checks", "seconds", "objective")
    columns: dict[str, list[float]] = {k: [] for k in keys}
    kept = None
    for i, entry in enumerate(history):
        value = entry.get("objective")
        if value is None or kept is None:
            moved = value is not kept
        else:
            moved = value > kept or kept - value > step * abs(kept) or (step == 0 and value != kept)
        if i == 0 or moved or i == len(history) - 1:
            for k in keys:
                v = entry.get(k)
                columns[k].append(round(v, 4) if k == "seconds" and v is not None else v)  # type: ignore[arg-type]
            kept = value
    return columns


def jsonable(value: Any) -> Any:
    """``value`` with numpy scalars and arrays turned into Python ones and non-finite floats into None."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer, int)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if value is None or isinstance(value, str):
        return value
    return str(value)


def run_experiment(config: ExperimentConfig, out: str | Path, *, workers: int | None = None,
                   backend: str = "local", ray_address: str | None = None, progress: bool = True,
                   log: TextIO | None = None, order: str = "config") -> ExperimentSummary:
    """Run (or resume) an experiment into the directory ``out``.

    Args:
        config: a checked config (:func:`~habc_gym.experiments.config.load_config`).
        out: the run directory (created if needed; resumed if it holds this config's runs).
        workers: local processes (default all cores; 1 runs in this process). Ignored with Ray.
        backend: ``"local"`` or ``"ray"`` (an existing cluster: ``ray_address``, else
            ``$RAY_ADDRESS``, else ``"auto"``; a Ray already initialised in this process is used as is).
        progress: show a progress bar (tqdm) on ``log`` when ``log`` is a terminal (as ``habc-gym
            plan`` does); a log file or a pipe never gets one.
        log: where the bar and notes go (default ``sys.stderr``).
        order: ``"config"`` (instance-major, the config's order) or ``"seed"`` (seed-major: all of
            seed 0 first). The order changes which runs exist when an experiment is stopped, never
            a run's result.

    Raises:
        InputError: bad arguments, a changed config under ``out``, a run that failed on bad input,
            or Ray missing or unreachable (one line each).
    """
    log = sys.stderr if log is None else log
    if backend not in BACKENDS:
        raise InputError(f"backend {backend!r}: expected one of {', '.join(BACKENDS)}")
    if order not in ORDERS:
        raise InputError(f"order {order!r}: expected one of {', '.join(ORDERS)}")
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 1):
        raise InputError(f"workers={workers!r}: expected an integer >= 1")
    resolved = config.resolved()
    store = RunStore.open(out, resolved)
    try:
        todo = [key for key in config.runs if key not in store.done]
        if order == "seed":
            rank = {s: i for i, s in enumerate(config.seeds)}
            todo.sort(key=lambda key: rank[key[2]])  # stable: config order within a seed
        before = len(config.runs) - len(todo)
        tasks = [_task(config, key) for key in todo]
        new = infeasible = 0
        if not tasks:
            return ExperimentSummary(len(config.runs), before, 0, 0)
        if backend == "ray":
            stream, n_workers, close = _ray_stream(config, tasks, ray_address)
        else:
            n_workers = min(workers or default_workers(), len(tasks))
            stream, close = _local_stream(tasks, n_workers)
        if config.budget.seconds is not None and (n_workers > 1 or backend == "ray"):
            print(f"note: a wall-clock budget with {n_workers} parallel workers ({backend}): timings are noisy; "
                  "--workers 1 is the paper's setting", file=log)
        extra = {"config_sha256": config_digest(resolved), "backend": backend, "workers": n_workers,
                 "host": platform.node()}
        bar = _bar(len(config.runs), before, progress, log)
        try:
            for record in stream:
                record.update(extra)
                record["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
                store.append(record)
                new += 1
                infeasible += not record["feasible"]
                if bar is not None:
                    bar.set_postfix_str(f"{len(config.runs) - before - new} left"
                                        + (f", {infeasible} without a path" if infeasible else ""), refresh=False)
                    bar.update(1)
        finally:
            if bar is not None:
                bar.close()
            close()
        return ExperimentSummary(len(config.runs), before, new, infeasible)
    finally:
        store.close()


def _task(config: ExperimentConfig, key: tuple[str, str, int]) -> dict[str, Any]:
    instance, algorithm, seed = key
    return {"instance": config.instance(instance).to_dict(), "algorithm": algorithm, "seed": seed,
            "budget": config.budget.to_dict(), "min_clearance": config.min_clearance}


def _is_terminal(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def _bar(total: int, done: int, progress: bool, log: TextIO) -> Any:
    if not progress or not _is_terminal(log):
        return None
    from tqdm import tqdm

    bar = tqdm(total=total, initial=done, unit="run", file=log, dynamic_ncols=True, smoothing=0.1,
               bar_format="{desc}{percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} runs done{postfix} "
                          "[{elapsed}, ETA {remaining}]", desc="experiment ")
    bar.set_postfix_str(f"{total - done} left", refresh=False)
    bar.refresh()
    return bar


def _failed(task: dict[str, Any], exc: HabcError) -> InputError:
    return InputError(f"run ({task['instance']['name']}, {task['algorithm']}, seed {task['seed']}): {exc}")


def _local_stream(tasks: list[dict[str, Any]], workers: int) -> tuple[Iterator[dict[str, Any]], Any]:
    """Records as runs finish: in this process (1 worker) or a process pool."""
    if workers == 1:
        def serial() -> Iterator[dict[str, Any]]:
            for task in tasks:
                try:
                    yield execute(task)
                except HabcError as exc:
                    raise _failed(task, exc) from None

        return serial(), lambda: None
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    if ctx.get_start_method() == "forkserver":
        ctx.set_forkserver_preload(["habc_gym.experiments.runner", "habc_gym.algorithms", "habc_gym.planner"])
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx)

    def parallel() -> Iterator[dict[str, Any]]:
        pending = {pool.submit(execute, task): (i, task) for i, task in enumerate(tasks)}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in sorted(finished, key=lambda f: pending[f][0]):
                _, task = pending.pop(future)
                try:
                    yield future.result()
                except HabcError as exc:
                    raise _failed(task, exc) from None

    def close() -> None:
        pool.shutdown(wait=True, cancel_futures=True)

    return parallel(), close


def _ray_stream(config: ExperimentConfig, tasks: list[dict[str, Any]],
                address: str | None) -> tuple[Iterator[dict[str, Any]], int, Any]:
    """Records as runs finish on a Ray cluster; the grids travel through Ray's object store."""
    try:
        import ray
    except ImportError:
        raise InputError("--backend ray: the ray package is not installed; pip install -e \".[ray]\"") from None
    owned = False
    if not ray.is_initialized():
        target = address or os.environ.get("RAY_ADDRESS") or "auto"
        try:
            ray.init(address=target, log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise InputError(f"--backend ray: no Ray cluster at {target!r} ({' '.join(str(exc).split())[:160]}); "
                             "start one with 'ray start --head' or give --ray-address") from None
        owned = True
    remote = ray.remote(num_cpus=1)(execute)
    names = {t["instance"]["name"] for t in tasks}
    grids = {}
    for spec in config.instances:
        if spec.name in names:
            grids[spec.name] = ray.put(_grid(spec.map, spec.unknown, spec.builtin, spec.grid_sha256))
    cpus = int(ray.cluster_resources().get("CPU", 1))
    refs = {remote.remote(task, grids[task["instance"]["name"]]): task for task in tasks}

    def stream() -> Iterator[dict[str, Any]]:
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                task = refs.pop(ref)
                try:
                    yield ray.get(ref)
                except Exception as exc:
                    cause = getattr(exc, "cause", exc)
                    if isinstance(cause, HabcError):
                        raise _failed(task, cause) from None
                    raise

    def close() -> None:
        for ref in refs:
            ray.cancel(ref, force=True)
        if owned:
            ray.shutdown()

    return stream(), max(1, cpus), close
