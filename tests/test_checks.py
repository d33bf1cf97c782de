"""The ``checks`` cost budget: every component charges, the count is deterministic and private to
a run, the budget stops the run, and bad values are one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from habc_gym.budget import SEARCH_SHARE, Budget
from habc_gym.cli import main
from habc_gym.config import PlannerConfig
from habc_gym.errors import InputError
from habc_gym.geometry import kernels
from habc_gym.geometry.model import checks_of
from habc_gym.grid.gridmap import GridMap
from habc_gym.individual import Individual
from habc_gym.init import RoadmapRestart, RRTStar
from habc_gym.operators.crossover import PathCrossover
from habc_gym.operators.metric import LengthShortcut, SafetyPush, SmoothnessCut
from habc_gym.operators.mutation import ObstacleAwareMutation
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem

REPO = Path(__file__).resolve().parents[1]
SMALL = PlannerConfig(pop_size=8, rrt_iterations=1500, stag_max=3)
#: fast-like: roadmap restarts, polish, restarts forced often
ROADMAP = SMALL.replace(restart_roadmap_share=1.0, restart_candidates=1, polish=True, stag_max=1)


def fresh(occ: np.ndarray) -> Problem:
    return Problem(GridMap(occ), (2.0, 2.0), (57.0, 57.0))


def spent(problem: Problem, work) -> np.ndarray:
    """The raw tally ``work()`` adds to the problem's geometry."""
    before = problem.geometry.snapshot()
    work()
    return problem.geometry.tally - before


# -- every component charges ------------------------------------------------------------------------
def test_rrt_star_charges_its_checks_nodes_and_iterations(random_problem: Problem) -> None:
    got = spent(random_problem, lambda: RRTStar(rrt_iterations=1500)(random_problem, np.random.default_rng(0)))
    for slot in (kernels.T_CALLS, kernels.T_STEPS, kernels.T_NODES, kernels.T_ITERS, kernels.T_RUNS):
        assert got[slot] > 0, slot


def test_roadmap_is_charged_once_to_every_source_built_or_cached(random60: np.ndarray) -> None:
    problem = fresh(random60)
    first = RoadmapRestart(fallback=RRTStar(rrt_iterations=1500))
    built = spent(problem, lambda: first.draw(problem, np.random.default_rng(0)))
    roadmap = first.roadmap(problem)
    assert roadmap.checks > 0 and (roadmap.tally > 0).sum() >= 3
    again = spent(problem, lambda: first.draw(problem, np.random.default_rng(0)))  # paid already: a draw only
    assert again[kernels.T_DRAWS] == 1 and again[kernels.T_CALLS] == 0
    other = RoadmapRestart(fallback=RRTStar(rrt_iterations=1500))  # the roadmap is cached, yet it pays
    cached = spent(problem, lambda: other.draw(problem, np.random.default_rng(0)))
    np.testing.assert_array_equal(built, cached)
    np.testing.assert_array_equal(built - again, roadmap.tally)


@pytest.fixture(scope="module")
def population(random_problem: Problem) -> list[Individual]:
    rng = np.random.default_rng(1)
    rrt = RRTStar(rrt_iterations=1500)
    return [Individual.build(random_problem, rrt(random_problem, rng)) for _ in range(4)]


def test_crossover_mutation_and_onlooker_moves_charge(random_problem: Problem, population: list[Individual]) -> None:
    rng = np.random.default_rng(2)
    a, b = population[0], population[1]
    moves = {
        "crossover": lambda: PathCrossover()(random_problem, a, b, rng),
        "mutation": lambda: ObstacleAwareMutation()(random_problem, a, rng),
        "shortcut": lambda: LengthShortcut()(random_problem, a, rng),
        "safety": lambda: SafetyPush()(random_problem, a, rng),
        "smoothness": lambda: SmoothnessCut()(random_problem, a, rng),
    }
    for name, move in moves.items():
        got = spent(random_problem, move)
        assert got[kernels.T_CALLS] > 0 and checks_of(got) > 0, name


class Spy:
    """A phase wrapper recording the tally each call adds and the call's operator stats."""

    def __init__(self, phase, problem: Problem) -> None:
        self.phase, self.problem, self.params, self.calls = phase, problem, phase.params, []

    def __call__(self, pop, ctx):
        before = dict(ctx.stats)
        used = self.problem.geometry.snapshot()
        out = self.phase(pop, ctx)
        stats = {k: v - before.get(k, 0) for k, v in ctx.stats.items()}
        self.calls.append((checks_of(self.problem.geometry.tally - used), stats))
        return out


def test_every_phase_restart_and_the_polish_charge(random60: np.ndarray) -> None:
    problem = fresh(random60)
    planner = HABCGA(problem, ROADMAP, Budget(generations=6), seed=4)
    planner.initialise()
    assert planner.checks > 0 and planner.history[0]["checks"] == planner.checks
    spies = {}
    for key in ("employed", "onlooker", "scout"):
        spies[key] = Spy(getattr(planner, key), problem)
        setattr(planner, key, spies[key])
    while planner.has_next():
        planner.step()
    assert all(c > 0 for c, _ in spies["employed"].calls + spies["onlooker"].calls)
    restarts = [c for c, s in spies["scout"].calls if s.get("restart.attempts", 0) > 0]
    assert restarts and all(c > 0 for c in restarts)
    checks = [h["checks"] for h in planner.history]
    assert all(b > a for a, b in zip(checks, checks[1:], strict=False))
    result = planner.result()
    assert result.polish is not None and result.polish["checks"] > 0
    assert result.checks == planner.checks + result.polish["checks"]


# -- determinism and privacy ------------------------------------------------------------------------
def fingerprint(result) -> dict:
    return {"path": np.asarray(result.path).tolist(), "objective": result.objective, "checks": result.checks,
            "history": [(h["objective"], h["checks"]) for h in result.history], "generations": result.generations}


def test_same_seed_same_checks_budget_is_bit_identical_and_private(random60: np.ndarray) -> None:
    budget = Budget(checks=400_000)
    shared = fresh(random60)
    a = fingerprint(HABCGA(shared, ROADMAP, budget, seed=7).run())
    b = fingerprint(HABCGA(shared, ROADMAP, budget, seed=7).run())  # roadmap cached now, tally not zero
    c = fingerprint(HABCGA(fresh(random60), ROADMAP, budget, seed=7).run())
    assert a == b == c
    assert a["generations"] > 1


def test_two_planners_stepping_in_turn_on_one_problem_do_not_see_each_other(random60: np.ndarray) -> None:
    alone = [HABCGA(fresh(random60), ROADMAP, Budget(generations=4), seed=s).run() for s in (1, 2)]
    shared = fresh(random60)
    both = [HABCGA(shared, ROADMAP, Budget(generations=4), seed=s) for s in (1, 2)]
    for _ in range(4):
        for planner in both:
            planner.step()
    for lone, planner in zip(alone, both, strict=True):
        assert fingerprint(lone) == fingerprint(planner.result())


SCRIPT = """
import json, sys
import numpy as np
from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig
from habc_gym.grid.gridmap import GridMap
from habc_gym.planner import HABCGA
from habc_gym.problem import Problem

problem = Problem(GridMap(np.load(sys.argv[1])), (2.0, 2.0), (57.0, 57.0))
config = PlannerConfig(pop_size=8, rrt_iterations=1500, restart_roadmap_share=1.0, restart_candidates=1,
                       polish=True, stag_max=1)
r = HABCGA(problem, config, Budget(checks=300000), seed=5).run()
print(json.dumps({"path": np.asarray(r.path).tolist(), "objective": r.objective, "checks": r.checks,
                  "history": [[h["objective"], h["checks"]] for h in r.history], "generations": r.generations}))
"""


def test_checks_budget_is_bit_identical_across_processes(random60: np.ndarray, tmp_path: Path) -> None:
    path = tmp_path / "occ.npy"
    np.save(path, random60)
    outs = [subprocess.run([sys.executable, "-c", SCRIPT, str(path)], capture_output=True, text=True, check=True,
                           cwd=REPO).stdout for _ in range(2)]
    assert outs[0] == outs[1]
    got = json.loads(outs[0])
    here = HABCGA(fresh(random60), ROADMAP, Budget(checks=300_000), seed=5).run()
    assert got["checks"] == here.checks and got["objective"] == here.objective


# -- the budget -------------------------------------------------------------------------------------
@pytest.fixture
def gap_map(tmp_path: Path) -> Path:
    occ = np.zeros((60, 60), dtype=bool)
    occ[:, 30] = True
    occ[26:34, 30] = False
    path = tmp_path / "gap.npy"
    np.save(path, occ)
    return path


@pytest.mark.parametrize("amount", [300_000, 600_000])
def test_checks_budget_stops_the_run_once_spent(random60: np.ndarray, amount: int) -> None:
    """With the polish on, the search stops at its share of the checks and the polish spends the
    rest: the whole run stays within the budget plus one generation's cost."""
    planner = HABCGA(fresh(random60), ROADMAP, Budget(checks=amount), seed=3)
    result = planner.run()
    checks = [h["checks"] for h in result.history]
    assert checks[-1] >= SEARCH_SHARE * amount > checks[-2]
    assert result.budget == {"checks": amount}
    assert result.to_dict()["checks"] == result.checks >= checks[-1]
    assert result.checks <= amount + int(np.diff(checks).max())


def test_epsilon_follows_the_fraction_of_checks_used() -> None:
    budget = Budget(checks=1000)
    assert budget.fraction(99, 99, 99.0, 250) == 0.25
    assert not budget.spent(99, 99, 99.0, 999) and budget.spent(0, 0, 0.0, 1000)
    assert budget.kind == "checks" and budget.deterministic and budget.to_dict() == {"checks": 1000}


@pytest.mark.parametrize("bad", [0, -5, 1.5, "x", True, None])
def test_bad_checks_budget_is_one_line_error(bad: object) -> None:
    if bad is None:
        with pytest.raises(InputError, match="exactly one of"):
            Budget(generations=3, checks=10)
        return
    with pytest.raises(InputError, match=r"checks=.*expected an integer >= 1"):
        Budget(checks=bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("value", ["0", "x", "-3", "1e6"])
def test_cli_bad_checks_is_one_line_exit_2(value: str, gap_map: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", str(gap_map), "--start", "5", "5", "--goal", "55", "50", "--checks", value]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "--checks" in err and value in err, err


def test_cli_and_plan_report_checks(gap_map: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r.json"
    assert main(["plan", str(gap_map), "--start", "5", "5", "--goal", "55", "50", "--checks", "200000",
                 "--set", "pop_size=6", "--set", "rrt_iterations=1500", "--out", str(out), "--quiet"]) == 0
    record = json.loads(out.read_text())
    assert record["budget"] == {"checks": 200000} and record["checks"] >= SEARCH_SHARE * 200000
    assert all("checks" in h for h in record["history"])
    import habc_gym

    again = habc_gym.plan(str(gap_map), (5, 5), (55, 50), checks=200000, pop_size=6, rrt_iterations=1500)
    assert again.checks == record["checks"] and again.objective == record["objective"]


def test_env_budget_checks_ends_the_episode_and_reports_checks(random60: np.ndarray) -> None:
    from habc_gym.envs.habcga_env import HABCGAEnv

    target = {"map": random60, "start": (2.0, 2.0), "goal": (57.0, 57.0), "name": "r60"}
    env = HABCGAEnv(instances=[target], budget={"checks": 300_000}, controller="preset",
                    config={"pop_size": 8, "rrt_iterations": 1500})
    _, info = env.reset(seed=2)
    seen = [info["checks"]]
    done = False
    while not done:
        obs, _, done, _, info = env.step(env.action_space.sample())
        seen.append(info["checks"])
        assert obs[0] == pytest.approx(min(1.0, info["checks"] / 300_000), abs=1e-6)
    assert seen[-1] >= 300_000 > seen[-2] and len(seen) > 2
    with pytest.raises(InputError, match="budget: unknown key 'check'"):
        HABCGAEnv(instances=[target], budget={"check": 10})
    with pytest.raises(InputError, match="checks=0"):
        HABCGAEnv(instances=[target], budget={"checks": 0})


def test_experiment_config_and_a_peer_honour_checks(random_problem: Problem) -> None:
    from habc_gym.algorithms import run_algorithm
    from habc_gym.experiments.config import _budget

    assert _budget("x.yml", {"checks": 5000}) == Budget(checks=5000)
    with pytest.raises(InputError, match="x.yml: budget checks=-1"):
        _budget("x.yml", {"checks": -1})
    init = run_algorithm("PSO-SA", random_problem, Budget(generations=1), seed=0).history[0]["checks"]
    assert init > 0
    result = run_algorithm("PSO-SA", random_problem, Budget(checks=3 * init), seed=0)
    checks = [h["checks"] for h in result.history]
    assert checks[0] == init and result.checks >= 3 * init > checks[-2] and len(checks) > 2
