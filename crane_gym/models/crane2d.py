r"""Equations of motion of the overhead crane whose trolley (x) and girder (y) move together:
a spherical pendulum, point payload, on a pivot moving in the horizontal plane.

Swing representation: two projected angles, singularity-free at the hanging position
(the spherical angles of papers 002 and 003 lose the azimuth there):

* ``alpha``: swing in the x-z plane, positive when the payload hangs behind the trolley in
  ``-x`` (the 1D crane's ``theta``);
* ``beta``: swing out of that plane, positive when the payload hangs towards ``-y``.

The payload sits at ``P + l (-sin(alpha) cos(beta), -sin(beta), -cos(alpha) cos(beta))``
with ``P = (x, y, 0)`` the pivot, ``z`` up. The representation is singular only at
``beta = +-pi/2`` (rope horizontal in y), far outside a crane's motion.

Lagrange's equations (derived in ``tests/test_crane2d.py`` with sympy and compared
with these functions), with pivot accelerations :math:`\ddot x, \ddot y`, rope length
:math:`l(t)` and pivot damping rate :math:`\beta_d = c/(m l^2)`:

.. math::

    l \cos\beta\, \ddot\alpha + 2 \dot l \cos\beta\, \dot\alpha - 2 l \sin\beta\, \dot\alpha
    \dot\beta + g \sin\alpha = \ddot x \cos\alpha - l \beta_d \cos\beta\, \dot\alpha

    l \ddot\beta + 2 \dot l \dot\beta + l \sin\beta \cos\beta\, \dot\alpha^2
    + g \cos\alpha \sin\beta = \ddot y \cos\beta - \ddot x \sin\alpha \sin\beta
    - l \beta_d \dot\beta

With ``beta = 0`` and ``y`` held the first is the 1D crane's
:func:`crane_gym.models.crane1d.swing_acceleration`. State vector:
``[x, x_dot, y, y_dot, alpha, alpha_dot, beta, beta_dot]`` with a leading batch axis.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.fast import kinematics, spherical
from crane_gym.models import mjcf
from crane_gym.models.crane1d import Crane1DPlant
from crane_gym.models.drives import Drive, trolley_drive
from crane_gym.models.forced import PointPayloadForces
from crane_gym.models.plant import Plant

X, X_DOT, Y, Y_DOT, ALPHA, ALPHA_DOT, BETA, BETA_DOT = range(8)
STATE_NAMES = (
    "trolley_x",
    "trolley_x_dot",
    "trolley_y",
    "trolley_y_dot",
    "alpha",
    "alpha_dot",
    "beta",
    "beta_dot",
)


def swing_accelerations(
    alpha: ArrayLike,
    alpha_dot: ArrayLike,
    beta: ArrayLike,
    beta_dot: ArrayLike,
    accel_x: ArrayLike,
    accel_y: ArrayLike,
    rope_length: ArrayLike,
    rope_length_dot: ArrayLike,
    gravity: float,
    damping_rate: ArrayLike = 0.0,
) -> tuple[NDArray, NDArray]:
    """``(alpha_ddot, beta_ddot)`` [rad/s^2] from the module's equations (those of
    :mod:`crane_gym.fast.spherical`, which the compiled steps inline, as ufuncs; the
    rope's rate enters as the damping rate ``2 l' / l``)."""
    l = rope_length
    args = (
        accel_x, accel_y, np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta), alpha_dot, beta_dot,
        0.0, 0.0, 0.0, gravity, l, 2.0 * rope_length_dot / l + damping_rate, 1.0,
    )  # fmt: skip
    return spherical.swing_any(*args)


def state_derivative(
    state: ArrayLike,
    accel_x: ArrayLike,
    accel_y: ArrayLike,
    rope_length: float,
    gravity: float,
    damping_rate: float = 0.0,
) -> NDArray[np.float64]:
    """Time derivative of the state for given pivot accelerations at constant rope length."""
    s = np.asarray(state, dtype=float)
    add, bdd = swing_accelerations(
        s[..., ALPHA],
        s[..., ALPHA_DOT],
        s[..., BETA],
        s[..., BETA_DOT],
        accel_x,
        accel_y,
        rope_length,
        0.0,
        gravity,
        damping_rate,
    )
    out = np.empty(s.shape)
    out[..., X] = s[..., X_DOT]
    out[..., X_DOT] = accel_x
    out[..., Y] = s[..., Y_DOT]
    out[..., Y_DOT] = accel_y
    out[..., ALPHA] = s[..., ALPHA_DOT]
    out[..., ALPHA_DOT] = add
    out[..., BETA] = s[..., BETA_DOT]
    out[..., BETA_DOT] = bdd
    return out


def rope_direction(alpha: ArrayLike, beta: ArrayLike) -> NDArray[np.float64]:
    """Unit vector from the pivot to the payload, shape (..., 3)."""
    sa, ca = np.sin(alpha), np.cos(alpha)
    sb, cb = np.sin(beta), np.cos(beta)
    return np.stack((-sa * cb, -sb * np.ones_like(sa), -ca * cb), axis=-1)


def payload_kinematics(state: ArrayLike, rope_length: ArrayLike, rope_length_dot: ArrayLike = 0.0):
    """Payload position and velocity, each shape (..., 3) [m, m/s], ``z`` up from the pivot."""
    s = np.asarray(state, dtype=float)
    a, ad, b, bd = s[..., ALPHA], s[..., ALPHA_DOT], s[..., BETA], s[..., BETA_DOT]
    pivot = np.stack((s[..., X], s[..., Y], np.zeros_like(a)), axis=-1)
    # The velocity: crane_gym.fast.kinematics.spherical_velocity (the compiled conditions'
    # own), as ufuncs.
    args = (s[..., X_DOT], s[..., Y_DOT], a, ad, b, bd, rope_length, rope_length_dot)
    velocity = np.stack(np.broadcast_arrays(*kinematics.spherical_velocity_any(*args)), axis=-1)
    return pivot + np.asarray(rope_length)[..., None] * rope_direction(a, b), velocity


def payload_acceleration(
    state: ArrayLike,
    derivative: ArrayLike,
    rope_length: ArrayLike,
    rope_length_dot: ArrayLike = 0.0,
    rope_length_ddot: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    r"""Payload acceleration, shape (..., 3) [m/s^2], of a state moving as ``derivative``
    (its time derivative, the same layout):
    :math:`\ddot p = \ddot P + \ddot l u + 2 \dot l \dot u + l \ddot u` with
    :math:`u` the :func:`rope_direction` and
    :math:`\ddot u = u_\alpha \ddot\alpha + u_\beta \ddot\beta + u_{\alpha\alpha}
    \dot\alpha^2 + 2 u_{\alpha\beta} \dot\alpha \dot\beta + u_{\beta\beta} \dot\beta^2`."""
    s, d = np.asarray(state, dtype=float), np.asarray(derivative, dtype=float)
    a, ad, b, bd = s[..., ALPHA], s[..., ALPHA_DOT], s[..., BETA], s[..., BETA_DOT]
    add, bdd = d[..., ALPHA_DOT], d[..., BETA_DOT]
    sa, ca = np.sin(a), np.cos(a)
    sb, cb = np.sin(b), np.cos(b)
    zero = np.zeros_like(a)
    u = np.stack((-sa * cb, -sb + zero, -ca * cb), axis=-1)
    du = np.stack((-ca * cb * ad + sa * sb * bd, -cb * bd, sa * cb * ad + ca * sb * bd), axis=-1)
    # u_a add + u_b bdd, then u_aa ad^2 + 2 u_ab ad bd + u_bb bd^2.
    ddu = np.stack(
        (
            -ca * cb * add + sa * sb * bdd + sa * cb * ad**2 + 2.0 * ca * sb * ad * bd + sa * cb * bd**2,
            -cb * bdd + sb * bd**2,
            sa * cb * add + ca * sb * bdd + ca * cb * ad**2 - 2.0 * sa * sb * ad * bd + ca * cb * bd**2,
        ),
        axis=-1,
    )
    pivot = np.stack((d[..., X_DOT], d[..., Y_DOT], zero), axis=-1)
    l = np.asarray(rope_length, dtype=float)[..., None]
    ld = np.asarray(rope_length_dot, dtype=float)[..., None]
    ldd = np.asarray(rope_length_ddot, dtype=float)[..., None]
    return pivot + ldd * u + 2.0 * ld * du + l * ddu


def plane_forced_accelerations(
    state: NDArray,
    force: NDArray,
    p0: NDArray,
    params: Any,
    mass_x: float,
    mass_y: float,
    external_force: NDArray | None = None,
) -> NDArray[np.float64]:
    """Trolley and girder accelerations (n, 2) [m/s^2] under the drive forces ``force``
    (n, 2) [N], given the payload's acceleration ``p0`` (n, 3) at zero pivot acceleration:
    :meth:`Crane2DPlant.derivative_forced`'s 2x2 system by Cramer's rule."""
    m, D = params.payload_mass, params.trolley_friction
    wx = np.sin(state[:, ALPHA]) * np.cos(state[:, BETA])
    wy = np.sin(state[:, BETA])
    rx = force[:, 0] - D * state[:, X_DOT] - m * p0[:, 0]
    ry = force[:, 1] - D * state[:, Y_DOT] - m * p0[:, 1]
    if external_force is not None:
        rx = rx + external_force[:, 0]
        ry = ry + external_force[:, 1]
    a11 = mass_x + m * wx * wx
    a22 = mass_y + m * wy * wy
    a12 = m * wx * wy
    det = a11 * a22 - a12 * a12
    return np.column_stack(((rx * a22 - a12 * ry) / det, (a11 * ry - a12 * rx) / det))


def swing_energy_rate(
    alpha: ArrayLike, alpha_dot: ArrayLike, beta: ArrayLike, beta_dot: ArrayLike
) -> tuple[NDArray, NDArray]:
    """``(1 - cos(alpha) cos(beta), cos(beta)^2 alpha_dot^2 + beta_dot^2)``: the swing's
    height factor and squared angular speed."""
    return (
        1.0 - np.cos(alpha) * np.cos(beta),
        np.cos(beta) ** 2 * np.asarray(alpha_dot) ** 2 + np.asarray(beta_dot) ** 2,
    )


def pendulum_energy(state: ArrayLike, rope_length: float, mass: float, gravity: float) -> NDArray:
    """Swing energy in the pivot's frame [J]; conserved at constant pivot velocity."""
    s = np.asarray(state, dtype=float)
    height, speed2 = swing_energy_rate(s[..., ALPHA], s[..., ALPHA_DOT], s[..., BETA], s[..., BETA_DOT])
    return mass * (0.5 * rope_length**2 * speed2 + gravity * rope_length * height)


def swing_amplitude(
    alpha: ArrayLike,
    alpha_dot: ArrayLike,
    beta: ArrayLike,
    beta_dot: ArrayLike,
    rope_length: ArrayLike,
    gravity: float,
) -> NDArray[np.float64]:
    """Angle from the vertical at which the swing energy would be all potential [rad]: the
    spherical pendulum's version of :func:`crane_gym.models.crane1d.swing_amplitude` (equal
    to it when ``beta = 0``)."""
    return spherical.amplitude_any(np.cos(alpha), alpha_dot, np.cos(beta), beta_dot, rope_length, gravity)


def swing_angle(alpha: ArrayLike, beta: ArrayLike) -> NDArray[np.float64]:
    """Angle between the rope and the downward vertical [rad]."""
    return spherical.angle_any(np.cos(alpha), np.cos(beta))


def external_swing_accelerations(
    alpha: ArrayLike, beta: ArrayLike, external_force: NDArray, mass: float, rope_length: ArrayLike
) -> tuple[NDArray, NDArray]:
    r"""``(alpha_ddot, beta_ddot)`` a force :math:`F` [N] on the payload adds: the generalized
    forces :math:`Q_\alpha = l \cos\beta (-F_x \cos\alpha + F_z \sin\alpha)` and
    :math:`Q_\beta = l (F_x \sin\alpha \sin\beta - F_y \cos\beta + F_z \cos\alpha \sin\beta)`
    over the swing's inertias :math:`m l^2 \cos^2\beta` and :math:`m l^2`."""
    # The force's terms of crane_gym.fast.spherical.swing: its motion terms vanish at rest.
    args = (
        0.0, 0.0, np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta), 0.0, 0.0,
        external_force[..., 0], external_force[..., 1], external_force[..., 2], 0.0, rope_length, 0.0, mass,
    )  # fmt: skip
    return spherical.swing_any(*args)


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
OBSERVED_STATES = [X_DOT, Y_DOT, ALPHA, ALPHA_DOT, BETA, BETA_DOT]
#: Largest |beta| of the model: near 90 deg the two-angle representation approaches its
#: singularity (the rope horizontal sideways).
BETA_LIMIT = float(np.radians(80.0))


class Crane2DPlant(PointPayloadForces, Plant):
    """The 2D crane (``CraneGym/Crane2D-v0``): trolley (``x``) and girder (``y``) moving
    together, the payload a point mass on a rigid rope (a spherical pendulum).

    Driven coordinates ``x`` and ``y``, each by the ``"acceleration"``, ``"velocity"`` or
    ``"force"`` drive with the per-axis limits of
    :class:`~crane_gym.models.parameters.CraneParams`; the force drive pushes the trolley
    (``trolley_mass``) along ``x`` and girder and trolley (``girder_mass`` more) along
    ``y``, and the payload's reaction comes from :mod:`crane_gym.models.forced`.
    """

    kernel = "crane2d"

    kind = "2d"
    takes_payload_forces = True
    row_methods = ("start_rows", "error", "velocity", "swing_angle", "swing_amplitude", "rope_length")
    velocity_layout = "spherical"
    state_names = STATE_NAMES
    observation_names = OBSERVATION_NAMES
    trolley_observations = (
        ("error_x", "trolley_x_dot", "alpha", "alpha_dot"),
        ("error_y", "trolley_y_dot", "beta", "beta_dot"),
    )
    observation_sensors = {
        **{error: "position" for error in ("error_x", "error_y")},
        **{speed: "speed" for speed in ("trolley_x_dot", "trolley_y_dot")},
        **{angle: "angle" for angle in ("alpha", "beta")},
        **{rate: "rate" for rate in ("alpha_dot", "beta_dot")},
        "rope_length": "rope_length",
    }
    axes = ("x", "y")
    drive_names = ("acceleration", "velocity", "force")
    model_range = "swing amplitude below 90 deg and |beta| below 80 deg"

    @property
    def swing_length(self) -> float:
        """Length of the simple pendulum the swing amplitude is measured on [m]."""
        return self.params.rope_length

    def shortest_swing_length(self) -> float:
        return self.swing_length

    def make_drives(self, actuator: str | None) -> tuple[Drive, ...]:
        drive = trolley_drive(self.check_actuator(actuator), self.params)
        return drive, drive

    def derivative(self, state: NDArray, accel: NDArray, external_force: NDArray | None = None) -> NDArray:
        p = self.params
        out = state_derivative(state, accel[:, 0], accel[:, 1], p.rope_length, p.gravity, p.damping_rate)
        if external_force is not None:
            add, bdd = external_swing_accelerations(
                state[:, ALPHA], state[:, BETA], external_force, p.payload_mass, p.rope_length
            )
            out[:, ALPHA_DOT] += add
            out[:, BETA_DOT] += bdd
        return out

    def driven(self, state: NDArray) -> tuple[NDArray, NDArray]:
        return state[:, X : Y + 1 : 2], state[:, X_DOT : Y_DOT + 1 : 2]

    def payload_acceleration(self, state: NDArray, derivative: NDArray) -> NDArray:
        return payload_acceleration(state, derivative, self.params.rope_length)

    def derivative_forced(
        self,
        state: NDArray,
        command: NDArray,
        drives: tuple[Drive, ...],
        external_force: NDArray | None = None,
    ) -> NDArray:
        r"""Both axes force-driven: :mod:`crane_gym.models.forced`'s system in closed form.
        The payload's horizontal acceleration responds to the pivot's only along the rope,
        :math:`J = w w^T` with :math:`w = (\sin\alpha \cos\beta, \sin\beta)` the rope
        direction's horizontal part, so

        .. math:: (\mathrm{diag}(M_x, M_y) + m w w^T) (\ddot x, \ddot y)
                  = F - D (\dot x, \dot y) + F_{e,xy} - m \ddot p_{0,xy} ,

        solved by Cramer's rule (``tests/test_force_drives.py`` checks it against the
        general solution)."""
        p = self.params
        n = state.shape[0]
        p0 = self.payload_acceleration(state, self.derivative(state, np.zeros((n, 2)), external_force))
        accel = plane_forced_accelerations(
            state, command, p0, p, self.axis_mass("x"), self.axis_mass("y"), external_force
        )
        return self.derivative(state, accel, external_force)

    def speed_bound(self, drives: tuple[Drive, ...], time_limit: float) -> float:
        if drives[0].kind != "force":
            return self.params.max_speed
        return self.forced_accel_bound(drives, self.params.rope_length) * time_limit

    def start_rows(self, tasks: dict[str, NDArray]) -> tuple[NDArray, NDArray]:
        swing, rate = np.asarray(tasks["initial_swing"]), np.asarray(tasks["initial_swing_rate"])
        state = np.tile(self.rest_state(), (len(swing), 1))
        state[:, ALPHA], state[:, ALPHA_DOT] = swing[:, 0], rate[:, 0]
        state[:, BETA], state[:, BETA_DOT] = swing[:, 1], rate[:, 1]
        return state, np.array(tasks["target"], dtype=float)

    def payload_velocity(self, state: NDArray, rope_length: NDArray | None = None) -> NDArray:
        return payload_kinematics(state, self.params.rope_length if rope_length is None else rope_length)[1]

    def swing_angle(self, state: NDArray) -> NDArray:
        return swing_angle(state[:, ALPHA], state[:, BETA])

    def swing_amplitude(self, state: NDArray) -> NDArray:
        s = state
        return swing_amplitude(
            s[:, ALPHA], s[:, ALPHA_DOT], s[:, BETA], s[:, BETA_DOT], self.swing_length, self.params.gravity
        )

    def out_of_model(
        self, state: NDArray, dt: float, speed_bound: float = math.inf, amplitude: NDArray | None = None
    ) -> NDArray:
        # Beyond 80 deg of beta the rope is nearly horizontal sideways, where the two-angle
        # representation approaches its singularity (beta = 90 deg).
        outside = super().out_of_model(state, dt, speed_bound, amplitude)
        return outside | (np.abs(state[:, BETA]) >= BETA_LIMIT)

    def observation_bounds(self, drives: tuple[Drive, ...], task: Any, dt: float) -> NDArray:
        p = self.params
        speed = self.speed_bound(drives, task.time_limit)
        e, v, rate = self.travel_bound(task, speed), speed * (1.0 + 1e-6), np.sqrt(2.0) * p.omega
        # cos(beta)^2 alpha'^2 + beta'^2 < 2 omega^2 while the amplitude is below 90 deg.
        return np.array([e, e, v, v, np.pi / 2, rate / np.cos(BETA_LIMIT), BETA_LIMIT, rate, p.rope_length])

    def observe(self, state: NDArray, error: NDArray, time_left: NDArray) -> NDArray:
        return np.column_stack((error, state[:, OBSERVED_STATES], self.rope_length(state)))

    def state_dict(self, state: NDArray, target: NDArray) -> dict[str, float]:
        s, l = state, self.params.rope_length
        pos, vel = payload_kinematics(s[: BETA_DOT + 1], l)
        out = {"target_x": float(target[0]), "target_y": float(target[1])}
        out.update({name: float(v) for name, v in zip(self.state_names, s)})
        out.update({"rope_length": float(l), "rope_length_dot": 0.0})
        out.update(self._extra_state(s))
        for k, axis in enumerate("xyz"):
            out[f"payload_{axis}"] = float(pos[k])
            out[f"payload_{axis}_dot"] = float(vel[k])
        return out

    def _extra_state(self, state: NDArray) -> dict[str, float]:
        return {}

    def linearize(self, drives: tuple[Drive, ...], **point: Any) -> tuple[NDArray, NDArray]:
        """Analytic ``A`` (8x8) and ``B`` (8x2) about the hanging rest state, the inputs in
        the drives' physical units.

        At rest the two axes decouple (the coupling terms of the module's equations are all
        second order), so each axis is the 1D crane's linearization
        (:meth:`~crane_gym.models.crane1d.Crane1DPlant.linearize`) on ``[x, x', alpha, alpha']``
        and ``[y, y', beta, beta']``, a force-driven axis with the mass it moves
        (:meth:`~crane_gym.models.forced.PointPayloadForces.axis_mass`).
        """
        A, B = np.zeros((8, 8)), np.zeros((8, 2))
        for k, idx in enumerate(([X, X_DOT, ALPHA, ALPHA_DOT], [Y, Y_DOT, BETA, BETA_DOT])):
            p = self.params
            if drives[k].kind == "force":  # the axis's own moved mass
                p = p.replace(trolley_mass=self.axis_mass(self.axes[k]))
            a1, b1 = Crane1DPlant(p).linearize((drives[k],))
            A[np.ix_(idx, idx)] = a1
            B[idx, k] = b1[:, 0]
        return A, B

    def mjcf(self, drives: tuple[Drive, ...], timestep: float) -> str:
        return mjcf.crane2d_xml(self.params, tuple(d.name for d in drives), timestep)

    def to_mujoco(self, state: NDArray, data: Any, sim: Any = None) -> None:
        data.qpos[:] = state[[Y, X, ALPHA, BETA]]
        data.qvel[:] = state[[Y_DOT, X_DOT, ALPHA_DOT, BETA_DOT]]

    def from_mujoco(self, data: Any, sim: Any = None) -> NDArray:
        (y, x, a, b), (yd, xd, ad, bd) = data.qpos, data.qvel
        return np.array([x, xd, y, yd, a, ad, b, bd])
