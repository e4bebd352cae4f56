"""Gymnasium environments of overhead cranes."""

from crane_gym.envs.crane1d import Crane1DEnv, Crane1DVectorEnv

__all__ = ["Crane1DEnv", "Crane1DVectorEnv"]
