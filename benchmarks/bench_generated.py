#!/usr/bin/env python3
"""HABCGA-v0 on generated maps: reset time by map side, with the default and the paired reward.

    python benchmarks/bench_generated.py [--preset fast] [--generations 100] [--seeds 2] [--sides 200 500 1000]

Prints a Markdown table of medians over ``seeds`` maps of every kind per side: the whole ``reset``
with ``reward="improvement"`` and with ``reward="paired"`` (which also plays the paper policy's
episode), the part of the former spent outside the RRT* population (map, endpoints, problem,
observation), the RRT* population itself, and one episode of random actions after the reset.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import gymnasium as gym  # noqa: E402

import habc_gym  # noqa: E402,F401  (registers HABCGA-v0)
from habc_gym.grid.generate import KINDS  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="fast", help="planner preset (configs/planner)")
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument("--seeds", type=int, default=2, help="maps of each kind per side")
    parser.add_argument("--sides", type=int, nargs="*", default=[200, 500, 1000])
    args = parser.parse_args()
    warm = gym.make("HABCGA-v0", instances="generated", generated={"sides": 200}, preset=args.preset, generations=2,
                    reward="paired")
    warm.reset(seed=0)  # numba caches and imports
    print(f"preset {args.preset}, {args.generations} generations, {args.seeds} maps of each of {len(KINDS)} kinds "
          "per side; medians in ms")
    print()
    print("| side | reset | reset, paired | of which map and problem | of which RRT* population "
          "| episode, random actions |")
    print("|---|---|---|---|---|---|")
    med = statistics.median
    for side in args.sides:
        plain, paired, outside, init, episode = [], [], [], [], []
        for reward, times in (("improvement", plain), ("paired", paired)):
            env = gym.make("HABCGA-v0", instances="generated", generated={"sides": side}, preset=args.preset,
                           generations=args.generations, reward=reward)
            for seed in range(args.seeds * len(KINDS)):
                t0 = time.perf_counter()
                _, info = env.reset(seed=seed)
                times.append(1e3 * (time.perf_counter() - t0))
                if reward == "paired":
                    continue
                init.append(1e3 * info["init_seconds"])
                outside.append(times[-1] - init[-1])
                t0 = time.perf_counter()
                done = False
                while not done:
                    _, _, done, _, _ = env.step(env.action_space.sample())
                episode.append(1e3 * (time.perf_counter() - t0))
        print(f"| {side} | {med(plain):.0f} | {med(paired):.0f} | {med(outside):.0f} | {med(init):.0f} | "
              f"{med(episode):.0f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
