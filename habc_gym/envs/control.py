"""Parameter control: the normalised action <-> planner settings mapping, and fixed policies.

The Gymnasium environment (:mod:`habc_gym.envs`) exposes the planner's per-generation knobs
(:class:`habc_gym.operators.base.Param`) as one ``Box(-1, 1, (k,), float32)`` action. This module
owns that mapping, so the environment, the policies below and any script driving
:class:`habc_gym.planner.HABCGA` directly agree on it:

- component ``i`` of the action maps linearly to ``[low_i, high_i]`` of parameter ``i``
  (``-1 -> low``, ``+1 -> high``); integer parameters are rounded half up; continuous ones are
  rounded to :data:`SETTING_DECIMALS` decimals, so that the float32 action of a round setting
  (``p_c = 0.6``) maps back to exactly that setting and a policy that asks for the paper's
  settings reproduces the paper's run bit for bit;
- components may exceed ``[-1, 1]`` by at most :data:`ACTION_TOLERANCE` (float noise); anything
  further, a non-finite value or a wrong shape raises :class:`~habc_gym.errors.ActionError`. Actions
  are never clipped silently.

Action sets: ``"basic"`` is ``(p_c, p_m, stag_max)``; ``"extended"`` adds ``elite_power`` and
``onlooker_greedy`` (five components, fixed, so a policy trained on it keeps its layout);
``"full"`` is every declared tunable: the basic three first, then the others in declaration
order (today ``elite_power``, ``onlooker_greedy``, ``restart_roadmap_share``,
``restart_candidates``). Each set starts with the previous one, so the first components mean the
same in every set.

Policies (:class:`PaperPolicy`, :class:`StaticPolicy`, :class:`RandomPolicy`) have SB3's
``predict(obs, state=None, episode_start=None, deterministic=True) -> (action, state)``, so
``stable_baselines3.common.evaluation.evaluate_policy`` accepts them, and :meth:`Policy.settings`
for driving a planner without an environment::

    policy = PaperPolicy()
    while planner.has_next():
        planner.step(**policy.settings())
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from habc_gym.errors import ActionError, InputError
from habc_gym.params import Param

__all__ = [
    "ACTION_SETS",
    "ACTION_TOLERANCE",
    "BASIC_NAMES",
    "EXTENDED_NAMES",
    "SETTING_DECIMALS",
    "PaperPolicy",
    "Policy",
    "RandomPolicy",
    "SchedulePolicy",
    "StaticPolicy",
    "action_knobs",
    "action_to_settings",
    "paper_settings",
    "policy_action_set",
    "action_layout",
    "settings_to_action",
]

BASIC_NAMES: tuple[str, ...] = ("p_c", "p_m", "stag_max")
"""The parameters of the ``"basic"`` action set, in action order."""
EXTENDED_NAMES: tuple[str, ...] = BASIC_NAMES + ("elite_power", "onlooker_greedy")
"""The parameters of the ``"extended"`` action set, in action order."""
ACTION_SETS: tuple[str, ...] = ("basic", "extended", "full")
"""Valid action-set names."""
ACTION_TOLERANCE = 1e-6
"""How far an action component may lie outside ``[-1, 1]`` (float noise) before it is an error."""
SETTING_DECIMALS = 6
"""Decimals continuous settings are rounded to after mapping an action."""

ParamSource = Any
"""What the helpers accept to know the action layout: None (basic set), an action-set name, a
sequence of :class:`Param`, an env (``.unwrapped.action_knobs``), or an SB3 VecEnv or a Gymnasium
vector env of such envs (``get_attr("action_knobs")``)."""


# -- the action layout ------------------------------------------------------------------------
def action_knobs(action_set: str = "basic", per_generation: Sequence[Param] | None = None) -> tuple[Param, ...]:
    """The knobs an action set controls, in action order.

    Args:
        action_set: ``"basic"``, ``"extended"`` or ``"full"``.
        per_generation: the per-generation knobs (default: those of the default phases,
            :data:`habc_gym.config.PER_GENERATION`, what ``HABCGA(problem).per_generation`` returns,
            known before any map is loaded).

    Raises:
        InputError: unknown action set, or a parameter of the set is not declared.
    """
    if not isinstance(action_set, str) or action_set not in ACTION_SETS:
        raise InputError(f"action_set={action_set!r}: expected one of {', '.join(ACTION_SETS)}")
    from habc_gym.config import PER_GENERATION

    declared = tuple(PER_GENERATION if per_generation is None else per_generation)
    by_name = {p.name: p for p in declared}
    names = {"basic": BASIC_NAMES, "extended": EXTENDED_NAMES, "full": BASIC_NAMES}[action_set]
    missing = [name for name in names if name not in by_name]
    if missing:
        raise InputError(f"action_set={action_set!r}: parameter {missing[0]!r} is not declared by the planner")
    fixed = tuple(by_name[name] for name in names)
    if action_set != "full":
        return fixed
    return fixed + tuple(p for p in declared if p.name not in BASIC_NAMES)


def action_layout(source: ParamSource = None) -> tuple[Param, ...]:
    """The action layout of ``source`` (see :data:`ParamSource`).

    Raises:
        InputError: ``source`` is none of the accepted kinds.
    """
    if source is None or isinstance(source, str):
        return action_knobs(source or "basic")
    if isinstance(source, Sequence) and all(isinstance(p, Param) for p in source) and source:
        return tuple(source)
    for holder in (source, getattr(source, "unwrapped", None)):
        params = getattr(holder, "action_knobs", None)
        if params is not None:
            return tuple(params)
    get_attr = getattr(source, "get_attr", None)  # an SB3 VecEnv or a Gymnasium vector env
    if callable(get_attr):
        return tuple(get_attr("action_knobs")[0])
    raise InputError(f"{source!r}: expected an action-set name, a sequence of Param or an HABCGA-v0 env")


def policy_action_set(policy: Any) -> str:
    """The action set a policy drives, from an SB3 model's ``action_space`` or a :class:`Policy`'s ``params``.

    ``"basic"`` when its action size matches no action set (the env's space check then names the
    mismatch) or when it declares neither.
    """
    sizes = {len(action_knobs(name)): name for name in ACTION_SETS}
    params = getattr(policy, "params", None)
    space = getattr(policy, "action_space", None)
    if space is not None:
        shape = getattr(space, "shape", None)
        size = int(shape[0]) if shape is not None and len(shape) == 1 else -1
    elif params is not None:
        size = len(params)
    else:
        size = -1
    return sizes.get(size, "basic")


def action_to_settings(source: ParamSource, action: Any) -> dict[str, float | int]:
    """Map a normalised action to planner settings (see the module docstring).

    Args:
        source: the action layout (see :data:`ParamSource`).
        action: ``(k,)`` numbers in ``[-1, 1]``.

    Returns:
        ``{name: value}`` in action order; Python ``float`` (``int`` for integer parameters).

    Raises:
        ActionError: wrong shape, a non-finite component, or one outside ``[-1, 1]`` by more than
            :data:`ACTION_TOLERANCE` (one-line message naming the value and the expected range).
    """
    params = action_layout(source)
    k = len(params)
    try:
        values = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        names = ", ".join(p.name for p in params)
        raise ActionError(f"action {_short(action)}: expected {k} numbers ({names}) in [-1, 1]") from None
    if values.shape != (k,):
        names = ", ".join(p.name for p in params)
        raise ActionError(f"action of shape {values.shape}: expected shape ({k},) = ({names}), each in [-1, 1]")
    settings: dict[str, float | int] = {}
    for i, (param, a) in enumerate(zip(params, values.tolist(), strict=True)):
        if not math.isfinite(a) or abs(a) > 1.0 + ACTION_TOLERANCE:
            raise ActionError(f"action[{i}] ({param.name}) = {a!r}: expected a finite number in [-1, 1]")
        a = min(1.0, max(-1.0, a))
        value = param.low + (a + 1.0) * 0.5 * (param.high - param.low)
        if param.integer:
            settings[param.name] = int(min(param.high, max(param.low, math.floor(value + 0.5))))
        else:
            settings[param.name] = float(min(param.high, max(param.low, round(value, SETTING_DECIMALS))))
    return settings


def settings_to_action(source: ParamSource, settings: Mapping[str, float]) -> np.ndarray:
    """Map planner settings to the normalised action that :func:`action_to_settings` maps back to them.

    Args:
        source: the action layout (see :data:`ParamSource`).
        settings: values by parameter name; a parameter left out takes its declared default.
            Values outside a parameter's bounds map to the nearest end (``-1`` or ``1``).

    Returns:
        ``(k,)`` float32 in ``[-1, 1]``.

    Raises:
        InputError: a name that the layout does not control, or a non-finite value.
    """
    params = action_layout(source)
    known = {p.name for p in params}
    unknown = sorted(set(settings) - known)
    if unknown:
        raise InputError(f"setting {unknown[0]!r} is not in the action: expected names among "
                         f"{', '.join(sorted(known))}")
    out = np.empty(len(params), dtype=np.float64)
    for i, param in enumerate(params):
        value = settings.get(param.name, param.default)
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) or not math.isfinite(value):
            raise InputError(f"{param.name}={value!r}: expected a finite number in [{param.low:g}, {param.high:g}]")
        out[i] = 2.0 * (float(value) - param.low) / (param.high - param.low) - 1.0
    return np.clip(out, -1.0, 1.0).astype(np.float32)


def paper_settings(source: ParamSource = None, preset: str = "paper") -> dict[str, float]:
    """The settings of a preset (the paper's by default) for the parameters of an action layout."""
    from habc_gym.config import preset as load_preset

    cfg = load_preset(preset)
    return {p.name: getattr(cfg, p.name, p.default) for p in action_layout(source)}


def _short(value: Any) -> str:
    text = " ".join(repr(value).split())
    return text if len(text) <= 60 else text[:57] + "..."


# -- policies ----------------------------------------------------------------------------------
class Policy:
    """Base class: an action layout and SB3's ``predict``.

    Args:
        source: the action layout (see :data:`ParamSource`): None = the basic set, ``"extended"``,
            ``"full"``, an env made with ``gym.make("HABCGA-v0", ...)``, or a sequence of Param.
    """

    def __init__(self, source: ParamSource = None) -> None:
        """Resolve the action layout."""
        self.params = action_layout(source)

    def _action(self, obs: np.ndarray | None) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def predict(self, obs: Any = None, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """SB3-compatible: the action for one observation ``(d,)`` or a batch ``(n, d)``.

        Returns:
            ``(action, state)``: ``(k,)`` or ``(n, k)`` float32 in ``[-1, 1]``; ``state`` unchanged.
        """
        obs_arr = None if obs is None else np.asarray(obs)
        if obs_arr is not None and obs_arr.ndim == 2:
            return np.stack([self._action(row) for row in obs_arr]).astype(np.float32), state
        return self._action(obs_arr), state

    def settings(self, obs: Any = None) -> dict[str, float | int]:
        """The planner settings of the next action: ``planner.step(**policy.settings(obs))``."""
        action, _ = self.predict(obs)
        return action_to_settings(self.params, action)

    def __repr__(self) -> str:
        """Class name and controlled parameters."""
        return f"{type(self).__name__}({', '.join(p.name for p in self.params)})"


class StaticPolicy(Policy):
    """The same settings at every step.

    Args:
        p_c, p_m, stag_max: the basic settings (None: the declared default, the paper's).
        source: the action layout (see :class:`Policy`).
        **others: settings of extended parameters (``elite_power=2.0``); left out: declared default.

    Raises:
        InputError: a setting outside its parameter's bounds, or one the layout does not control.
    """

    def __init__(self, p_c: float | None = None, p_m: float | None = None, stag_max: int | None = None, *,
                 source: ParamSource = None, **others: float) -> None:
        """Validate the settings and precompute their action."""
        super().__init__(source)
        basic = {"p_c": p_c, "p_m": p_m, "stag_max": stag_max}
        values = {**{k: v for k, v in basic.items() if v is not None}, **others}
        by_name = {p.name: p for p in self.params}
        unknown = sorted(set(others) - set(by_name))
        if unknown:
            raise InputError(f"setting {unknown[0]!r} is not in the action: expected names among "
                             f"{', '.join(sorted(by_name))}")
        self.values = {p.name: p.validate(values.get(p.name, p.default)) for p in self.params}
        self._fixed = settings_to_action(self.params, self.values)

    def _action(self, obs: np.ndarray | None) -> np.ndarray:
        return self._fixed.copy()

    def __repr__(self) -> str:
        """Class name and settings."""
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self.values.items())})"


class PaperPolicy(StaticPolicy):
    """Always the settings of a preset (the paper's: ``p_c`` 0.6, ``p_m`` 0.8, ``stag_max`` 15).

    Through the action mapping these come back exactly, so an agent-mode episode driven by this
    policy equals a ``controller="preset"`` episode and ``habc_gym.plan`` with the same seed.
    """

    def __init__(self, source: ParamSource = None, preset: str = "paper") -> None:
        """Read the preset's settings."""
        self.preset = preset
        super().__init__(source=source, **paper_settings(source, preset))


class RandomPolicy(Policy):
    """Uniform random actions in ``[-1, 1]`` from its own seeded generator (a baseline).

    Args:
        seed: seed of the policy's generator (``numpy.random.default_rng(seed)``).
        source: the action layout (see :class:`Policy`).
    """

    def __init__(self, seed: int | None = None, source: ParamSource = None) -> None:
        """Seed the policy's own generator."""
        super().__init__(source)
        self.seed = seed
        self.rng = np.random.default_rng(seed)

    def _action(self, obs: np.ndarray | None) -> np.ndarray:
        return self.rng.uniform(-1.0, 1.0, len(self.params)).astype(np.float32)


class SchedulePolicy(Policy):
    """Settings by phase of the budget: a piecewise-constant schedule of the per-generation knobs.

    Phase ``i`` applies while the observation's ``budget_used`` (its first feature) lies in
    ``[bounds[i-1], bounds[i])`` (``bounds[-1]`` is 0, the last phase runs to the end), so a
    schedule of one phase is a :class:`StaticPolicy`.

    Args:
        phases: one mapping of settings per phase; a knob a phase leaves out takes its value in
            the phase before, and in the first phase its declared default.
        bounds: the budget shares where the phases change, increasing, in ``(0, 1)``; one fewer
            than the phases.
        source: the action layout (see :class:`Policy`; default ``"full"``).

    Raises:
        InputError: bounds that are not increasing inside ``(0, 1)`` or do not match the phases,
            or a setting outside its knob's bounds or not in the layout.
    """

    def __init__(self, phases: Sequence[Mapping[str, float]], bounds: Sequence[float] = (),
                 source: ParamSource = "full") -> None:
        """Validate the phases and precompute their actions."""
        super().__init__(source)
        bounds = [float(b) for b in bounds]
        if len(phases) < 1 or len(bounds) != len(phases) - 1:
            raise InputError(f"schedule of {len(phases)} phases and bounds {bounds}: expected at least one phase "
                             "and one bound fewer than phases")
        if any(not 0.0 < b < 1.0 for b in bounds) or any(b >= c for b, c in zip(bounds, bounds[1:], strict=False)):
            raise InputError(f"schedule bounds {bounds}: expected increasing budget shares in (0, 1)")
        self.bounds = bounds
        self.phases: list[dict[str, float | int]] = []
        current: dict[str, float | int] = {}
        for phase in phases:
            static = StaticPolicy(source=self.params, **{**current, **phase})
            current = dict(static.values)
            self.phases.append(current)
        self._actions = [settings_to_action(self.params, phase) for phase in self.phases]

    def _action(self, obs: np.ndarray | None) -> np.ndarray:
        used = 0.0 if obs is None else float(obs[0])
        return self._actions[bisect.bisect_right(self.bounds, used)].copy()

    def __repr__(self) -> str:
        """Class name, bounds and phases."""
        return f"{type(self).__name__}(bounds={self.bounds}, phases={self.phases})"
