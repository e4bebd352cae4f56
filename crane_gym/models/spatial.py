r"""Equations of motion of the overhead crane whose trolley (x) and girder (y) move together:
a spherical pendulum, point payload, on a pivot moving in the horizontal plane.

Swing representation: two projected angles, singularity-free at the hanging position
(the spherical angles of papers 002 and 003 lose the azimuth there):

* ``alpha``: swing in the x-z plane, positive when the payload hangs behind the trolley in
  ``-x`` (the planar crane's ``theta``);
* ``beta``: swing out of that plane, positive when the payload hangs towards ``-y``.

The payload sits at ``P + l (-sin(alpha) cos(beta), -sin(beta), -cos(alpha) cos(beta))``
with ``P = (x, y, 0)`` the pivot, ``z`` up. The representation is singular only at
``beta = +-pi/2`` (rope horizontal in y), far outside a crane's motion.

Lagrange's equations (derived in ``tests/test_spatial_physics.py`` with sympy and compared
with these functions), with pivot accelerations :math:`\ddot x, \ddot y`, rope length
:math:`l(t)` and pivot damping rate :math:`\beta_d = c/(m l^2)`:

.. math::

    l \cos\beta\, \ddot\alpha + 2 \dot l \cos\beta\, \dot\alpha - 2 l \sin\beta\, \dot\alpha
    \dot\beta + g \sin\alpha = \ddot x \cos\alpha - l \beta_d \cos\beta\, \dot\alpha

    l \ddot\beta + 2 \dot l \dot\beta + l \sin\beta \cos\beta\, \dot\alpha^2
    + g \cos\alpha \sin\beta = \ddot y \cos\beta - \ddot x \sin\alpha \sin\beta
    - l \beta_d \dot\beta

With ``beta = 0`` and ``y`` held the first is the planar crane's
:func:`crane_gym.models.planar.swing_acceleration`. State vector:
``[x, x_dot, y, y_dot, alpha, alpha_dot, beta, beta_dot]`` with a leading batch axis.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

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
    """``(alpha_ddot, beta_ddot)`` [rad/s^2] from the module's equations."""
    sa, ca = np.sin(alpha), np.cos(alpha)
    sb, cb = np.sin(beta), np.cos(beta)
    l, ld = rope_length, rope_length_dot
    alpha_ddot = (accel_x * ca - gravity * sa + 2.0 * l * sb * alpha_dot * beta_dot) / (l * cb) - (
        2.0 * ld / l + damping_rate
    ) * alpha_dot
    beta_ddot = (accel_y * cb - accel_x * sa * sb - gravity * ca * sb - l * sb * cb * alpha_dot**2) / l - (
        2.0 * ld / l + damping_rate
    ) * beta_dot
    return alpha_ddot, beta_ddot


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
    sa, ca = np.sin(a), np.cos(a)
    sb, cb = np.sin(b), np.cos(b)
    u = rope_direction(a, b)
    du = np.stack((-ca * cb * ad + sa * sb * bd, -cb * bd, sa * cb * ad + ca * sb * bd), axis=-1)
    pivot = np.stack((s[..., X], s[..., Y], np.zeros_like(a)), axis=-1)
    pivot_v = np.stack((s[..., X_DOT], s[..., Y_DOT], np.zeros_like(a)), axis=-1)
    l = np.asarray(rope_length)[..., None]
    ld = np.asarray(rope_length_dot)[..., None]
    return pivot + l * u, pivot_v + ld * u + l * du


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
    spherical pendulum's version of :func:`crane_gym.models.planar.swing_amplitude` (equal
    to it when ``beta = 0``)."""
    height, speed2 = swing_energy_rate(alpha, alpha_dot, beta, beta_dot)
    half = 0.5 * height + np.asarray(rope_length) * speed2 / (4.0 * gravity)
    return 2.0 * np.arcsin(np.sqrt(np.minimum(half, 1.0)))


def swing_angle(alpha: ArrayLike, beta: ArrayLike) -> NDArray[np.float64]:
    """Angle between the rope and the downward vertical [rad]."""
    return np.arccos(np.clip(np.cos(alpha) * np.cos(beta), -1.0, 1.0))
