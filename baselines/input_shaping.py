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
``ei``   ``[1+V, 2(1-V), 1+V] / 4``       ``[0, pi, 2 pi]``   about +-20 % (``V`` = 5 %)
=======  ===============================  ==================  ================================

Each shaper is stored by the *swing phase* of its impulses (radians of the damped swing,
``phi(t) = integral of omega_d``), not by their times, so one definition serves a
constant rope length (``t_i = phi_i / omega_d``, :func:`impulse_times` without a phase
function) and a changing one: pass the accumulated phase ``phi(t)`` of the rope-length
history and the times come from inverting it (:func:`impulse_times` with ``phase=``). Only
the constant-length case is used by the 1D crane so far; :func:`swing_phase` builds
``phi(t)`` from a rope-length history for the hoisting crane (the impulse amplitudes are
then only approximately right: the swing's amplitude also changes with the length).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq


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
    """Zero vibration: ``[1, K] / (1 + K)`` at phases ``[0, pi]``."""
    k = _damped_ratio(zeta)
    return Shaper(np.array([1.0, k]) / (1.0 + k), np.array([0.0, math.pi]))


def zvd_shaper(zeta: float = 0.0) -> Shaper:
    """Zero vibration and derivative: ``[1, 2K, K^2] / (1 + K)^2`` at ``[0, pi, 2 pi]``; the
    vibration's slope against frequency also vanishes at the design frequency."""
    k = _damped_ratio(zeta)
    return Shaper(np.array([1.0, 2.0 * k, k**2]) / (1.0 + k) ** 2, np.array([0.0, math.pi, 2.0 * math.pi]))


def ei_shaper(zeta: float = 0.0, tolerance: float = 0.05) -> Shaper:
    """Extra insensitive: three impulses at ``[0, pi, 2 pi]`` that leave the residual
    vibration equal to ``tolerance`` at the design frequency, as a local maximum, so that it
    stays below ``tolerance`` over a wide band around it (two zeros either side).

    Undamped, the closed form is ``[(1+V)/4, (1-V)/2, (1+V)/4]`` with ``V = tolerance``.
    With damping, impulse ``i`` is weighted by ``K^i`` (the same correction as in ZV and
    ZVD, which cancels the decay between impulses) and ``V`` is raised to
    ``tol (1+K)^2 / (4 K^2 - tol (1-K)^2)`` so that the design-point vibration is exactly
    ``tolerance`` again; the maximum then sits at the design point only approximately
    (exactly when undamped).
    """
    if not (0.0 < tolerance < 1.0):
        raise ValueError(f"ei shaper tolerance must be in (0, 1), got {tolerance!r}")
    k = _damped_ratio(zeta)
    v = tolerance * (1 + k) ** 2 / (4 * k**2 - tolerance * (1 - k) ** 2)
    if not (0.0 < v < 1.0):
        raise ValueError(f"ei shaper has no solution for zeta={zeta!r}, tolerance={tolerance!r}")
    weights = np.array([(1 + v) / 4, (1 - v) / 2 * k, (1 + v) / 4 * k**2])
    return Shaper(weights / weights.sum(), np.array([0.0, math.pi, 2.0 * math.pi]))


def impulse_times(
    shaper: Shaper,
    omega: float,
    zeta: float = 0.0,
    phase: Callable[[float], float] | None = None,
    horizon: float = 1e3,
) -> NDArray[np.float64]:
    """Times of the shaper's impulses [s].

    Parameters
    ----------
    shaper : Shaper
    omega, zeta : float
        Design natural frequency [rad/s] and damping ratio; with a constant rope length
        ``t_i = phi_i / (omega sqrt(1 - zeta^2))``.
    phase : callable, optional
        Accumulated damped swing phase ``phi(t) = integral_0^t omega_d(s) ds`` of a changing
        rope length, increasing, ``phi(0) = 0``; the times then solve ``phi(t_i) = phi_i``.
    horizon : float
        Latest time searched with ``phase`` [s].
    """
    _check("impulse_times", omega, zeta)
    if phase is None:
        return shaper.phases / (omega * math.sqrt(1.0 - zeta**2))
    times = [0.0]
    for target in shaper.phases[1:]:
        if not phase(horizon) > target:
            raise ValueError(f"phase function never reaches {target!r} rad within {horizon} s")
        times.append(brentq(lambda t, target=target: phase(t) - target, 0.0, horizon, xtol=1e-12))
    return np.asarray(times)


def swing_phase(
    rope_length: Callable[[float], float],
    gravity: float,
    horizon: float,
    zeta: float = 0.0,
    step: float = 0.01,
) -> Callable[[float], float]:
    """Accumulated damped swing phase ``phi(t) = integral_0^t sqrt(1 - zeta^2) sqrt(g / l(s)) ds``
    of a rope-length history, for :func:`impulse_times` (``phase=``).

    Parameters
    ----------
    rope_length : callable
        ``l(t)`` [m], positive over ``[0, horizon]``.
    gravity : float
        ``g`` [m/s^2].
    horizon : float
        Last time the phase is needed at [s]; beyond it the frequency is held at ``l(horizon)``.
    zeta : float
        Damping ratio, taken constant.
    step : float
        Integration grid [s] (trapezoidal rule; the phase is interpolated linearly between).
    """
    if not (math.isfinite(horizon) and horizon > 0 and step > 0 and gravity > 0 and 0 <= zeta < 1):
        raise ValueError(
            f"swing_phase needs horizon > 0, step > 0, gravity > 0 and 0 <= zeta < 1, got "
            f"{horizon!r}, {step!r}, {gravity!r}, {zeta!r}"
        )
    t = np.linspace(0.0, horizon, max(2, math.ceil(horizon / step) + 1))
    lengths = np.array([float(rope_length(x)) for x in t])
    if not np.all(np.isfinite(lengths) & (lengths > 0)):
        raise ValueError("rope_length must stay finite and > 0 over [0, horizon]")
    w = math.sqrt(1.0 - zeta**2) * np.sqrt(gravity / lengths)
    phi = np.concatenate(([0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t))))

    def phase(time: float) -> float:
        if time <= horizon:
            return float(np.interp(time, t, phi))
        return float(phi[-1] + w[-1] * (time - horizon))

    return phase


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
    """
    _check("zv", omega, zeta)
    return _as_pair(zv_shaper(zeta), omega, zeta)


def zvd(omega: float, zeta: float = 0.0) -> tuple[NDArray, NDArray]:
    """ZVD shaper: ``[1, 2K, K^2] / (1 + K)^2`` at ``[0, T_d / 2, T_d]`` (see :func:`zv`)."""
    _check("zvd", omega, zeta)
    return _as_pair(zvd_shaper(zeta), omega, zeta)


def ei(omega: float, zeta: float = 0.0, tolerance: float = 0.05) -> tuple[NDArray, NDArray]:
    """EI shaper with vibration tolerance ``tolerance`` at ``[0, T_d / 2, T_d]`` (:func:`ei_shaper`)."""
    _check("ei", omega, zeta)
    return _as_pair(ei_shaper(zeta, tolerance), omega, zeta)


#: Shaper name -> ``f(zeta=0) -> Shaper`` (impulses on the swing phase).
SHAPER_DESIGNS = {"zv": zv_shaper, "zvd": zvd_shaper, "ei": ei_shaper}

#: Shaper name -> ``f(omega, zeta=0) -> (amplitudes, times)``.
SHAPERS = {"zv": zv, "zvd": zvd, "ei": ei}
