"""The headroom table: what any controller of ``HABCGA-v0`` could gain over the best static setting.

    python agents/headroom.py [--out DIR] [--workers 2] [--seeds 5] [--seeds-10x 2] [--generated 12]
                              [--kind-trials 16] [--instance-trials 16] [--schedule-trials 24]

Every row plans the same (problem, seed) runs under the same deterministic budget and is compared
with global ``tuned`` (:data:`REFERENCE`) on them, paired by seed:

- ``paper``: the paper's settings; ``default``: the default preset (``fast``); ``tuned``: the
  shipped best static setting (``configs/planner/tuned.yml``, Optuna on the train split and
  generated maps);
- ``per-kind``: one setting per map kind of the generator (:data:`habc_gym.grid.generate.KINDS`),
  found by Optuna from ``tuned`` on the train-split instances of that kind and
  :data:`KIND_MAPS` generated maps of it (seeds :data:`KIND_SEED` on); a paper instance takes the
  setting of its map's kind (``laser`` maps take ``slam``'s);
- ``per-instance``: the oracle, one setting per evaluated problem, found by Optuna from ``tuned`` on
  that very problem with the tuning seeds (1000 on) and scored on the evaluation seeds (0 on);
- ``schedule``: a piecewise-constant schedule of the seven per-generation knobs over
  :data:`PHASES` phases of the budget (the bounds searched too), over ``tuned``'s static
  settings, found by Optuna on the train split and the generated tuning maps of ``tuned``'s own
  study (played by :class:`habc_gym.envs.control.SchedulePolicy` through ``HABCGA-v0``);
- ``learned``: the shipped dynamic controller (``policy="learned"``, under its card's preset).

Problems: the ``test`` split of ``configs/splits.yml`` and ``--generated`` unseen generated maps (the
six kinds in turn, seeds :data:`habc_gym.rl.evaluate.GENERATED_SEED` on, as ``agents/evaluate.py``
draws them). Budgets: the checks budget the shipped policy and ``tuned`` were made for
(:data:`BUDGET`) and ten times it; every tuned row was tuned at the first and is scored at both.
Seeds ``0 .. --seeds-1`` at the budget, ``0 .. --seeds-10x-1`` at 10x; no tuning ever saw them.

Per row, problem set and budget the table gives the geometric mean of ``f(row) / f(tuned)`` over
the pairs with its 95 % percentile bootstrap interval, the pairs better and worse than ``tuned``
and the two-sided Wilcoxon signed-rank p (:mod:`habc_gym.experiments.paired`); a pair where either
run found no path is left out of those and counted under "no path".

Everything is kept in ``--out`` (default ``logs/headroom``): the tuned settings (``kind/``,
``instance/``, ``schedule/``: each an Optuna study folder, ``settings.json`` once done), the runs
(``runs.jsonl``, appended as they finish) and ``table.md`` / ``table.json``. The same command on the
same folder resumes: a finished study or run is read back, not repeated.
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from habc_gym._paths import REPO_ROOT
from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig, preset
from habc_gym.errors import InputError
from habc_gym.params import plain
from habc_gym.rl.args import ArgParser, int_at_least, run_main
from habc_gym.rl.tune import Problem, Workers, geo_mean, problem_name, ratios, reference_runs, run_once

__all__ = ["BUDGET", "KIND_MAPS", "KIND_SEED", "PHASES", "REFERENCE", "ROWS", "instance_kind", "main",
           "schedule_phases", "table"]

REFERENCE = "tuned"
"""The row every other row is compared with."""
ROWS = ("paper", "default", "tuned", "per-kind", "per-instance", "schedule", "learned")
"""The rows of the table, in order."""
BUDGET = 12_500_000
"""The checks budget of the table's first half (the shipped policy's and ``tuned``'s)."""
KIND_MAPS = 3
"""Generated maps per kind that a per-kind setting is tuned on (beside the train split's instances)."""
KIND_SEED = 810_000
"""First seed of the per-kind tuning maps (apart from ``tuned``'s study maps, 800,000 on, and the
evaluation's unseen maps, 900,000 on)."""
TUNING_SEED = 1000
"""First tuning seed (the evaluation seeds start at 0)."""
PHASES = 2
"""Phases of the tuned schedule."""
STUDY_MAPS = 6
"""Generated maps of ``tuned``'s own study (``agents/tune.py --generated 6``), reused by the schedule's."""
_KIND_OF_INSTANCE = {"laser": "slam"}


def instance_kind(problem: Problem) -> str:
    """The generator kind of a problem: a generated map's own, a paper instance's map kind
    (``laser`` maps count as ``slam``)."""
    from habc_gym.grid.generate import KINDS
    from habc_gym.instances import get_instance

    if isinstance(problem, dict):
        kind = str(problem["name"]).split("-")[1]
    else:
        kind = _KIND_OF_INSTANCE.get(get_instance(problem).kind, get_instance(problem).kind)
    if kind not in KINDS:
        raise InputError(f"problem {problem_name(problem)!r}: kind {kind!r} is none of {', '.join(KINDS)}")
    return kind


# -- runs -----------------------------------------------------------------------------------------
def _job(job: dict[str, Any]) -> dict[str, Any]:
    """One run in a worker: ``job`` holds problem, seed, budget and either ``settings`` (a config)
    or a ``policy`` (``"learned"``, or ``{"bounds", "phases"}`` of a schedule over ``settings``)."""
    from habc_gym.envs.control import SchedulePolicy

    kwargs: dict[str, Any] = {"seed": job["seed"], **job["budget"]}
    if job.get("settings") is not None:
        kwargs["config"] = PlannerConfig.from_dict(job["settings"])
    policy = job.get("policy")
    if isinstance(policy, dict):
        kwargs["policy"] = SchedulePolicy(policy["phases"], policy["bounds"], source="full")
    elif policy is not None:
        kwargs["policy"] = policy
    return run_once(job["problem"], **kwargs)


# -- the tuned rows -------------------------------------------------------------------------------
def _tuned_setting(folder: Path, problems: Sequence[Problem], seeds: Sequence[int], trials: int, workers: int,
                   report: Callable[[str], None]) -> dict[str, Any]:
    """The best setting of an Optuna study from ``tuned`` (``folder/settings.json`` once done)."""
    from habc_gym.rl.tune import tune

    done = folder / "settings.json"
    if done.is_file():
        return json.loads(done.read_text(encoding="utf-8"))
    study = tune(problems, seeds, Budget(checks=BUDGET), folder, trials=trials, workers=workers, base=REFERENCE,
                 report=lambda line: None)
    settings = preset(REFERENCE).replace(**study.best_settings).to_dict()
    done.write_text(json.dumps({"value": study.best_value, "trials": study.trials,
                                "changes": study.best_settings, "settings": plain(settings)}, indent=1) + "\n",
                    encoding="utf-8")
    report(f"  {folder.name}: {study.best_value:.4f} after {study.trials} trials, {study.best_settings}")
    return json.loads(done.read_text(encoding="utf-8"))


def per_kind(out: Path, trials: int, workers: int, report: Callable[[str], None]) -> dict[str, dict[str, Any]]:
    """One tuned setting per generator kind (see the module docstring)."""
    from habc_gym.envs.splits import get_split
    from habc_gym.grid.generate import KINDS
    from habc_gym.rl.evaluate import generated_instances

    out = out / "kind"
    train = get_split("train")
    maps = generated_instances(len(KINDS) * KIND_MAPS, out / "maps", KIND_SEED)  # the kinds in turn
    found = {}
    for i, kind in enumerate(KINDS):
        problems = [*[name for name in train if instance_kind(name) == kind], *maps[i::len(KINDS)]]
        found[kind] = _tuned_setting(out / kind, problems, [TUNING_SEED], trials, workers, report)
    return found


def per_instance(out: Path, problems: Sequence[Problem], trials: int, workers: int,
                 report: Callable[[str], None]) -> dict[str, dict[str, Any]]:
    """One tuned setting per evaluated problem, tuned on it with the tuning seeds."""
    return {problem_name(p): _tuned_setting(out / "instance" / problem_name(p), [p], [TUNING_SEED, TUNING_SEED + 1],
                                            trials, workers, report) for p in problems}


def schedule_phases(values: dict[str, Any], phases: int = PHASES) -> dict[str, Any]:
    """A trial's flat values (``b1``, ``p_c@0`` ...) as ``{"bounds", "phases"}``."""
    bounds = sorted(float(values[f"b{i}"]) for i in range(1, phases))
    out = []
    for i in range(phases):
        out.append({k.split("@")[0]: v for k, v in values.items() if k.endswith(f"@{i}")})
    return {"bounds": bounds, "phases": out}


def schedule(out: Path, trials: int, workers: int, report: Callable[[str], None]) -> dict[str, Any]:
    """The tuned piecewise schedule over ``tuned`` (see the module docstring)."""
    import optuna

    from habc_gym.envs.control import action_knobs
    from habc_gym.envs.splits import get_split
    from habc_gym.rl.evaluate import generated_instances
    from habc_gym.rl.tune import SPACE, TUNE_GENERATED_SEED, Evaluator, search_space, suggest

    folder = out / "schedule"
    done = folder / "settings.json"
    if done.is_file():
        return json.loads(done.read_text(encoding="utf-8"))
    folder.mkdir(parents=True, exist_ok=True)
    problems = [*get_split("train"), *generated_instances(STUDY_MAPS, folder / "maps", TUNE_GENERATED_SEED)]
    seeds = [TUNING_SEED]
    base = preset(REFERENCE)
    knobs = [p.name for p in action_knobs("full")]
    space = search_space([k for k in knobs if k in {s.name for s in SPACE}])
    with Evaluator(problems, seeds, Budget(checks=BUDGET), workers=workers) as evaluator:
        reference = reference_runs(evaluator, base, folder / "reference.json", REFERENCE)
    jobs = [{"problem": p, "seed": s, "budget": {"checks": BUDGET}, "settings": base.to_dict()}
            for p in problems for s in seeds]
    sampler = optuna.samplers.TPESampler(seed=0, multivariate=True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    start = {f"{p.name}@{i}": plain(getattr(base, p.name)) for _, p in space for i in range(PHASES)}
    study.enqueue_trial({**start, **{f"b{i}": i / PHASES for i in range(1, PHASES)}})
    log = folder / "trials.jsonl"
    log.write_text("", encoding="utf-8")
    best: dict[str, Any] = {"value": math.inf}
    with Workers(workers) as runner:

        def objective(trial: Any) -> float:
            values: dict[str, Any] = {}
            for i in range(PHASES):
                phase = suggest(_Prefixed(trial, f"@{i}"), space)
                values.update({f"{k}@{i}": v for k, v in phase.items()})
            for i in range(1, PHASES):
                values[f"b{i}"] = round(trial.suggest_float(f"b{i}", 0.1, 0.9, step=0.05), 10)
            policy = schedule_phases(values)
            results = list(runner.map(_job, [{**job, "policy": policy} for job in jobs]))
            value = geo_mean(ratios(results, reference))
            with log.open("a", encoding="utf-8") as fh:
                fh.write(json.dumps({"trial": trial.number, "value": value, "policy": policy}) + "\n")
            if value < best["value"]:
                best.update(value=value, trial=trial.number, policy=policy)
            return value

        study.optimize(objective, n_trials=trials)
    done.write_text(json.dumps({"value": best["value"], "trial": best["trial"], "trials": trials,
                                "policy": best["policy"], "settings": plain(base.to_dict())}, indent=1) + "\n",
                    encoding="utf-8")
    report(f"  schedule: {best['value']:.4f} after {trials} trials, {best['policy']}")
    return json.loads(done.read_text(encoding="utf-8"))


class _Prefixed:
    """An Optuna trial whose parameter names carry a suffix (one phase of a schedule)."""

    def __init__(self, trial: Any, suffix: str) -> None:
        self.trial, self.suffix = trial, suffix

    def suggest_categorical(self, name: str, choices: Any) -> Any:
        return self.trial.suggest_categorical(name + self.suffix, choices)

    def suggest_int(self, name: str, low: int, high: int, log: bool = False) -> int:
        return self.trial.suggest_int(name + self.suffix, low, high, log=log)

    def suggest_float(self, name: str, low: float, high: float, step: float | None = None) -> float:
        return self.trial.suggest_float(name + self.suffix, low, high, step=step)


# -- evaluation -----------------------------------------------------------------------------------
def row_jobs(row: str, problem: Problem, kinds: dict[str, Any], instances: dict[str, Any],
             sched: dict[str, Any]) -> dict[str, Any]:
    """What a row runs on a problem: ``settings`` and/or ``policy``."""
    if row in ("paper", "tuned"):
        return {"settings": preset(row).to_dict()}
    if row == "default":
        from habc_gym.defaults import PLAN_PRESET

        return {"settings": preset(PLAN_PRESET).to_dict()}
    if row == "per-kind":
        return {"settings": kinds[instance_kind(problem)]["settings"]}
    if row == "per-instance":
        return {"settings": instances[problem_name(problem)]["settings"]}
    if row == "schedule":
        return {"settings": sched["settings"], "policy": sched["policy"]}
    if row == "learned":
        return {"settings": None, "policy": "learned"}
    raise InputError(f"row {row!r}: expected one of {', '.join(ROWS)}")


def evaluate(out: Path, problems: Sequence[Problem], rows: Sequence[str], budgets: dict[str, tuple[int, int]],
             tuned_rows: dict[str, Any], workers: int, report: Callable[[str], None]) -> list[dict[str, Any]]:
    """Every (budget, row, problem, seed) run, read back from ``out/runs.jsonl`` or run and appended."""
    path = out / "runs.jsonl"
    records = [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()] if path.is_file() else []
    have = {(r["budget"], r["row"], r["problem"], r["seed"]) for r in records}
    todo = []
    for label, (checks, n_seeds) in budgets.items():
        for row in rows:
            for problem in problems:
                for seed in range(n_seeds):
                    if (label, row, problem_name(problem), seed) not in have:
                        spec = row_jobs(row, problem, *tuned_rows)
                        todo.append({"problem": problem, "seed": seed, "budget": {"checks": checks}, **spec,
                                     "key": (label, row, problem_name(problem), seed)})
    report(f"runs: {len(records)} kept, {len(todo)} to run")
    t0 = time.perf_counter()
    with Workers(workers) as runner, path.open("a", encoding="utf-8") as fh:
        for i, (job, result) in enumerate(zip(todo, runner.map(_job, todo), strict=True)):
            label, row, name, seed = job["key"]
            record = {"budget": label, "row": row, "problem": name, "seed": seed, **result}
            fh.write(json.dumps(record) + "\n")
            fh.flush()
            records.append(record)
            if (i + 1) % 20 == 0 or i + 1 == len(todo):
                report(f"  {i + 1}/{len(todo)} runs, {time.perf_counter() - t0:.0f} s")
    return records


def table(records: Sequence[dict[str, Any]], problems: Sequence[Problem], rows: Sequence[str]) -> list[dict[str, Any]]:
    """Per budget, problem set and row: the paired statistics against :data:`REFERENCE`."""
    from habc_gym.experiments.paired import compare

    sets = {"test split": [problem_name(p) for p in problems if isinstance(p, str)],
            "unseen generated maps": [problem_name(p) for p in problems if isinstance(p, dict)]}
    out = []
    for label in dict.fromkeys(r["budget"] for r in records):
        mine = [r for r in records if r["budget"] == label]
        shaped = [{"algorithm": r["row"], "instance": r["problem"], "seed": r["seed"],
                   "feasible": r["f"] is not None, "objective": r["f"]} for r in mine]
        for scope, names in sets.items():
            if not names:
                continue
            for row in rows:
                runs = [r for r in mine if r["row"] == row and r["problem"] in names]
                if not runs:
                    continue
                cmp = compare(shaped, row, REFERENCE, names, scope)
                out.append({"budget": label, "set": scope, "row": row, "runs": len(runs),
                            "no_path": sum(r["f"] is None for r in runs), **cmp.to_dict()})
    return out


def _fmt(x: float | None, digits: int = 3) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def _p(x: float | None) -> str:
    return "-" if x is None else f"{x:.2g}"


def markdown(rows: Sequence[dict[str, Any]]) -> str:
    """The table as markdown, a section per budget and problem set."""
    lines = []
    for label in dict.fromkeys(r["budget"] for r in rows):
        for scope in dict.fromkeys(r["set"] for r in rows if r["budget"] == label):
            part = [r for r in rows if r["budget"] == label and r["set"] == scope]
            lines += [f"**{scope}, {label}** ({part[0]['runs']} runs a row)", "",
                      f"| row | f / f({REFERENCE}) (geo-mean) | 95 % interval | better / worse | Wilcoxon p "
                      "| no path |",
                      "|---|---:|---|---:|---:|---:|"]
            for r in part:
                interval = "-" if r["ratio_low"] is None else f"[{r['ratio_low']:.3f}, {r['ratio_high']:.3f}]"
                lines.append(f"| {r['row']} | {_fmt(r['ratio'])} | {interval} | {r['a_better']} / {r['b_better']} | "
                             f"{_p(r['wilcoxon_p']) if r['row'] != REFERENCE else '-'} | {r['no_path']} |")
            lines.append("")
    return "\n".join(lines)


# -- command line ---------------------------------------------------------------------------------
def build_parser() -> ArgParser:
    """The argument parser of ``agents/headroom.py``."""
    p = ArgParser(prog="agents/headroom.py", description="The headroom table: every row against global tuned.")
    p.add_argument("--out", type=Path, default=None, help="output folder (default logs/headroom)")
    p.add_argument("--workers", type=int_at_least(1), default=2, help="processes (default 2)")
    p.add_argument("--seeds", type=int_at_least(1), default=5, help="evaluation seeds at the budget (default 5)")
    p.add_argument("--seeds-10x", type=int_at_least(0), default=2,
                   help="evaluation seeds at 10x the budget (default 2; 0: no 10x half)")
    p.add_argument("--generated", type=int_at_least(0), default=12, help="unseen generated maps (default 12)")
    p.add_argument("--kind-trials", type=int_at_least(1), default=16, help="Optuna trials per kind (default 16)")
    p.add_argument("--instance-trials", type=int_at_least(1), default=16,
                   help="Optuna trials per problem (default 16)")
    p.add_argument("--schedule-trials", type=int_at_least(1), default=24,
                   help="Optuna trials of the schedule (default 24)")
    p.add_argument("--rows", nargs="+", default=list(ROWS), help=f"rows (default: {' '.join(ROWS)})")
    return p


def _main(argv: list[str]) -> int:
    from habc_gym.envs.splits import get_split
    from habc_gym.rl.evaluate import GENERATED_SEED, generated_instances

    args = build_parser().parse_args(argv)
    bad = [r for r in args.rows if r not in ROWS]
    if bad:
        raise InputError(f"--rows {bad[0]!r}: expected some of {', '.join(ROWS)}")
    rows = [r for r in ROWS if r in args.rows or r == REFERENCE]
    out = args.out or REPO_ROOT / "logs" / "headroom"
    out.mkdir(parents=True, exist_ok=True)

    def report(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    problems: list[Problem] = [*get_split("test"), *generated_instances(args.generated, out / "maps", GENERATED_SEED)]
    kinds = per_kind(out, args.kind_trials, args.workers, report) if "per-kind" in rows else {}
    instances = (per_instance(out, problems, args.instance_trials, args.workers, report)
                 if "per-instance" in rows else {})
    sched = schedule(out, args.schedule_trials, args.workers, report) if "schedule" in rows else {}
    budgets = {f"checks={BUDGET:,}": (BUDGET, args.seeds)}
    if args.seeds_10x:
        budgets[f"checks={10 * BUDGET:,} (10x)"] = (10 * BUDGET, args.seeds_10x)
    records = evaluate(out, problems, rows, budgets, (kinds, instances, sched), args.workers, report)
    result = table(records, problems, rows)
    (out / "table.json").write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    text = markdown(result)
    (out / "table.md").write_text(text + "\n", encoding="utf-8")
    print(text)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``agents/headroom.py``."""
    return run_main(_main, argv)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
