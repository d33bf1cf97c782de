#!/usr/bin/env python3
"""What the vertex density costs: vertices per px and ``f`` of the default path against the
polished path it comes from, with the fewest vertices any path of the same turns could have.

    python benchmarks/bench_vertices.py                      # the real-map cases and the 24 instances
    python benchmarks/bench_vertices.py --cases maze4 willow-w2 --checks 5000000

Each case is planned twice with ``fast`` at a checks budget (deterministic: the same numbers on
any machine and load), seed 1: once with ``vertex_density: null`` (the polished path, its
redundant vertices dropped) and once with the default (``vertex_density: 1.0``,
``vertex_max_rise: 0.001``). Columns: the path's length ``L``; vertices per px of ``L`` of the
polished path and of the default one; ``f`` of the default over ``f`` of the polished one; and
``T / (theta + 0.001 f) / L``, where ``T`` is the sum of the polished path's turns and ``theta``
its largest: a polyline whose turns add up to ``T`` and whose largest turn is at most ``theta'``
has at least ``T / theta'`` vertices, and a path within 0.1 % of ``f`` cannot turn more than
``theta + 0.001 f`` at a vertex (smoothness weight 1). Where that column exceeds 1, a path this
close to the polished one's ``f`` needs more vertices than the density (unless a path of fewer
turns in all exists).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import habc_gym  # noqa: E402
from benchmarks.cases import NARROW, WIDE, case  # noqa: E402
from habc_gym.geometry import kernels  # noqa: E402
from habc_gym.instances import INSTANCE_NAMES  # noqa: E402

CASES = (*WIDE, *NARROW, "8room-1", "8room-2", "maze4", *INSTANCE_NAMES)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=list(CASES))
    ap.add_argument("--checks", type=int, default=12_500_000, help="the checks budget of each run (default 12.5 M)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    print(f"fast, {args.checks / 1e6:g} M checks, seed {args.seed}\n")
    print("| case | L px | vertices / px, polished | vertices / px, default | f default / f polished "
          "| T / (theta + 0.001 f) / L |")
    print("|---|---|---|---|---|---|")
    ratios, dens = [], []
    for name in args.cases:
        grid, start, goal = case(name)
        runs = [habc_gym.plan(grid, start, goal, preset="fast", checks=args.checks, seed=args.seed, **extra)
                for extra in ({"vertex_density": None}, {})]
        dense, default = runs
        turns = kernels.turn_angles(np.ascontiguousarray(dense.path, dtype=np.float64))
        need = float(turns.sum()) / (dense.smoothness + 1e-3 * dense.objective) / dense.length
        ratio = default.objective / dense.objective
        ratios.append(ratio)
        dens.append(len(default.path) / dense.length)
        print(f"| {name} | {dense.length:.0f} | {len(dense.path) / dense.length:.2f} | {dens[-1]:.2f} "
              f"| {ratio:.5f} | {need:.2f} |", flush=True)
    geo = math.exp(statistics.fmean(math.log(r) for r in ratios))
    print(f"\nf default / f polished: geo-mean {geo:.5f}, max {max(ratios):.5f}; "
          f"vertices / px <= 1.2 on {sum(d <= 1.2 for d in dens)} of {len(dens)} cases")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
