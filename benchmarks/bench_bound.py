#!/usr/bin/env python3
"""What the lower bound costs and how far the exact neck moves it, on every benchmark case.

    python benchmarks/bench_bound.py                       # wide, narrow, the 24 instances and 4000 x 4000
    python benchmarks/bench_bound.py --cases willow-w1 8room-1 --repeat 5
    python benchmarks/bench_bound.py --no-large --json bound.json

Cases: the wide and narrow cases of ``bench_corridor.py`` (``benchmarks/cases.py``), the 24 built-in
instances, and (unless ``--no-large``) the 4000 x 4000 sparse random map of ``bench_large.py`` (seed
0) in its own process, so that its peak memory is the bound's and the problem's alone.

For each case a fresh :class:`~habc_gym.problem.Problem` is built (not timed), then
:func:`habc_gym.bound.lower_bound` runs on it: the Voronoi diagram of the map, the neck, and the
corridor bound's searches. ``--repeat`` times (median seconds; every repeat on a fresh problem, so
the diagram is built each time).

Columns: ``size``; ``sites``, the boundary obstacle centres the diagram is built on (``-`` where the
endpoints decided the neck without it); ``neck``, what decided it (:func:`habc_gym.bound.neck`);
``C* exact`` and ``C* cells``, the exact neck and the cell centres' cap it replaces; ``simple``,
``w1 L* + w2 / C*``; ``bound``, the corridor bound; ``bound (cells)``, the corridor bound as it was
before the diagram (``--old``, one more run): the cells' cap on top of its ladder and the centres'
clearance plus 0.707 for its masks; ``searches`` and ``work``, the A* searches and the cells they
expanded per map cell (``*``: the work cap cut the refinement short); ``neck s`` and ``bound s``,
the median seconds of the neck alone and of the whole bound, with the bound's CPU seconds (on a
loaded machine they estimate an idle one's wall time); for the large case also ``peak RSS MB``
(the process's, the problem's included) and the RSS before the bound.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from benchmarks.bench_corridor import LARGE_SIDE, NARROW  # noqa: E402
from benchmarks.cases import WIDE, case  # noqa: E402
from habc_gym import bound as bound_module  # noqa: E402
from habc_gym.bound import lower_bound, neck  # noqa: E402
from habc_gym.geometry import voronoi  # noqa: E402
from habc_gym.instances import INSTANCE_NAMES  # noqa: E402
from habc_gym.problem import Problem  # noqa: E402


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _current_rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def with_cells_cap(problem: Problem) -> float:
    """The corridor bound as it was before the diagram: the cell centres' cap on top of the ladder,
    their clearance plus 0.707 for the masks."""
    real_neck, real_values = bound_module.neck, bound_module.cell_values

    def cells(p: Problem) -> bound_module.Neck:
        caps = real_neck(p)
        return bound_module.Neck(caps.grid, caps.grid, "cells")

    bound_module.neck = cells
    bound_module.cell_values = lambda p, top: p.field.map_clearance + bound_module.kernels.HALF_DIAG
    try:
        return lower_bound(problem).objective
    finally:
        bound_module.neck, bound_module.cell_values = real_neck, real_values


def measure(make, repeat: int, old: bool) -> dict:
    """``make()`` gives ``(label, grid, start, goal)``; every repeat builds a fresh problem."""
    label, grid, start, goal = make()
    neck_s, bound_s, bound_cpu = [], [], []
    for _ in range(repeat):
        problem = Problem(grid, start, goal)
        t = time.perf_counter()
        caps = neck(problem)
        neck_s.append(time.perf_counter() - t)
        problem = Problem(grid, start, goal)
        before = _current_rss_mb()
        t, c = time.perf_counter(), time.process_time()
        b = lower_bound(problem)
        bound_s.append(time.perf_counter() - t)
        bound_cpu.append(time.process_time() - c)
    sites = len(voronoi.diagram(problem.field, problem.grid.occupied).sites) if caps.how == "voronoi" else None
    h, w = grid.occupied.shape
    row = {"case": label, "size": f"{w} x {h}", "sites": sites, "neck": caps.how, "exact": caps.exact,
           "cells": caps.grid, "simple": b.simple, "bound": b.objective, "searches": b.searches,
           "work": b.expanded / (h * w), "complete": b.complete, "neck_s": statistics.median(neck_s),
           "bound_s": statistics.median(bound_s), "bound_cpu": statistics.median(bound_cpu),
           "rss_before_mb": before, "peak_rss_mb": _rss_mb(),
           "detail": b.to_dict()}
    if old:
        row["bound_cells"] = with_cells_cap(Problem(grid, start, goal))
    return row


def fmt(v, digits=3) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def print_row(r: dict, large: bool = False) -> None:
    cells = [r["case"], r["size"], "-" if r["sites"] is None else str(r["sites"]), r["neck"], fmt(r["exact"]),
             fmt(r["cells"]), fmt(r["simple"], 4), fmt(r["bound"], 4), fmt(r.get("bound_cells"), 4),
             str(r["searches"]), f"{r['work']:.2f}" + ("" if r["complete"] else " *"), f"{r['neck_s']:.3f}",
             f"{r['bound_s']:.3f} ({r['bound_cpu']:.3f})"]
    if large:
        cells += [f"{r['peak_rss_mb']:.0f}", f"{r['rss_before_mb']:.0f}"]
    print("| " + " | ".join(cells) + " |", flush=True)


HEAD = ("| case | size | sites | neck | C* exact | C* cells | simple | bound | bound (cells) | searches | work "
        "| neck s | bound s (CPU) |")


def large_row(repeat: int, old: bool) -> dict:
    """The 4000 x 4000 case in its own process."""
    argv = [sys.executable, __file__, "--one-large", "--repeat", str(repeat)] + (["--old"] if old else [])
    out = subprocess.run(argv, capture_output=True, text=True)
    if out.returncode != 0:
        return {"error": out.stderr.strip()[-1000:]}
    return json.loads(out.stdout.strip().splitlines()[-1])


def _large_case() -> tuple[str, object, tuple[float, float], tuple[float, float]]:
    from benchmarks.bench_large import endpoints, make_map
    from habc_gym.grid.gridmap import GridMap

    occ = make_map(LARGE_SIDE, 0)
    start, goal = endpoints(occ)
    return f"large {LARGE_SIDE}", GridMap(occ), start, goal


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", nargs="+", help="case names (default: wide, narrow and the 24 instances)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per case, median seconds (default 3)")
    parser.add_argument("--no-large", action="store_true", help="leave out the 4000 x 4000 case")
    parser.add_argument("--old", action="store_true", help="also the corridor bound under the cells' cap")
    parser.add_argument("--json", type=Path, help="write the rows here")
    parser.add_argument("--one-large", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    warm = Problem(*case("D_SD"))
    lower_bound(warm)  # load the compiled kernels
    if args.one_large:
        print(json.dumps(measure(_large_case, args.repeat, args.old)))
        return 0
    names = args.cases or [*WIDE, *NARROW, *INSTANCE_NAMES]
    print(HEAD)
    print("|---" * HEAD.count(" | ") + "|---|")
    rows = []
    for name in names:
        rows.append(measure(lambda name=name: (name, *case(name)), args.repeat, args.old))
        print_row(rows[-1])
    if not args.no_large:
        row = large_row(args.repeat, args.old)
        if "error" in row:
            print(f"\nlarge: failed: {row['error']}")
        else:
            print("\n" + HEAD + " peak RSS MB | RSS before MB |")
            print("|---" * (HEAD.count(" | ") + 2) + "|---|")
            print_row(row, large=True)
            rows.append(row)
    small = [r for r in rows if not r["case"].startswith("large") and r["size"] in ("512 x 512", "500 x 500")]
    if small:
        worst = max(small, key=lambda r: r["bound_s"])
        cpu = max(small, key=lambda r: r["bound_cpu"])
        print(f"\nat 512 x 512 or 500 x 500: bound s median {statistics.median(r['bound_s'] for r in small):.3f}, "
              f"max {worst['bound_s']:.3f} ({worst['case']}); CPU s max {cpu['bound_cpu']:.3f} ({cpu['case']}); "
              f"{sum(not r['complete'] for r in rows)} cut short")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1, default=lambda v: None if isinstance(v, float) and
                                        math.isnan(v) else v) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
