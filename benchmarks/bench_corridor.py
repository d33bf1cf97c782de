#!/usr/bin/env python3
"""Where the corridor matters: wide endpoints far apart on real maps, at 0.25, 1 and 5 s, against
both lower bounds and OMPL's BIT* and PRM*, in one run.

    python benchmarks/bench_corridor.py                          # seed 1, wide + narrow (about 5 min)
    python benchmarks/bench_corridor.py --seeds 1 2 3 --json corridor.json
    python benchmarks/bench_corridor.py --large                  # also the 4000 x 4000 case (3-5 min more)
    python benchmarks/bench_corridor.py --cases forest-w1 --seconds 1 --no-ompl      # a quick look
    python benchmarks/bench_corridor.py --seconds 5 --no-ompl --instances --large   # every case at 5 s

Cases (``benchmarks/cases.py``). **Wide** (:data:`~benchmarks.cases.WIDE`): two per map on the
forest (``darkforest.map``), city (``Berlin_0_512.map``), indoor (``turtlebot3_world.yaml``) and
SLAM maps (``willow-2010-02-18-0.10.yaml``, ``intel.pgm``), with endpoints picked by
``benchmarks/pick_wide.py``: far apart along the free space, both clearing 6 px. There the
safety term ``w2 / mindis`` depends on which corridor the path takes. **Narrow**: ``maze-1``
(``maze512-1-0.map``, 1 px corridors), ``random35-1`` (``random512-35-1.map``, 1 px gaps),
``maze4`` (a generated maze with 4 px corridors, seed 4) and ``8room-1``/``8room-2``
(``8room_000.map``: endpoints picked as the wide ones, but no point clears more than 4.1 px and
the doors are 1 px wide, so ``mindis`` is 1 at most, the bounds' exact neck). **Instances**
(``--instances``): the 24 built-in instances (their endpoints clear 2 px). **Large** (``--large``): the 4000 x 4000
sparse random map of ``bench_large.py`` (seed 0), in its own process: the time to the first path
(with its CPU seconds) and ``f`` at 5 s, then both bounds of its problem (``bound s``: the
diagram and a dozen searches of 16 M cells, capped at 12 M expanded cells).

One seed of the default run is 15 cases x 3 planners x (0.25 + 1 + 5) s = 4.7 min of budgets,
plus the bounds and the problems (about 5 min in all).

For each case, seed and budget S (largest first): the preset (default ``fast``, the default
preset) through ``habc_gym.plan(..., seconds=S, seed=seed)``, then the registry's
``OMPL-BITstar`` and ``OMPL-PRMstar`` (as in ``bench_maps.py``) with ``Budget(seconds=S)``.
``seconds`` is the wall time of the whole call, from the call to the result (building the
problem included); a run holds its budget when ``seconds <= 1.05 S + 0.05`` (``(!)`` where not).

Columns: ``bound``, the corridor bound of ``habc-gym bound``; ``simple``, its simple bound
``w1 L* + w2 / C*`` (both: :mod:`habc_gym.bound`, with the exact neck ``C*`` of the plane);
``f @S`` (seconds); ``f1/f5``, ``f`` at 1 s over
``f`` at 5 s (how much the path at 1 s still loses); ``f5/bound`` and ``f5/simple``; ``OMPL @S``,
the lower ``f`` of BIT* and PRM* (which one, ``-`` when neither solved). Summary rows, per budget:
runs solved and budgets held, seconds used (max, median), the geometric means of ``f / bound``,
``f / simple`` and ``f / best OMPL`` (over the runs both solve; below 1: the preset's path is
better), OMPL's solved runs and ``best OMPL / bound``. Then where each run's gap to the bound lies
at the largest budget (``shares``: the path's smoothness term, its safety and length terms above
the bound's term, and the most the length bound's stretch can hide). At the end, over every case
run (each section and the large one), the geometric mean of ``f / bound`` at the largest budget and
the worst case.
Timings depend on the machine and its load: read them as such.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import habc_gym  # noqa: E402
from benchmarks.bench_maps import OMPL, geo_mean, held, run_habc, run_ompl, warm_up_ompl  # noqa: E402
from benchmarks.cases import WIDE, case  # noqa: E402
from habc_gym.bound import lower_bound  # noqa: E402
from habc_gym.instances import INSTANCE_NAMES  # noqa: E402
from habc_gym.problem import Problem  # noqa: E402

BUDGETS = (0.25, 1.0, 5.0)
NARROW = ("maze-1", "random35-1", "maze4", "8room-1", "8room-2")
LARGE_SIDE = 4000


def fmt(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def best_ompl(runs: dict) -> tuple[float | None, str]:
    solved = [(runs[label]["f"], label) for label in OMPL if label in runs and runs[label]["f"] is not None]
    return min(solved) if solved else (None, "-")


def measure(name: str, seeds: list[int], budgets: list[float], preset: str, ompl: bool) -> list[dict]:
    grid, start, goal = case(name)
    b = lower_bound(Problem(grid, start, goal))
    rows = []
    for seed in seeds:
        row = {"case": name, "seed": seed, "bound": b.objective, "simple": b.simple,
               "bound_detail": b.to_dict(), "budgets": {}}
        for s in sorted(budgets, reverse=True):
            t = time.perf_counter()
            mine = run_habc(grid, start, goal, preset, s, seed)
            mine["seconds"] = time.perf_counter() - t  # wall, the call to the result
            runs = {"habc": mine}
            if ompl:
                runs |= {label: run_ompl(grid, start, goal, algo, s, seed) for label, algo in OMPL.items()}
            row["budgets"][s] = runs
        rows.append(row)
        print_row(row, budgets, ompl)
    return rows


def ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None else a / b


def print_head(budgets: list[float], ompl: bool) -> None:
    cols = [f"f @{s:g} s (s)" for s in budgets] + ["f1/f5", "f5/bound", "f5/simple"]
    cols += [f"OMPL @{s:g} s" for s in budgets] if ompl else []
    print("| case | seed | bound | simple | " + " | ".join(cols) + " |")
    print("|---|---|---|---|" + "---|" * len(cols), flush=True)


def print_row(row: dict, budgets: list[float], ompl: bool) -> None:
    cells = []
    for s in budgets:
        run = row["budgets"][s]["habc"]
        cells.append(f"{fmt(run['f'])} ({run['seconds']:.2f}{'' if held(run['seconds'], s) else ' (!)'})")
    f1, f5 = (row["budgets"][s]["habc"]["f"] if s in row["budgets"] else None for s in (1.0, 5.0))
    cells += [fmt(ratio(f1, f5)), fmt(ratio(f5, row["bound"])), fmt(ratio(f5, row["simple"]))]
    if ompl:
        for s in budgets:
            f, label = best_ompl(row["budgets"][s])
            cells.append("-" if f is None else f"{f:.3f} ({label})")
    print(f"| {row['case']} | {row['seed']} | {row['bound']:.3f} | {row['simple']:.3f} | " + " | ".join(cells) + " |",
          flush=True)


def summarise(rows: list[dict], budgets: list[float], ompl: bool) -> list[dict]:
    out = []
    for s in budgets:
        runs = [(r, r["budgets"][s]) for r in rows]
        solved = [(r, x) for r, x in runs if x["habc"]["f"] is not None]
        used = [x["habc"]["seconds"] for _, x in runs]
        m = {"budget": s, "runs": len(runs), "solved": len(solved), "held": sum(held(t, s) for t in used),
             "seconds_max": max(used), "seconds_median": statistics.median(used),
             "f_over_bound": geo_mean([x["habc"]["f"] / r["bound"] for r, x in solved]),
             "f_over_simple": geo_mean([x["habc"]["f"] / r["simple"] for r, x in solved])}
        if ompl:
            both = [(r, x) for r, x in solved if best_ompl(x)[0] is not None]
            m["f_over_best_ompl"] = geo_mean([x["habc"]["f"] / best_ompl(x)[0] for _, x in both])
            m["both_solved"] = len(both)
            m["ompl_solved"] = sum(best_ompl(x)[0] is not None for _, x in runs)
            m["ompl_over_bound"] = geo_mean([best_ompl(x)[0] / r["bound"] for r, x in runs
                                             if best_ompl(x)[0] is not None])
            m["below_ompl"] = sum(x["habc"]["f"] < best_ompl(x)[0] for _, x in both)
        out.append(m)
    pairs = [ratio(r["budgets"][1.0]["habc"]["f"], r["budgets"][5.0]["habc"]["f"]) for r in rows
             if 1.0 in r["budgets"] and 5.0 in r["budgets"]]
    pairs = [p for p in pairs if p is not None]
    if pairs:
        out.append({"f1_over_f5_geo_mean": geo_mean(pairs), "f1_over_f5_max": max(pairs),
                    "f1_over_f5_above_1_03": sum(p > 1.03 for p in pairs), "pairs": len(pairs)})
    return out


def print_summary(title: str, summary: list[dict], ompl: bool) -> None:
    print(f"\n{title}\n")
    print("| S | solved | held | seconds (max, median) | f / bound | f / simple | f / best OMPL (both solved; "
          "below OMPL) | OMPL solved | best OMPL / bound |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m in summary:
        if "budget" not in m:
            continue
        versus = (f"{fmt(m['f_over_best_ompl'])} ({m['both_solved']}; {m['below_ompl']})", str(m["ompl_solved"]),
                  fmt(m["ompl_over_bound"])) if ompl else ("no ompl", "-", "-")
        print(f"| {m['budget']:g} s | {m['solved']}/{m['runs']} | {m['held']}/{m['runs']} | "
              f"{m['seconds_max']:.2f}, {m['seconds_median']:.2f} | {fmt(m['f_over_bound'])} | "
              f"{fmt(m['f_over_simple'])} | " + " | ".join(versus) + " |")
    for m in summary:
        if "pairs" in m:
            print(f"\nf(1 s) / f(5 s): geo-mean {m['f1_over_f5_geo_mean']:.3f}, max {m['f1_over_f5_max']:.3f}, "
                  f"{m['f1_over_f5_above_1_03']} of {m['pairs']} above 1.03")


def shares(row: dict, budget: float) -> dict | None:
    """Where the gap ``f - bound`` of a run lies: the path's smoothness term, its safety term above
    the bound's (``w2 / mindis - w2 / C``, ``C`` the clearance of the bound's term), its length term
    above the bound's (``w1 (L - L_b)``), and of the gap at most how much the length bound's
    division by the grid's stretch (``w1 L_b (STRETCH16 - 1)``) hides."""
    from habc_gym.geometry.grid_paths import STRETCH16
    from habc_gym.objective import Weights

    run = row["budgets"][budget]["habc"]
    if run["f"] is None or "length" not in run:
        return None
    w = Weights()
    b = row["bound_detail"]
    gap = run["f"] - row["bound"]
    parts = {"smoothness": w.smoothness * run["smoothness"],
             "safety": w.safety / run["mindis"] - w.safety / b["corridor_clearance"],
             "length": w.length * (run["length"] - b["corridor_length"]),
             "stretch": w.length * b["corridor_length"] * (STRETCH16 - 1.0)}
    return {"case": row["case"], "gap": gap, "gap_pct": 100 * gap / row["bound"], **parts,
            "mindis": run["mindis"], "C": b["corridor_clearance"], "L": run["length"], "L_b": b["corridor_length"]}


def print_shares(rows: list[dict], budget: float) -> None:
    found = [x for x in (shares(r, budget) for r in rows) if x is not None]
    if not found:
        return
    print(f"\nWhere the gap is, at {budget:g} s: f - bound = smoothness + safety + length (w1 (L - L_b)); "
          "stretch: at most this much of the length part is the length bound's division by the grid's "
          "stretch 1.027\n")
    print("| case | gap (% of bound) | smoothness | safety (mindis / C) | length (L / L_b) | stretch |")
    print("|---|---|---|---|---|---|")
    for x in found:
        print(f"| {x['case']} | {x['gap']:.4f} ({x['gap_pct']:.2f} %) | {x['smoothness']:.4f} | {x['safety']:.4f} "
              f"({x['mindis']:.3f} / {x['C']:.3f}) | {x['length']:.4f} ({x['L']:.1f} / {x['L_b']:.1f}) | "
              f"{x['stretch']:.4f} |")


def large(seconds: float, preset: str, seed: int) -> dict:
    """``bench_large.py``'s 4000 x 4000 run in its own process, and both bounds of its problem."""
    from benchmarks.bench_large import endpoints, make_map
    from habc_gym.grid.gridmap import GridMap

    out = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_large.py"), "--one", str(LARGE_SIDE),
                          "--seconds", str(seconds), "--preset", preset, "--seed", str(seed)],
                         capture_output=True, text=True)
    if out.returncode != 0:
        return {"side": LARGE_SIDE, "error": out.stderr.strip()[-500:]}
    run = json.loads(out.stdout.strip().splitlines()[-1])
    occ = make_map(LARGE_SIDE, seed)
    start, goal = endpoints(occ)
    t = time.perf_counter()
    b = lower_bound(Problem(GridMap(occ), start, goal))
    run |= {"bound": b.objective, "simple": b.simple, "bound_detail": b.to_dict(),
            "bound_seconds": time.perf_counter() - t}
    return run


def print_large(run: dict) -> None:
    print(f"\nLarge: {LARGE_SIDE} x {LARGE_SIDE}, sparse random discs (bench_large.py, seed 0)\n")
    if "error" in run:
        print(f"failed: {run['error']}")
        return
    print("| first path s (CPU) | seconds | held | f | mindis | bound (C*) | simple | f / bound | f / simple "
          "| bound s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    if "failed" in run:
        print(f"| no path: NoFeasiblePath after {run['failed']:.2f} s | | | | | {run['bound']:.3f} | "
              f"{run['simple']:.3f} | | | {run['bound_seconds']:.1f} |")
        return
    print(f"| {run['first_path_s']:.2f} ({run['first_path_cpu']:.2f}) | {run['seconds']:.2f} | "
          f"{'yes' if held(run['seconds'], run['budget']) else 'NO'} | {run['f']:.3f} | {run['mindis']:.2f} | "
          f"{run['bound']:.3f} ({run['bound_detail']['clearance']:.2f}) | {run['simple']:.3f} | "
          f"{run['f'] / run['bound']:.3f} | {run['f'] / run['simple']:.3f} | {run['bound_seconds']:.1f} |")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, nargs="+", default=list(BUDGETS),
                        help="budgets S (default 0.25 1 5; f1/f5 needs 1 and 5)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1], help="seeds (default 1)")
    parser.add_argument("--preset", default="fast", help="the preset (default fast, the default preset)")
    parser.add_argument("--cases", nargs="+", help="wide cases (default: all of cases.WIDE)")
    parser.add_argument("--no-narrow", action="store_true", help="leave out the narrow section")
    parser.add_argument("--instances", action="store_true", help="also the 24 built-in instances")
    parser.add_argument("--large", action="store_true", help="also the 4000 x 4000 case (a few minutes)")
    parser.add_argument("--no-ompl", action="store_true", help="the preset only")
    parser.add_argument("--json", type=Path, help="write every run and the summaries here")
    args = parser.parse_args(argv)
    budgets = sorted(args.seconds)
    wide = list(args.cases or WIDE)
    narrow = [] if args.no_narrow else list(NARROW)
    instances = list(INSTANCE_NAMES) if args.instances else []
    peers = 1 + (0 if args.no_ompl else len(OMPL))
    estimate = (len(wide) + len(narrow) + len(instances)) * len(args.seeds) * peers * sum(budgets)
    print(f"preset {args.preset}, seeds {' '.join(map(str, args.seeds))}, budgets "
          f"{' '.join(f'{s:g}' for s in budgets)} s; {len(wide)} wide, {len(narrow)} narrow and "
          f"{len(instances)} instance cases: "
          f"{estimate / 60:.1f} min of budgets (planner and OMPL), plus the bounds", flush=True)
    habc_gym.warm_up()
    ompl = not args.no_ompl and warm_up_ompl()
    report: dict = {"preset": args.preset, "seeds": args.seeds, "budgets": budgets}
    for section, names in (("wide", wide), ("narrow", narrow), ("instances", instances)):
        if not names:
            continue
        print(f"\n{section.capitalize()} cases: f (seconds)\n")
        print_head(budgets, ompl)
        rows = [row for name in names for row in measure(name, args.seeds, budgets, args.preset, ompl)]
        report[section] = rows
        report[f"{section}_summary"] = summarise(rows, budgets, ompl)
    for section in ("wide", "narrow", "instances"):
        if section in report:
            print_summary(f"{section.capitalize()}: {len(report[section])} runs per budget",
                          report[f"{section}_summary"], ompl)
    if args.large:
        report["large"] = large(5.0, args.preset, 0)
        print_large(report["large"])
    top = max(budgets)
    print_shares([r for section in ("wide", "narrow", "instances") for r in report.get(section, [])], top)
    ratios = [(f"{r['case']} (seed {r['seed']})", r["budgets"][top]["habc"]["f"] / r["bound"])
              for section in ("wide", "narrow", "instances") for r in report.get(section, [])
              if r["budgets"][top]["habc"]["f"] is not None]
    if "large" in report and "f" in report["large"]:
        ratios.append((f"large {LARGE_SIDE}", report["large"]["f"] / report["large"]["bound"]))
    if ratios:
        worst = max(ratios, key=lambda x: x[1])
        print(f"\nAll cases, f @{top:g} s / bound: geo-mean {geo_mean([x for _, x in ratios]):.4f} over "
              f"{len(ratios)} runs; worst {worst[1]:.4f} ({worst[0]}); {sum(x > 1.05 for _, x in ratios)} above 1.05")
    if args.json:
        args.json.write_text(json.dumps(report, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
