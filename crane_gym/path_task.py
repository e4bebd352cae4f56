"""The path task of paper 003's rig: move the head along its path to the end in a given
time, leaving as little residual vibration as possible."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from crane_gym.tasks import TransferTask, _finite_float, _finite_pair, check_options, uniform_draws

#: Reset options of the path task, with their units.
PATH_OPTIONS = {
    "move_time": "time t_f the drive has to reach the path's end [s]",
    "initial_swing": "(alpha, beta) initial swing angles [rad]",
    "initial_swing_rate": "(alpha_dot, beta_dot) initial swing rates [rad/s]",
}


@dataclass(frozen=True)
class PathTask(TransferTask):
    """Reach the end of the head's path in the move time ``t_f``, then be at rest.

    The drive obeys the action only until ``t_f``; from then on it brakes the head to a
    stop and holds it, so the swing left at ``t_f`` is the residual vibration the payload
    keeps. The position error is the path arc length still to go.

    Attributes
    ----------
    move_time_range : tuple of float
        Range the move time ``t_f`` is drawn from at reset [s] (default: paper 003's 2 s).
    position_tolerance : float
        Settled: remaining arc length ``<=`` this [m].
    speed_tolerance : float
        Settled: head speed ``<=`` this [m/s].
    swing_tolerance : float
        Settled: swing amplitude ``<=`` this [rad] (0.5 deg).
    hold_time, time_limit : float
        As for :class:`crane_gym.tasks.TransferTask` [s]; the default time limit leaves
        8 s of residual vibration after a 2 s move.

    The distance fields of :class:`~crane_gym.tasks.TransferTask` do not enter the task
    (the path is fixed by the rig's parameters); ``distance_range`` only sizes the drawn
    scene, so it defaults to a bench's extent.
    """

    distance_range: tuple[float, float] = (0.0, 0.2)
    max_distance: float = 1.0
    move_time_range: tuple[float, float] = (2.0, 2.0)
    position_tolerance: float = 0.002
    speed_tolerance: float = 0.005
    time_limit: float = 10.0

    def __post_init__(self) -> None:
        super().__post_init__()
        lo, hi = self.move_time_range
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi < self.time_limit):
            raise ValueError(
                f"move_time_range must satisfy 0 < low <= high < time_limit={self.time_limit}, "
                f"got {self.move_time_range}"
            )

    def sample(self, rng: np.random.Generator, options: dict[str, Any] | None) -> dict[str, Any]:
        """Draw a task; entries given in ``options`` replace the drawn ones (the same random
        numbers are consumed either way)."""
        options = check_options(options, PATH_OPTIONS)
        task: dict[str, Any] = {
            "move_time": float(rng.uniform(*self.move_time_range)),
            "initial_swing": (0.0, 0.0),
            "initial_swing_rate": (0.0, 0.0),
        }
        for key, value in options.items():
            task[key] = _finite_float(key, value) if key == "move_time" else _finite_pair(key, value)
        if not 0 < task["move_time"] < self.time_limit:
            raise ValueError(
                f"reset option 'move_time' must be in (0, time_limit={self.time_limit}) s, "
                f"got {task['move_time']}"
            )
        if max(abs(a) for a in task["initial_swing"]) >= math.pi / 2:
            raise ValueError(
                f"reset option 'initial_swing' angles must be within (-pi/2, pi/2) rad, "
                f"got {task['initial_swing']}"
            )
        return task

    def sample_rows(self, rngs: list[np.random.Generator]) -> dict[str, np.ndarray]:
        """Draw a task for each generator, without options, as columns (:meth:`sample`'s)."""
        lo, hi = self.move_time_range
        zeros = np.zeros((len(rngs), 2))
        return {
            "move_time": lo + (hi - lo) * uniform_draws(rngs, 1)[:, 0],
            "initial_swing": zeros,
            "initial_swing_rate": zeros.copy(),
        }
