"""The generation loop of ``HABCGA.step``: the order of the phases (employed, onlooker, the stagnation update,
then scout) and the lineage stagnation counters, seen through spy phases passed to the constructor.

The counting rule: every path's ``reference`` is its objective at the start of the generation; a child
continues its parent's lineage (counter and reference); after the onlooker phase a path whose objective is
strictly below its lineage's reference gets counter 0, every other one counter + 1; the scout then restarts
the paths above ``stag_max`` with counter 0."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig
from habc_gym.individual import Individual
from habc_gym.phases import PhaseContext
from habc_gym.phases.base import Phase
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem

CONFIG = PlannerConfig(pop_size=8, rrt_iterations=1500, stag_max=3)
Script = Callable[[list[Individual], PhaseContext], list[Individual]]


class Spy(Phase):
    """A phase that logs what it receives (name, counters, references, objectives, the context) and
    applies ``script`` (default: hand the population on unchanged); it charges one evaluation."""

    def __init__(self, name: str, log: list[dict], script: Script | None = None) -> None:
        self.label, self.log, self.script = name, log, script

    def __call__(self, pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        self.log.append({"phase": self.label, "ctx": ctx, "ids": [id(ind) for ind in pop],
                         "stagnation": [ind.stagnation for ind in pop],
                         "reference": [ind.reference for ind in pop], "objective": [ind.objective for ind in pop]})
        ctx.evaluations += 1
        return list(pop) if self.script is None else self.script(pop, ctx)


def spied(problem: Problem, log: list[dict], employed: Script | None = None, onlooker: Script | None = None,
          scout: Phase | None = None, config: PlannerConfig = CONFIG) -> HABCGA:
    return HABCGA(problem, config, Budget(generations=50), seed=0, employed=Spy("employed", log, employed),
                  onlooker=Spy("onlooker", log, onlooker), scout=scout or Spy("scout", log))


def child(problem: Problem, geometry: Individual, parent: Individual) -> Individual:
    """A new individual with ``geometry``'s path, continuing ``parent``'s lineage."""
    return Individual.build(problem, np.array(geometry.points)).inherit(parent)


def test_phases_run_employed_onlooker_scout_on_one_context_with_the_update_before_the_scout(gap_problem) -> None:
    log: list[dict] = []
    planner = spied(gap_problem, log)
    planner.initialise()
    start_evals = planner.evaluations
    for g in range(3):
        before = len(log)
        planner.step()
        entries = log[before:]
        assert [e["phase"] for e in entries] == ["employed", "onlooker", "scout"]
        assert entries[0]["ctx"] is entries[1]["ctx"] is entries[2]["ctx"]
        # nothing improves: the employed and onlooker phases see last generation's counters, the scout
        # the counters already raised by this generation's update
        assert entries[0]["stagnation"] == entries[1]["stagnation"] == [g] * CONFIG.pop_size
        assert entries[2]["stagnation"] == [g + 1] * CONFIG.pop_size
        # every reference is the path's objective at the start of the generation
        assert entries[0]["reference"] == entries[0]["objective"]
    assert planner.generation == 3 and planner.evaluations == start_evals + 3 * 3  # the context's charges count


def test_lineage_counters_reset_on_strict_improvement_and_grow_otherwise(gap_problem) -> None:
    log: list[dict] = []
    prob = gap_problem
    slots: dict[str, int] = {}
    geometry: dict[str, Individual] = {}

    def employed(pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        out = list(pop)
        best, worst = pop[slots["best"]], pop[slots["worst"]]
        out[slots["worst"]] = child(prob, best, worst)  # improves on its parent's lineage
        out[slots["best"]] = child(prob, worst, best)  # worse than its parent
        out[slots["same"]] = child(prob, pop[slots["same"]], pop[slots["same"]])  # equal: no strict improvement
        out[slots["adopted"]] = child(prob, worst, pop[slots["parent"]])  # continues another slot's lineage
        return out

    def onlooker(pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        out = list(pop)
        out[slots["late"]] = child(prob, geometry["best"], pop[slots["late"]])  # improved in the onlooker phase
        # the employed phase's improvement is undone: judged against the start of the generation, not
        # against the employed phase's output, it is no improvement
        out[slots["worst"]] = child(prob, geometry["worst"], pop[slots["worst"]])
        return out

    planner = spied(prob, log, employed, onlooker)
    planner.initialise()
    pop = planner.population
    order = sorted(range(len(pop)), key=lambda i: pop[i].objective)
    assert pop[order[0]].objective < pop[order[1]].objective < pop[order[-2]].objective < pop[order[-1]].objective
    slots.update(best=order[0], worst=order[-1], same=order[1], adopted=order[2], parent=order[3],
                 late=order[4], untouched=order[5])
    counters = [5, 2, 7, 1, 3, 0, 4, 6]
    for ind, s in zip(pop, counters, strict=True):
        ind.stagnation = s
    geometry.update(best=pop[order[0]], worst=pop[order[-1]])
    start = {name: (pop[i].stagnation, pop[i].objective) for name, i in slots.items()}
    planner.step()
    after = planner.population
    assert after[slots["worst"]].stagnation == start["worst"][0] + 1
    assert after[slots["worst"]].reference == start["worst"][1]
    assert after[slots["best"]].stagnation == start["best"][0] + 1
    assert after[slots["same"]].stagnation == start["same"][0] + 1
    assert after[slots["adopted"]].stagnation == start["parent"][0] + 1 != start["adopted"][0] + 1
    assert after[slots["adopted"]].reference == start["parent"][1]
    assert after[slots["late"]].stagnation == 0 and after[slots["late"]].reference == start["late"][1]
    assert after[slots["untouched"]].stagnation == start["untouched"][0] + 1
    assert log[-1]["phase"] == "scout"
    assert log[-1]["stagnation"] == [ind.stagnation for ind in after]  # the scout saw the updated counters
    # the next generation starts every lineage again from the paths' own objectives
    planner.employed.script = planner.onlooker.script = None
    planner.step()
    first = [e for e in log if e["phase"] == "employed"][-1]
    assert first["reference"] == first["objective"]


def test_a_path_improving_in_the_employed_phase_resets_its_counter(gap_problem) -> None:
    log: list[dict] = []
    prob = gap_problem

    def employed(pop: list[Individual], ctx: PhaseContext) -> list[Individual]:
        order = sorted(range(len(pop)), key=lambda i: pop[i].objective)
        out = list(pop)
        out[order[-1]] = child(prob, pop[order[0]], pop[order[-1]])
        log.append({"phase": "improved", "slot": order[-1]})
        return out

    planner = spied(prob, log, employed)
    planner.initialise()
    for ind in planner.population:
        ind.stagnation = 2
    planner.step()
    slot = next(e["slot"] for e in log if e["phase"] == "improved")
    assert [ind.stagnation for ind in planner.population] == [0 if i == slot else 3 for i in range(CONFIG.pop_size)]


@pytest.mark.parametrize("stag_max", [1, 2])
def test_the_scout_restarts_a_lineage_after_stag_max_generations_without_improvement(gap_problem,
                                                                                      stag_max: int) -> None:
    """With phases that never improve, every counter climbs 1, 2, ... until it exceeds ``stag_max``;
    the (real) scout then restarts every path with counter 0, and the climb starts again."""
    log: list[dict] = []
    planner = HABCGA(gap_problem, CONFIG.replace(stag_max=stag_max), Budget(generations=50), seed=3,
                     employed=Spy("employed", log), onlooker=Spy("onlooker", log))
    planner.initialise()
    seen = []
    for _ in range(2 * (stag_max + 1) + 1):
        before = [ind.key() for ind in planner.population]
        stats = planner.step()
        counters = {ind.stagnation for ind in planner.population}
        seen.append(counters.pop() if len(counters) == 1 else counters)
        restarted = stats.get("restart.attempts", 0)
        assert restarted in (0, CONFIG.pop_size)
        if restarted:
            assert sum(k != ind.key() for k, ind in zip(before, planner.population, strict=True)) >= 1
            assert all(ind.reference == ind.objective for ind in planner.population)
    cycle = [*range(1, stag_max + 1), 0]
    assert seen == (cycle * 3)[: len(seen)]
