"""Evaluate a learned controller against the paper's settings, random actions and the best static setting.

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
from pathlib import Path
from typing import Any

import numpy as np

from habc_gym.budget import EPISODE_GENERATIONS
from habc_gym.control import action_params
from habc_gym.errors import InputError
from habc_gym.rl import SHIPPED_MODEL, ArgParser, check_spaces, load_model, run_main

__all__ = ["POLICIES", "SEARCH_GRID", "SEARCH_SEED", "build_parser", "evaluate", "main", "markdown_table",
           "policy_action_set", "run_episode"]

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
    p = ArgParser(prog="evaluate", description="Compare a learned HABC-GA controller with fixed and random ones.")
    p.add_argument("--model", type=Path, default=SHIPPED_MODEL, help=f"trained .zip (default {SHIPPED_MODEL.name})")
    p.add_argument("--algo", choices=("ppo", "sac", "a2c"), help="algorithm of --model (default: detected)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--split", default="test", help="instance split of configs/splits.yml (default test)")
    where.add_argument("--instances", nargs="+", help="instance names (instead of --split)")
    p.add_argument("--seeds", type=_int_at_least(1), default=5, help="seeds per instance (default 5)")
    p.add_argument("--first-seed", type=_int_at_least(0), default=0, help="first seed (default 0)")
    p.add_argument("--generations", type=_int_at_least(1),
                   help=f"generation budget (default: the env's, {EPISODE_GENERATIONS})")
    p.add_argument("--static", nargs=3, type=float, metavar=("P_C", "P_M", "STAG_MAX"),
                   help="the static setting to compare (skips the search)")
    p.add_argument("--search-split", default="train", help="split searched for the static setting (default train)")
    p.add_argument("--search-seeds", type=_int_at_least(1), default=2, help="seeds per instance in the search (2)")
    p.add_argument("--policies", nargs="+", choices=POLICIES, default=list(POLICIES),
                   help="policies to compare (default all)")
    p.add_argument("--env-kwargs", nargs="+", metavar="YAML",
                   help="other HABCGA-v0 keyword arguments (preset, config); instances and generations are set here")
    p.add_argument("--out", type=Path, help="output folder (default logs/eval/<n>)")
    p.add_argument("--torch-threads", type=_int_at_least(1), default=1, help="torch CPU threads (default 1)")
    p.add_argument("--quiet", action="store_true", help="print only the table")
    return p


def _int_at_least(low: int) -> Any:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected an integer >= {low}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{text!r}: expected an integer >= {low}")
        return value

    return parse


def policy_action_set(policy: Any) -> str:
    """The env action set a policy drives, from an SB3 model's action space or a ``habc_gym.control`` policy.

    ``"basic"`` when its action size matches no action set (the env's space check then names the
    mismatch) or when it declares nothing.
    """
    from habc_gym.control import ACTION_SETS, action_params

    sizes = {len(action_params(name)): name for name in ACTION_SETS}
    params = getattr(policy, "params", None)
    space = getattr(policy, "action_space", None)
    if space is not None:
        shape = getattr(space, "shape", None)
        size = int(shape[0]) if shape is not None and len(shape) == 1 else -1
    elif params is not None:
        size = len(params)
    else:
        size = -1
    return sizes.get(size, "basic")


def run_episode(env: Any, policy: Any, seed: int, instance: str | None = None) -> dict[str, Any]:
    """One deterministic episode of ``policy`` on ``env`` (an ``HABCGAEnv``) from ``reset(seed=seed)``.

    Returns:
        A record: ``f0`` and the final ``objective`` (exact, from ``planner.result()``), ``length``,
        ``mindis``, ``smoothness``, ``vertices``, ``evaluations``, ``seconds`` (planner wall time),
        ``curve`` (exact best ``f`` / ``f0`` after each generation, entry 0 = 1) and ``settings``
        (the settings applied at each generation, as lists in action order).
    """
    options = {"instance": instance} if instance is not None else None
    obs, info = env.reset(seed=seed, options=options)
    f0 = float(info["best_objective"])
    curve, settings = [1.0], []
    names = [p.name for p in env.unwrapped.action_params]
    done = False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        curve.append(float(info["best_objective"]) / f0)
        settings.append([info["settings"][n] for n in names])
    result = env.unwrapped.planner.result()
    return {"instance": info["instance"], "seed": seed, "f0": f0, "objective": result.objective,
            "length": result.length, "mindis": result.mindis, "smoothness": result.smoothness,
            "vertices": result.vertices, "generations": result.generations, "evaluations": result.evaluations,
            "seconds": result.seconds, "curve": curve, "settings": settings}


def _episodes(envs: dict[str, Any], make_policy: Any, seeds: Sequence[int]) -> list[dict[str, Any]]:
    return [run_episode(env, make_policy(seed), seed) for name, env in envs.items() for seed in seeds]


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


def _next_folder(root: Path) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    n = max((int(p.name) for p in root.iterdir() if p.is_dir() and p.name.isdigit()), default=0) + 1
    while True:
        folder = root / str(n)
        try:
            folder.mkdir()
            return folder
        except FileExistsError:
            n += 1


def _say(quiet: bool, text: str) -> None:
    if not quiet:
        print(text, file=sys.stderr, flush=True)


def evaluate(argv: list[str]) -> Path:
    """Parse ``argv``, run every policy on every (instance, seed), write the outputs; returns the folder.

    Raises:
        InputError: bad arguments, a missing or mismatched model, an unknown split or instance.
    """
    from habc_gym.control import PaperPolicy, RandomPolicy, StaticPolicy
    from habc_gym.envs.habcga_env import DEFAULT_GENERATIONS
    from habc_gym.envs.splits import get_split
    from habc_gym.instances import get_instance
    from habc_gym.rl.train import parse_kwargs_tokens

    args = build_parser().parse_args(argv)
    instances = tuple(get_instance(n).name for n in args.instances) if args.instances else get_split(args.split)
    generations = args.generations or DEFAULT_GENERATIONS
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    env_kwargs = parse_kwargs_tokens(args.env_kwargs, "--env-kwargs")
    for key in ("instances", "generations", "action_set", "controller"):
        if key in env_kwargs:
            raise InputError(f"--env-kwargs: {key!r} is set by evaluate (use --instances/--split, --generations)")
    wanted = [p for p in POLICIES if p in args.policies]

    import torch

    torch.set_num_threads(args.torch_threads)
    model = load_model(args.model, algo=args.algo) if "learned" in wanted else None
    action_set = policy_action_set(model) if model is not None else "basic"
    envs = _make_envs(instances, generations, action_set, env_kwargs)
    if model is not None:
        check_spaces(model, next(iter(envs.values())), args.model)
    out = args.out if args.out is not None else _next_folder(Path("logs") / "eval")
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()

    search: list[dict[str, Any]] = []
    static = None
    if "static" in wanted:
        if args.static is not None:
            p_c, p_m, stag = args.static
            if not float(stag).is_integer():
                raise InputError(f"--static: stag_max {stag!r}, expected an integer")
            static = StaticPolicy(p_c, p_m, int(stag), source=action_set)
        else:
            train_names = get_split(args.search_split)
            overlap = sorted(set(train_names) & set(instances))
            if overlap:
                _say(args.quiet, f"warning: the static search split shares {', '.join(overlap)} with the evaluation")
            search_envs = _make_envs(train_names, generations, action_set, env_kwargs)
            search_seeds = list(range(SEARCH_SEED, SEARCH_SEED + args.search_seeds))
            _say(args.quiet, f"static search: {len(SEARCH_GRID)} settings x {len(train_names)} {args.search_split} "
                             f"instances x {len(search_seeds)} seeds, {generations} generations")
            for p_c, p_m, stag in SEARCH_GRID:
                candidate = StaticPolicy(p_c, p_m, stag, source=action_set)
                records = _episodes(search_envs, lambda _s, c=candidate: c, search_seeds)
                score = float(np.mean([(r["f0"] - r["objective"]) / r["f0"] for r in records]))
                search.append({"p_c": p_c, "p_m": p_m, "stag_max": stag, "relative_improvement": score,
                               "mean_f": float(np.mean([r["objective"] for r in records])),
                               "seconds": float(sum(r["seconds"] for r in records))})
                _say(args.quiet, f"  p_c={p_c:g} p_m={p_m:g} stag_max={stag}: mean relative improvement {score:.4f}")
            best = max(search, key=lambda s: s["relative_improvement"])
            static = StaticPolicy(best["p_c"], best["p_m"], best["stag_max"], source=action_set)
        print(f"static setting: p_c={static.values['p_c']:g} p_m={static.values['p_m']:g} "
              f"stag_max={static.values['stag_max']}" + (" (given)" if args.static is not None else
                                                          f" (best of {len(SEARCH_GRID)} on {args.search_split})"))

    makers = {
        "learned": lambda _s: model,
        "paper": lambda _s: PaperPolicy(action_set),
        "random": lambda s: RandomPolicy(seed=s, source=action_set),
        "static": lambda _s: static,
    }
    runs: dict[str, list[dict[str, Any]]] = {}
    for name in wanted:
        t0 = time.perf_counter()
        runs[name] = _episodes(envs, makers[name], seeds)
        _say(args.quiet, f"{name}: {len(runs[name])} runs in {time.perf_counter() - t0:.0f} s")

    table, numbers = markdown_table(runs, instances)
    labels = {n: n for n in runs}
    if static is not None:
        labels["static"] = (f"static (p_c={static.values['p_c']:g}, p_m={static.values['p_m']:g}, "
                            f"stag_max={static.values['stag_max']})")
    notes = [f"{len(instances)} instances x {len(seeds)} seeds (seeds {seeds[0]}..{seeds[-1]}), "
             f"{generations} generations; final f exact; RPI by Eq. 12 against the best mean per instance."]
    if model is not None:
        notes.append(f"learned: {args.model}")
    if static is not None:
        notes.append(f"{labels['static']}")
    if "learned" in runs:
        chosen = np.array([step for r in runs["learned"] for step in r["settings"]], dtype=float)
        names = [p.name for p in next(iter(envs.values())).action_params]
        notes.append("learned settings over all its generations: " + ", ".join(
            f"{n} mean {chosen[:, i].mean():.3g} (range {chosen[:, i].min():.3g}..{chosen[:, i].max():.3g})"
            for i, n in enumerate(names)))
    tests = {}
    for other in ("paper", "static"):
        if "learned" in runs and other in runs:
            text, tests[f"learned_vs_{other}"] = _comparison(runs, "learned", other)
            notes.append(text)
    seconds = {n: float(np.mean([r["seconds"] for r in rs])) for n, rs in runs.items()}
    evaluations = {n: float(np.mean([r["evaluations"] for r in rs])) for n, rs in runs.items()}
    notes.append("cost per run (planner seconds incl. RRT* initialisation; objective evaluations): "
                 + ", ".join(f"{n} {seconds[n]:.2f} s, {evaluations[n]:.0f}" for n in runs))
    text = table + "\n\n" + "\n".join(f"- {n}" for n in notes) + "\n"
    print(text)
    (out / "table.md").write_text(text, encoding="utf-8")
    _plot(runs, labels, out / "convergence.png",
          f"{args.split if not args.instances else ', '.join(instances)}: {len(instances)} instances x "
          f"{len(seeds)} seeds, {generations} generations")
    data = {
        "model": str(args.model) if model is not None else None, "instances": list(instances), "seeds": seeds,
        "generations": generations, "action_set": action_set, "env_kwargs": env_kwargs,
        "static": dict(static.values) if static is not None else None, "static_search": search,
        "table": numbers, "tests": tests, "mean_seconds": seconds, "mean_evaluations": evaluations,
        "wall_seconds": time.perf_counter() - started, "runs": runs,
    }
    (out / "results.json").write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    _say(args.quiet, f"wrote {out / 'table.md'}, {out / 'results.json'}, {out / 'convergence.png'}")
    for env in envs.values():
        env.close()
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point (``agents/evaluate.py``, ``habc-gym evaluate``); returns the exit status."""
    return run_main(lambda a: (evaluate(a), 0)[1], argv)


if __name__ == "__main__":
    sys.exit(main())
