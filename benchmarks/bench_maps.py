#!/usr/bin/env python3
"""HABC-GA (``paper`` and ``fast``) against OMPL's BIT* and PRM* on the shipped maps, under the same
seconds budgets and seeds, side by side in one run.

    python benchmarks/bench_maps.py                              # S = 1 5, seed 1, every case (about 5 min)
    python benchmarks/bench_maps.py --seconds 5 --seeds 1 2 3 --json maps.json
    python benchmarks/bench_maps.py --seconds 0.3 --cases A_MD turtlebot3     # a quick look

Cases (``benchmarks/cases.py``): one instance per paper map A-F (``A_MD`` ... ``F_MD``), two
scenarios each of ``maps/maze512-1-0.map`` (1 px corridors) and ``maps/random512-35-1.map`` (35 %
random obstacles, 1 px gaps), the ROS maps ``maps/willow-2010-02-18-0.10.yaml`` and
``maps/turtlebot3_world.yaml``: 12 cases. Everything runs in this one process after
:func:`habc_gym.warm_up` and one tiny run of each OMPL planner (so no run pays for loading the
compiled kernels or OMPL's bindings). For each case, seed and budget S the four planners run one
after the other:

* ``paper``, ``fast``: ``habc_gym.plan(..., preset=P, seconds=S, seed=seed)``; its ``seconds`` is
  the whole call (problem, initial population, search, polish).
* ``BIT*``, ``PRM*``: the registry's ``OMPL-BITstar`` and ``OMPL-PRMstar``
  (``habc_gym/algorithms.py``: after each slice OMPL's ``simplifyMax``, B-spline included,
  through our motion check) on a freshly built ``Problem`` with ``Budget(seconds=S)``; their
  ``seconds`` is the whole call as well (building the problem, a few ms to 0.05 s, which their
  budget does not include).

Every ``f`` is the project's exact objective of the returned path. ``bound`` is the corridor bound of
``habc-gym bound`` (:func:`habc_gym.bound.lower_bound`, which no planner can beat). "Best OMPL" is the lower ``f`` of
BIT* and PRM* on the same case, seed and budget.

Summary columns: ``solved`` (runs that returned a path, of all cases x seeds); ``f / lower bound``,
the geometric mean of ``f / bound`` over the runs the row solves; ``f / best OMPL``, the geometric
mean of ``f`` over best OMPL's ``f`` on the runs that both the row and OMPL solve (their count in
brackets; below 1: HABC-GA's path is better); ``seconds used``, the maximum and median of the
runs' ``seconds`` (a run that finds no path counts its wall time), and how many held the budget
(``seconds <= 1.05 S + 0.05``). The per-case table gives every run's ``f`` and ``seconds`` (``-``:
no path within the budget; ``(!)``: the budget was not held). Timings depend on the machine and
its load: read them as such (run it on an otherwise idle machine).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

import habc_gym  # noqa: E402
from benchmarks.cases import MAP_CASES, case  # noqa: E402
from habc_gym.algorithms import run_algorithm  # noqa: E402
from habc_gym.bound import lower_bound  # noqa: E402
from habc_gym.budget import Budget  # noqa: E402
from habc_gym.errors import InputError, NoFeasiblePath  # noqa: E402
from habc_gym.grid.gridmap import GridMap  # noqa: E402
from habc_gym.problem import Problem  # noqa: E402

#: the default cases: one instance per paper map, then the shipped originals
CASES = ("A_MD", "B_MD", "C_MD", "D_MD", "E_MD", "F_MD", *MAP_CASES)
#: label -> registry name of the OMPL peers
OMPL = {"BIT*": "OMPL-BITstar", "PRM*": "OMPL-PRMstar"}


def held(seconds: float, budget: float) -> bool:
    return seconds <= 1.05 * budget + 0.05


def geo_mean(values: list[float]) -> float | None:
    return math.exp(sum(math.log(v) for v in values) / len(values)) if values else None


def warm_up_ompl() -> bool:
    """One tiny run of each OMPL planner (loads the bindings); False when OMPL is not installed."""
    occ = np.zeros((24, 24), dtype=bool)
    occ[4:20, 11:13] = True
    problem = Problem(GridMap(occ), (3, 12), (20, 12))
    try:
        for name in OMPL.values():
            try:
                run_algorithm(name, problem, Budget(generations=2), 0)
            except NoFeasiblePath:
                pass
    except InputError as exc:
        print(f"OMPL left out: {exc}", file=sys.stderr)
        return False
    return True


def run_habc(grid, start, goal, preset: str, seconds: float, seed: int) -> dict:
    t = time.perf_counter()
    try:
        r = habc_gym.plan(grid, start, goal, preset=preset, seconds=seconds, seed=seed)
    except NoFeasiblePath:
        return {"f": None, "seconds": time.perf_counter() - t}
    return {"f": r.objective, "seconds": r.seconds, "init": r.init_seconds, "gens": r.generations,
            "vertices": r.vertices, "length": r.length, "mindis": r.mindis, "smoothness": r.smoothness}


def run_ompl(grid, start, goal, name: str, seconds: float, seed: int) -> dict:
    t = time.perf_counter()
    try:
        r = run_algorithm(name, Problem(grid, start, goal), Budget(seconds=seconds), seed)
    except NoFeasiblePath:
        return {"f": None, "seconds": time.perf_counter() - t}
    return {"f": r.objective, "seconds": time.perf_counter() - t, "run_seconds": r.seconds,
            "gens": r.generations, "vertices": r.vertices}


def cell(run: dict, budget: float) -> str:
    f = "-" if run["f"] is None else f"{run['f']:.3f}"
    return f"{f} ({run['seconds']:.2f} s{'' if held(run['seconds'], budget) else ' (!)'})"


def best_ompl(runs: dict) -> float | None:
    fs = [runs[label]["f"] for label in OMPL if label in runs and runs[label]["f"] is not None]
    return min(fs) if fs else None


def summary(rows: list[dict], budget: float, label: str, ompl: bool) -> dict:
    mine = [r for r in rows if r["budget"] == budget]
    runs = [r["runs"][label] for r in mine]
    solved = [r for r in mine if r["runs"][label]["f"] is not None]
    used = [run["seconds"] for run in runs]
    out = {"budget": budget, "planner": label, "runs": len(runs), "solved": len(solved),
           "f_over_bound": geo_mean([r["runs"][label]["f"] / r["bound"] for r in solved]),
           "seconds_max": max(used), "seconds_median": statistics.median(used),
           "held": sum(held(s, budget) for s in used)}
    if ompl:
        both = [r for r in solved if best_ompl(r["runs"]) is not None]
        out["f_over_best_ompl"] = geo_mean([r["runs"][label]["f"] / best_ompl(r["runs"]) for r in both])
        out["both_solved"] = len(both)
    return out


def fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, nargs="+", default=[1.0, 5.0], help="budgets S (default 1 5)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1], help="seeds (default 1)")
    parser.add_argument("--presets", nargs="+", default=["paper", "fast"])
    parser.add_argument("--cases", nargs="+", default=list(CASES),
                        help="instance names or benchmarks/cases.py names (default: the 12 cases)")
    parser.add_argument("--no-ompl", action="store_true", help="HABC-GA only")
    parser.add_argument("--json", type=Path, help="write every run and the summary here")
    args = parser.parse_args(argv)
    habc_gym.warm_up()
    ompl = not args.no_ompl and warm_up_ompl()
    labels = list(args.presets) + (list(OMPL) if ompl else [])
    budgets = sorted(args.seconds, reverse=True)
    print("Per case: f (seconds)\n")
    print("| case | seed | S | bound | " + " | ".join(labels) + " |")
    print("|---|---|---|---|" + "---|" * len(labels), flush=True)
    rows = []
    for name in args.cases:
        grid, start, goal = case(name)
        bound = lower_bound(Problem(grid, start, goal)).objective
        for seed in args.seeds:
            for s in budgets:
                runs = {p: run_habc(grid, start, goal, p, s, seed) for p in args.presets}
                if ompl:
                    runs |= {label: run_ompl(grid, start, goal, algo, s, seed) for label, algo in OMPL.items()}
                rows.append({"case": name, "seed": seed, "budget": s, "bound": bound, "runs": runs})
                print(f"| {name} | {seed} | {s:g} s | {bound:.3f} | "
                      + " | ".join(cell(runs[label], s) for label in labels) + " |", flush=True)
    n = len(args.cases) * len(args.seeds)
    seeds = f"seed{'s' if len(args.seeds) > 1 else ''} {' '.join(map(str, args.seeds))}"
    print(f"\n{len(args.cases)} cases, {seeds}: {n} runs per row\n")
    print("| budget | preset | solved | f / lower bound (geo-mean) | f / best OMPL (geo-mean, the cases both solve) "
          "| seconds used (max, median; held) |")
    print("|---|---|---|---|---|---|")
    table = []
    for s in budgets:
        for p in args.presets:
            m = summary(rows, s, p, ompl)
            table.append(m)
            versus = f"{fmt(m['f_over_best_ompl'])} ({m['both_solved']})" if ompl else "no ompl"
            print(f"| {s:g} s | {p} | {m['solved']}/{m['runs']} | {fmt(m['f_over_bound'])} | {versus} | "
                  f"{m['seconds_max']:.2f}, {m['seconds_median']:.2f}; {m['held']}/{m['runs']} |")
    if ompl:
        print("\n| budget | OMPL | solved | f / lower bound (geo-mean) | seconds used (max, median; held) |")
        print("|---|---|---|---|---|")
        for s in budgets:
            for label in OMPL:
                m = summary(rows, s, label, False)
                table.append(m)
                print(f"| {s:g} s | {label} | {m['solved']}/{m['runs']} | {fmt(m['f_over_bound'])} | "
                      f"{m['seconds_max']:.2f}, {m['seconds_median']:.2f}; {m['held']}/{m['runs']} |")
            mine = [r for r in rows if r["budget"] == s]
            best = [(best_ompl(r["runs"]), r["bound"]) for r in mine]
            solved = [f / b for f, b in best if f is not None]
            table.append({"budget": s, "planner": "best OMPL", "runs": len(mine), "solved": len(solved),
                          "f_over_bound": geo_mean(solved)})
            print(f"| {s:g} s | best of both | {len(solved)}/{len(mine)} | {fmt(geo_mean(solved))} | - |")
    if args.json:
        args.json.write_text(json.dumps({"cases": rows, "summary": table}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
