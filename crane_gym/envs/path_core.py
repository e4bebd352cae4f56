"""Paper 003's rig (head on a prescribed path, string length tied to the head's travel)
as a part of the shared transfer core."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.envs.transfer_core import TransferCore, make_task
from crane_gym.models import path, spatial
from crane_gym.models.actuators import axis_command
from crane_gym.path_task import PathTask

OBSERVATION_NAMES = (
    "path_error",
    "path_speed",
    "alpha",
    "alpha_dot",
    "beta",
    "beta_dot",
    "rope_length",
    "rope_length_dot",
    "time_left",
)
BETA_LIMIT = float(np.radians(80.0))


class PathTransferCore(TransferCore):
    """``n`` heads moving along paper 003's path, each carrying a pendulum whose string
    length follows the head's travel.

    Parameters
    ----------
    n : int
        Number of rigs.
    params : dict, optional
        Overrides of :class:`crane_gym.models.path.PathPendulumParams`'s fields.
    dt : float
        Control period [s].
    substeps : int, optional
        RK4 steps per control period; default: enough for ``h omega <= 0.025`` at the
        shortest string length.
    task : dict, optional
        Overrides of :class:`crane_gym.path_task.PathTask`'s fields.

    The drive is the ``"acceleration"`` drive along the path: the tangential head
    acceleration ``a = clip(u max_accel, ...)`` (clipped so that ``|R zeta'| <= max_speed``
    at the period's end), ``zeta'' = a / R``. From the move time ``t_f`` on, the action is
    ignored and the drive brakes the head (at up to ``max_accel``) to a stop and holds it.
    """

    state_names = path.STATE_NAMES
    kind = "path"
    observation_names = OBSERVATION_NAMES
    action_dim = 1
    actuator = "acceleration"
    model_range = "swing amplitude below 90 deg and |beta| below 80 deg"

    def __init__(
        self,
        n: int,
        params: dict[str, Any] | None = None,
        dt: float = 0.02,
        substeps: int | None = None,
        task: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(n, path.make_params(params), dt, substeps, make_task(PathTask, task))
        self.move_time = np.zeros(n)

    # -- hooks -----------------------------------------------------------------------------
    def _start(self, i: int, task: dict[str, Any]) -> None:
        (a, b), (ad, bd) = task["initial_swing"], task["initial_swing_rate"]
        self.state[i] = (0.0, 0.0, a, ad, b, bd)
        self.target[i] = self.params.path_angle
        self.move_time[i] = task["move_time"]

    def drive_active(self) -> NDArray[np.bool_]:
        """Whether each drive still obeys the action in the coming period (``t < t_f``)."""
        return self.steps * self.dt < self.move_time - 1e-9

    def _command(self, u: NDArray) -> NDArray:
        p = self.params
        speed = p.radius * self.state[:, path.ZETA_DOT]
        accel = axis_command("acceleration", u[:, 0], speed, p, self.dt)
        brake = np.clip(-speed / self.dt, -p.max_accel, p.max_accel)
        return np.where(self.drive_active(), accel, brake) / p.radius

    def _derivative(self, y: NDArray, command: Any) -> NDArray:
        return path.state_derivative(y, command, self.params)

    def error_vector(self) -> NDArray:
        return self.params.radius * (self.state[:, [path.ZETA]] - self.target)

    def trolley_velocity(self) -> NDArray:
        return self.params.radius * self.state[:, [path.ZETA_DOT]]

    def swing_angle(self) -> NDArray:
        return spatial.swing_angle(self.state[:, path.ALPHA], self.state[:, path.BETA])

    def _amplitude_of(self, state: NDArray) -> NDArray:
        return path.swing_amplitude(state, self.params)

    def rope_length(self) -> NDArray:
        return path.string_length(self.state[:, path.ZETA], self.state[:, path.ZETA_DOT], 0.0, self.params)[0]

    def travel_bound(self) -> float:
        return self.params.path_length + self.speed_bound() * self.task.time_limit

    def observation_bounds(self) -> NDArray:
        p = self.params
        e, v = self.travel_bound(), self.speed_bound() * (1.0 + 1e-6)
        # cos(beta)^2 alpha'^2 + beta'^2 < 2 g / l <= 2 omega^2 while the amplitude is below 90 deg.
        rate = math.sqrt(2.0) * p.omega
        return np.array(
            [
                e, v, np.pi / 2, rate / np.cos(BETA_LIMIT), BETA_LIMIT, rate,
                p.max_length, math.sqrt(2.0) * v, self.task.move_time_range[1],
            ]
        )  # fmt: skip

    def _out_of_model(self, state: NDArray) -> NDArray:
        # Near |beta| = 90 deg the two-angle representation approaches its singularity.
        return super()._out_of_model(state) | (np.abs(state[:, path.BETA]) >= BETA_LIMIT)

    # -- observation and state ---------------------------------------------------------------
    def observe(self) -> NDArray[np.float32]:
        """Observations, shape (n, 9), layout :data:`OBSERVATION_NAMES`."""
        s = self.state
        l, ld, _ = path.string_length(s[:, path.ZETA], s[:, path.ZETA_DOT], 0.0, self.params)
        time_left = np.maximum(self.move_time - self.steps * self.dt, 0.0)
        cols = [path.ALPHA, path.ALPHA_DOT, path.BETA, path.BETA_DOT]
        return np.column_stack(
            (self.error_vector()[:, 0], self.trolley_velocity()[:, 0], s[:, cols], l, ld, time_left)
        ).astype(np.float32)

    def state_dict(self, i: int) -> dict[str, float]:
        """Physical state of rig ``i`` by name, SI units, ``z`` up from the head's plane; the
        head is reported as the trolley (``trolley_x``, ``trolley_y`` and their rates)."""
        s = self.state[i]
        p = self.params
        l, ld, _ = path.string_length(s[path.ZETA], s[path.ZETA_DOT], 0.0, p)
        sp = path.spatial_state(s, p)
        pos, vel = path.payload_kinematics(s, p)
        out = {
            "time": float(self.steps[i] * self.dt),
            "target_path_angle": float(self.target[i, 0]),
            "target_x": float(p.radius * (1.0 - math.cos(self.target[i, 0]))),
            "target_y": float(p.radius * math.sin(self.target[i, 0])),
            "move_time": float(self.move_time[i]),
        }
        out.update({name: float(v) for name, v in zip(self.state_names, s)})
        for name in ("trolley_x", "trolley_x_dot", "trolley_y", "trolley_y_dot"):
            out[name] = float(sp[spatial.STATE_NAMES.index(name)])
        out.update({"rope_length": float(l), "rope_length_dot": float(ld)})
        for k, axis in enumerate("xyz"):
            out[f"payload_{axis}"] = float(pos[k])
            out[f"payload_{axis}_dot"] = float(vel[k])
        return out
