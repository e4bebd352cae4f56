"""Equations of motion of the 1D overhead crane (trolley, rigid massless rope, point payload).

Coordinates and sign convention (the papers' own):

* ``x`` trolley position along the rail [m], positive to the right;
* ``theta`` rope angle from the downward vertical [rad], **positive when the payload
  hangs behind the trolley** (towards ``-x``): the payload is at
  ``(x - l sin(theta), -l cos(theta))`` with ``z`` up and the pivot at ``z = 0``. A
  trolley accelerating in ``+x`` therefore swings the payload to ``theta > 0``, as in
  paper 000, eq. 1 and paper 001, eqs. 33-34.

The state vector is ``[x, x_dot, theta, theta_dot]`` with a leading batch axis: every
function takes arrays of shape ``(..., 4)``. The rope length ``l`` and its rates are
inputs, not states, so the hoisting crane reuses these equations with a prescribed
``l(t)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.fast import kinematics, pendulum
from crane_gym.models import mjcf
from crane_gym.models.drives import Drive, trolley_drive
from crane_gym.models.parameters import CraneParams
from crane_gym.models.plant import Plant

X, X_DOT, THETA, THETA_DOT = range(4)
STATE_NAMES = ("trolley_x", "trolley_x_dot", "theta", "theta_dot")


def swing_acceleration(
    theta: ArrayLike,
    theta_dot: ArrayLike,
    trolley_accel: ArrayLike,
    rope_length: ArrayLike,
    rope_length_dot: ArrayLike,
    gravity: float,
    damping_rate: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    r"""Angular acceleration of the rope for a given trolley acceleration.

    The pendulum's Lagrange equation with a moving, hoisting pivot, the nonlinear form of
    paper 000, eq. 1:

    .. math:: l \ddot\theta + 2 \dot l \dot\theta + g \sin\theta = \ddot x \cos\theta
              - l \beta \dot\theta ,

    with the pivot damping rate :math:`\beta = c / (m l^2)`.

    Parameters
    ----------
    theta, theta_dot : array_like
        Rope angle [rad] and rate [rad/s].
    trolley_accel : array_like
        Trolley acceleration :math:`\ddot x` [m/s^2].
    rope_length, rope_length_dot : array_like
        :math:`l` [m] and :math:`\dot l` [m/s].
    gravity : float
        :math:`g` [m/s^2].
    damping_rate : array_like
        :math:`\beta` [1/s].

    Returns
    -------
    ndarray
        :math:`\ddot\theta` [rad/s^2], broadcast shape of the inputs.
    """
    # crane_gym.fast.pendulum.swing (the compiled steps' own) as a ufunc, without a force.
    theta = np.asarray(theta, dtype=float)
    args = (np.sin(theta), np.cos(theta), theta_dot, rope_length, rope_length_dot, damping_rate, gravity)
    return pendulum.swing_any(trolley_accel, *args, 1.0, 0.0, 0.0)


def trolley_acceleration_under_force(
    state: ArrayLike,
    force: ArrayLike,
    params: CraneParams,
    rope_length: ArrayLike | None = None,
    rope_length_ddot: ArrayLike = 0.0,
    external_force: NDArray | None = None,
    damping_rate: ArrayLike | None = None,
) -> NDArray[np.float64]:
    r"""Trolley acceleration of the force-driven crane (paper 001, eqs. 32-33, re-derived);
    ``rope_length``, its acceleration and the pivot damping rate ``damping_rate`` default
    to the parameters' (the hoisting crane passes its own).

    Lagrange's equation for the trolley,

    .. math:: (M + m)\ddot x + D \dot x - m \frac{d^2}{dt^2}(l \sin\theta) = F ,

    with :math:`\ddot\theta` eliminated through :func:`swing_acceleration`, gives

    .. math:: \ddot x = \frac{F - D\dot x + m \sin\theta (\ddot l - l\dot\theta^2
              - g\cos\theta) - m l \beta \dot\theta \cos\theta}{M + m \sin^2\theta} .

    (With :math:`\dot l = \ddot l = \beta = 0` this is paper 001's eq. 32 solved for
    :math:`\ddot r`; the paper's OCR drops the ``D``.) The :math:`\dot l` terms cancel.
    An external force :math:`(F_x, F_z)` on the payload adds
    :math:`\sin\theta (F_x \sin\theta + F_z \cos\theta)` to the numerator: the part of it
    along the rope pulls the trolley, the rest swings the payload
    (:func:`external_swing_acceleration`).
    """
    state = np.asarray(state, dtype=float)
    p = params
    l = p.rope_length if rope_length is None else np.asarray(rope_length)
    theta = state[..., THETA]
    fx, fz = (0.0, 0.0) if external_force is None else (external_force[..., 0], external_force[..., 2])
    # crane_gym.fast.pendulum.trolley_by_force (the compiled steps' own) as a ufunc.
    return pendulum.trolley_by_force_any(
        force, state[..., X_DOT], np.sin(theta), np.cos(theta), state[..., THETA_DOT], l, rope_length_ddot,
        p.damping_rate if damping_rate is None else damping_rate,
        p.gravity, p.payload_mass, p.trolley_mass, p.trolley_friction, fx, fz,
    )  # fmt: skip


def payload_acceleration(
    state: ArrayLike,
    derivative: ArrayLike,
    rope_length: ArrayLike,
    rope_length_dot: ArrayLike = 0.0,
    rope_length_ddot: ArrayLike = 0.0,
) -> tuple[NDArray, NDArray]:
    r"""Payload acceleration ``(x'', z'')`` [m/s^2] of a state moving as ``derivative``:
    the second derivative of :func:`payload_position`,
    :math:`\ddot p_x = \ddot x - \ddot l s - 2 \dot l c \dot\theta - l (c \ddot\theta - s \dot\theta^2)`,
    :math:`\ddot p_z = -\ddot l c + 2 \dot l s \dot\theta + l (s \ddot\theta + c \dot\theta^2)`."""
    s_, d = np.asarray(state, dtype=float), np.asarray(derivative, dtype=float)
    th, thd, thdd = s_[..., THETA], s_[..., THETA_DOT], d[..., THETA_DOT]
    s, c = np.sin(th), np.cos(th)
    l, ld, ldd = rope_length, rope_length_dot, rope_length_ddot
    ax = d[..., X_DOT] - ldd * s - 2.0 * ld * c * thd - l * (c * thdd - s * thd**2)
    az = -ldd * c + 2.0 * ld * s * thd + l * (s * thdd + c * thd**2)
    return ax, az


def external_swing_acceleration(
    theta: ArrayLike, external_force: NDArray, mass: float, rope_length: ArrayLike
) -> NDArray[np.float64]:
    r"""Angular acceleration a force :math:`F = (F_x, F_y, F_z)` [N] on the payload adds:
    its generalized force :math:`Q_\theta = F \cdot \partial p / \partial\theta
    = l (-F_x \cos\theta + F_z \sin\theta)` over :math:`m l^2`. A steady horizontal force
    holds the payload at :math:`\tan\theta = -F_x / (m g)`."""
    # The force's term of crane_gym.fast.pendulum.swing: its motion terms vanish at rest.
    theta = np.asarray(theta, dtype=float)
    args = (np.sin(theta), np.cos(theta), 0.0, rope_length, 0.0, 0.0, 0.0, mass)
    return pendulum.swing_any(0.0, *args, external_force[..., 0], external_force[..., 2])


def force_for_trolley_acceleration(
    state: ArrayLike,
    trolley_accel: ArrayLike,
    params: CraneParams,
) -> NDArray[np.float64]:
    """Drive force that gives ``trolley_accel`` in ``state``: the inverse of
    :func:`trolley_acceleration_under_force` at constant rope length."""
    state = np.asarray(state, dtype=float)
    l = params.rope_length
    theta, theta_dot = state[..., THETA], state[..., THETA_DOT]
    s, c = np.sin(theta), np.cos(theta)
    m, M = params.payload_mass, params.trolley_mass
    return (
        (M + m * s**2) * np.asarray(trolley_accel)
        + params.trolley_friction * state[..., X_DOT]
        - m * s * (-l * theta_dot**2 - params.gravity * c)
        + m * l * params.damping_rate * theta_dot * c
    )


def state_derivative(state: ArrayLike, trolley_accel: ArrayLike, params: CraneParams) -> NDArray[np.float64]:
    """Time derivative of ``[x, x_dot, theta, theta_dot]`` for a given trolley acceleration
    at constant rope length."""
    state = np.asarray(state, dtype=float)
    theta_ddot = swing_acceleration(
        state[..., THETA],
        state[..., THETA_DOT],
        trolley_accel,
        params.rope_length,
        0.0,
        params.gravity,
        params.damping_rate,
    )
    out = np.empty(state.shape)
    out[..., X] = state[..., X_DOT]
    out[..., X_DOT] = trolley_accel
    out[..., THETA] = state[..., THETA_DOT]
    out[..., THETA_DOT] = theta_ddot
    return out


def payload_position(state: ArrayLike, rope_length: ArrayLike) -> tuple[NDArray, NDArray]:
    """Payload ``(x, z)`` [m], ``z`` up from the pivot."""
    state = np.asarray(state, dtype=float)
    theta = state[..., THETA]
    return state[..., X] - rope_length * np.sin(theta), -rope_length * np.cos(theta)


def payload_velocity(
    state: ArrayLike, rope_length: ArrayLike, rope_length_dot: ArrayLike = 0.0
) -> tuple[NDArray, NDArray]:
    """Payload ``(x_dot, z_dot)`` [m/s] (:func:`crane_gym.fast.kinematics.pendulum_velocity`,
    the compiled conditions' own, as ufuncs)."""
    state = np.asarray(state, dtype=float)
    args = (state[..., X_DOT], state[..., THETA], state[..., THETA_DOT], rope_length, rope_length_dot)
    return kinematics.pendulum_velocity_any(*args)


def total_energy(state: ArrayLike, params: CraneParams) -> NDArray[np.float64]:
    """Kinetic plus potential energy of trolley and payload [J] (constant rope length)."""
    state = np.asarray(state, dtype=float)
    vx, vz = payload_velocity(state, params.rope_length)
    _, z = payload_position(state, params.rope_length)
    m = params.payload_mass
    return (
        0.5 * params.trolley_mass * state[..., X_DOT] ** 2
        + 0.5 * m * (vx**2 + vz**2)
        + m * params.gravity * z
    )


def pendulum_energy(state: ArrayLike, params: CraneParams) -> NDArray[np.float64]:
    """Swing energy in the trolley's frame, ``m l^2 theta_dot^2 / 2 + m g l (1 - cos theta)``
    [J]; conserved while the trolley moves at constant speed without damping."""
    state = np.asarray(state, dtype=float)
    m, l, g = params.payload_mass, params.rope_length, params.gravity
    theta, theta_dot = state[..., THETA], state[..., THETA_DOT]
    return 0.5 * m * l**2 * theta_dot**2 + m * g * l * (1.0 - np.cos(theta))


def swing_amplitude(
    theta: ArrayLike, theta_dot: ArrayLike, rope_length: ArrayLike, gravity: float
) -> NDArray[np.float64]:
    r"""Amplitude the payload would keep swinging with if the pivot stopped now [rad].

    The exact energy equivalent of :math:`\sqrt{\theta^2 + (\dot\theta/\omega)^2}`: the
    angle :math:`A` at which the swing energy is all potential,
    :math:`\omega^2 (1 - \cos A) = \dot\theta^2/2 + \omega^2 (1 - \cos\theta)`, written
    with half-angle sines for accuracy near zero. Energies beyond the inverted position
    give :math:`\pi`.
    """
    return pendulum.amplitude_any(theta, theta_dot, rope_length, gravity)


SQRT2 = float(np.sqrt(2.0))
OBSERVATION_NAMES = ("position_error", "trolley_x_dot", "theta", "theta_dot", "rope_length")


class Crane1DPlant(Plant):
    """The 1D crane (``CraneGym/Crane1D-v0``): trolley on a rail, rigid rope, point payload.

    Driven coordinate: the trolley's ``x``, by the ``"acceleration"``, ``"velocity"`` or
    ``"force"`` drive (:mod:`crane_gym.models.drives`). Observation
    :data:`OBSERVATION_NAMES`: error to the target, trolley speed, rope angle and rate,
    rope length.
    """

    kernel = "crane1d"

    kind = "1d"
    takes_payload_forces = True
    row_methods = ("start_rows", "error", "velocity", "swing_angle", "swing_amplitude", "rope_length")
    velocity_layout = "pendulum"
    state_names = STATE_NAMES
    observation_names = OBSERVATION_NAMES
    trolley_observations = (("position_error", "trolley_x_dot", "theta", "theta_dot"),)
    observation_sensors = {
        "position_error": "position",
        "trolley_x_dot": "speed",
        "theta": "angle",
        "theta_dot": "rate",
        "rope_length": "rope_length",
    }
    axes = ("x",)
    drive_names = ("acceleration", "velocity", "force")

    def make_drives(self, actuator: str | None) -> tuple[Drive, ...]:
        return (trolley_drive(self.check_actuator(actuator), self.params),)

    def derivative(self, state: NDArray, accel: NDArray, external_force: NDArray | None = None) -> NDArray:
        out = state_derivative(state, accel[:, 0], self.params)
        if external_force is not None:
            p = self.params
            out[:, THETA_DOT] += external_swing_acceleration(
                state[:, THETA], external_force, p.payload_mass, p.rope_length
            )
        return out

    def derivative_forced(
        self,
        state: NDArray,
        command: NDArray,
        drives: tuple[Drive, ...],
        external_force: NDArray | None = None,
    ) -> NDArray:
        accel = trolley_acceleration_under_force(
            state, command[:, 0], self.params, external_force=external_force
        )
        return self.derivative(state, accel[:, None], external_force)

    def driven(self, state: NDArray) -> tuple[NDArray, NDArray]:
        return state[:, X : X + 1], state[:, X_DOT : X_DOT + 1]

    def force_for(self, state: NDArray, accel: ArrayLike) -> NDArray:
        """Drive force that gives the trolley acceleration ``accel`` in ``state`` (the force
        drive's inverse, :func:`force_for_trolley_acceleration`)."""
        return force_for_trolley_acceleration(state, accel, self.params)

    def start_rows(self, tasks: dict[str, NDArray]) -> tuple[NDArray, NDArray]:
        state = np.zeros((len(tasks["distance"]), 4))
        state[:, THETA], state[:, THETA_DOT] = tasks["initial_swing"], tasks["initial_swing_rate"]
        return state, np.asarray(tasks["distance"], dtype=float)[:, None].copy()

    def payload_velocity(self, state: NDArray, rope_length: NDArray | None = None) -> NDArray:
        vx, vz = payload_velocity(state, self.params.rope_length if rope_length is None else rope_length)
        return np.stack((vx, np.zeros_like(vx), vz), axis=-1)

    def swing_angle(self, state: NDArray) -> NDArray:
        return np.abs(state[:, THETA])

    def swing_amplitude(self, state: NDArray) -> NDArray:
        p = self.params
        return swing_amplitude(state[:, THETA], state[:, THETA_DOT], p.rope_length, p.gravity)

    def speed_bound(self, drives: tuple[Drive, ...], time_limit: float) -> float:
        p = self.params
        if drives[0].kind != "force":
            return p.max_speed
        # |x''| <= (F_max + m (l theta'^2 + g)) / M plus the pivot damping's share, with
        # |theta'| < sqrt(2) omega while the amplitude stays below 90 deg.
        accel = (
            p.max_force
            + p.payload_mass * (3.0 * p.gravity + p.rope_length * p.damping_rate * SQRT2 * p.omega)
        ) / p.trolley_mass
        return accel * time_limit

    def observation_bounds(self, drives: tuple[Drive, ...], task: Any, dt: float) -> NDArray:
        p = self.params
        speed = self.speed_bound(drives, task.time_limit)
        v = speed * (1.0 + 1e-6)
        return np.array([self.travel_bound(task, speed), v, np.pi / 2, SQRT2 * p.omega, p.rope_length])

    def observe(self, state: NDArray, error: NDArray, time_left: NDArray) -> NDArray:
        return np.column_stack(
            (error[:, 0], state[:, X_DOT], state[:, THETA], state[:, THETA_DOT], self.rope_length(state))
        )

    def state_dict(self, state: NDArray, target: NDArray) -> dict[str, float]:
        s, l = state, self.params.rope_length
        px, pz = payload_position(s, l)
        pvx, pvz = payload_velocity(s, l)
        return {
            "target_x": float(target[0]),
            "trolley_x": float(s[X]),
            "trolley_x_dot": float(s[X_DOT]),
            "rope_length": float(l),
            "rope_length_dot": 0.0,
            "payload_x": float(px),
            "payload_z": float(pz),
            "payload_x_dot": float(pvx),
            "payload_z_dot": float(pvz),
            "theta": float(s[THETA]),
            "theta_dot": float(s[THETA_DOT]),
        }

    def linearize(self, drives: tuple[Drive, ...], **point: Any) -> tuple[NDArray, NDArray]:
        """Analytic ``A`` (4x4) and ``B`` (4x1) about the hanging rest state, the input in the
        drive's physical command units. With the acceleration drive this is paper 001's
        eq. 34 (states reordered to ``[x, x', theta, theta']``)."""
        p = self.params
        g, l, b = p.gravity, p.rope_length, p.damping_rate
        A = np.zeros((4, 4))
        B = np.zeros((4, 1))
        A[0, 1] = A[2, 3] = 1.0
        A[3, 2], A[3, 3] = -g / l, -b
        drive = drives[0]
        if drive.name == "acceleration":
            B[1, 0], B[3, 0] = 1.0, 1.0 / l
        elif drive.name == "velocity":
            # x'' = (c - x') / tau, and the swing row's x'' / l.
            tau = drive.time_constant
            A[1, 1], A[3, 1] = -1.0 / tau, -1.0 / (tau * l)
            B[1, 0], B[3, 0] = 1.0 / tau, 1.0 / (tau * l)
        else:
            M, m, D = p.trolley_mass, p.payload_mass, p.trolley_friction
            row = np.array([0.0, -D / M, -m * g / M, -m * l * b / M])
            A[1] = row
            A[3] = row / l + np.array([0.0, 0.0, -g / l, -b])
            B[1, 0], B[3, 0] = 1.0 / M, 1.0 / (M * l)
        return A, B

    def mjcf(self, drives: tuple[Drive, ...], timestep: float) -> str:
        return mjcf.crane1d_xml(self.params, drives[0].name, timestep)

    def to_mujoco(self, state: NDArray, data: Any, sim: Any = None) -> None:
        data.qpos[:] = state[[X, THETA]]
        data.qvel[:] = state[[X_DOT, THETA_DOT]]

    def from_mujoco(self, data: Any, sim: Any = None) -> NDArray:
        return np.array([data.qpos[0], data.qvel[0], data.qpos[1], data.qvel[1]])
