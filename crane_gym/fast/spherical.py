r"""The two-angle pendulum on trolley and girder (the 2D crane, the two-axis hoisting
crane), written once: scalar functions the compiled steps inline (:mod:`crane_gym.fast.crane2d`,
:mod:`crane_gym.fast.hoist2d`), and the swing's as numpy ufuncs for the models
(:func:`crane_gym.models.crane2d.swing_accelerations`,
:func:`~crane_gym.models.crane2d.external_swing_accelerations`).

With the angles :math:`\alpha` (about the girder's axis) and :math:`\beta` (out of the
trolley's plane), the pivot's accelerations :math:`\ddot x, \ddot y`, the rope length
:math:`l`, the damping rate :math:`k` (the pivot's :math:`\beta_c = c / (m l^2)`, plus
:math:`2 \dot l / l` on a hoisting rope) and the external force :math:`F` on the payload:

.. math::

    \ddot\alpha = \frac{\ddot x \cos\alpha - g \sin\alpha + 2 l \sin\beta\,\dot\alpha\dot\beta}
    {l \cos\beta} - k \dot\alpha + \frac{-F_x \cos\alpha + F_z \sin\alpha}{m l \cos\beta},

    \ddot\beta = \frac{\ddot y \cos\beta - \ddot x \sin\alpha \sin\beta
    - g \cos\alpha \sin\beta - l \sin\beta \cos\beta\,\dot\alpha^2}{l} - k \dot\beta
    + \frac{F_x \sin\alpha \sin\beta - F_y \cos\beta + F_z \cos\alpha \sin\beta}{m l}.
"""

from __future__ import annotations

import math

from numba import njit, vectorize

from crane_gym.fast.elementwise import elementwise


@njit(cache=True, inline="always", error_model="numpy")
def swing(
    ax: float,
    ay: float,
    sa: float,
    ca: float,
    sb: float,
    cb: float,
    ad: float,
    bd: float,
    fx: float,
    fy: float,
    fz: float,
    g: float,
    l: float,
    damping: float,
    m: float,
) -> tuple[float, float]:
    """``(alpha'', beta'')`` for the pivot's accelerations ``ax``, ``ay`` and the external
    force (zeros without one, so no branch), ``damping`` the module's :math:`k`, the sines
    and cosines the angles'."""
    add = (ax * ca - g * sa + 2.0 * l * sb * ad * bd) / (l * cb) - damping * ad
    bdd = (ay * cb - ax * sa * sb - g * ca * sb - l * sb * cb * (ad * ad)) / l - damping * bd
    ml = m * l
    add += (-fx * ca + fz * sa) / (ml * cb)
    bdd += (fx * sa * sb - fy * cb + fz * ca * sb) / ml
    return add, bdd


@njit(cache=True, inline="always", error_model="numpy")
def by_force(
    xd: float,
    yd: float,
    sa: float,
    ca: float,
    sb: float,
    cb: float,
    ad: float,
    bd: float,
    cmd_x: float,
    cmd_y: float,
    fx: float,
    fy: float,
    fz: float,
    g: float,
    l: float,
    damping: float,
    m: float,
    mx: float,
    my: float,
    friction: float,
) -> tuple[float, float]:
    """The pivot's accelerations under the drive forces ``cmd_x``, ``cmd_y`` [N]
    (``Crane2DPlant.derivative_forced``): the payload's acceleration at zero pivot
    acceleration (``payload_acceleration`` with l' = l'' = 0: l times u's second derivative),
    then the 2x2 system."""
    add0, bdd0 = swing(0.0, 0.0, sa, ca, sb, cb, ad, bd, fx, fy, fz, g, l, damping, m)
    px = l * (
        -ca * cb * add0 + sa * sb * bdd0 + sa * cb * (ad * ad) + 2.0 * ca * sb * ad * bd + sa * cb * (bd * bd)
    )
    py = l * (-cb * bdd0 + sb * (bd * bd))
    wx = sa * cb
    wy = sb
    rx = cmd_x - friction * xd - m * px + fx
    ry = cmd_y - friction * yd - m * py + fy
    a11 = mx + m * wx * wx
    a22 = my + m * wy * wy
    a12 = m * wx * wy
    det = a11 * a22 - a12 * a12
    return (rx * a22 - a12 * ry) / det, (a11 * ry - a12 * rx) / det


@njit(cache=True, inline="always", error_model="numpy")
def amplitude(ca: float, ad: float, cb: float, bd: float, l: float, g: float) -> float:
    r"""The swing amplitude [rad] from the angles' cosines and rates: the angle :math:`A` at
    which the swing's energy would be all potential, :math:`\sin^2(A/2) = (1 - \cos\alpha
    \cos\beta)/2 + l (\cos^2\beta\,\dot\alpha^2 + \dot\beta^2) / (4 g)`
    (:func:`crane_gym.models.crane2d.swing_amplitude`)."""
    height = 1.0 - ca * cb
    speed2 = cb * cb * (ad * ad) + bd * bd
    half = 0.5 * height + l * speed2 / (4.0 * g)
    return 2.0 * math.asin(math.sqrt(min(half, 1.0)))


@njit(cache=True, inline="always", error_model="numpy")
def angle(ca: float, cb: float) -> float:
    """The angle between the rope and the downward vertical [rad]."""
    return math.acos(min(max(ca * cb, -1.0), 1.0))


@vectorize(["float64(" + ", ".join(["float64"] * 6) + ")"], cache=True)
def amplitude_np(ca, ad, cb, bd, l, g):  # noqa: D103 (the ufunc of amplitude)
    return amplitude(ca, ad, cb, bd, l, g)


@vectorize(["float64(float64, float64)"], cache=True)
def angle_np(ca, cb):  # noqa: D103 (the ufunc of angle)
    return angle(ca, cb)


_SWING = ["float64(" + ", ".join(["float64"] * 15) + ")"]


@vectorize(_SWING, cache=True)
def swing_alpha(ax, ay, sa, ca, sb, cb, ad, bd, fx, fy, fz, g, l, damping, m):  # noqa: D103 (ufunc of swing)
    return swing(ax, ay, sa, ca, sb, cb, ad, bd, fx, fy, fz, g, l, damping, m)[0]


@vectorize(_SWING, cache=True)
def swing_beta(ax, ay, sa, ca, sb, cb, ad, bd, fx, fy, fz, g, l, damping, m):  # noqa: D103 (ufunc of swing)
    return swing(ax, ay, sa, ca, sb, cb, ad, bd, fx, fy, fz, g, l, damping, m)[1]


#: :func:`swing`, :func:`amplitude` and :func:`angle` for the models: compiled on plain
#: numbers, their ufuncs on arrays (:func:`crane_gym.fast.elementwise.elementwise`).
swing_any = elementwise(swing, swing_alpha, swing_beta)
amplitude_any = elementwise(amplitude, amplitude_np)
angle_any = elementwise(angle, angle_np)
