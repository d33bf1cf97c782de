"""Planner settings: one frozen dataclass derived from the components' declared knobs, presets
from ``configs/planner/*.yml`` as deltas from the paper's settings, strict keys.

Every knob is declared once, as a :class:`~habc_gym.params.Param` in the ``params`` of the
component that reads it (:data:`OWNERS`; the planner's own settings are :data:`PLANNER_PARAMS`).
:class:`PlannerConfig` has one field per declared knob, in the order of :data:`OWNERS`, with the
declared default (the paper's value) and the declared validation. A knob added to a component's
``params`` is at once a config key, settable from a preset, ``--set`` or ``plan(**settings)``,
recorded in a result's ``settings``, and, when marked ``per_generation``, part of ``HABCGA.per_generation`` and
of the environment's extended action set.
"""

from __future__ import annotations

import dataclasses
import difflib
from pathlib import Path
from typing import Any

from habc_gym._yaml import read_yaml
from habc_gym.errors import InputError
from habc_gym.init.corridor import CorridorSource
from habc_gym.init.roadmap import RoadmapRestart
from habc_gym.init.rrt_star import RRTStar
from habc_gym.objective import Weights
from habc_gym.operators.metric import SafetyPush, SmoothnessCut
from habc_gym.operators.mutation import ObstacleAwareMutation
from habc_gym.operators.polish import BandPolish
from habc_gym.params import Param, plain
from habc_gym.phases import DualRestartScout, GeneticEmployed, ObjectiveGuidedOnlooker
from habc_gym.problem import MIN_CLEARANCE

__all__ = ["OWNERS", "PLANNER_PARAMS", "PER_GENERATION", "PlannerConfig", "check_keys", "declared", "owner_of",
           "preset"]

PLANNER_PARAMS: tuple[Param, ...] = (
    Param("pop_size", 2, 10_000, 20, integer=True, doc="population size p_size"),
    Param("weights", default=Weights(), kind="weights", doc="(w1, w2, w3) of Eq. 9: length, safety, smoothness"),
    Param("min_clearance", 0.0, default=MIN_CLEARANCE, open_low=True, doc="feasibility threshold on mindis (px)"),
    Param("min_segment", 0.0, default=0.0, doc="shortest allowed segment (px); 0 is the paper's model"),
    Param("rrt_max_iterations", 1, 1_000_000, 64000, integer=True, optional=True, at_least="rrt_iterations",
          doc="each failed initial RRT* run doubles the next run's budget up to this; the scout keeps the "
              "level reached (null: never escalate)"),
    Param("init_attempts", 1, 10_000_000, None, integer=True, optional=True,
          doc="RRT* runs allowed for the initial population (null: 5 x pop_size)"),
    Param("init_fallback", default="none", choices=("none", "roadmap"),
          doc="when every initial RRT* run fails: report no feasible path (the paper) or try the roadmap first"),
    Param("init_coarse", default=False, kind="bool",
          doc="under a seconds budget too short for RRT*'s per-problem arrays (a large map), start the initial "
              "population from paths on a coarsened grid (habc_gym.init.coarse; false: the paper)"),
    Param("polish", default=False, kind="bool",
          doc="refine the returned path once at the end (habc_gym.operators.polish; false: the paper)"),
    Param("simplify_tolerance", 0.0, default=0.0,
          doc="after the polish, drop the vertices whose removal raises f by less than this in total and keeps "
              "mindis (habc_gym.operators.simplify; 0 keeps every vertex: the paper)"),
    Param("vertex_density", 0.0, default=None, open_low=True, optional=True,
          doc="after the polish, keep at most about this many vertices per px of path length, dropping first those "
              "that cost the least f (habc_gym.operators.simplify.thin; null: every vertex the polish leaves, "
              "the paper)"),
    Param("vertex_max_rise", 0.0, default=1e-3,
          doc="the most the vertex density may raise f, as a share of it: where reaching the density would cost "
              "more, the path keeps more vertices (a corner's turn shared among many; 1 px passages)"),
    Param("max_vertices", 2, 100_000_000, None, integer=True, optional=True,
          doc="return at most this many vertices where feasible shortcuts allow (null: no limit)"),
)
"""The planner's own knobs: population, objective, feasibility, initialisation, assembly."""

OWNERS: dict[str, Any] = {
    "planner": PLANNER_PARAMS,
    "employed": GeneticEmployed,
    "mutation": ObstacleAwareMutation,
    "onlooker": ObjectiveGuidedOnlooker,
    "safety_push": SafetyPush,
    "smoothness_cut": SmoothnessCut,
    "scout": DualRestartScout,
    "rrt": RRTStar,
    "roadmap": RoadmapRestart,
    "corridor": CorridorSource,
    "polish": BandPolish,
}
"""Every declaring component by short name (the planner's own knobs as a tuple), in key order."""


class _Settings:
    """Methods of :class:`PlannerConfig` (its fields come from the declarations)."""

    def __post_init__(self) -> None:
        for p in _BY_NAME.values():
            object.__setattr__(self, p.name, p.validate(getattr(self, p.name)))
        for p in _BY_NAME.values():
            value = getattr(self, p.name)
            if p.at_least and value is not None and value < getattr(self, p.at_least):
                raise InputError(f"{p.name}={value!r}: expected {p.expected()}, at least "
                                 f"{p.at_least} ({getattr(self, p.at_least)!r})")

    # -- construction ---------------------------------------------------------------------------
    @classmethod
    def declared(cls) -> tuple[Param, ...]:
        """The declaration of every key, in key order (:func:`declared`)."""
        return declared()

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        """The valid setting names."""
        return tuple(_BY_NAME)

    @classmethod
    def from_dict(cls, values: dict[str, Any], *, source: str | None = None,
                  base: PlannerConfig | None = None) -> PlannerConfig:
        """Build from a mapping of changes to ``base`` (default: the paper's settings); unknown keys
        and bad values raise a one-line InputError (prefixed with ``source`` when given)."""
        where = f"{source}: " if source else ""
        if not isinstance(values, dict):
            raise InputError(f"{where or 'config: '}expected a mapping of planner settings, got "
                             f"{type(values).__name__}")
        check_keys(values, source=source)
        merged = base.values() if base is not None else {}
        merged.update(values)
        try:
            return PlannerConfig(**merged)
        except InputError as exc:
            if not where:
                raise
            raise InputError(f"{where}{exc}") from None

    @classmethod
    def from_yaml(cls, path: str | Path, *, base: PlannerConfig | None = None) -> PlannerConfig:
        """Load a settings file (``yaml.safe_load``): a mapping of changes to ``base`` (default the
        paper's), or to the preset its own ``base:`` key names (``base: fast``), which wins."""
        path = Path(path)
        return _load(path, base, ())

    def replace(self, **changes: Any) -> PlannerConfig:
        """A copy with some settings changed (validated, unknown keys rejected)."""
        return PlannerConfig.from_dict(changes, base=self)  # type: ignore[arg-type]

    def values(self) -> dict[str, Any]:
        """``{key: value}`` in key order (Weights and tuples as they are)."""
        return {name: getattr(self, name) for name in _BY_NAME}

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (mappings, lists), as written into result files; ``from_dict`` reads it back."""
        return {name: plain(value) for name, value in self.values().items()}

    def delta(self, base: PlannerConfig | None = None) -> dict[str, Any]:
        """The settings that differ from ``base`` (default: the paper's), as plain data: what a
        preset file holds."""
        ref = (base or PlannerConfig()).values()
        return {name: plain(value) for name, value in self.values().items() if value != ref[name]}


def _collect() -> tuple[tuple[str, Param], ...]:
    out: list[tuple[str, Param]] = []
    seen: dict[str, str] = {}
    for owner, holder in OWNERS.items():
        for p in holder if isinstance(holder, tuple) else holder.params:
            if p.name in seen or hasattr(_Settings, p.name):
                raise RuntimeError(f"knob {p.name!r} of {owner}: declared twice or a PlannerConfig method")
            seen[p.name] = owner
            out.append((owner, p))
    return tuple(out)


_DECLARED = _collect()
_BY_NAME = {p.name: p for _, p in _DECLARED}
_OWNER = {p.name: owner for owner, p in _DECLARED}

PER_GENERATION: tuple[Param, ...] = tuple(p for _, p in _DECLARED if p.per_generation)
"""The knobs the default planner reads every generation (``HABCGA(problem).per_generation``), in order."""


def declared() -> tuple[Param, ...]:
    """Every declared knob, in key order."""
    return tuple(p for _, p in _DECLARED)


def owner_of(name: str) -> str:
    """The short name (a key of :data:`OWNERS`) of the component that declares ``name``."""
    return _OWNER[name]


def _annotation(p: Param) -> Any:
    kind = {"float": float, "int": int, "bool": bool, "choice": str, "floats": tuple[float, ...],
            "weights": Weights}[p.kind]
    return kind | None if p.optional else kind


def _doc() -> str:
    lines = ["Every setting of HABC-GA, one field per declared knob; defaults are the paper's",
             "(Section 5.3, Table 2) or reproduce it. Generated from the declarations (:data:`OWNERS`).",
             "", "Attributes:"]
    for owner, p in _DECLARED:
        tag = ", per generation" if p.per_generation else ""
        lines.append(f"    {p.name}: {p.doc} [{owner}; {p.expected()}; default {plain(p.default)!r}{tag}]")
    return "\n".join(lines)


PlannerConfig = dataclasses.make_dataclass(
    "PlannerConfig",
    [(p.name, _annotation(p), dataclasses.field(default=p.default)) for _, p in _DECLARED],
    bases=(_Settings,), frozen=True, namespace={"__doc__": _doc()})
PlannerConfig.__module__ = __name__


def check_keys(values: Any, *, source: str | None = None) -> None:
    """Refuse a key of ``values`` that is no planner setting: one line naming it, with the closest
    valid key (prefixed with ``source`` when given)."""
    where = f"{source}: " if source else ""
    unknown = sorted(set(values) - set(_BY_NAME))
    if "restart_source" in unknown:
        raise InputError(f"{where}unknown planner setting 'restart_source': the restart source is "
                         "restart_roadmap_share, expected 0 (rrt), 1 (roadmap) or a share in between (mixed)")
    if unknown:
        close = difflib.get_close_matches(str(unknown[0]), list(_BY_NAME), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise InputError(f"{where}unknown planner setting {unknown[0]!r}{hint}; valid keys: {', '.join(_BY_NAME)}")


def preset(name: str) -> PlannerConfig:
    """A named preset: the changes of ``configs/planner/<name>.yml`` to the preset its ``base:`` key
    names, by default ``paper`` (itself ``configs/planner/paper.yml`` applied to the declared
    defaults; that file holds no settings, so ``preset("paper") == PlannerConfig()``). A ``base``
    chain is followed to its end (``tuned.yml`` says ``base: fast``); a chain that comes back to a
    preset it passed is refused."""
    return _preset(name, ())


def _preset(name: str, chain: tuple[str, ...]) -> PlannerConfig:
    from habc_gym._paths import configs_dir

    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
        raise InputError(f"preset {name!r}: expected a preset name such as 'paper'")
    if name in chain:
        raise InputError(f"preset {chain[0]!r}: its base chain {' -> '.join((*chain, name))} comes back to "
                         f"{name!r}; expected a chain that ends at 'paper'")
    folder = configs_dir() / "planner"
    paper_file = folder / "paper.yml"
    paper = PlannerConfig.from_yaml(paper_file) if paper_file.is_file() else PlannerConfig()
    if name == "paper":
        return paper
    path = folder / f"{name}.yml"
    if not path.is_file():
        available = sorted(p.stem for p in folder.glob("*.yml"))
        raise InputError(f"preset {name!r} not found in {folder}: expected one of {available or ['paper']}")
    return _load(path, paper, (*chain, name))


def _load(path: Path, base: PlannerConfig | None, chain: tuple[str, ...]) -> PlannerConfig:
    """A settings file on ``base``, or on the preset of its ``base:`` key (``chain``: the presets
    whose files led here)."""
    changes = read_yaml(path, "planner config") or {}
    if isinstance(changes, dict) and "base" in changes:
        changes = dict(changes)
        parent = changes.pop("base")
        if not isinstance(parent, str):
            raise InputError(f"{path}: base {parent!r}: expected the name of a preset such as 'fast'")
        base = _preset(parent, chain)
    return PlannerConfig.from_dict(changes, source=str(path), base=base)
