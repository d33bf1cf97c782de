"""A final refinement of the returned path: widen it, then an elastic band that keeps its clearance.

Not the paper's (the ``fast`` preset turns it on with ``polish: true``). Two terms of the
objective still have a lot to give once the search has found its route (the documentation, "How we
read the paper"). The safety term is set by one bottleneck, and the search's paths, a few tens of
vertices each, pass their doors and corners off centre: a vertex moved to a door's centre
shortens the next segment's clear span, so the search's operators, which move one vertex at a
time, rarely gain there. And the objective charges the sharpest turn, which can be spread over
more vertices at almost no cost in length. :class:`BandPolish` takes the best path once, at the
end:

1. resample it every ``spacing`` px and raise its smallest clearance (:func:`raise_clearance`:
   the vertices around the bottleneck step away from the obstacles, in small asks of 0.1-0.3 px,
   until no push gains; :func:`habc_gym.operators._polish_kernels.widen_band`), which centres the path in
   every door it passes, up to what its endpoints clear;
2. relax it like an elastic band (:func:`habc_gym.operators._polish_kernels.relax_band`: each interior
   vertex moves towards the midpoint of its neighbours while both of its segments keep that
   clearance), which pulls it taut and rounds its corners;
3. ``rounds`` times: halve the two segments at every vertex that turns by more than half the
   sharpest turn, and relax again, so the turning is shared by ever more vertices.

No move lowers the smallest clearance and every move is exactly checked, so the safety term
never worsens and the output is feasible; the path of lowest ``f`` among the rounds is returned
when it beats the input, else the input itself. No random numbers are drawn.

The planner polishes two candidates (:func:`polish_returned`): its best path, and its best route,
the path of lowest ``f`` less the smoothness term seen so far. Polishing takes most of the turn
away, so a path whose length and clearance are better can end lower even though its corners made
it lose in the search's ranking; polishing the best path alone made a longer run return a worse
path now and then (measured: the documentation's Performance page, "The polish").
"""

from __future__ import annotations

import numpy as np

from habc_gym.budget import Deadline, passed
from habc_gym.geometry import kernels
from habc_gym.individual import Individual
from habc_gym.operators._polish_kernels import relax_band, widen_band
from habc_gym.operators.base import Operator
from habc_gym.params import Param
from habc_gym.problem import Problem


def resample(points: np.ndarray, spacing: float) -> np.ndarray:
    """The polyline with every segment cut into equal pieces no longer than ``spacing``."""
    points = np.asarray(points, dtype=np.float64)
    seg = np.diff(points, axis=0)
    pieces = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / spacing)).astype(np.int64)
    which = np.repeat(np.arange(len(seg)), pieces)  # the segment of each new point
    step = np.arange(len(which)) - np.repeat(np.cumsum(pieces) - pieces, pieces) + 1  # 1 .. pieces
    out = np.concatenate([points[:1], points[which] + seg[which] * (step / pieces[which])[:, None]])
    out[-1] = points[-1]
    return out


def end_cap(problem: Problem, pts: np.ndarray) -> float:
    """The lesser clearance of a polyline's two ends: no clearance of it above that changes its
    ``mindis`` (:attr:`~habc_gym.problem.Problem.end_clearance` for a start-goal path)."""
    if np.array_equal(pts[0], problem.start) and np.array_equal(pts[-1], problem.goal):
        return problem.end_clearance
    return min(problem.clearance(pts[0]), problem.clearance(pts[-1]))


#: Under a deadline, vertex visits per kernel call (a few ms), so that the clock is read often.
VISITS_PER_CALL = 20_000
#: Under a checks budget's deadline (a callable), vertex visits per kernel call: a few thousand
#: checks, so that the polish stops close to its share of the budget.
VISITS_PER_CHECKED_CALL = 500


def _sweeps_per_call(n: int, sweeps: int, deadline: Deadline) -> int:
    """Sweeps per kernel call: all of them without a deadline; under one, about
    :data:`VISITS_PER_CALL` vertex visits (:data:`VISITS_PER_CHECKED_CALL` under a checks
    budget's; at least one sweep). A sweep that follows one that moved nothing moves nothing
    either, so splitting a call changes no result."""
    if deadline is None:
        return sweeps
    visits = VISITS_PER_CHECKED_CALL if callable(deadline) else VISITS_PER_CALL
    return max(1, min(sweeps, visits // max(n, 1)))


#: :func:`raise_clearance` ends a push after this many sweeps in a row that did not raise the
#: smallest clearance, and the whole search after this many pushes in a row that gained nothing.
PATIENCE, IDLE_PUSHES = 3, 4


def raise_clearance(problem: Problem, pts: np.ndarray, sweeps: int = 30, first: float = 0.1, tol: float = 0.01,
                    attempts: int = 100, deadline: Deadline = None) -> tuple[np.ndarray, np.ndarray]:
    """Raise the smallest clearance of a densely sampled polyline as far as pushing its vertices
    away from the obstacles can (:func:`habc_gym.operators._polish_kernels.widen_band`).

    Each attempt asks for ``delta`` px more than the current smallest clearance, starting at
    ``first``: a push that gets there makes the next ask 1.5 times larger (at most 0.3 px); one
    that falls short keeps what it gained and halves the ask; the search ends when the ask is
    below ``tol``, at the clearance of the path's endpoints (no path clears more than they do),
    after ``attempts`` attempts or after :data:`IDLE_PUSHES` in a row that gained nothing (a push
    itself ends after :data:`PATIENCE` sweeps that did not raise the smallest clearance). Small
    asks move only the vertices around the bottleneck, so the rest of the path stays where the
    search put it. Returns the pushed copy and its exact segment
    clearances capped at what the endpoints clear (:meth:`~habc_gym.problem.Problem.path_clearances_capped`:
    their minimum is the path's exact ``mindis``; returned as they are when a piece of the path is
    infeasible); the endpoints do not
    move. With a ``deadline`` (:data:`~habc_gym.budget.Deadline`) it stops there, keeping what the
    pushes so far gained (every push keeps the path feasible)."""
    best = np.array(pts, dtype=np.float64)
    cap = end_cap(problem, best)
    clear = problem.path_clearances_capped(best, cap)
    low = float(clear.min())
    if low < 0:  # a piece shorter than min_segment: nothing to raise
        return best, clear
    delta = first
    chunk = _sweeps_per_call(len(best), sweeps, deadline)
    idle = 0
    for _ in range(attempts):
        if delta < tol or low >= cap or idle >= IDLE_PUSHES or passed(deadline):
            break
        target = min(cap, low + delta)
        cand, cand_clear = best.copy(), clear.copy()
        done = stuck = 0
        while True:
            before = None if chunk >= sweeps else cand.copy()
            got, stuck = widen_band(problem.geometry.args, cand, cand_clear, target, min(chunk, sweeps - done), cap,
                                    PATIENCE, stuck)
            done += chunk
            if (done >= sweeps or got >= target or stuck >= PATIENCE or passed(deadline)
                    or np.array_equal(before, cand)):
                break
        idle = 0 if got > low + 1e-9 else idle + 1
        if got > low:
            best, clear, low = cand, cand_clear, got
        delta = min(0.3, 1.5 * delta) if got >= target - 1e-9 else 0.5 * delta
    return best, clear


def route_score(problem: Problem, z: Individual) -> float:
    """``f`` without its smoothness term: what a path can still become once polished."""
    return z.objective - problem.weights.smoothness * z.smoothness


def polish_returned(problem: Problem, best: Individual, route: Individual | None = None,
                    polish: BandPolish | None = None, deadline: Deadline = None,
                    resume: PolishJob | None = None) -> tuple[Individual, str, int]:
    """The path a polishing run returns: ``best`` polished, or ``route`` polished when it scores a
    better route than ``best`` and ends lower (by ``polish``, default settings when None).
    Returns ``(path, "best" or "route", evaluations)``. With a ``deadline``
    (:data:`~habc_gym.budget.Deadline`) the polish stops there with the best so far. ``resume``:
    an unfinished polish whose result ``best`` is, advanced instead of a new polish of ``best``."""
    polish = (polish or BandPolish()).until(deadline)
    if resume is not None:
        before = resume.evaluations
        resume.advance(deadline)
        out, evals = resume.best, resume.evaluations - before
        if out.objective >= best.objective:
            out = best
    else:
        out, evals = polish(problem, best, None)
    source = "best"
    if route is not None and route_score(problem, route) < route_score(problem, best) and not passed(deadline):
        other, more = polish(problem, route, None)
        evals += more
        if other.objective < out.objective:
            out, source = other, "route"
    return out, source, evals


class BandPolish(Operator):
    """Elastic-band refinement of one path (see the module docstring). Its settings (``params``):

    - ``polish_spacing``: resampling step (px) before the first relaxation; raised
      to ``min_segment``.
    - ``polish_rounds``: subdivide-and-relax rounds after it.
    - ``polish_sweeps``: relaxation sweeps per round (at most; a sweep that moves
      nothing ends it).
    - ``polish_max_vertices``: no round starts that would take the path past
      this many vertices; a path too long to resample every ``polish_spacing`` px within it
      is resampled more coarsely.
    - ``polish_widen``: raise the path's clearance before the first relaxation
      (step 1; off: the band keeps the input's ``mindis``).

    ``deadline`` (not a knob, a :data:`~habc_gym.budget.Deadline`) is when the polish stops and
    returns the best path so far (a seconds budget's share; None: never look at the clock). Its
    kernels are then called a few sweeps at a time, which changes no result.
    """

    name = "band_polish"
    deterministic = True
    params = (
        Param("polish_spacing", 0.0, default=2.0, open_low=True,
              doc="resampling step (px) of the polished path before the first relaxation"),
        Param("polish_rounds", 0, default=10, integer=True,
              doc="subdivide-and-relax rounds after the first relaxation"),
        Param("polish_sweeps", 0, default=3, integer=True,
              doc="relaxation sweeps per round (at most)"),
        Param("polish_max_vertices", 3, default=3000, integer=True,
              doc="no polishing round takes the path past this many vertices"),
        Param("polish_widen", default=True, kind="bool",
              doc="raise the path's clearance before relaxing it (off: keep the input's mindis)"),
    )
    polish_spacing: float
    polish_rounds: int
    polish_sweeps: int
    polish_max_vertices: int
    polish_widen: bool

    def __init__(self, *, deadline: Deadline = None, **settings: object) -> None:
        """Validate and store the settings; ``deadline`` as in the class docstring."""
        self.configure(settings)
        self.deadline = deadline

    def until(self, deadline: Deadline) -> BandPolish:
        """The same polish stopping at ``deadline`` (``self`` when it already does)."""
        if deadline == self.deadline:
            return self
        copy = self.replace()
        copy.deadline = deadline
        return copy

    def _resample(self, problem: Problem, z: Individual) -> np.ndarray | None:
        """The path resampled every ``spacing`` px, or more coarsely where that would exceed
        ``max_vertices`` (a long route on a large map); None when even one piece per segment would."""
        points = np.array(z.points)
        spacing = max(self.polish_spacing, problem.min_segment)
        pts = resample(points, spacing)
        if len(pts) <= self.polish_max_vertices:
            return pts
        room = self.polish_max_vertices - len(points)  # ceil(l / s) <= l / s + 1 for every segment
        if room <= 0:
            return None
        pts = resample(points, max(spacing, z.length / room))
        return pts if len(pts) <= self.polish_max_vertices else None

    def _relax(self, problem: Problem, pts: np.ndarray, need: float, deadline: Deadline = None) -> bool:
        """Relax ``pts`` in place (up to ``polish_sweeps`` sweeps); False when ``deadline`` cut it short."""
        chunk = _sweeps_per_call(len(pts), self.polish_sweeps, deadline)
        done = 0
        while done < self.polish_sweeps:
            if passed(deadline):
                return False
            moved = relax_band(problem.geometry.args, pts, need, min(chunk, self.polish_sweeps - done), 0.5)
            done += chunk
            if moved == 0:
                break
        return True

    def start(self, problem: Problem, z: Individual) -> PolishJob:
        """The polish of ``z`` as a job advanced in slices (:class:`PolishJob`)."""
        return PolishJob(self, problem, z)

    def __call__(self, problem: Problem, z: Individual, rng: np.random.Generator) -> tuple[Individual, int]:
        job = self.start(problem, z)
        job.advance(self.deadline)
        return job.best, job.evaluations

    @staticmethod
    def _score(problem: Problem, pts: np.ndarray, z: Individual) -> Individual | None:
        clear = problem.path_clearances_capped(pts, end_cap(problem, pts))
        if (clear < 0).any():  # cannot happen (every move was checked); never return such a path
            return None
        return Individual.build(problem, pts.copy(), clear).inherit(z)


class PolishJob:
    """The polish of one path (:class:`BandPolish`), advanced stage by stage until a deadline and
    resumed later from where it stopped: so a run can polish its chosen corridor early, search,
    and spend what is left of its budget on the same polish, not on a new one.

    Stages: resample every ``polish_spacing`` px; raise the clearance (``polish_widen``); relax;
    then ``polish_rounds`` rounds of subdividing the segments around every vertex that turns by more
    than half the sharpest turn and relaxing again (the sharpest turns first: only they set the
    smoothness term). Each stage ends with the path scored; :attr:`best` is the lowest ``f`` so far
    (the input until a stage beats it). A stage that a deadline cuts short is scored where it
    stands and resumed by the next :meth:`advance`. Without deadlines the stages run as one polish.

    Attributes:
        source: the input path.
        best: the lowest-``f`` path so far.
        evaluations: paths scored so far.
        done: True once every stage has run (or the input cannot be polished).
    """

    def __init__(self, polish: BandPolish, problem: Problem, z: Individual) -> None:
        self.polish = polish
        self.problem = problem
        self.source = z
        self.best = z
        self.evaluations = 0
        self.done = len(z.points) < 2 or z.mindis <= 0
        self._stage = "resample"
        self._pts: np.ndarray | None = None
        self._need = z.mindis
        self._rounds = 0

    def advance(self, deadline: Deadline = None) -> Individual:
        """Run stages until they are all done or ``deadline`` (:data:`~habc_gym.budget.Deadline`)
        has passed; the lowest-``f`` path so far."""
        while not self.done and not passed(deadline):
            self._step(deadline)
        return self.best

    def _step(self, deadline: Deadline) -> None:
        polish, problem = self.polish, self.problem
        if self._stage == "resample":
            self._pts = polish._resample(problem, self.source)
            if self._pts is None:
                self.done = True
                return
            self._stage = "widen" if polish.polish_widen else "relax"
            return
        pts = self._pts
        assert pts is not None
        if self._stage == "widen":
            pts, clear = raise_clearance(problem, pts, deadline=deadline)
            self._pts = pts
            self._need = max(self._need, float(clear.min()))
            if passed(deadline):
                self._score()
                return
            self._stage = "relax"
            return
        if self._stage == "relax":
            finished = polish._relax(problem, pts, self._need, deadline)
            self._score()
            if finished:
                self._stage = "rounds"
            return
        # a round: subdivide around the sharp turns, relax (resumed here when a deadline cut it)
        if self._stage == "rounds":
            if self._rounds >= polish.polish_rounds or not self._subdivide():
                self.done = True
                return
            self._rounds += 1
            self._stage = "round-relax"
        finished = polish._relax(problem, self._pts, self._need, deadline)
        self._score()
        if finished:
            self._stage = "rounds"

    def _subdivide(self) -> bool:
        """Halve the two segments at every vertex turning by more than half the sharpest turn
        (pieces no shorter than ``min_segment``); False when none can be or the path would pass
        ``polish_max_vertices``."""
        pts = self._pts
        assert pts is not None
        angles = kernels.turn_angles(pts)
        if len(angles) == 0 or angles.max() <= 0.0:
            return False
        sharp = np.flatnonzero(angles > 0.5 * angles.max()) + 1  # vertex indices
        split = np.zeros(len(pts) - 1, dtype=bool)
        split[sharp - 1] = True
        split[sharp] = True
        seg = np.diff(pts, axis=0)
        split &= 0.5 * np.hypot(seg[:, 0], seg[:, 1]) >= max(self.problem.min_segment, 1e-6)
        if not split.any() or len(pts) + int(split.sum()) > self.polish.polish_max_vertices:
            return False
        mids = 0.5 * (pts[:-1][split] + pts[1:][split])
        self._pts = np.insert(pts, np.flatnonzero(split) + 1, mids, axis=0)
        return True

    def _score(self) -> None:
        assert self._pts is not None
        cand = self.polish._score(self.problem, self._pts, self.source)
        self.evaluations += 1
        if cand is not None and cand.objective < self.best.objective:
            self.best = cand
