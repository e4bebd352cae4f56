r"""The planar crane with a hoist: trolley motion plus a rope length that changes in time.

The swing obeys the planar crane's equation with a moving, hoisting pivot
(:func:`crane_gym.models.planar.swing_acceleration`, paper 000, eq. 1),

.. math:: l \ddot\theta + 2 \dot l \dot\theta + g \sin\theta = \ddot x \cos\theta
          - l \beta(l) \dot\theta , \qquad \beta(l) = c / (m l^2) ,

where the Coriolis term :math:`2 \dot l \dot\theta` is what hoisting brings: reeling in
(:math:`\dot l < 0`) pumps the swing up, paying out damps it. Trolley and hoist are stiff
drives: their accelerations are the inputs. The rope tension that holds the payload on
the rope,

.. math:: T = m (g \cos\theta + \ddot x \sin\theta + l \dot\theta^2 - \ddot l) ,

is, without pivot damping, the only force besides gravity on the payload, so the
payload's energy changes by the tension's work,
:math:`\dot E = T (\dot x \sin\theta - \dot l)` (the payload's velocity along the rope
towards the pivot); ``tests/test_hoist_crane.py`` checks it.

State vector ``[x, x_dot, theta, theta_dot, l, l_dot]`` with a leading batch axis, the sign
conventions those of :mod:`crane_gym.models.planar`.

The two-axis variant (trolley and girder together) is the spherical pendulum of
:mod:`crane_gym.models.spatial`, whose equations already carry the hoisting terms, with
``[l, l_dot]`` appended to its state (the ``spatial_*`` functions below).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.models import planar, spatial
from crane_gym.models.parameters import PlanarCraneParams

X, X_DOT, THETA, THETA_DOT, L, L_DOT = range(6)
STATE_NAMES = ("trolley_x", "trolley_x_dot", "theta", "theta_dot", "rope_length", "rope_length_dot")
HOIST_DRIVES = ("acceleration", "velocity")


def hoist_speed_window(length: ArrayLike, params: PlanarCraneParams) -> tuple[NDArray, NDArray]:
    r"""Lowest and highest hoist speed allowed at rope length ``length`` [m/s].

    Besides the speed limit, the hoist may approach the ends of its range no faster than it
    can brake to a stop at ``hoist_max_accel``:
    :math:`|\dot l| \le \sqrt{2 a_{max} d}` with ``d`` the distance to the end.
    """
    l = np.asarray(length, dtype=float)
    a, v = params.hoist_max_accel, params.hoist_max_speed
    up = np.minimum(v, np.sqrt(2.0 * a * np.maximum(params.max_rope_length - l, 0.0)))
    down = np.minimum(v, np.sqrt(2.0 * a * np.maximum(l - params.min_rope_length, 0.0)))
    return -down, up


def hoist_command(
    drive: str, u: ArrayLike, length: ArrayLike, length_dot: ArrayLike, params: PlanarCraneParams, dt: float
) -> NDArray:
    """Held hoist command for normalized actions ``u``.

    ``"acceleration"``: ``l'' = u * hoist_max_accel``, clipped so that the speed at the
    period's end lies in :func:`hoist_speed_window` (near an end of the rope range the
    hoist brakes as hard as that takes). ``"velocity"``: the servo reference
    ``u * hoist_max_speed``, clipped to the same window.
    """
    lo, hi = hoist_speed_window(length, params)
    if drive == "acceleration":
        v = np.asarray(length_dot, dtype=float)
        return np.clip(np.asarray(u) * params.hoist_max_accel, (lo - v) / dt, (hi - v) / dt)
    return np.clip(np.asarray(u) * params.hoist_max_speed, lo, hi)


def hoist_accel(drive: str, length_dot: ArrayLike, command: ArrayLike, params: PlanarCraneParams) -> NDArray:
    """Hoist acceleration ``l''`` [m/s^2] under the held command."""
    if drive == "acceleration":
        return np.asarray(command, dtype=float)
    return (np.asarray(command) - np.asarray(length_dot)) / params.servo_time_constant


def damping_rate(length: ArrayLike, params: PlanarCraneParams) -> NDArray:
    """Pivot damping rate ``c / (m l^2)`` at rope length ``length`` [1/s]."""
    return params.pivot_damping / (params.payload_mass * np.asarray(length, dtype=float) ** 2)


def state_derivative(
    state: ArrayLike, trolley_accel: ArrayLike, hoist_accel: ArrayLike, params: PlanarCraneParams
) -> NDArray[np.float64]:
    """Time derivative of ``[x, x', theta, theta', l, l']`` for given trolley and hoist
    accelerations."""
    s = np.asarray(state, dtype=float)
    l, ld = s[..., L], s[..., L_DOT]
    out = np.empty(s.shape)
    out[..., X] = s[..., X_DOT]
    out[..., X_DOT] = trolley_accel
    out[..., THETA] = s[..., THETA_DOT]
    out[..., THETA_DOT] = planar.swing_acceleration(
        s[..., THETA], s[..., THETA_DOT], trolley_accel, l, ld, params.gravity, damping_rate(l, params)
    )
    out[..., L] = ld
    out[..., L_DOT] = hoist_accel
    return out


def rope_tension(
    state: ArrayLike, trolley_accel: ArrayLike, hoist_accel: ArrayLike, params: PlanarCraneParams
) -> NDArray[np.float64]:
    """Rope tension ``T = m (g cos(theta) + x'' sin(theta) + l theta'^2 - l'')`` [N]."""
    s = np.asarray(state, dtype=float)
    th, thd, l = s[..., THETA], s[..., THETA_DOT], s[..., L]
    return params.payload_mass * (
        params.gravity * np.cos(th) + np.asarray(trolley_accel) * np.sin(th) + l * thd**2 - hoist_accel
    )


def payload_kinematics(state: ArrayLike) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Payload ``(x, z, x_dot, z_dot)`` [m, m/s], ``z`` up from the pivot."""
    s = np.asarray(state, dtype=float)
    planar_state = s[..., :4]
    x, z = planar.payload_position(planar_state, s[..., L])
    vx, vz = planar.payload_velocity(planar_state, s[..., L], s[..., L_DOT])
    return x, z, vx, vz


def payload_energy(state: ArrayLike, params: PlanarCraneParams) -> NDArray[np.float64]:
    """Kinetic plus potential energy of the payload [J], ``z = 0`` at the pivot."""
    _, z, vx, vz = payload_kinematics(state)
    m = params.payload_mass
    return 0.5 * m * (vx**2 + vz**2) + m * params.gravity * z


def swing_amplitude(state: ArrayLike, params: PlanarCraneParams) -> NDArray[np.float64]:
    """Swing amplitude at the present rope length [rad]
    (:func:`crane_gym.models.planar.swing_amplitude`)."""
    s = np.asarray(state, dtype=float)
    return planar.swing_amplitude(s[..., THETA], s[..., THETA_DOT], s[..., L], params.gravity)


# -- Two axes: trolley and girder together, with the hoist ------------------------------------
#: State of the two-axis hoisting crane: :data:`crane_gym.models.spatial.STATE_NAMES`, then
#: rope length and its rate.
SPATIAL_STATE_NAMES = (*spatial.STATE_NAMES, "rope_length", "rope_length_dot")
SPATIAL_L, SPATIAL_L_DOT = 8, 9


def spatial_state_derivative(
    state: ArrayLike,
    accel_x: ArrayLike,
    accel_y: ArrayLike,
    hoist_accel: ArrayLike,
    params: PlanarCraneParams,
) -> NDArray[np.float64]:
    """Time derivative of the two-axis hoisting crane's state: the spherical pendulum of
    :func:`crane_gym.models.spatial.swing_accelerations` (which carries the ``2 l'`` terms)
    on a hoisting rope."""
    s = np.asarray(state, dtype=float)
    l, ld = s[..., SPATIAL_L], s[..., SPATIAL_L_DOT]
    add, bdd = spatial.swing_accelerations(
        s[..., spatial.ALPHA],
        s[..., spatial.ALPHA_DOT],
        s[..., spatial.BETA],
        s[..., spatial.BETA_DOT],
        accel_x,
        accel_y,
        l,
        ld,
        params.gravity,
        damping_rate(l, params),
    )
    out = np.empty(s.shape)
    out[..., spatial.X] = s[..., spatial.X_DOT]
    out[..., spatial.X_DOT] = accel_x
    out[..., spatial.Y] = s[..., spatial.Y_DOT]
    out[..., spatial.Y_DOT] = accel_y
    out[..., spatial.ALPHA] = s[..., spatial.ALPHA_DOT]
    out[..., spatial.ALPHA_DOT] = add
    out[..., spatial.BETA] = s[..., spatial.BETA_DOT]
    out[..., spatial.BETA_DOT] = bdd
    out[..., SPATIAL_L] = ld
    out[..., SPATIAL_L_DOT] = hoist_accel
    return out


def spatial_rope_tension(
    state: ArrayLike,
    accel_x: ArrayLike,
    accel_y: ArrayLike,
    hoist_accel: ArrayLike,
    params: PlanarCraneParams,
) -> NDArray[np.float64]:
    r"""Rope tension of the two-axis crane [N]:
    :math:`T = m (g \cos\alpha \cos\beta + \ddot x \sin\alpha \cos\beta + \ddot y \sin\beta
    + l (\cos^2\beta\, \dot\alpha^2 + \dot\beta^2) - \ddot l)`; with ``beta = 0`` the
    planar :func:`rope_tension`."""
    s = np.asarray(state, dtype=float)
    a, ad, b, bd = (
        s[..., spatial.ALPHA],
        s[..., spatial.ALPHA_DOT],
        s[..., spatial.BETA],
        s[..., spatial.BETA_DOT],
    )
    l = s[..., SPATIAL_L]
    ca, cb = np.cos(a), np.cos(b)
    return params.payload_mass * (
        params.gravity * ca * cb
        + np.asarray(accel_x) * np.sin(a) * cb
        + np.asarray(accel_y) * np.sin(b)
        + l * (cb**2 * ad**2 + bd**2)
        - hoist_accel
    )


def spatial_payload_kinematics(state: ArrayLike) -> tuple[NDArray, NDArray]:
    """Payload position and velocity of the two-axis crane, each shape (..., 3)."""
    s = np.asarray(state, dtype=float)
    return spatial.payload_kinematics(s[..., :8], s[..., SPATIAL_L], s[..., SPATIAL_L_DOT])


def spatial_payload_energy(state: ArrayLike, params: PlanarCraneParams) -> NDArray[np.float64]:
    """Kinetic plus potential energy of the two-axis crane's payload [J]."""
    pos, vel = spatial_payload_kinematics(state)
    m = params.payload_mass
    return 0.5 * m * np.sum(vel**2, axis=-1) + m * params.gravity * pos[..., 2]


def spatial_swing_amplitude(state: ArrayLike, params: PlanarCraneParams) -> NDArray[np.float64]:
    """Swing amplitude over both axes at the present rope length [rad]."""
    s = np.asarray(state, dtype=float)
    return spatial.swing_amplitude(
        s[..., spatial.ALPHA],
        s[..., spatial.ALPHA_DOT],
        s[..., spatial.BETA],
        s[..., spatial.BETA_DOT],
        s[..., SPATIAL_L],
        params.gravity,
    )
