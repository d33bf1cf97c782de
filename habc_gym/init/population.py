"""Build the initial population from repeated RRT* runs, and the scout phase's best-of-k restart.

**Shared initial populations** (:func:`share_initial_populations`, off by default). HABC-GA under
the paper preset, its four ablations and the waypoint peers all start from the same call: the
same RRT* on the same problem, the same population size and escalation, a generator in the same
state (the run's seed). With sharing on, :func:`grow_population` keeps its last few results of
such calls (no deadlines, no seeds, no fallback, no time cap: the calls whose result is a
function of their arguments alone) and answers a repeated call from memory: the same paths (new
copies), the same RRT* level reached, the generator put in the state the call left it in, and
the call's geometric cost added to the problem's tally, so that the run, its evaluations and its
checks are those of a run that built the population itself. ``habc-gym experiment`` turns it
on, for the protocol's runs of one instance and seed come one after the other.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections import OrderedDict
from collections.abc import Callable, Sequence

import numpy as np

from habc_gym.budget import affords
from habc_gym.errors import InputError, NoFeasiblePath
from habc_gym.geometry.kernels import length_and_smoothness
from habc_gym.init.rrt_star import RRTStar
from habc_gym.operators.base import PathSource
from habc_gym.problem import Problem

#: Something that draws a few paths for a problem at once, no random numbers, drawing no more
#: once a ``time.perf_counter()`` value has passed with one found, and none after a second one
#: (the hard deadline): ``coarse_routes``.
QuickPaths = Callable[[Problem, "float | None", "float | None"], "list[np.ndarray]"]
#: Maps of at least this many cells (1000 x 1000) start a seconds-budget population from the
#: ``quick`` paths whenever they are given (:func:`grow_population`); the 512 x 512 maps never do
#: while their per-problem arrays are affordable.
QUICK_CELLS = 1_000_000


#: How many results :func:`grow_population` keeps while sharing is on.
SHARED_KEPT = 4
_shared: OrderedDict[tuple, tuple] | None = None
#: ``hits`` and ``misses`` of the shared populations since sharing was turned on.
shared_stats = {"hits": 0, "misses": 0}


def share_initial_populations(on: bool = True) -> None:
    """Turn the sharing of initial populations on or off (see the module docstring); turning it
    on (again) empties what was kept."""
    global _shared
    _shared = OrderedDict() if on else None
    shared_stats.update(hits=0, misses=0)


def _shared_key(problem: Problem, rrt: RRTStar, size: int, rng: np.random.Generator,
                max_attempts: int | None, max_iterations: int | None) -> tuple:
    grid = problem.grid
    occupancy = hashlib.sha1(np.ascontiguousarray(grid.occupied).tobytes()).hexdigest()
    state = rng.bit_generator.state
    return (occupancy, grid.height, grid.width, tuple(problem.start), tuple(problem.goal), problem.min_clearance,
            problem.min_segment, problem.geometry.args[6], repr(rrt), size, max_attempts, max_iterations,
            repr(sorted(state.items())))


def grow_population(problem: Problem, rrt: RRTStar, size: int, rng: np.random.Generator, *,
                    max_attempts: int | None = None, max_iterations: int | None = None,
                    fallback: PathSource | None = None, soft_deadline: float | None = None,
                    deadline: float | None = None, quick: QuickPaths | None = None,
                    seeded: Sequence[np.ndarray] = ()) -> tuple[list[np.ndarray], RRTStar]:
    """Run RRT* until ``size`` feasible paths exist (:func:`_grow_population`'s docstring); a
    repeated call is answered from the shared populations when sharing is on (module docstring)."""
    pure = (_shared is not None and fallback is None and soft_deadline is None and deadline is None
            and not seeded and isinstance(rrt, RRTStar) and rrt.rrt_time_cap is None)
    if not pure:
        return _grow_population(problem, rrt, size, rng, max_attempts=max_attempts, max_iterations=max_iterations,
                                fallback=fallback, soft_deadline=soft_deadline, deadline=deadline, quick=quick,
                                seeded=seeded)
    assert _shared is not None
    key = _shared_key(problem, rrt, size, rng, max_attempts, max_iterations)
    kept = _shared.get(key)
    if kept is not None:
        _shared.move_to_end(key)
        shared_stats["hits"] += 1
        paths, reached, state, cost = kept
        rng.bit_generator.state = state
        problem.geometry.tally += cost
        return [p.copy() for p in paths], reached
    shared_stats["misses"] += 1
    before = problem.geometry.snapshot()
    paths, reached = _grow_population(problem, rrt, size, rng, max_attempts=max_attempts,
                                      max_iterations=max_iterations)
    _shared[key] = ([p.copy() for p in paths], reached, rng.bit_generator.state, problem.geometry.tally - before)
    while len(_shared) > SHARED_KEPT:
        _shared.popitem(last=False)
    return paths, reached


def _grow_population(problem: Problem, rrt: RRTStar, size: int, rng: np.random.Generator, *,
                    max_attempts: int | None = None, max_iterations: int | None = None,
                    fallback: PathSource | None = None, soft_deadline: float | None = None,
                    deadline: float | None = None, quick: QuickPaths | None = None,
                    seeded: Sequence[np.ndarray] = ()) -> tuple[list[np.ndarray], RRTStar]:
    """Run RRT* until ``size`` feasible paths exist (docs/paper.md, "RRT*"), with an
    escalating per-run iteration budget; returns the paths (each float64 ``(n, 2)`` from
    ``problem.start`` to ``problem.goal``) and the RRT* configuration reached.

    ``max_attempts`` failed runs are allowed (None: ``5 * size``) before "no feasible path"
    (Problem 1: "report failure"; at once when the goal is provably unreachable).

    After each failed run the next run gets twice the iterations, up to ``max_iterations`` (None:
    never escalate). Deterministic: the schedule depends only on which runs failed. Maps with long
    corridors or many doors (our D and F) need 20,000-30,000 iterations per RRT* run where open
    maps need a few hundred, and no fixed budget suits both.

    With ``fallback`` (a path source such as ``RoadmapRestart.draw``), a search that would end
    in "no feasible path" after ``max_attempts`` failed runs fills the rest of the population
    from it instead, if it finds a path; runs that succeed are never affected.

    ``soft_deadline`` and ``deadline`` (``time.perf_counter()`` values; a seconds budget's, None
    otherwise) bound the wall time: every RRT* run is capped to end by the deadline in force; once
    ``soft_deadline`` has passed with at least one path found, the rest of the population comes
    from ``fallback`` (with none, the paths found are repeated in turn); at ``deadline`` with none
    found it is "no feasible path" (within the time budget), the fallback untried. Without
    deadlines nothing reads the clock.

    ``quick`` (``coarse_routes``; deadlines only): on a map of at least :data:`QUICK_CELLS`
    cells the population is its first path (the widest margin it serves), copied: the first path
    comes within a fraction of a second of the distance field, and the search's restarts and the
    corridors (:mod:`habc_gym.init.corridor`, which the planner adds before the first generation)
    bring the rest. When less time is left before the soft deadline than the problem's distance
    field took (``Problem.field_seconds``, :func:`~habc_gym.budget.affords`), and RRT*'s
    per-problem arrays are not built yet (``RRTStar.ready``), the population starts from its paths (when
    ``deadline`` has not passed: after it, it is "no feasible path" as without them); they
    prove the goal reachable, and RRT* then adds paths only while it can afford those arrays
    (else the population is filled as after the soft deadline). Smaller maps, where the arrays
    cost a few ms, are left as they were.

    Where RRT* and ``fallback`` find none and ``deadline`` has not passed, the ``quick`` paths are
    the last resort (a maze whose roadmap the deadline cut short).

    ``seeded`` (paths of the planner's seed sources, at most ``size``, such as the corridors of
    :mod:`habc_gym.init.corridor`) come first and count as paths found: RRT* adds the rest, and
    the deadlines treat them as it treats paths of its own.

    Returns:
        The paths and the RRT* configuration in force at the end (the scout phase reuses it).
    """
    if size < 0:
        raise InputError(f"population size={size!r}: expected an integer >= 0")
    if max_attempts is None:
        max_attempts = 5 * size
    if max_attempts < 0:
        raise InputError(f"max_attempts={max_attempts!r}: expected an integer >= 0")
    paths: list[np.ndarray] = [np.array(p, dtype=np.float64) for p in seeded[:size]]
    soft = soft_deadline if soft_deadline is not None else deadline
    large = problem.grid.height * problem.grid.width >= QUICK_CELLS
    if quick is not None and deadline is not None and size > 0 and not paths and not rrt.ready(problem) \
            and (large or not affords(soft, problem.field_seconds)) and time.perf_counter() < deadline:
        if large:  # the first path as soon as possible: one route (the widest margin), copied
            paths = quick(problem, time.perf_counter(), deadline)[:size]
            if paths:
                return _fill(problem, paths, size, rng, None, deadline), rrt
        paths = quick(problem, soft, deadline)[:size]
    if not paths:
        problem.require_reachable()
    failures = 0
    late = False
    while len(paths) < size:
        run = rrt
        if deadline is not None:
            now = time.perf_counter()
            if paths and soft_deadline is not None and now >= soft_deadline:
                return _fill(problem, paths, size, rng, fallback, deadline), rrt
            end = soft_deadline if paths and soft_deadline is not None else deadline
            if paths and not rrt.ready(problem) and not affords(end, problem.field_seconds):
                return _fill(problem, paths, size, rng, fallback, deadline), rrt
            if now >= deadline:
                late = True  # out of time: the fallback's turn, then failure
            else:
                cap = max(end - now, 1e-4)
                run = rrt.replace(rrt_time_cap=cap if rrt.rrt_time_cap is None else min(rrt.rrt_time_cap, cap))
        path = None if late else run(problem, rng)
        if path is not None:
            paths.append(path)
            continue
        failures += 1
        if failures >= max_attempts or late:
            extra = None if fallback is None or late else fallback(problem, rng)
            if extra is not None:
                paths.append(extra)
                while len(paths) < size:
                    paths.append(fallback(problem, rng))
                return paths, rrt
            if not paths and quick is not None and deadline is not None and time.perf_counter() < deadline:
                paths = quick(problem, time.perf_counter(), deadline)[:size]  # a seconds budget's last resort
            if paths:  # seeds prove the goal reachable: the search diversifies their copies
                return _fill(problem, paths, size, rng, None, math.inf), rrt
            raise NoFeasiblePath(
                f"no feasible path found on {problem.grid.source} from start "
                f"({problem.start[0]:g}, {problem.start[1]:g}) to goal ({problem.goal[0]:g}, "
                f"{problem.goal[1]:g}): "
                + (f"none within the time budget ({failures} RRT* runs failed; a larger budget may find one)"
                   if late else
                   f"{failures} RRT* runs of up to {rrt.rrt_iterations} iterations each "
                   f"failed ({len(paths)} of {size} paths found)"
                   + ("; nor does the roadmap join them" if fallback is not None else
                      "; init_fallback=roadmap (preset fast) also tries a roadmap that follows 1 px corridors")))
        if max_iterations is not None and rrt.rrt_iterations < max_iterations:
            rrt = rrt.replace(rrt_iterations=min(2 * rrt.rrt_iterations, max_iterations))
    return paths, rrt


def _fill(problem: Problem, paths: list[np.ndarray], size: int, rng: np.random.Generator,
          fallback: PathSource | None, deadline: float) -> list[np.ndarray]:
    """``paths`` completed to ``size``: from ``fallback`` while it gives paths and ``deadline`` has
    not passed, else by repeating the paths found in turn (the search diversifies copies)."""
    found = len(paths)
    while len(paths) < size:
        if time.perf_counter() >= deadline:
            fallback = None
        extra = None if fallback is None else fallback(problem, rng)
        if extra is None:
            fallback = None
            extra = paths[(len(paths) - found) % found].copy()
        paths.append(extra)
    return paths


def best_of(problem: Problem, rrt: PathSource, k: int, rng: np.random.Generator) -> np.ndarray | None:
    """The best of ``k`` RRT* runs by objective (:func:`best_of_counted` without the count)."""
    return best_of_counted(problem, rrt, k, rng)[0]


def best_of_counted(problem: Problem, rrt: PathSource, k: int,
                    rng: np.random.Generator) -> tuple[np.ndarray | None, int]:
    """The best of ``k`` RRT* runs by objective (the scout phase's "best of 5 new RRT* paths"),
    and how many of the ``k`` runs found a path (the evaluations they stand for: one per feasible
    path scored, none for a run that failed).

    A candidate is measured only as far as needed: once its ``mindis`` is known to be too small
    for its length and turn to beat the best so far, it is dropped (the winner is the same as with
    full evaluation; only clear losers are cut short).

    Args:
        problem: the planning problem.
        rrt: the RRT* configuration (or any source called the same way, e.g. a RoadmapRestart).
        k: number of runs.
        rng: the source of every random number.

    Returns:
        The feasible path with the lowest objective (the first one on ties), or None when all
        ``k`` runs fail; and the number of runs that found a path.
    """
    weights = problem.weights
    best: np.ndarray | None = None
    best_f = math.inf
    found = 0
    for _ in range(k):
        path = rrt(problem, rng)
        if path is None:
            continue
        found += 1
        stop = 0.0
        if best is not None and weights.safety > 0:
            length, smoothness = length_and_smoothness(path)
            room = best_f - (weights.length * length + weights.smoothness * smoothness)
            margin = 1e-9 * abs(best_f)
            if room < -margin:
                continue  # loses whatever its clearance
            if room > margin:
                stop = weights.safety / room * (1.0 - 1e-9)
        mindis = problem.path_mindis(path, stop)
        if mindis < 0.0 or mindis < stop:  # infeasible (cannot happen for a kernel path), or loses
            continue
        metrics = problem.metrics(path, mindis)
        if best is None or metrics.objective < best_f:
            best = path
            best_f = metrics.objective
    return best, found
