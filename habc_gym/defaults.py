"""What a run gets: the one place that resolves preset, policy card, budget and overrides.

Every entry point that starts a run asks :func:`run_settings`, once, what the caller left out:
:func:`habc_gym.plan` (entry ``"plan"``; ``habc-gym plan`` hands its arguments to ``plan``
unresolved), the Gymnasium environment (``"env"``: ``gym.make("HABCGA-v0")`` registers no
defaults of its own) and the algorithm registry that experiments run (``"algorithm"``). The
order is the same for all of them:

1. settings: an explicit ``config``; else a named ``preset``; else, under a learned policy with
   a card (:mod:`habc_gym.cards`), the preset and overrides it was trained with; else the
   entry's default preset (:data:`DEFAULTS`). ``overrides`` then change single settings.
2. budget: an explicit budget; else, under a learned policy with a card, the budget it was
   trained with; else the entry's default budget (:data:`DEFAULTS`; the registry's runs always
   get theirs from the experiment).

:class:`~habc_gym.config.PlannerConfig` and :class:`~habc_gym.planner.HABCGA` built without
arguments take the paper's settings and :data:`~habc_gym.budget.RUN_GENERATIONS` generations
(they sit below this module and know no presets by name); the minimum clearance of every face is
:data:`MIN_CLEARANCE`. The table of :data:`DEFAULTS` is ``docs/defaults.md``
(:func:`defaults_table`; a test keeps the two equal).

This module reads policy cards (:mod:`habc_gym.cards`) but loads no env, RL or experiment code.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from habc_gym.budget import EPISODE_GENERATIONS, RUN_GENERATIONS, Budget
from habc_gym.cards import policy_card
from habc_gym.config import PlannerConfig
from habc_gym.config import preset as load_preset
from habc_gym.errors import InputError
from habc_gym.problem import MIN_CLEARANCE

__all__ = ["CARDLESS_POLICY_PRESET", "DEFAULTS", "ENTRIES", "EPISODE_GENERATIONS", "MIN_CLEARANCE", "PAPER_PRESET",
           "PLAN_PRESET", "RUN_GENERATIONS", "Default", "RunSettings", "defaults_table", "is_learned", "run_settings"]

PLAN_PRESET = "fast"
"""Preset of :func:`habc_gym.plan` and ``habc-gym plan`` when none is named and the policy is
``paper``: the best measured one (docs, Performance)."""
PAPER_PRESET = "paper"
"""The paper's settings: the preset of the environment and of the registry's ``HABC-GA`` (and
its ablations and policies) when none is named; ``PlannerConfig()`` holds the same settings."""
CARDLESS_POLICY_PRESET = "paper"
"""Preset of a run under a learned policy that has no card (a card names the preset the policy
was trained with, whose settings its observations and actions depend on)."""


@dataclass(frozen=True)
class Default:
    """One entry point's defaults: the preset and budget a run gets when the caller names none."""

    entry: str
    faces: str
    preset: str
    budget: Budget | None
    learned: str

    def budget_text(self) -> str:
        """The default budget in words."""
        if self.budget is None:
            return "given by the experiment"
        kind = self.budget.kind
        return f"{getattr(self.budget, kind)} {kind}"


DEFAULTS: tuple[Default, ...] = (
    Default("plan", "`habc_gym.plan()`, `habc-gym plan`", PLAN_PRESET, Budget(generations=RUN_GENERATIONS),
            "the card's preset, overrides and budget; without a card: "
            f"{CARDLESS_POLICY_PRESET}, {RUN_GENERATIONS} generations"),
    Default("env", '`gym.make("HABCGA-v0")`', PAPER_PRESET, Budget(generations=EPISODE_GENERATIONS),
            "(the env is what a policy acts in)"),
    Default("algorithm", "`HABC-GA[:PRESET]`, the ablations, `HABC-GA+static`, `HABC-GA+random` (experiments)",
            PAPER_PRESET, None,
            f"`HABC-GA+policy`: the card's preset and overrides; without a card: {CARDLESS_POLICY_PRESET}"),
    Default("planner", "`PlannerConfig()`, `HABCGA(problem)`", PAPER_PRESET, Budget(generations=RUN_GENERATIONS),
            "(no policy)"),
)
"""The defaults of every entry point, in the order of the table in ``docs/defaults.md``."""

ENTRIES = {d.entry: d for d in DEFAULTS}


@dataclass(frozen=True)
class RunSettings:
    """What a run gets: its settings and budget, and where each came from.

    Attributes:
        config: the planner settings.
        budget: the budget (None only for entry ``"algorithm"`` without one: the caller gives it).
        preset: the preset the settings start from: the named one, else the card's, else the
            entry's default. With an explicit ``config`` it is the preset the entry would have
            used, against which the config's differences are told (a policy card records them so).
        origin: ``"config"``, ``"preset"`` (named), ``"card"`` (a policy's) or ``"default"``.
        card: the policy's card, when it has one.
    """

    config: PlannerConfig
    budget: Budget | None
    preset: str
    origin: str
    card: dict[str, Any] | None = None


def is_learned(policy: Any) -> bool:
    """True for any policy but the fixed ``"paper"`` one (which needs no env)."""
    return not (isinstance(policy, str) and policy == "paper")


def run_settings(entry: str, *, preset: str | None = None, config: PlannerConfig | None = None,
                 policy: Any = "paper", budget: Budget | None = None,
                 overrides: Mapping[str, Any] | None = None) -> RunSettings:
    """The settings and budget of one run at ``entry`` (a key of :data:`ENTRIES`); see the module
    docstring for the order.

    Raises:
        InputError: an unknown preset, a bad override or an invalid policy card.
    """
    if entry not in ENTRIES:
        raise InputError(f"entry {entry!r}: expected one of {', '.join(ENTRIES)}")
    default = ENTRIES[entry]
    card = policy_card(policy) if is_learned(policy) else None
    if preset is not None:
        name, origin = preset, "preset"
    elif card is not None:
        name, origin = card["preset"], "card"
    else:
        name, origin = (CARDLESS_POLICY_PRESET if is_learned(policy) else default.preset), "default"
    if config is not None:
        cfg, origin = config, "config"
    else:
        cfg = load_preset(name)
        if card is not None and origin == "card" and card.get("config"):
            cfg = cfg.replace(**card["config"])
    if overrides:
        cfg = cfg.replace(**dict(overrides))
    if budget is None:
        budget = Budget(**card["budget"]) if card is not None else default.budget
    return RunSettings(cfg, budget, name, origin, card)


def defaults_table() -> str:
    """``docs/defaults.md``: the table of :data:`DEFAULTS` and the order of :func:`run_settings`."""
    lines = [
        "# Defaults: what a run gets",
        "",
        "Generated from `habc_gym.defaults` (`habc_gym.defaults.defaults_table()`); a test keeps this page",
        "equal to the code.",
        "",
        "Every entry point resolves what the caller leaves out in one place, `habc_gym.defaults.run_settings`,",
        "in this order:",
        "",
        "1. **Settings**: an explicit config (`config=`, `--config FILE`); else a named preset (`preset=`,",
        "   `--preset`); else, under a learned policy with a card, the preset and overrides it was trained",
        "   with; else the entry's default preset below. Single overrides (`**settings`, `--set KEY=VALUE`)",
        "   then change that.",
        "2. **Budget**: an explicit budget; else, under a learned policy with a card, the budget it was",
        "   trained with; else the entry's default budget below.",
        "",
        "| Entry | Used by | Preset | Budget | Under a learned policy |",
        "|---|---|---|---|---|",
    ]
    for d in DEFAULTS:
        lines.append(f"| `{d.entry}` | {d.faces} | `{d.preset}` | {d.budget_text()} | {d.learned} |")
    lines += [
        "",
        f"`{PAPER_PRESET}` is the paper's settings (`PlannerConfig()`); `{PLAN_PRESET}` is the best measured",
        "preset. An episode is shorter than a run on purpose: training runs thousands of episodes, and",
        "a policy's `budget_used` observation is a fraction of the episode it was trained on.",
        "",
        f"The minimum clearance (the robot's radius) is {MIN_CLEARANCE:g} px at every entry unless set",
        "(`min_clearance=`, `--min-clearance`, an experiment's `min_clearance:`).",
        "",
    ]
    return "\n".join(lines)
