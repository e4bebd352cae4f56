r"""Sine and cosine without a branch or a library call, so that a loop over cranes that
calls them vectorizes (LLVM cannot vectorize across the C library's ``sin`` and ``cos``,
and the pip build of llvmlite has no vector math library).

``x`` is reduced to ``r = x - k pi / 2`` with ``k`` the nearest integer to ``2 x / pi``
(Cody-Waite: ``pi / 2`` as a double plus its remainder, so ``r`` is exact for ``k = 0``),
``|r| <= pi / 4``; ``sin r`` and ``cos r`` are their Taylor polynomials to ``r^17`` and
``r^18`` in Horner's form (the first omitted terms are below ``1e-19`` there), and the
quadrant ``k mod 4`` picks and signs them,

.. math::

    (\sin x, \cos x) = (\sin r, \cos r),\ (\cos r, -\sin r),\ (-\sin r, -\cos r),\
    (-\cos r, \sin r),

by multiplying with exact zeros and ones instead of branching. The error is the rounding
of the evaluation: within 1 ulp of the result for ``|x| <= 10`` rad (``tests/test_trig.py``;
the models' swing angles stay below ``pi / 2``); beyond, ``k pi / 2`` carries the double's
error of ``pi / 2`` and the absolute error grows as ``|x| 1e-16``. A non-finite ``x``
gives NaN, and ``-0.0`` gives ``+0.0`` for its sine.
"""

from __future__ import annotations

import math

from numba import njit

#: ``pi / 2`` as the nearest double and the rest of it.
PIO2_HIGH = 1.5707963267948966
PIO2_LOW = 6.123233995736766e-17
TWO_OVER_PI = 2.0 / math.pi

#: Taylor coefficients ``(-1)^j / (2j + 1)!`` (sine) and ``(-1)^j / (2j)!`` (cosine), j >= 1.
SIN = tuple((-1.0) ** j / math.factorial(2 * j + 1) for j in range(1, 9))
COS = tuple((-1.0) ** j / math.factorial(2 * j) for j in range(1, 10))
S3, S5, S7, S9, S11, S13, S15, S17 = SIN
C2, C4, C6, C8, C10, C12, C14, C16, C18 = COS


@njit(cache=True, inline="always", error_model="numpy")
def sincos(x: float) -> tuple[float, float]:
    """``(sin x, cos x)``, branch-free (module docstring)."""
    k = math.floor(x * TWO_OVER_PI + 0.5)
    r = (x - k * PIO2_HIGH) - k * PIO2_LOW + (x - x)  # + (x - x): NaN for a non-finite x
    q = k - 4.0 * math.floor(0.25 * k)  # the quadrant, 0..3
    swap = q - 2.0 * math.floor(0.5 * q)  # 1 in quadrants 1 and 3
    sign_sin = 1.0 - 2.0 * math.floor(0.5 * q)  # - in quadrants 2 and 3
    shifted = q + 1.0
    sign_cos = 1.0 - 2.0 * math.floor(0.5 * (shifted - 4.0 * math.floor(0.25 * shifted)))  # - in 1, 2
    r2 = r * r
    s = S15 + r2 * S17
    s = S13 + r2 * s
    s = S11 + r2 * s
    s = S9 + r2 * s
    s = S7 + r2 * s
    s = S5 + r2 * s
    s = S3 + r2 * s
    c = C16 + r2 * C18
    c = C14 + r2 * c
    c = C12 + r2 * c
    c = C10 + r2 * c
    c = C8 + r2 * c
    c = C6 + r2 * c
    c = C4 + r2 * c
    c = C2 + r2 * c
    sin_r = r + r * r2 * s
    cos_r = 1.0 + r2 * c
    keep = 1.0 - swap
    return sign_sin * (keep * sin_r + swap * cos_r), sign_cos * (keep * cos_r + swap * sin_r)
