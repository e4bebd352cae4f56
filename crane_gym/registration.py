"""Registration of the crane environments with Gymnasium (idempotent)."""

from __future__ import annotations

import gymnasium as gym

ENV_IDS = (
    "CraneGym/Crane1D-v0",
    "CraneGym/Crane2D-v0",
    "CraneGym/HoistCrane-v0",
    "CraneGym/PathPendulum-v0",
    "CraneGym/Crane1DFlexible-v0",
)


def register_envs() -> None:
    """Register every crane env id; calling it again changes nothing."""
    for env_id, module, name in (
        ("CraneGym/Crane1D-v0", "crane1d", "Crane1D"),
        ("CraneGym/Crane2D-v0", "crane2d", "Crane2D"),
        ("CraneGym/HoistCrane-v0", "hoist_crane", "HoistCrane"),
        ("CraneGym/Crane1DFlexible-v0", "flexible", "Crane1DFlexible"),
        ("CraneGym/PathPendulum-v0", "path_pendulum", "PathPendulum"),
    ):
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=f"crane_gym.envs.{module}:{name}Env",
                vector_entry_point=f"crane_gym.envs.{module}:{name}VectorEnv",
            )
