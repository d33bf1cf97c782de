#!/usr/bin/env python3
"""Do seconds budgets hold? Seconds used / S for S in {0.2, 1, 5} on the shipped maps.

    python benchmarks/bench_budget.py                          # fast, S = 0.2 1 5, every case
    python benchmarks/bench_budget.py --presets paper fast --budgets 1 5
    python benchmarks/bench_budget.py --cases A_MD maze-1 random35-1 --json budget.json

Cases: the 24 instances (maps A-F), two scenarios each of ``maps/maze512-1-0.map`` (1 px
corridors) and ``maps/random512-35-1.map`` (35 % random obstacles, 1 px gaps), and the ROS map
``maps/willow-2010-02-18-0.10.yaml`` (their endpoints: ``benchmarks/cases.py``, which also has
``turtlebot3``). Each run is ``habc_gym.plan(..., seconds=S)`` in this one
process, after :func:`habc_gym.warm_up` (so no run pays for loading the compiled kernels), seed 1.
``used/S`` is the run's ``seconds`` (the whole call: problem, initial population, search,
polish) over S; a run holds its budget when ``seconds <= 1.05 S + 0.05``. ``f/bound`` divides
``f`` by the corridor lower bound of ``habc-gym bound``. A run that finds no path in time shows ``-``
(exit 3 from the CLI). Timings depend on the machine and its load: read them as such.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import habc_gym  # noqa: E402
from benchmarks.cases import NARROW, case  # noqa: E402
from habc_gym.bound import lower_bound  # noqa: E402
from habc_gym.errors import NoFeasiblePath  # noqa: E402
from habc_gym.instances import INSTANCE_NAMES  # noqa: E402
from habc_gym.problem import Problem  # noqa: E402

#: the default cases (``benchmarks/cases.py`` holds their maps, starts and goals)
CASES = (*INSTANCE_NAMES, *NARROW, "willow")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--presets", nargs="+", default=["fast"])
    parser.add_argument("--budgets", type=float, nargs="+", default=[0.2, 1.0, 5.0])
    parser.add_argument("--cases", nargs="+", default=list(CASES))
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    habc_gym.warm_up()
    head = " | ".join(f"used/S @{s:g}s | f/bound @{s:g}s" for s in args.budgets)
    print(f"| case | preset | {head} |")
    print("|---|---|" + "---|" * (2 * len(args.budgets)))
    rows = []
    for name in args.cases:
        grid, start, goal = case(name)
        for preset in args.presets:
            row = {"case": name, "preset": preset}
            for s in args.budgets:
                gc.collect()  # no run pays for the garbage of the one before
                t = time.perf_counter()
                try:
                    r = habc_gym.plan(grid, start, goal, preset=preset, seconds=s, seed=args.seed)
                    row[s] = {"seconds": r.seconds, "init": r.init_seconds, "gens": r.generations,
                              "f": r.objective}
                except NoFeasiblePath:
                    row[s] = {"seconds": time.perf_counter() - t, "init": None, "gens": 0, "f": None}
            rows.append(row)
        # the bound after the timed runs: computed just before a run, it slowed that run (at
        # 0.25 s on willow2x-w1, f 6.10 instead of 4.31: its corridor left unpolished)
        bound = lower_bound(Problem(grid, start, goal)).objective
        for row in rows[len(rows) - len(args.presets):]:
            row["bound"] = bound
            cells = " | ".join(
                f"{row[s]['seconds'] / s:.2f}{'' if row[s]['seconds'] <= 1.05 * s + 0.05 else ' (!)'} | "
                + ("-" if row[s]["f"] is None else f"{row[s]['f'] / bound:.3f}") for s in args.budgets)
            print(f"| {name} | {row['preset']} | {cells} |", flush=True)
    print()
    for preset in args.presets:
        for s in args.budgets:
            mine = [r[s] for r in rows if r["preset"] == preset]
            used = [m["seconds"] / s for m in mine]
            held = sum(m["seconds"] <= 1.05 * s + 0.05 for m in mine)
            inits = [m["init"] for m in mine if m["init"] is not None]
            print(f"{preset} S={s:g}: held {held}/{len(mine)}, used/S median {statistics.median(used):.2f} "
                  f"max {max(used):.2f}, init median {statistics.median(inits) if inits else math.nan:.3f} s "
                  f"max {max(inits) if inits else math.nan:.3f} s, "
                  f"solved {sum(m['f'] is not None for m in mine)}/{len(mine)}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1, default=str) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
