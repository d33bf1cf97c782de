"""The report of an experiment directory: Markdown, CSV and PNG, shaped like the paper's Section 5.

:func:`write_report` reads ``DIR/config.json`` and ``DIR/runs.jsonl`` and writes into ``REPORT_DIR``.
It also takes several run directories of the same instances, seeds, budget and ``min_clearance``
(say one experiment's peers and another's default-preset row, run at another time): their
algorithms are put side by side, each from the first directory that holds it
(:func:`combine_experiments`), and ``algorithms`` picks and orders the columns (its first is the
reference of the paired comparisons). It writes:

``report.md``
    the tables and notes below, with the figures linked;
``summary.csv``
    one row per instance and algorithm: runs, runs with a path, min / mean / std of ``f``, RPI,
    the lower bound and the gaps to it, mean seconds, CPU seconds and evaluations;
``runs.csv``
    one row per run: instance, algorithm, seed, feasible, objective, its RPI, length, mindis,
    smoothness, vertices, generations, evaluations, checks, seconds, cpu_seconds (the run's CPU
    time, set-up included, where the record has it), reason (no paths, no history:
    small enough to keep where ``runs.jsonl`` is not);
``anova.csv``, ``tukey.csv``
    one-way ANOVA (:func:`scipy.stats.f_oneway`) and Tukey HSD (:func:`scipy.stats.tukey_hsd`,
    95 %) over the per-run ``f`` of each instance, and over the per-run RPI of all instances pooled
    (the ``all`` rows);
``paired.csv``
    paired comparisons of the config's first algorithm with each other one over the same
    (instance, seed) runs (:mod:`habc_gym.experiments.paired`): wins, ties, losses, the Wilcoxon
    signed-rank p, the rank-biserial correlation and the geometric-mean ``f`` ratio with its
    bootstrap interval, over all instances (``scope`` ``all``) and per instance;
``convergence.png``
    every algorithm's mean over all its runs of best ``f`` / the run's first best ``f`` against the
    budget's measure (generations, evaluations or seconds);
``anova.png``, ``tukey.png``
    as Fig. 4-7: box plots of the per-run RPI pooled over the instances, and the 95 % Tukey HSD
    intervals of every pair of algorithms on it;
``convergence/<instance>.png``
    Fig. 10: best ``f`` against the budget's measure (generations, evaluations or seconds) and
    against evaluations (seconds under an evaluation budget), mean and +- one standard deviation
    over the seeds, drawn where every seed's run has started;
``paths/<instance>__<algorithm>.png``
    Fig. 9: the best path of each algorithm on each instance (or on the instances
    ``path_instances`` names).

Definitions (where the paper is silent, these are ours):

- ``f`` of a run is its returned path's exact objective. Runs without a path (``feasible: false``)
  have no ``f``: they are counted (``with a path`` k/n) and left out of min, mean and statistics.
- RPI (Eq. 12) ``= 100 (f_c - f_b) / f_b``: in the tables ``f_c`` is an algorithm's mean ``f`` on
  the instance and ``f_b`` the best (lowest) mean of all algorithms there (Tables 6-8 read so; the
  best algorithm scores 0). A run's own RPI (``runs.csv``, the pooled statistics) puts the run's
  ``f`` in place of the mean, against the same ``f_b``.
- ``Means`` rows average an algorithm's values over the instances where it has one.
- Best values are marked: the lowest min ``f`` with a dagger (as Table 9), the lowest mean and
  the zero RPI in bold; ties all marked.
- Gap to the lower bound (the corridor bound of :func:`habc_gym.bound.lower_bound`, ``habc-gym bound``):
  ``100 (f - LB) / LB`` for the min and the mean ``f``.
- ANOVA and Tukey need two or more algorithms with two or more runs with a path; where every run of
  every algorithm scored the same ``f`` there is no within-group variance and both are ``n/a``.
"""

from __future__ import annotations

import csv
import json
import math
import re
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from habc_gym.errors import InputError
from habc_gym.experiments.config import ExperimentConfig, config_from_resolved, load_grid
from habc_gym.experiments.store import CONFIG_FILE, RUNS_FILE, read_runs, require_unique

__all__ = ["Cell", "anova", "cells", "combine_experiments", "load_experiment", "rpi", "run_rpi", "tukey",
           "write_report"]

ALPHA = 0.05
DIGITS = 4


@dataclass(frozen=True)
class Cell:
    """The runs of one algorithm on one instance."""

    runs: int
    values: np.ndarray  # f of the runs with a path, in seed order

    @property
    def feasible(self) -> int:
        return int(len(self.values))

    @property
    def min(self) -> float | None:
        return float(self.values.min()) if len(self.values) else None

    @property
    def mean(self) -> float | None:
        return float(self.values.mean()) if len(self.values) else None

    @property
    def std(self) -> float | None:
        """Sample standard deviation (0 for a single run)."""
        if not len(self.values):
            return None
        return float(self.values.std(ddof=1)) if len(self.values) > 1 else 0.0


def load_experiment(folder: str | Path) -> tuple[ExperimentConfig, list[dict[str, Any]]]:
    """The config and the records of a run directory (read only; a torn last line is ignored).

    Raises:
        InputError: not a run directory, a malformed record, or a run stored twice.
    """
    folder = Path(folder)
    path = folder / CONFIG_FILE
    if not path.is_file():
        raise InputError(f"{folder}: not a run directory (no {CONFIG_FILE}); expected the --out DIR of "
                         "habc-gym experiment")
    try:
        config = config_from_resolved(json.loads(path.read_text(encoding="utf-8"))["config"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"{path}: cannot be read as a run directory's config ({exc})") from None
    records = read_runs(folder / RUNS_FILE)
    require_unique(folder / RUNS_FILE, records)
    return config, records


#: What run directories must share to be reported side by side.
_SHARED = ("instances", "seeds", "budget", "min_clearance")


def combine_experiments(folders: Sequence[str | Path], algorithms: Sequence[str] | None = None
                        ) -> tuple[ExperimentConfig, list[dict[str, Any]]]:
    """One config and the records of several run directories of the same instances (names, grids,
    start, goal), seeds, budget and ``min_clearance``: the algorithms of all of them (each from the
    first directory that lists it), restricted to and ordered as ``algorithms`` when given.

    Raises:
        InputError: no directory, a directory that is not a run directory, directories of
            different instances, seeds, budget or clearance, or an algorithm none of them holds.
    """
    from dataclasses import replace

    from habc_gym.experiments.config import fingerprint

    if not folders:
        raise InputError("report: expected at least one run directory")
    loaded = [(Path(f), *load_experiment(f)) for f in folders]
    first_dir, first, _ = loaded[0]
    base = fingerprint(first.resolved())
    source: dict[str, Path] = {}
    for folder, config, _ in loaded:
        other = fingerprint(config.resolved())
        differ = [k for k in _SHARED if other[k] != base[k]]
        if differ:
            raise InputError(f"{folder}: its {', '.join(differ)} differ from those of {first_dir}; expected run "
                             "directories of the same instances, seeds, budget and min_clearance")
        for alg in config.algorithms:
            source.setdefault(alg, folder)
    chosen = list(source) if algorithms is None else list(algorithms)
    missing = [a for a in chosen if a not in source]
    if missing or not chosen or len(set(chosen)) != len(chosen):
        raise InputError(f"report: algorithms {','.join(chosen) or '(none)'}: expected distinct names among those "
                         f"of the run directories ({', '.join(source)})")
    records = [r for folder, _, runs in loaded for r in runs
               if r["algorithm"] in chosen and source[r["algorithm"]] == folder]
    notes = [c.note.strip() for _, c, _ in loaded if c.note.strip()]
    config = replace(first, algorithms=tuple(chosen), note="\n\n".join(dict.fromkeys(notes)))
    return config, records


def cells(records: Iterable[dict[str, Any]], instances: Sequence[str],
          algorithms: Sequence[str]) -> dict[tuple[str, str], Cell]:
    """Every (instance, algorithm) of the config with the ``f`` of its stored runs."""
    runs: dict[tuple[str, str], list[tuple[int, float | None]]] = {(i, a): [] for i in instances for a in algorithms}
    for r in records:
        key = (r["instance"], r["algorithm"])
        if key in runs:
            value = r.get("objective") if r.get("feasible") else None
            runs[key].append((int(r["seed"]), None if value is None else float(value)))
    out = {}
    for key, items in runs.items():
        items.sort(key=lambda t: t[0])
        out[key] = Cell(len(items), np.array([v for _, v in items if v is not None], dtype=np.float64))
    return out


def best_means(table: dict[tuple[str, str], Cell], instances: Sequence[str],
               algorithms: Sequence[str]) -> dict[str, float | None]:
    """``f_b`` of Eq. 12 per instance: the lowest mean ``f`` over the algorithms (None: no path)."""
    out = {}
    for inst in instances:
        means = [table[inst, a].mean for a in algorithms if table[inst, a].mean is not None]
        out[inst] = min(means) if means else None  # type: ignore[type-var]
    return out


def rpi(table: dict[tuple[str, str], Cell], instances: Sequence[str],
        algorithms: Sequence[str]) -> dict[tuple[str, str], float | None]:
    """Eq. 12 per instance and algorithm: ``100 (mean_c - f_b) / f_b``."""
    best = best_means(table, instances, algorithms)
    out: dict[tuple[str, str], float | None] = {}
    for inst in instances:
        for alg in algorithms:
            mean, f_b = table[inst, alg].mean, best[inst]
            out[inst, alg] = None if mean is None or f_b is None else 100.0 * (mean - f_b) / f_b
    return out


def run_rpi(value: float | None, f_b: float | None) -> float | None:
    """Eq. 12 for one run's ``f``."""
    return None if value is None or f_b is None else 100.0 * (value - f_b) / f_b


def _groups(groups: dict[str, np.ndarray]) -> tuple[list[str], list[np.ndarray], str | None]:
    names = [a for a, v in groups.items() if len(v) >= 2]
    values = [np.asarray(groups[a], dtype=np.float64) for a in names]
    if len(names) < 2:
        return names, values, "fewer than two algorithms with two or more runs with a path"
    if all(np.ptp(v) == 0 for v in values):
        return names, values, "no within-group variance (every run of each algorithm scored the same f)"
    return names, values, None


def anova(groups: dict[str, np.ndarray]) -> dict[str, Any]:
    """One-way ANOVA over the groups with two or more values: ``F``, ``p``, degrees of freedom,
    the algorithms compared; ``F`` and ``p`` None (with ``reason``) where it is not defined."""
    from scipy import stats

    names, values, reason = _groups(groups)
    out: dict[str, Any] = {"algorithms": names, "F": None, "p": None, "df_between": len(names) - 1,
                           "df_within": int(sum(len(v) for v in values)) - len(names), "reason": reason}
    if reason is None:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            res = stats.f_oneway(*values)
        if math.isfinite(float(res.statistic)) and math.isfinite(float(res.pvalue)):
            out["F"], out["p"] = float(res.statistic), float(res.pvalue)
        else:
            out["reason"] = "not defined for these values"
    return out


def tukey(groups: dict[str, np.ndarray], confidence: float = 0.95) -> list[dict[str, Any]]:
    """Tukey HSD, every pair once: ``a``, ``b``, ``diff`` (mean a - mean b), the confidence
    interval ``low``, ``high`` and ``p``; empty where it is not defined (see :func:`anova`)."""
    from scipy import stats

    names, values, reason = _groups(groups)
    if reason is not None:
        return []
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        res = stats.tukey_hsd(*values)
        ci = res.confidence_interval(confidence)
    rows = []
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            rows.append({"a": names[i], "b": names[j], "diff": float(res.statistic[i, j]),
                         "low": float(ci.low[i, j]), "high": float(ci.high[i, j]), "p": float(res.pvalue[i, j])})
    return rows


# -- writing ---------------------------------------------------------------------------------------
def _fmt(value: float | None, digits: int = DIGITS) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def _p(value: float | None) -> str:
    return "—" if value is None else (f"{value:.3g}" if value >= 1e-4 else f"{value:.2e}")


def _md_table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def _mark(value: float | None, best: float | None, digits: int, mark: str) -> str:
    text = _fmt(value, digits)
    if value is None or best is None or value != best:
        return text
    return f"**{text}**" if mark == "bold" else f"{text}†"


def _mean(values: Iterable[float | None]) -> tuple[float | None, bool]:
    """Mean of the defined values and whether some were missing."""
    values = list(values)
    known = [v for v in values if v is not None]
    return (float(np.mean(known)) if known else None), len(known) < len(values)


def safe_name(text: str) -> str:
    """A file-name-safe form of an instance or algorithm name."""
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_") or "x"
    if name != text:
        import hashlib

        name += "-" + hashlib.sha1(text.encode()).hexdigest()[:6]
    return name


def write_report(folder: str | Path | Sequence[str | Path], out: str | Path, *, figures: bool = True,
                 algorithms: Sequence[str] | None = None, path_instances: Sequence[str] | None = None) -> str:
    """Write the report of the run directory ``folder`` (or of several, side by side:
    :func:`combine_experiments`) into ``out`` (see the module docstring).

    Args:
        algorithms: the algorithms to report, in this order (default: all, in the directories' order).
        path_instances: the instances whose best paths are drawn (default: all).

    Returns:
        A one-line description of what was written.

    Raises:
        InputError: ``folder`` is not a run directory, holds no runs, the directories do not fit
            together, a name is unknown, or ``out`` cannot be written.
    """
    folders = [Path(folder)] if isinstance(folder, (str, Path)) else [Path(f) for f in folder]
    out = Path(out)
    config, records = combine_experiments(folders, algorithms)
    folder = folders[0] if len(folders) == 1 else Path(" + ".join(str(f) for f in folders))
    if not records:
        raise InputError(f"{' + '.join(str(f / RUNS_FILE) for f in folders)}: no runs stored yet; expected at least "
                         "one finished run")
    names = [i.name for i in config.instances]
    unknown = [i for i in (path_instances or ()) if i not in names]
    if unknown:
        raise InputError(f"report: path instance {unknown[0]!r}: expected one of the experiment's instances "
                         f"({', '.join(names)})")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{out}: cannot create the report folder ({exc.strerror or exc})") from None
    instances = [i.name for i in config.instances]
    algorithms = list(config.algorithms)
    table = cells(records, instances, algorithms)
    best = best_means(table, instances, algorithms)
    rpis = rpi(table, instances, algorithms)
    bounds = _bounds(config)
    stats_rows, tukey_rows = _statistics(records, table, instances, algorithms, best)
    paired_rows = _paired(records, instances, algorithms)

    _write_csv(out / "summary.csv", _summary_rows(table, rpis, bounds, records, instances, algorithms))
    _write_csv(out / "runs.csv", _run_rows(records, best))
    _write_csv(out / "anova.csv", stats_rows)
    _write_csv(out / "tukey.csv", tukey_rows)
    _write_csv(out / "paired.csv", [p.to_dict() for p in paired_rows])
    figure_lines: list[str] = []
    n_png = 0
    if figures:
        n_png, figure_lines = _figures(out, config, records, table, instances, algorithms,
                                       set(path_instances) if path_instances else set(instances))
        n_stat, stat_lines = _statistics_figures(out, _pooled_rpi(records, best, algorithms),
                                                 [t for t in tukey_rows if t["instance"] == "all"])
        n_png += n_stat
        n_conv, conv_lines = _overall_convergence(out, config, records, algorithms)
        n_png += n_conv
        figure_lines = stat_lines + conv_lines + figure_lines
    md = _markdown(folder, config, records, table, rpis, best, bounds, stats_rows, tukey_rows, figure_lines)
    md[md.index(_BOUND_HEADING):md.index(_BOUND_HEADING)] = _paired_lines(paired_rows, algorithms)
    (out / "report.md").write_text("\n".join(md) + "\n", encoding="utf-8")
    return (f"report.md, summary.csv, runs.csv, anova.csv, tukey.csv, paired.csv and {n_png} PNG figures from "
            f"{len(records)} runs")


def _bounds(config: ExperimentConfig) -> dict[str, float | None]:
    from habc_gym.bound import lower_bound
    from habc_gym.problem import Problem

    out = {}
    for spec in config.instances:
        b = lower_bound(Problem(load_grid(spec), spec.start, spec.goal, min_clearance=config.min_clearance))
        out[spec.name] = b.objective if math.isfinite(b.objective) else None
    return out


def _gap(value: float | None, bound: float | None) -> float | None:
    return None if value is None or bound is None else 100.0 * (value - bound) / bound


def _statistics(records: list[dict[str, Any]], table: dict[tuple[str, str], Cell], instances: Sequence[str],
                algorithms: Sequence[str], best: dict[str, float | None]) -> tuple[list[dict], list[dict]]:
    stats_rows, tukey_rows = [], []
    pooled = _pooled_rpi(records, best, algorithms)
    jobs = [(inst, {a: table[inst, a].values for a in algorithms}) for inst in instances]
    jobs.append(("all", {a: np.array(v) for a, v in pooled.items()}))
    for inst, groups in jobs:
        res = anova(groups)
        stats_rows.append({"instance": inst, "measure": "rpi" if inst == "all" else "f", "F": res["F"], "p": res["p"],
                           "df_between": res["df_between"], "df_within": res["df_within"],
                           "algorithms": " ".join(res["algorithms"]), "reason": res["reason"] or ""})
        for row in tukey(groups):
            tukey_rows.append({"instance": inst, "measure": "rpi" if inst == "all" else "f", **row})
    return stats_rows, tukey_rows


def _summary_rows(table, rpis, bounds, records, instances, algorithms) -> list[dict[str, Any]]:
    secs: dict[tuple[str, str], list[float]] = {}
    cpus: dict[tuple[str, str], list[float]] = {}
    evals: dict[tuple[str, str], list[float]] = {}
    for r in records:
        key = (r["instance"], r["algorithm"])
        if r.get("seconds") is not None:
            secs.setdefault(key, []).append(float(r["seconds"]))
        if r.get("cpu_seconds") is not None:
            cpus.setdefault(key, []).append(float(r["cpu_seconds"]))
        if r.get("evaluations") is not None:
            evals.setdefault(key, []).append(float(r["evaluations"]))
    rows = []
    for inst in instances:
        for alg in algorithms:
            c = table[inst, alg]
            rows.append({"instance": inst, "algorithm": alg, "runs": c.runs, "with_path": c.feasible,
                         "min_f": c.min, "mean_f": c.mean, "std_f": c.std, "rpi": rpis[inst, alg],
                         "bound": bounds[inst], "gap_min_pct": _gap(c.min, bounds[inst]),
                         "gap_mean_pct": _gap(c.mean, bounds[inst]),
                         "mean_seconds": float(np.mean(secs[inst, alg])) if secs.get((inst, alg)) else None,
                         "mean_cpu_seconds": float(np.mean(cpus[inst, alg])) if cpus.get((inst, alg)) else None,
                         "mean_evaluations": float(np.mean(evals[inst, alg])) if evals.get((inst, alg)) else None})
    return rows


def _run_rows(records, best) -> list[dict[str, Any]]:
    rows = []
    for r in sorted(records, key=lambda r: (r["instance"], r["algorithm"], int(r["seed"]))):
        value = float(r["objective"]) if r.get("feasible") else None
        rows.append({"instance": r["instance"], "algorithm": r["algorithm"], "seed": r["seed"],
                     "feasible": bool(r.get("feasible")), "objective": value,
                     "rpi": run_rpi(value, best.get(r["instance"])),
                     "length": r.get("length"), "mindis": r.get("mindis"), "smoothness": r.get("smoothness"),
                     "vertices": r.get("vertices"), "generations": r.get("generations"),
                     "evaluations": r.get("evaluations"), "checks": r.get("checks"), "seconds": r.get("seconds"),
                     "cpu_seconds": r.get("cpu_seconds"), "reason": r.get("reason") or ""})
    return rows


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        if not rows:
            return
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if v is None else v for k, v in row.items()})


def _markdown(folder, config, records, table, rpis, best, bounds, stats_rows, tukey_rows, figure_lines) -> list[str]:
    instances = [i.name for i in config.instances]
    algorithms = list(config.algorithms)
    budget = ", ".join(f"{k} {v:g}" for k, v in config.budget.to_dict().items())
    lines = [f"# Experiment report: {folder}", ""]
    if config.note:
        lines += [config.note.strip(), ""]
    lines += [f"- {len(instances)} instances x {len(algorithms)} algorithms x {len(config.seeds)} seeds, budget "
              f"{budget}, min_clearance {config.min_clearance:g} px.",
              f"- {len(records)} of {len(config.runs)} runs stored"
              + ("." if len(records) == len(config.runs) else ": the experiment is incomplete; the tables use the "
                 "stored runs.")]
    infeasible = sum(1 for r in records if not r.get("feasible"))
    if infeasible:
        lines.append(f"- {infeasible} runs found no path; they are counted and left out of min, mean and statistics.")
    workers = {int(r.get("workers") or 1) for r in records}
    backends = {r.get("backend", "local") for r in records}
    lines.append(f"- Backend {', '.join(sorted(backends))}; workers {', '.join(map(str, sorted(workers)))}.")
    if config.budget.seconds is not None and (max(workers) > 1 or "ray" in backends):
        lines.append("- **Timings are noisy**: a wall-clock budget with several workers sharing a machine gives "
                     "each run less and more variable CPU time; `--workers 1` is the paper's setting.")
    elif config.budget.seconds is not None:
        lines.append("- The budget is wall-clock time: results depend on the machine and are not reproducible "
                     "bit for bit.")
    versions = {json.dumps(r.get("versions", {}), sort_keys=True) for r in records}
    if len(versions) > 1:
        lines.append(f"- The runs mix {len(versions)} sets of package versions (see runs.jsonl `versions`).")
    elif versions:
        v = json.loads(next(iter(versions)))
        lines.append("- Versions: " + ", ".join(f"{k} {v[k]}" for k in v if k != "platform") + ".")
    lines.append("")

    # Table 9 shape: min and mean
    lines += ["## Objective f: min and mean over the runs (Table 9)", "",
              "Lowest min marked †, lowest mean in bold. Runs with a path / runs shown where some found none.", ""]
    header = ["Instance"] + [f"{a} {k}" for a in algorithms for k in ("min", "mean")]
    rows = []
    partial = any(table[i, a].feasible < table[i, a].runs for i in instances for a in algorithms)
    for inst in instances:
        mins = [table[inst, a].min for a in algorithms if table[inst, a].min is not None]
        best_min = min(mins) if mins else None
        row = [inst]
        for a in algorithms:
            c = table[inst, a]
            tail = f" ({c.feasible}/{c.runs})" if partial and c.feasible < c.runs else ""
            row += [_mark(c.min, best_min, DIGITS, "dagger") + tail, _mark(c.mean, best[inst], DIGITS, "bold")]
        rows.append(row)
    rows.append(_means_row(["min", "mean"], table, rpis, instances, algorithms))
    lines += _md_table(header, rows) + [""]

    # Tables 6-8 shape: mean and RPI
    lines += ["## Mean f and RPI (Tables 6-8)", "",
              "RPI (Eq. 12) = 100 (mean f - best mean f) / best mean f per instance; the best is 0, in bold.", ""]
    header = ["Instance"] + [f"{a}" for a in algorithms] + [f"RPI {a}" for a in algorithms]
    rows = []
    for inst in instances:
        rows.append([inst] + [_mark(table[inst, a].mean, best[inst], DIGITS, "bold") for a in algorithms]
                    + [_mark(rpis[inst, a], 0.0, 2, "bold") for a in algorithms])
    rows.append(_means_row(["mean"], table, rpis, instances, algorithms, rpi_too=True))
    lines += _md_table(header, rows) + [""]

    # statistics
    lines += ["## One-way ANOVA and Tukey HSD", "",
              f"Over the per-run f of each instance; the `all` row pools every run's RPI over the instances "
              f"(Eq. 12 with the run's f against the instance's best mean). Tukey HSD at 95 %: algorithms whose "
              f"mean does not differ significantly (p >= {ALPHA}) from the best one's. All pairs: tukey.csv.", ""]
    by_inst: dict[str, list[dict[str, Any]]] = {}
    for row in tukey_rows:
        by_inst.setdefault(row["instance"], []).append(row)
    rows = []
    pooled_means = _pooled_means(records, best, algorithms)
    for s in stats_rows:
        inst = s["instance"]
        means = pooled_means if inst == "all" else {a: table[inst, a].mean for a in algorithms}
        tied = _tied_with_best(means, by_inst.get(inst, []))
        rows.append([inst, _fmt(s["F"], 3), _p(s["p"]),
                     "—" if s["p"] is None else ("yes" if s["p"] < ALPHA else "no"),
                     ", ".join(tied) if s["p"] is not None else (s["reason"] or "—")])
    lines += _md_table(["Instance", "F", "p", f"differ (p < {ALPHA})", "tied with the best (Tukey)"], rows) + [""]
    pooled = by_inst.get("all", [])
    if pooled:
        lines += ["Tukey HSD on the pooled RPI (all instances):", ""]
        lines += _md_table(["A", "B", "mean A - mean B", "95 % CI", "p"],
                           [[t["a"], t["b"], f"{t['diff']:.3f}", f"[{t['low']:.3f}, {t['high']:.3f}]", _p(t["p"])]
                            for t in pooled]) + [""]

    # bound
    lines += [_BOUND_HEADING, "",
              "LB is `habc-gym bound` (the corridor bound: min over clearance levels C_i of w1 L(C_i) + w2 / C_(i+1); "
              "no path reaches it). Gap = 100 (f - LB) / LB, for the min "
              "and the mean f.", ""]
    header = ["Instance", "LB"] + [f"{a} min / mean gap %" for a in algorithms]
    rows = []
    for inst in instances:
        rows.append([inst, _fmt(bounds[inst])] + [f"{_fmt(_gap(table[inst, a].min, bounds[inst]), 1)} / "
                                                   f"{_fmt(_gap(table[inst, a].mean, bounds[inst]), 1)}"
                                                   for a in algorithms])
    gaps = []
    for a in algorithms:
        gmin, _ = _mean(_gap(table[i, a].min, bounds[i]) for i in instances)
        gmean, _ = _mean(_gap(table[i, a].mean, bounds[i]) for i in instances)
        gaps.append(f"{_fmt(gmin, 1)} / {_fmt(gmean, 1)}")
    rows.append(["Means", ""] + gaps)
    lines += _md_table(header, rows) + [""]
    lines += _cost_lines(records, algorithms)
    lines += figure_lines
    return lines


def _cost_lines(records, algorithms) -> list[str]:
    """What the runs cost: CPU seconds per run (median, mean, max) and in all, per algorithm."""
    cpu = {a: [float(r["cpu_seconds"]) for r in records if r["algorithm"] == a and r.get("cpu_seconds") is not None]
           for a in algorithms}
    if not any(cpu.values()):
        return []
    rows = [[a, str(len(v)), _fmt(float(np.median(v)), 1), _fmt(float(np.mean(v)), 1), _fmt(max(v), 1),
             _fmt(sum(v) / 3600.0, 2)] for a, v in cpu.items() if v]
    total = sum(sum(v) for v in cpu.values())
    return ["## Cost", "",
            "CPU seconds per run (`cpu_seconds`: the run's process time, its set-up included; unlike the wall "
            f"`seconds` it does not grow with the machine's other load). In all {total / 3600.0:.2f} CPU core-hours "
            "over the runs that record it.", ""] + _md_table(
        ["Algorithm", "runs", "median", "mean", "max", "core-hours"], rows) + [""]


_BOUND_HEADING = "## Gap to the lower bound"


def _paired(records, instances, algorithms) -> list[Any]:
    """The first algorithm against each other one: all instances pooled, then per instance."""
    from habc_gym.experiments.paired import compare

    if len(algorithms) < 2:
        return []
    ref = algorithms[0]
    rows = [compare(records, ref, b) for b in algorithms[1:]]
    rows += [compare(records, ref, b, [inst], scope=inst) for inst in instances for b in algorithms[1:]]
    return rows


def _paired_lines(rows, algorithms) -> list[str]:
    pooled = [r for r in rows if r.scope == "all"]
    if not pooled:
        return []
    ref = algorithms[0]
    lines = ["## Paired comparisons", "",
             f"A = `{ref}` (the config's first algorithm) against each other algorithm B over the same (instance, "
             "seed) runs, all instances pooled; runs without a path leave their pair out. Wilcoxon signed-rank "
             "(two-sided); rank-biserial r = (R+ - R-) / (R+ + R-) over the non-zero differences, positive where A "
             "has the lower f; geo-mean ratio = exp(mean log(f_A / f_B)), below 1 where A is lower, with a 95 % "
             "percentile bootstrap interval. Per instance: paired.csv.", ""]
    body = []
    for r in pooled:
        ci = ("—" if r.ratio_low is None else f"[{r.ratio_low:.4f}, {r.ratio_high:.4f}]")
        body.append([r.b, str(r.pairs), f"{r.a_better} / {r.ties} / {r.b_better}", _p(r.wilcoxon_p),
                     _fmt(r.rank_biserial, 3), _fmt(r.ratio), ci])
    lines += _md_table(["B", "pairs", "A better / tied / B better", "Wilcoxon p", "rank-biserial r",
                        "geo-mean f_A / f_B", "95 % CI"], body) + [""]
    return lines


def _measure(config: ExperimentConfig) -> tuple[str, str]:
    """The history column of the budget's measure and the second axis of the convergence figures."""
    if config.budget.generations is not None:
        return "generation", "evaluations"
    if config.budget.evaluations is not None:
        return "evaluations", "seconds"
    if config.budget.checks is not None:
        return "checks", "seconds"
    return "seconds", "evaluations"


def _overall_convergence(out: Path, config: ExperimentConfig, records, algorithms) -> tuple[int, list[str]]:
    """``convergence.png``: per algorithm, the mean over its runs of best f / the run's first best f
    against the budget's measure (the normalisation puts every instance on one scale)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    key, _ = _measure(config)
    series: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for r in records:
        h = r.get("history") or {}
        xs, ys = h.get(key), h.get("objective")
        if r.get("feasible") and r["algorithm"] in algorithms and xs and ys and None not in xs and None not in ys:
            y = np.asarray(ys, dtype=np.float64)
            series.setdefault(r["algorithm"], []).append((np.asarray(xs, dtype=np.float64), y / y[0]))
    if not series:
        return 0, []
    hi = max(x[-1] for runs in series.values() for x, _ in runs)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for a_index, alg in enumerate(algorithms):
        if alg not in series:
            continue
        lo = max(x[0] for x, _ in series[alg])
        grid = np.linspace(lo, hi if hi > lo else lo + 1.0, 300)
        ys = np.vstack([curve(x, y, grid) for x, y in series[alg]])
        ax.plot(grid, np.nanmean(ys, axis=0), color=f"C{a_index % 10}", label=alg, linewidth=1.5)
    ax.set_xlabel(key)
    ax.set_ylabel("best f / first best f (mean over runs)")
    ax.set_title(f"all instances, {len(config.seeds)} seeds", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=100)
    plt.close(fig)
    return 1, ["## Convergence, all instances", "",
               f"Mean over every run of best f / the run's first best f, against {key} (the budget's measure); "
               "drawn from where every run of the algorithm has started.", "", "![convergence](convergence.png)", ""]


def _means_row(kinds, table, rpis, instances, algorithms, rpi_too=False) -> list[str]:
    values: dict[str, list[tuple[float | None, bool]]] = {k: [] for k in kinds}
    for a in algorithms:
        for k in kinds:
            values[k].append(_mean(getattr(table[i, a], k) for i in instances))
    rpi_means = [_mean(rpis[i, a] for i in instances) for a in algorithms] if rpi_too else []

    def cells_of(pairs, digits, mark):
        known = [v for v, _ in pairs if v is not None]
        best = min(known) if known else None
        return [_mark(v, best, digits, mark) + ("*" if missing else "") for v, missing in pairs]

    row = ["Means"]
    if kinds == ["min", "mean"]:
        mins, means = cells_of(values["min"], DIGITS, "dagger"), cells_of(values["mean"], DIGITS, "bold")
        for m, n in zip(mins, means, strict=True):
            row += [m, n]
    else:
        row += cells_of(values["mean"], DIGITS, "bold")
    if rpi_too:
        row += cells_of(rpi_means, 2, "bold")
    return row


def _pooled_rpi(records, best, algorithms) -> dict[str, list[float]]:
    """Every run's RPI (its ``f`` against its instance's best mean), per algorithm."""
    pooled: dict[str, list[float]] = {a: [] for a in algorithms}
    for r in records:
        if r.get("feasible") and r["algorithm"] in pooled:
            value = run_rpi(float(r["objective"]), best.get(r["instance"]))
            if value is not None:
                pooled[r["algorithm"]].append(value)
    return pooled


def _pooled_means(records, best, algorithms) -> dict[str, float | None]:
    return {a: (float(np.mean(v)) if v else None) for a, v in _pooled_rpi(records, best, algorithms).items()}


def _tied_with_best(means: dict[str, float | None], pairs: list[dict[str, Any]]) -> list[str]:
    known = {a: m for a, m in means.items() if m is not None}
    if not known or not pairs:
        return []
    leader = min(known, key=lambda a: known[a])
    tied = [leader]
    for t in pairs:
        if leader in (t["a"], t["b"]) and t["p"] >= ALPHA:
            tied.append(t["b"] if t["a"] == leader else t["a"])
    return tied


# -- figures -----------------------------------------------------------------------------------------
def curve(xs: Sequence[float], ys: Sequence[float], grid: np.ndarray) -> np.ndarray:
    """A best-so-far step curve (value of the last entry at or before each grid point; NaN before the
    first entry; the last value held after the end)."""
    xs, ys = np.asarray(xs, dtype=np.float64), np.asarray(ys, dtype=np.float64)
    idx = np.searchsorted(xs, grid, side="right") - 1
    out = np.full(grid.shape, np.nan)
    ok = idx >= 0
    out[ok] = ys[idx[ok]]
    return out


def _figures(out: Path, config: ExperimentConfig, records, table, instances, algorithms,
             path_instances: set[str]) -> tuple[int, list[str]]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from habc_gym.render import save_path_figure

    (out / "convergence").mkdir(exist_ok=True)
    (out / "paths").mkdir(exist_ok=True)
    by_cell: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in records:
        by_cell.setdefault((r["instance"], r["algorithm"]), []).append(r)
    count = 0
    lines = ["## Convergence (Fig. 10)", "",
             f"Best f so far against {' and against '.join(_measure(config))}: mean over the seeds, band "
             "+- one standard deviation, drawn where every seed's run has started.", ""]
    path_lines = ["## Best paths (Fig. 9)", ""]
    for inst in instances:
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
        drawn = False
        for a_index, alg in enumerate(algorithms):
            runs = [r for r in by_cell.get((inst, alg), [])
                    if r.get("feasible") and r.get("history", {}).get("objective")]
            if not runs:
                continue
            colour = f"C{a_index % 10}"
            for ax, key in zip(axes, _measure(config), strict=True):
                series = [(np.asarray(r["history"][key], dtype=float),
                           np.asarray(r["history"]["objective"], dtype=float))
                          for r in runs if r["history"].get(key) and None not in r["history"][key]]
                if not series:
                    continue
                lo = max(x[0] for x, _ in series)
                hi = max(x[-1] for x, _ in series)
                grid = np.linspace(lo, hi if hi > lo else lo + 1.0, 200)
                ys = np.vstack([curve(x, y, grid) for x, y in series])
                mean, std = ys.mean(axis=0), ys.std(axis=0)
                ax.plot(grid, mean, color=colour, label=alg, linewidth=1.4)
                ax.fill_between(grid, mean - std, mean + std, color=colour, alpha=0.18, linewidth=0)
                drawn = True
            if inst not in path_instances:
                continue
            best = min(runs, key=lambda r: r["objective"])
            name = f"{safe_name(inst)}__{safe_name(alg)}.png"
            spec = config.instance(inst)
            title = (f"{inst}  {alg}  seed {best['seed']}\nf={best['objective']:.4f}  L={best['length']:.1f}  "
                     f"mindis={best['mindis']:.2f}  turn={best['smoothness']:.3f}  n={best['vertices']}")
            save_path_figure(load_grid(spec), np.asarray(best["path"]), spec.start, spec.goal, out / "paths" / name,
                             title=title, dpi=100)
            count += 1
            path_lines.append(f"![{inst} {alg}](paths/{name})")
        if drawn:
            for ax, key in zip(axes, _measure(config), strict=True):
                ax.set_xlabel(key)
                ax.set_ylabel("best f")
                ax.grid(alpha=0.3)
            axes[0].legend(fontsize=7)
            fig.suptitle(inst, fontsize=10)
            fig.tight_layout()
            name = f"{safe_name(inst)}.png"
            fig.savefig(out / "convergence" / name, dpi=100)
            count += 1
            lines.append(f"![{inst}](convergence/{name})")
        plt.close(fig)
    return count, lines + [""] + path_lines + [""]


def _statistics_figures(out: Path, pooled: dict[str, list[float]],
                        pairs: list[dict[str, Any]]) -> tuple[int, list[str]]:
    """As Fig. 4-7: box plots of the per-run RPI pooled over the instances (``anova.png``) and the
    Tukey HSD intervals of every pair on it (``tukey.png``, red where significant)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    names = [a for a, v in pooled.items() if v]
    if not names:
        return 0, []
    fig, ax = plt.subplots(figsize=(max(4.0, 1.3 * len(names) + 1.5), 3.8))
    ax.boxplot([pooled[a] for a in names], showmeans=True)
    ax.set_xticks(range(1, len(names) + 1), names, rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("RPI of a run (%)")
    ax.set_title("per-run RPI, all instances", fontsize=9)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(out / "anova.png", dpi=100)
    plt.close(fig)
    lines = ["## Statistics figures (Fig. 4-7)", "", "![per-run RPI](anova.png)"]
    if not pairs:
        return 1, lines + [""]
    fig, ax = plt.subplots(figsize=(6.5, 0.45 * len(pairs) + 1.2))
    for y, t in enumerate(pairs):
        colour = "tab:red" if t["p"] < ALPHA else "tab:blue"
        ax.errorbar(t["diff"], y, xerr=[[t["diff"] - t["low"]], [t["high"] - t["diff"]]], fmt="o", color=colour,
                    capsize=3)
    ax.axvline(0.0, color="grey", linewidth=0.8)
    ax.set_yticks(range(len(pairs)), [f"{t['a']} - {t['b']}" for t in pairs], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("mean RPI difference, 95 % Tukey HSD (red: p < 0.05)", fontsize=9)
    ax.grid(alpha=0.3, axis="x")
    fig.tight_layout()
    fig.savefig(out / "tukey.png", dpi=100)
    plt.close(fig)
    return 2, lines + ["![Tukey HSD](tukey.png)", ""]
