"""Evaluate a learned policy against the paper's settings, random actions and the best static setting.

    python agents/evaluate.py [--model agents/policies/ppo_habcga.zip] [--split test] [--seeds 5]
                              [--generations 100] [--static P_C P_M STAG_MAX] [--out DIR]

Every policy plays the same (instance, seed) episodes with the same generation budget: the seed
fixes the RRT* initial population, so the runs are paired. Policies:

- ``learned``: the model (deterministic actions; the shipped ``agents/policies/ppo_habcga.zip`` by
  default);
- ``paper``: ``p_c`` 0.6, ``p_m`` 0.8, ``stag_max`` 15 at every generation;
- ``random``: uniform actions from a generator seeded with the episode's seed;
- ``static``: the best fixed setting of :data:`SEARCH_GRID` by mean relative improvement
  ``(f0 - f) / f0`` on the *train* split (``--search-seeds`` seeds from 1000), unless ``--static``
  gives one.

Output (``--out``, default ``logs/eval/<n>``): ``table.md`` (printed too): per instance the mean and
best final ``f`` per policy and RPI (paper Eq. 12, ``100 (f_c - f_b) / f_b`` with ``f_b`` the best
mean among the compared policies on that instance), a row of means, the Wilcoxon signed-rank test
of learned vs paper (and vs static) over the paired final ``f``; ``results.json`` (every run's final
``f`` from ``planner.result()``, path metrics, curve, settings, seconds); ``convergence.png``
(mean over runs of best ``f`` / initial best ``f`` per generation, one line per policy).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from habc_gym.budget import EPISODE_GENERATIONS
from habc_gym.envs.control import action_params, policy_action_set
from habc_gym.envs.rollout import Episode, run_episode
from habc_gym.errors import InputError
from habc_gym.rl import SHIPPED_MODEL, check_spaces, load_model
from habc_gym.rl.args import ArgParser, int_at_least, next_folder, parse_kwargs_tokens, run_main

__all__ = ["POLICIES", "SEARCH_GRID", "SEARCH_SEED", "build_parser", "evaluate", "main", "markdown_table"]

POLICIES = ("learned", "paper", "random", "static")
"""The compared policies, in table order."""
_PC, _PM, _STAG = (_p.default for _p in action_params("basic"))  # the paper's, as declared
SEARCH_GRID: tuple[tuple[float, float, int], ...] = (
    (_PC, _PM, _STAG),   # the paper's
    (0.3, _PM, _STAG),
    (1.0, _PM, _STAG),
    (_PC, 0.3, _STAG),
    (_PC, 1.0, _STAG),
    (_PC, _PM, 10),
    (_PC, _PM, 30),
    (0.3, 0.5, 30),
    (1.0, 1.0, 10),
    (0.2, 0.2, 50),
)
"""``(p_c, p_m, stag_max)`` settings tried by the static search: the paper's (the declared
defaults) first, then each changed alone, then three far corners."""
SEARCH_SEED = 1000
"""First seed of the static search (the test seeds start at ``--first-seed``, 0 by default)."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser."""
    p = ArgParser(prog="evaluate", description="Compare a learned HABC-GA policy with fixed and random ones.")
    p.add_argument("--model", type=Path, default=SHIPPED_MODEL, help=f"trained .zip (default {SHIPPED_MODEL.name})")
    p.add_argument("--algo", choices=("ppo", "sac", "a2c"), help="algorithm of --model (default: detected)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--split", default="test", help="instance split of configs/splits.yml (default test)")
    where.add_argument("--instances", nargs="+", help="instance names (instead of --split)")
    p.add_argument("--seeds", type=int_at_least(1), default=5, help="seeds per instance (default 5)")
    p.add_argument("--first-seed", type=int_at_least(0), default=0, help="first seed (default 0)")
    p.add_argument("--generations", type=int_at_least(1),
                   help=f"generation budget (default: the env's, {EPISODE_GENERATIONS})")
    p.add_argument("--static", nargs=3, type=float, metavar=("P_C", "P_M", "STAG_MAX"),
                   help="the static setting to compare (skips the search)")
    p.add_argument("--search-split", default="train", help="split searched for the static setting (default train)")
    p.add_argument("--search-seeds", type=int_at_least(1), default=2, help="seeds per instance in the search (2)")
    p.add_argument("--policies", nargs="+", choices=POLICIES, default=list(POLICIES),
                   help="policies to compare (default all)")
    p.add_argument("--env-kwargs", nargs="+", metavar="YAML",
                   help="other HABCGA-v0 keyword arguments (preset, config); instances and generations are set here")
    p.add_argument("--out", type=Path, help="output folder (default logs/eval/<n>)")
    p.add_argument("--torch-threads", type=int_at_least(1), default=1, help="torch CPU threads (default 1)")
    p.add_argument("--quiet", action="store_true", help="print only the table")
    return p


def _record(episode: Episode) -> dict[str, Any]:
    """An episode as a ``results.json`` run: ``f0``, the final exact ``objective`` and path metrics,
    counters, ``curve`` and ``settings`` (the settings applied at each generation, as lists in
    action order)."""
    result = episode.result
    return {"instance": episode.instance, "seed": episode.seed, "f0": episode.f0, "objective": result.objective,
            "length": result.length, "mindis": result.mindis, "smoothness": result.smoothness,
            "vertices": result.vertices, "generations": result.generations, "evaluations": result.evaluations,
            "seconds": result.seconds, "curve": episode.curve,
            "settings": [list(step.values()) for step in episode.schedule]}


def _episodes(envs: dict[str, Any], make_policy: Any, seeds: Sequence[int]) -> list[dict[str, Any]]:
    return [_record(run_episode(env, make_policy(seed), seed)) for env in envs.values() for seed in seeds]


def _make_envs(names: Sequence[str], generations: int, action_set: str, env_kwargs: dict) -> dict[str, Any]:
    from habc_gym.envs.habcga_env import HABCGAEnv

    return {name: HABCGAEnv(instances=[name], generations=generations, action_set=action_set, **env_kwargs)
            for name in names}


def _wilcoxon(a: Sequence[float], b: Sequence[float]) -> float:
    """Two-sided Wilcoxon signed-rank p-value of paired samples (1.0 when all pairs tie, nan if undefined)."""
    from scipy.stats import wilcoxon

    diff = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    if not np.any(diff != 0):
        return 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return float(wilcoxon(a, b).pvalue)
        except ValueError:
            return math.nan


def markdown_table(runs: dict[str, list[dict[str, Any]]], instances: Sequence[str]) -> tuple[str, dict]:
    """The per-instance table (mean, best, RPI per policy, then a row of means) and its numbers."""
    names = list(runs)
    rows, numbers = [], {}
    for inst in instances:
        stats = {}
        for name in names:
            f = [r["objective"] for r in runs[name] if r["instance"] == inst]
            stats[name] = (float(np.mean(f)), float(np.min(f)))
        f_b = min(mean for mean, _ in stats.values())
        numbers[inst] = {name: {"mean": m, "best": b, "rpi": 100.0 * (m - f_b) / f_b} for name, (m, b) in stats.items()}
    header = ["Instance"] + [f"{n} {k}" for n in names for k in ("mean", "best", "RPI")]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] + ["---:"] * (3 * len(names))) + "|"]
    for inst in instances:
        cells = [inst]
        best_rpi = min(numbers[inst][n]["rpi"] for n in names)
        for n in names:
            v = numbers[inst][n]
            rpi = f"{v['rpi']:.2f}"
            cells += [f"{v['mean']:.4f}", f"{v['best']:.4f}", f"**{rpi}**" if v["rpi"] == best_rpi else rpi]
        rows.append("| " + " | ".join(cells) + " |")
    means = ["**mean**"]
    for n in names:
        for k in ("mean", "best", "rpi"):
            means.append(f"{np.mean([numbers[i][n][k] for i in instances]):.{2 if k == 'rpi' else 4}f}")
    rows.append("| " + " | ".join(means) + " |")
    return "\n".join(lines + rows), numbers


def _comparison(runs: dict[str, list[dict]], a: str, b: str) -> tuple[str, dict]:
    fa = [r["objective"] for r in runs[a]]
    fb = [r["objective"] for r in runs[b]]
    wins = sum(x < y for x, y in zip(fa, fb, strict=True))
    ties = sum(x == y for x, y in zip(fa, fb, strict=True))
    p = _wilcoxon(fa, fb)
    text = (f"Wilcoxon signed-rank, {a} vs {b} over {len(fa)} paired (instance, seed) final f: "
            f"p = {p:.4g}; {a} better in {wins}/{len(fa)} pairs, tied {ties}, worse {len(fa) - wins - ties}.")
    return text, {"p_value": None if math.isnan(p) else p, "pairs": len(fa), "wins": wins, "ties": ties,
                  "losses": len(fa) - wins - ties}


def _plot(runs: dict[str, list[dict]], labels: dict[str, str], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    styles = {"learned": ("-", 2.0), "paper": ("--", 1.6), "random": (":", 1.6), "static": ("-.", 1.6)}
    for name, records in runs.items():
        curve = np.mean(np.array([r["curve"] for r in records]), axis=0)
        style, width = styles.get(name, ("-", 1.6))
        ax.plot(np.arange(len(curve)), curve, style, label=labels[name], linewidth=width)
    ax.set_xlabel("generation")
    ax.set_ylabel("best f / initial best f (mean over runs)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _say(quiet: bool, text: str) -> None:
    if not quiet:
        print(text, file=sys.stderr, flush=True)


@dataclass
class _Setup:
    """An evaluation, resolved from the command line."""

    args: argparse.Namespace
    instances: tuple[str, ...]
    generations: int
    seeds: list[int]
    env_kwargs: dict[str, Any]
    policies: list[str]


def _resolve_setup(args: argparse.Namespace) -> _Setup:
    """Instances, generation budget, seeds, env kwargs and policies from the arguments.

    Raises:
        InputError: an unknown split or instance, bad ``--env-kwargs`` or a non-integer ``--static`` stag_max.
    """
    from habc_gym.envs.habcga_env import DEFAULT_GENERATIONS
    from habc_gym.envs.splits import get_split
    from habc_gym.instances import get_instance

    instances = tuple(get_instance(n).name for n in args.instances) if args.instances else get_split(args.split)
    env_kwargs = parse_kwargs_tokens(args.env_kwargs, "--env-kwargs")
    for key in ("instances", "generations", "action_set", "policy"):
        if key in env_kwargs:
            raise InputError(f"--env-kwargs: {key!r} is set by evaluate (use --instances/--split, --generations)")
    if args.static is not None and not float(args.static[2]).is_integer():
        raise InputError(f"--static: stag_max {args.static[2]!r}, expected an integer")
    return _Setup(args, instances, args.generations or DEFAULT_GENERATIONS,
                  list(range(args.first_seed, args.first_seed + args.seeds)), env_kwargs,
                  [p for p in POLICIES if p in args.policies])


def _search_static(setup: _Setup, action_set: str) -> tuple[Any, list[dict[str, Any]]]:
    """The best :data:`SEARCH_GRID` setting by mean relative improvement on the search split, and
    every setting's scores."""
    from habc_gym.envs.control import StaticPolicy
    from habc_gym.envs.splits import get_split

    args = setup.args
    train_names = get_split(args.search_split)
    overlap = sorted(set(train_names) & set(setup.instances))
    if overlap:
        _say(args.quiet, f"warning: the static search split shares {', '.join(overlap)} with the evaluation")
    search_envs = _make_envs(train_names, setup.generations, action_set, setup.env_kwargs)
    search_seeds = list(range(SEARCH_SEED, SEARCH_SEED + args.search_seeds))
    _say(args.quiet, f"static search: {len(SEARCH_GRID)} settings x {len(train_names)} {args.search_split} "
                     f"instances x {len(search_seeds)} seeds, {setup.generations} generations")
    search: list[dict[str, Any]] = []
    try:
        for p_c, p_m, stag in SEARCH_GRID:
            candidate = StaticPolicy(p_c, p_m, stag, source=action_set)
            records = _episodes(search_envs, lambda _s, c=candidate: c, search_seeds)
            score = float(np.mean([(r["f0"] - r["objective"]) / r["f0"] for r in records]))
            search.append({"p_c": p_c, "p_m": p_m, "stag_max": stag, "relative_improvement": score,
                           "mean_f": float(np.mean([r["objective"] for r in records])),
                           "seconds": float(sum(r["seconds"] for r in records))})
            _say(args.quiet, f"  p_c={p_c:g} p_m={p_m:g} stag_max={stag}: mean relative improvement {score:.4f}")
    finally:
        for env in search_envs.values():
            env.close()
    best = max(search, key=lambda s: s["relative_improvement"])
    return StaticPolicy(best["p_c"], best["p_m"], best["stag_max"], source=action_set), search


def _static_policy(setup: _Setup, action_set: str) -> tuple[Any, list[dict[str, Any]]]:
    """The ``static`` policy (``--static``, or the search's best) and the search's scores (none if given)."""
    from habc_gym.envs.control import StaticPolicy

    args = setup.args
    if args.static is not None:
        p_c, p_m, stag = args.static
        static, search = StaticPolicy(p_c, p_m, int(stag), source=action_set), []
    else:
        static, search = _search_static(setup, action_set)
    print(f"static setting: p_c={static.values['p_c']:g} p_m={static.values['p_m']:g} "
          f"stag_max={static.values['stag_max']}" + (" (given)" if args.static is not None else
                                                      f" (best of {len(SEARCH_GRID)} on {args.search_split})"))
    return static, search


def _play(setup: _Setup, envs: dict[str, Any], model: Any, static: Any, action_set: str) -> dict[str, list[dict]]:
    """Every wanted policy on every (instance, seed) of the evaluation: the runs by policy."""
    from habc_gym.envs.control import PaperPolicy, RandomPolicy

    makers = {
        "learned": lambda _s: model,
        "paper": lambda _s: PaperPolicy(action_set),
        "random": lambda s: RandomPolicy(seed=s, source=action_set),
        "static": lambda _s: static,
    }
    runs: dict[str, list[dict[str, Any]]] = {}
    for name in setup.policies:
        t0 = time.perf_counter()
        runs[name] = _episodes(envs, makers[name], setup.seeds)
        _say(setup.args.quiet, f"{name}: {len(runs[name])} runs in {time.perf_counter() - t0:.0f} s")
    return runs


def _notes(setup: _Setup, runs: dict[str, list[dict]], labels: dict[str, str], params: Sequence[str],
           has_model: bool) -> tuple[list[str], dict[str, Any]]:
    """The lines printed under the table, and the statistical tests (learned vs paper and static)."""
    seeds = setup.seeds
    notes = [f"{len(setup.instances)} instances x {len(seeds)} seeds (seeds {seeds[0]}..{seeds[-1]}), "
             f"{setup.generations} generations; final f exact; RPI by Eq. 12 against the best mean per instance."]
    if has_model:
        notes.append(f"learned: {setup.args.model}")
    if "static" in labels:
        notes.append(f"{labels['static']}")
    if "learned" in runs:
        chosen = np.array([step for r in runs["learned"] for step in r["settings"]], dtype=float)
        notes.append("learned settings over all its generations: " + ", ".join(
            f"{n} mean {chosen[:, i].mean():.3g} (range {chosen[:, i].min():.3g}..{chosen[:, i].max():.3g})"
            for i, n in enumerate(params)))
    tests = {}
    for other in ("paper", "static"):
        if "learned" in runs and other in runs:
            text, tests[f"learned_vs_{other}"] = _comparison(runs, "learned", other)
            notes.append(text)
    return notes, tests


def _write_outputs(setup: _Setup, out: Path, runs: dict[str, list[dict]], static: Any, search: list[dict],
                   model: Any, action_set: str, params: Sequence[str], started: float) -> None:
    """Print the table and write ``table.md``, ``convergence.png`` and ``results.json``."""
    args, instances, seeds = setup.args, setup.instances, setup.seeds
    table, numbers = markdown_table(runs, instances)
    labels = {n: n for n in runs}
    if static is not None:
        labels["static"] = (f"static (p_c={static.values['p_c']:g}, p_m={static.values['p_m']:g}, "
                            f"stag_max={static.values['stag_max']})")
    notes, tests = _notes(setup, runs, labels, params, model is not None)
    seconds = {n: float(np.mean([r["seconds"] for r in rs])) for n, rs in runs.items()}
    evaluations = {n: float(np.mean([r["evaluations"] for r in rs])) for n, rs in runs.items()}
    notes.append("cost per run (planner seconds incl. RRT* initialisation; objective evaluations): "
                 + ", ".join(f"{n} {seconds[n]:.2f} s, {evaluations[n]:.0f}" for n in runs))
    text = table + "\n\n" + "\n".join(f"- {n}" for n in notes) + "\n"
    print(text)
    (out / "table.md").write_text(text, encoding="utf-8")
    _plot(runs, labels, out / "convergence.png",
          f"{args.split if not args.instances else ', '.join(instances)}: {len(instances)} instances x "
          f"{len(seeds)} seeds, {setup.generations} generations")
    data = {
        "model": str(args.model) if model is not None else None, "instances": list(instances), "seeds": seeds,
        "generations": setup.generations, "action_set": action_set, "env_kwargs": setup.env_kwargs,
        "static": dict(static.values) if static is not None else None, "static_search": search,
        "table": numbers, "tests": tests, "mean_seconds": seconds, "mean_evaluations": evaluations,
        "wall_seconds": time.perf_counter() - started, "runs": runs,
    }
    (out / "results.json").write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    _say(args.quiet, f"wrote {out / 'table.md'}, {out / 'results.json'}, {out / 'convergence.png'}")


def evaluate(argv: list[str]) -> Path:
    """Parse ``argv``, run every policy on every (instance, seed), write the outputs; returns the folder.

    Steps: resolve the setup, load the model and build one env per instance, find the static
    setting, play every policy, write the table, figure and results.

    Raises:
        InputError: bad arguments, a missing or mismatched model, an unknown split or instance.
    """
    args = build_parser().parse_args(argv)
    setup = _resolve_setup(args)

    import torch

    torch.set_num_threads(args.torch_threads)
    model = load_model(args.model, algo=args.algo) if "learned" in setup.policies else None
    action_set = policy_action_set(model) if model is not None else "basic"
    envs = _make_envs(setup.instances, setup.generations, action_set, setup.env_kwargs)
    try:
        params = [p.name for p in next(iter(envs.values())).action_params]
        if model is not None:
            check_spaces(model, next(iter(envs.values())), args.model)
        out = args.out if args.out is not None else next_folder(Path("logs") / "eval")
        out.mkdir(parents=True, exist_ok=True)
        started = time.perf_counter()
        static, search = _static_policy(setup, action_set) if "static" in setup.policies else (None, [])
        runs = _play(setup, envs, model, static, action_set)
        _write_outputs(setup, out, runs, static, search, model, action_set, params, started)
    finally:
        for env in envs.values():
            env.close()
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point (``agents/evaluate.py``, ``habc-gym evaluate``); returns the exit status."""
    return run_main(lambda a: (evaluate(a), 0)[1], argv)


if __name__ == "__main__":
    sys.exit(main())
