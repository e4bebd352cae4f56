"""Gymnasium environments of overhead cranes."""

from crane_gym.envs.crane1d import Crane1DEnv, Crane1DVectorEnv
from crane_gym.envs.crane2d import Crane2DEnv, Crane2DVectorEnv
from crane_gym.envs.hoist_crane import HoistCraneEnv, HoistCraneVectorEnv
from crane_gym.envs.path_pendulum import PathPendulumEnv, PathPendulumVectorEnv

__all__ = [
    "Crane1DEnv",
    "Crane1DVectorEnv",
    "Crane2DEnv",
    "Crane2DVectorEnv",
    "HoistCraneEnv",
    "HoistCraneVectorEnv",
    "PathPendulumEnv",
    "PathPendulumVectorEnv",
]
