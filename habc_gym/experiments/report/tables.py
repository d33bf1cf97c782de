"""The report's numbers: per-cell ``f``, RPI, ANOVA and Tukey HSD, the lower bound and its gaps, the
paired comparisons, and the rows of its CSV files."""

from __future__ import annotations

import csv
import math
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from habc_gym.experiments.config import ExperimentConfig, load_grid

__all__ = ["ALPHA", "Cell", "anova", "best_means", "cells", "gap", "lower_bounds", "paired_rows", "pooled_means",
           "pooled_rpi", "rpi", "run_rows", "run_rpi", "statistics_rows", "summary_rows", "tukey", "write_csv"]

#: The significance level of the ANOVA and Tukey HSD verdicts.
ALPHA = 0.05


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


def pooled_rpi(records, best, algorithms) -> dict[str, list[float]]:
    """Every run's RPI (its ``f`` against its instance's best mean), per algorithm."""
    pooled: dict[str, list[float]] = {a: [] for a in algorithms}
    for r in records:
        if r.get("feasible") and r["algorithm"] in pooled:
            value = run_rpi(float(r["objective"]), best.get(r["instance"]))
            if value is not None:
                pooled[r["algorithm"]].append(value)
    return pooled


def pooled_means(records, best, algorithms) -> dict[str, float | None]:
    """The mean of :func:`pooled_rpi` per algorithm (None where it has no run with a path)."""
    return {a: (float(np.mean(v)) if v else None) for a, v in pooled_rpi(records, best, algorithms).items()}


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


def statistics_rows(records: list[dict[str, Any]], table: dict[tuple[str, str], Cell], instances: Sequence[str],
                    algorithms: Sequence[str], best: dict[str, float | None]) -> tuple[list[dict], list[dict]]:
    """The rows of ``anova.csv`` and ``tukey.csv``: per instance over the runs' ``f``, then (``all``) over
    every run's RPI pooled."""
    stats_rows, tukey_rows = [], []
    pooled = pooled_rpi(records, best, algorithms)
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


def paired_rows(records, instances, algorithms) -> list[Any]:
    """The first algorithm against each other one: all instances pooled, then per instance."""
    from habc_gym.experiments.paired import compare

    if len(algorithms) < 2:
        return []
    ref = algorithms[0]
    rows = [compare(records, ref, b) for b in algorithms[1:]]
    rows += [compare(records, ref, b, [inst], scope=inst) for inst in instances for b in algorithms[1:]]
    return rows


def lower_bounds(config: ExperimentConfig) -> dict[str, float | None]:
    """The corridor lower bound of ``f`` (:func:`habc_gym.bound.lower_bound`) of every instance (None where
    it is infinite: no path)."""
    from habc_gym.bound import lower_bound
    from habc_gym.problem import Problem

    out = {}
    for spec in config.instances:
        b = lower_bound(Problem(load_grid(spec), spec.start, spec.goal, min_clearance=config.min_clearance))
        out[spec.name] = b.objective if math.isfinite(b.objective) else None
    return out


def gap(value: float | None, bound: float | None) -> float | None:
    """``100 (value - bound) / bound``, the gap of an ``f`` to the lower bound in per cent."""
    return None if value is None or bound is None else 100.0 * (value - bound) / bound


def summary_rows(table, rpis, bounds, records, instances, algorithms) -> list[dict[str, Any]]:
    """The rows of ``summary.csv``: one per instance and algorithm."""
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
                         "bound": bounds[inst], "gap_min_pct": gap(c.min, bounds[inst]),
                         "gap_mean_pct": gap(c.mean, bounds[inst]),
                         "mean_seconds": float(np.mean(secs[inst, alg])) if secs.get((inst, alg)) else None,
                         "mean_cpu_seconds": float(np.mean(cpus[inst, alg])) if cpus.get((inst, alg)) else None,
                         "mean_evaluations": float(np.mean(evals[inst, alg])) if evals.get((inst, alg)) else None})
    return rows


def run_rows(records, best) -> list[dict[str, Any]]:
    """The rows of ``runs.csv``: one per run, sorted by instance, algorithm and seed."""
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


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    """Write ``rows`` (dicts of the same keys; None written empty) as a CSV file with a header (an empty
    file when there are none)."""
    with open(path, "w", newline="", encoding="utf-8") as fh:
        if not rows:
            return
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if v is None else v for k, v in row.items()})
