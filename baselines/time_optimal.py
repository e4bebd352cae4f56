"""Minimum-time swing-free rest-to-rest transfer: a linear program on the sampled linear crane.

The trolley acceleration is held constant over each control period (zero-order hold), the
1D crane is linearized about the hanging rest state (the ``"acceleration"`` drive's
:meth:`~crane_gym.models.crane1d.Crane1DPlant.linearize`, state ``[x, x', theta, theta']``) and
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

The policy (:class:`TimeOptimalTransfer`) solves the same problem on the env's own
actuator model (the velocity servo's or the force drive's linearization, the command box
``|u| <= u_max`` and the acceleration bounded at each period's start) and tracks the planned
samples with the discrete LQR, so on every drive the linear model ends exactly at rest.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog
from scipy.signal import cont2discrete

from baselines.lqr import lqr_gain
from baselines.policy import Policy, trolley_index
from baselines.profiles import AccelerationProfile, trapezoid
from crane_gym.models import CraneParams
from crane_gym.models.crane1d import Crane1DPlant
from crane_gym.models.drives import AccelerationDrive, Drive


def discrete_crane(params: CraneParams, dt: float) -> tuple[NDArray, NDArray]:
    """Exact zero-order-hold discretization ``(Phi, Gamma)`` of the linear crane with the
    trolley acceleration as input, state ``[x, x', theta, theta']``."""
    A, B = Crane1DPlant(params).linearize((AccelerationDrive(params.max_accel, params.max_speed),))
    Phi, Gamma, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), dt, method="zoh")
    return Phi, Gamma


def _solve(params: CraneParams, distance: float, dt: float, n: int) -> NDArray | None:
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
    if not isinstance(params, CraneParams):
        raise ValueError(f"params must be a CraneParams, got {params!r}")
    if not (isinstance(distance, (int, float, np.floating)) and math.isfinite(distance)):
        raise ValueError(f"distance must be a finite number [m], got {distance!r}")
    if not (isinstance(dt, (int, float, np.floating)) and math.isfinite(dt) and 0 < dt <= 1.0):
        raise ValueError(f"dt must be a number in (0, 1] s, got {dt!r}")


def time_optimal_plan(params: CraneParams, distance: float, dt: float) -> AccelerationProfile:
    """The minimum-time swing-free move as a piecewise-constant acceleration profile on the
    ``dt`` grid.

    Parameters
    ----------
    params : CraneParams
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


def time_optimal_bound(params: CraneParams, distance: float, dt: float) -> float:
    """Minimum transport time [s] of a swing-free rest-to-rest transfer of ``distance`` [m]
    under ``|a| <= max_accel``, ``|v| <= max_speed`` with the acceleration held over periods of
    ``dt`` [s], on the linear model (see the module docstring)."""
    return time_optimal_plan(params, distance, dt).duration


def discrete_actuator(drive: Drive, params: CraneParams, dt: float) -> tuple[NDArray, NDArray]:
    """Exact zero-order-hold discretization ``(Phi, Gamma)`` of the 1D crane's linearization
    with ``drive``, the input in the physical command's units."""
    A, B = Crane1DPlant(params).linearize((drive,))
    Phi, Gamma, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), dt, method="zoh")
    return Phi, Gamma


def _solve_commands(
    drive: Drive, params: CraneParams, distance: float, dt: float, n: int
) -> tuple[NDArray, NDArray] | None:
    """Held commands and sampled states of a swing-free ``n``-step move on the actuator's
    own linear model, or ``None``: the LP of the module docstring with the command box
    ``|u| <= u_max``, the speed limit at the samples and the trolley acceleration
    ``A[1] s_k + B[1] u_k`` bounded by ``max_accel`` at each period's start (on the velocity
    servo the acceleration only decays within a period; on the acceleration drive it is
    the command itself)."""
    A, B = Crane1DPlant(params).linearize((drive,))
    Phi, Gamma = discrete_actuator(drive, params, dt)
    scale = drive.scale
    # States s_1..s_n as linear maps of the normalized commands w (u = scale w), s_0 = 0.
    S = np.zeros((n + 1, 4, n))
    for k in range(n):
        S[k + 1] = Phi @ S[k]
        S[k + 1][:, k] += Gamma[:, 0] * scale
    eye = np.eye(n)
    speed = S[1:, 1, :]
    accel = S[:-1, :, :].transpose(0, 2, 1) @ A[1] + np.diag(np.full(n, B[1, 0] * scale))
    zeros = np.zeros((n, n))
    A_ub = np.block(
        [[eye, -eye], [-eye, -eye], [speed, zeros], [-speed, zeros], [accel, zeros], [-accel, zeros]]
    )
    b_ub = np.concatenate(
        [np.zeros(2 * n), np.full(2 * n, params.max_speed), np.full(2 * n, params.max_accel)]
    )
    A_eq = np.hstack([S[n], np.zeros((4, n))])
    b_eq = np.array([distance, 0.0, 0.0, 0.0])
    bounds = [(-1.0, 1.0)] * n + [(0.0, 1.0)] * n
    cost = np.concatenate([np.zeros(n), np.ones(n)])
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.status != 0:
        return None
    w = np.asarray(res.x[:n])
    return w * scale, S @ w


def time_optimal_commands(
    drive: Drive, params: CraneParams, distance: float, dt: float
) -> tuple[NDArray, NDArray]:
    """The minimum-time swing-free move on ``actuator``'s own sampled linear model.

    Returns
    -------
    commands : ndarray, shape (N,)
        Physical commands held over each period (acceleration, servo speed or force).
    states : ndarray, shape (N + 1, 4)
        The model's states ``[x, x', theta, theta']`` at the samples, ending at
        ``[distance, 0, 0, 0]``.

    On the acceleration drive this is :func:`time_optimal_plan`; the velocity servo and the
    force drive take a period or two longer, because their acceleration cannot be held
    at the limit over a whole period.
    """
    _check(params, distance, dt)
    if distance == 0.0:
        return np.zeros(0), np.zeros((1, 4))
    lo = max(1, math.floor(time_optimal_bound(params, distance, dt) / dt) - 1)
    hi = lo + 8
    best = _solve_commands(drive, params, distance, dt, hi)
    while best is None:
        lo, hi = hi, 2 * hi
        if hi * dt > 1e4:
            raise ValueError(f"no swing-free move of {distance!r} m found within {hi * dt:.0f} s")
        best = _solve_commands(drive, params, distance, dt, hi)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        sol = _solve_commands(drive, params, distance, dt, mid)
        if sol is None:
            lo = mid
        else:
            hi, best = mid, sol
    return best


class TimeOptimalTransfer(Policy):
    """Plays the minimum-time move of the env's own actuator model
    (:func:`time_optimal_commands`, planned on the nominal model at the env's control
    period), with the discrete LQR (:func:`baselines.lqr.lqr_gain`) tracking the planned
    samples, ``u = u_k - K (s - s_k)``, and holding the target after the move.

    Parameters
    ----------
    env : gymnasium.Env
    nominal : dict, optional
        Parameter overrides for the design model.
    """

    def __init__(self, env: Any, nominal: dict[str, Any] | None = None) -> None:
        base = env.unwrapped
        self.design = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.drive = Crane1DPlant(self.design).make_drives(base.actuator)[0]
        self.dt = base.dt
        self._obs = trolley_index(env)[0]
        self.scale = self.drive.scale
        self.gain, *_ = lqr_gain(self.drive, self.design, self.dt)
        self._plans: dict[float, tuple[NDArray, NDArray]] = {}
        self._commands = np.zeros(0)
        self._states = np.zeros((1, 4))
        self._k = 0
        self._started = False

    def plan(self, distance: float) -> tuple[NDArray, NDArray]:
        """Commands and sampled states of the move over ``distance`` [m] (cached)."""
        key = float(distance)
        if key not in self._plans:
            self._plans[key] = time_optimal_commands(self.drive, self.design, key, self.dt)
        return self._plans[key]

    @property
    def duration(self) -> float:
        """Length of the present episode's move [s]."""
        return len(self._commands) * self.dt

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        if starting or not self._started:
            distance = -float(obs[self._obs[0]])
            self._commands, states = self.plan(distance)
            # Planned states relative to the target, like the observation.
            self._states = states - np.array([distance, 0.0, 0.0, 0.0])
            self._k = 0
            self._started = True
        k = self._k
        self._k += 1
        if k < len(self._commands):
            u_ff, ref = self._commands[k], self._states[k]
        else:
            u_ff, ref = 0.0, np.zeros(4)
        u = u_ff - float(self.gain[0] @ (obs[self._obs] - ref))
        return np.clip(np.array([u / self.scale], dtype=np.float32), -1.0, 1.0)
