r"""Paper 003's rig: a pendulum whose suspension head follows a prescribed planar path while
the string length changes with the head's travel.

Geometry (paper 003, eqs. 28-30, 40-45). The head moves on a circle of radius ``R``
through the path angle :math:`\zeta` (``zeta``), starting at the origin:

.. math::

    r_x = 2R\sin^2(\zeta/2) = R(1 - \cos\zeta), \qquad r_y = R\sin\zeta ,

so ``zeta`` from 0 to :math:`\pi` is the paper's semicircle from ``(0, 0)`` to ``(2R, 0)``.
The string runs over the head, so its free length follows the head's travel,

.. math:: l = l_0 + \sigma (r_x + r_y), \qquad \sigma = +1 \text{ (eq. 29) or } -1 \text{ (eq. 30)},

and over the semicircle it first grows, then shrinks (or the reverse).

Swing: the payload is a point mass on the moving, length-changing string, described by
the two projected angles of :mod:`crane_gym.models.crane2d` (``alpha`` in the x-z plane,
``beta`` out of it; the payload's horizontal offsets from the head, the paper's
:math:`l_x, l_y`, are :math:`-l \sin\alpha\cos\beta` and :math:`-l\sin\beta`). The swing
equations are :func:`crane_gym.models.crane2d.swing_accelerations`, with the head's
accelerations :math:`\ddot r_x, \ddot r_y` (eqs. 44-45) and the string's :math:`l, \dot l`
as inputs; the paper's eqs. 31-37 describe the same motion in other coordinates.

State vector ``[zeta, zeta_dot, alpha, alpha_dot, beta, beta_dot]`` with a leading batch
axis; the input is the path acceleration :math:`\ddot\zeta` [rad/s^2].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.checks import as_integer, coerce_numbers
from crane_gym.models import crane2d, mjcf
from crane_gym.models.drives import AccelerationDrive, Drive
from crane_gym.models.parameters import _check_positive, replace_fields, with_overrides
from crane_gym.models.plant import Plant

ZETA, ZETA_DOT, ALPHA, ALPHA_DOT, BETA, BETA_DOT = range(6)
STATE_NAMES = ("path_angle", "path_angle_dot", "alpha", "alpha_dot", "beta", "beta_dot")

#: Range of ``1 - cos(zeta) + sin(zeta)`` over the whole circle: ``1 -+ sqrt(2)``.
_TRAVEL_MIN, _TRAVEL_MAX = 1.0 - math.sqrt(2.0), 1.0 + math.sqrt(2.0)


@dataclass(frozen=True)
class PathPendulumParams:
    """Parameters of paper 003's rig, SI units.

    Attributes
    ----------
    radius : float
        Radius ``R`` of the head's circular path [m] (paper: 7.5 cm).
    path_angle : float
        Path angle ``zeta_f`` of the move's end [rad] (paper: a semicircle, pi).
    base_length : float
        String length ``l0`` at the start [m]. The paper does not print it (its Fig. 8
        plots length and frequency without legible numbers); 0.5 m is assumed, a bench
        value with a swing period (1.42 s at the start, 0.70 Hz) below the 2 s move time.
        With much longer strings (period >= move time) no polynomial input of paper 003's
        form cancels the swing within drive limits, and the iteration stalls.
    length_sign : int
        ``+1``: ``l = l0 + r_x + r_y`` (eq. 29, the string lengthens, then shortens);
        ``-1``: ``l = l0 - (r_x + r_y)`` (eq. 30).
    payload_mass : float
        Payload mass ``m`` [kg] (energies and tension only; the motion does not depend on it).
    gravity : float
        ``g`` [m/s^2].
    max_speed : float
        Head speed limit along the path [m/s]; also the speed scale of the reward.
    max_accel : float
        Head tangential acceleration at action +-1 [m/s^2] (assumed: the nominal quintic
        needs 0.34 m/s^2, paper 003's improved input on this rig up to about 4.3).
    """

    radius: float = 0.075
    path_angle: float = math.pi
    base_length: float = 0.5
    length_sign: int = 1
    payload_mass: float = 0.1
    gravity: float = 9.81
    max_speed: float = 0.5
    max_accel: float = 5.0

    def __post_init__(self) -> None:
        coerce_numbers(self)
        for name in (
            "radius",
            "path_angle",
            "base_length",
            "payload_mass",
            "gravity",
            "max_speed",
            "max_accel",
        ):
            _check_positive(name, getattr(self, name))
        if as_integer(self.length_sign) not in (1, -1):
            raise ValueError(f"length_sign must be +1 or -1, got {self.length_sign!r}")
        if self.min_length <= 0.05 * self.base_length:
            travel = _TRAVEL_MAX if self.length_sign < 0 else -_TRAVEL_MIN
            raise ValueError(
                f"base_length={self.base_length!r} is too short for radius={self.radius!r} and "
                f"length_sign={self.length_sign}: the string would shrink to {self.min_length:.4g} m; "
                f"need base_length > {self.radius * travel / 0.95:.4g} m"
            )

    @property
    def min_length(self) -> float:
        """Shortest string length anywhere on the circle [m]."""
        travel = _TRAVEL_MAX if self.length_sign < 0 else -_TRAVEL_MIN
        return self.base_length - self.radius * travel

    @property
    def max_length(self) -> float:
        """Longest string length anywhere on the circle [m]."""
        travel = _TRAVEL_MAX if self.length_sign > 0 else -_TRAVEL_MIN
        return self.base_length + self.radius * travel

    @property
    def rope_length(self) -> float:
        """String length at the start of the path, ``l0`` [m] (the other cranes' name)."""
        return self.base_length

    @property
    def omega(self) -> float:
        """Fastest small-angle swing frequency on the path, ``sqrt(g / l_min)`` [rad/s]."""
        return math.sqrt(self.gravity / self.min_length)

    @property
    def path_length(self) -> float:
        """Arc length of the move, ``R zeta_f`` [m]."""
        return self.radius * self.path_angle

    def replace(self, **changes: Any) -> PathPendulumParams:
        """Return a copy with ``changes`` applied (validated like a new instance)."""
        return replace_fields(self, changes)


def make_params(overrides: dict[str, Any] | None = None) -> PathPendulumParams:
    """Paper 003's rig with optional field overrides."""
    return with_overrides(PathPendulumParams(), overrides)


def head_kinematics(
    zeta: ArrayLike, zeta_dot: ArrayLike, zeta_ddot: ArrayLike, radius: float
) -> tuple[NDArray, NDArray, NDArray]:
    r"""Head position, velocity and acceleration, each shape (..., 2) [m, m/s, m/s^2]
    (paper 003, eqs. 40-45):

    .. math:: \dot r_x = R\sin\zeta\,\dot\zeta, \quad \dot r_y = R\cos\zeta\,\dot\zeta, \quad
              \ddot r_x = R(\sin\zeta\,\ddot\zeta + \cos\zeta\,\dot\zeta^2), \quad
              \ddot r_y = R(\cos\zeta\,\ddot\zeta - \sin\zeta\,\dot\zeta^2).

    (The OCR of eqs. 44-45 swaps the sines and cosines; these follow from eqs. 40-41.)
    """
    z, zd, zdd = np.asarray(zeta, float), np.asarray(zeta_dot, float), np.asarray(zeta_ddot, float)
    s, c = np.sin(z), np.cos(z)
    pos = np.stack((radius * (1.0 - c), radius * s * np.ones_like(zd)), axis=-1)
    vel = np.stack((radius * s * zd, radius * c * zd), axis=-1)
    acc = np.stack((radius * (s * zdd + c * zd**2), radius * (c * zdd - s * zd**2)), axis=-1)
    return pos, vel, acc


def string_length(
    zeta: ArrayLike, zeta_dot: ArrayLike, zeta_ddot: ArrayLike, params: PathPendulumParams
) -> tuple[NDArray, NDArray, NDArray]:
    r"""String length and its rates :math:`l, \dot l, \ddot l` [m, m/s, m/s^2] (eqs. 29-30):
    :math:`l = l_0 + \sigma R (1 - \cos\zeta + \sin\zeta)`."""
    z, zd, zdd = np.asarray(zeta, float), np.asarray(zeta_dot, float), np.asarray(zeta_ddot, float)
    s, c = np.sin(z), np.cos(z)
    k = params.length_sign * params.radius
    return (
        params.base_length + k * (1.0 - c + s),
        k * (s + c) * zd,
        k * ((s + c) * zdd + (c - s) * zd**2),
    )


def state_derivative(state: ArrayLike, zeta_ddot: ArrayLike, params: PathPendulumParams) -> NDArray:
    """Time derivative of ``[zeta, zeta', alpha, alpha', beta, beta']`` for a path
    acceleration ``zeta_ddot`` [rad/s^2]; the swing from
    :func:`crane_gym.models.crane2d.swing_accelerations`."""
    s = np.asarray(state, dtype=float)
    z, zd = s[..., ZETA], s[..., ZETA_DOT]
    # head_kinematics and string_length written out: this is the env's inner loop.
    sz, cz, R = np.sin(z), np.cos(z), params.radius
    zd2 = zd * zd
    ax, ay = R * (sz * zeta_ddot + cz * zd2), R * (cz * zeta_ddot - sz * zd2)
    k = params.length_sign * R
    l, ld = params.base_length + k * (1.0 - cz + sz), k * (sz + cz) * zd
    add, bdd = crane2d.swing_accelerations(
        s[..., ALPHA], s[..., ALPHA_DOT], s[..., BETA], s[..., BETA_DOT], ax, ay, l, ld, params.gravity,
    )  # fmt: skip
    out = np.empty(s.shape)
    out[..., ZETA] = zd
    out[..., ZETA_DOT] = zeta_ddot
    out[..., ALPHA] = s[..., ALPHA_DOT]
    out[..., ALPHA_DOT] = add
    out[..., BETA] = s[..., BETA_DOT]
    out[..., BETA_DOT] = bdd
    return out


def crane2d_state(state: ArrayLike, params: PathPendulumParams) -> NDArray:
    """The same state in :mod:`crane_gym.models.crane2d`'s layout (head as the pivot)."""
    s = np.asarray(state, dtype=float)
    pos, vel, _ = head_kinematics(s[..., ZETA], s[..., ZETA_DOT], 0.0, params.radius)
    out = np.empty(s.shape[:-1] + (8,))
    out[..., crane2d.X], out[..., crane2d.X_DOT] = pos[..., 0], vel[..., 0]
    out[..., crane2d.Y], out[..., crane2d.Y_DOT] = pos[..., 1], vel[..., 1]
    for a, b in ((crane2d.ALPHA, ALPHA), (crane2d.ALPHA_DOT, ALPHA_DOT)):
        out[..., a] = s[..., b]
    for a, b in ((crane2d.BETA, BETA), (crane2d.BETA_DOT, BETA_DOT)):
        out[..., a] = s[..., b]
    return out


def payload_kinematics(state: ArrayLike, params: PathPendulumParams) -> tuple[NDArray, NDArray]:
    """Payload position and velocity, each shape (..., 3) [m, m/s], ``z`` up from the head's
    plane."""
    s = np.asarray(state, dtype=float)
    l, ld, _ = string_length(s[..., ZETA], s[..., ZETA_DOT], 0.0, params)
    return crane2d.payload_kinematics(crane2d_state(s, params), l, ld)


def swing_amplitude(state: ArrayLike, params: PathPendulumParams) -> NDArray:
    """Swing amplitude over both axes at the present string length [rad] (constant once
    the head is at rest, since the string length is then fixed too)."""
    s = np.asarray(state, dtype=float)
    l, _, _ = string_length(s[..., ZETA], s[..., ZETA_DOT], 0.0, params)
    return crane2d.swing_amplitude(
        s[..., ALPHA], s[..., ALPHA_DOT], s[..., BETA], s[..., BETA_DOT], l, params.gravity
    )


def string_tension(state: ArrayLike, zeta_ddot: ArrayLike, params: PathPendulumParams) -> NDArray:
    r"""String tension :math:`T` [N] from the payload's radial balance,

    .. math:: T/m = l|\dot u|^2 - \ddot l - u\cdot\ddot r + g\cos\alpha\cos\beta ,

    with :math:`u` the unit vector from the head to the payload. The tension's power on
    the payload is :math:`-T\,u\cdot v`: the only work that changes the payload's energy."""
    s = np.asarray(state, dtype=float)
    a, ad, b, bd = s[..., ALPHA], s[..., ALPHA_DOT], s[..., BETA], s[..., BETA_DOT]
    _, _, acc = head_kinematics(s[..., ZETA], s[..., ZETA_DOT], zeta_ddot, params.radius)
    l, _, ldd = string_length(s[..., ZETA], s[..., ZETA_DOT], zeta_ddot, params)
    u = crane2d.rope_direction(a, b)
    _, speed2 = crane2d.swing_energy_rate(a, ad, b, bd)
    u_dot_acc = u[..., 0] * acc[..., 0] + u[..., 1] * acc[..., 1]
    return params.payload_mass * (l * speed2 - ldd - u_dot_acc + params.gravity * np.cos(a) * np.cos(b))


def quintic_path(t: ArrayLike, move_time: float, path_angle: float) -> tuple[NDArray, NDArray, NDArray]:
    r"""Paper 003's nominal input (eq. 38), rest to rest in ``move_time``:
    :math:`\zeta_n = \zeta_f (10 s^3 - 15 s^4 + 6 s^5)`, :math:`s = t/t_f` clipped to [0, 1];
    returns :math:`\zeta_n, \dot\zeta_n, \ddot\zeta_n`."""
    s = np.clip(np.asarray(t, dtype=float) / move_time, 0.0, 1.0)
    zeta = path_angle * s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
    zeta_dot = path_angle * 30.0 * s**2 * (1.0 - s) ** 2 / move_time
    zeta_ddot = path_angle * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / move_time**2
    return zeta, zeta_dot, zeta_ddot


def _swing_partials(a, ad, b, bd, ax, ay, l, ld, g) -> tuple[NDArray, NDArray]:
    """Partial derivatives of :func:`crane_gym.models.crane2d.swing_accelerations` (no
    damping) with respect to ``(alpha, alpha', beta, beta', ax, ay, l, l')``: two rows."""
    sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
    k = 2.0 * ld / l
    n1 = ax * ca - g * sa + 2.0 * l * sb * ad * bd
    n2 = ay * cb - ax * sa * sb - g * ca * sb
    d_alpha = np.array(
        [
            (-ax * sa - g * ca) / (l * cb),
            2.0 * sb / cb * bd - k,
            2.0 * ad * bd + n1 * sb / (l * cb**2),
            2.0 * sb / cb * ad,
            ca / (l * cb),
            0.0,
            -(ax * ca - g * sa) / (l**2 * cb) + 2.0 * ld * ad / l**2,
            -2.0 * ad / l,
        ]
    )
    d_beta = np.array(
        [
            (-ax * ca * sb + g * sa * sb) / l,
            -2.0 * sb * cb * ad,
            (-ay * sb - ax * sa * cb - g * ca * cb) / l - math.cos(2.0 * b) * ad**2,
            -k,
            -sa * sb / l,
            cb / l,
            -n2 / l**2 + 2.0 * ld * bd / l**2,
            -2.0 * bd / l,
        ]
    )
    return d_alpha, d_beta


def jacobian(state: ArrayLike, zeta_ddot: float, params: PathPendulumParams) -> tuple[NDArray, NDArray]:
    r"""Analytic linearization of :func:`state_derivative` about one state and input:
    ``A`` (6x6) and ``B`` (6,), the input being :math:`\ddot\zeta`.

    The chain rule through the head's accelerations (eqs. 44-45) and the string length
    (eqs. 29-30) gives paper 003's eqs. 49-50 and 58 with :math:`\Delta\zeta,
    \Delta\dot\zeta` as states and :math:`\Delta\ddot\zeta` as the input.
    """
    s = np.asarray(state, dtype=float)
    z, zd, w = float(s[ZETA]), float(s[ZETA_DOT]), float(zeta_ddot)
    R, sz, cz = params.radius, math.sin(z), math.cos(z)
    ax, ay = R * (sz * w + cz * zd**2), R * (cz * w - sz * zd**2)
    kr = params.length_sign * R
    l, ld = params.base_length + kr * (1.0 - cz + sz), kr * (sz + cz) * zd
    # d(ax, ay, l, l') / d(zeta, zeta', w)
    d_drive = np.array(
        [
            [ay, 2.0 * R * cz * zd, R * sz],
            [-ax, -2.0 * R * sz * zd, R * cz],
            [kr * (sz + cz), 0.0, 0.0],
            [kr * (cz - sz) * zd, kr * (sz + cz), 0.0],
        ]
    )
    A, B = np.zeros((6, 6)), np.zeros(6)
    A[ZETA, ZETA_DOT] = A[ALPHA, ALPHA_DOT] = A[BETA, BETA_DOT] = 1.0
    B[ZETA_DOT] = 1.0
    swing = [ALPHA, ALPHA_DOT, BETA, BETA_DOT]
    rows = _swing_partials(*s[swing], ax, ay, l, ld, params.gravity)
    for row, part in zip((ALPHA_DOT, BETA_DOT), rows):
        A[row, swing] = part[:4]
        via = part[4:] @ d_drive
        A[row, ZETA] += via[0]
        A[row, ZETA_DOT] += via[1]
        B[row] = via[2]
    return A, B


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


class PathPlant(Plant):
    """Paper 003's rig (``CraneGym/PathPendulum-v0``): a head carried along the circle by
    an acceleration drive on its arc length ``s = R zeta`` (``a = clip(u max_accel, ...)``,
    clipped so that ``|s'| <= max_speed`` at the period's end, ``zeta'' = a / R``), the
    pendulum's string length tied to the head's travel. The target is the path angle
    ``zeta_f`` [rad]; the error is the arc length to it."""

    kernel = "path"

    kind = "path"
    state_names = STATE_NAMES
    observation_names = OBSERVATION_NAMES
    observation_sensors = {
        "path_error": "position",
        "path_speed": "speed",
        "alpha": "angle",
        "alpha_dot": "rate",
        "beta": "angle",
        "beta_dot": "rate",
        "rope_length": "rope_length",
        "rope_length_dot": "speed",
        "time_left": "exact",
    }
    axes = ("path",)
    drive_names = ("acceleration",)
    model_range = "swing amplitude below 90 deg and |beta| below 80 deg"

    def shortest_swing_length(self) -> float:
        return self.params.min_length

    def make_drives(self, actuator: str | None) -> tuple[Drive, ...]:
        self.check_actuator(actuator)
        return (AccelerationDrive(self.params.max_accel, self.params.max_speed),)

    def derivative(self, state: NDArray, accel: NDArray, external_force: NDArray | None = None) -> NDArray:
        out = state_derivative(state, accel[:, 0] / self.params.radius, self.params)
        if external_force is not None:
            l = string_length(state[:, ZETA], state[:, ZETA_DOT], 0.0, self.params)[0]
            add, bdd = crane2d.external_swing_accelerations(
                state[:, ALPHA], state[:, BETA], external_force, self.params.payload_mass, l
            )
            out[:, ALPHA_DOT] += add
            out[:, BETA_DOT] += bdd
        return out

    def driven(self, state: NDArray) -> tuple[NDArray, NDArray]:
        R = self.params.radius
        return R * state[:, ZETA : ZETA + 1], R * state[:, ZETA_DOT : ZETA_DOT + 1]

    def error(self, state: NDArray, target: NDArray) -> NDArray:
        return self.params.radius * (state[:, ZETA : ZETA + 1] - target)

    def start_rows(self, tasks: dict[str, NDArray]) -> tuple[NDArray, NDArray]:
        swing, rate = np.asarray(tasks["initial_swing"]), np.asarray(tasks["initial_swing_rate"])
        state = np.column_stack(
            (np.zeros(len(swing)), np.zeros(len(swing)), swing[:, 0], rate[:, 0], swing[:, 1], rate[:, 1])
        )
        return state, np.full((len(swing), 1), float(self.params.path_angle))

    def payload_velocity(self, state: NDArray, rope_length: NDArray | None = None) -> NDArray:
        return payload_kinematics(state, self.params)[1]

    def swing_angle(self, state: NDArray) -> NDArray:
        return crane2d.swing_angle(state[:, ALPHA], state[:, BETA])

    def swing_amplitude(self, state: NDArray) -> NDArray:
        return swing_amplitude(state, self.params)

    def rope_length(self, state: NDArray) -> NDArray:
        return string_length(state[:, ZETA], state[:, ZETA_DOT], 0.0, self.params)[0]

    def travel_bound(self, task: Any, speed: float) -> float:
        return self.params.path_length + speed * task.time_limit

    def out_of_model(
        self, state: NDArray, dt: float, speed_bound: float = math.inf, amplitude: NDArray | None = None
    ) -> NDArray:
        # Near |beta| = 90 deg the two-angle representation approaches its singularity.
        outside = super().out_of_model(state, dt, speed_bound, amplitude)
        return outside | (np.abs(state[:, BETA]) >= crane2d.BETA_LIMIT)

    def observation_bounds(self, drives: tuple[Drive, ...], task: Any, dt: float) -> NDArray:
        p = self.params
        speed = self.speed_bound(drives, task.time_limit)
        e, v = self.travel_bound(task, speed), speed * (1.0 + 1e-6)
        # cos(beta)^2 alpha'^2 + beta'^2 < 2 g / l <= 2 omega^2 while the amplitude is below 90 deg.
        rate = math.sqrt(2.0) * p.omega
        bl = crane2d.BETA_LIMIT
        return np.array(
            [
                e,
                v,
                np.pi / 2,
                rate / np.cos(bl),
                bl,
                rate,
                p.max_length,
                math.sqrt(2.0) * v,
                task.move_time_range[1],
            ]
        )

    def observe(self, state: NDArray, error: NDArray, time_left: NDArray) -> NDArray:
        s, R = state, self.params.radius
        l, ld, _ = string_length(s[:, ZETA], s[:, ZETA_DOT], 0.0, self.params)
        cols = [ALPHA, ALPHA_DOT, BETA, BETA_DOT]
        return np.column_stack((error[:, 0], R * s[:, ZETA_DOT], s[:, cols], l, ld, time_left))

    def state_dict(self, state: NDArray, target: NDArray) -> dict[str, float]:
        """The rig's state; the head is reported as the trolley (``trolley_x``,
        ``trolley_y`` and their rates), ``z`` up from the head's plane."""
        s, p = state, self.params
        l, ld, _ = string_length(s[ZETA], s[ZETA_DOT], 0.0, p)
        sp = crane2d_state(s, p)
        pos, vel = payload_kinematics(s, p)
        out = {
            "target_path_angle": float(target[0]),
            "target_x": float(p.radius * (1.0 - math.cos(target[0]))),
            "target_y": float(p.radius * math.sin(target[0])),
        }
        out.update({name: float(v) for name, v in zip(self.state_names, s)})
        for name in ("trolley_x", "trolley_x_dot", "trolley_y", "trolley_y_dot"):
            out[name] = float(sp[crane2d.STATE_NAMES.index(name)])
        out.update({"rope_length": float(l), "rope_length_dot": float(ld)})
        for k, axis in enumerate("xyz"):
            out[f"payload_{axis}"] = float(pos[k])
            out[f"payload_{axis}_dot"] = float(vel[k])
        return out

    def linearize(self, drives: tuple[Drive, ...], **point: Any) -> tuple[NDArray, NDArray]:
        """:func:`jacobian` about ``state`` (default: the start at rest) under the path
        acceleration ``zeta_ddot`` (default 0), the input in rad/s^2."""
        state = point.get("state", np.zeros(6))
        return jacobian(state, float(point.get("zeta_ddot", 0.0)), self.params)

    def mjcf(self, drives: tuple[Drive, ...], timestep: float) -> str:
        return mjcf.path_xml(self.params, timestep)

    def to_mujoco(self, state: NDArray, data: Any, sim: Any = None) -> None:
        # qpos = [zeta, zeta, alpha, beta, l - l0].
        z, zd = state[ZETA], state[ZETA_DOT]
        l, ld, _ = string_length(z, zd, 0.0, self.params)
        data.qpos[:] = (z, z, state[ALPHA], state[BETA], l - self.params.base_length)
        data.qvel[:] = (zd, zd, state[ALPHA_DOT], state[BETA_DOT], ld)

    def from_mujoco(self, data: Any, sim: Any = None) -> NDArray:
        (z, _, a, b, _), (zd, _, ad, bd, _) = data.qpos, data.qvel
        return np.array([z, zd, a, ad, b, bd])

    def mujoco_ctrl(self, command: NDArray) -> NDArray:
        zdd = float(np.atleast_1d(command)[0]) / self.params.radius
        return np.array([zdd, zdd, 0.0])

    def mujoco_advance(self, sim: Any, data: Any, command: NDArray) -> None:
        r"""MuJoCo over one period with the string's acceleration set before each step.

        The path acceleration is held over the period as in the analytic model; the
        string's acceleration follows from the path (paper 003, eqs. 29-30),
        :math:`\ddot l = \sigma R [(\sin\zeta + \cos\zeta)\ddot\zeta + (\cos\zeta -
        \sin\zeta)\dot\zeta^2]`, and is set from MuJoCo's ``zeta``, with a stiff correction
        (critically damped at 1/10 of the step rate) towards the path's ``l(zeta)``,
        ``l'(zeta, zeta')`` so that holding it over a step does not drift.
        """
        m, p = sim.model, self.params
        h = m.opt.timestep
        k = 0.1 / h
        zdd = float(np.atleast_1d(command)[0]) / p.radius
        for _ in range(sim.steps):
            z, zd = data.qpos[0], data.qvel[0]
            l, ld, _ = string_length(z, zd, zdd, p)
            # The string's acceleration at the step's midpoint: second order in the step.
            _, _, ldd = string_length(z + 0.5 * h * zd + 0.125 * h * h * zdd, zd + 0.5 * h * zdd, zdd, p)
            error = l - p.base_length - data.qpos[4]
            data.ctrl[2] = ldd + k * k * error + 2.0 * k * (ld - data.qvel[4])
            sim.mujoco.mj_step(m, data)
