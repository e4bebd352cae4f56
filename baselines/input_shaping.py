"""Input shapers for an undamped (or lightly damped) pendulum: ZV.

Singer & Seering's zero-vibration shaper: impulses whose responses cancel at the swing
frequency. The ZVD and EI shapers of the classical-controllers set extend this table.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray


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
    if not (omega > 0 and 0 <= zeta < 1):
        raise ValueError(f"zv shaper needs omega > 0 and 0 <= zeta < 1, got {omega!r}, {zeta!r}")
    root = math.sqrt(1.0 - zeta**2)
    k = math.exp(-zeta * math.pi / root)
    half_period = math.pi / (omega * root)
    return np.array([1.0, k]) / (1.0 + k), np.array([0.0, half_period])


SHAPERS = {"zv": zv}
