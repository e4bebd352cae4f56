"""Piecewise-constant trolley acceleration profiles and their exact integrals."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class AccelerationProfile:
    """``a(t) = values[i]`` for ``breaks[i] <= t < breaks[i+1]``, zero outside.

    Attributes
    ----------
    breaks : ndarray, shape (n + 1,)
        Increasing switch times [s], ``breaks[0] = 0``.
    values : ndarray, shape (n,)
        Acceleration on each interval [m/s^2].
    """

    breaks: NDArray[np.float64]
    values: NDArray[np.float64]

    @property
    def duration(self) -> float:
        """Time of the last switch [s]."""
        return float(self.breaks[-1])

    @cached_property
    def _cumulative(self) -> tuple[NDArray, NDArray]:
        """Speed and position at every break, computed once: every policy step reads them."""
        dt = np.diff(self.breaks)
        v = np.concatenate(([0.0], np.cumsum(self.values * dt)))
        x = np.concatenate(([0.0], np.cumsum(v[:-1] * dt + 0.5 * self.values * dt**2)))
        return v, x

    def velocity(self, t: float) -> float:
        """Trolley speed at ``t`` [m/s], starting from rest."""
        return float(self.integral(t)[0])

    def position(self, t: float) -> float:
        """Distance covered by ``t`` [m]."""
        return float(self.integral(t)[1])

    def integral(self, t: float) -> tuple[float, float]:
        """``(velocity, position)`` at ``t``."""
        t = min(max(t, 0.0), self.duration)
        v, x = self._cumulative
        i = int(np.clip(np.searchsorted(self.breaks, t, side="right") - 1, 0, len(self.values) - 1))
        tau = t - self.breaks[i]
        a = self.values[i]
        return v[i] + a * tau, x[i] + v[i] * tau + 0.5 * a * tau**2

    def positions(self, t: NDArray) -> NDArray:
        """:meth:`position` at each of the times ``t``, vectorized."""
        v, x = self._cumulative
        tc = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        i = np.clip(np.searchsorted(self.breaks, tc, side="right") - 1, 0, len(self.values) - 1)
        tau = tc - self.breaks[i]
        a = self.values[i]
        return x[i] + v[i] * tau + 0.5 * a * tau**2

    def mean_accel(self, t0: float, t1: float) -> float:
        """Mean acceleration over ``[t0, t1]`` [m/s^2]."""
        return (self.velocity(t1) - self.velocity(t0)) / (t1 - t0)

    def shaped(self, amplitudes: NDArray, delays: NDArray) -> AccelerationProfile:
        """Convolution with an impulse sequence (input shaping)."""
        breaks = np.unique(np.concatenate([self.breaks + d for d in delays]))
        mids = 0.5 * (breaks[:-1] + breaks[1:])
        values = np.zeros_like(mids)
        for amp, d in zip(amplitudes, delays):
            values += amp * self.at(mids - d)
        return AccelerationProfile(breaks, values)

    def at(self, t: NDArray) -> NDArray:
        """``a(t)`` elementwise."""
        t = np.asarray(t, dtype=float)
        i = np.searchsorted(self.breaks, t, side="right") - 1
        inside = (i >= 0) & (i < len(self.values))
        return np.where(inside, self.values[np.clip(i, 0, len(self.values) - 1)], 0.0)


def trapezoid(distance: float, max_speed: float, max_accel: float) -> AccelerationProfile:
    """Fastest rest-to-rest move of a point mass under ``|v| <= max_speed``, ``|a| <= max_accel``:
    accelerate, cruise, decelerate (a triangle when the distance is too short to cruise)."""
    if not (max_speed > 0 and max_accel > 0 and math.isfinite(distance)):
        raise ValueError(
            f"trapezoid needs max_speed > 0, max_accel > 0 and a finite distance, got "
            f"{max_speed!r}, {max_accel!r}, {distance!r}"
        )
    d = abs(distance)
    sign = 1.0 if distance >= 0 else -1.0
    if d == 0.0:
        return AccelerationProfile(np.array([0.0, 0.0]), np.array([0.0]))
    t_acc = max_speed / max_accel
    if d >= max_speed * t_acc:
        t_cruise = d / max_speed - t_acc
    else:
        t_acc, t_cruise = math.sqrt(d / max_accel), 0.0
    breaks = np.array([0.0, t_acc, t_acc + t_cruise, 2 * t_acc + t_cruise])
    values = sign * max_accel * np.array([1.0, 0.0, -1.0])
    return AccelerationProfile(breaks, values)
