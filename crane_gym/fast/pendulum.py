r"""The planar pendulum on a trolley, once for the compiled steps of the 1D crane
(:mod:`crane_gym.fast.crane1d`, a rope of constant length) and the one-axis hoisting crane
(:mod:`crane_gym.fast.hoist`), so that no equation of it is written twice.

With the rope length :math:`l`, its rate :math:`\dot l` and acceleration :math:`\ddot l`, the
pivot damping rate :math:`\beta = c / (m l^2)`, the payload mass :math:`m`, the trolley mass
:math:`M`, the friction :math:`f` and the external force :math:`(F_x, F_z)` on the payload
(:func:`crane_gym.models.crane1d.swing_acceleration`,
:func:`~crane_gym.models.crane1d.external_swing_acceleration`,
``Crane1DPlant.derivative_forced``, ``HoistPlant.derivative_forced``):

.. math::

    \ddot\theta = \frac{\ddot x \cos\theta - g \sin\theta - 2 \dot l \dot\theta}{l}
    - \beta \dot\theta + \frac{-F_x \cos\theta + F_z \sin\theta}{m l},

    \ddot x = \frac{u - f \dot x + m \sin\theta\,(\ddot l - l \dot\theta^2 - g \cos\theta)
    - m l \beta \dot\theta \cos\theta + \sin\theta\,(F_x \sin\theta + F_z \cos\theta)}
    {M + m \sin^2\theta}

(the second under a drive force :math:`u`). The models call the same functions as numpy
ufuncs (:func:`swing_np`, :func:`trolley_by_force_np`). At a constant rope length
(:math:`\dot l = \ddot l = 0`) the terms in them are exact zeros, so the 1D crane's values are
what its own equations give.
"""

from __future__ import annotations

import math

from numba import njit, vectorize

from crane_gym.fast.elementwise import elementwise


@njit(cache=True, inline="always", error_model="numpy")
def swing(
    accel: float,
    s: float,
    c: float,
    thd: float,
    l: float,
    ld: float,
    beta: float,
    g: float,
    m: float,
    fx: float,
    fz: float,
) -> float:
    """The swing's angular acceleration under the pivot's acceleration ``accel`` and the
    external force (zeros without one), ``s, c`` the swing angle's sine and cosine."""
    thdd = (accel * c - g * s - 2.0 * ld * thd) / l - beta * thd
    return thdd + (-fx * c + fz * s) / (m * l)


@njit(cache=True, inline="always", error_model="numpy")
def trolley_by_force(
    u: float,
    xd: float,
    s: float,
    c: float,
    thd: float,
    l: float,
    ldd: float,
    beta: float,
    g: float,
    m: float,
    trolley_mass: float,
    friction: float,
    fx: float,
    fz: float,
) -> float:
    """The trolley's acceleration under the drive force ``u`` [N] (``derivative_forced``)."""
    num = u - friction * xd + m * s * (ldd - l * thd**2 - g * c) - m * l * beta * thd * c
    num = num + s * (fx * s + fz * c)
    return num / (trolley_mass + m * s**2)


@njit(cache=True, inline="always", error_model="numpy")
def amplitude(th: float, thd: float, l: float, g: float) -> float:
    r"""The swing amplitude [rad]: the angle :math:`A` at which the swing's energy would be all
    potential, :math:`\sin^2(A/2) = \sin^2(\theta/2) + \dot\theta^2 / (4 \omega^2)`,
    :math:`\omega^2 = g / l` (:func:`crane_gym.models.crane1d.swing_amplitude`)."""
    omega2 = g / l
    sh = math.sin(0.5 * th)
    half = sh * sh + thd * thd / (4.0 * omega2)
    return 2.0 * math.asin(math.sqrt(min(half, 1.0)))


@vectorize(["float64(float64, float64, float64, float64)"], cache=True)
def amplitude_np(th, thd, l, g):  # noqa: D103 (the ufunc of amplitude)
    return amplitude(th, thd, l, g)


@vectorize(["float64(" + ", ".join(["float64"] * 11) + ")"], cache=True)
def swing_np(accel, s, c, thd, l, ld, beta, g, m, fx, fz):  # noqa: D103 (the ufunc of swing)
    return swing(accel, s, c, thd, l, ld, beta, g, m, fx, fz)


@vectorize(["float64(" + ", ".join(["float64"] * 14) + ")"], cache=True)
def trolley_by_force_np(u, xd, s, c, thd, l, ldd, beta, g, m, trolley_mass, friction, fx, fz):  # noqa: D103
    return trolley_by_force(u, xd, s, c, thd, l, ldd, beta, g, m, trolley_mass, friction, fx, fz)


#: :func:`swing`, :func:`trolley_by_force` and :func:`amplitude` for the models: compiled on
#: plain numbers, their ufuncs on arrays (:func:`crane_gym.fast.elementwise.elementwise`).
swing_any = elementwise(swing, swing_np)
trolley_by_force_any = elementwise(trolley_by_force, trolley_by_force_np)
amplitude_any = elementwise(amplitude, amplitude_np)
