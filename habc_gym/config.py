"""Planner settings: one frozen dataclass, presets from ``configs/planner/*.yml``, strict keys."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from habc_gym._checks import is_integer, is_number
from habc_gym._yaml import read_yaml
from habc_gym.errors import InputError
from habc_gym.objective import Weights

ONLOOKER_METRIC_RULES = ("worst", "literal")
RESTART_SOURCES = ("rrt", "roadmap")
INIT_FALLBACKS = ("none", "roadmap")
VARIANTS = ("HABC-GA",)
#: Preset of ``habc-gym plan`` and :func:`habc_gym.plan` when none is named: the best measured one
#: (README, Performance). ``paper`` reproduces the paper and stays the default of ``PlannerConfig()``,
#: the planner class and the Gymnasium environment.
DEFAULT_PRESET = "fast"


@dataclass(frozen=True)
class PlannerConfig:
    """Every setting of HABC-GA. Defaults are the paper's (Section 5.3, Table 2).

    Attributes:
        pop_size: population size ``p_size``.
        p_c: probability that an employed bee crosses its path (else it is copied).
        p_m: probability that a crossover child is mutated.
        stag_max: restart threshold of the scout phase (a path restarts when its counter exceeds
            it), in [1, 50]: the range the scout phase declares for control.
        weights: ``(w1, w2, w3)`` of Eq. 9.
        min_clearance: feasibility threshold on ``mindis`` (px).
        min_segment: shortest allowed segment (px); 0 is the paper's model.
        onlooker_metric: ``"worst"`` repairs each path's worst normalised metric (argmax, the
            reading SPEC.md adopts); ``"literal"`` the printed argmin.
        restart_candidates: new paths drawn per scout restart; the best replaces the path.
        restart_source: where the scout's new paths come from: ``"rrt"`` (fresh RRT* runs, the
            paper) or ``"roadmap"`` (random shortest paths on a medial-axis roadmap built once per
            problem, RRT* where it cannot join start and goal; the ``fast`` preset;
            :mod:`habc_gym.init.roadmap`).
        rrt_iterations: iteration budget of one RRT* run (the first; see rrt_max_iterations).
        rrt_max_iterations: during initialisation each failed run doubles the next run's budget,
            up to this; the scout phase keeps the level reached (None: never escalate).
        rrt_step: RRT* steering length in px (None: 4% of the larger map side).
        rrt_goal_bias: probability of sampling the goal.
        rrt_bidirectional: grow RRT* from the start and the goal at once and stop when the trees
            meet (bidirectional RRT*; the ``fast`` preset). False is the paper's RRT*.
        rrt_medial_share: share of RRT* samples drawn from the medial axis of free space
            (corridor centres, doors) instead of uniformly, in [0, 1); 0 is the paper's uniform
            sampling, the ``fast`` preset uses 0.8.
        init_attempts: RRT* runs allowed for the initial population (None: 5 x pop_size).
        init_fallback: what happens when they all fail: ``"none"`` reports "no feasible path"
            (the paper's Problem 1); ``"roadmap"`` first tries the restart roadmap, whose
            grid-chain bridges follow 1 px corridors that sampling cannot (the ``fast`` preset).
        rrt_time_cap: optional wall-clock cap per RRT* run (s); None keeps runs seed-deterministic.
        polish: refine the returned path once, at the end: centre it in the doors it passes (a
            higher ``mindis``), then relax it as an elastic band that keeps that clearance and
            shares its turns among more vertices (:mod:`habc_gym.operators.polish`; the ``fast``
            preset). False returns the search's best path as it is (the paper).
        simplify_tolerance: after the polish, drop the vertices whose removal raises ``f`` (its
            exact value, through :class:`~habc_gym.problem.Problem`) by less than this in total
            and lowers no segment's clearance below the path's ``mindis``: the nearly collinear
            ones (:mod:`habc_gym.operators.simplify`; 1e-6 in ``fast``). 0 keeps every vertex
            (the paper).
        max_vertices: return at most this many vertices (start and goal included, >= 2): drop the
            vertices that raise ``f`` the least while every segment stays feasible, until the
            path is that short or no further vertex can go (None: no limit, the default).
    """

    pop_size: int = 20
    p_c: float = 0.6
    p_m: float = 0.8
    stag_max: int = 15
    weights: Weights = field(default_factory=Weights)
    min_clearance: float = 1.0
    min_segment: float = 0.0
    onlooker_metric: str = "worst"
    restart_candidates: int = 5
    restart_source: str = "rrt"
    rrt_iterations: int = 4000
    rrt_max_iterations: int | None = 64000
    rrt_step: float | None = None
    rrt_goal_bias: float = 0.05
    rrt_bidirectional: bool = False
    rrt_medial_share: float = 0.0
    init_attempts: int | None = None
    init_fallback: str = "none"
    rrt_time_cap: float | None = None
    polish: bool = False
    simplify_tolerance: float = 0.0
    max_vertices: int | None = None

    def __post_init__(self) -> None:
        _check_int("pop_size", self.pop_size, 2, 10_000)
        _check_prob("p_c", self.p_c)
        _check_prob("p_m", self.p_m)
        _check_int("stag_max", self.stag_max, 1, 50)
        _check_num("min_clearance", self.min_clearance, low=0.0, strict=True)
        _check_num("min_segment", self.min_segment, low=0.0)
        if self.onlooker_metric not in ONLOOKER_METRIC_RULES:
            raise InputError(f"onlooker_metric={self.onlooker_metric!r}: expected one of {ONLOOKER_METRIC_RULES}")
        _check_int("restart_candidates", self.restart_candidates, 1, 1000)
        if self.restart_source not in RESTART_SOURCES:
            raise InputError(f"restart_source={self.restart_source!r}: expected one of {RESTART_SOURCES}")
        _check_int("rrt_iterations", self.rrt_iterations, 1, 1_000_000)
        if self.rrt_max_iterations is not None:
            _check_int("rrt_max_iterations", self.rrt_max_iterations, self.rrt_iterations, 1_000_000)
        if self.rrt_step is not None:
            _check_num("rrt_step", self.rrt_step, low=0.0, strict=True)
        _check_prob("rrt_goal_bias", self.rrt_goal_bias)
        if not isinstance(self.rrt_bidirectional, bool):
            raise InputError(f"rrt_bidirectional={self.rrt_bidirectional!r}: expected true or false")
        _check_num("rrt_medial_share", self.rrt_medial_share, low=0.0)
        if self.rrt_medial_share >= 1.0:
            raise InputError(f"rrt_medial_share={self.rrt_medial_share!r}: expected a number in [0, 1)")
        if self.init_attempts is not None:
            _check_int("init_attempts", self.init_attempts, 1, 10_000_000)
        if self.init_fallback not in INIT_FALLBACKS:
            raise InputError(f"init_fallback={self.init_fallback!r}: expected one of {INIT_FALLBACKS}")
        if self.rrt_time_cap is not None:
            _check_num("rrt_time_cap", self.rrt_time_cap, low=0.0, strict=True)
        if not isinstance(self.polish, bool):
            raise InputError(f"polish={self.polish!r}: expected true or false")
        _check_num("simplify_tolerance", self.simplify_tolerance, low=0.0)
        if self.max_vertices is not None:
            _check_int("max_vertices", self.max_vertices, 2, 100_000_000)
        if not isinstance(self.weights, Weights):
            raise InputError(f"weights={self.weights!r}: expected a Weights or a mapping length/safety/smoothness")

    # -- construction ---------------------------------------------------------------------------
    @classmethod
    def keys(cls) -> tuple[str, ...]:
        """The valid setting names."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_dict(cls, values: dict[str, Any], *, source: str = "config") -> PlannerConfig:
        """Build from a mapping; unknown keys and bad values raise a one-line InputError."""
        if not isinstance(values, dict):
            raise InputError(f"{source}: expected a mapping of planner settings, got {type(values).__name__}")
        unknown = sorted(set(values) - set(cls.keys()))
        if unknown:
            raise InputError(f"{source}: unknown planner setting {unknown[0]!r}; valid keys: {', '.join(cls.keys())}")
        values = dict(values)
        if "weights" in values and not isinstance(values["weights"], Weights):
            weights = values["weights"]
            if isinstance(weights, (list, tuple)) and len(weights) == 3:
                weights = dict(zip(("length", "safety", "smoothness"), weights, strict=True))
            if not isinstance(weights, dict) or set(weights) - {"length", "safety", "smoothness"}:
                raise InputError(
                    f"{source}: weights={weights!r}: expected a mapping with keys length, safety, smoothness")
            values["weights"] = Weights(**weights)
        try:
            return cls(**values)
        except TypeError as exc:  # a wrong type that the checks above did not name
            raise InputError(f"{source}: {exc}") from None

    @classmethod
    def from_yaml(cls, path: str | Path) -> PlannerConfig:
        """Load a preset file (``yaml.safe_load``; a mapping of settings)."""
        path = Path(path)
        return cls.from_dict(read_yaml(path, "planner config") or {}, source=str(path))

    def replace(self, **changes: Any) -> PlannerConfig:
        """A copy with some settings changed (validated, unknown keys rejected)."""
        merged = dataclasses.asdict(self)
        merged["weights"] = self.weights
        unknown = sorted(set(changes) - set(self.keys()))
        if unknown:
            raise InputError(f"unknown planner setting {unknown[0]!r}; valid keys: {', '.join(self.keys())}")
        merged.update(changes)
        return PlannerConfig.from_dict(merged)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form, as written into result files."""
        return dataclasses.asdict(self)


def preset(name: str) -> PlannerConfig:
    """A named preset from ``configs/planner/<name>.yml`` (``"paper"`` built in as a fallback)."""
    from habc_gym._paths import configs_dir

    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
        raise InputError(f"preset {name!r}: expected a preset name such as 'paper'")
    path = configs_dir() / "planner" / f"{name}.yml"
    if path.is_file():
        return PlannerConfig.from_yaml(path)
    if name == "paper":
        return PlannerConfig()
    available = sorted(p.stem for p in (configs_dir() / "planner").glob("*.yml"))
    raise InputError(f"preset {name!r} not found in {path.parent}: expected one of {available or ['paper']}")


def _check_int(name: str, value: Any, low: int, high: int) -> None:
    if not is_integer(value) or not low <= value <= high:
        raise InputError(f"{name}={value!r}: expected an integer in [{low}, {high}]")


def _check_prob(name: str, value: Any) -> None:
    if not is_number(value) or not 0.0 <= value <= 1.0:
        raise InputError(f"{name}={value!r}: expected a probability in [0, 1]")


def _check_num(name: str, value: Any, *, low: float, strict: bool = False) -> None:
    ok = is_number(value) and math.isfinite(value)
    ok = ok and (value > low if strict else value >= low)
    if not ok:
        raise InputError(f"{name}={value!r}: expected a finite number {'>' if strict else '>='} {low:g}")
