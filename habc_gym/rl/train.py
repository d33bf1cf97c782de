"""Train an SB3 agent on ``HABCGA-v0`` (rl-zoo's ``train.py``): ``python agents/train.py --algo ppo``.

Hyperparameters come from ``configs/<algo>.yml`` (see :mod:`habc_gym.rl.hyperparams`), entry
``--env`` or ``default``; ``-n``, ``--n-envs``, ``--env-kwargs`` and ``-params`` override them.
Each run writes ``<log-folder>/<algo>/<env>_<n>/`` (``n`` the next free integer):

- ``<env>.zip``: the final model; ``best_model.zip`` and ``evaluations.npz``: the periodic
  evaluation (``--eval-freq``); ``rl_model_<steps>_steps.zip``: checkpoints (``--save-freq``);
- ``config.yml``: the resolved hyperparameters, keyed by env id (usable again with ``-conf``);
- ``args.yml``: every command-line argument, the seed included; ``command.txt``: the command;
- TensorBoard events and ``progress.csv`` (``habcga/best_objective``,
  ``habcga/relative_improvement``, the chosen settings, ``eval/*``); ``monitor/*.monitor.csv``.

The evaluation env uses the training ``env_kwargs`` (the train split by default, never the test
split unless you train on it) with seed ``seed + 100000``, reseeded before each evaluation so
every evaluation plays the same episodes, and deterministic actions.

Ctrl-C or SIGTERM (``kill PID``, for a run in the background) ends training early and saves the
model (and its card) as at the end.

Exit status 0; 2 with one line ``error: ...`` for a bad algorithm, env, config file or key, or env
keyword argument.
"""

from __future__ import annotations

import argparse
import functools
import os
import shlex
import sys
import threading
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from habc_gym.errors import HabcError, InputError
from habc_gym.rl import check_spaces
from habc_gym.rl.args import ArgParser, int_at_least, next_folder, parse_kwargs_tokens, run_main
from habc_gym.rl.hyperparams import ALGOS, algo_class, read_hyperparams, split_hyperparams, starts_at_reference

__all__ = ["EVAL_SEED_OFFSET", "build_parser", "main", "make_env", "train"]

EVAL_SEED_OFFSET = 100_000
"""The evaluation env's seed is the run's seed plus this."""
DEFAULT_ENV = "HABCGA-v0"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (rl-zoo flag names)."""
    p = ArgParser(prog="train", description="Train an SB3 agent on HABCGA-v0 (rl-zoo style).")
    p.add_argument("--algo", default="ppo", choices=ALGOS, help="RL algorithm (default ppo)")
    p.add_argument("--env", default=DEFAULT_ENV, help=f"environment id (default {DEFAULT_ENV})")
    p.add_argument("-n", "--n-timesteps", type=int_at_least(1), help="overrides n_timesteps of the config")
    p.add_argument("--seed", type=int_at_least(0), help="random seed (default: drawn and recorded in args.yml)")
    p.add_argument("-f", "--log-folder", type=Path, default=Path("logs"), help="log folder (default logs)")
    p.add_argument("--eval-freq", type=int, default=10_000,
                   help="evaluate every this many timesteps (all envs together; <= 0 disables; default 10000)")
    p.add_argument("--eval-episodes", type=int_at_least(1), default=16,
                   help="episodes per evaluation (default 16)")
    p.add_argument("--save-freq", type=int, default=-1,
                   help="checkpoint every this many timesteps (all envs together; <= 0 disables; default)")
    p.add_argument("-conf", "--conf-file", type=Path, help="hyperparameter YAML (default configs/<algo>.yml)")
    p.add_argument("--env-kwargs", nargs="+", metavar="YAML",
                   help='env keyword arguments: a YAML mapping "{instances: [B_HA], generations: 10}" '
                        "or key:value tokens (override the config's env_kwargs)")
    p.add_argument("-params", "--hyperparams", nargs="+", metavar="KEY:VALUE",
                   help="override hyperparameters, e.g. -params learning_rate:1e-3 n_steps:64")
    p.add_argument("--n-envs", type=int_at_least(1), help="number of envs (overrides n_envs of the config)")
    p.add_argument("--vec-env", choices=("dummy", "subproc"), default="dummy", help="VecEnv class (default dummy)")
    p.add_argument("-i", "--trained-agent", type=Path, help="continue training this .zip (keeps its timestep count)")
    p.add_argument("--progress", action="store_true", help="show a progress bar (tqdm/rich)")
    p.add_argument("--device", default="cpu", help="torch device (default cpu)")
    p.add_argument("--tensorboard-log", type=Path, help="TensorBoard folder (default: the run folder)")
    p.add_argument("--torch-threads", type=int_at_least(1), default=1, help="torch CPU threads (default 1)")
    p.add_argument("--verbose", type=int, choices=(0, 1, 2), default=1, help="verbosity (default 1)")
    return p


def make_env(env_id: str, **kwargs: Any) -> Any:
    """``gym.make(env_id, **kwargs)`` after ``import habc_gym`` (so the id is registered in subprocesses too)."""
    import gymnasium as gym

    import habc_gym  # noqa: F401 - registers HABCGA-v0

    return gym.make(env_id, **kwargs)


def _check_env(env_id: str, env_kwargs: Mapping[str, Any]) -> Any:
    """Make one env to check the id and kwargs; returns it (caller closes)."""
    import gymnasium as gym

    try:
        return make_env(env_id, **env_kwargs)
    except gym.error.Error as exc:
        raise InputError(f"env {env_id!r}: {' '.join(str(exc).split())[:200]}") from None
    except HabcError as exc:
        raise InputError(f"env_kwargs {dict(env_kwargs)!r}: {exc}") from None
    except TypeError as exc:
        raise InputError(f"env_kwargs {dict(env_kwargs)!r}: {' '.join(str(exc).split())[:200]}") from None


def _dump_yaml(path: Path, data: Any, flow: bool | None = None) -> None:
    path.write_text(yaml.safe_dump(data, sort_keys=False, default_flow_style=flow), encoding="utf-8")


def _plain(value: Any) -> Any:
    """YAML-safe copy of an args value (paths as strings)."""
    if isinstance(value, os.PathLike):
        return str(value)
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


@dataclass
class _Setup:
    """What a training run is made of, resolved from the command line and the config file."""

    args: argparse.Namespace
    conf_file: Path
    conf_key: str
    raw: dict[str, Any]
    meta: dict[str, Any]
    algo_kwargs: dict[str, Any]
    callbacks: list[Any]

    @property
    def env_kwargs(self) -> dict[str, Any]:
        """The env keyword arguments (the config's, updated by ``--env-kwargs``)."""
        return self.meta["env_kwargs"]


def _resolve_setup(args: argparse.Namespace) -> _Setup:
    """Read ``configs/<algo>.yml`` (or ``-conf``) and apply the command line's overrides.

    Raises:
        InputError: an unreadable config, a bad key or value, or a missing ``--trained-agent``.
    """
    conf_file = args.conf_file
    if conf_file is None:
        from habc_gym import _paths

        conf_file = _paths.configs_dir() / f"{args.algo}.yml"
    raw, conf_key = read_hyperparams(conf_file, args.env)
    raw.update(parse_kwargs_tokens(args.hyperparams, "-params"))
    if args.n_timesteps is not None:
        raw["n_timesteps"] = args.n_timesteps
    if args.n_envs is not None:
        raw["n_envs"] = args.n_envs
    cli_env_kwargs = parse_kwargs_tokens(args.env_kwargs, "--env-kwargs")
    if cli_env_kwargs:
        base = raw.get("env_kwargs") or {}
        if not isinstance(base, Mapping):
            raise InputError(f"{conf_file}: env_kwargs {base!r}, expected a mapping")
        raw["env_kwargs"] = {**base, **cli_env_kwargs}
    where = f"{conf_file} [{conf_key}]"
    meta, algo_kwargs = split_hyperparams(args.algo, raw, where=where)
    callbacks = []
    for cls, kwargs in meta["callback"]:  # made now, so that bad kwargs fail before any env is built
        try:
            callbacks.append(cls(**kwargs))
        except (TypeError, ValueError) as exc:
            raise InputError(f"{where}: callback {cls.__name__}: {' '.join(str(exc).split())[:200]}") from None
    if args.trained_agent is not None:
        if not args.trained_agent.is_file() or args.trained_agent.suffix != ".zip":
            raise InputError(f"--trained-agent {args.trained_agent}: expected an existing .zip file")
    return _Setup(args, conf_file, conf_key, raw, meta, algo_kwargs, callbacks)


def _probe(env_id: str, env_kwargs: Mapping[str, Any]) -> tuple[tuple[str, ...], Any, dict[str, Any]]:
    """Make one env to check the id and kwargs. Returns the names of the parameters its actions
    set, the action of its preset's settings (None for another env) and its policy card fields
    (:mod:`habc_gym.rl.card`)."""
    from habc_gym.rl.callbacks import reference_action
    from habc_gym.rl.card import env_card

    probe = _check_env(env_id, env_kwargs)
    try:
        env = probe.unwrapped
        params = tuple(p.name for p in getattr(env, "action_knobs", ()))
        return params, reference_action(env) if params else None, env_card(env)
    finally:
        probe.close()


def _draw_seed(seed: int | None) -> int:
    """The run's seed: the given one, or a fresh one (recorded in ``args.yml``)."""
    if seed is not None:
        return seed
    import numpy as np

    return int(np.random.SeedSequence().entropy % (2**31))


def _open_run_folder(setup: _Setup, seed: int, argv: list[str]) -> tuple[Path, dict[str, Any]]:
    """Create the run folder and write ``config.yml``, ``args.yml`` and ``command.txt``; returns the
    folder and the ``args.yml`` record (completed after training)."""
    args, meta = setup.args, setup.meta
    run = next_folder(args.log_folder / args.algo, prefix=f"{args.env}_")
    resolved = {**setup.raw, "n_timesteps": meta["n_timesteps"], "n_envs": meta["n_envs"], "policy": meta["policy"],
                "env_kwargs": setup.env_kwargs}
    _dump_yaml(run / "config.yml", {args.env: _plain(resolved)})
    record = {k: _plain(v) for k, v in vars(args).items()}
    record.update(seed=seed, conf_file=str(setup.conf_file), conf_key=setup.conf_key, run_folder=str(run))
    _dump_yaml(run / "args.yml", record, flow=False)
    command = ("python " + shlex.join(sys.argv)) if argv == sys.argv[1:] else \
        ("python -m habc_gym.rl.train " + shlex.join(argv))
    (run / "command.txt").write_text(f"{command}\n# cwd: {os.getcwd()}\n", encoding="utf-8")
    return run, record


def _make_vec_envs(setup: _Setup, seed: int, run: Path, params: tuple[str, ...]) -> tuple[Any, Any, list[Any]]:
    """The training VecEnv (with monitor files), the evaluation VecEnv (None without ``--eval-freq``)
    and the callbacks: planner logging, the seeded evaluation, checkpoints."""
    from stable_baselines3.common.callbacks import CheckpointCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from habc_gym.rl.callbacks import PlannerLogCallback, SeededEvalCallback

    args, n_envs = setup.args, setup.meta["n_envs"]
    vec_cls = SubprocVecEnv if args.vec_env == "subproc" else DummyVecEnv
    make = functools.partial(make_env, args.env)
    info_keywords = ("instance", "best_objective") if params else ()
    env = make_vec_env(make, n_envs=n_envs, seed=seed, env_kwargs=setup.env_kwargs, vec_env_cls=vec_cls,
                       monitor_dir=str(run / "monitor"), monitor_kwargs={"info_keywords": info_keywords})
    eval_env = None
    callbacks: list[Any] = [*setup.callbacks, PlannerLogCallback(params=params)]  # the config's own first
    if args.eval_freq > 0:
        eval_env = make_vec_env(make, n_envs=1, seed=seed + EVAL_SEED_OFFSET, env_kwargs=setup.env_kwargs,
                                vec_env_cls=DummyVecEnv)
        callbacks.append(SeededEvalCallback(eval_env, eval_seed=seed + EVAL_SEED_OFFSET,
                                            n_eval_episodes=args.eval_episodes,
                                            eval_freq=max(args.eval_freq // n_envs, 1), log_path=str(run),
                                            best_model_save_path=str(run), deterministic=True,
                                            verbose=args.verbose))
    if args.save_freq > 0:
        callbacks.append(CheckpointCallback(save_freq=max(args.save_freq // n_envs, 1), save_path=str(run),
                                            name_prefix="rl_model", verbose=args.verbose))
    return env, eval_env, callbacks


def _make_model(cls: Any, setup: _Setup, env: Any, seed: int, run: Path) -> Any:
    """A new model on ``env``, or the ``--trained-agent`` one to continue, logging to the run folder.

    Raises:
        InputError: the algorithm rejects the hyperparameters, or the trained agent cannot be loaded
            or does not match the env's spaces.
    """
    from stable_baselines3.common.logger import configure

    args = setup.args
    if args.trained_agent is not None:
        kwargs = {k: v for k, v in setup.algo_kwargs.items() if k != "policy_kwargs"}
        try:
            model = cls.load(args.trained_agent, env=env, device=args.device, verbose=args.verbose, **kwargs)
        except (ValueError, KeyError, TypeError) as exc:
            raise InputError(f"--trained-agent {args.trained_agent}: {' '.join(str(exc).split())[:200]}") from None
        check_spaces(model, env, args.trained_agent)
        model.set_random_seed(seed)
    else:
        try:
            model = cls(setup.meta["policy"], env, seed=seed, device=args.device, verbose=args.verbose,
                        **setup.algo_kwargs)
        except (TypeError, ValueError, AssertionError) as exc:
            raise InputError(f"{setup.conf_file} [{setup.conf_key}]: {cls.__name__} rejects the hyperparameters "
                             f"({' '.join(str(exc).split())[:200]})") from None
    formats = (["stdout"] if args.verbose else []) + ["csv", "tensorboard"]
    tb_folder = run if args.tensorboard_log is None else args.tensorboard_log / run.name
    model.set_logger(configure(str(tb_folder), formats))
    return model


def _learn(model: Any, setup: _Setup, callbacks: list[Any]) -> float:
    """Train for ``n_timesteps`` (Ctrl-C or SIGTERM stops early and keeps the model); returns
    the seconds. SIGTERM is the stop of a run in the background, where a non-interactive shell
    leaves SIGINT ignored; SIGINT is caught too. The signal only raises a flag that a callback
    reads at the next environment step, so it never interrupts the planner's compiled kernels
    (an exception raised inside one surfaces as a SystemError, not as a clean stop)."""
    import signal

    from stable_baselines3.common.callbacks import BaseCallback

    class StopOnSignal(BaseCallback):
        stop = False

        def _on_step(self) -> bool:
            return not self.stop

    flag = StopOnSignal()

    def raise_flag(signum: int, frame: Any) -> None:
        flag.stop = True

    args = setup.args
    started = time.perf_counter()
    previous = {}
    if threading.current_thread() is threading.main_thread():
        previous = {sig: signal.signal(sig, raise_flag) for sig in (signal.SIGINT, signal.SIGTERM)}
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Training and eval env are not of the same type")
        try:
            model.learn(total_timesteps=setup.meta["n_timesteps"], callback=[*callbacks, flag],
                        progress_bar=args.progress, reset_num_timesteps=args.trained_agent is None)
        except KeyboardInterrupt:  # a signal that came before the handlers were in place
            flag.stop = True
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    if flag.stop:
        print("interrupted: saving the model", file=sys.stderr)
    return time.perf_counter() - started


def train(argv: list[str]) -> Path:
    """Parse ``argv``, train, save; returns the run folder.

    Steps: resolve the configuration, check the env, draw the seed, open the run folder, build the
    envs and the model, learn, save the model and complete ``args.yml``.

    Raises:
        InputError: bad arguments, config or env kwargs.
    """
    args = build_parser().parse_args(argv)
    cls = algo_class(args.algo)
    setup = _resolve_setup(args)
    params, reference, card = _probe(args.env, setup.env_kwargs)
    if starts_at_reference(setup.meta["callback"]) and reference is None:
        raise InputError(f"callback StartAtReference: env {args.env} has no preset settings to start from")
    seed = _draw_seed(args.seed)

    import torch

    torch.set_num_threads(args.torch_threads)
    run, record = _open_run_folder(setup, seed, argv)
    env, eval_env, callbacks = _make_vec_envs(setup, seed, run, params)
    try:
        model = _make_model(cls, setup, env, seed, run)
        seconds = _learn(model, setup, callbacks)
        model.save(run / f"{args.env}.zip")
        if args.verbose:
            print(f"saved {run / (args.env + '.zip')} ({model.num_timesteps} timesteps, {seconds:.0f} s)")
        record.update(num_timesteps=int(model.num_timesteps), train_seconds=round(seconds, 1))
        _dump_yaml(run / "args.yml", record, flow=False)
        from habc_gym.rl.card import write_card

        card.update(algo=args.algo, env_id=args.env, seed=seed, num_timesteps=int(model.num_timesteps),
                    train_seconds=round(seconds, 1), run_folder=str(run))
        for saved in (run / f"{args.env}.zip", run / "best_model.zip"):
            if saved.is_file():
                write_card(saved, card)
    finally:
        env.close()
        if eval_env is not None:
            eval_env.close()
    return run


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point (``agents/train.py``, ``habc-gym train``); returns the exit status."""
    return run_main(lambda a: (train(a), 0)[1], argv)


if __name__ == "__main__":
    sys.exit(main())
