r"""The payload's velocity, written once: scalar functions the compiled conditions
(:mod:`crane_gym.fast.conditions`) call inside their loop over cranes, and the same
functions as numpy ufuncs (:func:`numba.vectorize`) for the models
(:func:`crane_gym.models.crane1d.payload_velocity`,
:func:`crane_gym.models.crane2d.payload_kinematics`), with numpy's broadcasting.

A pendulum on a trolley, angle :math:`\theta` from the vertical, rope length :math:`l`
(rate :math:`\dot l`), ``z`` up from the pivot:

.. math::

    \dot x_p = \dot x - \dot l \sin\theta - l \cos\theta\,\dot\theta, \qquad
    \dot z_p = -\dot l \cos\theta + l \sin\theta\,\dot\theta.

The two-angle pendulum on trolley and girder, rope direction
:math:`u = (-\sin\alpha \cos\beta, -\sin\beta, -\cos\alpha \cos\beta)`:
:math:`\dot p = \dot P + \dot l\,u + l\,\dot u`. The sine and cosine are
:func:`crane_gym.fast.trig.sincos`'s.
"""

from __future__ import annotations

from numba import njit, vectorize

from crane_gym.fast.elementwise import elementwise
from crane_gym.fast.trig import sincos


@njit(cache=True, inline="always", error_model="numpy")
def pendulum_velocity(
    x_dot: float, theta: float, theta_dot: float, length: float, length_dot: float
) -> tuple[float, float]:
    """The payload's ``(x', z')`` [m/s] of a pendulum on a trolley."""
    s, c = sincos(theta)
    return x_dot - length_dot * s - length * c * theta_dot, -length_dot * c + length * s * theta_dot


@njit(cache=True, inline="always", error_model="numpy")
def spherical_velocity(
    x_dot: float,
    y_dot: float,
    alpha: float,
    alpha_dot: float,
    beta: float,
    beta_dot: float,
    length: float,
    length_dot: float,
) -> tuple[float, float, float]:
    """The payload's velocity [m/s] of the two-angle pendulum on trolley and girder."""
    sa, ca = sincos(alpha)
    sb, cb = sincos(beta)
    ux, uy, uz = -sa * cb, -sb, -ca * cb
    dx = -ca * cb * alpha_dot + sa * sb * beta_dot
    dy = -cb * beta_dot
    dz = sa * cb * alpha_dot + ca * sb * beta_dot
    return (
        x_dot + length_dot * ux + length * dx,
        y_dot + length_dot * uy + length * dy,
        0.0 + length_dot * uz + length * dz,
    )


_PENDULUM = ["float64(float64, float64, float64, float64, float64)"]
_SPHERICAL = ["float64(float64, float64, float64, float64, float64, float64, float64, float64)"]


@vectorize(_PENDULUM, cache=True)
def pendulum_vx(x_dot, theta, theta_dot, length, length_dot):  # noqa: D103 (the ufunc of pendulum_velocity)
    return pendulum_velocity(x_dot, theta, theta_dot, length, length_dot)[0]


@vectorize(_PENDULUM, cache=True)
def pendulum_vz(x_dot, theta, theta_dot, length, length_dot):  # noqa: D103
    return pendulum_velocity(x_dot, theta, theta_dot, length, length_dot)[1]


@vectorize(_SPHERICAL, cache=True)
def spherical_vx(x_dot, y_dot, alpha, alpha_dot, beta, beta_dot, length, length_dot):  # noqa: D103
    return spherical_velocity(x_dot, y_dot, alpha, alpha_dot, beta, beta_dot, length, length_dot)[0]


@vectorize(_SPHERICAL, cache=True)
def spherical_vy(x_dot, y_dot, alpha, alpha_dot, beta, beta_dot, length, length_dot):  # noqa: D103
    return spherical_velocity(x_dot, y_dot, alpha, alpha_dot, beta, beta_dot, length, length_dot)[1]


@vectorize(_SPHERICAL, cache=True)
def spherical_vz(x_dot, y_dot, alpha, alpha_dot, beta, beta_dot, length, length_dot):  # noqa: D103
    return spherical_velocity(x_dot, y_dot, alpha, alpha_dot, beta, beta_dot, length, length_dot)[2]


#: The velocities for the models: compiled on plain numbers, their ufuncs on arrays
#: (:func:`crane_gym.fast.elementwise.elementwise`).
pendulum_velocity_any = elementwise(pendulum_velocity, pendulum_vx, pendulum_vz)
spherical_velocity_any = elementwise(spherical_velocity, spherical_vx, spherical_vy, spherical_vz)
