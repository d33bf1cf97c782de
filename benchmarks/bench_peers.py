#!/usr/bin/env python3
"""Every registered algorithm (HABC-GA, its ablations, the peers, RRT*, OMPL) on a few instances
under one wall-clock budget: a quick look, not the paper's protocol (use ``habc-gym experiment``).

    python benchmarks/bench_peers.py [--instances A_MD D_SD F_HA] [--seconds 2] [--seed 0] [--algorithms ...]

Prints a Markdown table: ``f`` of the returned path, its vertex count and the generations run,
or why there is no path (``no path``: none found in the budget; ``no ompl``: the extra is missing).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from habc_gym.algorithms import run_algorithm  # noqa: E402
from habc_gym.budget import Budget  # noqa: E402
from habc_gym.errors import InputError, NoFeasiblePath  # noqa: E402
from habc_gym.instances import get_instance, instance_grid  # noqa: E402
from habc_gym.problem import Problem  # noqa: E402

ALGORITHMS = ("HABC-GA", "HABC-GA:fast", "HABC-GA_NG", "HABC-GA_WO", "HABC-GA_NB", "HABC-GA_ND", "PSO-MFB",
              "PSO-SA", "IAACO", "IMOABC", "SPSFA", "RRT*", "OMPL-RRTstar", "OMPL-InformedRRTstar",
              "OMPL-BITstar", "OMPL-PRMstar")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", nargs="+", default=["A_MD", "D_SD", "F_HA"])
    parser.add_argument("--seconds", type=float, default=2.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--algorithms", nargs="+", default=list(ALGORITHMS))
    args = parser.parse_args()
    problems = {n: Problem(instance_grid(n), get_instance(n).start, get_instance(n).goal) for n in args.instances}
    print(f"f (vertices, generations) after {args.seconds:g} s, seed {args.seed}\n")
    print("| algorithm | " + " | ".join(args.instances) + " |")
    print("|---|" + "---|" * len(args.instances))
    for name in args.algorithms:
        cells = []
        for problem in problems.values():
            try:
                r = run_algorithm(name, problem, Budget(seconds=args.seconds), args.seed)
                cells.append(f"{r.objective:.3f} ({r.vertices} v, {r.generations} g)")
            except NoFeasiblePath:
                cells.append("no path")
            except InputError as exc:
                cells.append("no ompl" if "ompl" in str(exc) else f"error: {exc}")
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
