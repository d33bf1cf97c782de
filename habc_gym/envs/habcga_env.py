"""``HABCGA-v0``: learn to control HABC-GA's parameters, one generation per step.

The env class alone; beside it in :mod:`habc_gym.envs`: the action mapping (``per_generation``), the
spaces (``spaces``), the observation features (``features``), the ``instances`` argument
(``targets``) and the process-wide problem cache (``cache``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded

from habc_gym.budget import KINDS as BUDGET_KINDS
from habc_gym.budget import Budget
from habc_gym.config import PlannerConfig
from habc_gym.defaults import run_settings
from habc_gym.envs.cache import PreparedProblem, prepare, prepare_once
from habc_gym.envs.control import action_knobs, action_to_settings, settings_to_action
from habc_gym.envs.features import population_features
from habc_gym.envs.paired import PairedBaseline, budget_used
from habc_gym.envs.spaces import (
    INSTANCE_FEATURES,
    POPULATION_FEATURES,
    action_space,
    observation_features,
    observation_space,
)
from habc_gym.envs.targets import GENERATED, GeneratedSpec, Target, repo_target, resolve_generated, resolve_targets
from habc_gym.errors import InputError, NoFeasiblePath
from habc_gym.planner import HABCGA

__all__ = ["CONTROLLERS", "GENERATED_ATTEMPTS", "RATE_SMOOTHING", "REWARDS", "HABCGAEnv",
           "budget_used"]

REWARDS = ("improvement", "log_improvement", "final", "paired")
"""Valid reward names."""
CONTROLLERS = ("agent", "preset")
"""Valid ``controller`` values: ``"agent"`` (the agent's actions set the knobs) or ``"preset"`` (the
settings of ``preset`` and ``config`` throughout; actions are checked, then ignored)."""
_FORMER_CONTROLLERS = {None: "agent", "paper": "preset"}
"""The deprecated ``policy=`` argument's values and the ``controller`` each stands for."""
_NOT_GIVEN: Any = object()
RATE_SMOOTHING = 0.3
"""Weight of the newest generation in the exponentially smoothed operator rates."""
RENDER_MODES = ("rgb_array",)
GENERATED_ATTEMPTS = 10
"""Generated maps drawn in one ``reset`` before giving up (a map is drawn again when the planner
finds no initial population on it)."""

_N_POP = len(POPULATION_FEATURES)
_N_INST = len(INSTANCE_FEATURES)
_OPERATORS = ("crossover", "mutation", "onlooker", "restart")


def _former_controller(policy: Any, controller: str) -> str:
    """The ``controller`` of the deprecated ``policy=`` argument (``None``: ``"agent"``, ``"paper"``:
    ``"preset"``), with a ``FutureWarning``.

    Raises:
        InputError: another value, or a ``controller`` that says otherwise.
    """
    if not (policy is None or isinstance(policy, str)) or policy not in _FORMER_CONTROLLERS:
        raise InputError(f"policy={policy!r}: expected controller='agent' or controller='preset' (policy= is "
                         "the former spelling, of None or 'paper')")
    meant = _FORMER_CONTROLLERS[policy]
    if controller != "agent" and controller != meant:
        raise InputError(f"policy={policy!r} and controller={controller!r} disagree: expected controller alone")
    warnings.warn(f"HABCGA-v0: policy={policy!r} is deprecated, use controller={meant!r}", FutureWarning,
                  stacklevel=3)
    return meant


class HABCGAEnv(gym.Env[np.ndarray, np.ndarray]):
    r"""Learned parameter control of HABC-GA: one step is one planner generation.

    ## Description

    Parameter control of the HABC-GA path planner (``habc_gym.planner.HABCGA``). An episode is one
    planner run on one instance (a map with start and goal): ``reset`` builds the RRT* initial
    population, each ``step`` sets the planner's parameters from the action and runs **one
    generation** (employed, onlooker and scout phases). The agent learns a schedule of ``p_c``,
    ``p_m``, ``stag_max`` (with ``action_set="extended"`` also ``elite_power`` and
    ``onlooker_greedy``; with ``"full"`` also ``restart_roadmap_share`` and ``restart_candidates``)
    that makes the best path's objective ``f`` (paper Eq. 9) fall fast.

    With ``controller="preset"`` actions are checked but ignored and the preset's settings are
    applied, so ``gym.make("HABCGA-v0", instances=["B_MD"], generations=50, controller="preset")``
    with ``reset(seed=s)`` reproduces ``habc_gym.plan(instance="B_MD", preset="paper", generations=50,
    seed=s)`` and ``habc-gym plan --instance B_MD --preset paper --generations 50 --seed s`` exactly
    (best path and objective).

    ## Action Space

    ``Box(-1, 1, (k,), float32)``; entry ``i`` maps linearly onto parameter ``i``'s declared range
    (``-1 -> low``, ``+1 -> high``; integers rounded half up, continuous values rounded to 1e-6;
    see ``habc_gym.envs.control``):

    | Index | Parameter | Range | Action sets |
    |---|---|---|---|
    | 0 | `p_c` | [0, 1] | basic, extended, full |
    | 1 | `p_m` | [0, 1] | basic, extended, full |
    | 2 | `stag_max` | 1-50 int | basic, extended, full |
    | 3 | `elite_power` | [0.25, 4] | extended, full |
    | 4 | `onlooker_greedy` | [0, 1] | extended, full |
    | 5 | `restart_roadmap_share` | [0, 1] | full |
    | 6 | `restart_candidates` | 1-5 int | full |

    The ranges are the planner's declared ``Param`` bounds; each knob's meaning is in
    ``help(habc_gym.PlannerConfig)`` and the documentation's knob table. The sizes per action set:

    | Action set | Action size | Observation size |
    |---|---|---|
    | `basic` | 3 | 25 |
    | `extended` | 5 | 27 |
    | `full` | 7 | 29 |

    An entry outside ``[-1, 1]`` by more than 1e-6, a non-finite entry or a wrong shape raises
    ``habc_gym.errors.ActionError``; actions are never clipped silently.

    ## Observation Space

    ``Box(low, high, (22 + k,), float32)``; every entry is clipped into its range. ``f0`` is the
    best ``f`` of the initial population; ``f`` is the search's objective of each path.

    | Index | Name | Meaning | Range |
    |---|---|---|---|
    | 0 | `budget_used` | share of the budget spent: generations, evaluations, checks or time | [0, 1] |
    | 1 | `best_rel` | best f so far / best f of the initial population | [0, 1] |
    | 2 | `mean_rel` | population mean of f / initial best f (clipped) | [0, 10] |
    | 3 | `std_rel` | population std of f / initial best f (clipped) | [0, 10] |
    | 4 | `improve_1` | decrease of the best f over the last generation / initial best f | [0, 1] |
    | 5 | `improve_5` | decrease of the best f over the last 5 generations / initial best f | [0, 1] |
    | 6 | `stagnation` | mean of min(stagnation counter / stag_max, 1) over the population | [0, 1] |
    | 7 | `stagnant_half` | fraction of paths whose counter exceeds stag_max / 2 | [0, 1] |
    | 8 | `length_cv` | std / mean of the path lengths (clipped) | [0, 1] |
    | 9 | `vertices_cv` | std / mean of the vertex counts (clipped) | [0, 1] |
    | 10 | `centroid_spread` | RMS spread of the paths' inner-vertex centroids / start-goal distance | [0, 1] |
    | 11 | `near_best` | fraction of paths with f within 1% of the population's best | [0, 1] |
    | 12 | `crossover_rate` | smoothed success rate of crossover (child better than its parent) | [0, 1] |
    | 13 | `mutation_rate` | smoothed success rate of mutation (mutant better than its input) | [0, 1] |
    | 14 | `onlooker_rate` | smoothed success rate of the onlooker operators | [0, 1] |
    | 15 | `restart_rate` | smoothed success rate of scout restarts (path replaced) | [0, 1] |
    | 16 | `restart_share` | smoothed fraction of the population restarted per generation | [0, 1] |
    | 17 | `free_fraction` | free cells / all cells of the map | [0, 1] |
    | 18 | `straight_distance` | straight-line start-goal distance / map diagonal | [0, 1] |
    | 19 | `straight_feasible` | 1 if the straight start-goal segment is feasible, else 0 | [0, 1] |
    | 20 | `start_clearance` | clearance of the start / largest clearance on the map | [0, 1] |
    | 21 | `goal_clearance` | clearance of the goal / largest clearance on the map | [0, 1] |
    | 22.. | `last_<param>` | the last applied settings as a normalised action (one entry per action entry) | [-1, 1] |

    ``stag_max`` in 6-7 is the current setting. The smoothed rates (12-16) start at 0 and follow
    ``r <- 0.7 r + 0.3 x`` each generation, where ``x`` is that generation's successes / attempts
    (a rate is left unchanged in a generation without attempts). Entries 17-21 describe the
    instance and are constant over an episode. After ``reset`` the last action (22..) is the
    initial settings.

    ## Rewards

    ``reward="improvement"`` (default): ``(best_{t-1} - best_t) / f0``, the decrease of the best f
    in this generation relative to the initial best, so an episode's return is the relative
    improvement ``(f0 - f_final) / f0`` over the initial population. ``"log_improvement"``:
    ``log(best_{t-1}) - log(best_t)`` (return ``log(f0 / f_final)``). ``"final"``: 0 until the last
    step, then ``(f0 - f_final) / f0``. These use the search's objective of the best path (the value
    the planner ranks by; never increasing), so each of their rewards is ``>= 0``.

    ``reward="paired"``: relative to the preset's fixed settings (the paper policy of ``preset``,
    ``paper`` by default, ``tuned`` in ``configs/ppo.yml``) on the same episode. ``reset`` also plays
    the episode under ``controller="preset"`` (the settings of ``preset`` and ``config``): a fork of
    the freshly initialised planner (same problem object, same initial population, same generator
    state, so exactly the run an env with ``controller="preset"`` makes with this seed), run to the
    budget, recording its best ``f`` against the budget used (``budget_used``, the budget's own
    measure). With ``f_paper(b)`` that best at budget ``b`` (a step function: its value at the last
    record at or below ``b``), ``b_t`` the agent's budget used after step ``t`` and
    ``Phi_t = log(f_paper(b_t) / f_agent_t)``, the reward is ``Phi_t - Phi_{t-1}``. ``Phi_0 = 0``
    (same initial population), so the return telescopes to ``log(f_paper_final / f_agent_final)``:
    positive exactly when the agent beat the paper policy on this very map and seed. Under
    ``controller="preset"`` every reward is exactly 0. Pairing removes what the map and the initial
    population contribute to the return (most of its variance across episodes), leaving the
    policy's effect; the cost is a second planner run per episode, made at ``reset`` (about
    doubling an episode's time; the RRT* population is not built twice). The agent's own episode
    (observations, paths) is bit-identical to the one it plays under any other reward. Needs a
    deterministic budget. The return telescopes when undiscounted; with ``gamma < 1`` an early
    lead weighs more than a late one.

    ## Starting State

    ``reset`` draws the instance uniformly from the configured ones with ``self.np_random`` (no
    draw when one is configured; ``options={"instance": name}`` picks one, also any repository
    instance) and builds the planner with ``rng=self.np_random``, which draws the RRT* initial
    population from it. That generator is the only source of randomness: the same seed and the same
    actions give bit-identical observations, rewards and paths, in any process.

    With ``"generated"`` among the instances, ``reset`` plays a fresh random map
    (:mod:`habc_gym.grid.generate`: one of the paper's six kinds, a start and a goal that a path
    joins), drawn from ``self.np_random`` as ``generated`` says: the kind uniformly from
    ``kinds``, the side uniformly in ``sides``, then the map and its endpoints. Beside fixed
    instances, an episode plays a generated map with probability ``share`` (one draw of
    ``self.np_random``), else a fixed instance as above. The same seed gives the same map (for the
    same ``instances`` and ``generated``); unseeded resets draw new ones. ``info["instance"]`` is
    ``gen-<kind>-<side>`` (``-s<seed>`` added after a seeded reset). Generated problems are kept
    by no cache (only the running episode holds its map). ``options={"instance": "generated"}``
    plays a generated map in any env (its ``generated`` spec, else every kind at 200-1000 px). A
    generated map on which no initial population is found, or whose endpoints lie within
    ``min_clearance`` of an obstacle, is drawn again (``info["skipped"]``), up to
    :data:`GENERATED_ATTEMPTS` maps.

    An instance on which no initial population can be found (``NoFeasiblePath``) is skipped: the env
    draws again from the remaining instances (``info["skipped"]`` lists the failures of this reset;
    each costs its RRT* attempts). The outcome depends only on the seed, not on earlier episodes. It
    raises ``NoFeasiblePath`` naming the instance when that instance is the only one configured or
    was chosen by ``options``, and naming all of them when every configured instance fails.

    ## Episode End

    ``terminated=True`` after exactly ``generations`` steps, or with ``budget`` after the step that
    spends it (the observation's ``budget_used`` shows the progress). ``truncated`` is always False:
    no ``max_episode_steps`` is registered; a TimeLimit wrapper you add may truncate. Stepping a finished episode raises
    ``gymnasium.error.ResetNeeded``.

    ## Info

    ``reset`` and ``step``: ``instance``, ``generation``, ``evaluations``, ``checks`` (the cost so
    far, see ``budget``), ``best_objective`` (exact ``f`` of the best path, as ``habc_gym.plan``
    reports it; the search scores exactly, so it is also the value the reward uses), ``best_path``
    (the best path as a tuple of ``(x, y)`` float pairs: ``np.asarray(info["best_path"])`` is the
    ``(n, 2)`` array, bit for bit; not an array because Gymnasium's vector envs stack array infos
    into one array and paths differ in length), its ``length``, ``mindis`` (exact), ``smoothness``
    and ``vertices``, and ``settings`` (the planner settings used by this
    step; after ``reset`` the initial ones). With ``reward="paired"``: ``paper_objective`` (the
    paper policy's best ``f`` at the budget the agent has used) and ``paper_final`` (its final
    ``f``; compare with the last step's ``best_objective``). ``reset`` adds ``skipped`` and
    ``init_seconds``. The last
    step adds ``seconds`` (planner wall time of the episode); wall time is kept out of the other
    steps so that their info is deterministic.

    ## Arguments

    ```python
    gym.make("HABCGA-v0", instances=None, generations=None, action_set="basic", reward="improvement",
             controller="agent", preset=None, config=None, render_mode=None, render_size=None,
             generated=None, budget=None)
    ```

    ``generations``, ``budget`` and ``preset`` left out take the env's defaults from
    ``habc_gym.defaults`` (entry ``"env"``: 100 generations, preset ``paper``; the table in
    ``docs/defaults.md``); the registered id adds none of its own.

    - `instances`: None (the 24 paper instances, ``A_MD`` ... ``F_VA``); a split name of
      ``configs/splits.yml`` (``"train"``, ``"test"``; ``"paper"``: all 24) or one instance name; or a list of
      instance names, ``{"map": path, "start": (x, y), "goal": (x, y), "name": optional}`` dicts or
      ``(map, start, goal)`` tuples (``map`` may also be a ``GridMap`` or a boolean array; such maps
      break ``spec.to_json()``). ``"generated"`` (alone or as a list entry) adds fresh generated
      maps; a list may also name splits (``["train", "generated"]``).
    - `generations`: generation budget of an episode (integer >= 1; default 100), unless `budget` is given.
    - `budget`: None (``generations``), a ``Budget`` or a dict of one kind: ``{"checks": N}`` (the
      deterministic cost budget: weighted segment checks, which track time), ``{"generations": N}``,
      ``{"evaluations": N}`` or ``{"seconds": s}`` (not reproducible). The episode ends between
      generations once it is spent; ``budget_used`` and the elite schedule follow its fraction.
    - `action_set`: ``"basic"`` (``p_c``, ``p_m``, ``stag_max``) or ``"extended"`` (adds ``elite_power``,
      ``onlooker_greedy``) or ``"full"`` (every tunable: adds ``restart_roadmap_share``, ``restart_candidates``).
    - `reward`: ``"improvement"``, ``"log_improvement"``, ``"final"`` or ``"paired"``.
    - `controller`: ``"agent"`` (apply the agent's actions) or ``"preset"`` (apply the settings of
      ``preset`` and ``config``, which for the default preset are the paper's). The former
      spelling ``policy=None`` / ``policy="paper"`` still works, with a ``FutureWarning``.
    - `preset`: planner preset name (``configs/planner/<name>.yml``; default ``paper``).
    - `config`: a dict of ``PlannerConfig`` overrides (``{"pop_size": 30}``), or a ``PlannerConfig``.
    - `render_mode`: None or ``"rgb_array"`` (map, population, best path, start and goal).
    - `render_size`: side of the rendered frame in pixels (None: the map's size).
    - `generated`: with ``"generated"`` among the instances, which maps to draw: None (every kind,
      sides 200-1000) or a dict with optional ``kinds`` (a kind or a list of
      ``irregular, street, forest, indoor, maze, slam``), ``sides`` (a side, or ``[low, high]``
      inclusive, px) and, beside fixed instances only, ``share`` (probability of a generated map
      per episode, in (0, 1], default 0.5). Example:
      ``gym.make("HABCGA-v0", instances=["train", "generated"], generated={"kinds": ["maze",
      "indoor"], "sides": [200, 600], "share": 0.75}, reward="paired")``.

    Bad arguments raise ``habc_gym.errors.InputError`` with a one-line message.

    ## Version History

    - v0: initial version (observation of 22 + k features, actions from the per-generation knobs);
      generated maps and the paired reward added without changing the spaces or other modes.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 10}

    def __init__(self, instances: Any = None, generations: int | None = None, action_set: str = "basic",
                 reward: str = "improvement", controller: str = "agent", preset: str | None = None,
                 config: Mapping[str, Any] | PlannerConfig | None = None, render_mode: str | None = None,
                 render_size: int | None = None, generated: Mapping[str, Any] | None = None,
                 budget: Mapping[str, Any] | Budget | None = None, policy: Any = _NOT_GIVEN) -> None:
        """Check the arguments (see Arguments above) and load in-memory and file maps.

        Raises:
            InputError: a bad argument (one-line message).
            MapError: a map file cannot be read.
        """
        if generations is not None and (isinstance(generations, bool) or not isinstance(generations, (int, np.integer))
                                        or generations < 1):
            raise InputError(f"generations={generations!r}: expected an integer >= 1")
        if not isinstance(reward, str) or reward not in REWARDS:
            raise InputError(f"reward={reward!r}: expected one of {', '.join(REWARDS)}")
        if policy is not _NOT_GIVEN:
            controller = _former_controller(policy, controller)
        if not isinstance(controller, str) or controller not in CONTROLLERS:
            raise InputError(f"controller={controller!r}: expected 'agent' (the agent's actions) or 'preset' "
                             "(the preset's settings)")
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise InputError(f"render_mode={render_mode!r}: expected None or one of {', '.join(RENDER_MODES)}")
        if render_size is not None and (isinstance(render_size, bool) or not isinstance(render_size, int)
                                        or render_size < 16):
            raise InputError(f"render_size={render_size!r}: expected None or an integer >= 16 (pixels)")
        if config is not None and not isinstance(config, (PlannerConfig, Mapping)):
            raise InputError(f"config={config!r}: expected None, a dict of planner settings or a PlannerConfig")
        if budget is None:
            given = None if generations is None else Budget(generations=int(generations))
        elif isinstance(budget, Budget):
            given = budget
        elif isinstance(budget, Mapping):
            unknown = sorted(set(budget) - set(BUDGET_KINDS))
            if unknown:
                raise InputError(f"budget: unknown key {unknown[0]!r}, expected one of {', '.join(BUDGET_KINDS)}")
            given = Budget(**dict(budget))
        else:
            raise InputError(f"budget={budget!r}: expected None, a dict such as {{'checks': 2000000}} or a Budget")
        run = run_settings("env", preset=preset, config=config if isinstance(config, PlannerConfig) else None,
                           overrides=config if isinstance(config, Mapping) else None, budget=given)
        assert run.budget is not None
        self.config: PlannerConfig = run.config
        self.budget: Budget = run.budget
        #: the preset the settings start from (the default's when none is named)
        self.preset: str = run.preset
        #: the generation budget of an episode (None under another kind of budget)
        self.generations: int | None = int(generations) if generations is not None else self.budget.generations
        self.action_set = action_set
        self.action_knobs = action_knobs(action_set)
        self.reward_name = reward
        self.controller = controller
        self.render_mode = render_mode
        self.render_size = render_size
        if reward == "paired" and not self.budget.deterministic:
            raise InputError(f"reward='paired': needs a deterministic budget, got {self.budget.to_dict()}")
        self.targets, with_generated = resolve_targets(instances)
        if generated is not None and not with_generated:
            raise InputError(f"generated={generated!r}: applies only when instances include 'generated' "
                             "(instances='generated' or e.g. ['train', 'generated'])")
        self.generated: GeneratedSpec | None = (resolve_generated(generated, mixed=bool(self.targets))
                                                if with_generated else None)
        self._by_name = {t.name: t for t in self.targets}
        self.instance_names: tuple[str, ...] = tuple(self._by_name) + ((GENERATED,) if with_generated else ())
        self._local: dict[str, PreparedProblem] = {}
        for target in self.targets:  # in-memory and file maps: load now, so a bad map fails here
            if target.instance is None:
                self._prepare(target)

        self.action_space = action_space(self.action_knobs)
        self.observation_space = observation_space(self.action_knobs)
        self.feature_names = tuple(f.name for f in observation_features(self.action_knobs))
        self._low = self.observation_space.low.astype(np.float64)
        self._high = self.observation_space.high.astype(np.float64)
        self._planner: HABCGA | None = None
        self._started: float | None = None
        self._reset_episode_state()

    # -- instances -------------------------------------------------------------------------------
    def _prepare(self, target: Target) -> PreparedProblem:
        return prepare(target, self.config, self._local)

    def _target(self, name: Any) -> Target:
        if isinstance(name, str) and name in self._by_name:
            return self._by_name[name]
        from habc_gym.instances import INSTANCE_NAMES

        if isinstance(name, str) and name in INSTANCE_NAMES:
            return repo_target(name)
        raise InputError(f"options['instance']={name!r}: expected one of the configured instances "
                         f"({', '.join(self.instance_names)}) or a repository instance name")

    # -- episode ---------------------------------------------------------------------------------
    def _reset_episode_state(self) -> None:
        self._name: str | None = None
        self._prepared: PreparedProblem | None = None
        self._scale = 1.0
        self._best_hist: list[float] = []
        self._rates = np.zeros(5, dtype=np.float64)
        self._last_action = np.zeros(len(self.action_knobs), dtype=np.float64)
        self._last_applied: dict[str, float] = {}
        self._settings: dict[str, float] = {}
        self._done = False
        self._paired: PairedBaseline | None = None
        self._phi = 0.0
        #: the best path's points array and its tuple for the info, built once per best path
        self._best_path: tuple[np.ndarray | None, tuple] = (None, ())

    def _start(self, target: Target, seed: int | None, prepared: PreparedProblem | None = None) -> HABCGA:
        prepared = prepared if prepared is not None else self._prepare(target)
        planner = HABCGA(prepared.problem, self.config, self.budget, seed=seed, rng=self.np_random,
                         started=self._started)
        declared = {p.name: p for p in planner.per_generation}
        for param in self.action_knobs:
            got = declared.get(param.name)
            if got is None or (got.low, got.high, got.integer) != (param.low, param.high, param.integer):
                raise RuntimeError(f"planner parameter {param.name}: declared {got}, the action space assumes {param}")
        try:
            planner.initialise()
        except NoFeasiblePath as exc:
            raise NoFeasiblePath(f"instance {target.name}: {exc}") from exc
        self._prepared = prepared
        return planner

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Start an episode: pick an instance, build the initial population.

        Args:
            seed: seeds ``self.np_random`` (the only generator of the env and its planner).
            options: ``{"instance": name}`` to pick the instance instead of drawing it;
                ``{"started": t}``: a seconds budget counts from ``time.perf_counter()`` value ``t``
                instead of this reset (``habc_gym.plan`` under a policy: the whole call).

        Raises:
            NoFeasiblePath: see Starting State in the class docstring.
            InputError: unknown option or instance name.
        """
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"instance", "started"})
        if unknown:
            raise InputError(f"reset options: unknown key {unknown[0]!r}, expected 'instance' or 'started'")
        started = options.pop("started", None)
        if started is not None and (isinstance(started, bool) or not isinstance(started, (int, float))
                                    or not math.isfinite(started)):
            raise InputError(f"reset options: started={started!r}, expected a time.perf_counter() value")
        self._started = None if started is None else float(started)
        self._planner = None
        self._reset_episode_state()
        skipped: list[str] = []
        spec = self.generated
        if "instance" in options and isinstance(options["instance"], str) and options["instance"] == GENERATED:
            planner, target = self._start_generated(spec or resolve_generated(None, mixed=False), seed, skipped)
        elif "instance" in options:
            target = self._target(options["instance"])
            planner = self._start(target, seed)
        elif spec is not None and (not self.targets or spec.share >= 1.0 or self.np_random.random() < spec.share):
            planner, target = self._start_generated(spec, seed, skipped)
        else:
            candidates = list(self.targets)
            while True:
                index = int(self.np_random.integers(len(candidates))) if len(candidates) > 1 else 0
                target = candidates[index]
                try:
                    planner = self._start(target, seed)
                    break
                except NoFeasiblePath as exc:
                    if len(self.targets) == 1:
                        raise
                    skipped.append(target.name)
                    del candidates[index]
                    if not candidates:
                        raise NoFeasiblePath(f"none of the {len(self.targets)} configured instances could be "
                                             f"initialised: {', '.join(skipped)}") from exc
        self._planner = planner
        self._name = target.name
        assert planner.best is not None
        f0 = planner.best.objective
        self._scale = f0 if math.isfinite(f0) and f0 > 0 else 1.0
        self._best_hist = [f0]
        self._settings = planner.generation_settings
        self._last_applied = self._applied()
        self._last_action = settings_to_action(self.action_knobs, self._last_applied).astype(np.float64)
        if self.reward_name == "paired":
            self._paired = PairedBaseline(planner)
            self._phi = 0.0  # the same initial population (also when it spent the whole budget)
        info = self._get_info()
        info["skipped"] = tuple(skipped)
        info["init_seconds"] = planner.init_seconds
        return self._get_obs(), info

    def _start_generated(self, spec: GeneratedSpec, seed: int | None, skipped: list[str]) -> tuple[HABCGA, Target]:
        """Draw generated maps from ``self.np_random`` until the planner initialises on one."""
        for attempt in range(GENERATED_ATTEMPTS):
            inst = spec.draw(self.np_random)
            name = f"gen-{inst.kind}-{inst.grid.width}" + (f"-s{seed}" if seed is not None else "")
            name += f"-r{attempt}" if attempt else ""
            target = Target(name, map=inst.grid, start=inst.start, goal=inst.goal)
            try:
                return self._start(target, seed, prepare_once(target, self.config)), target
            except (NoFeasiblePath, InputError):  # no initial population, or endpoints inside min_clearance
                skipped.append(name)
        raise NoFeasiblePath(f"no initial population on {GENERATED_ATTEMPTS} generated maps: {', '.join(skipped)}")

    def _applied(self) -> dict[str, float]:
        return {p.name: self._settings[p.name] for p in self.action_knobs}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply the action's settings (ignored with ``controller="preset"``) and run one generation.

        Raises:
            habc_gym.errors.ActionError: the action is malformed or out of range.
            gymnasium.error.ResetNeeded: no episode is running.
        """
        planner = self._planner
        if planner is None:
            raise ResetNeeded("HABCGA-v0: call reset() before step()")
        if self._done:
            raise ResetNeeded("HABCGA-v0: the episode is over (budget spent): call reset()")
        settings = action_to_settings(self.action_knobs, action)
        stats = planner.step() if self.controller == "preset" else planner.step(**settings)
        self._settings = planner.generation_settings
        applied = self._applied()
        if applied != self._last_applied:
            self._last_applied = applied
            self._last_action = settings_to_action(self.action_knobs, applied).astype(np.float64)

        pop_size = max(1, len(planner.population))
        for i, name in enumerate(_OPERATORS):
            attempts = stats.get(f"{name}.attempts", 0)
            if attempts:
                self._rates[i] += RATE_SMOOTHING * (stats.get(f"{name}.successes", 0) / attempts - self._rates[i])
        self._rates[4] += RATE_SMOOTHING * (min(1.0, stats.get("restart.attempts", 0) / pop_size) - self._rates[4])

        assert planner.best is not None
        previous, current = self._best_hist[-1], planner.best.objective
        self._best_hist.append(current)
        terminated = not planner.has_next()
        self._done = terminated
        if self.reward_name == "improvement":
            reward = (previous - current) / self._scale
        elif self.reward_name == "log_improvement":
            reward = math.log(max(previous, 1e-300)) - math.log(max(current, 1e-300))
        elif self.reward_name == "paired":
            assert self._paired is not None
            phi = self._paired.potential(planner)
            reward, self._phi = phi - self._phi, phi
        else:
            reward = (self._best_hist[0] - current) / self._scale if terminated else 0.0
        info = self._get_info()
        if terminated:
            info["seconds"] = planner.seconds
        return self._get_obs(), float(reward), terminated, False, info

    # -- observation and info ----------------------------------------------------------------------
    def _get_obs(self) -> np.ndarray:
        planner = self._planner
        assert planner is not None and self._prepared is not None
        data = np.array([(ind.objective, ind.length, ind.points.shape[0], ind.stagnation, *ind.centroid())
                         for ind in planner.population])
        stag_max = max(float(self._settings.get("stag_max", 1)), 1.0)
        pop = population_features(data, stag_max)
        hist, scale = self._best_hist, self._scale
        out = np.empty(len(self._low), dtype=np.float64)
        out[0] = budget_used(planner)
        out[1] = hist[-1] / scale
        out[2] = pop[0] / scale
        out[3] = pop[1] / scale
        out[4] = (hist[-2] - hist[-1]) / scale if len(hist) > 1 else 0.0
        out[5] = (hist[max(0, len(hist) - 6)] - hist[-1]) / scale
        out[6:10] = pop[2:6]
        out[10] = pop[6] / self._prepared.straight
        out[11] = pop[7]
        out[12:_N_POP] = self._rates
        out[_N_POP:_N_POP + _N_INST] = self._prepared.descriptors
        out[_N_POP + _N_INST:] = self._last_action
        if not np.isfinite(out).all():
            out[~np.isfinite(out)] = 0.0
        np.clip(out, self._low, self._high, out=out)
        return out.astype(np.float32)

    def _get_info(self) -> dict[str, Any]:
        planner = self._planner
        assert planner is not None and planner.best is not None
        best = planner.best
        # the search scores paths exactly (exact clearances are cached per segment), so the best
        # individual's metrics are the ones ``planner.result()`` and ``habc_gym.plan`` report
        info = {
            "instance": self._name,
            "generation": planner.generation,
            "evaluations": planner.evaluations,
            "checks": planner.checks,
            "best_objective": best.objective,
            "best_path": self._path_tuple(best.points),
            "length": best.length,
            "mindis": best.mindis,
            "smoothness": best.smoothness,
            "vertices": int(best.points.shape[0]),
            "settings": dict(self._settings),
        }
        if self._paired is not None:
            info["paper_objective"] = self._paired.best_at(budget_used(planner))
            info["paper_final"] = self._paired.final
        return info

    def _path_tuple(self, points: np.ndarray) -> tuple:
        """``points`` as a tuple of ``(x, y)`` pairs, reused while the best path is the same array
        (an individual's points are read-only, so the same array holds the same path; a long
        path kept for many generations is converted once, not at every step)."""
        if self._best_path[0] is not points:
            self._best_path = (points, tuple(map(tuple, points.tolist())))
        return self._best_path[1]

    @property
    def planner(self) -> HABCGA | None:
        """The running episode's planner (None before ``reset``); read it, do not step it."""
        return self._planner

    # -- rendering, closing, pickling ---------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """``(H, W, 3)`` uint8 frame of map, population (light blue) and best path (blue) in ``rgb_array`` mode."""
        if self.render_mode is None:
            return None
        planner = self._planner
        if planner is None or self._prepared is None or planner.best is None:
            raise ResetNeeded("HABCGA-v0: call reset() before render()")
        from habc_gym.render import draw_frame

        problem = planner.problem
        return draw_frame(problem.grid, planner.best.points, [ind.points for ind in planner.population],
                          problem.start, problem.goal, size=self.render_size, base=self._prepared.map_rgb())

    def close(self) -> None:
        """End the episode and drop this env's caches (safe to call twice)."""
        self._planner = None
        self._prepared = None
        self._local = {}
        self._best_path = (None, ())

    def __getstate__(self) -> dict[str, Any]:
        """Pickle the arguments and the generator state, not the episode (reset after unpickling)."""
        state = self.__dict__.copy()
        state.update(_planner=None, _prepared=None, _local={}, _best_path=(None, ()))
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Restore a pickled env (no episode running)."""
        self.__dict__.update(state)
        self._reset_episode_state()
        for target in self.targets:
            if target.instance is None:
                self._prepare(target)

