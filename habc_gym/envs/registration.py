"""Registration of ``HABCGA-v0`` with Gymnasium (run by ``import habc_gym``)."""

from __future__ import annotations

__all__ = ["ENTRY_POINT", "ENV_ID", "register_envs"]

ENV_ID = "HABCGA-v0"
"""The environment id: ``gym.make("HABCGA-v0")`` or, without importing first, ``"habc_gym:HABCGA-v0"``."""
ENTRY_POINT = "habc_gym.envs.habcga_env:HABCGAEnv"
"""Imported only when an environment is made, so registering costs no planner or OpenCV import."""


def register_envs() -> None:
    """Register :data:`ENV_ID`; does nothing when it is already registered (idempotent).

    No keyword arguments: what ``gym.make`` leaves out (the preset, the budget) the env resolves
    with :func:`habc_gym.defaults.run_settings`, as every other face does, so ``env.spec.kwargs``
    holds what the caller gave (plain names and numbers: ``env.spec.to_json()`` works). No
    ``max_episode_steps``: an episode ends with ``terminated=True`` when its budget is spent, which
    the observation shows (``budget_used``), so no TimeLimit is added.
    """
    from gymnasium.envs.registration import register, registry

    if ENV_ID in registry:
        return
    register(id=ENV_ID, entry_point=ENTRY_POINT, nondeterministic=False)
