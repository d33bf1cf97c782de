"""Evaluate a learned policy against the paper's, the tuned and the fast settings and random actions.

    python agents/evaluate.py [--model agents/policies/ppo_habcga.zip] [--split test] [--seeds 10]
                              [--budget checks=12500000] [--generated 12] [--compare NAME ...]
                              [--workers N] [--out DIR]

A face of the experiment runner, not a protocol of its own: it writes an experiment config
(``DIR/rl_eval.yaml``, the shape of ``configs/experiments/rl_eval.yaml``), runs it with
:func:`habc_gym.experiments.run_experiment` into ``DIR/runs`` and writes its report with
:func:`habc_gym.experiments.write_report` into ``DIR/report``. Each of the compared
(``--compare``, :data:`CONTENDERS`: a learned policy, presets' fixed settings, random actions, a
static setting) is an algorithm of the registry and plays the same (instance, seed) runs under
the same budget (the seed fixes the initial population, so the runs are paired):

- ``learned``: ``HABC-GA+policy:learned`` (the shipped ``agents/policies/ppo_habcga.zip``) or
  ``HABC-GA+policy:PATH.zip`` (deterministic actions), under the preset of its card;
- ``paper``: ``HABC-GA`` (``p_c`` 0.6, ``p_m`` 0.8, ``stag_max`` 15 throughout);
- ``tuned``, ``fast``: ``HABC-GA:tuned``, ``HABC-GA:fast`` (the best static setting found by
  Optuna, ``configs/planner/tuned.yml``, and the fast preset);
- ``random``: ``HABC-GA+random:SET:PRESET`` (uniform actions of the learned policy's action set
  each generation, a generator seeded with the run's seed, over the learned policy's preset);
- ``static`` (only when asked): ``HABC-GA+static:P_C,P_M,STAG_MAX``: ``--static``, or else the best
  of :data:`SEARCH_GRID` by mean relative improvement ``(f0 - f) / f0`` on the *train* split
  (``--search-seeds`` seeds from :data:`SEARCH_SEED`), found by a second experiment (``DIR/search``).

The budget is ``--budget KIND=N`` (or ``--generations N``), by default the one on the model's card
(the budget it was trained with). ``--generated K`` adds K generated maps (:mod:`habc_gym.grid.generate`,
the six kinds in turn, sides 200-1000 px) made from seeds :data:`GENERATED_SEED` ... (never drawn by
training, whose maps come from the env's generator), saved as ``DIR/maps/*.npy``, to the instances.

The report's paired comparisons put the first compared (``learned`` when compared) against each
other one: wins, Wilcoxon signed-rank p, rank-biserial r and the geometric-mean ``f`` ratio with a
bootstrap interval. ``DIR/table.md`` (printed too) holds a row per compared (mean final ``f`` and RPI
over the instances, runs with a path, evaluations and seconds per run) and the paired
comparisons. Rerunning the same command on the same ``--out`` resumes.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from habc_gym.budget import EPISODE_GENERATIONS
from habc_gym.envs.control import action_knobs
from habc_gym.errors import InputError
from habc_gym.rl import SHIPPED_MODEL
from habc_gym.rl.args import ArgParser, int_at_least, next_folder, run_main

__all__ = ["CONTENDERS", "DEFAULT_CONTENDERS", "GENERATED_SEED", "SEARCH_GRID", "SEARCH_SEED", "build_parser",
           "eval_config", "evaluate", "generated_instances", "main"]

CONTENDERS = ("learned", "paper", "tuned", "fast", "random", "static")
"""What ``--compare`` can name, in table order: the learned policy, three presets' fixed settings
(``paper``, ``tuned``, ``fast``), random actions and the best static setting."""
DEFAULT_CONTENDERS = ("learned", "paper", "tuned", "fast", "random")
"""What is compared unless ``--compare`` says otherwise."""
GENERATED_SEED = 900_000
"""Seed of the first generated evaluation map (``--generated``)."""
_PC, _PM, _STAG = (_p.default for _p in action_knobs("basic"))  # the paper's, as declared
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


class _Renamed(argparse.Action):
    """A flag's former spelling: stores as the new one does, after one line on stderr naming it."""

    def __init__(self, *args: Any, new: str, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.new = new

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        print(f"warning: {option_string} is deprecated, use {self.new}", file=sys.stderr)
        setattr(namespace, self.dest, values)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser."""
    p = ArgParser(prog="evaluate", description="Compare a learned HABC-GA policy with fixed and random ones "
                                               "(an experiment of habc-gym experiment, and its report).")
    p.add_argument("--model", type=Path, default=SHIPPED_MODEL, help=f"trained .zip (default {SHIPPED_MODEL.name})")
    p.add_argument("--algo", choices=("ppo", "sac", "a2c"), help="algorithm of --model (checked; default: detected)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--split", default="test", help="instance split of configs/splits.yml (default test)")
    where.add_argument("--instances", nargs="+", help="instance names (instead of --split)")
    p.add_argument("--seeds", type=int_at_least(1), default=10, help="seeds per instance (default 10)")
    p.add_argument("--first-seed", type=int_at_least(0), default=0, help="first seed (default 0)")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--budget", type=_budget_arg, metavar="KIND=N",
                        help="budget of every run: checks=N, generations=N, evaluations=N or seconds=S (default: "
                             f"the model card's, else generations={EPISODE_GENERATIONS})")
    budget.add_argument("--generations", type=int_at_least(1), help="generation budget (as --budget generations=N)")
    p.add_argument("--generated", type=int_at_least(0), default=0, metavar="K",
                   help=f"add K generated maps (seeds {GENERATED_SEED}...; the six kinds in turn) to the instances")
    p.add_argument("--static", nargs=3, type=float, metavar=("P_C", "P_M", "STAG_MAX"),
                   help="the static setting to compare (skips the search)")
    p.add_argument("--search-split", default="train", help="split searched for the static setting (default train)")
    p.add_argument("--search-seeds", type=int_at_least(1), default=2, help="seeds per instance in the search (2)")
    p.add_argument("--compare", nargs="+", choices=CONTENDERS, default=list(DEFAULT_CONTENDERS), metavar="NAME",
                   help=f"what to compare: {', '.join(CONTENDERS)} (default {' '.join(DEFAULT_CONTENDERS)})")
    p.add_argument("--policies", dest="compare", nargs="+", choices=CONTENDERS, action=_Renamed, new="--compare",
                   help=argparse.SUPPRESS)  # the former spelling of --compare
    p.add_argument("--workers", type=int_at_least(1), help="local worker processes (default all cores)")
    p.add_argument("--out", type=Path, help="output folder (default logs/eval/<n>)")
    p.add_argument("--torch-threads", type=int_at_least(1), default=1, help="torch CPU threads per worker (default 1)")
    p.add_argument("--no-figures", action="store_true", help="write the report without PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress bars; print only the table")
    return p


def _budget_arg(text: str) -> dict[str, float]:
    """``KIND=N`` as a budget mapping (checked by :class:`~habc_gym.budget.Budget`)."""
    from habc_gym.budget import KINDS, Budget

    kind, sep, value = text.partition("=")
    if not sep or kind not in KINDS:
        raise argparse.ArgumentTypeError(f"{text!r}: expected KIND=N with KIND one of {', '.join(KINDS)}")
    try:
        number = float(value) if kind == "seconds" else int(value)
        Budget(**{kind: number})
    except (ValueError, InputError) as exc:
        raise argparse.ArgumentTypeError(f"{text!r}: {exc}") from None
    return {kind: number}


def generated_instances(count: int, folder: Path, first_seed: int = GENERATED_SEED) -> list[dict[str, Any]]:
    """``count`` generated maps (kinds in turn, side drawn in [200, 1000] from the seed) saved as
    ``folder/<name>.npy`` (the planner's obstacle cells), as experiment instance mappings."""
    from habc_gym.grid.generate import KINDS, generate_instance

    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i in range(count):
        inst = generate_instance(first_seed + i, kind=KINDS[i % len(KINDS)])
        path = folder / f"{inst.name}.npy"
        if not path.is_file():
            np.save(path, inst.grid.occupied)
        out.append({"name": inst.name, "map": str(path.resolve()), "start": list(inst.start),
                    "goal": list(inst.goal)})
    return out


def static_name(p_c: float, p_m: float, stag_max: int) -> str:
    """The registry name of a static setting."""
    return f"HABC-GA+static:{p_c:g},{p_m:g},{int(stag_max)}"


def eval_config(instances: Sequence[Any], algorithms: Sequence[str], seeds: Sequence[int],
                budget: int | dict[str, float], note: str = "") -> dict[str, Any]:
    """The experiment config of an evaluation (what ``DIR/rl_eval.yaml`` holds); ``budget`` is a
    budget mapping or a generation count."""
    budget = {"generations": int(budget)} if isinstance(budget, int) else dict(budget)
    return {"note": note, "instances": list(instances), "algorithms": list(algorithms), "seeds": list(seeds),
            "budget": budget}


def _say(quiet: bool, text: str) -> None:
    if not quiet:
        print(text, file=sys.stderr, flush=True)


def _write_yaml(path: Path, data: dict[str, Any], header: str) -> None:
    import yaml

    path.write_text(header + yaml.safe_dump(data, sort_keys=False, width=110), encoding="utf-8")


def _run(path: Path, folder: Path, args: argparse.Namespace) -> list[dict[str, Any]]:
    """Run (or resume) the config at ``path`` into ``folder``; its records."""
    from habc_gym.experiments import load_config, run_experiment
    from habc_gym.experiments.report import load_experiment

    config = load_config(path)
    run_experiment(config, folder, workers=args.workers, progress=not args.quiet)
    return load_experiment(folder)[1]


def _learned_name(args: argparse.Namespace) -> tuple[str, str]:
    """The registry name of ``--model`` and its action set; the model is loaded and checked first,
    so a bad file is one line before anything runs."""
    from habc_gym.envs.control import policy_action_set
    from habc_gym.envs.habcga_env import HABCGAEnv
    from habc_gym.rl import check_spaces, detect_algo, load_model

    model = load_model(args.model)
    if args.algo is not None and detect_algo(args.model) != args.algo:
        raise InputError(f"--algo {args.algo}: {args.model} was saved by {detect_algo(args.model)}")
    action_set = policy_action_set(model)
    env = HABCGAEnv(instances=["B_HA"], generations=1, action_set=action_set)
    try:
        check_spaces(model, env, args.model)
    finally:
        env.close()
    shipped = Path(args.model).resolve() == SHIPPED_MODEL.resolve()
    return ("HABC-GA+policy:learned" if shipped else f"HABC-GA+policy:{Path(args.model).resolve()}"), action_set


def _search_static(args: argparse.Namespace, out: Path, instances: Sequence[str],
                   budget: dict[str, float]) -> tuple[tuple[float, float, int], list[dict[str, Any]]]:
    """The best :data:`SEARCH_GRID` setting by mean relative improvement on the search split (an
    experiment in ``out/search``), and every setting's scores."""
    from habc_gym.envs.splits import get_split

    names = get_split(args.search_split)
    overlap = sorted(set(names) & set(instances))
    if overlap:
        _say(args.quiet, f"warning: the static search split shares {', '.join(overlap)} with the evaluation")
    seeds = list(range(SEARCH_SEED, SEARCH_SEED + args.search_seeds))
    algorithms = [static_name(*s) for s in SEARCH_GRID]
    path = out / "search.yaml"
    _write_yaml(path, eval_config(names, algorithms, seeds, budget,
                                  f"static search: {len(SEARCH_GRID)} settings on the {args.search_split} split"),
                "# The static search of agents/evaluate.py (habc-gym experiment config).\n")
    _say(args.quiet, f"static search: {len(SEARCH_GRID)} settings x {len(names)} {args.search_split} instances x "
                     f"{len(seeds)} seeds, {_budget_text(budget)}")
    records = _run(path, out / "search", args)
    scores = []
    for setting, name in zip(SEARCH_GRID, algorithms, strict=True):
        runs = [r for r in records if r["algorithm"] == name and r.get("feasible")]
        gains = [(r["history"]["objective"][0] - r["objective"]) / r["history"]["objective"][0] for r in runs]
        score = float(np.mean(gains)) if gains else -np.inf
        scores.append({"p_c": setting[0], "p_m": setting[1], "stag_max": setting[2], "relative_improvement": score,
                       "mean_f": float(np.mean([r["objective"] for r in runs])) if runs else None})
        _say(args.quiet, f"  p_c={setting[0]:g} p_m={setting[1]:g} stag_max={setting[2]}: mean relative "
                         f"improvement {score:.4f}")
    best = max(scores, key=lambda s: s["relative_improvement"])
    return (best["p_c"], best["p_m"], best["stag_max"]), scores


def summary(records: list[dict[str, Any]], instances: Sequence[str], algorithms: Sequence[str],
            labels: dict[str, str]) -> str:
    """The printed table: per policy the mean final f and RPI over the instances, runs with a path,
    evaluations and seconds per run; then the paired comparisons of the first policy with the others."""
    from habc_gym.experiments.paired import compare
    from habc_gym.experiments.report import cells, rpi

    table = cells(records, instances, algorithms)
    rpis = rpi(table, instances, algorithms)
    lines = ["| policy | algorithm | mean final f | mean RPI % | runs with a path | evaluations / run "
             "| seconds / run |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for a in algorithms:
        means = [table[i, a].mean for i in instances if table[i, a].mean is not None]
        rp = [rpis[i, a] for i in instances if rpis[i, a] is not None]
        runs = [r for r in records if r["algorithm"] == a]
        ok = [r for r in runs if r.get("feasible")]
        evals = np.mean([r["evaluations"] for r in ok]) if ok else float("nan")
        secs = np.mean([r["seconds"] for r in ok]) if ok else float("nan")
        lines.append(f"| {labels[a]} | `{a}` | {np.mean(means):.4f} | {np.mean(rp):.2f} | {len(ok)}/{len(runs)} | "
                     f"{evals:.0f} | {secs:.2f} |")
    lines.append("")
    ref = algorithms[0]
    for b in algorithms[1:]:
        c = compare(records, ref, b)
        ci = "" if c.ratio_low is None else f" [95 % CI {c.ratio_low:.4f}, {c.ratio_high:.4f}]"
        p = "n/a" if c.wilcoxon_p is None else f"{c.wilcoxon_p:.4g}"
        r = "n/a" if c.rank_biserial is None else f"{c.rank_biserial:.3f}"
        ratio = "n/a" if c.ratio is None else f"{c.ratio:.4f}"
        lines.append(f"- {labels[ref]} vs {labels[b]} over {c.pairs} paired (instance, seed) runs: {labels[ref]} "
                     f"better in {c.a_better}, tied {c.ties}, worse {c.b_better}; Wilcoxon signed-rank p = {p}; "
                     f"rank-biserial r = {r}; geo-mean f ratio {ratio}{ci}.")
    return "\n".join(lines) + "\n"


def _defaults(args: argparse.Namespace, compared: Sequence[str]) -> tuple[dict[str, float], str]:
    """The runs' budget and the preset of the random baseline, from the resolver (entry ``"env"``:
    what an episode of the compared policy gets): ``--budget`` or ``--generations``, else the
    model card's budget, else the env's default; the card's preset, else the env's default."""
    from habc_gym.budget import Budget
    from habc_gym.defaults import run_settings

    given = (Budget(**args.budget) if args.budget is not None
             else Budget(generations=args.generations) if args.generations is not None else None)
    run = run_settings("env", policy=args.model if "learned" in compared else "paper", budget=given)
    assert run.budget is not None
    return run.budget.to_dict(), run.preset


def _budget_text(budget: dict[str, float]) -> str:
    ((kind, value),) = budget.items()
    return f"{value:g} {kind}" if kind != "seconds" else f"{value:g} s"


def evaluate(argv: list[str]) -> Path:
    """Parse ``argv``, write the evaluation's config, run it and write its report; returns the folder.

    Raises:
        InputError: bad arguments, a missing or mismatched model, an unknown split or instance.
    """
    from habc_gym.envs.splits import get_split
    from habc_gym.experiments.report import write_report
    from habc_gym.instances import get_instance

    args = build_parser().parse_args(argv)
    instances: list[Any] = (list(get_instance(n).name for n in args.instances) if args.instances
                            else list(get_split(args.split)))
    if args.static is not None and not float(args.static[2]).is_integer():
        raise InputError(f"--static: stag_max {args.static[2]!r}, expected an integer")
    compared = [p for p in CONTENDERS if p in args.compare]
    budget, base = _defaults(args, compared)
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    os.environ["OMP_NUM_THREADS"] = str(args.torch_threads)  # the workers' torch threads
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(args.torch_threads)

    names: dict[str, str] = {"paper": "HABC-GA", "tuned": "HABC-GA:tuned", "fast": "HABC-GA:fast"}
    action_set = "basic"
    if "learned" in compared:
        names["learned"], action_set = _learned_name(args)
    names["random"] = ("HABC-GA+random" if (action_set, base) == ("basic", "paper")
                       else f"HABC-GA+random:{action_set}:{base}")
    out = args.out if args.out is not None else next_folder(Path("logs") / "eval")
    out.mkdir(parents=True, exist_ok=True)
    instances += generated_instances(args.generated, out / "maps")
    if "static" in compared:
        if args.static is not None:
            setting, given = (args.static[0], args.static[1], int(args.static[2])), True
        else:
            setting, _ = _search_static(args, out, [i for i in instances if isinstance(i, str)], budget)
            given = False
        names["static"] = static_name(*setting)
        print(f"static setting: p_c={setting[0]:g} p_m={setting[1]:g} stag_max={setting[2]}"
              + (" (given)" if given else f" (best of {len(SEARCH_GRID)} on {args.search_split})"))
    algorithms = [names[p] for p in compared]
    labels = {names[p]: p for p in compared}
    note = (f"RL evaluation: {', '.join(f'{p} = {names[p]}' for p in compared)}; "
            f"{len(instances)} instances x {len(seeds)} seeds, {_budget_text(budget)}.")
    path = out / "rl_eval.yaml"
    _write_yaml(path, eval_config(instances, algorithms, seeds, budget, note),
                "# Written by agents/evaluate.py; rerun with habc-gym experiment rl_eval.yaml --out runs\n")
    records = _run(path, out / "runs", args)
    written = write_report(out / "runs", out / "report", figures=not args.no_figures)
    names_run = [i if isinstance(i, str) else i["name"] for i in instances]
    text = summary(records, names_run, algorithms, labels)
    print(text)
    (out / "table.md").write_text(text, encoding="utf-8")
    _say(args.quiet, f"wrote {path}, {out / 'runs'} and {out / 'report'} ({written})")
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point (``agents/evaluate.py``, ``habc-gym evaluate``); returns the exit status."""
    return run_main(lambda a: (evaluate(a), 0)[1], argv)


if __name__ == "__main__":
    sys.exit(main())
