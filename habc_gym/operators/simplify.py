"""Fewer vertices for the returned path: drop the ones a path-following robot controller does not need.

Not the paper's. The polish (:mod:`habc_gym.operators.polish`) resamples the path every 2 px and
subdivides its corners, so a polished path has hundreds to thousands of vertices, most of them on
nearly straight stretches. Two steps reduce them, both after the polish, both exact (every new
segment is checked through :class:`~habc_gym.problem.Problem`, and the result is scored again
exactly and returned only when it keeps its promise; otherwise the input comes back unchanged):

* :func:`simplify` (``PlannerConfig.simplify_tolerance``): drop the vertices whose removal raises
  ``f`` by less than ``tolerance`` in total, while no new segment clears less than the input's
  ``mindis`` (so ``mindis`` never drops, and ``f`` rises by less than ``tolerance``; removing a
  vertex never lengthens the path, so what limits it is the largest turn and the clearance).
* :func:`reduce_vertices` (``PlannerConfig.max_vertices``, ``habc-gym plan --max-vertices N``): at
  most ``N`` vertices, dropping first the vertices that cost the least ``f``: the same pass, with
  a cap on ``f`` that grows geometrically from the input's ``f`` until the path is short enough;
  new segments need only be feasible, so ``mindis`` may drop (a second order, which first keeps
  the input's ``mindis``, is tried too), and plain shortcuts (from each kept vertex to the
  last of the vertices it sees in a row, keeping the input's ``mindis`` or only feasibility); of those with at
  most ``N`` vertices, the one of lowest ``f`` is returned, else the one with the fewest (a
  greedy bound: the path may keep more than ``N`` vertices where none of these reaches it).

The pass is greedy and runs forward along the path (one exact segment check per candidate vertex,
O(1) bookkeeping each: the length, the smallest clearance and the largest turn of the path with
that vertex dropped follow from prefix and suffix minima and maxima). No random numbers are drawn.
"""

from __future__ import annotations

import math

import numpy as np

from habc_gym.budget import Deadline, passed
from habc_gym.geometry import kernels
from habc_gym.objective import Metrics
from habc_gym.problem import Problem


def _turn(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float]) -> float:
    """Turning angle at ``b`` (0 where a segment has length 0), as Eq. 8 and the kernels compute it."""
    ux, uy = b[0] - a[0], b[1] - a[1]
    vx, vy = c[0] - b[0], c[1] - b[1]
    nu, nv = math.hypot(ux, uy), math.hypot(vx, vy)
    if nu == 0.0 or nv == 0.0:
        return 0.0
    return math.acos(min(1.0, max(-1.0, (ux * vx + uy * vy) / (nu * nv))))


def _dedupe(path: np.ndarray) -> np.ndarray:
    """The path without consecutive duplicate points (they change neither length, turn nor mindis)."""
    keep = np.ones(len(path), dtype=bool)
    keep[1:] = (np.diff(path, axis=0) != 0.0).any(axis=1)
    keep[-1] = True
    out = path[keep]
    if len(out) >= 2 and np.array_equal(out[-2], out[-1]):
        out = np.delete(out, -2, axis=0)
    return out


def _pass(problem: Problem, pts: np.ndarray, clear: np.ndarray, f_cap: float, need: float,
          target: int) -> np.ndarray:
    """One forward pass: drop every vertex whose removal keeps the path's ``f`` (scored with the
    smallest segment clearance as ``mindis``) at most ``f_cap`` and whose shortcut clears at least
    ``need``, while the path has more than ``target`` vertices."""
    n = len(pts)
    if n <= 2:
        return pts
    w = problem.weights
    p = [(float(x), float(y)) for x, y in pts]
    seg = [math.hypot(p[i + 1][0] - p[i][0], p[i + 1][1] - p[i][1]) for i in range(n - 1)]
    turn = [0.0] + [_turn(p[i - 1], p[i], p[i + 1]) for i in range(1, n - 1)] + [0.0]
    suf_len = [0.0] * n  # length from vertex i to the goal
    for i in range(n - 2, -1, -1):
        suf_len[i] = suf_len[i + 1] + seg[i]
    suf_clear = [math.inf] * n  # min clearance of segments i, i+1, ...
    for i in range(n - 2, -1, -1):
        suf_clear[i] = min(suf_clear[i + 1], float(clear[i]))
    suf_turn = [0.0] * (n + 1)  # max turn at vertices i, i+1, ... (original neighbours)
    for i in range(n - 1, -1, -1):
        suf_turn[i] = max(suf_turn[i + 1], turn[i])
    kept = [0]
    count = n
    pre_len, pre_clear, pre_turn = 0.0, math.inf, 0.0  # of the finalised part, up to kept[-1]
    c_in, l_in = float(clear[0]), seg[0]  # the segment kept[-1] -> i
    for i in range(1, n - 1):
        a, b, c = p[kept[-1]], p[i], p[i + 1]
        if count > target:
            l_new = math.hypot(c[0] - a[0], c[1] - a[1])
            c_new = problem.segment_check_capped(a, c, need) if l_new > 0.0 else -1.0
            if c_new >= need:
                t_new = suf_turn[i + 2] if i + 2 <= n - 1 else 0.0
                if len(kept) >= 2:
                    t_new = max(t_new, _turn(p[kept[-2]], a, c))
                if i + 2 <= n - 1:
                    t_new = max(t_new, _turn(a, c, p[i + 2]))
                f_new = w.objective(pre_len + l_new + suf_len[i + 1], min(pre_clear, c_new, suf_clear[i + 1]),
                                    max(pre_turn, t_new))
                if f_new <= f_cap:
                    c_in, l_in = c_new, l_new
                    count -= 1
                    continue
        if len(kept) >= 2:
            pre_turn = max(pre_turn, _turn(p[kept[-2]], a, b))
        pre_clear = min(pre_clear, c_in)
        pre_len += l_in
        kept.append(i)
        c_in, l_in = float(clear[i]), seg[i]
    kept.append(n - 1)
    return pts[kept]



def _start(problem: Problem, path: np.ndarray) -> tuple[Metrics, np.ndarray, np.ndarray] | None:
    """What both reductions start from: the input's exact metrics, its points without consecutive
    duplicates and their segment clearances; None when the input is not feasible."""
    before = problem.exact_metrics(path)
    if before is None:
        return None
    pts = _dedupe(path)
    clear = problem.path_clearances_capped(pts)
    return None if (clear < 0).any() else (before, pts, clear)


def simplify(problem: Problem, path: np.ndarray, tolerance: float, deadline: Deadline = None) -> np.ndarray:
    """``path`` without the vertices whose removal raises ``f`` by less than ``tolerance`` in total
    and clears no segment below its ``mindis`` (see the module docstring); the input itself when
    nothing can go or ``tolerance`` is 0. With a ``deadline`` (a ``time.perf_counter()`` value: a
    seconds budget's) no pass starts after it (what the passes before it dropped stays dropped,
    under the same guarantees; with none, the input comes back).

    Guarantees (checked exactly, else the input is returned): the output is feasible, starts and
    ends where the input does, its exact ``mindis`` is at least the input's and its exact ``f`` at
    most the input's plus ``tolerance``.
    """
    path = np.ascontiguousarray(path, dtype=np.float64)
    if tolerance <= 0.0 or len(path) <= 2 or passed(deadline):
        return path
    start = _start(problem, path)
    if start is None:
        return path
    before, pts, clear = start
    need = max(problem.min_clearance, float(clear.min()))
    cap = before.objective + tolerance
    for k in range(4):  # a second pass may drop vertices whose neighbours have gone
        if passed(deadline):
            if k == 0:
                return path
            break
        out = _pass(problem, pts, clear, cap, need, 2)
        if len(out) == len(pts):
            break
        pts, clear = out, problem.path_clearances_capped(out)
    after = problem.exact_metrics(pts)
    if after is None or after.mindis < before.mindis or after.objective > before.objective + tolerance:
        return path
    return pts


def _reduce(problem: Problem, pts: np.ndarray, clear: np.ndarray, f0: float, max_vertices: int,
            needs: tuple[float, ...]) -> np.ndarray:
    """Passes with a cap on ``f`` that doubles from ``f0 + 1e-6``, under each clearance of ``needs``
    in turn, until the path has ``max_vertices`` vertices or no shortcut is left."""
    for need in needs:
        step = 1e-6
        while len(pts) > max_vertices:
            cap = f0 + step
            out = _pass(problem, pts, clear, cap, need, max_vertices)
            if len(out) < len(pts):
                pts, clear = out, problem.path_clearances_capped(out)
            elif math.isinf(cap):
                break
            step = math.inf if step > 1e6 else step * 2.0
    return pts


def _farthest(problem: Problem, pts: np.ndarray, need: float) -> np.ndarray:
    """Shortcuts: from each kept vertex straight to the last of the following vertices that it sees
    one after the other (segments clearing ``need``; few vertices, corners left sharp)."""
    kept = [0]
    n = len(pts)
    while kept[-1] != n - 1:
        i = kept[-1]
        j = i + 1
        while j + 1 < n and problem.segment_clears(pts[i], pts[j + 1], need):
            j += 1
        kept.append(j)
    return pts[kept]


def reduce_vertices(problem: Problem, path: np.ndarray, max_vertices: int) -> np.ndarray:
    """``path`` with at most ``max_vertices`` vertices where feasible shortcuts allow (see the module
    docstring); the input itself when it is short enough already.

    Two orders are tried and the one of lower exact ``f`` is returned: every shortcut only
    feasible, and first those that keep the input's ``mindis``, then the feasible ones. The output
    is feasible (checked exactly; else the input is returned) and starts and ends where the input
    does.
    """
    path = np.ascontiguousarray(path, dtype=np.float64)
    if len(path) <= max_vertices:
        return path
    start = _start(problem, path)
    if start is None:
        return path
    before, pts, clear = start
    low, keep = problem.min_clearance, max(problem.min_clearance, float(clear.min()))
    candidates = [_reduce(problem, pts, clear, before.objective, max_vertices, needs)
                  for needs in ((low,), (keep, low))]
    candidates += [_farthest(problem, pts, need) for need in (keep, low)]
    best, best_key = path, (True, math.inf, math.inf)
    for out in candidates:
        got = problem.exact_metrics(out)
        if got is None:
            continue
        key = (len(out) > max_vertices, len(out) if len(out) > max_vertices else 0, got.objective)
        if key < best_key:
            best, best_key = out, key
    return best


#: :func:`thin`'s caps on ``f`` above the input's ``f``, as shares of it: the first, then this
#: factor apart (a pass each, while the path has more vertices than its density allows), up to
#: ``max_rise`` (default the last); between the last two the cap is then bisected this many times.
#: The density is the aim; where no cap up to ``max_rise`` reaches it, the path keeps more vertices.
THIN_FIRST, THIN_RATIO, THIN_LAST, THIN_BISECTIONS = 1e-5, 1.5, 1e-3, 4
#: The share of a cap that a shortcut may spend on the safety term (a chord dipping inside the
#: band's clearance): the rest is left for the turns it makes sharper.
THIN_DIP = 0.25
#: Where no cap reaches the density, the path thinned under a cap of at most this share of ``f``
#: is returned (fewer vertices for next to nothing), not one that paid more and still has too many.
THIN_CHEAP = 1e-3


def thin(problem: Problem, path: np.ndarray, density: float, floor: float = 0.0,
         deadline: Deadline = None, max_rise: float = THIN_LAST) -> np.ndarray:
    """``path`` with at most about ``density`` vertices per px of its length (start and goal at
    least) and ``f`` rising as little as that needs: what a robot controller, a ROS ``Path``
    message or a plot can take from a polished path that shares its turns among thousands of
    vertices.

    Forward passes (:func:`habc_gym.operators._simplify_kernels.drop_pass`: one exact segment check
    per candidate) drop the vertices that cost the least ``f`` first, each pass under a cap on
    ``f``: the input's ``f`` plus ``floor`` first (the vertices that cost next to nothing,
    ``simplify_tolerance``; every new segment then clears the input's ``mindis``), then, while more
    than ``density`` vertices per px remain, under caps from :data:`THIN_FIRST` of ``f`` up,
    :data:`THIN_RATIO` apart, to ``max_rise`` of ``f``, each on the path the last pass left; the cap of
    the pass that reaches the density is then bisected against the one before (on the path that one
    left), and the least that still reaches it wins. Those passes may shorten a segment to less
    than the input's ``mindis`` (never below ``min_clearance``) where the cap has room for it: a
    chord across a band that hugs a corner at its clearance dips a hair inside it, and the turns
    it saves are worth more, at most :data:`THIN_DIP` of the cap. Where no cap up to
    ``max_rise`` reaches the density (a band pinned at ``min_clearance`` in 1 px passages, whose
    vertices no chord can skip; a corner whose turn is shared among more vertices than the density
    allows, since a polyline whose largest turn is theta and whose turns add up to T has at least
    T / theta vertices), the path of the last cap up to ``min(max_rise, THIN_CHEAP)`` of ``f`` is
    returned. The passes towards the density always run (after the first, on paths of about
the density's count); a ``deadline`` (:data:`~habc_gym.budget.Deadline`) only stops the bisection.

    Guarantees (checked exactly, else the input comes back): feasible, the same endpoints, exact
    ``f`` at most the input's plus the cap applied (``floor`` where the first pass reached the density).
    """
    from habc_gym.operators._simplify_kernels import drop_pass

    path = np.ascontiguousarray(path, dtype=np.float64)
    if len(path) <= 2:
        return path
    start = _start(problem, path)
    if start is None:
        return path
    before, pts, clear = start
    cap = problem.end_clearance
    target = max(2, math.ceil(density * before.length))
    f0 = before.objective
    w = problem.weights

    def drop(points: np.ndarray, seg_clear: np.ndarray, rise: float, need: float,
             aim: int) -> tuple[np.ndarray, np.ndarray]:
        keep = drop_pass(problem.geometry.args, points, seg_clear, f0 + rise, need, cap, aim, w.length, w.safety,
                         w.smoothness)
        if len(keep) == len(points):
            return points, seg_clear
        out = points[keep]
        return out, problem.path_clearances_capped(out)

    top = 0.0
    if floor > 0:
        pts, clear = drop(pts, clear, floor, max(problem.min_clearance, float(clear.min())), 2)
        top = floor
    m0 = before.mindis

    def dip(rise: float) -> float:
        """The least clearance a new segment may have under a cap ``rise`` above ``f``: what spends
        at most a quarter of it on the safety term (the greedy pass would spend it all there first)."""
        if w.safety <= 0:
            return problem.min_clearance
        return max(problem.min_clearance, min(m0, w.safety / (w.safety / m0 + THIN_DIP * rise)))

    # the first cap from the turning left to share: n vertices turning by theta in all turn by
    # about theta / n each, so thinning to the target raises the largest turn to about that
    turning = float(kernels.turn_angles(pts).sum()) if len(pts) > 2 else 0.0
    guess = 0.5 * w.smoothness * (turning / target - before.smoothness)
    rise, last, base = min(max(THIN_FIRST * f0, guess), max_rise * f0), top, None
    cheap = (pts, clear, top)  # the fewest vertices at a rise of at most THIN_CHEAP of f
    while len(pts) > target and rise <= max_rise * f0 * (1 + 1e-9):
        if rise > floor:
            base = (pts, clear, last)
            pts, clear = drop(pts, clear, rise, dip(rise), target)
            top, last = max(top, rise), rise
            if rise <= min(max_rise, THIN_CHEAP) * f0:
                cheap = (pts, clear, top)
        rise *= THIN_RATIO
    if len(pts) > target:  # the density is out of reach (a band pinned at min_clearance): no dear half-way
        pts, clear, top = cheap
        base = None
    if base is not None and len(pts) <= target and not passed(deadline):
        lo, hi = base[2], last  # the cap before fails on its path, the last reaches the density
        for _ in range(THIN_BISECTIONS):
            mid = 0.5 * (lo + hi)
            trial, trial_clear = drop(base[0], base[1], mid, dip(mid), target)
            if len(trial) <= target:
                hi, pts, clear = mid, trial, trial_clear
            else:
                lo = mid
        top = max(hi, floor)
    after = problem.exact_metrics(pts)
    if after is None or after.objective > f0 + top + 1e-12 * abs(f0):
        return path
    return pts
