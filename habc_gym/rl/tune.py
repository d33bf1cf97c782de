"""The best static setting of the planner's knobs, found by Optuna's TPE: ``python agents/tune.py``.

    python agents/tune.py [--split train | --instances A_MD ...] [--generated K] [--seeds 2]
                          [--first-seed 1000] [--budget checks=N | generations=N | evaluations=N]
                          [--base fast] [--trials 100] [--timeout MINUTES] [--sampler-seed 0]
                          [--workers 2] [--knobs NAME ...] [--enqueue PRESET ...] [--out DIR]
    python agents/tune.py --compare tuned fast [--split test] [--seeds 5] [--first-seed 0] [--budget ...]

**Search space.** Built from the knobs' declarations (:class:`~habc_gym.params.Param`): each name in
:data:`SPACE` (or ``--knobs``) is searched over its declared bounds or choices, narrowed where
:data:`SPACE` says so (a declared bound such as ``pop_size`` <= 10,000 or ``rrt_iterations`` <=
10**6 says what is valid, not what is worth searching; a narrowed range always lies inside the
declared one). Floats are searched on a grid of :attr:`Knob.step` (so the shipped preset holds
the values that were evaluated, not 17-digit ones), integers over every value (log-uniform where
:attr:`Knob.log`), booleans and choices as categories. The space holds every per-generation knob
(``PER_GENERATION``) and the static knobs that shape the search: the mutation's step, the onlooker's
metric, RRT* (iterations, goal bias, rewiring, bidirectional growth, medial-axis samples), the
roadmap's noise, the population size and the corridors (seeds, ladder levels, restart share).
Knobs that only change the objective or feasibility (weights, ``min_clearance``, ``min_segment``),
safeguards (``rrt_time_cap``, ``rrt_max_nodes``, ``max_vertices``), the final polish and the
initialisation's failure handling (``init_attempts``, ``init_fallback``, ``init_coarse``: what
makes the default preset solve 1 px passages and large maps) keep the base preset's values. A
:data:`SPACE` name that this build does not declare is skipped.

**Base and objective** (minimised). Every trial is the base preset (``--base``, default ``fast``,
the default preset) with the searched knobs replaced, and scores the geometric mean over the
(problem, seed) pairs of ``f(trial) / f(base)``, both runs with the same budget and seed (paired:
the seed fixes the generator of the whole run). The base's results are computed once per study
(and kept in ``reference.json`` of the output folder, reused by a later study with the same budget,
pairs and settings). A run that ends in ``NoFeasiblePath`` counts as the ratio
:data:`FAILURE_RATIO`. The problems are the instances of ``--split``/``--instances`` and, with
``--generated K``, K generated maps (the six kinds in turn, seeds :data:`TUNE_GENERATED_SEED` on,
saved in ``DIR/maps``). The runs of one trial are spread over a process pool (``--workers``,
default 2); the trials themselves run one after another, so with a deterministic budget and
``--trials`` (no ``--timeout``) a study is reproducible for its ``--sampler-seed``. The first
trials are the presets of ``--enqueue`` (default: the base, which scores exactly 1, a check of the
pairing), then TPE (``optuna.samplers.TPESampler(seed=..., multivariate=True)``).

**Output** (``--out``, default ``logs/tune/<n>``): ``trials.jsonl``, one JSON object per trial
appended as it finishes (number, value, settings, every pair's ratio, failures, seconds);
``tuned.yml``, the best setting so far as a preset (``base: <base>`` and what differs from it) with
a header comment (study settings, trials, best value), rewritten at each improvement, so an
interrupted study leaves a valid preset; ``reference.json``. Copy ``tuned.yml`` to
``configs/planner/`` to ship it.

**Compare** (``--compare PRESET ...``): every preset and ``paper`` on the same (instance, seed)
pairs and budget; prints per preset the geometric-mean ratio to ``paper``, the pairs it wins and
the Wilcoxon signed-rank p-value (``scipy.stats.wilcoxon``, two-sided) over the paired ``f``;
then the first preset against each of the others the same way.
"""

from __future__ import annotations

import dataclasses
import json
import math
import shlex
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from habc_gym._paths import REPO_ROOT
from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig, declared, preset
from habc_gym.errors import InputError, NoFeasiblePath
from habc_gym.params import Param, plain
from habc_gym.rl.args import ArgParser, int_at_least, next_folder, run_main

__all__ = ["FAILURE_RATIO", "SPACE", "Evaluator", "Knob", "compare", "geo_mean", "main", "parse_budget",
           "search_space", "suggest", "tune"]

FAILURE_RATIO = 2.0
"""The ratio to the base charged for a run that finds no feasible path (the base must find one on
every pair, so a setting that fails is far worse than any that succeeds)."""

SHARE = "restart_roadmap_share"

TUNE_GENERATED_SEED = 800_000
"""First seed of the generated maps a study may add (``--generated``): apart from the evaluation's
unseen maps (:data:`habc_gym.rl.evaluate.GENERATED_SEED`, 900,000 on)."""


@dataclass(frozen=True)
class Knob:
    """One searched knob: its declared name and, optionally, a narrower range than declared.

    Attributes:
        name: a declared key of :class:`~habc_gym.config.PlannerConfig`.
        low, high: the searched range (None: the declared bound); must lie within the declared one.
        log: sample an integer knob log-uniformly.
        step: grid of a float knob (None: a hundredth of its range).
    """

    name: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    step: float | None = None


SPACE: tuple[Knob, ...] = (
    # per generation (per-generation knobs)
    Knob("p_c", step=0.05),
    Knob("p_m", step=0.05),
    Knob("elite_power", step=0.05),
    Knob("onlooker_greedy", step=0.05),
    Knob("stag_max", log=True),
    Knob(SHARE, step=0.05),
    Knob("restart_candidates", 1, 5),
    # static knobs that shape the search
    Knob("mutation_ratio", 0.05, 1.0, step=0.05),  # declared (0, 1]
    Knob("onlooker_metric"),
    Knob("pop_size", 6, 60, log=True),
    Knob("rrt_iterations", 500, 16000, log=True),
    Knob("rrt_goal_bias", 0.0, 0.3, step=0.01),
    Knob("rrt_rewire_factor", 0.0, 3.0, step=0.05),
    Knob("rrt_bidirectional"),
    Knob("rrt_medial_share", 0.0, 0.95, step=0.05),  # declared [0, 1)
    Knob("roadmap_noise", 0.0, 2.0, step=0.05),
    # the corridors (habc_gym/init/corridor.py)
    Knob("corridor_seeds", 0, 12),
    Knob("corridor_levels", 4, 64, log=True),
    Knob("restart_corridor_share", step=0.05),
)
"""The default search space, by name (the bounds and kinds come from the declarations)."""


def search_space(names: Sequence[str] | None = None) -> list[tuple[Knob, Param]]:
    """The searched knobs with their declarations: :data:`SPACE`, or the ``names`` given (each
    searched as :data:`SPACE` says, else over its declared range).

    Raises:
        InputError: a name that is not declared, is given twice, or cannot be searched (a list,
            the weights, or an unbounded number without a range in :data:`SPACE`).
    """
    by_name = {p.name: p for p in declared()}
    knobs = {k.name: k for k in SPACE}
    if names is None:
        chosen = [k for k in SPACE if k.name in by_name]
    else:
        if len(set(names)) != len(names):
            raise InputError(f"--knobs: {next(n for n in names if list(names).count(n) > 1)!r} is given twice")
        for name in names:
            if name not in by_name:
                raise InputError(f"--knobs: {name!r} is not a planner setting; expected some of {', '.join(by_name)}")
        chosen = [knobs.get(name, Knob(name)) for name in names]
    out = []
    for knob in chosen:
        param = by_name[knob.name]
        _bounds(knob, param)  # raises for what cannot be searched
        out.append((knob, param))
    return out


def _bounds(knob: Knob, param: Param) -> tuple[float, float]:
    if param.kind in ("bool", "choice"):
        return (0.0, 0.0)
    if param.kind not in ("float", "int"):
        raise InputError(f"--knobs: {param.name} ({param.kind}) cannot be searched; expected a number, "
                         "a boolean or a choice")
    low = param.low if knob.low is None else knob.low
    high = param.high if knob.high is None else knob.high
    if not (math.isfinite(low) and math.isfinite(high)) or low >= high:
        raise InputError(f"--knobs: {param.name} has no finite range to search ({param.expected()}); "
                         "give it one in habc_gym.rl.tune.SPACE")
    if not (param._in_bounds(low) and param._in_bounds(high)):
        raise InputError(f"{param.name}: searched range [{low}, {high}] is outside the declared range "
                         f"({param.expected()})")
    return low, high


def suggest(trial: Any, space: Sequence[tuple[Knob, Param]]) -> dict[str, Any]:
    """One setting of every searched knob from an Optuna trial (``trial.suggest_*``), as
    validated plain values."""
    values: dict[str, Any] = {}
    for knob, param in space:
        if param.kind == "bool":
            value = trial.suggest_categorical(param.name, [False, True])
        elif param.kind == "choice":
            value = trial.suggest_categorical(param.name, list(param.choices))
        elif param.kind == "int":
            low, high = _bounds(knob, param)
            value = trial.suggest_int(param.name, int(low), int(high), log=knob.log)
        else:
            low, high = _bounds(knob, param)
            step = knob.step or (high - low) / 100
            value = round(trial.suggest_float(param.name, low, high, step=step), 10)
        values[param.name] = param.validate(value)
    return values


def space_values(config: PlannerConfig, space: Sequence[tuple[Knob, Param]]) -> dict[str, Any]:
    """The searched knobs' values in ``config`` (for ``study.enqueue_trial``)."""
    return {param.name: getattr(config, param.name) for _, param in space}


# -- evaluation -----------------------------------------------------------------------------------
def parse_budget(text: str) -> Budget:
    """``checks=N``, ``generations=N`` or ``evaluations=N`` as a :class:`Budget` (a tuned setting is
    compared at a deterministic budget, so ``seconds`` is refused)."""
    kinds = [f.name for f in dataclasses.fields(Budget) if f.name != "seconds"]
    key, _, number = str(text).partition("=")
    key = key.strip()
    if key == "seconds":
        raise InputError(f"--budget {text!r}: a wall-clock budget is not reproducible; expected one of "
                         f"{', '.join(k + '=N' for k in kinds)}")
    if key not in kinds or not number.strip():
        raise InputError(f"--budget {text!r}: expected one of {', '.join(k + '=N' for k in kinds)}")
    from habc_gym.rl.args import parse_int

    value = parse_int(number.strip())
    if value is None or value < 1:
        raise InputError(f"--budget {text!r}: expected an integer N >= 1")
    return Budget(**{key: value})


Problem = str | dict[str, Any]
"""A problem of a study: a built-in instance name, or a mapping ``{name, map, start, goal}`` (a
generated map saved as ``.npy``, as :func:`habc_gym.rl.evaluate.generated_instances` writes)."""


def problem_name(problem: Problem) -> str:
    """The instance name, or a mapping's ``name``."""
    return problem if isinstance(problem, str) else str(problem["name"])


def plan_problem(problem: Problem, **kwargs: Any) -> Any:
    """``habc_gym.plan`` on a problem (``kwargs``: config, seed, budget, policy)."""
    from habc_gym.api import plan

    if isinstance(problem, str):
        return plan(instance=problem, **kwargs)
    return plan(problem["map"], tuple(problem["start"]), tuple(problem["goal"]), **kwargs)


def run_once(problem: Problem, **kwargs: Any) -> dict[str, Any]:
    """One timed :func:`plan_problem` call: ``f`` (None for no feasible path), ``wall`` seconds,
    ``generations`` and, when the result counts them, ``checks``."""
    t0 = time.perf_counter()
    try:
        result = plan_problem(problem, **kwargs)
    except NoFeasiblePath:
        return {"f": None, "wall": time.perf_counter() - t0, "generations": 0}
    out = {"f": float(result.objective), "wall": time.perf_counter() - t0, "generations": result.generations}
    if getattr(result, "checks", None) is not None:
        out["checks"] = int(result.checks)
    return out


def _run(job: tuple[Problem, int, dict[str, Any], dict[str, Any]]) -> dict[str, Any]:
    """One planner run in a worker: ``(problem, seed, settings, budget)`` -> :func:`run_once`."""
    problem, seed, settings, budget = job
    return run_once(problem, config=PlannerConfig.from_dict(settings), seed=seed, **budget)


class Workers:
    """A spawn process pool of ``workers`` processes, or this process alone (``workers=1``);
    :meth:`map` gives results in job order either way, so nothing depends on ``workers``."""

    def __init__(self, workers: int = 2) -> None:
        self.workers = workers
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> Workers:
        if self.workers > 1:
            import multiprocessing

            self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"))
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None

    def map(self, fn: Callable[[Any], Any], jobs: Sequence[Any]) -> Iterable[Any]:
        """``fn`` of each job, in job order, as they finish (lazily)."""
        return map(fn, jobs) if self._pool is None else self._pool.map(fn, jobs)


class Evaluator(Workers):
    """Runs a setting on every (instance, seed) pair: in this process (``workers=1``) or over a
    process pool (results in job order either way, so the study does not depend on ``workers``)."""

    def __init__(self, instances: Sequence[Problem], seeds: Sequence[int], budget: Budget, workers: int = 2) -> None:
        super().__init__(workers)
        self.problems = list(instances)
        self.jobs = [(problem, int(seed)) for problem in self.problems for seed in seeds]
        self.pairs = [(problem_name(problem), seed) for problem, seed in self.jobs]
        self.budget = budget

    def run(self, config: PlannerConfig) -> list[dict[str, Any]]:
        """One result per pair (``f`` None for no feasible path), in pair order."""
        settings = config.to_dict()
        return list(self.map(_run, [(problem, seed, settings, self.budget.to_dict()) for problem, seed in self.jobs]))


def pair_key(name: str, seed: int) -> str:
    """``"A_MD/3"``: the key of a pair in the logs."""
    return f"{name}/{seed}"


def geo_mean(values: Iterable[float]) -> float:
    """Geometric mean of positive numbers."""
    values = list(values)
    return math.exp(sum(math.log(v) for v in values) / len(values))


def ratios(results: Sequence[dict[str, Any]], reference: Sequence[float]) -> list[float]:
    """``f / f_reference`` per pair (:data:`FAILURE_RATIO` where the run found no path)."""
    return [FAILURE_RATIO if r["f"] is None else r["f"] / ref for r, ref in zip(results, reference, strict=True)]


def reference_runs(evaluator: Evaluator, reference: PlannerConfig, cache: Path | None,
                   name: str = "paper") -> list[float]:
    """``f`` of the reference setting (preset ``name``) on every pair: from ``cache`` when it holds
    the same budget, pairs and settings, else computed (and written there)."""
    key = {"budget": evaluator.budget.to_dict(), "settings": reference.to_dict()}
    wanted = [pair_key(*p) for p in evaluator.pairs]
    if cache is not None and cache.is_file():
        try:
            stored = json.loads(cache.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            stored = {}
        if {k: stored.get(k) for k in key} == json.loads(json.dumps(key)) and all(k in stored.get("f", {})
                                                                                  for k in wanted):
            return [float(stored["f"][k]) for k in wanted]
    results = evaluator.run(reference)
    failed = [k for k, r in zip(wanted, results, strict=True) if r["f"] is None]
    if failed:
        raise InputError(f"{name} finds no feasible path on {', '.join(failed)}: no reference to compare with")
    if cache is not None:
        cache.write_text(json.dumps({**key, "f": {k: r["f"] for k, r in zip(wanted, results, strict=True)},
                                     "wall": {k: r["wall"] for k, r in zip(wanted, results, strict=True)}},
                                    indent=1) + "\n", encoding="utf-8")
    return [r["f"] for r in results]


# -- the study ------------------------------------------------------------------------------------
@dataclass
class Study:
    """What :func:`tune` returns: the best value and setting, and the trials run."""

    best_value: float
    best_trial: int
    best_settings: dict[str, Any]
    trials: int
    out: Path


def _header(args_line: str, budget: Budget, evaluator: Evaluator, space: Sequence[tuple[Knob, Param]],
            sampler_seed: int, trials: int, best_value: float, best_trial: int, base: str) -> str:
    names = sorted({n for n, _ in evaluator.pairs}, key=[n for n, _ in evaluator.pairs].index)
    seeds = sorted({s for _, s in evaluator.pairs})
    lines = [
        f"Best static setting found by Optuna's TPE (habc_gym.rl.tune, agents/tune.py); a delta from `{base}`.",
        f"command: python agents/tune.py {args_line}",
        f"budget: {budget.kind}={getattr(budget, budget.kind)}; instances ({len(names)}): {' '.join(names)}",
        f"seeds: {' '.join(map(str, seeds))}; sampler: TPESampler(seed={sampler_seed}, multivariate=True)",
        f"searched: {', '.join(p.name for _, p in space)}",
        f"objective: geo-mean over (instance, seed) of f / f({base}), same budget and seed; lower is better",
        f"trials: {trials}; best value {best_value:.4f} (trial {best_trial})",
    ]
    return "".join(f"# {line}\n" for line in lines)


def tune(instances: Sequence[Problem], seeds: Sequence[int], budget: Budget, out: Path | None = None, *,
         trials: int | None = 100, timeout: float | None = None, sampler_seed: int = 0, workers: int = 2,
         knobs: Sequence[str] | None = None, enqueue: Sequence[str] | None = None, base: str = "fast",
         args_line: str = "", report: Callable[[str], None] = print) -> Study:
    """Run a study (see the module docstring); ``timeout`` in minutes. Writes into ``out`` (default:
    the next free ``logs/tune/<n>``, made once the arguments are checked). Every trial's setting is
    ``base`` with the searched knobs replaced, scored against ``base`` itself; ``enqueue`` (default:
    ``base`` alone) names the presets tried first."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space = search_space(knobs)
    ref = preset(base)
    enqueue = (base,) if enqueue is None else enqueue
    starts = [space_values(preset(name), space) for name in enqueue]  # bad names fail before any run
    out = next_folder(REPO_ROOT / "logs" / "tune") if out is None else out
    out.mkdir(parents=True, exist_ok=True)
    log_path, best_path = out / "trials.jsonl", out / "tuned.yml"
    log_path.write_text("", encoding="utf-8")
    with Evaluator(instances, seeds, budget, workers) as evaluator:
        keys = [pair_key(*p) for p in evaluator.pairs]
        t0 = time.perf_counter()
        reference = reference_runs(evaluator, ref, out / "reference.json", base)
        report(f"{base} reference: {len(keys)} runs in {time.perf_counter() - t0:.1f} s")
        sampler = optuna.samplers.TPESampler(seed=sampler_seed, multivariate=True)
        study = optuna.create_study(direction="minimize", sampler=sampler)
        for values in starts:
            study.enqueue_trial({k: plain(v) for k, v in values.items()}, skip_if_exists=True)
        best: dict[str, Any] = {"value": math.inf}

        def objective(trial: Any) -> float:
            started = time.perf_counter()
            values = suggest(trial, space)
            config = ref.replace(**values)
            results = evaluator.run(config)
            rs = ratios(results, reference)
            value = geo_mean(rs)
            record = {"trial": trial.number, "value": value, "settings": config.delta(ref),
                      "params": {k: plain(v) for k, v in values.items()},
                      "ratios": dict(zip(keys, rs, strict=True)),
                      "failures": [k for k, r in zip(keys, results, strict=True) if r["f"] is None],
                      "generations": [r["generations"] for r in results],
                      "wall": time.perf_counter() - started,
                      "run_wall": sum(r["wall"] for r in results)}
            with log_path.open("a", encoding="utf-8") as fh:
                fh.write(json.dumps(record) + "\n")
            if value < best["value"]:
                best.update(value=value, trial=trial.number, settings=config.delta(ref))
                _write_preset(best_path, best["settings"],
                              _header(args_line, budget, evaluator, space, sampler_seed, trial.number + 1,
                                      value, trial.number, base), base)
            report(f"trial {trial.number + 1}{f'/{trials}' if trials else ''}: {value:.4f}  best {best['value']:.4f} "
                   f"(trial {best['trial']})  {record['wall']:.1f} s")
            return value

        study.optimize(objective, n_trials=trials, timeout=None if timeout is None else 60.0 * timeout)
        done = len(study.trials)
        _write_preset(best_path, best["settings"], _header(args_line, budget, evaluator, space, sampler_seed, done,
                                                           best["value"], best["trial"], base), base)
    if PlannerConfig.from_yaml(best_path) != ref.replace(**best["settings"]):  # pragma: no cover - a check
        raise RuntimeError(f"{best_path} does not load as the best setting")
    return Study(best["value"], best["trial"], best["settings"], done, out)


def _write_preset(path: Path, settings: dict[str, Any], header: str, base: str = "paper") -> None:
    body = yaml.safe_dump({"base": base, **settings}, sort_keys=False, default_flow_style=False)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(header + body, encoding="utf-8")
    tmp.replace(path)


# -- compare --------------------------------------------------------------------------------------
def compare(presets: Sequence[str], instances: Sequence[str], seeds: Sequence[int], budget: Budget,
            workers: int = 2) -> dict[str, dict[str, Any]]:
    """Each preset against ``paper`` on the same pairs: geo-mean ratio, wins, Wilcoxon p, mean wall s."""
    from scipy.stats import wilcoxon

    configs = {name: preset(name) for name in presets}
    out: dict[str, dict[str, Any]] = {}
    with Evaluator(instances, seeds, budget, workers) as evaluator:
        base = evaluator.run(preset("paper"))
        fp = [r["f"] for r in base]
        if any(f is None for f in fp):
            raise InputError("paper finds no feasible path on some pair: no reference to compare with")
        out["paper"] = {"geo_ratio": 1.0, "wins": 0, "losses": 0, "p": 1.0, "failures": 0,
                        "wall": sum(r["wall"] for r in base) / len(base), "f": fp}
        for name, config in configs.items():
            results = evaluator.run(config)
            rs = ratios(results, fp)
            fs = [FAILURE_RATIO * ref if r["f"] is None else r["f"] for r, ref in zip(results, fp, strict=True)]
            diffs = [a - b for a, b in zip(fs, fp, strict=True)]
            p = float(wilcoxon(fs, fp).pvalue) if any(diffs) else 1.0
            out[name] = {"geo_ratio": geo_mean(rs), "wins": sum(d < 0 for d in diffs),
                         "losses": sum(d > 0 for d in diffs), "p": p,
                         "failures": sum(r["f"] is None for r in results),
                         "wall": sum(r["wall"] for r in results) / len(results), "f": fs}
    return out


# -- command line ---------------------------------------------------------------------------------
def build_parser() -> ArgParser:
    """The argument parser of ``agents/tune.py``."""
    p = ArgParser(prog="agents/tune.py", description="Best static planner setting by Optuna's TPE "
                  "(or --compare presets with paper).")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--split", help="instance split of configs/splits.yml (default: train; test with --compare)")
    where.add_argument("--instances", nargs="+", help="instance names (instead of --split)")
    p.add_argument("--seeds", type=int_at_least(1), default=None,
                   help="seeds per instance (default 2; 5 with --compare)")
    p.add_argument("--first-seed", type=int_at_least(0), default=None,
                   help="first seed (default 1000, apart from the evaluation seeds; 0 with --compare)")
    p.add_argument("--budget", type=str, default="generations=100",
                   help="checks=N, generations=N or evaluations=N (default generations=100)")
    p.add_argument("--trials", type=int_at_least(1), default=100, help="trials at most (default 100)")
    p.add_argument("--timeout", type=float, default=None, help="stop starting trials after this many minutes")
    p.add_argument("--sampler-seed", type=int_at_least(0), default=0, help="seed of the TPE sampler (default 0)")
    p.add_argument("--workers", type=int_at_least(1), default=2, help="processes running the planner (default 2)")
    p.add_argument("--knobs", nargs="+", help="the knobs to search (default: habc_gym.rl.tune.SPACE)")
    p.add_argument("--base", default="fast",
                   help="the preset every trial changes and is scored against (default fast, the default preset)")
    p.add_argument("--generated", type=int_at_least(0), default=0,
                   help=f"add K generated maps (seeds {TUNE_GENERATED_SEED}...; the six kinds in turn) "
                        "to the instances")
    p.add_argument("--enqueue", nargs="*", default=None,
                   help="presets tried first (default: the base; none: TPE from the start)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default logs/tune/<n>)")
    p.add_argument("--compare", nargs="+", metavar="PRESET", help="compare these presets with paper instead")
    return p


def _main(argv: list[str]) -> int:
    from habc_gym.envs.splits import get_split
    from habc_gym.instances import get_instance

    args = build_parser().parse_args(argv)
    if args.timeout is not None and not (math.isfinite(args.timeout) and args.timeout > 0):
        raise InputError(f"--timeout {args.timeout!r}: expected a number of minutes > 0")
    budget = parse_budget(args.budget)
    comparing = args.compare is not None
    if args.instances:
        instances = tuple(get_instance(n).name for n in args.instances)
    else:
        instances = get_split(args.split or ("test" if comparing else "train"))
    if args.generated:
        from habc_gym.rl.evaluate import generated_instances

        folder = (args.out or REPO_ROOT / "logs" / "tune") / "maps"
        instances = (*instances, *generated_instances(args.generated, folder, TUNE_GENERATED_SEED))
    n_seeds = args.seeds or (5 if comparing else 2)
    first = args.first_seed if args.first_seed is not None else (0 if comparing else 1000)
    seeds = list(range(first, first + n_seeds))
    if comparing:
        results = compare(args.compare, instances, seeds, budget, args.workers)
        print(f"{len(instances)} instances x {len(seeds)} seeds, {budget.kind}={getattr(budget, budget.kind)}")
        print("| preset | geo-mean f / f(paper) | better | worse | Wilcoxon p | no path | mean run s |")
        print("|---|---:|---:|---:|---:|---:|---:|")
        for name, r in results.items():
            print(f"| {name} | {r['geo_ratio']:.4f} | {r['wins']} | {r['losses']} | {r['p']:.3g} | "
                  f"{r['failures']} | {r['wall']:.2f} |")
        first = args.compare[0]
        for other in args.compare[1:]:
            a, b = results[first]["f"], results[other]["f"]
            diffs = [x - y for x, y in zip(a, b, strict=True)]
            from scipy.stats import wilcoxon

            p = float(wilcoxon(a, b).pvalue) if any(diffs) else 1.0
            print(f"{first} vs {other}: geo-mean f ratio {geo_mean(x / y for x, y in zip(a, b, strict=True)):.4f}, "
                  f"better in {sum(d < 0 for d in diffs)}, worse in {sum(d > 0 for d in diffs)} of {len(diffs)}, "
                  f"Wilcoxon p = {p:.3g}")
        return 0
    study = tune(instances, seeds, budget, args.out, trials=args.trials, timeout=args.timeout,
                 sampler_seed=args.sampler_seed, workers=args.workers, knobs=args.knobs, enqueue=args.enqueue,
                 base=args.base, args_line=" ".join(shlex.quote(a) for a in argv))
    print(f"best {study.best_value:.4f} (trial {study.best_trial} of {study.trials}): {study.best_settings}")
    print(f"wrote {study.out / 'tuned.yml'} and {study.out / 'trials.jsonl'}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``agents/tune.py``."""
    return run_main(_main, argv)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
