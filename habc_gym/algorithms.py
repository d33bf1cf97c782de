"""Every algorithm the experiments can run, behind one call: a name, a Problem, a Budget, a seed.

Names:
    ``HABC-GA``                    the paper's algorithm and settings (preset ``paper``);
    ``HABC-GA:PRESET``             HABC-GA under a named preset (``HABC-GA:fast``);
    ``HABC-GA+static:PC,PM,STAG``  HABC-GA with fixed ``p_c``, ``p_m``, ``stag_max``;
    ``HABC-GA+policy:PATH.zip``    HABC-GA driven by a trained policy (``learned``: the shipped
                                   one), one decision per generation, under the preset it was
                                   trained with (its card);
    ``HABC-GA+random[:SET[:PRESET]]``  HABC-GA under uniform random actions, one per generation,
                                   from a generator seeded with the run's seed (``SET``: the action
                                   set, ``basic`` by default, ``extended`` or ``full``; ``PRESET``:
                                   the other settings, ``paper`` by default);
    and every name added with :func:`register` (ablations, peers, RRT*, OMPL).

Each returns a :class:`~habc_gym.result.PlanResult` whose objective, metrics and feasibility are
scored by the one objective of :class:`~habc_gym.problem.Problem`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig
from habc_gym.defaults import run_settings
from habc_gym.errors import InputError
from habc_gym.problem import Problem
from habc_gym.result import PlanResult

if TYPE_CHECKING:
    from habc_gym.phases.base import Phase

#: ``(problem, budget, seed, argument) -> PlanResult``; ``argument`` is the text after the ``:``
#: of a parametrised name ("" for a plain one).
Runner = Callable[[Problem, Budget, "int | None", str], PlanResult]


@dataclass(frozen=True)
class Algorithm:
    """A registered algorithm: its name, how it runs, a one-line description.

    ``argument`` says what may follow a colon: ``"none"``, ``"optional"`` (``HABC-GA`` or
    ``HABC-GA:fast``; the runner gets ``default`` when none is given) or ``"required"``."""

    name: str
    run: Runner
    doc: str
    argument: str = "none"
    default: str = ""


_REGISTRY: dict[str, Algorithm] = {}


def register(name: str, run: Runner, doc: str, *, argument: str = "none", default: str = "") -> None:
    """Add an algorithm under ``name`` (see :class:`Algorithm` for ``argument``)."""
    if name in _REGISTRY:
        raise ValueError(f"algorithm {name!r} is registered twice")
    if ":" in name or argument not in ("none", "optional", "required"):
        raise ValueError(f"algorithm {name!r}: bad name or argument kind {argument!r}")
    _REGISTRY[name] = Algorithm(name, run, doc, argument, default)


def algorithm_names() -> tuple[str, ...]:
    """The registered names, ``[:ARG]`` or ``:ARG`` marking those that take an argument."""
    tail = {"none": "", "optional": "[:ARG]", "required": ":ARG"}
    return tuple(a.name + tail[a.argument] for a in _REGISTRY.values())


def lookup(name: str) -> tuple[Algorithm, str]:
    """The algorithm a name denotes and its argument; a one-line InputError for an unknown name."""
    if not isinstance(name, str):
        raise InputError(f"algorithm {name!r}: expected a name such as 'HABC-GA'")
    head, sep, arg = name.partition(":")
    algo = _REGISTRY.get(head)
    if algo is not None:
        if not sep and algo.argument != "required":
            return algo, algo.default
        if sep and arg and algo.argument != "none":
            return algo, arg
    raise InputError(f"algorithm {name!r}: expected one of {', '.join(algorithm_names())}")


def run_algorithm(name: str, problem: Problem, budget: Budget, seed: int | None = 0) -> PlanResult:
    """Run one algorithm once; the result's ``algorithm`` is ``name``."""
    algo, arg = lookup(name)
    result = algo.run(problem, budget, seed, arg)
    result.algorithm = name
    return result


# -- HABC-GA and its policies ------------------------------------------------------------------
def run_habcga(problem: Problem, budget: Budget, seed: int | None, config: PlannerConfig, **phases) -> PlanResult:
    """HABC-GA with ``config`` on ``problem`` (its weights and clearance are the problem's);
    ``phases`` replace the employed, onlooker or scout phase (the ablations)."""
    from habc_gym.planner import HABCGA

    return HABCGA(problem, config, budget, seed=seed, **phases).run()


def _settings(preset: str = "", policy: str = "paper") -> PlannerConfig:
    """The settings of a registry run: the named preset, else the registry's default
    (:func:`habc_gym.defaults.run_settings`, entry ``"algorithm"``)."""
    return run_settings("algorithm", preset=preset or None, policy=policy).config


def _preset_runner(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
    return run_habcga(problem, budget, seed, _settings(arg))


def _static_runner(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
    parts = arg.split(",")
    try:
        p_c, p_m, stag_max = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3:
            raise ValueError
    except (ValueError, IndexError):
        raise InputError(f"algorithm 'HABC-GA+static:{arg}': expected HABC-GA+static:P_C,P_M,STAG_MAX "
                         "such as HABC-GA+static:0.6,0.8,15") from None
    return run_habcga(problem, budget, seed, _settings().replace(p_c=p_c, p_m=p_m, stag_max=stag_max))


def _policy_runner(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
    """A trained policy under the settings it was trained with (its card's preset; the
    registry's default for a model without a card)."""
    from habc_gym.envs.policy import resolve_policy
    from habc_gym.envs.rollout import plan_with_policy

    model, label = resolve_policy(arg)
    cfg = _settings(policy=arg).replace(weights=problem.weights, min_clearance=problem.min_clearance,
                                        min_segment=problem.min_segment)
    return plan_with_policy(model, problem.grid, problem.start, problem.goal, cfg, budget, seed, label=label)


def _random_runner(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
    """Uniform random actions in [-1, 1] each generation (``RandomPolicy``), its generator seeded
    with the run's seed: the random baseline of the RL evaluation, paired with the others by seed.
    ``arg`` is ``SET`` or ``SET:PRESET`` (the action set, and the preset of the knobs it does not
    set; default ``paper``)."""
    from habc_gym.envs.control import ACTION_SETS, RandomPolicy
    from habc_gym.envs.rollout import plan_with_policy

    action_set, _, base = arg.partition(":")
    if action_set not in ACTION_SETS:
        raise InputError(f"algorithm 'HABC-GA+random:{arg}': expected an action set, one of {', '.join(ACTION_SETS)}"
                         ", optionally with a preset (HABC-GA+random:full:tuned)")
    policy = RandomPolicy(seed=seed, source=action_set)
    cfg = _settings(base).replace(weights=problem.weights, min_clearance=problem.min_clearance,
                                  min_segment=problem.min_segment)
    return plan_with_policy(policy, problem.grid, problem.start, problem.goal, cfg, budget, seed, label="random")


register("HABC-GA", _preset_runner, "HABC-GA with the paper's settings, or under a named preset: HABC-GA:fast",
         argument="optional")
register("HABC-GA+static", _static_runner, "HABC-GA with fixed p_c, p_m, stag_max: HABC-GA+static:0.6,0.8,15",
         argument="required")
register("HABC-GA+policy", _policy_runner,
         "HABC-GA under a trained policy: HABC-GA+policy:learned or HABC-GA+policy:PATH.zip", argument="required")
register("HABC-GA+random", _random_runner, "HABC-GA under uniform random actions each generation, seeded by the "
         "run's seed (the RL evaluation's baseline); :extended or :full for a larger action set, "
         ":full:tuned for another preset",
         argument="optional", default="basic")


# -- ablations (habc_gym/phases/ablations.py) -----------------------------------------------------
def ablation_phases(name: str, config: PlannerConfig) -> dict[str, Phase]:
    """The ``employed=`` / ``onlooker=`` / ``scout=`` argument of :class:`~habc_gym.planner.HABCGA`
    that makes ablation ``name`` (a key of :data:`habc_gym.phases.ablations.ABLATIONS`) under
    ``config``: the wiring of the phases, which read no configuration themselves.

    Raises:
        KeyError: not an ablation's name.
    """
    from habc_gym.init import RRTStar
    from habc_gym.phases.ablations import (
        ABCNeighbourEmployed,
        RandomMutationOnlooker,
        RandomRestartScout,
        StandardGAEmployed,
    )

    if name == "HABC-GA_NG":
        return {"employed": ABCNeighbourEmployed()}
    if name == "HABC-GA_WO":
        return {"employed": StandardGAEmployed()}
    if name == "HABC-GA_NB":
        return {"onlooker": RandomMutationOnlooker()}
    if name == "HABC-GA_ND":
        return {"scout": RandomRestartScout(RRTStar(rrt_step=config.rrt_step))}
    raise KeyError(name)


def _ablation(name: str) -> Runner:
    def run(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
        config = _settings(arg)
        return run_habcga(problem, budget, seed, config, **ablation_phases(name, config))

    return run


_ABLATION_DOCS = {
    "HABC-GA_NG": "HABC-GA, employed phase = the original ABC neighbour search (Section 5.4)",
    "HABC-GA_WO": "HABC-GA, employed phase = a standard GA: one-point crossover, random mutation, tournament (5.4)",
    "HABC-GA_NB": "HABC-GA, onlooker phase = a random mutation (Section 5.5)",
    "HABC-GA_ND": "HABC-GA, scout phase = stagnant paths replaced by random paths (Section 5.6)",
}
for _name, _doc in _ABLATION_DOCS.items():
    register(_name, _ablation(_name), _doc + "; :PRESET as for HABC-GA", argument="optional")


# -- peers (habc_gym/baselines/) ------------------------------------------------------------------
def _peer(module: str, cls: str) -> Runner:
    def run(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
        import importlib

        return getattr(importlib.import_module(f"habc_gym.baselines.{module}"), cls)().run(problem, budget, seed)

    return run


register("PSO-MFB", _peer("pso_mfb", "PSOMFB"), "PSO hybridised with a modified-frequency bat algorithm "
         "(re-implemented from Ajeil et al. 2020)")
register("PSO-SA", _peer("pso_sa", "PSOSA"),
         "PSO with Metropolis acceptance and cooling (re-implemented from Lin et al.)")
register("IAACO", _peer("iaaco", "IAACO"), "grid ant colony with angle guidance and adaptive evaporation "
         "(re-implemented from its published description)")
register("IMOABC", _peer("imoabc", "IMOABC"), "multi-objective ABC with a Pareto archive; reports the lowest "
         "weighted f (re-implemented from Cui et al.)")
register("SPSFA", _peer("spsfa", "SPSFA"), "a shuffled frog-leaping STAND-IN for SPSFA (ref. [37] not identifiable)")
register("RRT*", _peer("rrt_anytime", "AnytimeRRTStar"), "the initialiser alone as an anytime planner: the tree "
         "keeps growing and rewiring until the budget ends")


def _ompl(planner: str) -> Runner:
    def run(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
        from habc_gym.baselines.ompl_peer import OMPLPlanner

        return OMPLPlanner(planner).run(problem, budget, seed)

    return run


for _planner in ("RRTstar", "InformedRRTstar", "BITstar", "PRMstar"):
    register(f"OMPL-{_planner}", _ompl(_planner), f"OMPL's {_planner} (optional extra: pip install -e \".[ompl]\"), "
             "length-plus-clearance objective, simplified, scored with our objective")
