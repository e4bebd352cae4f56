"""Paper 001: continuous LQR, digital redesign by the bilinear transform, minimal-order observer.

The design model is paper 001's eq. 34, in the paper's state order ``[r, theta, r', theta']``
(trolley position, rope angle, their rates) with the input ``u`` acting as the trolley
acceleration::

    A = [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0], [0, -g/l, 0, 0]],   B = [0, 0, 1, 1/l]^T,

measured output ``y = [r, theta]``. It is the project's ``"acceleration"`` linearization
(:meth:`crane_gym.models.crane1d.Crane1DPlant.linearize`) with the states reordered; ``theta > 0`` when
the payload lags, as in the env. The trolley mass ``M``, payload mass ``m`` and friction
``D`` of the force-driven rig (eqs. 32-33) do not enter it: eq. 34 is not the linearization
of eq. 32 (that would have ``-m g / M`` and ``-D / M`` in the third row and ``1 / M`` in
``B``), it treats the drive as an acceleration source. On a force-driven env the policy
therefore realizes the commanded acceleration through the force drive's inverse dynamics
(:func:`crane_gym.models.crane1d.force_for_trolley_acceleration`) with the nominal ``M``,
``m``, ``D`` and the observer's state estimate. ``design_model="actuator"`` designs instead
on the env actuator's own linearization (input in its physical unit, e.g. newtons).

Controller (paper 001, sections 3 and 5)
----------------------------------------
* Continuous LQR, eq. 35: ``J = int x^T Q x + u^T R u dt``, ``Q = diag(1, 10, 0, 0)``,
  ``R = 0.02``; ``u = -F x`` (the printed ``F`` is positive, so the law is ``u = -F x``
  although the paper writes ``u = F x``, eq. 2).
* Digital redesign, Theorem I, eq. 25: ``Psi = (I - T/2 A)^-1 (I + T/2 A)``,
  ``Gamma = T (I - T/2 A)^-1 B`` and ``Fbar = F (I - T/2 (A + B F))^-1``.
* Optimal discrete regulator at the same period, for comparison: the LQR of the exactly
  (zero-order-hold) discretized model with the same ``Q`` and ``R`` (scaling both by ``T``
  gives the same gain).
* Minimal-order observer, eqs. 36-39, of the two rates from ``y``, poles ``-10, -10``,
  discretized with the measurement and the input held over the period (this reproduces
  the printed ``A_D``, ``B_D``, ``J_D``).

Conventions that reproduce the paper's numbers, and what is odd about them
---------------------------------------------------------------------------
* **Sign of the redesign.** The printed ``Fbar`` are ``F (I - T/2 (A + B F))^-1`` with the
  positive ``F`` of ``u = -F x``, i.e. the formula is applied to ``A + B F``, which is not
  the closed loop (that is ``A - B F``) and is unstable. The printed gains therefore *grow*
  with ``T`` (``7.07 -> 7.54`` at 10 ms), while the consistent bilinear equivalent
  ``F (I - T/2 (A - B F))^-1`` *shrinks* (``7.07 -> 6.65``) and agrees with the optimal
  discrete gain within 1.2e-4 (3 ms) to 1.3e-3 (10 ms) -- the agreement the paper claims;
  the printed gains differ from it by 3.7 % (3 ms) to 13 % (10 ms). Both sampled loops are
  stable at 3-10 ms. ``redesign_convention="paper"`` (default, the gains the paper ran) or
  ``"consistent"``.
* **Rounded model constants.** ``F`` is reproduced to all printed digits by
  ``g / l = 32.67`` (``9.8 / 0.3`` rounded; ``g = 9.801`` with ``l = 0.3``) and
  ``1 / l = 1 / 0.3``. The printed closed-loop poles, the ``Fbar`` and the observer
  matrices are reproduced to all printed digits by the same ``g / l = 32.67`` but
  ``1 / l = 3.333`` (rounded), with the LQR gain recomputed for that model
  (``[7.07106781, 20.1805427, 6.57710349, 1.68489296]``): the paper mixes two models.
  ``rope_length = 1 / 3.333``, ``gravity = 32.67 / 3.333`` gives the second.
* **Misprints.** The real part of the slow pole pair is printed ``-1.14638441``; it is
  ``-1.14648441`` (one digit). ``Fbar`` at 3 ms is printed ``[7.20402454, 20.43701,
  6.711577828, 1.7428542]``: the last three have a digit dropped or doubled
  (``20.4743701``, ``6.71157828``, ``1.74728542``). ``Fbar`` at 10 ms is truncated, not
  rounded. In the observer the input matrix is printed ``[1, 33.333]`` (it is ``[1, 1/l]``
  = ``[1, 3.333]``, as the printed discrete ``J_D`` confirm), the 7 ms ``B_D[1, 1]`` is
  printed ``-0.6760`` (it is ``-0.8969``) and the continuous ``D-hat[1, 1]`` is printed 0
  (it is 1, as in every discrete ``D_D``).

Sampling
--------
``sample_time`` must be a whole multiple of the env's control period ``dt`` (default: equal
to it); the policy then computes a command every ``sample_time / dt`` env steps and holds it
in between, as the paper's D/A converter does. Any other ``sample_time`` raises
``ValueError``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray
from scipy.signal import cont2discrete, place_poles

from baselines.policy import Policy, crane1d_action_for, trolley_index
from crane_gym.models import crane1d
from crane_gym.models.parameters import CraneParams

#: Paper 001's state order; ``PROJECT_TO_PAPER`` reorders the project's ``[x, x', th, th']``.
STATE_ORDER = ("r", "theta", "r_dot", "theta_dot")
PROJECT_TO_PAPER = np.array([0, 2, 1, 3])
#: Paper 001, eq. 35.
PAPER_Q = (1.0, 10.0, 0.0, 0.0)
PAPER_R = 0.02
#: Paper 001, section 5.3.
PAPER_OBSERVER_POLES = (-10.0, -10.0)
DESIGNS = ("redesign", "discrete")
CONVENTIONS = ("paper", "consistent")
DESIGN_MODELS = ("paper", "actuator")


def paper_model(params: CraneParams) -> tuple[NDArray, NDArray]:
    """Paper 001's eq. 34, ``A`` (4x4) and ``B`` (4x1) in the order :data:`STATE_ORDER`,
    the input the trolley acceleration [m/s^2]."""
    return actuator_model(params, "acceleration")


def actuator_model(params: CraneParams, actuator: str) -> tuple[NDArray, NDArray]:
    """The linearization of ``actuator`` about rest, in the order :data:`STATE_ORDER`."""
    plant = crane1d.Crane1DPlant(params)
    A, B = plant.linearize(plant.make_drives(actuator))
    p = PROJECT_TO_PAPER
    return A[np.ix_(p, p)], B[p]


def continuous_lqr(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike) -> NDArray:
    """Gain ``F`` (1, n) of ``u = -F x`` minimizing eq. 35 (continuous Riccati equation)."""
    A, B = np.asarray(A, float), np.asarray(B, float)
    Q, R = np.atleast_2d(np.asarray(Q, float)), np.atleast_2d(np.asarray(R, float))
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ P)


def discrete_lqr(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, sample_time: float) -> NDArray:
    """Gain ``K`` (1, n) of the optimal discrete regulator ``u(k) = -K x(k)`` on the
    zero-order-hold discretization of ``(A, B)`` with stage cost ``x^T Q x + u^T R u``."""
    n = np.shape(A)[0]
    m = np.shape(B)[1]
    Ad, Bd, *_ = cont2discrete((A, B, np.eye(n), np.zeros((n, m))), sample_time, method="zoh")
    Q, R = np.atleast_2d(np.asarray(Q, float)), np.atleast_2d(np.asarray(R, float))
    P = scipy.linalg.solve_discrete_are(Ad, Bd, Q, R)
    return np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)


def tustin(A: ArrayLike, B: ArrayLike, sample_time: float) -> tuple[NDArray, NDArray]:
    """``Psi`` and ``Gamma`` of Theorem I (eqs. 25a, 25b)."""
    A = np.asarray(A, float)
    left = np.eye(A.shape[0]) - 0.5 * sample_time * A
    return (
        np.linalg.solve(left, np.eye(A.shape[0]) + 0.5 * sample_time * A),
        sample_time * np.linalg.solve(left, np.asarray(B, float)),
    )


def bilinear_redesign(
    A: ArrayLike, B: ArrayLike, F: ArrayLike, sample_time: float, convention: str = "paper"
) -> NDArray:
    """Digitally redesigned gain ``Fbar`` (eq. 25c) of the continuous ``u = -F x``.

    ``convention="paper"``: ``F (I - T/2 (A + B F))^-1``, the formula as the paper applied it
    to its positive ``F`` (reproduces the printed gains). ``"consistent"``:
    ``F (I - T/2 (A - B F))^-1``, which makes ``Psi - Gamma Fbar`` the bilinear image of the
    closed loop ``A - B F`` (eqs. 20-21).

    Parameters
    ----------
    A, B : array_like
        The continuous model.
    F : array_like
        The continuous gain.
    sample_time : float
        Sampling period ``T`` [s].
    convention : str
        ``"paper"`` or ``"consistent"``.

    Returns
    -------
    ndarray
        ``Fbar``, the gain of ``u_k = -Fbar x_k``.
    """
    _check_choice("convention", convention, CONVENTIONS)
    A, B, F = np.asarray(A, float), np.asarray(B, float), np.atleast_2d(np.asarray(F, float))
    sign = 1.0 if convention == "paper" else -1.0
    M = np.eye(A.shape[0]) - 0.5 * sample_time * (A + sign * B @ F)
    return np.linalg.solve(M.T, F.T).T


def bilinear_inverse(
    A: ArrayLike, B: ArrayLike, Fbar: ArrayLike, sample_time: float, convention: str = "paper"
) -> NDArray:
    """The continuous gain belonging to ``Fbar`` (eq. 26c): ``F = 2 Fbar (I + Psi + Gamma Fbar)^-1``
    (``"paper"``) or ``2 Fbar (I + Psi - Gamma Fbar)^-1`` (``"consistent"``)."""
    _check_choice("convention", convention, CONVENTIONS)
    Psi, Gamma = tustin(A, B, sample_time)
    Fbar = np.atleast_2d(np.asarray(Fbar, float))
    sign = 1.0 if convention == "paper" else -1.0
    M = np.eye(Psi.shape[0]) + Psi + sign * Gamma @ Fbar
    return 2.0 * np.linalg.solve(M.T, Fbar.T).T


@dataclass(frozen=True)
class MinimalOrderObserver:
    """Minimal-order observer of the rates, eqs. 36-37 (continuous) or 38-39 (discrete).

    ``m' = A_hat m + B_hat y + J_hat u`` (or ``m(k+1) = ...``), ``x_hat = C_hat m + D_hat y``,
    with ``y = [r, theta]`` and ``m = [r', theta'] - L y``.
    """

    A_hat: NDArray
    B_hat: NDArray
    J_hat: NDArray
    C_hat: NDArray
    D_hat: NDArray
    L: NDArray
    sample_time: float | None = None

    def initial_state(self, y: ArrayLike, rates: ArrayLike = (0.0, 0.0)) -> NDArray:
        """Observer state for measured ``y`` and assumed ``rates`` (default: at rest)."""
        return np.asarray(rates, float) - self.L @ np.asarray(y, float)

    def estimate(self, m: ArrayLike, y: ArrayLike) -> NDArray:
        """State estimate ``x_hat`` (eq. 37 / 39) in the order :data:`STATE_ORDER`."""
        return self.C_hat @ np.asarray(m, float) + self.D_hat @ np.asarray(y, float)

    def discretized(self, sample_time: float) -> MinimalOrderObserver:
        """Eqs. 38-39: the observer with ``y`` and ``u`` held over ``sample_time``."""
        inputs = np.hstack([self.B_hat, self.J_hat])
        n = self.A_hat.shape[0]
        Ad, Bd, *_ = cont2discrete(
            (self.A_hat, inputs, np.eye(n), np.zeros((n, inputs.shape[1]))), sample_time, method="zoh"
        )
        p = self.B_hat.shape[1]
        return MinimalOrderObserver(Ad, Bd[:, :p], Bd[:, p:], self.C_hat, self.D_hat, self.L, sample_time)


def minimal_order_observer(
    A: ArrayLike, B: ArrayLike, poles: Sequence[float] = PAPER_OBSERVER_POLES
) -> MinimalOrderObserver:
    """Continuous minimal-order (Gopinath) observer of the last two states of ``(A, B)`` (order
    :data:`STATE_ORDER`) from the first two, with observer ``poles`` (eqs. 36-37).

    With ``x = [y, v]``, ``y' = A11 y + A12 v + B1 u``, ``v' = A21 y + A22 v + B2 u`` and
    ``m = v - L y``: ``m' = (A22 - L A12) m + ((A22 - L A12) L + A21 - L A11) y + (B2 - L B1) u``;
    ``L`` places ``eig(A22 - L A12)`` at ``poles`` (:func:`scipy.signal.place_poles` on the
    dual pair).
    """
    A, B = np.asarray(A, float), np.asarray(B, float)
    A11, A12, A21, A22 = A[:2, :2], A[:2, 2:], A[2:, :2], A[2:, 2:]
    B1, B2 = B[:2], B[2:]
    L = place_poles(A22.T, A12.T, np.asarray(poles, float)).gain_matrix.T
    A_hat = A22 - L @ A12
    B_hat = A_hat @ L + A21 - L @ A11
    J_hat = B2 - L @ B1
    C_hat = np.vstack([np.zeros((2, 2)), np.eye(2)])
    D_hat = np.vstack([np.eye(2), L])
    return MinimalOrderObserver(A_hat, B_hat, J_hat, C_hat, D_hat, L)


def _check_choice(name: str, value: Any, allowed: Sequence[str]) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}; got {value!r}")


def hold_steps(sample_time: float, dt: float) -> int:
    """Env steps per controller sample: ``sample_time / dt`` when it is a whole number >= 1.

    Raises
    ------
    ValueError
        When ``sample_time`` is not a positive whole multiple of ``dt``.
    """
    if not (isinstance(sample_time, (int, float)) and math.isfinite(sample_time) and sample_time > 0):
        raise ValueError(f"sample_time must be a finite number > 0 s, got {sample_time!r}")
    k = round(sample_time / dt)
    if k < 1 or abs(k * dt - sample_time) > 1e-9 * max(1.0, sample_time):
        raise ValueError(
            f"sample_time={sample_time!r} s must be a whole multiple of the env's dt={dt!r} s "
            "(the command is held over sample_time); make the env with dt=sample_time or a divisor of it"
        )
    return int(k)


class LQRDigitalRedesign(Policy):
    """Paper 001's sampled-data LQR with a minimal-order observer, as a policy with SB3's
    ``predict()``; see the module docstring for the method and the conventions.

    The policy reads only the trolley position (the observation's ``position_error``,
    relative to the target) and the rope angle (``theta``); the rates come from its
    observer, which starts each episode assuming the crane at rest. It regulates
    ``r - r_ref(t)`` to zero, ``r_ref`` the ``reference`` offset from the env's target
    (default 0).

    Parameters
    ----------
    env : gymnasium.Env
        A ``CraneGym/Crane1D-v0`` env (its unwrapped ``params``, ``dt`` and ``actuator``).
    sample_time : float, optional
        Controller period ``T`` [s]; a whole multiple of ``env.dt`` (default: ``env.dt``).
    design : {"redesign", "discrete"}
        ``"redesign"``: the bilinear redesign ``Fbar`` of the continuous LQR (eq. 25c);
        ``"discrete"``: the optimal discrete regulator at ``T``.
    nominal : dict, optional
        Overrides of the env's parameters for the design model (model-mismatch studies).
    redesign_convention : {"paper", "consistent"}
        Sign of eq. 25c, see :func:`bilinear_redesign`.
    design_model : {"paper", "actuator"}
        ``"paper"``: eq. 34 (trolley acceleration as input), realized on the env's actuator
        through its inverse (:func:`baselines.policy.crane1d_action_for`) with the nominal
        parameters; ``"actuator"``: the env actuator's own linearization, input in its
        physical unit.
    Q, R : optional
        LQR weights (default paper 001's ``diag(1, 10, 0, 0)`` and ``0.02``).
    observer_poles : sequence of 2 floats
        Observer poles [1/s] (default ``-10, -10``).
    reference : callable, optional
        ``t -> r_ref`` [m], the reference offset from the env's target at time ``t`` [s]
        since the episode start (paper 001's reference changes).

    Attributes
    ----------
    continuous_gain : ndarray, shape (4,)
        ``F`` of the continuous LQR, order :data:`STATE_ORDER`.
    discrete_gain : ndarray, shape (4,)
        The gain applied every ``sample_time``: ``Fbar`` or the optimal discrete gain.
    A, B : ndarray
        The design model, order :data:`STATE_ORDER`.
    observer : MinimalOrderObserver
        The discretized observer (eqs. 38-39).
    """

    def __init__(
        self,
        env: Any,
        sample_time: float | None = None,
        design: str = "redesign",
        nominal: dict[str, Any] | None = None,
        redesign_convention: str = "paper",
        design_model: str = "paper",
        Q: ArrayLike | None = None,
        R: ArrayLike | float | None = None,
        observer_poles: Sequence[float] = PAPER_OBSERVER_POLES,
        reference: Callable[[float], float] | None = None,
    ) -> None:
        base = env.unwrapped
        _check_choice("design", design, DESIGNS)
        _check_choice("redesign_convention", redesign_convention, CONVENTIONS)
        _check_choice("design_model", design_model, DESIGN_MODELS)
        if reference is not None and not callable(reference):
            raise ValueError(f"reference must be a callable t -> offset [m] or None, got {reference!r}")
        self.params: CraneParams = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.plant = crane1d.Crane1DPlant(self.params)
        self.drive = self.plant.make_drives(base.actuator)[0]
        self.dt = float(base.dt)
        error, _, theta, _ = trolley_index(env)[0]
        self._measured = [error, theta]
        self._obs_size = len(base.observation_names)
        self.sample_time = self.dt if sample_time is None else float(sample_time)
        self.hold = hold_steps(self.sample_time, self.dt)
        self.design = design
        self.design_model = design_model
        self.redesign_convention = redesign_convention
        self.reference = reference
        Q = np.diag(PAPER_Q) if Q is None else np.atleast_2d(np.asarray(Q, float))
        if Q.shape == (1, 4):
            Q = np.diag(Q[0])
        R = np.array([[PAPER_R]]) if R is None else np.atleast_2d(np.asarray(R, float))
        if Q.shape != (4, 4) or R.shape != (1, 1):
            raise ValueError(f"Q must be 4x4 (or 4 diagonal entries) and R 1x1, got {Q.shape} and {R.shape}")
        self.Q, self.R = Q, R
        if design_model == "paper":
            self.A, self.B = paper_model(self.params)
        else:
            self.A, self.B = actuator_model(self.params, self.drive.name)
        F = continuous_lqr(self.A, self.B, Q, R)
        if design == "redesign":
            K = bilinear_redesign(self.A, self.B, F, self.sample_time, redesign_convention)
        else:
            K = discrete_lqr(self.A, self.B, Q, R, self.sample_time)
        self.continuous_gain = F.ravel()
        self.discrete_gain = K.ravel()
        self.observer = minimal_order_observer(self.A, self.B, observer_poles).discretized(self.sample_time)
        self._scale = float(self.drive.scale)
        self._m: NDArray | None = None
        self._k = 0
        self._action = np.zeros(1, dtype=np.float32)

    @property
    def closed_loop_poles(self) -> NDArray:
        """Eigenvalues of ``A - B F`` (the continuous design)."""
        return np.linalg.eigvals(self.A - self.B @ self.continuous_gain[None, :])

    def reset(self) -> None:
        """Forget the observer state; the next call starts a new episode."""
        self._m = None
        self._k = 0

    def _command(self, x_hat: NDArray, u: float) -> tuple[float, float]:
        """Action for the design input ``u`` in the estimated state, and the design input the
        (clipped) action is expected to realize (the observer's input)."""
        if self.design_model == "actuator":
            action = float(np.clip(u / self._scale, -1.0, 1.0))
            return action, action * self._scale
        state = x_hat[np.argsort(PROJECT_TO_PAPER)]  # project order [x, x', th, th']
        T = self.sample_time
        raw = crane1d_action_for(self.drive, self.plant, state, u, state[crane1d.X_DOT] + u * T, T)
        action = float(np.clip(np.asarray(raw, float).reshape(-1)[0], -1.0, 1.0))
        if self.drive.name == "acceleration":
            realized = action * self.params.max_accel
        elif self.drive.name == "velocity":
            tau = self.params.servo_time_constant
            realized = (action * self.params.max_speed - state[crane1d.X_DOT]) * (1 - math.exp(-T / tau)) / T
        else:
            force = action * self._scale
            realized = float(crane1d.trolley_acceleration_under_force(state, force, self.params))
        return action, realized

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        """Action for one Crane1D observation."""
        if obs.size != self._obs_size:
            raise ValueError(
                f"observation must be one Crane1D observation ({self._obs_size} entries), got {obs.shape}"
            )
        if starting or self._m is None:
            self.reset()
        if self._k % self.hold == 0:
            y = obs[self._measured]
            if self._m is None:
                self._m = self.observer.initial_state(y)
            x_hat = self.observer.estimate(self._m, y)
            error = x_hat.copy()
            if self.reference is not None:
                error[0] -= float(self.reference(self._k * self.dt))
            u = -float(self.discrete_gain @ error)
            action, realized = self._command(x_hat, u)
            obs_ = self.observer
            self._m = obs_.A_hat @ self._m + obs_.B_hat @ y + obs_.J_hat[:, 0] * realized
            self._action = np.array([action], dtype=np.float32)
        self._k += 1
        return self._action.copy()


__all__ = [
    "CONVENTIONS",
    "DESIGNS",
    "DESIGN_MODELS",
    "LQRDigitalRedesign",
    "MinimalOrderObserver",
    "PAPER_OBSERVER_POLES",
    "PAPER_Q",
    "PAPER_R",
    "STATE_ORDER",
    "actuator_model",
    "bilinear_inverse",
    "bilinear_redesign",
    "continuous_lqr",
    "discrete_lqr",
    "hold_steps",
    "minimal_order_observer",
    "paper_model",
    "tustin",
]
