"""Gymnasium environments of overhead cranes."""

from crane_gym.envs.crane1d import Crane1DEnv, Crane1DVectorEnv
from crane_gym.envs.crane2d import Crane2DEnv, Crane2DVectorEnv

__all__ = ["Crane1DEnv", "Crane1DVectorEnv", "Crane2DEnv", "Crane2DVectorEnv"]
