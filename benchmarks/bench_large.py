#!/usr/bin/env python3
"""Large maps: time to a first path, generations per second, peak memory and quality by side.

    python benchmarks/bench_large.py                         # sparse and blobs, sides 1000 2000 4000, 1 and 5 s
    python benchmarks/bench_large.py --kinds blobs --sides 4000 --seconds 1 5 --bound
    python benchmarks/bench_large.py --sides 4000 --seconds 1 --preset fast --json large.json

Each map is generated in memory, seeded: ``density`` of the cells are obstacle seeds, each grown
into a disc of radius ``grow`` px. Two kinds (:data:`KINDS`): ``sparse``, 0.05 % seeds (5.6 %
occupied: a large outdoor or warehouse map), and ``blobs``, 0.165 % seeds (about 17 % occupied by
blobs some 13 px across: a map dense with small obstacles, where the gaps are a few px wide). The
start and the goal sit near two opposite corners. Each kind, side and budget runs in its own
process (so that the peak resident memory is that run's) through the steps of
``habc_gym.plan(map, start, goal, seconds=S)``.

Columns: ``field s``: building the problem (distance field) from the array; ``first path s``:
seconds from the call to the initial population (so a first path; the problem included), both
with the process's CPU seconds in brackets (on a loaded machine the CPU time estimates an idle
machine's wall time);
``init s``: the population alone; ``seconds``: the run's ``seconds`` (the whole call; budget held
when <= 1.05 S + 0.05); ``gens``, ``gen/s`` and ``ms/gen``: generations of the search and their
rate; ``ms/gen (100 gens)``: a second run on the same problem with a budget of 100 generations
(from its own initial population), for a per-generation cost that does not depend on how far
the timed search got; ``peak RSS MB``: the process's peak resident memory (``ru_maxrss``, as
``/usr/bin/time -v`` reports it); ``f``, ``L``, ``mindis``; ``straight``: the straight line's length; ``L/straight``.

The summary table (one row per kind and side): the first path's seconds at the smallest budget,
``f`` at each budget (``-``: no path, exit 3), whether every budget held, and with ``--bound``
the corridor lower bound of ``habc-gym bound`` (``habc_gym.bound.lower_bound``: a dozen searches
over the whole grid, a minute or two at 4000 x 4000) and ``f`` at the largest budget over it.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

#: kind -> (density of the obstacle seeds, their growth radius in px)
KINDS = {"sparse": (5e-4, 6), "blobs": (1.65e-3, 6)}


def make_map(side: int, seed: int = 0, density: float = 5e-4, grow: int = 6) -> np.ndarray:
    """A ``side`` x ``side`` boolean map (True = obstacle): random dots grown into discs."""
    rng = np.random.default_rng(seed)
    n = rng.binomial(side * side, density)
    ys = rng.integers(0, side, n)
    xs = rng.integers(0, side, n)
    dy, dx = np.mgrid[-grow:grow + 1, -grow:grow + 1]
    disc = dy * dy + dx * dx <= grow * grow
    oy = (ys[:, None] + dy[disc][None, :]).ravel()
    ox = (xs[:, None] + dx[disc][None, :]).ravel()
    keep = (oy >= 0) & (oy < side) & (ox >= 0) & (ox < side)
    occ = np.zeros((side, side), dtype=bool)
    occ[oy[keep], ox[keep]] = True
    return occ


def endpoints(occ: np.ndarray, margin: int = 20) -> tuple[tuple[float, float], tuple[float, float]]:
    """Start near the top-left corner and goal near the bottom-right one, on cells clearing 2 px."""
    from scipy.ndimage import distance_transform_edt

    side = occ.shape[0]
    out = []
    for corner in ((margin, margin), (side - 1 - margin, side - 1 - margin)):
        r0, c0 = corner
        win = slice(max(r0 - 40, 0), r0 + 41), slice(max(c0 - 40, 0), c0 + 41)
        clear = distance_transform_edt(~occ[win])
        rows, cols = np.nonzero(clear >= 3)
        rows = rows + win[0].start
        cols = cols + win[1].start
        k = int(np.argmin((rows - r0) ** 2 + (cols - c0) ** 2))
        out.append((float(cols[k]), float(rows[k])))
    return out[0], out[1]


def kind_map(kind: str, side: int, seed: int = 0) -> np.ndarray:
    """The map of a kind of :data:`KINDS`."""
    density, grow = KINDS[kind]
    return make_map(side, seed, density, grow)


def run_one(side: int, seconds: float, preset: str, seed: int, kind: str = "sparse") -> dict:
    """What ``habc_gym.plan(occ, start, goal, preset=..., seconds=...)`` does, step by step, so that
    the CPU time to the first path can be read too (on a loaded machine it estimates the wall time
    of an idle one, the distance field's threads aside)."""
    import habc_gym
    from habc_gym.budget import SEARCH_SHARE, Budget
    from habc_gym.grid.gridmap import GridMap
    from habc_gym.planner import HABCGA
    from habc_gym.problem import Problem

    habc_gym.warm_up()
    t = time.perf_counter()
    occ = kind_map(kind, side, seed)
    start, goal = endpoints(occ)
    map_s = time.perf_counter() - t
    cfg = habc_gym.preset(preset)
    started, cpu0 = time.perf_counter(), time.process_time()
    failed = {"side": side, "kind": kind, "budget": seconds, "obstacles": float(occ.mean())}
    try:
        problem = Problem(GridMap(occ), start, goal, weights=cfg.weights, min_clearance=cfg.min_clearance,
                          min_segment=cfg.min_segment, deadline=started + SEARCH_SHARE * seconds)
    except habc_gym.NoFeasiblePath:
        return {**failed, "failed": time.perf_counter() - started, "field_s": math.nan, "field_cpu": math.nan,
                "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    field_s, field_cpu = time.perf_counter() - started, time.process_time() - cpu0
    planner = HABCGA(problem, cfg, Budget(seconds=seconds), seed=seed, started=started)
    try:
        planner.initialise()
    except habc_gym.NoFeasiblePath:
        return {**failed, "failed": time.perf_counter() - started, "field_s": field_s, "field_cpu": field_cpu,
                "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    first_cpu = time.process_time() - cpu0
    result = planner.run()
    first = result.history[0]["seconds"]
    # the per-generation cost at a fixed budget: 100 generations from a fresh population
    fixed = HABCGA(problem, cfg, Budget(generations=100), seed=seed)
    fixed.initialise()
    t = time.perf_counter()
    fixed.run()
    fixed_ms = 1e3 * (time.perf_counter() - t) / 100
    gens = result.generations
    search = result.history[-1]["seconds"] - first
    straight = math.dist(start, goal)
    return {"side": side, "kind": kind, "map_s": map_s, "field_s": field_s, "field_cpu": field_cpu,
            "first_path_s": first,
            "first_path_cpu": first_cpu, "init_s": result.init_seconds,
            "seconds": result.seconds, "budget": seconds, "gens": gens,
            "gen_per_s": gens / search if search > 0 else 0.0, "ms_per_gen": 1e3 * search / gens if gens else math.nan,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, "f": result.objective,
            "length": result.length, "mindis": result.mindis, "straight": straight,
            "ratio": result.length / straight, "obstacles": float(occ.mean()), "fixed_ms": fixed_ms}


def held(run: dict) -> bool:
    """True when the run returned within 1.05 S + 0.05 (with a path or without)."""
    used = run["failed"] if "failed" in run else run["seconds"]
    return used <= 1.05 * run["budget"] + 0.05


def print_runs(rows: list[dict], preset: str, seed: int) -> None:
    print(f"preset {preset}, seed {seed}\n")
    print("| kind | side | budget | obstacles | field s (CPU) | first path s (CPU) | init s | seconds | held | gens "
          "| gen/s | ms/gen | ms/gen (100 gens) | peak RSS MB | f | L | mindis | straight | L/straight |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        head = f"| {r['kind']} | {r['side']} | {r['budget']:g} s | {100 * r['obstacles']:.1f} % | "
        if "failed" in r:
            print(head + f"{r['field_s']:.2f} ({r['field_cpu']:.2f}) | no path in time: NoFeasiblePath "
                  f"after {r['failed']:.2f} s | | | {'yes' if held(r) else 'NO'} | | | | | {r['peak_rss_mb']:.0f} "
                  "| | | | | |")
            continue
        print(head + f"{r['field_s']:.2f} ({r['field_cpu']:.2f}) | {r['first_path_s']:.2f} "
              f"({r['first_path_cpu']:.2f}) | {r['init_s']:.2f} | {r['seconds']:.2f} | "
              f"{'yes' if held(r) else 'NO'} | {r['gens']} | "
              f"{r['gen_per_s']:.0f} | {r['ms_per_gen']:.2f} | {r['fixed_ms']:.2f} | {r['peak_rss_mb']:.0f} | "
              f"{r['f']:.4f} | {r['length']:.0f} | {r['mindis']:.2f} | {r['straight']:.0f} | {r['ratio']:.4f} |")


def print_summary(rows: list[dict], budgets: list[float], bounds: dict) -> None:
    cells = " | ".join(f"f @{s:g} s" for s in budgets)
    print(f"\n| kind | side | first path s (CPU), @{min(budgets):g} s | {cells} | held | bound | "
          f"f @{max(budgets):g} s / bound |")
    print("|---|---|---|" + "---|" * len(budgets) + "---|---|---|")
    for key in dict.fromkeys((r["kind"], r["side"]) for r in rows):
        runs = {r["budget"]: r for r in rows if (r["kind"], r["side"]) == key}
        first = runs.get(min(budgets))
        first_txt = "-" if first is None or "failed" in first else \
            f"{first['first_path_s']:.2f} ({first['first_path_cpu']:.2f})"
        fs = ["-" if s not in runs or "failed" in runs[s] else f"{runs[s]['f']:.3f}" for s in budgets]
        bound = bounds.get(key)
        last = runs.get(max(budgets))
        ratio = "-" if bound is None or last is None or "failed" in last else f"{last['f'] / bound:.3f}"
        print(f"| {key[0]} | {key[1]} | {first_txt} | " + " | ".join(fs)
              + f" | {'yes' if all(held(r) for r in runs.values()) else 'NO'} | "
              + ("-" if bound is None else f"{bound:.3f}") + f" | {ratio} |")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kinds", nargs="+", choices=sorted(KINDS), default=["sparse", "blobs"])
    parser.add_argument("--sides", type=int, nargs="+", default=[1000, 2000, 4000])
    parser.add_argument("--seconds", type=float, nargs="+", default=[1.0, 5.0])
    parser.add_argument("--preset", default="fast")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--bound", action="store_true", help="the corridor lower bound of each map (slow)")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)  # run one side, print its JSON
    parser.add_argument("--kind", default="sparse", choices=sorted(KINDS), help=argparse.SUPPRESS)  # with --one
    args = parser.parse_args(argv)
    if args.one is not None:
        print(json.dumps(run_one(args.one, args.seconds[0], args.preset, args.seed, args.kind)))
        return 0
    rows, bounds = [], {}
    for kind in args.kinds:
        for side in args.sides:
            for seconds in args.seconds:
                out = subprocess.run([sys.executable, __file__, "--one", str(side), "--seconds", str(seconds),
                                      "--preset", args.preset, "--seed", str(args.seed), "--kind", kind],
                                     capture_output=True, text=True)
                if out.returncode != 0:
                    print(f"{kind} {side} at {seconds:g} s: failed\n{out.stderr.strip()[-2000:]}", file=sys.stderr)
                    continue
                rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    # after every run: a process started from this one reports this one's resident memory at the
    # start as its own peak (Linux counts it), and a bound at 4000 x 4000 takes a GB
    for kind in args.kinds if args.bound else ():
        from habc_gym.bound import lower_bound
        from habc_gym.grid.gridmap import GridMap
        from habc_gym.problem import Problem

        for side in args.sides:
            occ = kind_map(kind, side, args.seed)
            bounds[(kind, side)] = lower_bound(Problem(GridMap(occ), *endpoints(occ))).objective
    print_runs(rows, args.preset, args.seed)
    print_summary(rows, args.seconds, bounds)
    if args.json:
        args.json.write_text(json.dumps({"runs": rows, "bounds": [[k, s, b] for (k, s), b in bounds.items()]},
                                        indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
