"""Batched simulation of the 1D transfer shared by the single and the vector env.

Everything an env step does -- actuator mapping, integration, task, settling, reward,
observation -- lives here once, for ``n`` cranes at a time; the Gymnasium classes are thin
shells around it (the single env is ``n = 1``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.errors import SimulationDivergedError
from crane_gym.models import planar
from crane_gym.models.actuators import make_actuator
from crane_gym.models.integrators import rk4
from crane_gym.models.parameters import PRESET_ACTUATORS, make_params
from crane_gym.reward import potential
from crane_gym.tasks import TransferTask

OBSERVATION_NAMES = ("position_error", "trolley_x_dot", "theta", "theta_dot", "rope_length")


def _check_period(dt: float, substeps: int) -> None:
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= 1.0):
        raise ValueError(f"dt (control period) must be a number in (0, 1] s, got {dt!r}")
    if not (isinstance(substeps, (int, np.integer)) and 1 <= substeps <= 1000):
        raise ValueError(f"substeps must be an integer in [1, 1000], got {substeps!r}")


class PlanarTransferCore:
    """``n`` planar cranes doing rest-to-rest transfers.

    Parameters
    ----------
    n : int
        Number of cranes.
    preset : str
        Parameter preset, see :data:`crane_gym.models.parameters.PRESETS`.
    params : dict, optional
        Overrides of the preset's fields.
    actuator : str, optional
        ``"acceleration"``, ``"velocity"`` or ``"force"``; default: the preset's.
    dt : float
        Control period [s].
    substeps : int
        RK4 steps per control period.
    task : dict, optional
        Overrides of :class:`crane_gym.tasks.TransferTask`'s fields.
    """

    def __init__(
        self,
        n: int,
        preset: str = "paper000",
        params: dict[str, Any] | None = None,
        actuator: str | None = None,
        dt: float = 0.05,
        substeps: int = 5,
        task: dict[str, Any] | None = None,
    ) -> None:
        self.params = make_params(preset, params)
        self.actuator = make_actuator(PRESET_ACTUATORS[preset] if actuator is None else actuator)
        _check_period(dt, substeps)
        self.dt = float(dt)
        self.substeps = int(substeps)
        if task is not None and not isinstance(task, dict):
            raise TypeError(f"task must be a dict of TransferTask fields, got {type(task).__name__}")
        try:
            self.task = TransferTask(**(task or {}))
        except TypeError as exc:
            raise ValueError(f"bad task settings {task!r}: {exc}") from None
        self.max_steps = int(round(self.task.time_limit / self.dt))
        self.hold_steps = int(math.ceil(self.task.hold_time / self.dt - 1e-9))
        self.n = n
        self.state = np.zeros((n, 4))
        self.target = np.zeros(n)
        self.steps = np.zeros(n, dtype=np.int64)
        self.settled_steps = np.full(n, -1, dtype=np.int64)
        self.phi = np.zeros(n)

    # -- derived quantities -------------------------------------------------------------
    def position_error(self) -> NDArray[np.float64]:
        """Trolley position minus target [m]."""
        return self.state[:, planar.X] - self.target

    def swing_amplitude(self) -> NDArray[np.float64]:
        """Swing amplitude [rad]."""
        p = self.params
        return planar.swing_amplitude(
            self.state[:, planar.THETA], self.state[:, planar.THETA_DOT], p.rope_length, p.gravity
        )

    def signals(self) -> dict[str, NDArray]:
        """What the metrics read, per crane: ``time`` [s], ``position_error`` [m],
        ``trolley_speed`` [m/s], ``swing_angle`` and ``swing_amplitude`` [rad]."""
        return {
            "time": self.steps * self.dt,
            "position_error": self.position_error(),
            "trolley_speed": np.abs(self.state[:, planar.X_DOT]),
            "swing_angle": np.abs(self.state[:, planar.THETA]),
            "swing_amplitude": self.swing_amplitude(),
        }

    def _potential(self) -> NDArray[np.float64]:
        p = self.params
        return potential(self.position_error(), self.swing_amplitude(), p.rope_length, p.max_speed)

    def observe(self) -> NDArray[np.float32]:
        """Observations, shape (n, 5), layout :data:`OBSERVATION_NAMES`."""
        s = self.state
        obs = np.stack(
            (
                self.position_error(),
                s[:, planar.X_DOT],
                s[:, planar.THETA],
                s[:, planar.THETA_DOT],
                np.full(self.n, self.params.rope_length),
            ),
            axis=1,
        )
        return obs.astype(np.float32)

    # -- transitions --------------------------------------------------------------------
    def reset_one(self, i: int, rng: np.random.Generator, options: dict[str, Any] | None) -> dict[str, float]:
        """Start a new transfer for crane ``i``; returns the task drawn."""
        task = self.task.sample(rng, options)
        self.state[i] = (0.0, 0.0, task["initial_swing"], task["initial_swing_rate"])
        self.target[i] = task["distance"]
        self.steps[i] = 0
        self.settled_steps[i] = -1
        self._update_settling(np.array([i]))
        self.phi[i] = self._potential()[i]
        return task

    def _update_settling(self, idx: NDArray[np.int64]) -> None:
        settled = self.task.in_settled_set(
            self.position_error()[idx], self.state[idx, planar.X_DOT], self.swing_amplitude()[idx]
        )
        self.settled_steps[idx] = np.where(settled, self.settled_steps[idx] + 1, -1)

    def step(self, u: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray, dict[str, NDArray]]:
        """Advance all cranes by one control period under normalized actions ``u`` (n,).

        Returns reward, terminated, truncated and per-crane info arrays.
        """
        p, act = self.params, self.actuator
        command = act.command(u, self.state, p, self.dt)
        new = rk4(lambda y: act.derivative(y, command, p), self.state, self.dt, self.substeps)
        # A rope angle beyond +-pi means the payload went over the pivot: outside what a
        # rigid-rope crane model describes, and in practice the mark of a blown-up step.
        bad = ~np.all(np.isfinite(new), axis=1) | (np.abs(new[:, planar.THETA]) > np.pi)
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise SimulationDivergedError(
                f"simulation diverged at step {int(self.steps[i]) + 1} of crane {i}: state "
                f"{dict(zip(planar.STATE_NAMES, self.state[i].tolist()))} became "
                f"{new[i].tolist()} under command {float(np.asarray(command)[i])!r} (finite with "
                f"|theta| <= pi allowed); try a shorter dt or more substeps (now {self.substeps})"
            )
        self.state = new
        self.steps += 1
        self._update_settling(np.arange(self.n))
        phi = self._potential()
        progress = phi - self.phi
        self.phi = phi
        reward = progress - self.dt
        terminated = self.settled_steps >= self.hold_steps
        truncated = (self.steps >= self.max_steps) & ~terminated
        info = {
            **self.signals(),
            "settled": self.settled_steps >= 0,
            "reward_time": np.full(self.n, -self.dt),
            "reward_progress": progress,
            "is_success": terminated.copy(),
        }
        return reward, terminated, truncated, info

    def state_dict(self, i: int) -> dict[str, float]:
        """Physical state of crane ``i`` by name, SI units, ``z`` up from the pivot."""
        s = self.state[i]
        l = self.params.rope_length
        px, pz = planar.payload_position(s, l)
        pvx, pvz = planar.payload_velocity(s, l)
        return {
            "time": float(self.steps[i] * self.dt),
            "target_x": float(self.target[i]),
            "trolley_x": float(s[planar.X]),
            "trolley_x_dot": float(s[planar.X_DOT]),
            "rope_length": float(l),
            "rope_length_dot": 0.0,
            "payload_x": float(px),
            "payload_z": float(pz),
            "payload_x_dot": float(pvx),
            "payload_z_dot": float(pvz),
            "theta": float(s[planar.THETA]),
            "theta_dot": float(s[planar.THETA_DOT]),
        }


def check_actions(actions: Any, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """Validate actions: the given shape, finite; values beyond [-1, 1] saturate."""
    a = np.asarray(actions, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"action must have shape {shape}, got shape {a.shape}: {actions!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action must be finite, got {actions!r}")
    return np.clip(a, -1.0, 1.0)
