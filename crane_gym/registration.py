"""Registration of the crane environments with Gymnasium (idempotent)."""

from __future__ import annotations

import gymnasium as gym

ENV_IDS = ("CraneGym/Crane1D-v0",)


def register_envs() -> None:
    """Register every crane env id; calling it again changes nothing."""
    if "CraneGym/Crane1D-v0" not in gym.registry:
        gym.register(
            id="CraneGym/Crane1D-v0",
            entry_point="crane_gym.envs.crane1d:Crane1DEnv",
            vector_entry_point="crane_gym.envs.crane1d:Crane1DVectorEnv",
        )
