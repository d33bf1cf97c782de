"""Gymnasium face of the planner: ``HABCGA-v0``, one step = one HABC-GA generation.

``import habc_gym`` registers the id; :class:`HABCGAEnv` is imported on first use (it pulls in the
planner and OpenCV), so registering stays cheap.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from habc_gym.envs.registration import ENV_ID, register_envs

if TYPE_CHECKING:
    from habc_gym.envs.habcga_env import HABCGAEnv

__all__ = ["ENV_ID", "HABCGAEnv", "get_split", "register_envs"]


def __getattr__(name: str) -> Any:
    if name == "HABCGAEnv":
        from habc_gym.envs.habcga_env import HABCGAEnv

        return HABCGAEnv
    if name == "get_split":
        from habc_gym.envs.splits import get_split

        return get_split
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
