"""The 2D crane's (trolley and girder together) part of the shared transfer core."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.envs.transfer_core import TransferCore, make_task
from crane_gym.models import gantry, spatial
from crane_gym.models.actuators import axis_accel, axis_command, make_actuator
from crane_gym.models.parameters import make_params
from crane_gym.tasks import PlaneTransferTask

OBSERVATION_NAMES = (
    "error_x",
    "error_y",
    "trolley_x_dot",
    "trolley_y_dot",
    "alpha",
    "alpha_dot",
    "beta",
    "beta_dot",
    "rope_length",
)
#: State columns observed between the position error and the rope length.
OBSERVED_STATES = [
    spatial.X_DOT,
    spatial.Y_DOT,
    spatial.ALPHA,
    spatial.ALPHA_DOT,
    spatial.BETA,
    spatial.BETA_DOT,
]
SPATIAL_ACTUATORS = ("acceleration", "velocity")
#: Actuators of the gantry presets (:data:`crane_gym.models.gantry.GANTRY_PRESETS`).
GANTRY_ACTUATORS = ("torque", "acceleration", "velocity")
BETA_LIMIT = float(np.radians(80.0))


class SpatialTransferCore(TransferCore):
    """``n`` cranes moving trolley (x) and girder (y) at once, payload on a rigid rope.

    Parameters are those of :class:`~crane_gym.envs.planar_core.PlanarTransferCore`; the
    speed and acceleration limits and the servo apply to each axis. With the point-mass
    presets (``"paper000"``, ``"paper001"``) ``actuator`` is ``"acceleration"`` (default) or
    ``"velocity"`` and the model is :mod:`crane_gym.models.spatial`. With ``"paper002"``
    the model is :mod:`crane_gym.models.gantry` (rigid-body payload, rope torsion, the
    state gains the torsion angle) and ``actuator`` is ``"torque"`` (default: motor torques
    ``T = u * max_torque`` per axis, the carts free), ``"acceleration"`` or ``"velocity"``.
    """

    state_names = spatial.STATE_NAMES
    kind = "2d"
    observation_names = OBSERVATION_NAMES
    action_dim = 2
    target_dim = 2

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
        self.gantry = preset in gantry.GANTRY_PRESETS
        allowed = GANTRY_ACTUATORS if self.gantry else SPATIAL_ACTUATORS
        if actuator is None:
            actuator = allowed[0]
        if actuator not in allowed:
            raise ValueError(
                f"unknown actuator {actuator!r} for preset {preset!r}; allowed: {', '.join(allowed)}"
            )
        self.actuator = actuator
        if self.gantry:
            crane = gantry.make_gantry_params(preset, params)
            self.state_names = gantry.STATE_NAMES
        else:
            crane = make_params(preset, params)
        super().__init__(n, crane, dt, substeps, make_task(PlaneTransferTask, task))
        self._speed_cols = [spatial.X_DOT, spatial.Y_DOT]
        self._swing_length = crane.pendulum_length if self.gantry else crane.rope_length

    def _start(self, i: int, task: dict[str, Any]) -> None:
        (a, b), (ad, bd) = task["initial_swing"], task["initial_swing_rate"]
        self.state[i] = 0.0
        self.state[i, spatial.ALPHA : spatial.BETA_DOT + 1] = (a, ad, b, bd)
        self.target[i] = task["target"]

    def _command(self, u: NDArray) -> NDArray:
        if self.actuator == "torque":
            return u * np.array([self.params.max_torque_x, self.params.max_torque_y])
        return axis_command(self.actuator, u, self.state[:, self._speed_cols], self.params, self.dt)

    def _derivative(self, y: NDArray, command: Any) -> NDArray:
        p = self.params
        if self.actuator == "torque":
            return gantry.derivative_torque(y, command[:, 0], command[:, 1], p)
        accel = axis_accel(self.actuator, y[:, self._speed_cols], command, p)
        if self.gantry:
            return gantry.derivative_stiff(y, accel[:, 0], accel[:, 1], p)
        return spatial.state_derivative(y, accel[:, 0], accel[:, 1], p.rope_length, p.gravity, p.damping_rate)

    def error_vector(self) -> NDArray:
        return self.state[:, [spatial.X, spatial.Y]] - self.target

    def trolley_velocity(self) -> NDArray:
        return self.state[:, self._speed_cols]

    def speed_bound(self) -> float:
        """Per-axis speed bound [m/s]: ``max_speed`` for the stiff drives. Under torques
        the momentum of an axis grows at most by ``F_max`` per second, and the cart moves
        faster than the momentum's share by at most the swing's part,
        ``|x'| <= F_max t_lim / M + m l (|alpha'| + |beta'|) / M``."""
        if self.actuator != "torque":
            return self.params.max_speed
        p = self.params
        rate = np.sqrt(2.0) * p.omega / np.cos(BETA_LIMIT)
        t_lim = self.task.time_limit
        bounds = [
            torque / r * t_lim / mass + p.payload_mass * p.rope_length * 2.0 * rate / mass
            for torque, r, mass in (
                (p.max_torque_x, p.drum_radius_x, p.mass_x),
                (p.max_torque_y, p.drum_radius_y, p.mass_y),
            )
        ]
        return float(max(bounds))

    def swing_angle(self) -> NDArray:
        return spatial.swing_angle(self.state[:, spatial.ALPHA], self.state[:, spatial.BETA])

    def observation_bounds(self) -> NDArray:
        p = self.params
        e, v, rate = self.travel_bound(), self.speed_bound() * (1.0 + 1e-6), np.sqrt(2.0) * p.omega
        # cos(beta)^2 alpha'^2 + beta'^2 < 2 omega^2 while the amplitude is below 90 deg.
        return np.array([e, e, v, v, np.pi / 2, rate / np.cos(BETA_LIMIT), BETA_LIMIT, rate, p.rope_length])

    def _amplitude_of(self, s: NDArray) -> NDArray:
        p = self.params
        return spatial.swing_amplitude(
            s[:, spatial.ALPHA], s[:, spatial.ALPHA_DOT], s[:, spatial.BETA], s[:, spatial.BETA_DOT],
            self._swing_length, p.gravity,
        )  # fmt: skip

    def rope_length(self) -> NDArray:
        return np.full(self.n, self.params.rope_length)

    model_range = "swing amplitude below 90 deg and |beta| below 80 deg"

    def _out_of_model(self, state: NDArray) -> NDArray:
        # Beyond 80 deg of beta the rope is nearly horizontal sideways, where the two-angle
        # representation approaches its singularity (beta = 90 deg).
        return super()._out_of_model(state) | (np.abs(state[:, spatial.BETA]) >= BETA_LIMIT)

    def observe(self) -> NDArray[np.float32]:
        """Observations, shape (n, 9), layout :data:`OBSERVATION_NAMES`."""
        s = self.state[:, OBSERVED_STATES]
        return np.column_stack((self.error_vector(), s, self.rope_length())).astype(np.float32)

    def state_dict(self, i: int) -> dict[str, float]:
        """Physical state of crane ``i`` by name, SI units, ``z`` up from the pivot."""
        s = self.state[i]
        l = self.params.rope_length
        pos, vel = spatial.payload_kinematics(s[: spatial.BETA_DOT + 1], l)
        out = {"time": float(self.steps[i] * self.dt), "target_x": float(self.target[i, 0])}
        out["target_y"] = float(self.target[i, 1])
        out.update({name: float(v) for name, v in zip(self.state_names, s)})
        out.update({"rope_length": float(l), "rope_length_dot": 0.0})
        if self.gantry:
            # The payload's angular velocity about the rope: the torsion angle's rate.
            out["torsion_dot"] = float(-s[spatial.ALPHA_DOT] * np.sin(s[spatial.BETA]))
            theta, psi = gantry.spherical_angles(s[spatial.ALPHA], s[spatial.BETA])
            out.update({"theta": float(theta), "psi": float(psi)})
        for k, axis in enumerate("xyz"):
            out[f"payload_{axis}"] = float(pos[k])
            out[f"payload_{axis}_dot"] = float(vel[k])
        return out


def linearize(params: Any, actuator: str = "acceleration") -> tuple[NDArray, NDArray]:
    """Analytic ``A`` (8x8) and ``B`` (8x2) of the 2D crane about the hanging rest state, the
    inputs in the drives' physical units; for gantry parameters (paper 002) the 9x9 and 9x2
    of :func:`crane_gym.models.gantry.linearize` about rest.

    At rest the two axes decouple (the coupling terms of :mod:`crane_gym.models.spatial`
    are all second order), so each axis is the planar crane's linearization
    (:meth:`crane_gym.models.Actuator.linearize`) on ``[x, x', alpha, alpha']`` and
    ``[y, y', beta, beta']``.
    """
    if isinstance(params, gantry.GantryCraneParams):
        return gantry.linearize(params, actuator)
    if actuator not in SPATIAL_ACTUATORS:
        raise ValueError(f"unknown actuator {actuator!r}; allowed: {', '.join(SPATIAL_ACTUATORS)}")
    a1, b1 = make_actuator(actuator).linearize(params)
    A, B = np.zeros((8, 8)), np.zeros((8, 2))
    for k, idx in enumerate(
        (
            [spatial.X, spatial.X_DOT, spatial.ALPHA, spatial.ALPHA_DOT],
            [spatial.Y, spatial.Y_DOT, spatial.BETA, spatial.BETA_DOT],
        )
    ):
        A[np.ix_(idx, idx)] = a1
        B[idx, k] = b1[:, 0]
    return A, B
