r"""Minimum-time rest-to-rest transfer of the hoisting crane: a nonlinear optimal-control
problem, solved by direct multiple shooting with CasADi and IPOPT.

This is an independent check of the linear, sampled hoisting bound: the plant is the full
nonlinear 1D hoisting crane, written here in CasADi symbols from its equations (not by
calling the project's numpy model), with state ``s = [x, x', theta, theta', l, l']`` and the
stiff drives' accelerations ``u = [a_x, a_l]`` as inputs:

.. math:: \ddot x = a_x , \qquad \ddot l = a_l , \qquad
          l \ddot\theta + 2 \dot l \dot\theta + g \sin\theta = a_x \cos\theta
          - l \beta(l) \dot\theta , \qquad \beta(l) = c / (m l^2) ,

``c`` the pivot damping [N m s], ``m`` the payload mass [kg]. The problem is

.. math:: \min_{T, u(\cdot)} T \quad \text{s.t.} \quad s(0) = [0, 0, 0, 0, l_0, 0] ,
          \quad s(T) = [d, 0, 0, 0, l_t, 0] ,

with ``|a_x| <= max_accel``, ``|x'| <= max_speed``, ``|a_l| <= hoist_max_accel``,
``|l'| <= hoist_max_speed`` and ``min_rope_length <= l <= max_rope_length``. The controls
are piecewise constant on ``N`` equal intervals of ``T / N``; each interval is integrated by
a few classical Runge-Kutta (RK4) substeps, and the node states are decision variables tied
by continuity constraints (direct multiple shooting). Under a held acceleration the speeds
are linear in time within an interval, so bounding them at the nodes bounds them
everywhere; the rope length is bounded at the nodes.

Two ways to drive the hoist (``hoist=``):

- ``"joint"``: the hoist acceleration is a control like the trolley's, chosen jointly with
  it (the hoist may, for instance, shorten the rope mid-move to quicken the swing and pay
  it out again);
- ``"fastest"``: the hoist follows its own fastest rest-to-rest profile from ``t = 0``
  (full acceleration, full speed, full deceleration: :func:`fastest_hoist`), as the
  linear hoisting bound assumes, and only the trolley is optimized.

:func:`hoist_min_time` solves the free-final-time problem (``T`` continuous) or, with
``final_time`` given, the fixed-time feasibility problem; :func:`hoist_min_periods` finds
the least multiple of a control period ``dt`` for which a move with the controls held on
that period's grid exists.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.models import CraneParams

HoistMode = Literal["joint", "fastest"]


@dataclass(frozen=True)
class HoistProfile:
    """A rest-to-rest hoist move of least time under the hoist's speed and acceleration
    limits: accelerate, cruise, decelerate (a triangle when the change is too short to
    reach full speed).

    Attributes
    ----------
    initial_length, target_length : float
        Rope length at the start and at the end [m].
    accel : float
        Signed acceleration of the first phase [m/s^2].
    t_accel, t_cruise : float
        Duration of the acceleration (and of the deceleration) phase and of the cruise [s].
    """

    initial_length: float
    target_length: float
    accel: float
    t_accel: float
    t_cruise: float

    @property
    def duration(self) -> float:
        """Time the hoist needs [s]."""
        return 2.0 * self.t_accel + self.t_cruise

    def casadi(self, t: ca.MX | ca.SX) -> tuple[ca.MX | ca.SX, ca.MX | ca.SX, ca.MX | ca.SX]:
        """Rope length [m], rate [m/s] and acceleration [m/s^2] at time ``t`` [s], as CasADi
        expressions (piecewise in ``t``, the length held at the target after the move)."""
        a, t1, t3 = self.accel, self.t_accel, self.duration
        t2 = t1 + self.t_cruise
        l0, lt, v = self.initial_length, self.target_length, self.accel * self.t_accel
        s1 = (l0 + 0.5 * a * t**2, a * t, a)
        s2 = (l0 + 0.5 * a * t1**2 + v * (t - t1), v, 0.0)
        s3 = (lt - 0.5 * a * (t3 - t) ** 2, a * (t3 - t), -a)
        s4 = (lt, 0.0, 0.0)
        out = []
        for k in range(3):
            e = ca.if_else(t < t2, s2[k], ca.if_else(t < t3, s3[k], s4[k]))
            out.append(ca.if_else(t < t1, s1[k], e))
        return out[0], out[1], out[2]

    def __call__(self, t: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
        """Rope length [m], rate [m/s] and acceleration [m/s^2] at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        a, t1, t3 = self.accel, self.t_accel, self.duration
        t2 = t1 + self.t_cruise
        l0, lt, v = self.initial_length, self.target_length, self.accel * self.t_accel
        conds = [t < t1, t < t2, t < t3]
        length = np.select(
            conds,
            [l0 + 0.5 * a * t**2, l0 + 0.5 * a * t1**2 + v * (t - t1), lt - 0.5 * a * (t3 - t) ** 2],
            lt,
        )
        rate = np.select(conds, [a * t, np.full_like(t, v), a * (t3 - t)], 0.0)
        accel = np.select(conds, [np.full_like(t, a), np.zeros_like(t), np.full_like(t, -a)], 0.0)
        return length, rate, accel


def fastest_hoist(params: CraneParams, initial_length: float, target_length: float) -> HoistProfile:
    """The hoist's own fastest rest-to-rest move from ``initial_length`` to
    ``target_length`` [m] under ``hoist_max_speed`` [m/s] and ``hoist_max_accel`` [m/s^2]."""
    delta = float(target_length) - float(initial_length)
    amax, vmax = params.hoist_max_accel, params.hoist_max_speed
    sign = 1.0 if delta >= 0 else -1.0
    t_acc = vmax / amax
    if abs(delta) >= vmax * t_acc:
        t_cruise = abs(delta) / vmax - t_acc
    else:
        t_acc, t_cruise = math.sqrt(abs(delta) / amax), 0.0
    return HoistProfile(float(initial_length), float(target_length), sign * amax, t_acc, t_cruise)


def hoist_rhs(params: CraneParams) -> ca.Function:
    r"""The nonlinear hoisting crane's right-hand side as a CasADi function.

    Parameters
    ----------
    params : CraneParams
        Gravity [m/s^2], payload mass [kg] and pivot damping [N m s].

    Returns
    -------
    casadi.Function
        ``f(s, u) -> s'``: ``s = [x, x', theta, theta', l, l']`` (m, m/s, rad, rad/s, m, m/s),
        ``u = [a_x, a_l]`` [m/s^2]; the swing from
        :math:`l \ddot\theta = a_x \cos\theta - g \sin\theta - 2 \dot l \dot\theta
        - l \beta(l) \dot\theta`, :math:`\beta(l) = c / (m l^2)`.
    """
    s, u = ca.SX.sym("s", 6), ca.SX.sym("u", 2)
    return ca.Function("hoist_rhs", [s, u], [_rhs(params, s, u, s[4], s[5])], ["s", "u"], ["ds"])


def _rhs(params: CraneParams, s: ca.SX, u: ca.SX, l: ca.SX, ld: ca.SX) -> ca.SX:
    """The right-hand side with the swing on the rope length ``l`` and rate ``ld`` (the
    state's own, or a prescribed hoist profile's)."""
    g = params.gravity
    beta = params.pivot_damping / (params.payload_mass * l**2)
    th, thd = s[2], s[3]
    thdd = (u[0] * ca.cos(th) - g * ca.sin(th) - 2.0 * ld * thd) / l - beta * thd
    return ca.vertcat(s[1], u[0], thd, thdd, s[5], u[1])


def _interval_map(params: CraneParams, substeps: int, profile: HoistProfile | None) -> ca.Function:
    """``F(s0, u, h, t0) -> s1``: ``substeps`` RK4 steps over one interval of length ``h``
    [s] starting at time ``t0`` [s] under the held controls ``u``. With ``profile`` the swing
    hangs on the prescribed rope length (the state's ``[l, l']`` then only integrate it)."""
    s, u = ca.SX.sym("s", 6), ca.SX.sym("u", 2)
    h, t0 = ca.SX.sym("h"), ca.SX.sym("t0")

    def f(state: ca.SX, t: ca.SX) -> ca.SX:
        if profile is None:
            return _rhs(params, state, u, state[4], state[5])
        length, rate, accel = profile.casadi(t)
        return _rhs(params, state, ca.vertcat(u[0], accel), length, rate)

    hs = h / substeps
    x = s
    for j in range(substeps):
        t = t0 + j * hs
        k1 = f(x, t)
        k2 = f(x + 0.5 * hs * k1, t + 0.5 * hs)
        k3 = f(x + 0.5 * hs * k2, t + 0.5 * hs)
        k4 = f(x + hs * k3, t + hs)
        x = x + hs / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("interval", [s, u, h, t0], [x])


@dataclass(frozen=True)
class MinTimeResult:
    """A solved minimum-time hoisting move.

    Attributes
    ----------
    time : float
        Final time ``T`` [s].
    states : ndarray, shape (N + 1, 6)
        Node states ``[x, x', theta, theta', l, l']`` (m, m/s, rad, rad/s, m, m/s) at
        :attr:`times`.
    controls : ndarray, shape (N, 2)
        Trolley and hoist accelerations ``[a_x, a_l]`` [m/s^2] held over each interval (with
        ``hoist="fastest"`` the hoist column is the profile's value at the interval's middle;
        :meth:`accelerations` gives it exactly).
    hoist : str
        ``"joint"`` or ``"fastest"``.
    profile : HoistProfile
        The hoist's own fastest profile (the one followed when ``hoist="fastest"``).
    status : str
        IPOPT's return status.
    success : bool
        Whether IPOPT reports convergence to a (locally) optimal, feasible point.
    iterations : int
        IPOPT iterations.
    """

    time: float
    states: NDArray[np.float64]
    controls: NDArray[np.float64]
    hoist: str
    profile: HoistProfile
    status: str
    success: bool
    iterations: int

    @property
    def intervals(self) -> int:
        """Number of control intervals ``N``."""
        return len(self.controls)

    @property
    def times(self) -> NDArray[np.float64]:
        """Node times [s], shape (N + 1,)."""
        return np.linspace(0.0, self.time, self.intervals + 1)

    def accelerations(self, t: ArrayLike) -> NDArray[np.float64]:
        """Trolley and hoist accelerations ``[a_x, a_l]`` [m/s^2] at times ``t`` [s], shape
        ``t.shape + (2,)`` (the controls held on their intervals; the last interval closed)."""
        t = np.asarray(t, dtype=float)
        k = np.clip(np.floor(t / self.time * self.intervals).astype(int), 0, self.intervals - 1)
        out = self.controls[k].copy()
        if self.hoist == "fastest":
            out[..., 1] = self.profile(t)[2]
        return out

    @property
    def max_swing(self) -> float:
        """Largest ``|theta|`` at the nodes [rad]."""
        return float(np.max(np.abs(self.states[:, 2])))


def _initial_guess(
    params: CraneParams, distance: float, profile: HoistProfile, final_time: float | None
) -> tuple[float, NDArray]:
    """A final time [s] and a trolley acceleration profile ``a_x(t)`` for the initial guess:
    a trapezoid whose acceleration phases last one swing period at the mean rope length (so
    it leaves the linear, fixed-length pendulum at rest), at 95 % of the speed limit, and no
    shorter than the hoist's own move."""
    length = 0.5 * (profile.initial_length + profile.target_length)
    period = 2.0 * math.pi * math.sqrt(length / params.gravity)
    d = abs(distance)
    t_acc = period
    T = (
        max(d / (0.95 * params.max_speed) + t_acc, 2.0 * t_acc, profile.duration)
        if final_time is None
        else final_time
    )
    if 2.0 * t_acc > T:
        t_acc = 0.5 * T
    v = d / max(T - t_acc, 1e-9)
    a = math.copysign(min(v / t_acc, params.max_accel), distance)

    def accel(t: NDArray) -> NDArray:
        return np.where(t < t_acc, a, np.where(t >= T - t_acc, -a, 0.0))

    return T, accel


def hoist_min_time(
    params: CraneParams,
    distance: float,
    initial_length: float,
    target_length: float,
    *,
    intervals: int = 160,
    substeps: int = 3,
    hoist: HoistMode = "joint",
    final_time: float | None = None,
    initial_time: float | None = None,
    tol: float = 1e-9,
    max_iter: int = 3000,
) -> MinTimeResult:
    """Minimum-time rest-to-rest move of the nonlinear hoisting crane (the module docstring's
    problem), by direct multiple shooting and IPOPT.

    Parameters
    ----------
    params : CraneParams
        The crane: gravity, payload mass, pivot damping and the limits ``max_accel``
        [m/s^2], ``max_speed`` [m/s], ``hoist_max_accel`` [m/s^2], ``hoist_max_speed`` [m/s],
        ``min_rope_length`` and ``max_rope_length`` [m].
    distance : float
        Signed trolley travel [m].
    initial_length, target_length : float
        Rope length at the start and at the end [m], within the hoist's range.
    intervals : int
        Number ``N`` of equal control intervals.
    substeps : int
        RK4 steps per interval.
    hoist : {"joint", "fastest"}
        Hoist chosen jointly with the trolley, or held on its own fastest profile.
    final_time : float, optional
        Fix the final time [s] (a feasibility problem, least squared accelerations as its
        objective) instead of minimizing it.
    initial_time : float, optional
        Final time of the initial guess [s] (default: a shaped trapezoid's, at least the
        hoist's own time).
    tol : float
        IPOPT's tolerance.
    max_iter : int
        IPOPT's iteration limit.

    Returns
    -------
    MinTimeResult

    Raises
    ------
    ValueError
        For a rope length outside the hoist's range, a non-finite distance, or bad
        ``intervals``, ``substeps``, ``hoist`` or ``final_time``.
    """
    p = params
    for name, value in (("initial_length", initial_length), ("target_length", target_length)):
        if not (p.min_rope_length <= value <= p.max_rope_length):
            raise ValueError(
                f"{name} must be within [{p.min_rope_length}, {p.max_rope_length}] m, got {value!r}"
            )
    if not math.isfinite(distance):
        raise ValueError(f"distance must be finite [m], got {distance!r}")
    if not (isinstance(intervals, int) and intervals >= 2 and isinstance(substeps, int) and substeps >= 1):
        raise ValueError(
            f"intervals >= 2 and substeps >= 1 must be integers, got {intervals!r}, {substeps!r}"
        )
    if hoist not in ("joint", "fastest"):
        raise ValueError(f"hoist must be 'joint' or 'fastest', got {hoist!r}")
    profile = fastest_hoist(p, initial_length, target_length)
    if final_time is not None and not (math.isfinite(final_time) and final_time > 0):
        raise ValueError(f"final_time must be a positive number [s], got {final_time!r}")
    if hoist == "fastest" and final_time is not None and final_time < profile.duration:
        raise ValueError(
            f"final_time {final_time!r} s is shorter than the hoist's own move ({profile.duration:.4f} s)"
        )

    N = intervals
    fixed = hoist == "fastest"
    F = _interval_map(p, substeps, profile if fixed else None).map(N)
    T = ca.MX.sym("T")
    S = ca.MX.sym("S", 6, N + 1)
    U = ca.MX.sym("U", 2, N)
    h = T / N
    t0 = ca.DM(np.arange(N)).T * h
    defects = F(S[:, :-1], U, ca.repmat(h, 1, N), t0) - S[:, 1:]
    w = ca.veccat(T, S, U)
    if final_time is None:
        cost = T
    else:
        cost = ca.sumsqr(U) / N
    nlp = {"x": w, "f": cost, "g": ca.vec(defects)}
    opts = {
        "ipopt.print_level": 0,
        "print_time": False,
        "ipopt.sb": "yes",
        "ipopt.tol": tol,
        "ipopt.max_iter": max_iter,
        "ipopt.bound_relax_factor": 0.0,
    }
    solver = ca.nlpsol("hoist_min_time", "ipopt", nlp, opts)

    # Bounds, in the order of w: T, S (column-major, 6 per node), U (2 per interval).
    inf = np.inf
    s_lo = np.array([-inf, -p.max_speed, -inf, -inf, p.min_rope_length, -p.hoist_max_speed])
    s_hi = np.array([inf, p.max_speed, inf, inf, p.max_rope_length, p.hoist_max_speed])
    S_lo, S_hi = np.tile(s_lo, (N + 1, 1)), np.tile(s_hi, (N + 1, 1))
    start = np.array([0.0, 0.0, 0.0, 0.0, initial_length, 0.0])
    end = np.array([distance, 0.0, 0.0, 0.0, target_length, 0.0])
    S_lo[0], S_hi[0] = start, start
    free_hoist = slice(0, 6) if not fixed else slice(0, 4)
    S_lo[-1, free_hoist], S_hi[-1, free_hoist] = end[free_hoist], end[free_hoist]
    if fixed:
        # The prescribed hoist: its states are not constrained (they only integrate it).
        S_lo[:, 4:], S_hi[:, 4:] = -inf, inf
        S_lo[0, 4:], S_hi[0, 4:] = start[4:], start[4:]
    hoist_bound = 0.0 if fixed else p.hoist_max_accel
    U_lo = np.tile([-p.max_accel, -hoist_bound], (N, 1))
    U_hi = np.tile([p.max_accel, hoist_bound], (N, 1))
    T_lo = profile.duration if fixed else 0.0
    if final_time is not None:
        T_lo = T_hi = float(final_time)
    else:
        T_hi = inf
    lbx = np.concatenate([[T_lo], S_lo.ravel(), U_lo.ravel()])
    ubx = np.concatenate([[T_hi], S_hi.ravel(), U_hi.ravel()])

    # Initial guess: the shaped trapezoid and the hoist's fastest profile, simulated.
    T0, accel = _initial_guess(p, distance, profile, final_time if initial_time is None else initial_time)
    T0 = max(T0, T_lo)
    tm = (np.arange(N) + 0.5) * T0 / N
    U0 = np.column_stack((accel(tm), np.zeros(N) if fixed else profile(tm)[2]))
    step = _interval_map(p, substeps, profile if fixed else None)
    S0 = np.empty((N + 1, 6))
    S0[0] = start
    for k in range(N):
        S0[k + 1] = np.asarray(step(S0[k], U0[k], T0 / N, k * T0 / N)).ravel()
    x0 = np.clip(np.concatenate([[T0], S0.ravel(), U0.ravel()]), lbx, ubx)

    sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
    stats = solver.stats()
    x = np.asarray(sol["x"]).ravel()
    T_opt = float(x[0])
    states = x[1 : 1 + 6 * (N + 1)].reshape(N + 1, 6)
    controls = x[1 + 6 * (N + 1) :].reshape(N, 2)
    if fixed:
        times = np.linspace(0.0, T_opt, N + 1)
        length, rate, _ = profile(times)
        states[:, 4], states[:, 5] = length, rate
        controls[:, 1] = profile((np.arange(N) + 0.5) * T_opt / N)[2]
    return MinTimeResult(
        time=T_opt,
        states=states,
        controls=controls,
        hoist=hoist,
        profile=profile,
        status=str(stats["return_status"]),
        success=bool(stats["success"]),
        iterations=int(stats["iter_count"]),
    )


def hoist_min_periods(
    params: CraneParams,
    distance: float,
    initial_length: float,
    target_length: float,
    dt: float,
    *,
    hoist: HoistMode = "joint",
    substeps: int = 3,
    guess: MinTimeResult | None = None,
    tol: float = 1e-9,
) -> tuple[int, MinTimeResult]:
    """Least number ``k`` of control periods ``dt`` for which a move exists with the controls
    held on the period's grid (``N = k`` intervals, ``T = k dt`` fixed).

    Starts from ``ceil(T / dt)`` of the free-time solve (``guess``, solved here if not given,
    ``T`` [s]) and steps down while the fixed-time problem is feasible, up while it is not.
    Feasibility is IPOPT's verdict (a local solver: an infeasible verdict is a failure to
    find a move, not a proof that none exists).

    Parameters
    ----------
    params, distance, initial_length, target_length, hoist, substeps, tol
        As :func:`hoist_min_time`.
    dt : float
        Control period [s].
    guess : MinTimeResult, optional
        The free-time solve of the same task and ``hoist``.

    Returns
    -------
    k : int
        The least feasible number of periods; the move lasts ``k dt`` [s].
    result : MinTimeResult
        That move.
    """
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number [s], got {dt!r}")
    if guess is None:
        guess = hoist_min_time(
            params, distance, initial_length, target_length, hoist=hoist, substeps=substeps
        )

    def solve(k: int) -> MinTimeResult:
        return hoist_min_time(
            params, distance, initial_length, target_length,
            intervals=k, substeps=substeps, hoist=hoist, final_time=k * dt, tol=tol,
        )  # fmt: skip

    k = max(2, math.ceil(guess.time / dt - 1e-9))
    k_min = 2 if hoist == "joint" else max(2, math.ceil(guess.profile.duration / dt - 1e-9))
    k = max(k, k_min)
    res = solve(k)
    if res.success:
        while k > k_min:
            lower = solve(k - 1)
            if not lower.success:
                break
            k, res = k - 1, lower
        return k, res
    for _ in range(1000):
        k += 1
        res = solve(k)
        if res.success:
            return k, res
    raise ValueError(f"no move found within {k * dt:.2f} s")
