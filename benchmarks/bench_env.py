#!/usr/bin/env python3
"""HABCGA-v0 throughput: env steps/s (random actions, paper policy; one process and a vector env
of 2), the bare planner's generations/s on the same episodes, and PPO training steps/s.

    python benchmarks/bench_env.py [--instances B_MD E_VA ...] [--episodes 3] [--generations 100] [--preset fast]
    python benchmarks/bench_env.py --preset fast --random-only --clock cpu    # env steps/s on a busy machine

Prints a Markdown table of medians over episodes. The wrapper's cost is the share of each env
step spent outside the planner's generation (observation, reward, info, action checks), timed
inside the same steps; ``bare gen/s`` is the planner alone on the same seeds, for scale.
``--random-only`` measures the env with random actions alone (its median and slowest episode).
``--clock cpu`` times with this process's CPU time (``time.process_time``) instead of the wall
clock: the figure to read on a machine other work shares. The async vector env's steps run in
worker processes, so under ``--clock cpu`` its column is left out (``-``).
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
import numpy as np  # noqa: E402

import habc_gym  # noqa: E402  (registers HABCGA-v0)
from habc_gym.budget import Budget  # noqa: E402
from habc_gym.config import preset as load_preset  # noqa: E402
from habc_gym.errors import HabcError  # noqa: E402
from habc_gym.instances import get_instance, instance_grid  # noqa: E402
from habc_gym.planner import HABCGA  # noqa: E402
from habc_gym.problem import Problem  # noqa: E402

#: the clock every figure is timed with (``--clock``): wall time or this process's CPU time
clock = time.perf_counter


def _timed(step, spent: list[float]):
    """``step`` adding its wall time to ``spent[0]``."""
    def timed(**settings: float) -> object:
        t0 = clock()
        out = step(**settings)
        spent[0] += clock() - t0
        return out
    return timed


def env_rate(name: str, generations: int, episodes: int, paper: bool,
             preset: str = "paper") -> tuple[float, float, float]:
    """Median env steps/s over episodes (reset excluded: it builds the RRT* population), the
    median share of the step's time spent outside the planner's generation (the wrapper's cost),
    timed inside the same steps, and the steps/s of the slowest episode."""
    env = gym.make("HABCGA-v0", instances=[name], generations=generations, controller="preset" if paper else "agent",
                   preset=preset)
    rates, shares = [], []
    for ep in range(episodes):
        env.reset(seed=ep)
        env.action_space.seed(ep)
        actions = [env.action_space.sample() for _ in range(generations)]
        planner = env.unwrapped.planner
        spent = [0.0]
        planner.step = _timed(planner.step, spent)
        t = clock()
        for a in actions:
            env.step(a)
        total = clock() - t
        rates.append(generations / total)
        shares.append(1.0 - spent[0] / total)
    env.close()
    return statistics.median(rates), statistics.median(shares), min(rates)


def bare_rate(name: str, generations: int, episodes: int, preset: str = "paper") -> float:
    """Median generations/s of the bare planner on the same seeds and settings."""
    inst = get_instance(name)
    problem = Problem(instance_grid(name), inst.start, inst.goal)
    rates = []
    for ep in range(episodes):
        planner = HABCGA(problem, load_preset(preset), Budget(generations=generations), rng=np.random.default_rng(ep))
        planner.initialise()
        t = clock()
        while planner.has_next():
            planner.step()
        rates.append(generations / (clock() - t))
    return statistics.median(rates)


def vec_rate(name: str, generations: int, mode: str, preset: str = "paper") -> float:
    """Steps/s (summed over both envs) of a vector env of 2 with random actions, resets excluded."""
    envs = gym.make_vec("HABCGA-v0", num_envs=2, vectorization_mode=mode, instances=[name], generations=generations,
                        preset=preset)
    envs.reset(seed=0)
    envs.action_space.seed(0)
    steps = generations - 1  # stay inside the first episode (no autoreset in the timing)
    t = clock()
    for _ in range(steps):
        envs.step(envs.action_space.sample())
    rate = 2 * steps / (clock() - t)
    envs.close()
    return rate


def ppo_rate(name: str, generations: int, timesteps: int, preset: str = "paper") -> float:
    """PPO (MlpPolicy, one env) training steps/s, resets included."""
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    env = gym.make("HABCGA-v0", instances=[name], generations=generations, preset=preset)
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=64, n_epochs=4, seed=0, device="cpu", verbose=0)
    t = clock()
    model.learn(total_timesteps=timesteps)
    return timesteps / (clock() - t)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instances", nargs="*", default=["A_MD", "B_MD", "C_SD", "E_VA"])
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--ppo-steps", type=int, default=1024)
    parser.add_argument("--preset", default="paper", help="planner preset of every run (configs/planner)")
    parser.add_argument("--random-only", action="store_true", help="only the env with random actions")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                        help="wall time (default) or this process's CPU time")
    args = parser.parse_args()
    global clock
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    load_preset(args.preset)  # a bad name fails here, before any output
    habc_gym.warm_up()  # load every compiled kernel, so that no timed step pays for loading one
    env_rate(args.instances[0], 3, 1, False, args.preset)
    print(f"preset {args.preset}, {args.generations}-generation episodes, {args.episodes} per instance, "
          f"{args.clock} clock\n")
    if args.random_only:
        print("| instance | env random steps/s (median) | slowest episode |")
        print("|---|---|---|")
        for name in args.instances:
            rand, _, slowest = env_rate(name, args.generations, args.episodes, False, args.preset)
            print(f"| {name} | {rand:.0f} | {slowest:.0f} |", flush=True)
        return 0
    print("| instance | bare gen/s | env paper steps/s | wrapper % of a step | env random steps/s | vec2 sync "
          "| vec2 async | PPO steps/s |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.instances:
        bare = bare_rate(name, args.generations, args.episodes, args.preset)
        paper, share, _ = env_rate(name, args.generations, args.episodes, True, args.preset)
        rand, _, _ = env_rate(name, args.generations, args.episodes, False, args.preset)
        sync = vec_rate(name, args.generations, "sync", args.preset)
        asyn = "-" if args.clock == "cpu" else f"{vec_rate(name, args.generations, 'async', args.preset):.0f}"
        ppo = ppo_rate(name, args.generations, args.ppo_steps, args.preset)
        print(f"| {name} | {bare:.0f} | {paper:.0f} | {100 * share:.1f} | {rand:.0f} | {sync:.0f} | "
              f"{asyn} | {ppo:.0f} |", flush=True)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except HabcError as exc:  # a bad preset, --set key or instance name: one line, no traceback
        sys.exit(f"error: {exc}")
