"""Training callbacks: the reference start, planner metrics in TensorBoard, and an evaluation that sees
the same episodes each time.

:class:`StartAtReference` is the one a hyperparameter file names (``callback:``, as rl-zoo's files
name callbacks by import path), so ``agents/train.py`` and rl-zoo's own ``rl_zoo3.train`` both run
it; the others are added by ``agents/train.py`` itself.
"""

from __future__ import annotations

import math
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

__all__ = ["PlannerLogCallback", "SeededEvalCallback", "StartAtReference", "reference_action", "start_at_reference"]


def reference_action(env: Any) -> Any:
    """The action of the preset's settings of an ``HABCGA-v0`` env (a VecEnv, wrapped or not, or one
    env): what the env's knobs are set to when ``controller="preset"``; None for another env."""
    from habc_gym.envs.control import settings_to_action

    try:
        if hasattr(env, "get_attr"):  # a VecEnv: its first env stands for all (they share the kwargs)
            knobs, config = env.get_attr("action_knobs", [0])[0], env.get_attr("config", [0])[0]
        else:
            base = getattr(env, "unwrapped", env)
            knobs, config = base.action_knobs, base.config
    except AttributeError:
        return None
    return settings_to_action(knobs, {p.name: getattr(config, p.name) for p in knobs})


def start_at_reference(model: Any, action: Any) -> None:
    """Make a Gaussian actor's mean action ``action`` (to within about 1e-3) for every
    observation, to begin with: the last layer's weights shrink 100-fold and its bias becomes
    ``action``. Training then starts from the preset's settings (the baseline to beat) instead of
    the middle of every range.

    Raises:
        ValueError: a model without a Gaussian actor head (``policy.action_net``: PPO, A2C).
    """
    import torch

    head = getattr(getattr(model, "policy", None), "action_net", None)
    if not isinstance(head, torch.nn.Linear):
        raise ValueError(f"{type(model).__name__}: no Gaussian actor head (policy.action_net) to start at the "
                         "reference settings; expected PPO or A2C")
    with torch.no_grad():
        head.weight.mul_(0.01)
        head.bias.copy_(torch.as_tensor(action, dtype=head.bias.dtype))


class StartAtReference(BaseCallback):
    """Start a new PPO or A2C policy at the env preset's settings: the policy's mean action is the
    action of the settings ``controller="preset"`` plays (:func:`reference_action`), to within
    about 1e-3, for every observation (:func:`start_at_reference`), so training begins at the
    baseline to beat instead of the middle of every range.

    Applied once, when training starts (``learn`` initialises its callbacks after resetting the env
    and before the first step), and only to a model never updated: continuing a trained agent
    (``--trained-agent``) keeps its weights. It changes the weights in place and draws no random
    number, so a run is the same as one whose model was set this way before ``learn``.

    Name it in a hyperparameter file (``configs/ppo.yml``) as ``callback:
    habc_gym.rl.callbacks.StartAtReference``; ``agents/train.py`` and ``python -m rl_zoo3.train``
    both import it from there.

    Raises:
        ValueError: when training starts, an env without preset settings (not ``HABCGA-v0``) or a
            model without a Gaussian actor head (SAC).
    """

    def __init__(self, verbose: int = 0) -> None:
        """Nothing to configure: the reference comes from the training env."""
        super().__init__(verbose)
        self.reference: Any = None

    def _init_callback(self) -> None:
        if self.reference is not None or getattr(self.model, "_n_updates", 0) > 0:
            return
        reference = reference_action(self.training_env)
        if reference is None:
            raise ValueError("StartAtReference: the training env has no preset settings to start from; "
                             "expected HABCGA-v0")
        start_at_reference(self.model, reference)
        self.reference = reference
        if self.verbose:
            print(f"StartAtReference: the policy starts at the preset's action {list(map(float, reference))}")

    def _on_step(self) -> bool:
        return True


def _f0(info: Any) -> float | None:
    value = info.get("best_objective") if isinstance(info, dict) else None
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) and value > 0 else None


class PlannerLogCallback(BaseCallback):
    """Log the planner's outcome at each episode end, and the settings the agent chose.

    At the end of each training episode it records (means over the episodes of a logging period):

    - ``habcga/best_objective``: exact ``f`` of the best path (``info["best_objective"]``);
    - ``habcga/relative_improvement``: ``(f0 - f) / f0``, with ``f0`` the exact best ``f`` of the
      episode's initial population, read from the vectorised env's ``reset_infos``;

    and at every step ``habcga/<param>`` for each applied setting in ``info["settings"]`` that the
    action controls (``p_c``, ``p_m``, ``stag_max`` ...). Environments without these info keys are
    ignored.

    Args:
        params: names of the settings to log (default: ``p_c``, ``p_m``, ``stag_max``).
        verbose: SB3 verbosity.
    """

    def __init__(self, params: tuple[str, ...] = ("p_c", "p_m", "stag_max"), verbose: int = 0) -> None:
        """Remember which settings to log."""
        super().__init__(verbose)
        self.params = tuple(params)
        self._start: list[float | None] = []
        self.episodes = 0

    def _reset_f0(self, index: int) -> float | None:
        reset_infos = getattr(self.training_env, "reset_infos", None)
        if reset_infos is None or index >= len(reset_infos):
            return None
        return _f0(reset_infos[index])

    def _on_training_start(self) -> None:
        self._start = [self._reset_f0(i) for i in range(self.training_env.num_envs)]

    def _on_step(self) -> bool:
        infos = self.locals.get("infos", ())
        dones = self.locals.get("dones", ())
        for i, (info, done) in enumerate(zip(infos, dones, strict=False)):
            settings = info.get("settings")
            if isinstance(settings, dict):
                for name in self.params:
                    if name in settings:
                        self.logger.record_mean(f"habcga/{name}", float(settings[name]))
            if not done:
                continue
            final = _f0(info)
            if final is not None:
                self.episodes += 1
                self.logger.record_mean("habcga/best_objective", final)
                start = self._start[i] if i < len(self._start) else None
                if start is not None:
                    self.logger.record_mean("habcga/relative_improvement", (start - final) / start)
                self.logger.record("habcga/episodes", self.episodes)
            if i < len(self._start):
                self._start[i] = self._reset_f0(i)
        return True


class SeededEvalCallback(EvalCallback):
    """SB3's ``EvalCallback`` that reseeds the evaluation env before each evaluation.

    Every evaluation then plays the same episodes (instances and planner seeds follow from
    ``eval_seed``), so ``best_model.zip`` is chosen on a fixed set rather than on whichever
    episodes came up. It also records ``eval/best_objective``, the mean exact ``f`` of the
    evaluation episodes' best paths.

    Args:
        eval_env: the evaluation env (a VecEnv of Monitor-wrapped envs).
        eval_seed: seed given to ``eval_env.seed`` before each evaluation.
        **kwargs: the arguments of :class:`stable_baselines3.common.callbacks.EvalCallback`.
    """

    def __init__(self, eval_env: Any, eval_seed: int, **kwargs: Any) -> None:
        """Store the seed; see EvalCallback for the rest."""
        super().__init__(eval_env, **kwargs)
        self.eval_seed = int(eval_seed)

    def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        super()._log_success_callback(locals_, globals_)
        if locals_.get("done"):
            final = _f0(locals_.get("info"))
            if final is not None:
                self.logger.record_mean("eval/best_objective", final)

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            self.eval_env.seed(self.eval_seed)
        return super()._on_step()
