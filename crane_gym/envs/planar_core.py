"""The planar (1D) crane's part of the shared transfer core."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.envs.transfer_core import TransferCore, make_task
from crane_gym.models import planar
from crane_gym.models.actuators import make_actuator
from crane_gym.models.parameters import PRESET_ACTUATORS, make_params
from crane_gym.tasks import TransferTask

SQRT2 = float(np.sqrt(2.0))
OBSERVATION_NAMES = ("position_error", "trolley_x_dot", "theta", "theta_dot", "rope_length")


class PlanarTransferCore(TransferCore):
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
    substeps : int, optional
        RK4 steps per control period; default: enough for ``h omega <= 0.025`` (5 on the
        paper-000 rig at 50 ms, 12 on paper 001's 0.3 m rope).
    task : dict, optional
        Overrides of :class:`crane_gym.tasks.TransferTask`'s fields.
    """

    state_names = planar.STATE_NAMES
    kind = "1d"
    observation_names = OBSERVATION_NAMES
    action_dim = 1

    def __init__(
        self,
        n: int,
        preset: str = "paper000",
        params: dict[str, Any] | None = None,
        actuator: str | None = None,
        dt: float = 0.05,
        substeps: int | None = None,
        task: dict[str, Any] | None = None,
    ) -> None:
        crane = make_params(preset, params)
        self.actuator = make_actuator(PRESET_ACTUATORS[preset] if actuator is None else actuator)
        super().__init__(n, crane, dt, substeps, make_task(TransferTask, task))

    def _start(self, i: int, task: dict[str, Any]) -> None:
        self.state[i] = (0.0, 0.0, task["initial_swing"], task["initial_swing_rate"])
        self.target[i] = task["distance"]

    def _command(self, u: NDArray) -> NDArray:
        return self.actuator.command(u[:, 0], self.state, self.params, self.dt)

    def _derivative(self, y: NDArray, command: Any) -> NDArray:
        return self.actuator.derivative(y, command, self.params)

    def error_vector(self) -> NDArray:
        return self.state[:, [planar.X]] - self.target

    def trolley_velocity(self) -> NDArray:
        return self.state[:, [planar.X_DOT]]

    def swing_angle(self) -> NDArray:
        return np.abs(self.state[:, planar.THETA])

    def _amplitude_of(self, state: NDArray) -> NDArray:
        p = self.params
        return planar.swing_amplitude(
            state[:, planar.THETA], state[:, planar.THETA_DOT], p.rope_length, p.gravity
        )

    def speed_bound(self) -> float:
        p = self.params
        if self.actuator.name != "force":
            return p.max_speed
        # |x''| <= (F_max + m (l theta'^2 + g)) / M plus the pivot damping's share, with
        # |theta'| < sqrt(2) omega while the amplitude stays below 90 deg.
        accel = (
            p.max_force
            + p.payload_mass * (3.0 * p.gravity + p.rope_length * p.damping_rate * SQRT2 * p.omega)
        ) / p.trolley_mass
        return accel * self.task.time_limit

    def observation_bounds(self) -> NDArray:
        p = self.params
        v = self.speed_bound() * (1.0 + 1e-6)
        return np.array([self.travel_bound(), v, np.pi / 2, SQRT2 * p.omega, p.rope_length])

    def rope_length(self) -> NDArray:
        return np.full(self.n, self.params.rope_length)

    def observe(self) -> NDArray[np.float32]:
        """Observations, shape (n, 5), layout :data:`OBSERVATION_NAMES`."""
        s = self.state
        obs = np.column_stack(
            (
                self.error_vector()[:, 0],
                s[:, planar.X_DOT],
                s[:, planar.THETA],
                s[:, planar.THETA_DOT],
                self.rope_length(),
            )
        )
        return obs.astype(np.float32)

    def state_dict(self, i: int) -> dict[str, float]:
        """Physical state of crane ``i`` by name, SI units, ``z`` up from the pivot."""
        s = self.state[i]
        l = self.params.rope_length
        px, pz = planar.payload_position(s, l)
        pvx, pvz = planar.payload_velocity(s, l)
        return {
            "time": float(self.steps[i] * self.dt),
            "target_x": float(self.target[i, 0]),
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
