#!/usr/bin/env python3
"""Planner speed and quality on the 24 paper instances; scaling with map and population size.

    python benchmarks/bench_planner.py                    # the full table (long: ~24 x seeds x seconds)
    python benchmarks/bench_planner.py --seconds 5 --seeds 2 --instances B_MD C_SD   # a quick look
    python benchmarks/bench_planner.py --scaling-only
    python benchmarks/bench_planner.py --preset fast --seconds 0   # speed only, another preset
    python benchmarks/bench_planner.py --preset fast --set rrt_bidirectional=false --seconds 5
    python benchmarks/bench_planner.py --compare paper fast --workers 2    # speed of both, one run

Prints Markdown tables (medians over seeds) and writes the raw numbers as JSON with ``--json``.
Columns: ``init s``: seconds to build the initial population (20 RRT* paths); ``gen/s``:
generations per second at pop 20 over ``--generations`` generations after initialisation, and the
milliseconds per generation spent in each phase (``employed_ms``, ``onlooker_ms``, ``scout_ms``:
the scout's restarts run RRT* five times per restarted path); ``f@1s``,
``f@5s``, ``f@50s``: objective of the path a run with a seconds budget would return at that wall
time (initialisation included; polished where the preset polishes, ``polish_ms`` its median
cost); ``bound``: the corridor lower bound of the instance (``habc-gym bound``);
``5s/50s``: ``f@5s / f@50s - 1`` in percent. One process per worker; the machine is
shared, so read medians and ratios, not single numbers.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

from habc_gym.bound import lower_bound  # noqa: E402
from habc_gym.budget import Budget  # noqa: E402
from habc_gym.cli import key_value  # noqa: E402
from habc_gym.config import PlannerConfig, preset  # noqa: E402
from habc_gym.errors import HabcError  # noqa: E402
from habc_gym.grid.gridmap import GridMap  # noqa: E402
from habc_gym.instances import INSTANCE_NAMES, get_instance, instance_grid  # noqa: E402
from habc_gym.operators.polish import polish_returned  # noqa: E402
from habc_gym.planner import HABCGA  # noqa: E402
from habc_gym.problem import Problem  # noqa: E402


def _problem(name: str) -> Problem:
    inst = get_instance(name)
    return Problem(instance_grid(name), inst.start, inst.goal)


class _Timed:
    """A phase wrapper adding its wall time to ``spent[key]``."""

    def __init__(self, phase, spent: dict, key: str) -> None:
        self.phase, self.spent, self.key, self.params = phase, spent, key, phase.params

    def __call__(self, pop, ctx):
        t = time.perf_counter()
        out = self.phase(pop, ctx)
        self.spent[self.key] += time.perf_counter() - t
        return out


def run_instance(args: tuple[str, int, int, float, PlannerConfig]) -> dict:
    """One seed on one instance: initialisation time, generations/s, quality over time."""
    name, seed, gens, seconds, config = args
    problem = _problem(name)
    planner = HABCGA(problem, config, Budget(generations=gens), seed=seed)
    planner.initialise()
    spent = {"employed": 0.0, "onlooker": 0.0, "scout": 0.0}
    for key in spent:
        setattr(planner, key, _Timed(getattr(planner, key), spent, key))
    t0 = time.perf_counter()
    while planner.has_next():
        planner.step()
    rate = gens / (time.perf_counter() - t0)
    row = {"instance": name, "seed": seed, "init_s": planner.init_seconds, "gen_per_s": rate,
           "restarts_per_gen": planner.counters["restart.attempts"] / gens,
           **{f"{k}_ms": 1000 * v / gens for k, v in spent.items()}}
    if seconds > 0:
        row.update(quality_run(problem, config, seed, seconds))
    return row


def quality_run(problem: Problem, config: PlannerConfig, seed: int, seconds: float) -> dict:
    """``f@t``: the objective of the path the run would return at wall time ``t`` (initialisation
    included): the search's best after the last generation that ended by then, polished when the
    configuration polishes (the polish's own time is not charged to the search's clock)."""
    planner = HABCGA(problem, config, Budget(seconds=seconds), seed=seed)
    planner.initialise()
    marks = [t for t in (1.0, 5.0, 50.0) if t <= seconds]
    best_by: dict[float, tuple] = {t: (None, None) for t in marks if planner.seconds > t}  # nothing by then
    while planner.has_next():
        before = (planner.best, planner.best_route)
        planner.step()
        for t in marks:
            if t not in best_by and planner.seconds > t:
                best_by[t] = before
    row = {}
    for t in marks:
        best, route = best_by.get(t, (planner.best, planner.best_route))
        if best is None:
            row[f"f@{t:g}s"] = float("nan")
        else:
            row[f"f@{t:g}s"] = polish_returned(problem, best, route)[0].objective if config.polish else best.objective
    result = planner.result()
    row["final_f"] = result.objective
    row["vertices"] = result.vertices
    if result.polish is not None:
        row["polish_ms"] = 1000 * result.polish["seconds"]
        row["search_vertices"] = result.polish["vertices_before"]
    return row


def scaling(seed: int, gens: int, config: PlannerConfig) -> list[dict]:
    """Time per generation against map size (B_MD enlarged 1x, 2x, 4x) and population size."""
    rows = []
    inst = get_instance("B_MD")
    base = instance_grid("B_MD")
    for k in (1, 2, 4):
        grid = GridMap(np.kron(base.occupied, np.ones((k, k), dtype=bool)), source=f"B_street x{k}")
        problem = Problem(grid, (inst.start[0] * k, inst.start[1] * k), (inst.goal[0] * k, inst.goal[1] * k))
        t = time.perf_counter()
        planner = HABCGA(problem, config, Budget(generations=gens), seed=seed)
        planner.initialise()
        setup = time.perf_counter() - t
        t = time.perf_counter()
        planner.run()
        rows.append({"what": "map side", "value": 500 * k, "ms_per_gen": 1000 * (time.perf_counter() - t) / gens,
                     "init_s": planner.init_seconds, "setup_s": setup, "vertices": planner.best.vertices})
    problem = _problem("B_MD")
    for pop in (10, 20, 50, 100):
        planner = HABCGA(problem, config.replace(pop_size=pop), Budget(generations=gens), seed=seed)
        planner.initialise()
        t = time.perf_counter()
        planner.run()
        rows.append({"what": "pop size", "value": pop, "ms_per_gen": 1000 * (time.perf_counter() - t) / gens,
                     "init_s": planner.init_seconds, "setup_s": 0.0, "vertices": planner.best.vertices})
    return rows


def median(rows: list[dict], key: str) -> float:
    values = [r[key] for r in rows if key in r and np.isfinite(r[key])]
    return statistics.median(values) if values else float("nan")


def compare(names: list[str], instances: list[str], seeds: int, gens: int, workers: int) -> dict:
    """Speed of several presets in ONE run (their jobs interleaved in one pool, so machine noise
    falls on all alike): initialisation seconds and generations/s per instance, and their ratio."""
    configs = {n: preset(n) for n in names}
    jobs = [(i, s, gens, 0.0, configs[n]) for i in instances for s in range(seeds) for n in names]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        rows = list(pool.map(run_instance, jobs))
    for row, job in zip(rows, jobs, strict=True):
        row["preset"] = next(n for n in names if configs[n] is job[4])
    head = " | ".join(f"{n} init s | {n} gen/s" for n in names)  # the order the values come in
    print(f"| instance | {head} | gen/s {names[-1]} / {names[0]} |")
    print("|" + "---|" * (2 * len(names) + 2))
    summary: dict[str, list[float]] = {}
    for inst in instances:
        vals = {}
        for n in names:
            mine = [r for r in rows if r["instance"] == inst and r["preset"] == n]
            vals[f"{n} init"], vals[f"{n} rate"] = median(mine, "init_s"), median(mine, "gen_per_s")
        vals["ratio"] = vals[f"{names[-1]} rate"] / vals[f"{names[0]} rate"]
        for k, v in vals.items():
            summary.setdefault(k, []).append(v)
        print(f"| {inst} | " + " | ".join(f"{v:.3g}" for v in vals.values()) + " |")
    print("| **median** | " + " | ".join(f"{statistics.median(v):.3g}" for v in summary.values()) + " |")
    return {"compare": rows}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", nargs="*", default=list(INSTANCE_NAMES))
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--generations", type=int, default=300, help="generations timed for gen/s")
    parser.add_argument("--seconds", type=float, default=50.0, help="wall budget of the quality run (0: skip)")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--scaling-only", action="store_true")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--preset", default="paper", help="planner preset of the instance runs (configs/planner)")
    parser.add_argument("--set", dest="overrides", action="append", type=key_value, default=[], metavar="KEY=VALUE",
                        help="override one setting of the preset, e.g. --set rrt_bidirectional=false (repeatable)")
    parser.add_argument("--compare", nargs="+", metavar="PRESET",
                        help="only the speed columns, for these presets in one interleaved run")
    args = parser.parse_args()
    config = preset(args.preset).replace(**dict(args.overrides))

    # compile the kernels once before timing anything
    HABCGA(_problem("B_MD"), config, budget=Budget(generations=2), seed=0).run()
    if args.compare:
        out = compare(args.compare, args.instances, args.seeds, args.generations, args.workers)
        if args.json:
            args.json.write_text(json.dumps(out, indent=1))
        return 0
    out: dict = {}
    if not args.scaling_only:
        jobs = [(n, s, args.generations, args.seconds, config) for n in args.instances for s in range(args.seeds)]
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            rows = list(pool.map(run_instance, jobs))
        out["instances"] = rows
        cols = ["init_s", "gen_per_s", "employed_ms", "onlooker_ms", "scout_ms", "restarts_per_gen"]
        cols += [k for k in ("f@1s", "f@5s", "f@50s", "vertices", "polish_ms") if k in rows[0]]
        if "f@5s" in rows[0]:
            cols.append("bound")
            bounds = {name: lower_bound(_problem(name)).objective for name in args.instances}
            for r in rows:
                r["bound"] = bounds[r["instance"]]
        print(f"| instance | {' | '.join(cols)} | 5s/50s % | f@5s - bound |")
        print("|" + "---|" * (len(cols) + 3))
        summary = {c: [] for c in cols}
        for name in args.instances:
            mine = [r for r in rows if r["instance"] == name]
            vals = {c: median(mine, c) for c in cols}
            for c in cols:
                summary[c].append(vals[c])
            gap = 100 * (vals["f@5s"] / vals["f@50s"] - 1) if "f@50s" in vals and "f@5s" in vals else float("nan")
            excess = vals["f@5s"] - vals["bound"] if "bound" in vals else float("nan")
            print(f"| {name} | " + " | ".join(f"{vals[c]:.4g}" for c in cols) + f" | {gap:.2f} | {excess:.3f} |")
        print("| **median** | " + " | ".join(f"{statistics.median(summary[c]):.4g}" for c in cols) + " | | |")
    srows = scaling(0, min(args.generations, 200), config)
    out["scaling"] = srows
    print("\n| scaling | value | ms/gen | init s | vertices of best |")
    print("|---|---|---|---|---|")
    for r in srows:
        print(f"| {r['what']} | {r['value']} | {r['ms_per_gen']:.2f} | {r['init_s']:.3f} | {r['vertices']} |")
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except HabcError as exc:  # a bad preset, --set key or instance name: one line, no traceback
        sys.exit(f"error: {exc}")
