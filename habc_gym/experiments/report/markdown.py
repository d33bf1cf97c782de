"""The report's ``report.md``: its tables of ``f``, RPI, statistics, paired comparisons, gaps and costs."""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from habc_gym.experiments.report.tables import ALPHA, gap, pooled_means

__all__ = ["markdown"]

DIGITS = 4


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


def markdown(folder, config, records, table, rpis, best, bounds, stats_rows, tukey_rows, paired_rows,
             figure_lines) -> list[str]:
    """The lines of ``report.md``: the runs, the tables of ``f`` and RPI, the statistics, the paired
    comparisons, the gaps to the lower bound, the cost, then ``figure_lines`` (the figures' sections)."""
    instances = [i.name for i in config.instances]
    algorithms = list(config.algorithms)
    return (_head_lines(folder, config, records, instances, algorithms)
            + _min_mean_lines(table, rpis, best, instances, algorithms)
            + _rpi_lines(table, rpis, best, instances, algorithms)
            + _statistics_lines(records, table, best, stats_rows, tukey_rows, algorithms)
            + _paired_lines(paired_rows, algorithms)
            + _bound_lines(table, bounds, instances, algorithms)
            + _cost_lines(records, algorithms)
            + figure_lines)


def _head_lines(folder, config, records, instances, algorithms) -> list[str]:
    """The title, the note and what was run."""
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
    return lines


def _min_mean_lines(table, rpis, best, instances, algorithms) -> list[str]:
    """Table 9's shape: min and mean ``f``."""
    lines = ["## Objective f: min and mean over the runs (Table 9)", "",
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
    return lines


def _rpi_lines(table, rpis, best, instances, algorithms) -> list[str]:
    """Tables 6-8's shape: mean ``f`` and RPI."""
    lines = ["## Mean f and RPI (Tables 6-8)", "",
             "RPI (Eq. 12) = 100 (mean f - best mean f) / best mean f per instance; the best is 0, in bold.", ""]
    header = ["Instance"] + [f"{a}" for a in algorithms] + [f"RPI {a}" for a in algorithms]
    rows = []
    for inst in instances:
        rows.append([inst] + [_mark(table[inst, a].mean, best[inst], DIGITS, "bold") for a in algorithms]
                    + [_mark(rpis[inst, a], 0.0, 2, "bold") for a in algorithms])
    rows.append(_means_row(["mean"], table, rpis, instances, algorithms, rpi_too=True))
    lines += _md_table(header, rows) + [""]
    return lines


def _statistics_lines(records, table, best, stats_rows, tukey_rows, algorithms) -> list[str]:
    """The ANOVA verdicts per instance and pooled, with the algorithms Tukey HSD ties with the best."""
    lines = ["## One-way ANOVA and Tukey HSD", "",
             f"Over the per-run f of each instance; the `all` row pools every run's RPI over the instances "
             f"(Eq. 12 with the run's f against the instance's best mean). Tukey HSD at 95 %: algorithms whose "
             f"mean does not differ significantly (p >= {ALPHA}) from the best one's. All pairs: tukey.csv.", ""]
    by_inst: dict[str, list[dict[str, Any]]] = {}
    for row in tukey_rows:
        by_inst.setdefault(row["instance"], []).append(row)
    rows = []
    rpi_means = pooled_means(records, best, algorithms)
    for s in stats_rows:
        inst = s["instance"]
        means = rpi_means if inst == "all" else {a: table[inst, a].mean for a in algorithms}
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
    return lines


def _bound_lines(table, bounds, instances, algorithms) -> list[str]:
    """The lower bound of every instance and each algorithm's gaps to it."""
    lines = ["## Gap to the lower bound", "",
             "LB is `habc-gym bound` (the corridor bound: min over clearance levels C_i, up to the exact neck "
             "C* of the plane, of w1 L(C_i) + w2 / C_(i+1); no path reaches it). Gap = 100 (f - LB) / LB, for "
             "the min and the mean f.", ""]
    header = ["Instance", "LB"] + [f"{a} min / mean gap %" for a in algorithms]
    rows = []
    for inst in instances:
        rows.append([inst, _fmt(bounds[inst])] + [f"{_fmt(gap(table[inst, a].min, bounds[inst]), 1)} / "
                                                   f"{_fmt(gap(table[inst, a].mean, bounds[inst]), 1)}"
                                                   for a in algorithms])
    gaps = []
    for a in algorithms:
        gmin, _ = _mean(gap(table[i, a].min, bounds[i]) for i in instances)
        gmean, _ = _mean(gap(table[i, a].mean, bounds[i]) for i in instances)
        gaps.append(f"{_fmt(gmin, 1)} / {_fmt(gmean, 1)}")
    rows.append(["Means", ""] + gaps)
    lines += _md_table(header, rows) + [""]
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


def _paired_lines(rows, algorithms) -> list[str]:
    """The first algorithm against each other one, all instances pooled (none: no lines)."""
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
