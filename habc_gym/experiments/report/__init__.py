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

The code is in four modules beside :func:`write_report`: :mod:`~habc_gym.experiments.report.loading`
(run directories in), :mod:`~habc_gym.experiments.report.tables` (the numbers and the CSV rows),
:mod:`~habc_gym.experiments.report.markdown` (``report.md``) and
:mod:`~habc_gym.experiments.report.figures` (the PNG files).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from habc_gym.errors import InputError
from habc_gym.experiments.report.figures import curve, draw_figures, safe_name
from habc_gym.experiments.report.loading import combine_experiments, load_experiment
from habc_gym.experiments.report.markdown import markdown
from habc_gym.experiments.report.tables import (
    Cell,
    anova,
    best_means,
    cells,
    lower_bounds,
    paired_rows,
    rpi,
    run_rows,
    run_rpi,
    statistics_rows,
    summary_rows,
    tukey,
    write_csv,
)
from habc_gym.experiments.store import RUNS_FILE

__all__ = ["Cell", "anova", "best_means", "cells", "combine_experiments", "curve", "load_experiment", "rpi", "run_rpi",
           "safe_name", "tukey", "write_report"]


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
    bounds = lower_bounds(config)
    stats_rows, tukey_rows = statistics_rows(records, table, instances, algorithms, best)
    paired = paired_rows(records, instances, algorithms)

    write_csv(out / "summary.csv", summary_rows(table, rpis, bounds, records, instances, algorithms))
    write_csv(out / "runs.csv", run_rows(records, best))
    write_csv(out / "anova.csv", stats_rows)
    write_csv(out / "tukey.csv", tukey_rows)
    write_csv(out / "paired.csv", [p.to_dict() for p in paired])
    figure_lines: list[str] = []
    n_png = 0
    if figures:
        n_png, figure_lines = draw_figures(out, config, records, best, tukey_rows, instances, algorithms,
                                           set(path_instances) if path_instances else set(instances))
    md = markdown(folder, config, records, table, rpis, best, bounds, stats_rows, tukey_rows, paired, figure_lines)
    (out / "report.md").write_text("\n".join(md) + "\n", encoding="utf-8")
    return (f"report.md, summary.csv, runs.csv, anova.csv, tukey.csv, paired.csv and {n_png} PNG figures from "
            f"{len(records)} runs")
