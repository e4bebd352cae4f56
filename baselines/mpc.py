"""Model predictive control to the target in minimum time, on every crane and drive.

Each control period, from the observed (on envs with conditions: the Kalman-filtered,
delay-predicted) state, every trolley axis solves a quadratic program over a horizon of
``N`` periods on its sampled linear model and applies the first move.

Model
    The axis's linearization about the hanging payload, state ``s = [e, x', theta,
    theta']`` (``e`` the position error to the target), discretized exactly with a
    zero-order hold at the env's period. The planned input ``w`` is the trolley
    acceleration on the acceleration and the force drive (a force drive is commanded
    through the design model's inverse dynamics, :class:`~baselines.policy.ComputedForce`,
    so that a payload of unknown mass changes the loop's gain little) and the speed
    reference on the velocity servo. On the hoisting crane the model is time varying:
    at each period the swing model at the rope length and hoist speed the hoist's own
    loop is predicted to have then (the ``-2 l'/l theta'`` term included).
Constraints
    The drive's command box (the force limit ``|F| <= margin F_max`` written on the linear
    model), the drive's action rate limit where the env's data sheet
    (``env.unwrapped.conditions``) gives one, the speed limit ``|x'| <= max_speed`` at the
    samples, an acceleration bound (the acceleration drive's own; ``max_accel`` at each
    period's start on the velocity servo, as :mod:`baselines.time_optimal` bounds it), and
    the terminal rest ``s_N = 0`` (soft, an exact L1 penalty, so every problem has a
    solution and an unreachable target shows as a residual).
Minimum time
    A target beyond the reach of the near plan's longest horizon (about half a swing
    period plus a stop from the speed limit, :attr:`_Axis.horizon`) is approached by the
    far plan: the most progress (a linear cost on the terminal position error) over a
    horizon that ends at the cruise speed with the payload at rest relative to the
    trolley, that horizon counted down to a floor (:data:`CRUISE_FLOOR`) so that the swing's
    end is not put off period after period. Once the near plan is feasible it takes over.
    In the near plan ``N`` is the arrival period, counted down by one each period (a
    shrinking horizon).
    Each period also probes a shorter arrival ``N - j`` and keeps it where it is feasible
    (``j`` halves after a miss), and lengthens ``N`` where the estimate has moved the
    target out of reach; so the arrival stays about the least feasible one, re-decided
    from the estimate every period. The cost, a position-error weight and a small weight
    on the input and its change, only picks among the moves that arrive at ``N``: it
    moves early and settles late, which leaves room for the disturbances.
Near the target
    With ``N`` at or below ``handover`` periods, the discrete LQR of the same model
    (:func:`baselines.lqr.lqr_gain`, at the rope's final length), with integral
    action on the position error (:func:`regulator_gain`: the wind's steady push would
    otherwise hold the trolley off the target by more than its tolerance), regulates the
    axis to rest and holds it, its command within the same limits; a disturbance that
    moves the axis out of the settled tolerances again hands it back to the planner.
Fallback
    A solve that fails (the solver's status, a non-finite move) or finds no feasible
    arrival within ``max_horizon`` periods never raises: the axis takes the LQR command
    (``"lqr"``) for that period and the controller counts it
    (:meth:`MPCController.episode_info`).

The solver is OSQP, each problem warm-started from the last period's solution shifted by
one period (:func:`shift_warm`). The hoist runs its own loop, predicted over the horizon
to give the axes their time-varying model: the hoist's speed limit, a braking curve at
:data:`HOIST_BRAKING` of its acceleration limit, and a proportional loop of gain
``hoist_gain`` at the end (:meth:`MPCController._hoist_speed`).

Tuning
    The knobs were chosen on the benchmark's reward, not by hand: ``scripts/tune_mpc.py``
    scores a grid of them on every task of a suite (:mod:`crane_lab.benchmark`'s task set)
    and prints each point's mean return, success and compute, e.g.
    ``python scripts/tune_mpc.py CraneGym/HoistCraneRobust-v0 handover=2,12,20``. The
    grids run, all points settling every task, and the defaults they gave:

    - ``force_margin`` (0.8, 0.9, 1.0) x ``rate_margin`` (0.8, 1.0) on
      ``CraneGym/Crane1DRobust-v0``: mean returns -2.97 to -2.60; 0.9 and 1.0.
    - ``hoist_gain`` (1.5, 1.75, 2.0, 3.0) on ``CraneGym/HoistCrane-v0``: -2.27, -1.92,
      -1.90, -1.93; 2.0 (on ``CraneGym/HoistCraneRobust-v0`` 1.5 to 2.5 gave -2.52 to
      -3.38 with the handovers below, 2.0 and handover 2 -2.65).
    - ``handover`` (2, 12, 20) on ``CraneGym/Crane2DRobust-v0``: -2.60, -2.66, -2.91;
      on ``CraneGym/HoistCraneRobust-v0`` (2, 6, 12, 20, 30, 40 at ``hoist_gain`` 1.5):
      -2.74, -2.68, -2.61, -2.52, -3.53, -4.46; on ``CraneGym/HoistCrane-v0`` 2 and 20:
      -2.27, -2.42; 2.
    - ``integral_time`` (None, 2.0): Crane1D -2.258, -2.257; Crane2D -1.628, -1.627;
      Crane1DRobust -2.799, -2.733; Crane2DRobust -2.624, -2.661; HoistCrane -1.898,
      -1.897; HoistCraneRobust -3.948, -2.807 (one task held 1.2 tolerances off the
      target by the wind for 10 s without it); 2.0.
    - Single probes of ``r_input`` (0.01, 1.0), ``horizon_margin`` (40) and
      ``handover`` (0) on the nominal Crane1D's 2.2 m and -1.5 m tasks did not beat the
      defaults; ``horizon_margin`` 200 brought the -1.5 m task from 1.13x to within
      1.05x of the bound (a near plan instead of the far plan's swing-free start).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import osqp
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.linalg import expm, solve_discrete_are
from scipy.signal import cont2discrete

from baselines.lqr import bryson_weights, lqr_gain
from baselines.policy import (
    ComputedForce,
    Policy,
    axis_layout,
    crane1d_action_for,
    hoist_index,
    trolley_index,
)
from crane_gym.envs.transfer_core import crane_kind
from crane_gym.models.crane1d import Crane1DPlant
from crane_gym.models.drives import AccelerationDrive, Drive, ServoDrive

#: The name of the safe action a failed or infeasible solve falls back to.
FALLBACK = "lqr"
#: Gain of the hoist's length loop near its target [1/s].
HOIST_GAIN = 2.0
#: The share of the hoist's acceleration limit its braking curve plans with.
HOIST_BRAKING = 0.8
#: The far plan's shortest horizon to the cruise [periods].
CRUISE_FLOOR = 10
#: Terminal residual (in units of the settled tolerances, summed) below which an arrival
#: counts as feasible.
FEASIBLE = 0.05


@dataclass(frozen=True)
class Form:
    """A linear form ``G s_k + H w_k`` of each period's state and input, bounded by
    ``[lo, hi]`` (and its change from one period to the next by ``+-rate``).

    Attributes
    ----------
    G : ndarray, shape (K, 4)
        State coefficients per period (``K >= N``; one row for all periods if ``K == 1``).
    H : ndarray, shape (K,)
        Input coefficients per period.
    lo, hi : float
        Bounds of the form's value.
    rate : float
        Bound of its change between consecutive periods (``inf``: none). The change of the
        first period is taken from ``previous``, that of the period after the arrival to
        the rest value 0.
    previous : float
        The form's value in the period before the first.
    """

    G: NDArray
    H: NDArray
    lo: float = -math.inf
    hi: float = math.inf
    rate: float = math.inf
    previous: float = 0.0


@dataclass
class HorizonSolution:
    """One solve of :func:`solve_horizon`.

    Attributes
    ----------
    inputs : ndarray, shape (N,)
        Planned inputs ``w_0 .. w_{N-1}``.
    states : ndarray, shape (N + 1, 4)
        Planned states ``s_0 .. s_N``.
    residual : float
        The terminal slack (the scaled distance of ``s_N`` from rest; 0 without a terminal
        constraint).
    ok : bool
        Whether the solver returned a finite solution.
    status : str
        The solver's status.
    iterations : int
        The solver's iterations.
    x, y : ndarray
        The solver's primal and dual solutions (``x`` warm-starts the next solve).
    """

    inputs: NDArray
    states: NDArray
    residual: float
    ok: bool
    status: str
    iterations: int
    x: NDArray
    y: NDArray


def shift_warm(sol: HorizonSolution, N: int) -> tuple[NDArray, NDArray | None]:
    """A primal start for the solve of the next period over ``N`` periods from ``sol``,
    the one of this period: its inputs and states shifted by one period (the last one's
    repeated where ``N`` is longer), the terminal slacks as they were. (A dual start
    shifted the same way was measured not to cut OSQP's iterations on these problems:
    237 against 244 on average over a Crane2DRobust episode.)"""
    n_old = (len(sol.x) - 8) // 5
    w_old, s_old, tail = sol.x[:n_old], sol.x[n_old : 5 * n_old].reshape(n_old, 4), sol.x[5 * n_old :]

    def shifted(a: NDArray) -> NDArray:
        a = a[1:] if len(a) > 1 else a
        idx = np.minimum(np.arange(N), len(a) - 1)
        return a[idx]

    x = np.concatenate([shifted(w_old), shifted(s_old).ravel(), tail])
    return x, None


def _per_period(array: NDArray, N: int, shape: tuple[int, ...]) -> NDArray:
    a = np.asarray(array, dtype=float)
    if a.ndim == len(shape):
        a = a[None]
    if a.shape[1:] != shape or (a.shape[0] != 1 and a.shape[0] < N):
        raise ValueError(
            f"expected per-period arrays of shape (K, {shape}) with K == 1 or K >= {N}, got {a.shape}"
        )
    return np.broadcast_to(a[:1], (N, *shape)) if a.shape[0] == 1 else a[:N]


def solve_horizon(
    Phi: NDArray,
    Gamma: NDArray,
    s0: NDArray,
    N: int,
    Q: NDArray,
    R: float,
    terminal_cost: NDArray | None = None,
    rate_weight: float = 0.0,
    previous_input: float = 0.0,
    forms: tuple[Form, ...] = (),
    speed_limit: float = math.inf,
    terminal_scale: NDArray | None = None,
    terminal_weight: float = 1.0,
    terminal_state: NDArray | None = None,
    terminal_linear: NDArray | None = None,
    warm: tuple[NDArray | None, NDArray | None] | None = None,
    settings: dict[str, Any] | None = None,
) -> HorizonSolution:
    """The MPC's quadratic program over ``N`` periods, solved by OSQP (sparse form, the
    states as variables).

    Minimizes ``sum_{k<N} (s_k^T Q s_k + R w_k^2 + rate_weight (w_k - w_{k-1})^2) +
    s_N^T P s_N + terminal_weight ||diag(terminal_scale) s_N||_1`` subject to
    ``s_{k+1} = Phi_k s_k + Gamma_k w_k`` from ``s_0``, every form's bounds and rate
    bounds, and ``|s_k[1]| <= speed_limit`` (k = 1..N).

    Parameters
    ----------
    Phi : ndarray, shape (4, 4) or (K, 4, 4)
        Transition matrix, one for all periods or one per period (``K >= N``).
    Gamma : ndarray, shape (4,) or (K, 4)
        Input column.
    s0 : ndarray, shape (4,)
        Present state.
    N : int
        Horizon [periods], >= 1.
    Q : ndarray, shape (4, 4)
        State weight (symmetric positive semi-definite).
    R : float
        Input weight, > 0.
    terminal_cost : ndarray, shape (4, 4), optional
        ``P`` (default ``Q``).
    rate_weight : float
        Weight of the input's change, ``w_{-1} = previous_input``.
    forms : tuple of Form
        Bounded linear forms of state and input.
    speed_limit : float
        Bound of ``|s_k[1]|`` [m/s].
    terminal_scale : ndarray, shape (4,), optional
        With it, the terminal state is a soft constraint: the exact L1 penalty
        ``terminal_weight`` per unit of ``diag(terminal_scale) (s_N - terminal_state)``
        (a zero scale leaves that component free).
    terminal_state : ndarray, shape (4,), optional
        The terminal state aimed at (default rest, 0).
    terminal_linear : ndarray, shape (4,), optional
        A linear cost ``c^T s_N`` (the far plan's progress).
    warm : (x, y), optional
        Primal start of the solver (:func:`shift_warm`; ``y`` is not used).
    settings : dict, optional
        OSQP settings.

    Returns
    -------
    HorizonSolution

    Raises
    ------
    ValueError
        For a bad horizon or weight.
    """
    if not (isinstance(N, (int, np.integer)) and N >= 1):
        raise ValueError(f"horizon N must be an integer >= 1, got {N!r}")
    if not (math.isfinite(R) and R > 0):
        raise ValueError(f"input weight R must be a finite number > 0, got {R!r}")
    Phis = _per_period(Phi, N, (4, 4))
    Gams = _per_period(Gamma, N, (4,))
    s0 = np.asarray(s0, dtype=float).reshape(4)
    soft = terminal_scale is not None
    nw, ns = N, 4 * N
    n = nw + ns + (8 if soft else 0)

    def s_col(k: NDArray) -> NDArray:  # first column of s_k, k >= 1
        return nw + 4 * (k - 1)

    rows, cols, vals, lo, hi = [], [], [], [], []
    row = 0

    def add(r: NDArray, c: NDArray, v: NDArray) -> None:
        rows.append(np.asarray(r).ravel())
        cols.append(np.asarray(c).ravel())
        vals.append(np.asarray(v, dtype=float).ravel())

    # Dynamics: s_{k+1} - Phi_k s_k - Gamma_k w_k = 0 (Phi_0 s_0 on the right).
    k = np.arange(N)
    i4 = np.arange(4)
    r_dyn = row + 4 * k[:, None] + i4[None, :]  # (N, 4)
    add(r_dyn, s_col(k + 1)[:, None] + i4[None, :], np.ones((N, 4)))
    add(r_dyn, np.broadcast_to(k[:, None], (N, 4)), -Gams)
    if N > 1:
        kk = np.arange(1, N)
        rr = np.broadcast_to((row + 4 * kk[:, None, None] + i4[None, :, None]), (N - 1, 4, 4))
        cc = np.broadcast_to(s_col(kk)[:, None, None] + i4[None, None, :], (N - 1, 4, 4))
        add(rr, cc, -Phis[1:])
    rhs = np.zeros((N, 4))
    rhs[0] = Phis[0] @ s0
    lo.append(rhs.ravel())
    hi.append(rhs.ravel())
    row += 4 * N
    # Forms: G_k s_k + H_k w_k in [lo, hi]; their changes within +-rate.
    for form in forms:
        G = _per_period(form.G, N, (4,))
        H = _per_period(form.H, N, ())
        const0 = float(G[0] @ s0)
        r_f = row + k
        add(r_f, k, H)
        if N > 1:
            kk = np.arange(1, N)
            add(np.repeat(r_f[1:], 4), (s_col(kk)[:, None] + i4).ravel(), G[1:].ravel())
        lo_f, hi_f = np.full(N, form.lo), np.full(N, form.hi)
        lo_f[0] -= const0
        hi_f[0] -= const0
        lo.append(lo_f)
        hi.append(hi_f)
        row += N
        if math.isfinite(form.rate):
            # (G_k s_k + H_k w_k) - (G_{k-1} s_{k-1} + H_{k-1} w_{k-1}), k = 0..N-1, and the
            # rest value after the arrival minus the last.
            r_r = row + k
            add(r_r, k, H)
            if N > 1:
                kk = np.arange(1, N)
                add(np.repeat(r_r[1:], 4), (s_col(kk)[:, None] + i4).ravel(), G[1:].ravel())
                add(r_r[1:], kk - 1, -H[:-1])
            if N > 2:
                kk = np.arange(2, N)
                add(np.repeat(r_r[2:], 4), (s_col(kk - 1)[:, None] + i4).ravel(), -G[1:-1].ravel())
            lo_r, hi_r = np.full(N, -form.rate), np.full(N, form.rate)
            lo_r[0] -= const0 - form.previous
            hi_r[0] -= const0 - form.previous
            if N > 1:  # row 1 holds -G_0 s_0, a constant
                lo_r[1] += const0
                hi_r[1] += const0
            lo.append(lo_r)
            hi.append(hi_r)
            row += N
            if soft:  # the period after the arrival: the rest value 0 minus the last value
                add([row], [N - 1], [-H[-1]])
                end = 0.0
                if N > 1:
                    add(np.full(4, row), s_col(N - 1) + i4, -G[-1])
                else:
                    end = const0
                lo.append(np.array([-form.rate + end]))
                hi.append(np.array([form.rate + end]))
                row += 1
    # Speed limit at the samples s_1..s_N.
    if math.isfinite(speed_limit):
        add(row + k, s_col(k + 1) + 1, np.ones(N))
        lo.append(np.full(N, -speed_limit))
        hi.append(np.full(N, speed_limit))
        row += N
    # Soft terminal rest: diag(scale) s_N - t+ + t- = 0, t+-, >= 0.
    if soft:
        scale = np.asarray(terminal_scale, dtype=float).reshape(4)
        t0 = nw + ns
        add(row + i4, s_col(N) + i4, scale)
        add(row + i4, t0 + i4, -np.ones(4))
        add(row + i4, t0 + 4 + i4, np.ones(4))
        aim = np.zeros(4) if terminal_state is None else scale * np.asarray(terminal_state, dtype=float)
        lo.append(aim)
        hi.append(aim)
        row += 4
        add(row + np.arange(8), t0 + np.arange(8), np.ones(8))
        lo.append(np.zeros(8))
        hi.append(np.full(8, np.inf))
        row += 8
    A = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(row, n))
    # Cost 1/2 z^T P z + q^T z.
    Q = np.asarray(Q, dtype=float)
    P_N = Q if terminal_cost is None else np.asarray(terminal_cost, dtype=float)
    if rate_weight > 0 or np.any(Q) or np.any(P_N):
        diag = np.zeros(n)
        diag[:nw] = 2.0 * R
        off = np.zeros(n - 1)
        if rate_weight > 0:
            diag[: nw - 1] += 4.0 * rate_weight
            diag[nw - 1] += 2.0 * rate_weight
            off[: nw - 1] = -2.0 * rate_weight
        Pm = sp.diags([diag, off], [0, 1], shape=(n, n), format="csc")
        if np.any(Q) or np.any(P_N):
            blocks = sp.block_diag([2.0 * Q] * (N - 1) + [2.0 * P_N], format="csc")
            parts = [sp.csc_matrix((nw, nw)), blocks] + ([sp.csc_matrix((8, 8))] if soft else [])
            Pm = Pm + sp.block_diag(parts, format="csc")
        P_upper = sp.triu(Pm, format="csc")
    else:  # the inputs' weight alone (the defaults): its upper triangle built directly
        indptr = np.minimum(np.arange(n + 1), nw).astype(np.int32)
        P_upper = sp.csc_matrix((np.full(nw, 2.0 * R), np.arange(nw, dtype=np.int32), indptr), shape=(n, n))
    q = np.zeros(n)
    if rate_weight > 0:
        q[0] = -2.0 * rate_weight * previous_input
    if soft:
        q[nw + ns :] = terminal_weight
    if terminal_linear is not None:
        q[nw + ns - 4 : nw + ns] += np.asarray(terminal_linear, dtype=float)
    # The algebra named: OSQP's default looks for its CUDA and MKL builds first, an import
    # attempt on the file system per solve (0.2 ms here); the builtin one is what it finds.
    solver = osqp.OSQP(algebra="builtin")
    # A fixed adaptive-rho interval: OSQP's default (0) times it by the setup's wall clock,
    # which makes the iterates, and so the controller, depend on the machine's load.
    opts = {
        "verbose": False,
        "eps_abs": 1e-4,
        "eps_rel": 1e-4,
        "max_iter": 400,
        "polishing": False,
        "adaptive_rho_interval": 25,
    }
    opts.update(settings or {})
    lo_all, hi_all = np.concatenate(lo), np.concatenate(hi)
    if not (np.all(lo_all <= hi_all) and np.all(np.isfinite(A.data)) and np.all(np.isfinite(q))):
        # Contradictory bounds (or a non-finite model): no solve to try.
        return HorizonSolution(
            np.full(N, np.nan),
            np.vstack([s0, np.full((N, 4), np.nan)]),
            math.inf,
            False,
            "invalid",
            0,
            np.full(n, np.nan),
            np.zeros(row),
        )
    try:
        solver.setup(P_upper, q, A, lo_all, hi_all, **opts)
        if warm is not None and warm[0] is not None and len(warm[0]) == n:
            solver.warm_start(x=warm[0])
        res = solver.solve(raise_error=False)
    except (ValueError, RuntimeError, ArithmeticError) as exc:  # the solver refused the problem
        return HorizonSolution(
            np.full(N, np.nan),
            np.vstack([s0, np.full((N, 4), np.nan)]),
            math.inf,
            False,
            f"error: {exc}",
            0,
            np.full(n, np.nan),
            np.zeros(row),
        )
    x = res.x if res.x is not None else np.full(n, np.nan)
    y = res.y if res.y is not None else np.zeros(row)
    w = np.asarray(x[:nw], dtype=float)
    # The states the inputs really give on the model, not the solver's iterate: an ADMM
    # iterate stopped at its iteration limit can show a zero terminal slack while it
    # violates the dynamics, which would pass an unreachable arrival as feasible.
    states = np.empty((N + 1, 4))
    states[0] = s0
    for j in range(N):
        states[j + 1] = Phis[j] @ states[j] + Gams[j] * w[j]
    residual = 0.0
    if soft:
        aim = np.zeros(4) if terminal_state is None else np.asarray(terminal_state, dtype=float)
        residual = float(np.sum(np.abs(np.asarray(terminal_scale, dtype=float) * (states[N] - aim))))
    status = str(res.info.status)
    ok = bool(np.all(np.isfinite(x))) and "infeasible" not in status and "non_convex" not in status
    return HorizonSolution(w, states, residual, ok, status, int(res.info.iter), np.asarray(x), np.asarray(y))


def discrete_axis(
    params: Any, drive: Drive, lengths: NDArray, rates: NDArray, dt: float
) -> tuple[NDArray, NDArray]:
    """Exact zero-order-hold discretizations ``(Phi, Gamma)``, shapes (K, 4, 4) and (K, 4),
    of one trolley axis's linear model with ``drive`` (the acceleration drive or the
    velocity servo) at the rope lengths ``lengths`` [m] and hoist speeds ``rates`` [m/s]
    (the ``-2 l'/l`` swing term), one per period: ``exp([[A, B], [0, 0]] dt)``, the
    formula of :func:`scipy.signal.cont2discrete`'s ``zoh``, batched."""
    l = np.atleast_1d(np.asarray(lengths, dtype=float))
    ld = np.broadcast_to(np.asarray(rates, dtype=float), l.shape)
    # Crane1DPlant.linearize's rows, at each length (analytic, batched), with -2 l'/l.
    M = np.zeros((len(l), 5, 5))
    M[:, 0, 1] = M[:, 2, 3] = 1.0
    M[:, 3, 2] = -params.gravity / l
    M[:, 3, 3] = -params.pivot_damping / (params.payload_mass * l**2) - 2.0 * ld / l
    if drive.name == "velocity":
        tau = drive.time_constant
        M[:, 1, 1], M[:, 3, 1] = -1.0 / tau, -1.0 / (tau * l)
        M[:, 1, 4], M[:, 3, 4] = 1.0 / tau, 1.0 / (tau * l)
    else:
        M[:, 1, 4], M[:, 3, 4] = 1.0, 1.0 / l
    E = expm(M * dt)
    return E[:, :4, :4], E[:, :4, 4]


def regulator_gain(drive: Drive, params: Any, dt: float, integral_time: float | None = None) -> NDArray:
    """The discrete LQR gain ``K`` (4,) of :func:`baselines.lqr.lqr_gain` (its Bryson
    weights, the same exact discretization).

    With ``integral_time`` [s] the model is augmented by the position error's running sum
    ``z_{k+1} = z_k + dt e_k`` (weighted as an error of 0.05 m held ``integral_time``) and
    the gain ``[k_z, K]`` (5,) has integral action: a constant disturbance (the wind's
    force on the payload) leaves no position error at rest, where the plain LQR holds the
    trolley off the target by the wind's swing times its swing-to-position gain ratio."""
    K, Phi, Gam = lqr_gain(drive, params, dt)
    if integral_time is None:
        return K[0]
    Phi = np.block([[np.ones((1, 1)), dt * np.eye(1, 4)], [np.zeros((4, 1)), Phi]])
    Gam = np.vstack([np.zeros((1, 1)), Gam])
    Q = np.diag([1 / (0.05 * integral_time) ** 2, *np.diag(bryson_weights(params))])
    R = np.array([[1.0 / drive.scale**2]])
    P = solve_discrete_are(Phi, Gam, Q, R)
    return np.linalg.solve(R + Gam.T @ P @ Gam, Gam.T @ P @ Phi)[0]


def _interval(G: NDArray, H: float, s: NDArray, lo: float, hi: float) -> tuple[float, float]:
    """The inputs ``w`` with ``lo <= G s + H w <= hi``."""
    if H == 0:
        return -math.inf, math.inf
    a, b = (lo - G @ s) / H, (hi - G @ s) / H
    return (a, b) if a <= b else (b, a)


class _Axis:
    """One trolley axis's planner: model, limits, cost, arrival counter and regulator."""

    def __init__(self, ctrl: MPCController, params: Any, drive: Drive, mass: float) -> None:
        self.ctrl = ctrl
        self.dt = dt = ctrl.dt
        self.params = params
        self.drive = drive
        self.force = drive.kind == "force"
        p = params
        # The planned input and the model it drives.
        if drive.name == "velocity":
            self.plan_drive: Drive = ServoDrive(p.max_speed, p.servo_time_constant)
        else:
            self.plan_drive = AccelerationDrive(p.max_accel, p.max_speed)
        self.w_scale = p.max_speed if drive.name == "velocity" else p.max_accel
        self.mass = mass
        self.speed = ctrl.speed_margin * p.max_speed
        tol = ctrl.tolerances
        self.scale = np.array([1 / tol[0], 1 / tol[1], 1 / tol[2], 1 / (p.omega * tol[2])])
        self.Q = np.diag([ctrl.q_position, 0.0, 0.0, 0.0])
        self.R = ctrl.r_input / self.w_scale**2
        self.Rd = ctrl.r_rate / self.w_scale**2
        self.gain = regulator_gain(self.plan_drive, p, dt, ctrl.integral_time)
        a = p.max_accel
        #: The near plan's longest horizon [periods]: a swing-free stop from the cruise.
        cruise_change = int(math.ceil((p.period / 2 + p.max_speed / a) / dt))
        self.horizon = min(ctrl.max_horizon, cruise_change + ctrl.horizon_margin)
        #: Periods of a swing-free change of speed from rest to the cruise (about).
        self.stop_N = cruise_change + 4
        # The linear model at the hanging rest, and the trolley's acceleration at a period's
        # start on it (the velocity servo's acceleration bound).
        self._A, self._B = Crane1DPlant(p).linearize((self.plan_drive,))
        self.acc_G, self.acc_H = self._A[1], float(self._B[1, 0])
        self.set_model(np.array([p.rope_length]), np.array([0.0]))
        self.reset()

    def set_model(self, lengths: NDArray, rates: NDArray) -> None:
        """The model along the rope lengths and hoist speeds of the periods ahead."""
        p = self.params
        if len(lengths) == 1 and rates[0] == 0.0:
            model = (self._A, self._B, np.eye(4), np.zeros((4, 1)))
            Phi, Gam, *_ = cont2discrete(model, self.dt, method="zoh")
            self.Phi, self.Gamma = Phi[None], Gam[:, 0][None]
        else:
            self.Phi, self.Gamma = discrete_axis(p, self.plan_drive, lengths, rates, self.dt)
        self.lengths = np.asarray(lengths, dtype=float)
        if len(self.lengths) > 1:  # the regulator designed at the rope's final length
            final = p.replace(rope_length=float(self.lengths[-1]))
            self.gain = regulator_gain(self.plan_drive, final, self.dt, self.ctrl.integral_time)
        # The command as a linear form of the state and the planned input, normalized.
        K = len(self.lengths)
        G = np.zeros((K, 4))
        H = np.zeros(K)
        if self.drive.name == "acceleration":
            H[:] = 1.0 / self.params.max_accel
        elif self.drive.name == "velocity":
            H[:] = 1.0 / self.params.max_speed
        else:  # F = (a - A_f[1] s) / B_f[1] on the force drive's linear model
            # Crane1DPlant.linearize's force row: x'' = (F - D x' - m g th - m l b th') / M.
            l, F, m = self.lengths, self.drive.scale, p.payload_mass
            damping = p.pivot_damping / (m * l**2)
            G[:, 1], G[:, 2], G[:, 3] = p.trolley_friction / F, m * p.gravity / F, m * l * damping / F
            H[:] = self.mass / F
        self.cmd_G, self.cmd_H = G, H

    def reset(self) -> None:
        self.lower = 0
        self.far = False
        self.cruise_N = 0
        self.far_warm: HorizonSolution | None = None
        self.N = 0
        self.jump = 0
        self.regulating = False
        self.warm: HorizonSolution | None = None
        self.since_probe = 0
        self.z = 0.0

    def _slice(self, t: int, N: int) -> tuple[NDArray, ...]:
        K = len(self.Phi)
        if K == 1:
            return self.Phi, self.Gamma, self.cmd_G, self.cmd_H
        idx = np.minimum(np.arange(t, t + N), K - 1)
        return self.Phi[idx], self.Gamma[idx], self.cmd_G[idx], self.cmd_H[idx]

    def forms(self, t: int, N: int, previous: float) -> tuple[Form, ...]:
        c = self.ctrl
        _, _, G, H = self._slice(t, N)
        out = [
            Form(
                G,
                H,
                -c.force_margin if self.force else -1.0,
                c.force_margin if self.force else 1.0,
                c.rate * c.rate_margin,
                previous,
            )
        ]
        a = c.accel_limit(self)
        if a is not None:
            out.append(Form(self.acc_G, np.array(self.acc_H), -a, a))
        return tuple(out)

    def solve(
        self, s: NDArray, t: int, N: int, previous: float, last_w: float, cruise: float | None = None
    ) -> HorizonSolution:
        Phi, Gam, _, _ = self._slice(t, N)
        warm = None if self.warm is None else shift_warm(self.warm, N)
        sol = solve_horizon(
            Phi,
            Gam,
            s,
            N,
            self.Q,
            self.R,
            rate_weight=self.Rd,
            previous_input=last_w,
            forms=self.forms(t, N, previous),
            speed_limit=self.speed,
            terminal_scale=self.scale if cruise is None else self.scale * np.array([0.0, 1.0, 1.0, 1.0]),
            terminal_weight=self.ctrl.terminal_weight,
            terminal_state=None if cruise is None else np.array([0.0, cruise, 0.0, 0.0]),
            terminal_linear=None
            if cruise is None
            else np.array([-math.copysign(self.ctrl.progress, cruise), 0, 0, 0]),
            warm=warm,
            settings=self.ctrl.settings,
        )
        self.ctrl.solves += 1
        return sol

    def feasible(self, sol: HorizonSolution) -> bool:
        return sol.ok and sol.residual <= FEASIBLE and math.isfinite(sol.inputs[0])

    def regulator(self, s: NDArray, t: int, previous: float) -> float:
        """The LQR's planned input, within the command box, rate and speed limits."""
        if len(self.gain) == 4:
            return self.clip(-float(self.gain @ s), s, t, previous)
        return self.clip(-float(self.gain[1:] @ s + self.gain[0] * self.z), s, t, previous)

    def clip(self, w: float, s: NDArray, t: int, previous: float) -> float:
        """``w`` within this period's command box and rate limit, and within the speed
        limit at the period's end on the model (where both can hold; the box first): the
        solver's answer is accurate to its tolerances only, the plant's limits exactly."""
        lo, hi = -math.inf, math.inf
        for f in self.forms(t, 1, previous):
            G = np.asarray(f.G).reshape(-1, 4)[0]
            H = float(np.asarray(f.H).reshape(-1)[0])
            a, b = _interval(G, H, s, f.lo, f.hi)
            lo, hi = max(lo, a), min(hi, b)
            if math.isfinite(f.rate):
                a, b = _interval(G, H, s, f.previous - f.rate, f.previous + f.rate)
                lo, hi = max(lo, a), min(hi, b)
        Phi, Gam, _, _ = self._slice(t, 1)
        a, b = _interval(Phi[0][1], float(Gam[0][1]), s, -self.speed, self.speed)
        if max(lo, a) <= min(hi, b):
            lo, hi = max(lo, a), min(hi, b)
        return float(np.clip(w, lo, hi)) if lo <= hi else w

    def initial_N(self, s: NDArray) -> int:
        p = self.params
        a = self.ctrl.accel_limit(self) or p.max_accel
        if self.force:
            a = self.ctrl.force_margin * self.drive.scale / (self.mass + p.payload_mass)
        if self.drive.name == "velocity" and self.ctrl.accel_limit(self) is None:
            a = p.max_speed / p.servo_time_constant
        rigid = abs(s[0]) / p.max_speed + p.max_speed / a
        return int(math.ceil((rigid + p.period) / self.dt)) + 2

    def settled(self, s: NDArray) -> bool:
        return bool(np.all(np.abs(s) * self.scale <= self.ctrl.reenter))

    def start(self, s: NDArray, t: int, previous: float, last_w: float) -> None:
        """A new plan from ``s``: the near plan at an estimated arrival, or the far one. The
        least feasible arrival is then found by bisection, one probe a period between the
        rigid body's least time (:attr:`lower`, infeasible) and the arrival in force, both
        counted down with time, so the search costs one more solve a period for a few
        periods rather than all its solves in the first."""
        self.N = self.initial_N(s)
        self.z = 0.0
        self.jump = 0
        self.warm = None
        self.far = self.N > self.horizon
        self.cruise_N = min(self.horizon, self.stop_N)
        p = self.params
        self.lower = max(self.ctrl.handover, int(abs(s[0]) / p.max_speed / self.dt) - 1) + 1

    def step(self, s: NDArray, t: int, previous: float, last_w: float) -> float:
        """The planned input of this period from the state ``s`` (error coordinates)."""
        return self.clip(self._step(s, t, previous, last_w), s, t, previous)

    def _step(self, s: NDArray, t: int, previous: float, last_w: float) -> float:
        c = self.ctrl
        if self.regulating:
            if np.all(np.abs(s) * self.scale <= c.release):
                self.z += self.dt * float(s[0])
                return self.regulator(s, t, previous)
            self.regulating = False
            self.start(s, t, previous, last_w)
        elif (self.N == 0 and not self.far) or self.settled(s):
            if self.settled(s):
                self.regulating = True
                return self.regulator(s, t, previous)
            self.start(s, t, previous, last_w)
        else:
            self.N -= 1
        if self.far:
            return self.far_step(s, t, previous, last_w)
        if self.N <= c.handover:
            self.regulating = True
            self.warm = None
            return self.regulator(s, t, previous)
        sol = self.solve(s, t, self.N, previous, last_w)
        grow = 1
        while not self.feasible(sol) and grow <= 8:
            if self.N + grow > self.horizon:
                self.far = True
                self.warm = None
                return self.far_step(s, t, previous, last_w)
            sol = self.solve(s, t, self.N + grow, previous, last_w)
            if self.feasible(sol):
                self.N += grow
                break
            grow *= 2
        if not self.feasible(sol):
            c.fallbacks += 1
            self.warm = None
            return self.regulator(s, t, previous)
        self.warm = sol
        # Bisection for the least feasible arrival, one probe a period.
        self.lower -= 1
        if self.N - self.lower > 1:
            mid = (self.N + self.lower) // 2
            probe = self.solve(s, t, mid, previous, last_w)
            if self.feasible(probe):
                self.N = mid
                self.warm = probe
                return float(probe.inputs[0])
            self.lower = mid
            return float(sol.inputs[0])
        # Then now and then an earlier arrival, where the plant did better than planned.
        self.since_probe += 1
        if self.jump == 0 and self.since_probe >= c.reprobe:
            self.jump = 1
        if self.jump > 0 and self.N - self.jump > c.handover:
            self.since_probe = 0
            probe = self.solve(s, t, self.N - self.jump, previous, last_w)
            if self.feasible(probe):
                self.N -= self.jump
                self.warm = probe
                return float(probe.inputs[0])
            self.jump //= 2
        return float(sol.inputs[0])

    def far_step(self, s: NDArray, t: int, previous: float, last_w: float) -> float:
        """A target beyond the horizon: the most progress towards it over the horizon,
        ending at the cruise speed with the payload at rest relative to the trolley; then,
        once the target is within the reach of the horizon, the near plan arriving at its
        end."""
        c = self.ctrl
        H = self.horizon
        direction = -math.copysign(1.0, s[0]) if s[0] != 0 else 1.0
        if abs(s[0]) <= self.speed * H * self.dt:
            near = self.solve(s, t, H, previous, last_w)
            if self.feasible(near):
                self.far = False
                self.N = H
                self.jump = max(1, H // 8)
                self.warm = near
                return float(near.inputs[0])
        # The cruise is reached at a set period (counted down to a floor, so the plan
        # does not put the swing's end off period after period).
        self.cruise_N = max(CRUISE_FLOOR, self.cruise_N - 1)
        self.warm = self.far_warm
        sol = self.solve(s, t, self.cruise_N, previous, last_w, cruise=direction * self.speed)
        if sol.ok and sol.residual > FEASIBLE and self.cruise_N < H:
            self.cruise_N = min(H, self.cruise_N + 2)
        self.far_warm = sol
        self.warm = None
        if not (sol.ok and math.isfinite(sol.inputs[0])):
            c.fallbacks += 1
            return self.regulator(s, t, previous)
        return float(sol.inputs[0])


class MPCController(Policy):
    """Minimum-time model predictive control of every trolley axis (module docstring), as a
    policy with SB3's ``predict``; for ``CraneGym/Crane1D-v0`` (every drive, and the
    flexible rope on the rigid model), ``CraneGym/Crane2D-v0`` and
    ``CraneGym/HoistCrane-v0`` (one or two axes), their robust variants included.

    Parameters
    ----------
    env : gymnasium.Env
        The env (its unwrapped ``nominal_params``, ``dt``, ``actuator``, ``conditions`` and
        observation layout are read).
    nominal : dict, optional
        Parameter overrides for the design model.
    handover : int
        Periods before the arrival from which the LQR regulates the axis, >= 0.
    q_position : float
        Weight of the squared position error [1/m^2] against the input's (``r_input``, per
        the input's full scale squared), > 0.
    r_input, r_rate : float
        Weights of the planned input and of its change, per its full scale squared.
    force_margin : float
        Share of the command box the plan may use, in (0, 1] (room for the feedback of
        the inverse dynamics on a force drive; 1 on the kinematic drives' own box).
    rate_margin : float
        Share of the drive's action rate limit the plan may use, in (0, 1].
    speed_margin : float
        Share of ``max_speed`` the plan may use, in (0, 1].
    reprobe : int
        Periods between probes of an earlier arrival once the arrival is the least found.
    max_horizon : int
        Longest horizon [periods].
    terminal_weight : float
        The exact L1 penalty of the terminal rest's residual, per settled tolerance, > 0.
    horizon_margin : int
        Periods the near plan's longest horizon has beyond a swing-free stop from the
        cruise (the far plan takes the targets beyond it).
    progress : float
        The far plan's weight of the terminal position error (its linear cost).
    integral_time : float or None
        The regulator's integral action (:func:`regulator_gain`), None for none [s].
    hoist_gain : float
        Gain of the hoist's length loop near its target [1/s], > 0.

    Raises
    ------
    ValueError
        For an env it does not cover, or an option out of range (naming it and its value).
    """

    def __init__(
        self,
        env: Any,
        nominal: dict[str, Any] | None = None,
        handover: int = 2,
        q_position: float = 0.0,
        r_input: float = 0.1,
        r_rate: float = 0.0,
        force_margin: float = 0.9,
        rate_margin: float = 1.0,
        speed_margin: float = 1.0,
        reprobe: int = 10,
        max_horizon: int = 600,
        terminal_weight: float = 100.0,
        horizon_margin: int = 200,
        progress: float = 100.0,
        integral_time: float | None = 2.0,
        hoist_gain: float = HOIST_GAIN,
    ) -> None:
        base = env.unwrapped
        kind = crane_kind(env)
        if kind not in ("1d", "2d", "hoist"):
            raise ValueError(f"MPCController covers Crane1D, Crane2D and HoistCrane envs, got {base!r}")
        for name, value, low, high in (
            ("force_margin", force_margin, 0.0, 1.0),
            ("rate_margin", rate_margin, 0.0, 1.0),
            ("speed_margin", speed_margin, 0.0, 1.0),
        ):
            if not (isinstance(value, (int, float)) and low < value <= high):
                raise ValueError(f"{name} must be a number in (0, 1], got {value!r}")
        positive = (("r_input", r_input), ("terminal_weight", terminal_weight), ("hoist_gain", hoist_gain))
        for name, value in positive:
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        for name, value in (("q_position", q_position), ("r_rate", r_rate), ("progress", progress)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        for name, value, least in (
            ("handover", handover, 0),
            ("reprobe", reprobe, 1),
            ("max_horizon", max_horizon, 2),
            ("horizon_margin", horizon_margin, 0),
        ):
            if not (isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= least):
                raise ValueError(f"{name} must be an integer >= {least}, got {value!r}")
        self.design = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.dt = float(base.dt)
        self.handover, self.q_position, self.r_input, self.r_rate = int(handover), q_position, r_input, r_rate
        self.force_margin = force_margin if base.actuator == "force" else 1.0
        self.rate_margin, self.speed_margin = rate_margin, speed_margin
        self.reprobe, self.max_horizon, self.terminal_weight = int(reprobe), int(max_horizon), terminal_weight
        self.horizon_margin = int(horizon_margin)
        self.progress = float(progress)
        if integral_time is not None and not (
            isinstance(integral_time, (int, float)) and math.isfinite(integral_time) and integral_time > 0
        ):
            raise ValueError(f"integral_time must be a finite number > 0 or None, got {integral_time!r}")
        self.integral_time = None if integral_time is None else float(integral_time)
        self.hoist_gain = float(hoist_gain)
        self.settings: dict[str, Any] = {"eps_abs": 1e-3, "eps_rel": 1e-3, "max_iter": 300}
        spec = getattr(base, "conditions", None)
        lag = getattr(spec, "drive", None) if spec is not None else None
        self.rate = float(lag.rate_limit) * self.dt if lag is not None else math.inf
        task = base.task
        self.tolerances = (task.position_tolerance, task.speed_tolerance, task.swing_tolerance)
        #: Scaled error (in tolerances) within which the regulator keeps an axis, and below
        #: which an axis at rest is left to it.
        self.release, self.reenter = 3.0, 1.0
        self.kind = kind
        if kind == "1d":
            self.hoisting, self.axes = False, 1
            self._trolley = trolley_index(env)
            self.drive_name = base.actuator
            plant = Crane1DPlant(self.design)
            drive = plant.make_drives(base.actuator)[0]
            self.design_plant = plant
            self.drives = [drive]
            masses = [self.design.trolley_mass]
            self.computed_force = None
        else:
            self.drive_name, self.hoisting, self.axes = axis_layout(
                env, "MPCController", "Crane2D or HoistCrane"
            )
            self._trolley = trolley_index(env)
            self._hoist = hoist_index(env, self.hoisting)
            plant = type(base.plant)(self.design)
            drives = plant.make_drives(self.drive_name)
            self.drives = list(drives[: self.axes])
            self.hoist = drives[-1] if self.hoisting else None
            names = base.plant.axes
            masses = [
                plant.axis_mass(names[k]) if self.drives[k].kind == "force" else self.design.trolley_mass
                for k in range(self.axes)
            ]
            self.computed_force = ComputedForce(env, self.design) if self.drive_name == "force" else None
        self._axes = [_Axis(self, self.design, d, m) for d, m in zip(self.drives, masses)]
        self.fallbacks = 0
        self.solves = 0
        self.t = 0
        self.last = np.zeros(base.action_space.shape[0])
        self.last_w = np.zeros(self.axes)

    def accel_limit(self, axis: _Axis) -> float | None:
        """The acceleration bound at each period's start [m/s^2] of ``axis``'s plan."""
        if axis.drive.name == "velocity":
            return self.design.max_accel
        return None

    def episode_info(self) -> dict[str, int]:
        """``{"fallbacks": ..., "solves": ...}``: the fallbacks to the safe action
        (:data:`FALLBACK`) and the QP solves of the episode so far."""
        return {"fallbacks": int(self.fallbacks), "solves": int(self.solves)}

    def _hoist_profile(self, obs: NDArray) -> tuple[NDArray, NDArray]:
        """Rope lengths and hoist speeds the hoist's loop is predicted to have over the
        periods ahead (its nominal acceleration or servo drive)."""
        p = self.design
        l, ld, err = (float(obs[i]) for i in self._hoist)
        target = l - err
        # As far ahead as the longest plan can reach: the move at the speed limit, a
        # swing period and the near plan's horizon.
        e = max(abs(float(obs[i[0]])) for i in self._trolley)
        T = 2.0 * math.pi * math.sqrt(p.max_rope_length / p.gravity)
        K = min(
            self.max_horizon,
            int(math.ceil((e / p.max_speed + 2 * T) / self.dt)) + 2 * self.horizon_margin + 60,
        )
        lengths, rates = np.empty(K), np.empty(K)
        for k in range(K):
            wanted = self._hoist_speed(l - target)
            if self.hoist.mode == "acceleration":
                a = (
                    float(np.clip(wanted - ld, -p.hoist_max_accel * self.dt, p.hoist_max_accel * self.dt))
                    / self.dt
                )
            else:
                a = (wanted - ld) / p.servo_time_constant
            ld_next = ld + a * self.dt
            mean_rate = 0.5 * (ld + ld_next)
            # The period's model at its middle: the length half a period on, the mean speed.
            lengths[k], rates[k] = l + 0.5 * mean_rate * self.dt, mean_rate
            l, ld = l + mean_rate * self.dt, ld_next
        return lengths, rates

    def _hoist_speed(self, error: float) -> float:
        """The hoist speed wanted at the length error ``error`` [m]: the speed limit, then
        the braking curve ``sqrt(2 a e)`` at :data:`HOIST_BRAKING` of the hoist's
        acceleration limit (a drive's square-root position loop, which arrives about as
        fast as the hoist can), and a proportional loop of :data:`HOIST_GAIN` at the end."""
        p = self.design
        e = abs(error)
        speed = min(
            p.hoist_max_speed, math.sqrt(2.0 * HOIST_BRAKING * p.hoist_max_accel * e), self.hoist_gain * e
        )
        return -math.copysign(speed, error)

    def _hoist_action(self, obs: NDArray) -> float:
        p = self.design
        speed, error = obs[self._hoist[1]], obs[self._hoist[2]]
        wanted = self._hoist_speed(float(error))
        if self.hoist.mode == "acceleration":
            return float((wanted - speed) / (p.hoist_max_accel * self.dt))
        return float(wanted / p.hoist_max_speed)

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        if starting:
            self.fallbacks = self.solves = self.t = 0
            self.last[:] = 0.0
            self.last_w[:] = 0.0
            if self.hoisting:
                lengths, rates = self._hoist_profile(obs)
                for axis in self._axes:
                    axis.set_model(lengths, rates)
            for axis in self._axes:
                axis.reset()
        u = np.zeros_like(self.last)
        accel = np.zeros(self.axes)
        for k, axis in enumerate(self._axes):
            s = np.asarray(obs[self._trolley[k]], dtype=float)
            w = axis.step(s, self.t, float(self.last[k]), float(self.last_w[k]))
            self.last_w[k] = w
            if axis.drive.name == "acceleration":
                u[k] = w / self.design.max_accel
            elif axis.drive.name == "velocity":
                u[k] = w / self.design.max_speed
            accel[k] = w
        if self.hoisting:
            u[-1] = self._hoist_action(obs)
        if self.drive_name == "force":
            if self.kind == "1d":
                s = np.asarray(obs[self._trolley[0]], dtype=float)
                action = crane1d_action_for(self.drives[0], self.design_plant, s, accel[0], None, self.dt)
                u[0] = float(action)
            else:
                full = accel
                if self.hoisting:
                    full = np.append(accel, u[-1] * self.design.hoist_max_accel)
                u[: self.axes] = self.computed_force(obs, full)
        u = np.clip(u, -1.0, 1.0)
        if math.isfinite(self.rate):
            u = np.clip(u, self.last - self.rate, self.last + self.rate)
        self.last = u.copy()
        self.t += 1
        return u.astype(np.float32)
