"""The hoisting crane's (trolley plus hoist, planar) part of the shared transfer core."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.envs.transfer_core import TransferCore, default_substeps, make_task
from crane_gym.models import hoisting
from crane_gym.models.actuators import axis_accel, axis_command
from crane_gym.models.parameters import make_params
from crane_gym.tasks import HoistTransferTask

SQRT2 = math.sqrt(2.0)
OBSERVATION_NAMES = (
    "position_error",
    "trolley_x_dot",
    "theta",
    "theta_dot",
    "rope_length",
    "rope_length_dot",
    "length_error",
)


class HoistTransferCore(TransferCore):
    """``n`` planar cranes with a hoist, carrying the payload to a target position and height.

    Parameters
    ----------
    n : int
        Number of cranes.
    preset : str
        Parameter preset (:data:`crane_gym.models.parameters.PRESETS`); the hoist limits
        are the ``hoist_*`` and ``*_rope_length`` fields.
    params : dict, optional
        Overrides of the preset's fields.
    actuator : str
        ``"acceleration"`` (default) or ``"velocity"``, for trolley and hoist alike.
    dt : float
        Control period [s].
    substeps : int, optional
        RK4 steps per period; default: enough for ``h sqrt(g / min_rope_length) <= 0.025``,
        the fastest swing the hoist can reach.
    task : dict, optional
        Overrides of :class:`crane_gym.tasks.HoistTransferTask`'s fields.
    """

    state_names = hoisting.STATE_NAMES
    observation_names = OBSERVATION_NAMES
    action_dim = 2
    target_dim = 2
    model_range = "swing amplitude below 90 deg and the rope length within its range"

    def __init__(
        self,
        n: int,
        preset: str = "paper000",
        params: dict[str, Any] | None = None,
        actuator: str = "acceleration",
        dt: float = 0.05,
        substeps: int | None = None,
        task: dict[str, Any] | None = None,
    ) -> None:
        if actuator not in hoisting.HOIST_DRIVES:
            raise ValueError(f"unknown actuator {actuator!r}; allowed: {', '.join(hoisting.HOIST_DRIVES)}")
        self.actuator = actuator
        crane = make_params(preset, params)
        spec = make_task(HoistTransferTask, task)
        lo, hi = crane.min_rope_length, crane.max_rope_length
        for name in ("initial_length_range", "target_length_range"):
            a, b = getattr(spec, name)
            if not (lo <= a and b <= hi):
                raise ValueError(
                    f"task {name} {getattr(spec, name)} must lie within the rope range "
                    f"[min_rope_length={lo}, max_rope_length={hi}] m"
                )
        if substeps is None and isinstance(dt, (int, float)) and math.isfinite(dt):
            substeps = default_substeps(dt, math.sqrt(crane.gravity / lo))
        super().__init__(n, crane, dt, substeps, spec)
        self.state[:, hoisting.L] = crane.rope_length  # cranes not yet reset hang at rest
        # A hoist braking at the end of its range may overrun it by at most one period's
        # travel; beyond that margin the state is outside the model.
        self._margin = crane.hoist_max_speed * self.dt

    def _start(self, i: int, task: dict[str, Any]) -> None:
        p = self.params
        for key in ("initial_length", "target_length"):
            if not (p.min_rope_length <= task[key] <= p.max_rope_length):
                raise ValueError(
                    f"reset option {key!r} must be within [{p.min_rope_length}, {p.max_rope_length}] m "
                    f"(min_rope_length, max_rope_length), got {task[key]}"
                )
        self.state[i] = (
            0.0,
            0.0,
            task["initial_swing"],
            task["initial_swing_rate"],
            task["initial_length"],
            0.0,
        )
        self.target[i] = (task["distance"], task["target_length"])

    def _command(self, u: NDArray) -> NDArray:
        s, p = self.state, self.params
        trolley = axis_command(self.actuator, u[:, 0], s[:, hoisting.X_DOT], p, self.dt)
        hoist = hoisting.hoist_command(
            self.actuator, u[:, 1], s[:, hoisting.L], s[:, hoisting.L_DOT], p, self.dt
        )
        return np.column_stack((trolley, hoist))

    def accelerations(self, y: NDArray, command: NDArray) -> tuple[NDArray, NDArray]:
        """Trolley and hoist accelerations [m/s^2] in states ``y`` under the held command."""
        p = self.params
        ax = axis_accel(self.actuator, y[:, hoisting.X_DOT], command[:, 0], p)
        return ax, hoisting.hoist_accel(self.actuator, y[:, hoisting.L_DOT], command[:, 1], p)

    def _derivative(self, y: NDArray, command: Any) -> NDArray:
        ax, al = self.accelerations(y, command)
        return hoisting.state_derivative(y, ax, al, self.params)

    def error_vector(self) -> NDArray:
        return self.state[:, [hoisting.X, hoisting.L]] - self.target

    def trolley_velocity(self) -> NDArray:
        return self.state[:, [hoisting.X_DOT, hoisting.L_DOT]]

    def swing_angle(self) -> NDArray:
        return np.abs(self.state[:, hoisting.THETA])

    def _amplitude_of(self, state: NDArray) -> NDArray:
        return hoisting.swing_amplitude(state, self.params)

    def _out_of_model(self, state: NDArray) -> NDArray:
        p, l = self.params, state[:, hoisting.L]
        outside = (l < p.min_rope_length - self._margin) | (l > p.max_rope_length + self._margin)
        return super()._out_of_model(state) | outside

    def observation_bounds(self) -> NDArray:
        p = self.params
        v = self.speed_bound() * (1.0 + 1e-6)
        l_hi = p.max_rope_length + self._margin
        span = l_hi - (p.min_rope_length - self._margin)
        # theta' < sqrt(2 g / l) while the amplitude at length l stays below 90 deg.
        rate = SQRT2 * math.sqrt(p.gravity / (p.min_rope_length - self._margin))
        vh = p.hoist_max_speed * (1.0 + 1e-6)
        return np.array([self.travel_bound(), v, np.pi / 2, rate, l_hi, vh, span])

    def rope_length(self) -> NDArray:
        return self.state[:, hoisting.L].copy()

    def observe(self) -> NDArray[np.float32]:
        """Observations, shape (n, 7), layout :data:`OBSERVATION_NAMES`."""
        s = self.state
        e = self.error_vector()
        cols = [hoisting.X_DOT, hoisting.THETA, hoisting.THETA_DOT, hoisting.L, hoisting.L_DOT]
        return np.column_stack((e[:, 0], s[:, cols], e[:, 1])).astype(np.float32)

    def state_dict(self, i: int) -> dict[str, float]:
        """Physical state of crane ``i`` by name, SI units, ``z`` up from the pivot."""
        s = self.state[i]
        px, pz, pvx, pvz = hoisting.payload_kinematics(s)
        out = {
            "time": float(self.steps[i] * self.dt),
            "target_x": float(self.target[i, 0]),
            "target_rope_length": float(self.target[i, 1]),
            "target_z": float(-self.target[i, 1]),
        }
        out.update({name: float(v) for name, v in zip(self.state_names, s)})
        out.update(
            {
                "payload_x": float(px),
                "payload_z": float(pz),
                "payload_x_dot": float(pvx),
                "payload_z_dot": float(pvz),
            }
        )
        return out


def linearize(
    params: Any, actuator: str = "acceleration", rope_length_dot: float = 0.0
) -> tuple[NDArray, NDArray]:
    """Analytic ``A`` (6x6) and ``B`` (6x2) of the hoisting crane about the hanging payload
    (``theta = theta' = 0``) at rope length ``params.rope_length`` and hoist speed
    ``rope_length_dot``, with trolley and hoist unaccelerated; inputs in the drives'
    physical units.

    Hoisting enters through the swing's damping-like term ``-(2 l' / l + beta) theta'``:
    paying out damps the linearized swing, reeling in excites it.
    """
    if actuator not in hoisting.HOIST_DRIVES:
        raise ValueError(f"unknown actuator {actuator!r}; allowed: {', '.join(hoisting.HOIST_DRIVES)}")
    g, l = params.gravity, params.rope_length
    X, XD, TH, THD, L, LD = range(6)
    A, B = np.zeros((6, 6)), np.zeros((6, 2))
    A[X, XD] = A[TH, THD] = A[L, LD] = 1.0
    A[THD, TH] = -g / l
    A[THD, THD] = -2.0 * rope_length_dot / l - float(hoisting.damping_rate(l, params))
    if actuator == "acceleration":
        B[XD, 0], B[THD, 0], B[LD, 1] = 1.0, 1.0 / l, 1.0
    else:
        tau = params.servo_time_constant
        A[XD, XD], A[THD, XD], A[LD, LD] = -1.0 / tau, -1.0 / (tau * l), -1.0 / tau
        B[XD, 0], B[THD, 0], B[LD, 1] = 1.0 / tau, 1.0 / (tau * l), 1.0 / tau
    return A, B
