"""Every algorithm the experiments can run, behind one call: a name, a Problem, a Budget, a seed.

Names:
    ``HABC-GA``                    the paper's algorithm and settings (preset ``paper``);
    ``HABC-GA:PRESET``             HABC-GA under a named preset (``HABC-GA:fast``);
    ``HABC-GA+static:PC,PM,STAG``  HABC-GA with fixed ``p_c``, ``p_m``, ``stag_max``;
    ``HABC-GA+policy:PATH.zip``    HABC-GA driven by a trained controller (``learned``: the shipped
                                   one), one decision per generation;
    and every name added with :func:`register` (ablations, peers, RRT*, OMPL).

Each returns a :class:`~habc_gym.result.PlanResult` whose objective, metrics and feasibility are
scored by the one objective of :class:`~habc_gym.problem.Problem`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig, preset
from habc_gym.errors import InputError
from habc_gym.problem import Problem
from habc_gym.result import PlanResult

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


# -- HABC-GA and its controllers ------------------------------------------------------------------
def run_habcga(problem: Problem, budget: Budget, seed: int | None, config: PlannerConfig, **phases) -> PlanResult:
    """HABC-GA with ``config`` on ``problem`` (its weights and clearance are the problem's);
    ``phases`` replace the employed, onlooker or scout phase (the ablations)."""
    from habc_gym.planner import HABCGA

    return HABCGA(problem, config, budget, seed=seed, **phases).run()


def _preset_runner(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
    return run_habcga(problem, budget, seed, preset(arg))


def _static_runner(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
    parts = arg.split(",")
    try:
        p_c, p_m, stag_max = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3:
            raise ValueError
    except (ValueError, IndexError):
        raise InputError(f"algorithm 'HABC-GA+static:{arg}': expected HABC-GA+static:P_C,P_M,STAG_MAX "
                         "such as HABC-GA+static:0.6,0.8,15") from None
    return run_habcga(problem, budget, seed, preset("paper").replace(p_c=p_c, p_m=p_m, stag_max=stag_max))


def _policy_runner(problem: Problem, budget: Budget, seed: int | None, arg: str) -> PlanResult:
    from habc_gym.envs.rollout import plan_with_policy, require_generation_budget
    from habc_gym.rl import resolve_policy

    require_generation_budget(budget, arg)
    controller, label = resolve_policy(arg)
    cfg = preset("paper").replace(weights=problem.weights, min_clearance=problem.min_clearance,
                                  min_segment=problem.min_segment)
    return plan_with_policy(controller, problem.grid, problem.start, problem.goal, cfg, budget, seed, label=label)


register("HABC-GA", _preset_runner, "HABC-GA with the paper's settings, or under a named preset: HABC-GA:fast",
         argument="optional", default="paper")
register("HABC-GA+static", _static_runner, "HABC-GA with fixed p_c, p_m, stag_max: HABC-GA+static:0.6,0.8,15",
         argument="required")
register("HABC-GA+policy", _policy_runner,
         "HABC-GA under a trained controller: HABC-GA+policy:learned or HABC-GA+policy:PATH.zip", argument="required")
