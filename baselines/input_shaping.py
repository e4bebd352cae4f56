"""Input shapers for an undamped (or lightly damped) pendulum: ZV, ZVD and EI.

A shaper is a short sequence of impulses whose swing responses cancel at the design
frequency (Singer & Seering, "Preshaping command inputs to reduce system vibration",
ASME J. Dyn. Sys. 112, 1990). Convolving a rigid-body move with it leaves no residual
swing on the design model; the shapers differ in how much frequency error they tolerate
and how long they delay the move:

=======  ===============================  ==================  ================================
name     amplitudes (undamped)            swing phase         tolerance (V <= 5 %)
=======  ===============================  ==================  ================================
``zv``   ``[1, 1] / 2``                   ``[0, pi]``         about +-3.6 % frequency error
``zvd``  ``[1, 2, 1] / 4``                ``[0, pi, 2 pi]``   about +-14 %
``ei``   ``[1+V, 2(1-V), 1+V] / 4``       ``[0, pi, 2 pi]``   about +-16 % (``V`` = 1 %),
                                                              +-20 % (``V`` = 5 %)
=======  ===============================  ==================  ================================

The EI shaper leaves its tolerance ``V`` of the unshaped swing at the design frequency, by
definition. Singer and Seering's classic choice is ``V = 5 %``; here the default is
:data:`EI_TOLERANCE` = 1 %, so that on its design model EI too leaves an order of magnitude
less than the envs' 0.5 deg settling band (the unshaped top-speed move on the paper-000 rig
leaves about 7 deg, so 5 % would be 0.35 deg) while still tolerating more frequency error
than ZVD. ``ei(..., tolerance=0.05)`` gives the classic one.

Each shaper is stored by the *swing phase* of its impulses (radians of the damped swing),
not by their times: with a constant rope length ``t_i = phi_i / omega_d``
(:func:`impulse_times`); with a changing one :mod:`baselines.shaped_transfer` places them
on the accumulated phase of the rope-length history.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Shaper:
    """An impulse sequence defined on the swing phase.

    Attributes
    ----------
    amplitudes : ndarray, shape (n,)
        Impulse amplitudes, summing to 1 (the move keeps its distance).
    phases : ndarray, shape (n,)
        Damped swing phase ``omega_d t`` of each impulse [rad], ``phases[0] = 0``.
    """

    amplitudes: NDArray[np.float64]
    phases: NDArray[np.float64]


def _check(name: str, omega: float, zeta: float) -> None:
    if not (math.isfinite(omega) and omega > 0 and math.isfinite(zeta) and 0 <= zeta < 1):
        raise ValueError(f"{name} shaper needs omega > 0 and 0 <= zeta < 1, got {omega!r}, {zeta!r}")


def _damped_ratio(zeta: float) -> float:
    """``K = exp(-zeta pi / sqrt(1 - zeta^2))``: the decay of the swing over half a damped period."""
    if not (math.isfinite(zeta) and 0 <= zeta < 1):
        raise ValueError(f"the damping ratio zeta must be in [0, 1), got {zeta!r}")
    return math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))


def residual_vibration(shaper: Shaper, omega: float, zeta: float, design_omega: float) -> float:
    """Residual swing of a shaped impulse relative to an unshaped one (Singer & Seering's ``V``).

    Parameters
    ----------
    shaper : Shaper
        Designed for ``design_omega`` (its phases are converted to times with the design
        frequency's damped value).
    omega, zeta : float
        Natural frequency [rad/s] and damping ratio of the plant it is applied to.
    design_omega : float
        Natural frequency the shaper was designed for [rad/s].

    Returns
    -------
    float
        ``V = exp(-zeta omega t_n) |sum_i A_i exp(zeta omega t_i) exp(j omega_d t_i)|``.
    """
    t = impulse_times(shaper, design_omega, zeta)
    wd = omega * math.sqrt(1.0 - zeta**2)
    weights = shaper.amplitudes * np.exp(zeta * omega * (t - t[-1]))
    return float(abs(np.sum(weights * np.exp(1j * wd * t))))


def zv_shaper(zeta: float = 0.0) -> Shaper:
    """Zero vibration: ``[1, K] / (1 + K)`` at phases ``[0, pi]``.

    Parameters
    ----------
    zeta : float
        Design damping ratio, in ``[0, 1)``; ``K = exp(-zeta pi / sqrt(1 - zeta^2))``.

    Returns
    -------
    Shaper
        Two impulses.
    """
    k = _damped_ratio(zeta)
    return Shaper(np.array([1.0, k]) / (1.0 + k), np.array([0.0, math.pi]))


def zvd_shaper(zeta: float = 0.0) -> Shaper:
    """Zero vibration and derivative: ``[1, 2K, K^2] / (1 + K)^2`` at ``[0, pi, 2 pi]``; the
    vibration's slope against frequency also vanishes at the design frequency.

    Parameters
    ----------
    zeta : float
        Design damping ratio, in ``[0, 1)``.

    Returns
    -------
    Shaper
        Three impulses.
    """
    k = _damped_ratio(zeta)
    return Shaper(np.array([1.0, 2.0 * k, k**2]) / (1.0 + k) ** 2, np.array([0.0, math.pi, 2.0 * math.pi]))


#: Default EI vibration tolerance (module docstring).
EI_TOLERANCE = 0.01


def ei_shaper(zeta: float = 0.0, tolerance: float = EI_TOLERANCE) -> Shaper:
    """Extra insensitive: three impulses at ``[0, pi, 2 pi]`` that leave the residual
    vibration equal to ``tolerance`` at the design frequency, as a local maximum, so that it
    stays below ``tolerance`` over a wide band around it (two zeros either side).

    Undamped, the closed form is ``[(1+V)/4, (1-V)/2, (1+V)/4]`` with ``V = tolerance``.
    With damping, impulse ``i`` is weighted by ``K^i`` (the same correction as in ZV and
    ZVD, which cancels the decay between impulses) and ``V`` is raised to
    ``tol (1+K)^2 / (4 K^2 - tol (1-K)^2)`` so that the design-point vibration is exactly
    ``tolerance`` again; the maximum then sits at the design point only approximately
    (exactly when undamped).

    Parameters
    ----------
    zeta : float
        Design damping ratio, in ``[0, 1)``.
    tolerance : float
        The residual vibration allowed at the design frequency, in ``(0, 1)``.

    Returns
    -------
    Shaper
        Three impulses.
    """
    if not (0.0 < tolerance < 1.0):
        raise ValueError(f"ei shaper tolerance must be in (0, 1), got {tolerance!r}")
    k = _damped_ratio(zeta)
    v = tolerance * (1 + k) ** 2 / (4 * k**2 - tolerance * (1 - k) ** 2)
    if not (0.0 < v < 1.0):
        raise ValueError(f"ei shaper has no solution for zeta={zeta!r}, tolerance={tolerance!r}")
    weights = np.array([(1 + v) / 4, (1 - v) / 2 * k, (1 + v) / 4 * k**2])
    return Shaper(weights / weights.sum(), np.array([0.0, math.pi, 2.0 * math.pi]))


def impulse_times(shaper: Shaper, omega: float, zeta: float = 0.0) -> NDArray[np.float64]:
    """Times of the shaper's impulses on a constant rope length,
    ``t_i = phi_i / (omega sqrt(1 - zeta^2))`` [s].

    Parameters
    ----------
    shaper : Shaper
        The impulse sequence.
    omega, zeta : float
        Design natural frequency [rad/s] and damping ratio.

    Returns
    -------
    ndarray
        The impulses' times [s], the first 0.
    """
    _check("impulse_times", omega, zeta)
    return shaper.phases / (omega * math.sqrt(1.0 - zeta**2))


def _as_pair(shaper: Shaper, omega: float, zeta: float) -> tuple[NDArray, NDArray]:
    return shaper.amplitudes, impulse_times(shaper, omega, zeta)


def zv(omega: float, zeta: float = 0.0) -> tuple[NDArray, NDArray]:
    """Zero-vibration shaper: amplitudes ``[1, K] / (1 + K)`` at ``[0, T_d / 2]``,
    ``K = exp(-zeta pi / sqrt(1 - zeta^2))``, ``T_d = 2 pi / (omega sqrt(1 - zeta^2))``.

    Parameters
    ----------
    omega : float
        Undamped natural frequency [rad/s].
    zeta : float
        Damping ratio in [0, 1).

    Examples
    --------
    Two equal impulses half a period apart on an undamped swing of 2 rad/s:

    >>> amplitudes, times = zv(omega=2.0)
    >>> amplitudes.tolist(), [round(float(t), 4) for t in times]
    ([0.5, 0.5], [0.0, 1.5708])
    """
    _check("zv", omega, zeta)
    return _as_pair(zv_shaper(zeta), omega, zeta)


def zvd(omega: float, zeta: float = 0.0) -> tuple[NDArray, NDArray]:
    """ZVD shaper: ``[1, 2K, K^2] / (1 + K)^2`` at ``[0, T_d / 2, T_d]`` (see :func:`zv`)."""
    _check("zvd", omega, zeta)
    return _as_pair(zvd_shaper(zeta), omega, zeta)


def ei(omega: float, zeta: float = 0.0, tolerance: float = EI_TOLERANCE) -> tuple[NDArray, NDArray]:
    """EI shaper with vibration tolerance ``tolerance`` at ``[0, T_d / 2, T_d]`` (:func:`ei_shaper`)."""
    _check("ei", omega, zeta)
    return _as_pair(ei_shaper(zeta, tolerance), omega, zeta)


#: Shaper name -> ``f(zeta=0) -> Shaper`` (impulses on the swing phase).
SHAPER_DESIGNS = {"zv": zv_shaper, "zvd": zvd_shaper, "ei": ei_shaper}

#: Shaper name -> ``f(omega, zeta=0) -> (amplitudes, times)``.
SHAPERS = {"zv": zv, "zvd": zvd, "ei": ei}
