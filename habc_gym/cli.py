"""``habc-gym``: command-line face of the planner.

Exit codes: 0 a path was found; 2 bad input (one line ``error: ...`` on stderr); 3 no feasible
path (one line ``no feasible path: ...``). No traceback for a user mistake.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

import yaml

from habc_gym.defaults import CARDLESS_POLICY_PRESET, ENTRIES, MIN_CLEARANCE, PLAN_PRESET
from habc_gym.errors import HabcError, InputError, NoFeasiblePath
from habc_gym.grid.gridmap import GridMap

EXIT_OK, EXIT_INPUT, EXIT_NO_PATH = 0, 2, 3


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2."""

    def error(self, message: str) -> NoReturn:
        raise InputError(f"{self.prog}: {message}")


def key_value(text: str) -> tuple[str, Any]:
    """Parse ``KEY=VALUE`` of a ``--set`` option (VALUE a YAML scalar); argparse reports a bad one."""
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"--set {text!r}: expected KEY=VALUE")
    key, value = text.split("=", 1)
    try:
        return key.strip(), yaml.safe_load(value)
    except yaml.YAMLError:
        raise argparse.ArgumentTypeError(f"--set {text!r}: VALUE is not a YAML scalar") from None


def _int_at_least(low: int, note: str = "") -> Callable[[str], int]:
    """An argparse type: an integer >= ``low`` (``note`` explains the bound in the error)."""
    expected = f"expected an integer >= {low}{note}"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: {expected}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{text!r}: {expected}")
        return value

    return parse


_positive_int = _int_at_least(1)
_seed = _int_at_least(0)
_vertex_count = _int_at_least(2, " (start and goal)")


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a number > 0") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a finite number > 0")
    return value


#: Picture formats ``--figure`` accepts (by suffix; matplotlib writes them without extra tools).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".tif", ".tiff", ".webp", ".eps", ".ps")
#: Seconds a run must last before the progress line shows (stderr a terminal, no ``--quiet``).
PROGRESS_DELAY = 2.0
#: Least seconds between two redraws of the progress line.
PROGRESS_INTERVAL = 0.2


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for the docs and the tests)."""
    parser = _Parser(prog="habc-gym", description="HABC-GA path planning on 2D occupancy grids.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("plan", help="plan a path on a map or a built-in instance")
    p.add_argument("map", nargs="?", help="map file: PNG/PGM/BMP, ROS .yaml, Moving AI .map, .npy")
    p.add_argument("--instance", help="built-in instance (A_MD ... F_VA); gives map, start and goal")
    p.add_argument("--start", nargs=2, type=float, metavar=("X", "Y"), help="start pixel (x = column, y = row)")
    p.add_argument("--goal", nargs=2, type=float, metavar=("X", "Y"), help="goal pixel")
    p.add_argument("--scen", type=Path, metavar="FILE.scen",
                   help="Moving AI scenario file giving start and goal (with --scen-index; instead of --start/--goal)")
    p.add_argument("--scen-index", type=_seed, default=0, metavar="K",
                   help="line K of --scen (0 = its first scenario; lines with an endpoint on an obstacle are dropped)")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--seconds", type=_positive_float, help="wall-clock budget (not reproducible)")
    budget.add_argument("--generations", type=_positive_int,
                        help=f"generation budget (default {ENTRIES['plan'].budget_text()}; under a learned "
                             "--policy the budget it was trained with)")
    budget.add_argument("--evaluations", type=_positive_int, help="objective-evaluation budget")
    budget.add_argument("--checks", type=_positive_int,
                        help="cost budget in weighted segment checks (deterministic, tracks time)")
    p.add_argument("--seed", type=_seed, default=0, help="random seed, an integer >= 0 (default 0)")
    p.add_argument("--preset", default=None,
                   help=f"planner preset in configs/planner (default {PLAN_PRESET}, the best measured; under a "
                        f"learned --policy the preset it was trained with, else {CARDLESS_POLICY_PRESET}; paper: the "
                        "paper's settings)")
    p.add_argument("--config", type=Path, help="YAML file of planner settings (overrides the preset)")
    p.add_argument("--set", dest="overrides", action="append", type=key_value, default=[], metavar="KEY=VALUE",
                   help="override one planner setting, e.g. --set pop_size=30 (repeatable)")
    p.add_argument("--min-clearance", type=_positive_float, help=f"robot radius in px (default {MIN_CLEARANCE:g})")
    p.add_argument("--unknown", choices=("occupied", "free"), default="occupied",
                   help="how unknown cells of ROS maps count (default occupied)")
    p.add_argument("--max-vertices", type=_vertex_count, metavar="N",
                   help="return at most N vertices (>= 2; start and goal included): drop those that cost "
                        "the least f while the path stays feasible (sets max_vertices)")
    p.add_argument("--out", type=Path, help="write the result JSON here")
    p.add_argument("--figure", type=Path,
                   help=f"write a picture of the path here ({', '.join(FIGURE_SUFFIXES)})")
    p.add_argument("--certify", action="store_true",
                   help="after the run (outside its budget) compute the lower bound of f (habc-gym bound's) and "
                        "add lower_bound and gap = f / lower_bound - 1 to the result and the output line")
    p.add_argument("--quiet", action="store_true", help="print nothing on success (no progress line either)")
    p.add_argument("--policy", default="paper", metavar="paper|learned|PATH.zip",
                   help="policy of the per-generation knobs: paper (the preset's fixed settings, default), "
                        "learned (the shipped trained policy) or a model .zip from agents/train.py; a learned "
                        "policy runs by default under the preset and budget it was trained with (its card)")

    b = sub.add_parser("bound", help="lower bounds of f on a map or built-in instances (corridor and w1 L* + w2 / C*)")
    b.add_argument("map", nargs="?", help="map file (as for plan)")
    b.add_argument("--instance", nargs="+", metavar="NAME", help="built-in instances, or 'paper' (all 24)")
    b.add_argument("--start", nargs=2, type=float, metavar=("X", "Y"), help="start pixel")
    b.add_argument("--goal", nargs=2, type=float, metavar=("X", "Y"), help="goal pixel")
    b.add_argument("--min-clearance", type=_positive_float, default=MIN_CLEARANCE,
                   help=f"robot radius in px (default {MIN_CLEARANCE:g})")
    b.add_argument("--unknown", choices=("occupied", "free"), default="occupied",
                   help="how unknown cells of ROS maps count (default occupied)")
    b.add_argument("--json", action="store_true", help="print one JSON object per line")

    sub.add_parser("instances", help="list the built-in instances")
    _add_experiment_parsers(sub)
    for name, text in _RL_COMMANDS.items():
        sub.add_parser(name, help=text, add_help=False)
    return parser


_RL_COMMANDS = {
    "train": "train an SB3 policy on HABCGA-v0 (agents/train.py; see habc-gym train --help)",
    "evaluate": "compare a trained policy with the presets' settings and random actions (agents/evaluate.py)",
}


def _plan(args: argparse.Namespace) -> int:
    from habc_gym.api import plan
    from habc_gym.config import PlannerConfig, check_keys

    if args.instance is None and args.map is None:
        raise InputError("plan: expected a MAP file or --instance NAME")
    if args.instance is not None and args.map is not None:
        raise InputError(f"plan: --instance {args.instance} gives its own map, start and goal; expected a MAP file "
                         f"({args.map}) or --instance NAME, not both")
    if args.scen is not None and (args.map is None or args.start is not None or args.goal is not None):
        raise InputError("plan: --scen gives start and goal on a MAP file; expected MAP --scen FILE "
                         "without --start, --goal or --instance")
    if args.instance is None and args.scen is None and (args.start is None or args.goal is None):
        raise InputError("plan: expected --start X Y and --goal X Y (or --scen FILE) with a MAP file")
    _check_outputs(args)
    overrides = dict(args.overrides)
    if args.min_clearance is not None:
        overrides["min_clearance"] = args.min_clearance
    if args.max_vertices is not None:
        overrides["max_vertices"] = args.max_vertices
    check_keys(overrides)  # a planner setting each: plan() takes them as keywords and resolves them once
    config = PlannerConfig.from_yaml(args.config) if args.config else None
    grid = _grid_for(args)
    if args.scen is not None:
        args.start, args.goal = _scenario(args.scen, args.scen_index, grid, Path(args.map).name)
    if args.seconds is not None:  # load the compiled kernels (and the policy) before the budget's clock starts
        from habc_gym.api import warm_up

        warm_up()
        if args.policy != "paper":
            from habc_gym.envs.policy import resolve_policy

            resolve_policy(args.policy)
    progress = None if args.quiet or not _is_terminal(sys.stderr) else Progress(sys.stderr)
    try:
        result = plan(grid, args.start, args.goal, instance=args.instance, preset=args.preset, config=config,
                      generations=args.generations, evaluations=args.evaluations, seconds=args.seconds,
                      checks=args.checks, seed=args.seed, unknown=args.unknown, policy=args.policy,
                      callback=progress, certify=args.certify, **overrides)
    except NoFeasiblePath as exc:
        if args.out is not None:
            _write_json(args.out, {"feasible": False, "reason": str(exc), "map": args.map, "instance": args.instance,
                                   "start": args.start, "goal": args.goal, "seed": args.seed, "path": None,
                                   "policy": args.policy})
        raise
    finally:
        if progress is not None:
            progress.close()
    label = result.settings.get("policy", "paper")
    if args.out is not None:
        data = {**result.to_dict(), "policy": label}
        if _is_ros_yaml(args.map):
            data["path_world"] = grid.path_to_world(result.path).tolist()
        _write_json(args.out, data)
    if args.figure is not None:
        from habc_gym.render import save_path_figure

        title = (f"{result.instance or Path(result.map).name}\nf={result.objective:.4f}  L={result.length:.1f}  "
                 f"mindis={result.mindis:.2f}  smoothness={result.smoothness:.3f}  n={result.vertices}")
        save_path_figure(grid, result.path, result.start, result.goal, args.figure, title=title)
    if not args.quiet:
        print(f"{result.instance or result.map}: f={result.objective:.4f} length={result.length:.2f} "
              f"mindis={result.mindis:.3f} smoothness={result.smoothness:.4f} vertices={result.vertices} "
              f"generations={result.generations} evaluations={result.evaluations} checks={result.checks} "
              f"seconds={result.seconds:.2f}"
              + ("" if label == "paper" else f" policy={label}")
              + ("" if result.polish is None else
                 f" (polished from f={result.polish['objective_before']:.4f}, "
                 f"{result.polish['vertices_before']} vertices)")
              + ("" if result.simplify is None else
                 f" (simplified from f={result.simplify['objective_before']:.4f}, "
                 f"{result.simplify['vertices_before']} vertices)")
              + ("" if result.certificate is None else
                 f" lower_bound={result.certificate['lower_bound']:.4f} gap={100 * result.certificate['gap']:.2f}% "
                 f"(bound in {result.certificate['seconds']:.2f} s)"))
    return EXIT_OK


def _is_terminal(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def _is_ros_yaml(map_arg: str | None) -> bool:
    from habc_gym.grid.io import YAML_SUFFIXES

    return map_arg is not None and Path(map_arg).suffix.lower() in YAML_SUFFIXES


class Progress:
    """The progress line of ``habc-gym plan`` (tqdm on ``stream``): share of the budget spent,
    generations, best ``f`` and the time left (for generation and evaluation budgets estimated
    from the planner's seconds so far).

    A planner callback (:class:`~habc_gym.planner.HABCGA`'s ``callback``): it reads the planner's
    counters after each generation and changes nothing. The line appears only once the run has
    lasted :data:`PROGRESS_DELAY` seconds, and is cleared at the end.
    """

    def __init__(self, stream: Any, delay: float | None = None, mininterval: float | None = None) -> None:
        self.stream = stream
        self.mininterval = PROGRESS_INTERVAL if mininterval is None else mininterval
        self.delay = PROGRESS_DELAY if delay is None else delay
        self.bar: Any = None
        self.started = time.monotonic()

    def __call__(self, planner: Any) -> None:
        if self.bar is None:
            if time.monotonic() - self.started < self.delay:
                return
            from tqdm import tqdm

            budget = planner.budget
            total = budget.generations or budget.evaluations or budget.seconds
            self.bar = tqdm(total=total, file=self.stream, leave=False, dynamic_ncols=True, desc="habc-gym plan",
                            mininterval=self.mininterval, bar_format="{desc}: {percentage:3.0f}%|{bar}| {postfix}")
        budget = planner.budget
        if budget.seconds is not None:
            done, left = planner.seconds, budget.seconds - planner.seconds
        else:
            done = planner.generation if budget.generations else planner.evaluations
            total = budget.generations or budget.evaluations
            left = planner.seconds * (total - done) / done if done > 0 else math.nan
        done = min(done, self.bar.total)
        left_text = "" if math.isnan(left) else f", {max(left, 0.0):.1f} s left"
        self.bar.postfix = f"generation {planner.generation}, best f={planner.best.objective:.4f}{left_text}"
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        """Clear the line (when it was shown)."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _check_outputs(args: argparse.Namespace) -> None:
    """Before planning: ``--figure`` has a picture suffix, and ``--out``/``--figure`` name files in
    folders that exist and can be written (one line naming the path otherwise)."""
    if args.figure is not None and args.figure.suffix.lower() not in FIGURE_SUFFIXES:
        raise InputError(f"--figure {args.figure}: expected a picture file ending in one of "
                         f"{', '.join(FIGURE_SUFFIXES)}")
    if args.out is not None and args.figure is not None and args.out.resolve() == args.figure.resolve():
        raise InputError(f"--out and --figure both name {args.out}: expected two files")
    for option, target in (("--out", args.out), ("--figure", args.figure)):
        if target is None:
            continue
        folder = target.parent
        if not folder.is_dir():
            what = "is not a folder" if folder.exists() else "does not exist"
            raise InputError(f"{option} {target}: folder {folder} {what}")
        if target.is_dir():
            raise InputError(f"{option} {target}: is a folder, expected a file name")
        if target.exists() and not os.access(target, os.W_OK):
            raise InputError(f"{option} {target}: file is not writable")
        if target.exists() and not target.is_file():
            continue  # a device or a FIFO: written through (_write_json), no file is made beside it
        try:
            with tempfile.TemporaryFile(dir=folder):
                pass
        except OSError as exc:
            raise InputError(f"{option} {target}: cannot write in folder {folder} "
                             f"({exc.strerror or exc})") from None


def _grid_for(args: argparse.Namespace) -> GridMap:
    """The map the command plans on: the MAP file, or the instance's map."""
    from habc_gym.grid.io import resolve_map
    from habc_gym.instances import instance_grid

    if args.map is None:
        return instance_grid(args.instance)
    return resolve_map(args.map, args.unknown)


def _scenario(path: Path, index: int, grid: GridMap, map_name: str) -> tuple[tuple[float, float],
                                                                            tuple[float, float]]:
    """Start and goal of line ``index`` of a Moving AI ``.scen`` file made for ``grid`` (file ``map_name``)."""
    from habc_gym.grid.io import load_scen

    scenarios = load_scen(path, grid)
    if index >= len(scenarios):
        raise InputError(f"--scen-index {index}: {path} holds {len(scenarios)} scenarios on this map, "
                         f"expected an index in [0, {len(scenarios) - 1}]")
    chosen = scenarios[index]
    if Path(chosen.map_name).name != map_name:
        raise InputError(f"--scen {path}: scenario {index} is for map {chosen.map_name!r}, expected {map_name!r}")
    return chosen.start, chosen.goal


def _write_json(path: Path, data: dict[str, Any]) -> None:
    """Write the result JSON: into a regular file (or a new one) by renaming a finished copy into
    place, so a reader never sees half a file; through a symbolic link to the file it names (the
    link stays); straight into whatever else the path names (a device such as ``/dev/stdout``, a
    FIFO), which a rename would replace."""
    text = json.dumps(data, indent=1, allow_nan=False) + "\n"
    target = Path(os.path.realpath(path))
    try:
        if target.exists() and not target.is_file():
            with open(target, "w") as fh:
                fh.write(text)
            return
        tmp = target.with_name(target.name + ".tmp")
        tmp.write_text(text)
        os.replace(tmp, target)
    except OSError as exc:
        raise InputError(f"{path}: cannot write result ({exc.strerror or exc})") from None


def _bound(args: argparse.Namespace) -> int:
    from habc_gym.bound import lower_bound
    from habc_gym.grid.io import resolve_map
    from habc_gym.instances import INSTANCE_SETS, PAPER_SET, get_instance, instance_grid
    from habc_gym.problem import Problem

    if (args.map is None) == (args.instance is None):
        raise InputError("bound: expected a MAP file with --start X Y --goal X Y, or --instance NAME ... | paper")
    if args.map is not None:
        if args.start is None or args.goal is None:
            raise InputError("bound: expected --start X Y and --goal X Y with a MAP file")
        jobs = [(args.map, resolve_map(args.map, args.unknown), args.start, args.goal)]
    else:
        names = list(INSTANCE_SETS[PAPER_SET]) if args.instance == [PAPER_SET] else args.instance
        jobs = []
        for name in names:
            inst = get_instance(name)
            jobs.append((name, instance_grid(name), inst.start, inst.goal))
    for label, grid, start, goal in jobs:
        problem = Problem(grid, start, goal, min_clearance=args.min_clearance)
        problem.require_reachable()
        b = lower_bound(problem)
        if args.json:
            print(json.dumps({"name": str(label), **b.to_dict()}))
        else:
            print(f"{label}: bound={b.objective:.4f} (L={b.corridor_length:.2f} C={b.corridor_clearance:.3f}) "
                  f"simple={b.simple:.4f} L*={b.length:.2f} C*={b.clearance:.3f} (cells {b.grid_clearance:.3f}) "
                  f"searches={b.searches}" + ("" if b.complete else " (work cap reached)"))
    return EXIT_OK


def _instances(_: argparse.Namespace) -> int:
    from habc_gym.instances import load_instances

    for inst in load_instances().values():
        print(f"{inst.name}\t{inst.kind}\t{inst.map_path.name}\tstart {inst.start}\tgoal {inst.goal}")
    return EXIT_OK


# -- experiments ----------------------------------------------------------------------------------
def _add_experiment_parsers(sub: Any) -> None:
    e = sub.add_parser("experiment", help="run instances x algorithms x seeds of a config into DIR (resumable)")
    e.add_argument("config", type=Path, help="experiment YAML (configs/experiments/*.yaml)")
    e.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="run directory: config.json and runs.jsonl (rerun the same command to resume)")
    e.add_argument("--workers", type=_positive_int, metavar="N",
                   help="local processes (default all cores; 1 is the paper's setting for wall-clock budgets)")
    e.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local processes (default) or an existing Ray cluster (pip install -e '.[ray]')")
    e.add_argument("--ray-address", metavar="ADDRESS", help="Ray cluster address (default $RAY_ADDRESS or auto)")
    e.add_argument("--order", choices=("config", "seed"), default="config",
                   help="run order: config (instance by instance, default) or seed (all of seed 0 first, so a "
                        "stopped experiment holds whole seeds); results do not depend on it")
    e.add_argument("--quiet", action="store_true", help="no progress bar, no summary line")

    r = sub.add_parser("report", help="tables, statistics and figures of experiment directories")
    r.add_argument("dir", type=Path, nargs="+", metavar="DIR",
                   help="run directory written by habc-gym experiment; several (same instances, seeds and "
                        "budget) are reported side by side, each algorithm from the first that holds it")
    r.add_argument("--out", type=Path, required=True, metavar="REPORT_DIR",
                   help="where report.md, the CSV files and the PNG figures go")
    r.add_argument("--algorithms", type=_names, metavar="A,B,...",
                   help="the algorithms to report, in this order (the first is the paired comparisons' reference)")
    r.add_argument("--path-instances", type=_names, metavar="I,J,...",
                   help="draw the best paths on these instances only (default all)")
    r.add_argument("--no-figures", action="store_true", help="tables and statistics only")


def _names(text: str) -> list[str]:
    """A comma-separated list of names (argparse reports an empty one)."""
    names = [n.strip() for n in text.split(",")]
    if not all(names):
        raise argparse.ArgumentTypeError(f"{text!r}: expected names separated by commas")
    return names


def _experiment(args: argparse.Namespace) -> int:
    from habc_gym.experiments.config import load_config
    from habc_gym.experiments.runner import run_experiment

    if args.backend == "ray" and args.workers is not None:
        raise InputError("experiment: --workers applies to --backend local; Ray uses the cluster's CPUs")
    config = load_config(args.config)
    summary = run_experiment(config, args.out, workers=args.workers, backend=args.backend,
                             ray_address=args.ray_address, progress=not args.quiet, order=args.order)
    if not args.quiet:
        print(f"{args.out}: {summary.done}/{summary.total} runs stored ({summary.new} new"
              + (f", {summary.new_infeasible} without a path" if summary.new_infeasible else "")
              + f"); next: habc-gym report {args.out} --out REPORT_DIR")
    return EXIT_OK


def _report(args: argparse.Namespace) -> int:
    from habc_gym.experiments.report import write_report

    written = write_report(args.dir, args.out, figures=not args.no_figures, algorithms=args.algorithms,
                           path_instances=args.path_instances)
    print(f"{args.out}: {written}")
    return EXIT_OK


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``habc-gym`` console script."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in _RL_COMMANDS:  # the rl-zoo style scripts parse their own arguments
        if argv[0] == "train":
            from habc_gym.rl.train import main as rl_main
        else:
            from habc_gym.rl.evaluate import main as rl_main
        return rl_main(argv[1:])
    try:
        args = build_parser().parse_args(argv)
        return {"plan": _plan, "bound": _bound, "instances": _instances, "experiment": _experiment,
                "report": _report}[args.command](args)
    except NoFeasiblePath as exc:
        print(f"no feasible path: {exc}", file=sys.stderr)
        return EXIT_NO_PATH
    except HabcError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
