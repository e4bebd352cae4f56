"""Minimum-time swing-free rest-to-rest transfer: a linear program on the sampled linear crane.

The trolley acceleration is held constant over each control period (zero-order hold), the
planar crane is linearized about the hanging rest state (the ``"acceleration"`` actuator's
:meth:`~crane_gym.models.Actuator.linearize`, state ``[x, x', theta, theta']``) and
discretized exactly at the period ``dt`` (:func:`scipy.signal.cont2discrete`, ``zoh``). For
``N`` periods the question "is there a move of ``N`` steps?" is the linear feasibility
problem

    ``s_N = Phi^N s_0 + sum_k Phi^(N-1-k) Gamma a_k = [d, 0, 0, 0]``,
    ``|a_k| <= max_accel``,  ``|v_k| = |dt sum_(j<k) a_j| <= max_speed`` (k = 1..N),

solved by :func:`scipy.optimize.linprog` (HiGHS). The speed is linear in time between
samples under a held acceleration, so bounding it at the samples bounds it everywhere. A
feasible ``N`` stays feasible at ``N + 1`` (append a rest step), so the least ``N`` is found by
bisection; ``N dt`` is the minimum transport time at that control period, the lower bound
every controller sampled at ``dt`` can be compared with. Among the minimum-time moves the
LP picks the one of least total ``|a|`` (an L1 objective), which removes needless
acceleration chatter.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog
from scipy.signal import cont2discrete

from baselines.open_loop import PlannedTransfer
from baselines.profiles import AccelerationProfile, trapezoid
from crane_gym.models import PlanarCraneParams
from crane_gym.models.actuators import make_actuator


def discrete_crane(params: PlanarCraneParams, dt: float) -> tuple[NDArray, NDArray]:
    """Exact zero-order-hold discretization ``(Phi, Gamma)`` of the linear crane with the
    trolley acceleration as input, state ``[x, x', theta, theta']``."""
    A, B = make_actuator("acceleration").linearize(params)
    Phi, Gamma, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), dt, method="zoh")
    return Phi, Gamma


def _solve(params: PlanarCraneParams, distance: float, dt: float, n: int) -> NDArray | None:
    """Accelerations ``a_0..a_{n-1}`` of a swing-free move in ``n`` steps, or ``None``."""
    Phi, Gamma = discrete_crane(params, dt)
    # Column k of the reachability map: Phi^(n-1-k) Gamma.
    cols = np.empty((4, n))
    p = Gamma[:, 0].copy()
    for k in range(n - 1, -1, -1):
        cols[:, k] = p
        p = Phi @ p
    # Variables [a (n), s (n)] with |a_k| <= s_k, minimize sum s.
    eye = np.eye(n)
    lower = np.tril(np.ones((n, n))) * dt  # v_k after step k
    zeros = np.zeros((n, n))
    A_ub = np.block([[eye, -eye], [-eye, -eye], [lower, zeros], [-lower, zeros]])
    b_ub = np.concatenate([np.zeros(2 * n), np.full(2 * n, params.max_speed)])
    A_eq = np.hstack([cols, np.zeros((4, n))])
    b_eq = np.array([distance, 0.0, 0.0, 0.0])
    bounds = [(-params.max_accel, params.max_accel)] * n + [(0.0, params.max_accel)] * n
    cost = np.concatenate([np.zeros(n), np.ones(n)])
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.status != 0:
        return None
    return np.asarray(res.x[:n])


def _check(params: Any, distance: float, dt: float) -> None:
    if not isinstance(params, PlanarCraneParams):
        raise ValueError(f"params must be a PlanarCraneParams, got {type(params).__name__}")
    if not (isinstance(distance, (int, float, np.floating)) and math.isfinite(distance)):
        raise ValueError(f"distance must be a finite number [m], got {distance!r}")
    if not (isinstance(dt, (int, float, np.floating)) and math.isfinite(dt) and 0 < dt <= 1.0):
        raise ValueError(f"dt must be a number in (0, 1] s, got {dt!r}")


def time_optimal_plan(params: PlanarCraneParams, distance: float, dt: float) -> AccelerationProfile:
    """The minimum-time swing-free move as a piecewise-constant acceleration profile on the
    ``dt`` grid.

    Parameters
    ----------
    params : PlanarCraneParams
        Design model (rope length, damping, ``max_accel``, ``max_speed``).
    distance : float
        Signed transfer distance [m].
    dt : float
        Control period [s] (the acceleration is held over each period).

    Raises
    ------
    ValueError
        For bad arguments.
    """
    _check(params, distance, dt)
    if distance == 0.0:
        return AccelerationProfile(np.array([0.0, 0.0]), np.array([0.0]))
    # The rigid-body bang-bang time is a lower bound; a ZVD-shaped trapezoid is feasible in
    # continuous time, so twice its length (plus a margin for sampling) brackets the answer.
    rigid = trapezoid(distance, params.max_speed, params.max_accel).duration
    lo = max(1, math.floor(rigid / dt) - 1)  # infeasible or tight
    hi = math.ceil((rigid + 2.0 * params.period) / dt) + 4
    best = _solve(params, distance, dt, hi)
    while best is None:
        lo, hi = hi, 2 * hi
        if hi * dt > 1e4:
            raise ValueError(f"no swing-free move of {distance!r} m found within {hi * dt:.0f} s")
        best = _solve(params, distance, dt, hi)
    if _solve(params, distance, dt, lo) is not None:
        hi, best = lo, _solve(params, distance, dt, lo)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        sol = _solve(params, distance, dt, mid)
        if sol is None:
            lo = mid
        else:
            hi, best = mid, sol
    breaks = dt * np.arange(hi + 1, dtype=float)
    return AccelerationProfile(breaks, best)


def time_optimal_bound(params: PlanarCraneParams, distance: float, dt: float) -> float:
    """Minimum transport time [s] of a swing-free rest-to-rest transfer of ``distance`` [m]
    under ``|a| <= max_accel``, ``|v| <= max_speed`` with the acceleration held over periods of
    ``dt`` [s], on the linear model (see the module docstring)."""
    return time_optimal_plan(params, distance, dt).duration


class TimeOptimalTransfer(PlannedTransfer):
    """Plays the minimum-time move (:func:`time_optimal_plan`), planned on the nominal model
    at the env's control period, through the actuator's inverse like every planned transfer
    (:class:`~baselines.open_loop.PlannedTransfer`).

    Parameters
    ----------
    env : gymnasium.Env
    nominal : dict, optional
        Parameter overrides for the design model.
    tracking_bandwidth : float, optional
        See :class:`~baselines.open_loop.PlannedTransfer`.
    """

    def __init__(
        self, env: Any, nominal: dict[str, Any] | None = None, tracking_bandwidth: float | None = None
    ) -> None:
        super().__init__(env, shaper=None, nominal=nominal, tracking_bandwidth=tracking_bandwidth)

    def plan(self, distance: float) -> AccelerationProfile:
        """The minimum-time acceleration profile for ``distance`` [m]."""
        return time_optimal_plan(self.design, float(distance), self.dt)
