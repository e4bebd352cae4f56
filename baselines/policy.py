"""The policy interface every classical controller shares: Stable-Baselines3's ``predict``."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.envs.transfer_core import crane_kind


class Policy:
    """A controller of one crane with SB3's ``predict``; subclasses implement :meth:`act`.

    :func:`crane_gym.evaluate` (like SB3's own evaluation) calls ``predict`` with
    ``episode_start`` true on an episode's first observation, which is when planning
    controllers read the task from the observation and plan the move.
    """

    def predict(
        self,
        observation: NDArray,
        state: Any = None,
        episode_start: NDArray | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray, Any]:
        """Action for one env's ``observation``; ``state`` is passed through unchanged."""
        obs = np.asarray(observation, dtype=float).reshape(-1)
        starting = episode_start is not None and bool(np.asarray(episode_start).ravel()[0])
        return np.asarray(self.act(obs, starting), dtype=np.float32), state

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        """Normalized action for the flat observation ``obs``; ``starting`` on an episode's
        first step."""
        raise NotImplementedError


def axis_layout(env: Any, who: str, cranes: str) -> tuple[str, bool, int]:
    """Drive name, whether the crane hoists, and the number of trolley axes of a Crane2D or
    HoistCrane env, for the multi-axis controllers; ``ValueError`` naming ``who`` and the
    ``cranes`` it needs for any other env or drive."""
    base = env.unwrapped
    kind = crane_kind(env)
    if kind not in ("2d", "hoist"):
        raise ValueError(f"{who} needs a {cranes} env, got {base!r}")
    drive = getattr(base.actuator, "name", base.actuator)
    if drive not in ("acceleration", "velocity"):
        raise ValueError(f"{who} supports the acceleration and velocity drives, got {drive!r}")
    hoisting = kind == "hoist"
    return drive, hoisting, base.action_space.shape[0] - hoisting
