#!/usr/bin/env python3
"""Does every shipped way to plan solve every case the default solves? One run per case and way.

    python benchmarks/bench_solve.py                        # checks budget 12.5 M, seed 1, 15 cases x 3 ways
    python benchmarks/bench_solve.py --seconds 1 --workers 2
    python benchmarks/bench_solve.py --cases maze-1 maze4 --checks 2000000     # a quick look

The ways: ``default`` (``habc_gym.plan`` with no preset named: ``fast``), ``tuned``
(``preset="tuned"``) and ``learned`` (``policy="learned"``: the shipped policy under the preset of
its card). The cases: the wide and narrow cases of ``bench_corridor.py``
(:data:`benchmarks.cases.WIDE` and ``bench_corridor.NARROW``: forest, city, indoor and SLAM maps,
the 1 px maze and random maps, the 4 px generated maze, 8room).

The budget is a deterministic checks budget (``--checks``, default 12.5 M, the shipped policy's
training budget: the same seed gives the same ``f`` on any machine) or a wall-time one
(``--seconds``). Each run is one ``habc_gym.plan`` call in a worker process of a pool of
``--workers`` (default 1) that has loaded the compiled kernels and the policy before its first run.

Columns: ``solved`` (a path was returned; ``no``: "no feasible path"), ``f`` (its objective),
``seconds`` (wall time of the call, building the problem included) and ``CPU s`` (the worker's CPU
time for it: the figure to read on a loaded machine). The last line says whether every way solves
every case the default solves, and names the exceptions.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from benchmarks.bench_corridor import NARROW  # noqa: E402
from benchmarks.cases import WIDE  # noqa: E402

#: way -> the keyword arguments of habc_gym.plan that select it
WAYS = {"default": {}, "tuned": {"preset": "tuned"}, "learned": {"policy": "learned"}}
CASES = (*WIDE, *NARROW)
DEFAULT_CHECKS = 12_500_000


def _warm_up() -> None:
    """Load the compiled kernels and the shipped policy once per worker (no run pays for them)."""
    sys.path.insert(0, str(REPO))
    import habc_gym
    from habc_gym.envs.policy import resolve_policy

    habc_gym.warm_up()
    resolve_policy("learned")


def run_one(name: str, way: str, budget: dict, seed: int) -> dict:
    import habc_gym
    from benchmarks.cases import case
    from habc_gym.errors import NoFeasiblePath

    wall, cpu = time.perf_counter(), time.process_time()
    out = {"case": name, "way": way, "seed": seed}
    try:
        grid, start, goal = case(name)
        r = habc_gym.plan(grid, start, goal, seed=seed, **budget, **WAYS[way])
        out |= {"f": r.objective, "mindis": r.mindis, "generations": r.generations}
    except NoFeasiblePath as exc:
        out |= {"f": None, "reason": str(exc)}
    return out | {"seconds": time.perf_counter() - wall, "cpu": time.process_time() - cpu}


def missed(rows: list[dict]) -> list[tuple[str, str]]:
    """(case, way) where the default solves the case and the way does not."""
    solved = {(r["case"], r["way"]) for r in rows if r["f"] is not None}
    return [(r["case"], r["way"]) for r in rows
            if r["way"] != "default" and (r["case"], "default") in solved and r["f"] is None]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    budget = parser.add_mutually_exclusive_group()
    budget.add_argument("--checks", type=int, default=None, help=f"checks budget per run (default {DEFAULT_CHECKS})")
    budget.add_argument("--seconds", type=float, default=None, help="wall-time budget per run instead")
    parser.add_argument("--seed", type=int, default=1, help="seed of every run (default 1)")
    parser.add_argument("--cases", nargs="+", choices=CASES, help="default: every wide and narrow case")
    parser.add_argument("--ways", nargs="+", choices=list(WAYS), default=list(WAYS), help="default: all three")
    parser.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--json", type=Path, help="write every run here")
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error(f"--workers {args.workers}: expected an integer >= 1")
    if args.seconds is not None and not args.seconds > 0:
        parser.error(f"--seconds {args.seconds}: expected a number > 0")
    if args.checks is not None and args.checks < 1:
        parser.error(f"--checks {args.checks}: expected an integer >= 1")
    budget = {"seconds": args.seconds} if args.seconds is not None else {"checks": args.checks or DEFAULT_CHECKS}
    names = list(args.cases or CASES)
    ways = ["default", *(w for w in args.ways if w != "default")]  # the reference first
    kind, value = next(iter(budget.items()))
    print(f"budget {kind} {value:,}, seed {args.seed}, {len(names)} cases x {len(ways)} ways, "
          f"{args.workers} worker(s)\n", flush=True)
    jobs = [(name, way) for name in names for way in ways]
    context = multiprocessing.get_context("spawn")  # a fresh interpreter: no state forked from this one
    with ProcessPoolExecutor(max_workers=min(args.workers, len(jobs)), mp_context=context,
                             initializer=_warm_up) as pool:
        futures = [pool.submit(run_one, name, way, budget, args.seed) for name, way in jobs]
        print("| case | way | solved | f | seconds | CPU s |")
        print("|---|---|---|---|---|---|", flush=True)
        rows = []
        for future in futures:  # in submission order, printed as they finish
            r = future.result()
            rows.append(r)
            f = "-" if r["f"] is None else f"{r['f']:.3f}"
            print(f"| {r['case']} | {r['way']} | {'no' if r['f'] is None else 'yes'} | {f} | "
                  f"{r['seconds']:.2f} | {r['cpu']:.2f} |", flush=True)
    misses = missed(rows)
    by_way = {w: sum(r["f"] is not None for r in rows if r["way"] == w) for w in ways}
    print("\nsolved: " + ", ".join(f"{w} {n}/{len(names)}" for w, n in by_way.items()))
    print(f"every way solves every case the default solves: {'no' if misses else 'yes'}"
          + (" (not: " + ", ".join(f"{w} on {c}" for c, w in misses) + ")" if misses else ""))
    if args.json:
        args.json.write_text(json.dumps({"budget": budget, "seed": args.seed, "runs": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
