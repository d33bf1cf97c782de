"""The paper's claims (Tables 6-9) against an experiment's reports: the generated part of
docs/paper_claims.md.

Reads the folders written by ``habc-gym report`` for the Table 9 protocol and for the ablations
(``summary.csv`` for the algorithms, ``runs.csv`` for the values, ``paired.csv`` for the paired
statistics), optionally the clear set's, and replaces the text
between the markers ``<!-- claims:begin -->`` and ``<!-- claims:end -->`` of the document (or prints
it). Every number is computed from those files; the paper's numbers are the constants below.

    python scripts/paper_claims.py --table9 results/table9 --ablations results/ablations \
        [--clear results/table9_clear] --doc docs/paper_claims.md

While an experiment is still running, the means use, per instance, only the seeds that every
algorithm has run, and leave out the instances where that is none (the block says how many
instances and which seeds). The paired statistics are the report's, over every pair stored.

Verdicts (the rules, so that a reader can check them):

- a "lowest mean" claim is *reproduced* when HABC-GA has the lowest mean f over the instances and
  the paired Wilcoxon test against every other algorithm gives p < 0.05 with the geo-mean ratio's
  95 % interval below 1; *partly* when it has the lowest mean without that; *not* otherwise;
- an "instances won" claim (22 of 24, all 24) is *reproduced* when we count at least the paper's
  share minus one instance, *partly* when at least half, *not* otherwise;
- an ablation claim (HABC-GA better than the variant, mean RPI X) is *reproduced* when HABC-GA is
  better by the paired test (p < 0.05, interval below 1) and wins at least the paper's share of
  instances minus one; *partly* when the paired test holds alone; *not* otherwise;
- the components' order (Fig. 7) is *reproduced* when the variants' mean RPIs order as the paper's.

The block also gives Table 9 per instance (min and mean over the seeds) and the statistics of the
paper's Figs. 4-8 (one-way ANOVA of the runs' RPIs per figure, Tukey HSD among the components);
with ``--figures DIR`` it draws them there (box plots, Tukey intervals) and links them.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import defaultdict
from pathlib import Path

ALPHA = 0.05
BEGIN, END = "<!-- claims:begin -->", "<!-- claims:end -->"

#: Table 9's Means row (min, mean) per algorithm, and its counts.
PAPER_T9 = {"SPSFA": (5.41, 6.42), "PSO-SA": (5.56, 6.73), "IAACO": (5.06, 5.75), "PSO-MFB": (5.67, 7.08),
            "IMOABC": (5.24, 5.66), "HABC-GA": (4.81, 5.08)}
PAPER_T9_BEST_MEAN = 22
PAPER_T9_BEST_MIN = {"HABC-GA": 12, "IMOABC": 12}
#: Tables 6-8: the variants' mean f and mean RPI (HABC-GA 5.08, RPI 0), HABC-GA better on all 24,
#: and the group each table's RPI is computed in.
PAPER_ABL = {"HABC-GA_NG": (5.98, 15.42), "HABC-GA_WO": (6.11, 18.24), "HABC-GA_NB": (5.42, 5.87),
             "HABC-GA_ND": (5.39, 5.23)}
TABLES = {"HABC-GA_NG": ("Table 6", ("HABC-GA", "HABC-GA_NG", "HABC-GA_WO")),
          "HABC-GA_WO": ("Table 6", ("HABC-GA", "HABC-GA_NG", "HABC-GA_WO")),
          "HABC-GA_NB": ("Table 7", ("HABC-GA", "HABC-GA_NB")),
          "HABC-GA_ND": ("Table 8", ("HABC-GA", "HABC-GA_ND"))}
REF = "HABC-GA"


def read(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


class Report:
    """One report folder: per (instance, algorithm) mean and min f, runs, paired rows, run rows."""

    def __init__(self, folder: Path, required: set[str] | None = None) -> None:
        self.folder = folder
        self.summary = read(folder / "summary.csv")
        self.paired = [r for r in read(folder / "paired.csv") if r["scope"] == "all"]
        self.runs = read(folder / "runs.csv")
        self.algorithms = list(dict.fromkeys(r["algorithm"] for r in self.summary))
        # a partial experiment: per instance, only the seeds every algorithm has run count, so
        # that every mean is over the same runs; instances where an algorithm has no path left out
        done: dict[tuple[str, str], dict[int, float | None]] = defaultdict(dict)
        for r in self.runs:
            done[r["instance"], r["algorithm"]][int(r["seed"])] = (
                float(r["objective"]) if r["feasible"] == "True" and r["objective"] else None)
        self.mean: dict[tuple[str, str], float] = {}
        self.min: dict[tuple[str, str], float] = {}
        self.count: dict[tuple[str, str], tuple[int, int]] = {}
        self.instances, seeds, kept = [], set(), set()
        for inst in dict.fromkeys(r["instance"] for r in self.summary):
            common = set.intersection(*(set(done[inst, a]) for a in self.algorithms))
            values = {a: [done[inst, a][k] for k in sorted(common)] for a in self.algorithms}
            need = self.algorithms if required is None else [a for a in self.algorithms if a in required]
            if not common or any(all(v is None for v in values[a]) for a in need):
                continue
            self.instances.append(inst)
            seeds |= common
            kept |= {(inst, k) for k in common}
            for a in self.algorithms:
                known = [v for v in values[a] if v is not None]
                self.count[inst, a] = (len(known), len(values[a]))
                if known:  # an algorithm outside ``required`` may have no path here
                    self.mean[inst, a], self.min[inst, a] = sum(known) / len(known), min(known)
        self.seeds = sorted(seeds)
        self.runs = [r for r in self.runs if (r["instance"], int(r["seed"])) in kept]

    def mean_of(self, alg: str, stat: str = "mean") -> float:
        """The mean over the instances of ``alg``'s mean (or min) f, where it has one."""
        table = self.mean if stat == "mean" else self.min
        values = [table[i, alg] for i in self.instances if (i, alg) in table]
        return sum(values) / len(values)

    def covered(self, alg: str) -> str:
        """"" when ``alg`` has a path on every instance, else " (k of n instances)"."""
        k = sum(1 for i in self.instances if (i, alg) in self.mean)
        return "" if k == len(self.instances) else f" ({k} of {len(self.instances)} instances)"

    def best_count(self, alg: str, among: tuple[str, ...] | None = None, stat: str = "mean") -> int:
        table = self.mean if stat == "mean" else self.min
        among = among or tuple(self.algorithms)
        return sum(1 for i in self.instances if (i, alg) in table
                   and table[i, alg] == min(table[i, a] for a in among if (i, a) in table))

    def rpi_mean(self, alg: str, among: tuple[str, ...]) -> float:
        """Eq. 12 in the group ``among`` (each paper table's own), averaged over the instances."""
        values = []
        for i in self.instances:
            best = min(self.mean[i, a] for a in among)  # type: ignore[type-var]
            values.append(100.0 * (self.mean[i, alg] - best) / best)  # type: ignore[operator]
        return sum(values) / len(values)

    def pair(self, b: str) -> dict[str, str] | None:
        for r in self.paired:
            if r["a"] == REF and r["b"] == b:
                return r
        return None

    def generations(self, alg: str) -> tuple[float, float]:
        """(lowest per-instance median, overall median) of the generations of ``alg``'s runs."""
        by_inst: dict[str, list[float]] = defaultdict(list)
        for r in self.runs:
            if r["algorithm"] == alg and r["generations"]:
                by_inst[r["instance"]].append(float(r["generations"]))
        medians = [median(v) for v in by_inst.values()]
        return min(medians), median([g for v in by_inst.values() for g in v])


def median(values: list[float]) -> float:
    s = sorted(values)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def significant(row: dict[str, str] | None) -> bool:
    return (row is not None and row["wilcoxon_p"] != "" and float(row["wilcoxon_p"]) < ALPHA
            and row["ratio_high"] != "" and float(row["ratio_high"]) < 1.0)


def stats_text(row: dict[str, str] | None) -> str:
    if row is None:
        return "—"
    p = float(row["wilcoxon_p"]) if row["wilcoxon_p"] else None
    ptxt = "—" if p is None else (f"{p:.2g}" if p >= 1e-4 else f"{p:.1e}")
    ci = "—" if not row["ratio_low"] else f"[{float(row['ratio_low']):.4f}, {float(row['ratio_high']):.4f}]"
    return (f"{row['pairs']} pairs, HABC-GA better/tied/worse {row['a_better']}/{row['ties']}/{row['b_better']}, "
            f"Wilcoxon p = {ptxt}, r = {float(row['rank_biserial']):.3f}, geo-mean ratio "
            f"{float(row['ratio']):.4f} {ci}")


def share_ok(ours: int, n: int, paper: int, of: int = 24) -> str:
    if ours >= paper * n / of - 1:
        return "reproduced"
    return "partly" if ours >= n / 2 else "not"


def endpoint_caps(instances: list[str]) -> dict[str, float]:
    """Per instance, the lower of the start's and the goal's clearance: no path's mindis exceeds it."""
    import numpy as np

    from habc_gym.experiments.config import InstanceSpec, load_grid
    from habc_gym.instances import get_instance
    from habc_gym.problem import Problem

    caps = {}
    for name in instances:
        inst = get_instance(name)
        grid = load_grid(InstanceSpec(inst.name, str(inst.map_path), inst.start, inst.goal, builtin=True))
        p = Problem(grid, inst.start, inst.goal)
        caps[name] = min(float(p.path_clearances(np.array([q, q], dtype=float))[0]) for q in (inst.start, inst.goal))
    return caps


def capped_share(report: Report, caps: dict[str, float], alg: str) -> tuple[int, int]:
    """Runs of ``alg`` (with a path) whose mindis is the endpoints' cap (to 1e-6 px), and all of them."""
    hit = total = 0
    for r in report.runs:
        if r["algorithm"] == alg and r["feasible"] == "True" and r["instance"] in caps:
            total += 1
            hit += abs(float(r["mindis"]) - caps[r["instance"]]) <= 1e-6
    return hit, total


def table9_lines(t9: Report) -> list[str]:
    n = len(t9.instances)
    algs = t9.algorithms
    means = {a: t9.mean_of(a) for a in algs}
    six = tuple(a for a in algs if a in PAPER_T9)  # the claims are about the paper's six
    order = sorted(six, key=lambda a: means[a])
    second = next(a for a in order if a != REF)
    best_mean = t9.best_count(REF, among=six)
    peers = [a for a in six if a != REF]
    every = all(significant(t9.pair(b)) for b in peers)
    lowest = order[0] == REF
    verdict = "reproduced" if lowest and every else ("partly" if lowest else "not")
    lines = [f"### Table 9 ({n} instances with runs of every algorithm, {seed_text(t9.seeds)})", "",
             "The claims compare the paper's six algorithms; RRT\\* (ours) is in the paired table only.", "",
             "| Claim | Paper | Ours | Verdict |", "|---|---|---|---|"]
    drop = 100.0 * (means[second] - means[REF]) / means[second]
    lines.append(f"| HABC-GA has the lowest mean f, 10.18 % below the second best (IMOABC) | 5.08 vs 5.66 | "
                 f"{means[REF]:.4f} vs {means[second]:.4f} ({second}, second best); HABC-GA "
                 f"{'lowest' if lowest else f'ranks {order.index(REF) + 1}'}; {drop:.2f} % below {second} | "
                 f"{verdict} |")
    lines.append(f"| HABC-GA has the best mean f on 22 of 24 instances | 22 / 24 | {best_mean} / {n} | "
                 f"{share_ok(best_mean, n, PAPER_T9_BEST_MEAN)} |")
    mins = {a: t9.best_count(a, among=six, stat="min") for a in six}
    holder = max((a for a in six if a != REF), key=lambda a: mins[a])
    v_min = ("reproduced" if mins[REF] >= 12 * n / 24 - 1 and holder == "IMOABC"
             else "partly" if mins[REF] >= 12 * n / 24 - 1 or holder == "IMOABC" else "not")
    lines.append(f"| The lowest min f: HABC-GA on 12 of 24 instances, IMOABC on the other 12 | 12 + 12 | "
                 f"HABC-GA {mins[REF]}, {holder} {mins[holder]} (most among the others) of {n} | {v_min} |")
    rank_imo = order.index("IMOABC") + 1 if "IMOABC" in order else None
    lines.append(f"| IMOABC is the second best by mean f | 2nd of 6 | "
                 f"{'—' if rank_imo is None else f'rank {rank_imo} of {len(six)}'} (order: {', '.join(order)}) | "
                 f"{'reproduced' if second == 'IMOABC' else 'not'} |")
    lines += ["", "Paired comparisons of HABC-GA with each algorithm, all instances pooled (per instance: "
              "`paired.csv` of the report):", "",
              "| Algorithm | paper mean min / mean f | our mean min / mean f | best mean on (among the paper's six "
              "and itself) | paired statistics |",
              "|---|---|---|---|---|"]
    for a in order + [a for a in algs if a not in six]:
        paper = PAPER_T9.get(a)
        ptxt = "—" if paper is None else f"{paper[0]:.2f} / {paper[1]:.2f}"
        stat = "reference" if a == REF else stats_text(t9.pair(a))
        among = six if a in six else (*six, a)  # the paper's six, and an algorithm of ours beside them
        lines.append(f"| {a} | {ptxt} | {t9.mean_of(a, 'min'):.4f} / {means[a]:.4f}{t9.covered(a)} | "
                     f"{t9.best_count(a, among=among)} | {stat} |")
    low, mid = t9.generations(REF)
    fails = {a: sum(t9.count[i, a][1] - t9.count[i, a][0] for i in t9.instances) for a in algs}
    lines += ["", f"HABC-GA ran a median of {mid:.0f} generations (the lowest per-instance median: {low:.0f}). "
              "Runs without a path: " + ", ".join(f"{a} {fails[a]}" for a in algs) + ".", ""]
    return lines


def ablation_lines(ab: Report) -> list[str]:
    n = len(ab.instances)
    lines = [f"### Tables 6-8 ({n} instances with every algorithm's runs, {seed_text(ab.seeds)})", "",
             "RPI (Eq. 12) is computed within each paper table's own group (Table 6: HABC-GA, NG, WO; "
             "Table 7: HABC-GA, NB; Table 8: HABC-GA, ND), as the paper's tables are.", "",
             "| Claim | Paper | Ours | Paired statistics (HABC-GA vs the variant) | Verdict |",
             "|---|---|---|---|---|"]
    ours_rpi = {}
    for v, (pf, prpi) in PAPER_ABL.items():
        if v not in ab.algorithms:
            continue
        table, group = TABLES[v]
        group = tuple(a for a in group if a in ab.algorithms)
        rpi = ab.rpi_mean(v, group)
        ours_rpi[v] = rpi
        wins = sum(1 for i in ab.instances if ab.mean[i, REF] < ab.mean[i, v])
        row = ab.pair(v)
        sig = significant(row)
        verdict = "reproduced" if sig and wins >= n - 1 else ("partly" if sig else "not")
        lines.append(f"| {table}: HABC-GA beats {v} on every instance; {v}'s mean f and mean RPI | "
                     f"24 / 24; {pf:.2f}, RPI {prpi:.2f} | {wins} / {n}; {ab.mean_of(v):.4f} (HABC-GA "
                     f"{ab.mean_of(REF):.4f}), RPI {rpi:.2f} | {stats_text(row)} | {verdict} |")
    if len(ours_rpi) == 4:
        ga = min(ours_rpi["HABC-GA_NG"], ours_rpi["HABC-GA_WO"])
        ok = ga > ours_rpi["HABC-GA_NB"] > ours_rpi["HABC-GA_ND"]
        part = ga > max(ours_rpi["HABC-GA_NB"], ours_rpi["HABC-GA_ND"])
        order = " > ".join(f"{v.split('_')[1]} {r:.2f}" for v, r in sorted(ours_rpi.items(), key=lambda t: -t[1]))
        lines.append(f"| Fig. 7: the genetic augmented exploration (NG, WO) matters most, then the objective-guided "
                     f"optimisation (NB), then the restarts (ND) | WO 18.24 > NG 15.42 > NB 5.87 > ND 5.23 | {order} "
                     f"| — | {'reproduced' if ok else 'partly' if part else 'not'} |")
    low, mid = ab.generations(REF)
    lines += ["", f"HABC-GA ran a median of {mid:.0f} generations here (lowest per-instance median {low:.0f}); "
              + ", ".join(f"{v} {ab.generations(v)[1]:.0f}" for v in PAPER_ABL if v in ab.algorithms) + ".", ""]
    return lines


def seed_text(seeds: list[int]) -> str:
    """``seed 0``, ``seeds 0-9`` or ``seeds 0, 2, 5``."""
    if len(seeds) == 1:
        return f"seed {seeds[0]}"
    if seeds and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"seeds {seeds[0]}-{seeds[-1]}"
    return "seeds " + ", ".join(map(str, seeds))


def cap_lines(t9: Report, clear: Report | None) -> list[str]:
    caps = endpoint_caps(t9.instances)
    capped = [i for i, c in caps.items() if c < 5.0 - 1e-9]
    lines = ["### The endpoints' clearance (mindis 2 px)", "",
             f"On {len(capped)} of the {len(caps)} paper instances an endpoint is closer than 5 px to an obstacle "
             f"(lowest {min(caps.values()):.2f} px). No path's mindis can exceed the endpoints' clearance, so there "
             "every path's safety term is the same and only length and smoothness separate the algorithms.", "",
             "| Algorithm | runs whose mindis is the endpoints' cap (paper instances) | mean f, paper instances |"
             + (" mean f, clear set |" if clear else ""),
             "|---|---|---|" + ("---|" if clear else "")]
    for a in t9.algorithms:
        hit, total = capped_share(t9, caps, a)
        row = f"| {a} | {hit} / {total} | {t9.mean_of(a):.4f}{t9.covered(a)} |"
        if clear:
            row += f" {clear.mean_of(a):.4f} |" if a in clear.algorithms and clear.instances else " — |"
        lines.append(row)
    if clear and clear.instances:
        order = sorted(clear.algorithms, key=clear.mean_of)
        lines += ["", f"Clear set ({len(clear.instances)} instances, {seed_text(clear.seeds)}): order by mean f "
                  + ", ".join(order) + f"; HABC-GA has the best mean on {clear.best_count(REF)} of "
                  f"{len(clear.instances)}."]
    return lines + [""]


def spent_lines(reports: list[Report]) -> list[str]:
    """What each algorithm's runs spent of the budget: evaluations, generations, geometric work
    (checks) per evaluation (medians over the runs with a path) and the CPU time of its runs
    (``cpu_seconds``: median per run and the sum, where the runs record it)."""
    lines = ["### The budget as spent (medians over the runs)", "",
             "| Algorithm | runs | evaluations | generations | checks per evaluation | CPU s per run "
             "| CPU core-hours |",
             "|---|---|---|---|---|---|---|"]
    seen = set()
    total = 0.0
    for report in reports:
        for a in report.algorithms:
            if a in seen:
                continue
            seen.add(a)
            rows = [r for r in report.runs if r["algorithm"] == a and r["feasible"] == "True"]
            if not rows:
                continue

            def med(key: str, rows: list[dict[str, str]] = rows) -> float:
                return median([float(r[key]) for r in rows if r.get(key)])

            ratio = median([float(r["checks"]) / float(r["evaluations"]) for r in rows
                            if r.get("checks") and r.get("evaluations")])
            cpu = [float(r["cpu_seconds"]) for r in report.runs if r["algorithm"] == a and r.get("cpu_seconds")]
            total += sum(cpu)
            cost = f"{median(cpu):.1f} | {sum(cpu) / 3600:.2f}" if cpu else "— | —"
            lines.append(f"| {a} | {len(rows)} | {med('evaluations'):.0f} | {med('generations'):.0f} | {ratio:.0f} | "
                         f"{cost} |")
    if total:
        lines += ["", f"The runs above took {total / 3600:.2f} CPU core-hours in all (process time, set-up "
                  "included; the wall time depends on what else the machine ran)."]
    return lines + [""]


def instance_lines(t9: Report) -> list[str]:
    """Table 9 as the paper gives it: per instance each algorithm's min and mean f over the seeds
    (min/mean; the instance's lowest mean in bold), in two tables of at most four algorithms."""
    algs = t9.algorithms
    six = [a for a in algs if a in PAPER_T9] or algs  # the bold compares the paper's six, as its Table 9
    lines = [f"### Table 9 per instance: min / mean f over the seeds ({seed_text(t9.seeds)})", "",
             "The lowest mean of the paper's six algorithms on each instance in bold; `-`: no run with a path; "
             "(k/n): runs with a path.", ""]
    for part in (algs[:4], algs[4:]):
        if not part:
            continue
        lines += ["| Instance | " + " | ".join(part) + " |", "|---|" + "---|" * len(part)]
        for i in t9.instances:
            best = min(t9.mean[i, a] for a in six if (i, a) in t9.mean)
            cells = []
            for a in part:
                if (i, a) not in t9.mean:
                    cells.append("-")
                    continue
                mean = f"{t9.mean[i, a]:.4f}"
                k, n = t9.count[i, a]
                cells.append(f"{t9.min[i, a]:.4f} / {f'**{mean}**' if t9.mean[i, a] == best else mean}"
                             + ("" if k == n else f" ({k}/{n})"))
            lines.append(f"| {i} | " + " | ".join(cells) + " |")
        lines.append("| Means | " + " | ".join(f"{t9.mean_of(a, 'min'):.4f} / {t9.mean_of(a):.4f}{t9.covered(a)}"
                                              for a in part) + " |")
        lines.append("")
    return lines


#: The paper's ANOVA and Tukey figures: name -> (report, algorithms, the paper's p, caption).
FIGURES = {"fig4": ("ablations", ("HABC-GA", "HABC-GA_NG", "HABC-GA_WO"), 3.1885e-10, "Fig. 4: HABC-GA, NG and WO"),
           "fig5": ("ablations", ("HABC-GA", "HABC-GA_NB"), 3.0848e-6, "Fig. 5: HABC-GA and NB"),
           "fig6": ("ablations", ("HABC-GA", "HABC-GA_ND"), 2.2816e-6, "Fig. 6: HABC-GA and ND"),
           "fig7": ("ablations", ("HABC-GA", "HABC-GA_NG", "HABC-GA_WO", "HABC-GA_NB", "HABC-GA_ND"), None,
                    "Fig. 7: Tukey HSD among the components"),
           "fig8": ("table9", ("HABC-GA", "PSO-MFB", "PSO-SA", "IAACO", "IMOABC", "SPSFA"), None,
                    "Fig. 8: the six compared algorithms")}


def p_text(p: float) -> str:
    """A p-value as text; ``< 1e-16`` where it was computed as 1 - cdf and came out 0."""
    return "< 1e-16" if p <= 0.0 else f"{p:.3g}"


def run_rpis(report: Report, group: tuple[str, ...]) -> dict[str, list[float]]:
    """Each run's RPI (Eq. 12) in ``group``: 100 (f - best) / best, the best being the lowest mean f
    of the group at the run's instance, over the instances and seeds of the report (runs with a path)."""
    out: dict[str, list[float]] = {a: [] for a in group}
    best = {i: min(report.mean[i, a] for a in group if (i, a) in report.mean) for i in report.instances}
    for r in report.runs:
        if r["algorithm"] in out and r["instance"] in best and r["feasible"] == "True" and r["objective"]:
            b = best[r["instance"]]
            out[r["algorithm"]].append(100.0 * (float(r["objective"]) - b) / b)
    return out


def figure_lines(reports: dict[str, Report], figures: Path | None, doc: Path | None) -> list[str]:
    """Figs. 4-8: one-way ANOVA of the runs' RPIs in each figure's group (the pooled form the
    paper's p-values are), Tukey HSD at 95 % among the components (Fig. 7); with ``figures``, a
    box plot per figure and the Tukey intervals, linked from the block."""
    from scipy import stats

    lines = ["### ANOVA and Tukey HSD (Figs. 4-8)", "",
             "One-way ANOVA of every run's RPI (Eq. 12 against the group's lowest mean f of the run's instance), "
             "runs of every instance and seed pooled; Fig. 7 is Tukey's HSD at 95 % on the same values.", "",
             "| Figure | Algorithms | runs | F | p | paper's p | mean RPI per algorithm |",
             "|---|---|---|---|---|---|---|"]
    tukey_rows: list[str] = []
    pictures: list[str] = []
    for name, (which, group, paper_p, caption) in FIGURES.items():
        report = reports.get(which)
        if report is None or not all(a in report.algorithms for a in group):
            continue
        rpis = run_rpis(report, group)
        samples = [rpis[a] for a in group]
        if min(len(v) for v in samples) < 2:
            continue
        anova = stats.f_oneway(*samples)
        means = ", ".join(f"{a.replace('HABC-GA_', '')} {round(sum(v) / len(v), 2) + 0.0:.2f}" for a, v in rpis.items())
        lines.append(f"| {caption} | {len(group)} | {sum(map(len, samples))} | {anova.statistic:.2f} | "
                     f"{p_text(anova.pvalue)} | {'—' if paper_p is None else f'{paper_p:.4g}'} | {means} |")
        hsd = None
        if name == "fig7":
            hsd = stats.tukey_hsd(*samples)
            ci = hsd.confidence_interval(0.95)
            tukey_rows += ["", "Tukey HSD (Fig. 7), each variant against HABC-GA: the difference of mean RPI "
                           "(variant - HABC-GA) with its 95 % interval and p:", "",
                           "| Variant | difference | 95 % interval | p |", "|---|---|---|---|"]
            for k, a in enumerate(group[1:], start=1):
                tukey_rows.append(f"| {a} | {-hsd.statistic[0, k]:.2f} | [{-ci.high[0, k]:.2f}, {-ci.low[0, k]:.2f}] | "
                                  f"{p_text(hsd.pvalue[0, k])} |")
        if figures is not None:
            pictures.append(_draw(figures, name, caption, group, samples, anova.pvalue, hsd, doc))
    if figures is not None and pictures:
        tukey_rows += ["", "Figures: " + ", ".join(pictures) + "."]
    return lines + tukey_rows + [""]


def _draw(folder: Path, name: str, caption: str, group: tuple[str, ...], samples: list[list[float]],
          p: float, hsd: object, doc: Path | None) -> str:
    """A box plot of the runs' RPIs per algorithm (with the ANOVA's p), or for Fig. 7 the Tukey
    intervals of each variant against HABC-GA; returns the Markdown link."""
    import os

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    labels = [a.replace("HABC-GA_", "") for a in group]
    fig, ax = plt.subplots(figsize=(1.2 + 1.1 * len(group), 3.4))
    if hsd is None:
        ax.boxplot(samples, showfliers=True)
        ax.set_xticks(range(1, len(group) + 1), labels, rotation=20 if len(group) > 3 else 0)
        ax.set_ylabel("RPI of a run (%)")
        ax.set_title(f"{caption}\nANOVA p = {p:.3g}", fontsize=9)
    else:
        ci = hsd.confidence_interval(0.95)  # type: ignore[attr-defined]
        diffs = [-hsd.statistic[0, k] for k in range(1, len(group))]  # type: ignore[attr-defined]
        lows = [-ci.high[0, k] for k in range(1, len(group))]
        highs = [-ci.low[0, k] for k in range(1, len(group))]
        ys = list(range(len(group) - 1))
        below = [d - lo for d, lo in zip(diffs, lows, strict=True)]
        above = [h - d for d, h in zip(diffs, highs, strict=True)]
        ax.errorbar(diffs, ys, xerr=[below, above], fmt="o", capsize=4)
        ax.axvline(0.0, color="grey", lw=0.8, ls="--")
        ax.set_yticks(ys, labels[1:])
        ax.set_xlabel("mean RPI, variant - HABC-GA (95 % Tukey interval)")
        ax.set_title(caption, fontsize=9)
    fig.tight_layout()
    path = folder / f"{name}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    target = os.path.relpath(path, doc.parent) if doc is not None else str(path)
    return f"[{name}]({target})"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--table9", type=Path, required=True, help="report folder of paper_table9")
    ap.add_argument("--ablations", type=Path, required=True, help="report folder of the ablations")
    ap.add_argument("--clear", type=Path, help="report folder of paper_table9_clear (optional)")
    ap.add_argument("--doc", type=Path, help="Markdown file whose claims block is replaced (default: print)")
    ap.add_argument("--figures", type=Path, help="folder for the box plots and Tukey intervals of Figs. 4-8 "
                    "(default: none drawn)")
    args = ap.parse_args(argv)
    # Table 9's instances are those where the paper's six have paths (RRT*, ours, may have none)
    t9, ab = Report(args.table9, required=set(PAPER_T9)), Report(args.ablations)
    clear = Report(args.clear) if args.clear else None
    if not t9.instances or not ab.instances:
        print("paper_claims: no instance has runs of every algorithm yet", file=sys.stderr)
        return 2
    block = (table9_lines(t9) + instance_lines(t9) + ablation_lines(ab)
             + figure_lines({"table9": t9, "ablations": ab}, args.figures, args.doc)
             + cap_lines(t9, clear) + spent_lines([t9, ab]))
    text = "\n".join([BEGIN, ""] + block + [END])
    if args.doc is None:
        print(text)
        return 0
    doc = args.doc.read_text(encoding="utf-8")
    if BEGIN not in doc or END not in doc:
        print(f"{args.doc}: expected the markers {BEGIN} and {END}", file=sys.stderr)
        return 2
    head, rest = doc.split(BEGIN, 1)
    args.doc.write_text(head + text + rest.split(END, 1)[1], encoding="utf-8")
    print(f"{args.doc}: claims block written ({len(t9.instances)} + {len(ab.instances)} instances)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
