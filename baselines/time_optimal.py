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
from collections.abc import Callable
from dataclasses import dataclass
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
from crane_gym.models.drives import AccelerationDrive, Drive, HoistDrive
from crane_gym.models.hoisting import HoistPlant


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

    Returns
    -------
    AccelerationProfile
        The held accelerations; the payload is at rest at ``distance`` at its end.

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
    ``dt`` [s], on the linear model (see the module docstring).

    Parameters
    ----------
    params : CraneParams
        Design model.
    distance : float
        Signed transfer distance [m].
    dt : float
        Control period [s].

    Returns
    -------
    float
        The bound [s]: the duration of :func:`time_optimal_plan`.
    """
    return time_optimal_plan(params, distance, dt).duration


def discrete_actuator(drive: Drive, params: CraneParams, dt: float) -> tuple[NDArray, NDArray]:
    """Exact zero-order-hold discretization ``(Phi, Gamma)`` of the 1D crane's linearization
    with ``drive``, the input in the physical command's units."""
    A, B = Crane1DPlant(params).linearize((drive,))
    Phi, Gamma, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), dt, method="zoh")
    return Phi, Gamma


@dataclass(frozen=True)
class SampledModel:
    """A linear model sampled at the control period, one entry per period (the last entry
    repeats for every later period): ``s_(k+1) = Phi_k s_k + Gamma_k u_k`` with ``u_k`` held
    over period ``k``, and the continuous ``A_k``, ``B_k`` at the period's start, from which
    the driven coordinate's acceleration there is ``A_k[speed] s_k + B_k[speed] u_k``.

    Attributes
    ----------
    Phi : ndarray, shape (periods, m, m)
    Gamma : ndarray, shape (periods, m)
    A : ndarray, shape (periods, m, m)
    B : ndarray, shape (periods, m)
    """

    Phi: NDArray
    Gamma: NDArray
    A: NDArray
    B: NDArray

    @classmethod
    def constant(cls, A: NDArray, B: NDArray, dt: float) -> SampledModel:
        """The time-invariant ``(A, B)`` (one input) discretized exactly (zero-order hold)."""
        m = A.shape[0]
        Phi, Gamma, *_ = cont2discrete((A, B, np.eye(m), np.zeros((m, 1))), dt, method="zoh")
        return cls(Phi[None], Gamma[None, :, 0], A[None], B[None, :, 0])

    def entry(self, k: int) -> int:
        """The entry that holds over period ``k``."""
        return min(k, len(self.Phi) - 1)


def _solve_sequence(
    model: SampledModel, scale: float, max_speed: float, max_accel: float, target: NDArray, n: int
) -> tuple[NDArray, NDArray] | None:
    """Held commands and sampled states of an ``n``-step rest-to-rest move from the origin to
    ``target`` on ``model``, or ``None``: the LP of the module docstring with the command box
    ``|u| <= scale``, the speed (state 1) within ``max_speed`` at the samples and the driven
    coordinate's acceleration ``A_k[1] s_k + B_k[1] u_k`` within ``max_accel`` at each period's
    start (on the velocity servo the acceleration only decays within a period; on the
    acceleration drive it is the command itself), the least total ``|u|``."""
    m = model.Phi.shape[1]
    # States s_1..s_n as linear maps of the normalized commands w (u = scale w), s_0 = 0.
    S = np.zeros((n + 1, m, n))
    accel = np.zeros((n, n))
    for k in range(n):
        e = model.entry(k)
        accel[k] = S[k].T @ model.A[e][1]
        accel[k, k] += model.B[e][1] * scale
        S[k + 1] = model.Phi[e] @ S[k]
        S[k + 1][:, k] += model.Gamma[e] * scale
    eye = np.eye(n)
    speed = S[1:, 1, :]
    zeros = np.zeros((n, n))
    A_ub = np.block(
        [[eye, -eye], [-eye, -eye], [speed, zeros], [-speed, zeros], [accel, zeros], [-accel, zeros]]
    )
    b_ub = np.concatenate([np.zeros(2 * n), np.full(2 * n, max_speed), np.full(2 * n, max_accel)])
    A_eq = np.hstack([S[n], np.zeros((m, n))])
    bounds = [(-1.0, 1.0)] * n + [(0.0, 1.0)] * n
    cost = np.concatenate([np.zeros(n), np.ones(n)])
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=target, bounds=bounds, method="highs")
    if res.status != 0:
        return None
    w = np.asarray(res.x[:n])
    return w * scale, S @ w


def _least_steps(solve: Callable[[int], Any], lo: int, hi: int, what: str, dt: float) -> Any:
    """The solution of ``solve(n)`` at the least feasible ``n``: ``hi`` doubled until feasible,
    then bisection above ``lo`` (a feasible ``n`` stays feasible at ``n + 1``: append a rest
    step)."""
    lo, hi = max(0, lo), max(hi, lo + 1)
    best = solve(hi)
    while best is None:
        lo, hi = hi, 2 * hi
        if hi * dt > 1e4:
            raise ValueError(f"no {what} found within {hi * dt:.0f} s")
        best = solve(hi)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        sol = solve(mid)
        if sol is None:
            lo = mid
        else:
            hi, best = mid, sol
    return best


def _solve_commands(
    drive: Drive, params: CraneParams, distance: float, dt: float, n: int
) -> tuple[NDArray, NDArray] | None:
    """:func:`_solve_sequence` on the 1D crane's own sampled linear model with ``drive``."""
    A, B = Crane1DPlant(params).linearize((drive,))
    target = np.array([distance, 0.0, 0.0, 0.0])
    model = SampledModel.constant(A, B, dt)
    return _solve_sequence(model, drive.scale, params.max_speed, params.max_accel, target, n)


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
    return _least_steps(
        lambda n: _solve_commands(drive, params, distance, dt, n),
        lo,
        lo + 8,
        f"swing-free move of {distance!r} m",
        dt,
    )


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


def hoist_profile(
    hoist: HoistDrive, initial_length: float, target_length: float, dt: float
) -> tuple[NDArray, NDArray]:
    """The hoist's own fastest rest-to-rest move from ``initial_length`` to ``target_length``
    [m] on its sampled linear model (the stiff winch, ``l'' = u``, or the velocity servo),
    ``|l'| <= hoist_max_speed`` at the samples and ``|l''| <= hoist_max_accel`` at each
    period's start: the LP of the module docstring on the rope length alone.

    Returns
    -------
    commands : ndarray, shape (N,)
        Physical hoist commands held over each period.
    states : ndarray, shape (N + 1, 2)
        ``[l, l']`` at the samples, from ``[initial_length, 0]`` to ``[target_length, 0]``.
    """
    change = float(target_length) - float(initial_length)
    if change == 0.0:
        return np.zeros(0), np.array([[float(initial_length), 0.0]])
    rate, gain = hoist.linearization()
    model = SampledModel.constant(np.array([[0.0, 1.0], [0.0, rate]]), np.array([[0.0], [gain]]), dt)
    target = np.array([change, 0.0])
    rigid = trapezoid(abs(change), hoist.max_speed, hoist.max_accel).duration
    lo = max(1, math.floor(rigid / dt) - 1)
    commands, states = _least_steps(
        lambda n: _solve_sequence(model, hoist.scale, hoist.max_speed, hoist.max_accel, target, n),
        lo,
        lo + 8,
        f"hoist move of {change!r} m",
        dt,
    )
    return commands, states + np.array([float(initial_length), 0.0])


def hoist_states_within(
    hoist: HoistDrive, states: NDArray, commands: NDArray, dt: float, substeps: int
) -> NDArray:
    """``[l, l']`` of the hoist's linear model at ``2 substeps + 1`` equally spaced instants of
    each period (every half substep, what an RK4 step of the trolley's model reads), shape
    ``(N, 2 substeps + 1, 2)``, under the held ``commands`` from the sampled ``states``."""
    rate, gain = hoist.linearization()
    A, B = np.array([[0.0, 1.0], [0.0, rate]]), np.array([[0.0], [gain]])
    Phi, Gamma, *_ = cont2discrete((A, B, np.eye(2), np.zeros((2, 1))), dt / (2 * substeps), method="zoh")
    out = np.empty((len(commands), 2 * substeps + 1, 2))
    for k, u in enumerate(commands):
        z = states[k]
        out[k, 0] = z
        for j in range(1, 2 * substeps + 1):
            z = Phi @ z + Gamma[:, 0] * u
            out[k, j] = z
    return out


def _axis_rows(plant: Any, axis: int) -> tuple[list[int], int]:
    """The trolley axis ``axis``'s ``[q, q', swing, swing']`` rows of a hoisting plant's state
    and its input column."""
    rows = getattr(plant, "AXIS_STATES", ((0, 1, 2, 3, 4, 5),))[axis]
    return list(rows[:4]), axis


def hoisting_model(
    plant: Any, drives: tuple[Drive, ...], axis: int, lengths: NDArray, dt: float, final_length: float
) -> SampledModel:
    """The trolley axis ``axis`` of a hoisting crane linearized about the hanging payload
    along a planned rope length, sampled at ``dt``: a linear *time-varying* model.

    Over each period the continuous model ``A(l, l')``, ``B(l)`` (the plant's own
    :meth:`~crane_gym.models.hoisting.HoistPlant.linearize` at the length and hoist speed
    of that instant, whose ``-2 l'/l`` term is what hoisting brings) is integrated with RK4
    on ``Phi' = A Phi``, ``Gamma' = A Gamma + B`` from ``Phi = I``, ``Gamma = 0``; after the
    profile the crane at ``final_length`` is time-invariant and discretized exactly.

    Parameters
    ----------
    plant : HoistPlant or Hoist2DPlant
        The design plant (its parameters give everything but the rope length).
    drives : tuple of Drive
        The plant's drives (trolley axes, then the hoist).
    axis : int
        Which trolley axis.
    lengths : ndarray, shape (N, 2 substeps + 1, 2)
        ``[l, l']`` at every half substep of each period (:func:`hoist_states_within`).
    dt : float
        Control period [s].
    final_length : float
        Rope length after the profile [m].
    """
    rows, col = _axis_rows(plant, axis)
    cls, p = type(plant), plant.params

    def continuous(l: float, ld: float) -> tuple[NDArray, NDArray]:
        A, B = cls(p.replace(rope_length=float(l))).linearize(drives, rope_length_dot=float(ld))
        return A[np.ix_(rows, rows)], B[rows, col]

    n, half = len(lengths), lengths.shape[1] // 2
    h = dt / half
    Phis, Gammas, As, Bs = [], [], [], []
    for k in range(n):
        mats = [continuous(*z) for z in lengths[k]]
        Phi, Gamma = np.eye(4), np.zeros(4)
        for j in range(half):
            (A0, B0), (A1, B1), (A2, B2) = mats[2 * j], mats[2 * j + 1], mats[2 * j + 2]
            k1 = A0 @ Phi, A0 @ Gamma + B0
            k2 = A1 @ (Phi + 0.5 * h * k1[0]), A1 @ (Gamma + 0.5 * h * k1[1]) + B1
            k3 = A1 @ (Phi + 0.5 * h * k2[0]), A1 @ (Gamma + 0.5 * h * k2[1]) + B1
            k4 = A2 @ (Phi + h * k3[0]), A2 @ (Gamma + h * k3[1]) + B2
            Phi = Phi + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
            Gamma = Gamma + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        Phis.append(Phi)
        Gammas.append(Gamma)
        As.append(mats[0][0])
        Bs.append(mats[0][1])
    A_end, B_end = continuous(final_length, 0.0)
    tail = SampledModel.constant(A_end, B_end[:, None], dt)
    return SampledModel(
        np.concatenate([np.array(Phis).reshape(-1, 4, 4), tail.Phi]),
        np.concatenate([np.array(Gammas).reshape(-1, 4), tail.Gamma]),
        np.concatenate([np.array(As).reshape(-1, 4, 4), tail.A]),
        np.concatenate([np.array(Bs).reshape(-1, 4), tail.B]),
    )


@dataclass(frozen=True)
class HoistingPlan:
    """The minimum-time move of a hoisting crane with the hoist on its own fastest profile
    (:func:`hoisting_plan`).

    Attributes
    ----------
    hoist_commands : ndarray, shape (N_h,)
        The hoist's held commands; ``hoist_states`` (N_h + 1, 2) its ``[l, l']``.
    commands : list of ndarray
        Each trolley axis's held commands (N_i,); ``states`` each axis's sampled
        ``[q - q_0, q', swing, swing']`` (N_i + 1, 4).
    dt : float
        Control period [s].
    """

    hoist_commands: NDArray
    hoist_states: NDArray
    commands: list[NDArray]
    states: list[NDArray]
    dt: float

    @property
    def duration(self) -> float:
        """The move's time [s]: the later of the hoist's and every axis's arrival."""
        return self.dt * max([len(self.hoist_commands), *[len(c) for c in self.commands]])


#: RK4 substeps per control period in :func:`hoisting_model`.
HOISTING_SUBSTEPS = 8


def hoisting_plan(
    plant: Any,
    drives: tuple[Drive, ...],
    distances: tuple[float, ...],
    initial_length: float,
    target_length: float,
    dt: float,
) -> HoistingPlan:
    """The minimum-time swing-free move of a hoisting crane: the hoist on its own fastest
    profile (:func:`hoist_profile`), and each trolley axis's least number of periods ``N``
    at which the LP of the module docstring on the linear time-varying model along that
    profile (:func:`hoisting_model`) is feasible, found by bisection on ``N`` (a move that
    ends at rest stays at rest while the length still changes, since the linear swing model
    has no input of its own, so a feasible ``N`` stays feasible at ``N + 1``).

    Parameters
    ----------
    plant : HoistPlant or Hoist2DPlant
        The design plant.
    drives : tuple of Drive
        Its drives (trolley axes, then the hoist).
    distances : tuple of float
        Each trolley axis's signed move [m].
    initial_length, target_length : float
        Rope lengths at the start and the end [m].
    dt : float
        Control period [s].
    """
    p = plant.params
    if not (isinstance(dt, (int, float, np.floating)) and math.isfinite(dt) and 0 < dt <= 1.0):
        raise ValueError(f"dt must be a number in (0, 1] s, got {dt!r}")
    for name, value in (("initial_length", initial_length), ("target_length", target_length)):
        if not (math.isfinite(value) and p.min_rope_length <= value <= p.max_rope_length):
            raise ValueError(
                f"{name} must lie in the hoist's range [{p.min_rope_length}, {p.max_rope_length}] m, "
                f"got {value!r}"
            )
    hoist = drives[-1]
    h_cmd, h_states = hoist_profile(hoist, initial_length, target_length, dt)
    within = hoist_states_within(hoist, h_states, h_cmd, dt, HOISTING_SUBSTEPS)
    commands, states = [], []
    for axis, distance in enumerate(distances):
        if not math.isfinite(distance):
            raise ValueError(f"distance must be a finite number [m], got {distance!r}")
        if distance == 0.0:
            commands.append(np.zeros(0))
            states.append(np.zeros((1, 4)))
            continue
        drive = drives[axis]
        model = hoisting_model(plant, drives, axis, within, dt, target_length)
        target = np.array([distance, 0.0, 0.0, 0.0])
        rigid = trapezoid(abs(distance), p.max_speed, p.max_accel).duration
        lo = max(1, math.floor(rigid / dt) - 1)
        u, s = _least_steps(
            lambda n, model=model, drive=drive, target=target: _solve_sequence(
                model, drive.scale, p.max_speed, p.max_accel, target, n
            ),
            lo,
            math.ceil((rigid + 2.0 * p.period) / dt) + 4,
            f"swing-free move of {distance!r} m while hoisting",
            dt,
        )
        commands.append(u)
        states.append(s)
    return HoistingPlan(h_cmd, h_states, commands, states, float(dt))


def hoist_time_optimal_bound(
    params: CraneParams, distance: float, initial_length: float, target_length: float, dt: float
) -> float:
    """The least time [s] of any rest-to-rest move of the hoisting crane (the
    ``"acceleration"`` drives) sampled at ``dt`` on the linear time-varying model with the
    hoist on its own fastest profile: the later of the hoist's arrival and the trolley's
    least swing-free arrival along that profile (:func:`hoisting_plan`).

    Parameters
    ----------
    params : CraneParams
        Design model (hoist limits included).
    distance : float
        Signed trolley travel [m].
    initial_length, target_length : float
        Rope length at the start and at the target [m].
    dt : float
        Control period [s].

    Returns
    -------
    float
        The bound [s].
    """
    plant = HoistPlant(params)
    drives = plant.make_drives("acceleration")
    return hoisting_plan(plant, drives, (float(distance),), initial_length, target_length, dt).duration
