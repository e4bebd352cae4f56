"""Fixed-step integration of batched state equations."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Derivative = Callable[[NDArray[np.float64]], NDArray[np.float64]]


def rk4(f: Derivative, state: NDArray[np.float64], dt: float, substeps: int) -> NDArray[np.float64]:
    """Advance ``state`` by ``dt`` with ``substeps`` classical Runge-Kutta 4 steps.

    Parameters
    ----------
    f : callable
        Autonomous derivative ``f(state) -> d state / dt``; any input held over the control
        period is captured by the closure.
    state : ndarray, shape (..., n)
        Batched state.
    dt : float
        Control period [s].
    substeps : int
        Physics steps per control period; the step is ``dt / substeps``.
    """
    h = dt / substeps
    y = state
    for _ in range(substeps):
        k1 = f(y)
        k2 = f(y + 0.5 * h * k1)
        k3 = f(y + 0.5 * h * k2)
        k4 = f(y + h * k3)
        y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return y
