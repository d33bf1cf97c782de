"""The three bee phases: employed (Alg. 2), onlooker (Alg. 6) and scout (Alg. 7)."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from habc_gym.individual import Individual
from habc_gym.init import RRTStar
from habc_gym.operators import LengthShortcut, ObstacleAwareMutation, PathCrossover, SafetyPush, SmoothnessCut
from habc_gym.phases import DualRestartScout, GeneticEmployed, ObjectiveGuidedOnlooker, PhaseContext
from habc_gym.phases.onlooker import normalised_metrics
from habc_gym.problem import Problem

POP = 10


def context(problem: Problem, seed: int = 0, epsilon: float = 0.3) -> PhaseContext:
    """A generation's context; the phases carry their settings (``GeneticEmployed(p_c=...)``)."""
    return PhaseContext(problem, np.random.default_rng(seed), epsilon=epsilon, pop_size=POP)


@pytest.fixture
def pop(random_problem, make_population) -> list[Individual]:
    return make_population(random_problem, POP, seed=21)


# -- employed --------------------------------------------------------------------------------------
def test_employed_without_crossover_or_mutation_keeps_the_best_and_spends_nothing(random_problem, pop) -> None:
    best = min(pop, key=lambda ind: ind.objective)
    best_points = best.points.copy()
    ctx = context(random_problem)
    out = GeneticEmployed(p_c=0.0, p_m=0.0)(pop, ctx)
    assert ctx.evaluations == 0
    assert not any(key.startswith(("crossover", "mutation")) for key in ctx.stats)
    assert len(out) == POP
    kept = [ind for ind in out if ind.key() == best.key()]
    assert len(kept) == 1
    np.testing.assert_array_equal(kept[0].points, best_points)
    assert kept[0].objective == best.objective
    assert {ind.key() for ind in out} <= {ind.key() for ind in pop}


class RecordingCrossover(PathCrossover):
    def __init__(self) -> None:
        self.pairs: list[tuple[Individual, Individual]] = []
        self.evals = 0

    def __call__(self, problem, zi, zr, rng):
        self.pairs.append((zi, zr))
        child, evals = super().__call__(problem, zi, zr, rng)
        self.evals += evals
        return child, evals


class RecordingMutation(ObstacleAwareMutation):
    def __init__(self) -> None:
        super().__init__()
        self.inputs: list[Individual] = []
        self.evals = 0

    def __call__(self, problem, z, rng):
        self.inputs.append(z)
        out, evals = super().__call__(problem, z, rng)
        self.evals += evals
        return out, evals


def test_employed_partner_comes_from_the_top_half_and_is_never_itself(random_problem, pop) -> None:
    order = sorted(range(POP), key=lambda i: pop[i].objective)
    top = {id(pop[i]) for i in order[: math.ceil(POP / 2)]}
    partners: Counter = Counter()
    for seed in range(8):
        cross, mut = RecordingCrossover(), RecordingMutation()
        ctx = context(random_problem, seed=seed)
        out = GeneticEmployed(crossover=cross, mutation=mut, p_c=1.0, p_m=1.0)(pop, ctx)
        assert [zi for zi, _ in cross.pairs] == pop  # every path is crossed (p_c = 1)
        for zi, zr in cross.pairs:
            assert zr is not zi
            assert id(zr) in top
            partners[id(zr)] += 1
        assert len(mut.inputs) == POP  # every crossover child is mutated (p_m = 1)
        assert ctx.evaluations == cross.evals + mut.evals
        assert ctx.stats["crossover.attempts"] == POP and ctx.stats["mutation.attempts"] == POP
        assert len(out) == POP
        assert min(ind.objective for ind in out) <= min(ind.objective for ind in pop)
        for ind in out:
            assert random_problem.path_feasible(ind.points)
    assert set(partners) == top  # every top-half path serves as a partner at some point


def test_employed_probabilities_are_per_individual(random_problem, pop) -> None:
    crossed = mutated = 0
    for seed in range(20):
        cross, mut = RecordingCrossover(), RecordingMutation()
        GeneticEmployed(crossover=cross, mutation=mut, p_c=0.6, p_m=0.8)(pop, context(random_problem, seed=seed))
        crossed += len(cross.pairs)
        mutated += len(mut.inputs)
    assert 0.45 < crossed / (20 * POP) < 0.75
    assert 0.65 < mutated / (20 * POP) < 0.95


# -- onlooker --------------------------------------------------------------------------------------
def eq11(pop: list[Individual]) -> np.ndarray:
    values = np.array([[ind.length, 1.0 / ind.mindis, ind.smoothness] for ind in pop])
    out = np.zeros_like(values)
    for m in range(3):
        lo, hi = values[:, m].min(), values[:, m].max()
        if hi > lo:
            out[:, m] = (values[:, m] - lo) / (hi - lo)
    return out


OPS = ("length_shortcut", "safety_push", "smoothness_cut")


def recording(cls):
    class Recording(cls):
        def __init__(self, log: list) -> None:
            super().__init__()
            self.log = log

        def __call__(self, problem, z, rng):
            self.log.append((self.name, id(z)))
            return super().__call__(problem, z, rng)

    return Recording


@pytest.mark.parametrize("rule", ["worst", "literal"])
def test_onlooker_picks_the_metric_by_the_rule_and_never_worsens(rule, random_problem, pop) -> None:
    norm = eq11(pop)
    np.testing.assert_allclose(normalised_metrics(pop), norm, atol=1e-12)
    choice = norm.argmax(axis=1) if rule == "worst" else norm.argmin(axis=1)
    assert len(set(choice)) >= 2, "the population should exercise more than one operator"
    before = [(ind.points.copy(), ind.objective) for ind in pop]
    log: list = []
    ops = tuple(recording(c)(log) for c in (LengthShortcut, SafetyPush, SmoothnessCut))
    ctx = context(random_problem)
    out = ObjectiveGuidedOnlooker(refiners=ops, onlooker_metric=rule)(pop, ctx)
    assert log == [(OPS[c], id(ind)) for c, ind in zip(choice, pop, strict=True)]
    for name_index, name in enumerate(OPS):
        assert ctx.stats[f"onlooker.{name}.attempts"] == int((choice == name_index).sum())
    assert ctx.stats["onlooker.attempts"] == POP
    improved = 0
    for ind, new, (pts, f) in zip(pop, out, before, strict=True):
        np.testing.assert_array_equal(ind.points, pts)
        assert new.objective <= f
        if new is not ind:
            improved += 1
            assert new.objective < f
            assert random_problem.path_feasible(new.points)
    assert improved >= 1
    assert ctx.stats["onlooker.successes"] == improved


@pytest.mark.parametrize("rule", ["worst", "literal"])
def test_onlooker_stats_with_default_operators(rule, random_problem, pop) -> None:
    choice = eq11(pop).argmax(axis=1) if rule == "worst" else eq11(pop).argmin(axis=1)
    ctx = context(random_problem)
    out = ObjectiveGuidedOnlooker(onlooker_metric=rule)(pop, ctx)
    expected = Counter(OPS[c] for c in choice)
    for name in OPS:
        assert ctx.stats[f"onlooker.{name}.attempts"] == expected[name]
    assert all(new.objective <= old.objective for new, old in zip(out, pop, strict=True))


def test_onlooker_on_identical_metrics_normalises_to_zero(random_problem, pop) -> None:
    same = [pop[0].copy() for _ in range(4)]
    assert not normalised_metrics(same).any()


def test_onlooker_does_not_rerun_a_deterministic_operator_that_failed(random_problem, pop) -> None:
    log: list = []
    ops = tuple(recording(c)(log) for c in (LengthShortcut, SafetyPush, SmoothnessCut))
    onlooker = ObjectiveGuidedOnlooker(refiners=ops)
    choice1 = eq11(pop).argmax(axis=1)
    first = onlooker(pop, context(random_problem))
    kept = [i for i in range(POP) if first[i] is pop[i]]
    for i in kept:
        assert OPS[choice1[i]] in pop[i].exhausted
    log.clear()
    choice2 = eq11(first).argmax(axis=1)
    second = onlooker(first, context(random_problem))
    skipped = [i for i in kept if choice2[i] == choice1[i]]
    assert skipped, "no path was offered the same failed operator twice: the cache was not exercised"
    for i in skipped:
        assert (OPS[choice2[i]], id(first[i])) not in log
        assert second[i] is first[i]
    assert all(b.objective <= a.objective for a, b in zip(first, second, strict=True))


# -- scout -----------------------------------------------------------------------------------------
class RecordingSource:
    """A path source that records each draw (None for a failed run) of the RRT* it wraps."""

    def __init__(self, rrt: RRTStar | None = None) -> None:
        self.rrt = rrt
        self.draws: list[np.ndarray | None] = []

    def __call__(self, problem: Problem, rng: np.random.Generator) -> np.ndarray | None:
        path = None if self.rrt is None else self.rrt(problem, rng)
        self.draws.append(path)
        return path


def test_scout_restarts_exactly_the_stagnant_paths(random_problem, pop, checker, random60) -> None:
    stag = [0, 3, 4, 5, 9, 0, 4, 5, 16, 2]
    for ind, s in zip(pop, stag, strict=True):
        ind.stagnation = s
        ind.reference = ind.objective + 1.0
    snapshot = [(ind, ind.points.copy()) for ind in pop]
    order = sorted(range(POP), key=lambda i: pop[i].objective)
    rank = {i: r for r, i in enumerate(order)}
    ctx = context(random_problem)
    source, mutation = RecordingSource(RRTStar(rrt_iterations=1500)), RecordingMutation()
    out = DualRestartScout(source, mutation=mutation, stag_max=4, restart_candidates=3)(pop, ctx)
    assert len(out) == POP
    restarted = [i for i, s in enumerate(stag) if s > 4]
    assert ctx.stats["restart.attempts"] == len(restarted)
    mutated = [i for i in restarted if rank[i] < POP / 2]
    redrawn = [i for i in restarted if rank[i] >= POP / 2]
    assert mutated and redrawn
    assert [id(z) for z in mutation.inputs] == [id(pop[i]) for i in mutated]  # top half: one mutation each
    assert len(source.draws) == 3 * len(redrawn)  # the rest: best of 3 new paths each, in index order
    for i, (old, pts) in enumerate(snapshot):
        new = out[i]
        np.testing.assert_array_equal(old.points, pts)
        if i in restarted:
            assert new is not old
            assert new.stagnation == 0
            assert new.reference == new.objective
            assert random_problem.path_feasible(new.points)
            assert checker.check(random60, {"path": new.points.tolist()})["feasible"]
        else:
            assert new is old
            assert new.stagnation == stag[i]
    for n, i in enumerate(redrawn):
        draws = [d for d in source.draws[3 * n:3 * n + 3] if d is not None]
        assert draws, "every candidate run failed"
        scores = [checker.check(random60, {"path": d.tolist()})["objective"] for d in draws]
        np.testing.assert_array_equal(out[i].points, draws[int(np.argmin(scores))])
    for i in mutated:
        assert out[i].points.shape == pop[i].points.shape
        assert np.any(out[i].points != pop[i].points, axis=1).sum() <= 1
    # each mutation is charged what it spent, each redraw the runs of its 3 that found a path
    assert ctx.evaluations == mutation.evals + sum(d is not None for d in source.draws)


def test_scout_keeps_a_path_whose_redraws_all_fail_but_restarts_its_counter(random_problem, pop) -> None:
    worst = max(range(POP), key=lambda i: pop[i].objective)
    for i, ind in enumerate(pop):
        ind.stagnation = 20 if i == worst else 0
    ctx = context(random_problem)
    source = RecordingSource(None)
    out = DualRestartScout(source, stag_max=15, restart_candidates=4)(pop, ctx)
    assert len(source.draws) == 4 and ctx.evaluations == 0  # a failed run scores no path: not charged
    assert ctx.stats["restart.attempts"] == 1 and ctx.stats.get("restart.successes", 0) == 0
    assert out[worst] is not pop[worst] and out[worst].stagnation == 0 and pop[worst].stagnation == 20
    np.testing.assert_array_equal(out[worst].points, pop[worst].points)
    assert out[worst].reference == out[worst].objective == pop[worst].objective
    assert all(out[i] is pop[i] for i in range(POP) if i != worst)


def test_scout_with_nothing_stagnant_changes_nothing(random_problem, pop) -> None:
    for ind in pop:
        ind.stagnation = 15
    ctx = context(random_problem)
    out = DualRestartScout(RRTStar(rrt_iterations=500), stag_max=15)(pop, ctx)
    assert all(a is b for a, b in zip(out, pop, strict=True))
    assert ctx.evaluations == 0 and not ctx.stats


@pytest.mark.parametrize("share", [0.0, 0.4, 1.0])
def test_scout_draws_each_restart_from_the_roadmap_with_the_share(random_problem, pop, share) -> None:
    for ind in pop:
        ind.stagnation = 20
    redraws = POP - math.ceil(POP / 2)
    rrt, roadmap = RecordingSource(RRTStar(rrt_iterations=1500)), RecordingSource(RRTStar(rrt_iterations=1500))
    ctx = context(random_problem, seed=3)
    DualRestartScout(rrt, roadmap=roadmap, restart_roadmap_share=share, restart_candidates=2)(pop, ctx)
    assert len(rrt.draws) + len(roadmap.draws) == 2 * redraws  # 2 candidates per restart, one source each
    if share in (0.0, 1.0):  # an end draws no uniform: the generator is where one source alone leaves it
        assert (len(roadmap.draws) if share else len(rrt.draws)) == 2 * redraws
        alone = context(random_problem, seed=3)
        DualRestartScout(RecordingSource(RRTStar(rrt_iterations=1500)), restart_candidates=2)(pop, alone)
        assert ctx.rng.random() == alone.rng.random()
    else:  # one uniform per restart, compared with the share
        assert len(rrt.draws) % 2 == 0 and len(roadmap.draws) % 2 == 0
