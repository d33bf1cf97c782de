#!/usr/bin/env python3
"""Large maps: time to a first path, generations per second, peak memory and quality by side.

    python benchmarks/bench_large.py                         # sides 1000 2000 4000, fast, 5 s
    python benchmarks/bench_large.py --sides 4000 --seconds 1 --preset fast
    python benchmarks/bench_large.py --json large.json

Each map is generated in memory, seeded: ``density`` of the cells are obstacle dots, each grown
into a disc of radius ``grow`` px (sparse obstacles, as on a large outdoor or warehouse map); the
start and the goal sit near two opposite corners. Each side runs in its own process (so that the
peak resident memory is that run's) through ``habc_gym.plan(map, start, goal, seconds=S)``.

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


def run_one(side: int, seconds: float, preset: str, seed: int) -> dict:
    """What ``habc_gym.plan(occ, start, goal, preset=..., seconds=...)`` does, step by step, so that
    the CPU time to the first path can be read too (on a loaded machine it estimates the wall time
    of an idle one, the distance field's threads aside)."""
    import habc_gym
    from habc_gym.budget import Budget
    from habc_gym.grid.gridmap import GridMap
    from habc_gym.planner import HABCGA
    from habc_gym.problem import Problem

    habc_gym.warm_up()
    t = time.perf_counter()
    occ = make_map(side, seed)
    start, goal = endpoints(occ)
    map_s = time.perf_counter() - t
    cfg = habc_gym.preset(preset)
    started, cpu0 = time.perf_counter(), time.process_time()
    problem = Problem(GridMap(occ), start, goal, weights=cfg.weights, min_clearance=cfg.min_clearance,
                      min_segment=cfg.min_segment)
    field_s, field_cpu = time.perf_counter() - started, time.process_time() - cpu0
    planner = HABCGA(problem, cfg, Budget(seconds=seconds), seed=seed, started=started)
    try:
        planner.initialise()
    except habc_gym.NoFeasiblePath:
        return {"side": side, "failed": time.perf_counter() - started, "budget": seconds,
                "field_s": field_s, "field_cpu": field_cpu, "obstacles": float(occ.mean()),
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
    return {"side": side, "map_s": map_s, "field_s": field_s, "field_cpu": field_cpu, "first_path_s": first,
            "first_path_cpu": first_cpu, "init_s": result.init_seconds,
            "seconds": result.seconds, "budget": seconds, "gens": gens,
            "gen_per_s": gens / search if search > 0 else 0.0, "ms_per_gen": 1e3 * search / gens if gens else math.nan,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, "f": result.objective,
            "length": result.length, "mindis": result.mindis, "straight": straight,
            "ratio": result.length / straight, "obstacles": float(occ.mean()), "fixed_ms": fixed_ms}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sides", type=int, nargs="+", default=[1000, 2000, 4000])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--preset", default="fast")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path)
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)  # run one side, print its JSON
    args = parser.parse_args(argv)
    if args.one is not None:
        print(json.dumps(run_one(args.one, args.seconds, args.preset, args.seed)))
        return 0
    rows = []
    for side in args.sides:
        out = subprocess.run([sys.executable, __file__, "--one", str(side), "--seconds", str(args.seconds),
                              "--preset", args.preset, "--seed", str(args.seed)], capture_output=True, text=True)
        if out.returncode != 0:
            print(f"side {side}: failed\n{out.stderr.strip()[-2000:]}", file=sys.stderr)
            continue
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    print(f"preset {args.preset}, budget {args.seconds:g} s, seed {args.seed}\n")
    print("| side | obstacles | field s (CPU) | first path s (CPU) | init s | seconds | held | gens | gen/s | ms/gen "
          "| ms/gen (100 gens) | peak RSS MB | f | L | mindis | straight | L/straight |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "failed" in r:
            print(f"| {r['side']} | {100 * r['obstacles']:.1f} % | {r['field_s']:.2f} ({r['field_cpu']:.2f}) | "
                  f"no path in time: NoFeasiblePath after {r['failed']:.2f} s | | | "
                  f"{'yes' if r['failed'] <= 1.05 * r['budget'] + 0.05 else 'NO'} | | | | | "
                  f"{r['peak_rss_mb']:.0f} | | | | | |")
            continue
        held = "yes" if r["seconds"] <= 1.05 * r["budget"] + 0.05 else "NO"
        print(f"| {r['side']} | {100 * r['obstacles']:.1f} % | {r['field_s']:.2f} ({r['field_cpu']:.2f}) | "
              f"{r['first_path_s']:.2f} ({r['first_path_cpu']:.2f}) | "
              f"{r['init_s']:.2f} | {r['seconds']:.2f} | {held} | {r['gens']} | {r['gen_per_s']:.0f} | "
              f"{r['ms_per_gen']:.2f} | {r['fixed_ms']:.2f} | {r['peak_rss_mb']:.0f} | {r['f']:.4f} | "
              f"{r['length']:.0f} | {r['mindis']:.2f} | {r['straight']:.0f} | {r['ratio']:.4f} |")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
