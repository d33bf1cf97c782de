"""The report's PNG figures: convergence (Fig. 10 and all instances pooled), best paths (Fig. 9), and
the box plots and Tukey intervals of the per-run RPI (Fig. 4-7)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from habc_gym.experiments.config import ExperimentConfig, load_grid
from habc_gym.experiments.report.tables import ALPHA, pooled_rpi

__all__ = ["curve", "draw_figures", "instance_figures", "overall_convergence", "safe_name", "statistics_figures"]


def safe_name(text: str) -> str:
    """A file-name-safe form of an instance or algorithm name."""
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_") or "x"
    if name != text:
        import hashlib

        name += "-" + hashlib.sha1(text.encode()).hexdigest()[:6]
    return name


def _pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (unless a backend was chosen already)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _measure(config: ExperimentConfig) -> tuple[str, str]:
    """The history column of the budget's measure and the second axis of the convergence figures."""
    if config.budget.generations is not None:
        return "generation", "evaluations"
    if config.budget.evaluations is not None:
        return "evaluations", "seconds"
    if config.budget.checks is not None:
        return "checks", "seconds"
    return "seconds", "evaluations"


def curve(xs: Sequence[float], ys: Sequence[float], grid: np.ndarray) -> np.ndarray:
    """A best-so-far step curve (value of the last entry at or before each grid point; NaN before the
    first entry; the last value held after the end)."""
    xs, ys = np.asarray(xs, dtype=np.float64), np.asarray(ys, dtype=np.float64)
    idx = np.searchsorted(xs, grid, side="right") - 1
    out = np.full(grid.shape, np.nan)
    ok = idx >= 0
    out[ok] = ys[idx[ok]]
    return out


def draw_figures(out: Path, config: ExperimentConfig, records, best, tukey_rows, instances, algorithms,
                 path_instances: set[str]) -> tuple[int, list[str]]:
    """Every figure of the report into ``out``: the number of PNG files written and the Markdown
    sections that show them (the statistics figures, the pooled convergence, then per instance)."""
    n_png, instance_lines = instance_figures(out, config, records, instances, algorithms, path_instances)
    n_stat, stat_lines = statistics_figures(out, pooled_rpi(records, best, algorithms),
                                            [t for t in tukey_rows if t["instance"] == "all"])
    n_conv, conv_lines = overall_convergence(out, config, records, algorithms)
    return n_png + n_stat + n_conv, stat_lines + conv_lines + instance_lines


def overall_convergence(out: Path, config: ExperimentConfig, records, algorithms) -> tuple[int, list[str]]:
    """``convergence.png``: per algorithm, the mean over its runs of best f / the run's first best f
    against the budget's measure (the normalisation puts every instance on one scale)."""
    plt = _pyplot()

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


def instance_figures(out: Path, config: ExperimentConfig, records, instances, algorithms,
                     path_instances: set[str]) -> tuple[int, list[str]]:
    """Fig. 10 and Fig. 9: ``convergence/<instance>.png`` (best ``f`` against the budget's measure and
    the second axis, mean and +- one standard deviation over the seeds) and
    ``paths/<instance>__<algorithm>.png`` (the best run's path) for the ``path_instances``."""
    plt = _pyplot()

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


def statistics_figures(out: Path, pooled: dict[str, list[float]],
                       pairs: list[dict[str, Any]]) -> tuple[int, list[str]]:
    """As Fig. 4-7: box plots of the per-run RPI pooled over the instances (``anova.png``) and the
    Tukey HSD intervals of every pair on it (``tukey.png``, red where significant)."""
    plt = _pyplot()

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
