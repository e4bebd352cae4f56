r"""The transfer task's bookkeeping for one crane, compiled: settling, the potential-based
reward, the episode endings and the info signals.

The same computation as :meth:`crane_gym.envs.transfer_core.TransferCore.step` after the
integration (:mod:`crane_gym.tasks`, :mod:`crane_gym.reward`), written for one crane at a
time so that a plant's compiled step (:mod:`crane_gym.fast`) can call it inside its loop
over cranes. Every operation is the reference's, in the reference's order, so the results
are bit-identical.

Layouts (shared with :mod:`crane_gym.fast.core`):

* ``counts`` (2, n) int64: steps taken, consecutive settled steps (-1 when not settled);
* ``episode`` (2, n) float64: the potential :math:`\Phi`, the time from which the drives
  brake and hold (a task's ``move_time``; ``inf`` otherwise);
* ``task`` float64: the entries of :data:`TASK_FIELDS` (the last is a flag: append
  ``time_left`` to the observation);
* ``out`` (len(OUT_FIELDS), n) float64: one row per entry of :data:`OUT_FIELDS`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: The task settings a compiled step reads, in order.
TASK_FIELDS = (
    "dt",
    "position_tolerance",
    "speed_tolerance",
    "swing_tolerance",
    "hold_steps",
    "max_steps",
    "swing_limit",
    "max_distance",
    "potential_floor",
    "max_speed",
    "observe_time",
)
(
    DT,
    POSITION_TOLERANCE,
    SPEED_TOLERANCE,
    SWING_TOLERANCE,
    HOLD_STEPS,
    MAX_STEPS,
    SWING_LIMIT,
    MAX_DISTANCE,
    POTENTIAL_FLOOR,
    MAX_SPEED,
    OBSERVE_TIME,
) = range(len(TASK_FIELDS))

#: What a compiled step writes per crane, in order: the step's results and the info
#: signals (booleans as 0/1; ``termination`` as an index into
#: ``("",) + crane_gym.envs.transfer_core.TERMINATIONS``).
OUT_FIELDS = (
    "reward",
    "terminated",
    "truncated",
    "termination",
    "time",
    "position_error",
    "trolley_speed",
    "swing_angle",
    "swing_amplitude",
    "settled",
    "reward_time",
    "reward_progress",
    "reward_terminal",
    "is_success",
)

(
    REWARD,
    TERMINATED,
    TRUNCATED,
    TERMINATION,
    TIME,
    POSITION_ERROR,
    TROLLEY_SPEED,
    SWING_ANGLE,
    SWING_AMPLITUDE,
    SETTLED,
    REWARD_TIME,
    REWARD_PROGRESS,
    REWARD_TERMINAL,
    IS_SUCCESS,
) = range(len(OUT_FIELDS))

#: A step's info fields, in the order its info dict holds them: every one a row of
#: :data:`OUT_FIELDS` (``termination`` as its index, the :data:`FLAG_FIELDS` as 0/1), and the
#: same keys as the numpy reference's info. The single env, the vector env and the reference
#: build their dicts from this list.
INFO_FIELDS = (
    "time",
    "position_error",
    "trolley_speed",
    "swing_angle",
    "swing_amplitude",
    "settled",
    "reward_time",
    "reward_progress",
    "reward_terminal",
    "termination",
    "is_success",
)
#: The info fields that are booleans.
FLAG_FIELDS = ("settled", "is_success")

#: Return codes of a compiled step besides a crane's index (the first that diverged).
OK = -1
BAD_ACTION = -2


@njit(cache=True, inline="always", error_model="numpy")
def holding(i: int, counts: np.ndarray, episode: np.ndarray, dt: float) -> bool:
    """Whether crane ``i``'s drives brake and hold this period (past its ``move_time``)."""
    return counts[0, i] * dt >= episode[1, i] - 1e-9


@njit(cache=True, inline="always", error_model="numpy")
def forced(force: np.ndarray, i: int) -> bool:
    """Whether an external force acts on crane ``i`` (the reference adds the force's terms
    for every crane when any has one: a zero force adds zeros, so the results agree)."""
    return (force[i, 0] != 0.0) | (force[i, 1] != 0.0) | (force[i, 2] != 0.0)


@njit(cache=True, inline="always", error_model="numpy")
def row_params(params: np.ndarray, i: int) -> np.ndarray:
    """Crane ``i``'s parameter vector: ``params`` holds one row for every crane, or one row
    per crane where the parameters differ between them (randomized per episode)."""
    return params[i] if params.shape[0] > 1 else params[0]


@njit(cache=True, inline="always", error_model="numpy")
def clip_action(u: float) -> float:
    """An action saturated to [-1, 1] (``np.clip``)."""
    return min(max(u, -1.0), 1.0)


@njit(cache=True, inline="always", error_model="numpy")
def book(
    i: int,
    position_error: float,
    speed: float,
    angle: float,
    amplitude: float,
    rope_length: float,
    counts: np.ndarray,
    episode: np.ndarray,
    task: np.ndarray,
    out: np.ndarray,
) -> None:
    """Crane ``i``'s settling, reward, endings and info after a step, from its signals."""
    dt = task[DT]
    steps = counts[0, i] + 1
    counts[0, i] = steps
    settled_now = (
        (abs(position_error) <= task[POSITION_TOLERANCE])
        & (abs(speed) <= task[SPEED_TOLERANCE])
        & (amplitude <= task[SWING_TOLERANCE])
    )
    settled_steps = counts[1, i] + 1 if settled_now else -1
    counts[1, i] = settled_steps
    phi = -(abs(position_error) + rope_length * amplitude) / task[MAX_SPEED]
    progress = phi - episode[0, i]
    episode[0, i] = phi
    settled = settled_steps >= task[HOLD_STEPS]
    swing = amplitude >= task[SWING_LIMIT]
    travel = position_error > task[MAX_DISTANCE]
    limit = swing | travel
    terminal = 0.0
    if limit:
        rest = (task[MAX_STEPS] - steps) * dt
        terminal = task[POTENTIAL_FLOOR] - phi - rest
    terminated = settled | limit
    out[REWARD, i] = progress - dt + terminal
    out[TERMINATED, i] = terminated
    out[TRUNCATED, i] = (steps >= task[MAX_STEPS]) & (not terminated)
    out[TERMINATION, i] = 1.0 if swing else (2.0 if travel else (3.0 if settled else 0.0))
    out[TIME, i] = steps * dt
    out[POSITION_ERROR, i] = position_error
    out[TROLLEY_SPEED, i] = speed
    out[SWING_ANGLE, i] = angle
    out[SWING_AMPLITUDE, i] = amplitude
    out[SETTLED, i] = settled_steps >= 0
    out[REWARD_TIME, i] = -dt
    out[REWARD_PROGRESS, i] = progress
    out[REWARD_TERMINAL, i] = terminal
    out[IS_SUCCESS, i] = settled & (not limit)


@njit(cache=True, inline="always", error_model="numpy")
def time_left(i: int, counts: np.ndarray, episode: np.ndarray, dt: float) -> float:
    """Time to the task's ``move_time`` [s], 0 after it (``inf`` without one)."""
    return max(episode[1, i] - counts[0, i] * dt, 0.0)


@njit(cache=True, inline="always", error_model="numpy")
def time_fraction(i: int, counts: np.ndarray, task: np.ndarray) -> float:
    """``time_left``, the fraction of the time limit still left."""
    return 1.0 - counts[0, i] / task[MAX_STEPS]
