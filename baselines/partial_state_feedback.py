r"""Paper 002's partial state feedback: swing-only feedback through a torque ratio, on top of
the feedforward torques of an accelerate / cruise / decelerate move, on the torque-driven
gantry crane (``CraneGym/Crane2D-v0``, ``preset="paper002"``).

The method (paper 002, sections 3-4):

* **Feedforward.** Both axes accelerate for ``accel_time`` (5 s), cruise for
  ``cruise_time`` (10 s) and decelerate for ``accel_time``; each axis's speed is chosen so
  that the move ends at the target (0.525 m/s for the paper's 7.875 m). The torques that
  give the planned accelerations to the moved masses are ``T_ff = M a r``.
* **Accelerating and decelerating** (eqs. 14, 16-17): the crane is linearized about the
  relative equilibrium of the planned acceleration (:func:`crane_gym.models.gantry.linearize`),
  keeping the swing states ``dx = [alpha - alpha_e, alpha', beta - beta_e, beta']`` -- the
  env's singularity-free counterparts of the paper's ``[theta - theta_e, theta', psi - psi_e,
  psi']``, a linear change of coordinates about the operating point, so the closed-loop
  poles are the same. The two torques are reduced to one input by a ratio ``q``
  (``dT = q w``, ``b = B_a q``) and ``w = -k dx`` with ``k`` by Bass-Gura. ``q`` is
  re-chosen every ``q_period`` (0.1 s): the paper does not print its rule, so ours takes,
  on a grid of directions, the ratio (scaled by the torque limits) with the smallest
  gain norm ``|q k|`` for the present operating point. With the profile's piecewise-constant
  accelerations it therefore changes only when the phase does.
* **Cruising** (eqs. 15, 18): at constant speed ``theta_e = psi_e = 0`` and each axis's
  swing is the second-order ``A_0, b_0``; a separate gain ``k_c`` (Bass-Gura) feeds the
  x swing back to the trolley torque, as the paper does, and -- our addition, since in
  the singularity-free angles the y swing is a separate mode -- the y swing to the girder
  torque. After the move the cruise gains stay on.
* Positions are not fed back (the paper's reason: feedback on position risks collisions).

Bass-Gura (Kailath, *Linear Systems*, sec. 3.2; paper 002 eq. 17): for ``(A, b)`` with
open-loop characteristic polynomial ``s^n + a_1 s^(n-1) + ... + a_n`` and desired
``s^n + p_1 s^(n-1) + ... + p_n``,

.. math:: k = (p - a)\, (\Delta^{-1})^T\, \mathcal{C}^{-1},

where ``C = [b, A b, ..., A^(n-1) b]`` is the controllability matrix and ``Delta`` the lower
triangular Toeplitz matrix with first column ``[1, a_1, ..., a_(n-1)]`` (the OCR shows
``A_a^-1`` in eq. 17; the text defines ``Delta``). Then ``A - b k`` has the desired poles.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from baselines.policy import Policy, trolley_index
from crane_gym.models import gantry

#: Swing states of :mod:`crane_gym.models.gantry` fed back, in order.
SWING = [gantry.ALPHA, gantry.ALPHA_DOT, gantry.BETA, gantry.BETA_DOT]


def bass_gura(A: ArrayLike, b: ArrayLike, poles: ArrayLike) -> NDArray[np.float64]:
    """Gain row ``k`` with ``eig(A - b k) = poles`` by the Bass-Gura formula (module docs).

    Parameters
    ----------
    A : array_like, shape (n, n)
        The system matrix.
    b : array_like, shape (n,)
        The input column.
    poles : array_like, shape (n,)
        The closed loop's poles (complex ones in conjugate pairs).

    Returns
    -------
    ndarray, shape (n,)
        The gain row.

    Raises
    ------
    ValueError
        If ``(A, b)`` is not controllable or the poles do not match ``A``'s size.
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float).reshape(-1)
    n = A.shape[0]
    poles = np.asarray(poles)
    if poles.shape != (n,):
        raise ValueError(f"need {n} poles for a {n}x{n} system, got {poles.tolist()}")
    C = np.column_stack([np.linalg.matrix_power(A, i) @ b for i in range(n)])
    if np.linalg.matrix_rank(C) < n:
        raise ValueError("(A, b) is not controllable: the controllability matrix is singular")
    a = np.poly(A)[1:].real
    p = np.poly(poles)[1:].real
    Delta = np.eye(n)
    for i in range(1, n):
        Delta += np.diag(np.full(n - i, a[i - 1]), -i)
    return (p - a) @ np.linalg.inv(Delta).T @ np.linalg.inv(C)


def damped_poles(A: ArrayLike, zeta: float) -> NDArray[np.complex128]:
    """Desired poles: the open-loop oscillation frequencies of ``A`` kept, the damping ratio
    raised to ``zeta`` (``-zeta w +- j w sqrt(1 - zeta^2)`` for each ``+-j w`` pair)."""
    if not 0 < zeta < 1:
        raise ValueError(f"zeta must be in (0, 1), got {zeta!r}")
    w = np.sort(np.abs(np.linalg.eigvals(np.asarray(A, dtype=float))))[::2]
    re, im = -zeta * w, w * math.sqrt(1.0 - zeta**2)
    return np.concatenate([re + 1j * im, re - 1j * im])


class PartialStateFeedback(Policy):
    """Paper 002's controller as a policy with SB3's ``predict()`` (see the module docs).

    Parameters
    ----------
    env : gymnasium.Env
        A ``CraneGym/Crane2D-v0`` with ``preset="paper002"`` and the ``"torque"`` actuator.
    nominal : dict, optional
        Parameter overrides for the design model (model-mismatch studies).
    accel_time, cruise_time : float
        Durations of the acceleration (= deceleration) and the cruise [s] (paper: 5, 10).
    zeta_accel : float
        Damping ratio of the poles placed while accelerating and decelerating.
    zeta_cruise : float
        Damping ratio of the cruise gains' poles.
    q_period : float
        How often the torque ratio is re-chosen [s] (paper: 0.1).
    feedback : bool
        ``False`` plays the feedforward torques alone (the open-loop transfer).
    """

    def __init__(
        self,
        env: Any,
        nominal: dict[str, Any] | None = None,
        accel_time: float = 5.0,
        cruise_time: float = 10.0,
        zeta_accel: float = 0.5,
        zeta_cruise: float = 0.7,
        q_period: float = 0.1,
        feedback: bool = True,
    ) -> None:
        base = env.unwrapped
        if base.actuator != "torque" or not isinstance(base.nominal_params, gantry.GantryCraneParams):
            raise ValueError(
                "partial_state_feedback needs Crane2D with preset='paper002' and actuator='torque', "
                f"got actuator {base.actuator!r}"
            )
        for name, value in (("accel_time", accel_time), ("cruise_time", cruise_time), ("q_period", q_period)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0 s, got {value!r}")
        self.design = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.dt = base.dt
        obs_index = trolley_index(env)
        self._errors, self._swing = obs_index[:, 0], obs_index[:, 2:].ravel()
        self.accel_time, self.cruise_time = float(accel_time), float(cruise_time)
        self.zeta_accel, self.zeta_cruise = float(zeta_accel), float(zeta_cruise)
        self.q_period = float(q_period)
        self.feedback = bool(feedback)
        p = self.design
        self.torque_max = np.array([p.max_torque_x, p.max_torque_y])
        self.mass_radius = np.array([p.mass_x * p.drum_radius_x, p.mass_y * p.drum_radius_y])
        # Cruise gains, one per axis, on the second-order swing model A_0, b_0 (eq. 15).
        A, B = gantry.linearize(p, "torque")
        self.cruise_models = []
        self.cruise_gains = []
        for k, idx in enumerate(([gantry.ALPHA, gantry.ALPHA_DOT], [gantry.BETA, gantry.BETA_DOT])):
            A0, b0 = A[np.ix_(idx, idx)], B[idx, k]
            self.cruise_models.append((A0, b0))
            self.cruise_gains.append(bass_gura(A0, b0, damped_poles(A0, self.zeta_cruise)))
        self._cache: dict[tuple[float, float], tuple[NDArray, NDArray, NDArray]] = {}
        self._ratios: dict[tuple[float, float, int], tuple[NDArray, NDArray]] = {}
        self.speed = np.zeros(2)
        self._k = 0
        self._started = False
        self._q = np.zeros(2)
        self._gain = np.zeros(4)
        self.log: list[dict[str, Any]] = []

    # -- design ------------------------------------------------------------------------
    def accel_design(self, accel: tuple[float, float]) -> tuple[NDArray, NDArray, NDArray]:
        """``(A_a, B_a, equilibrium)`` of the swing about the relative equilibrium of
        ``accel`` (eq. 14): 4x4, 4x2 (torques [N m]) and ``(alpha_e, beta_e)``."""
        key = (float(accel[0]), float(accel[1]))
        if key not in self._cache:
            A, B = gantry.linearize(self.design, "torque", key)
            self._cache[key] = (
                A[np.ix_(SWING, SWING)],
                B[SWING],
                np.array(gantry.equilibrium(self.design, key)),
            )
        return self._cache[key]

    def choose_ratio(self, accel: tuple[float, float], n_grid: int = 72) -> tuple[NDArray, NDArray]:
        """Torque ratio ``q`` and gain ``k`` for ``accel``: over directions ``chi`` in
        ``(0, pi)``, ``q = T_max (cos chi, sin chi)`` with the smallest ``|q k|`` (relative
        to the torque limits)."""
        key = (float(accel[0]), float(accel[1]), n_grid)
        if key in self._ratios:
            return self._ratios[key]
        A_a, B_a, _ = self.accel_design(accel)
        poles = damped_poles(A_a, self.zeta_accel)
        best = None
        for chi in (np.arange(n_grid) + 0.5) * np.pi / n_grid:
            q = self.torque_max * np.array([math.cos(chi), math.sin(chi)])
            try:
                k = bass_gura(A_a, B_a @ q, poles)
            except ValueError:
                continue
            cost = np.linalg.norm(np.outer(q / self.torque_max, k))
            if best is None or cost < best[0]:
                best = (cost, q, k)
        if best is None:
            raise ValueError(f"no torque ratio makes the swing controllable at accel {accel!r}")
        self._ratios[key] = (best[1], best[2])
        return best[1], best[2]

    # -- plan --------------------------------------------------------------------------
    def planned_accel(self, t: float) -> NDArray[np.float64]:
        """Planned accelerations of the two axes at time ``t`` [m/s^2]."""
        ta, tc = self.accel_time, self.cruise_time
        a = self.speed / ta
        if t < ta:
            return a
        if t < ta + tc:
            return np.zeros(2)
        if t < 2 * ta + tc:
            return -a
        return np.zeros(2)

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        if starting or not self._started:
            # Positions are relative to the target: the move covers -error on each axis.
            self.speed = -obs[self._errors] / (self.accel_time + self.cruise_time)
            self._k = 0
            self._started = True
            self.log = []
        t = self._k * self.dt
        self._k += 1
        accel = self.planned_accel(t)
        torque = accel * self.mass_radius
        swing = obs[self._swing]
        if self.feedback:
            if np.any(accel != 0.0):
                q_step = int(round(self.q_period / self.dt)) or 1
                if (self._k - 1) % q_step == 0 or not np.any(self._q):
                    self._q, self._gain = self.choose_ratio(tuple(accel))
                _, _, eq = self.accel_design(tuple(accel))
                dx = swing - np.array([eq[0], 0.0, eq[1], 0.0])
                torque = torque + self._q * (-self._gain @ dx)
            else:
                self._q = np.zeros(2)
                torque = torque - np.array(
                    [self.cruise_gains[0] @ swing[:2], self.cruise_gains[1] @ swing[2:]]
                )
        self.log.append({"time": t, "torque": torque.copy(), "q": self._q.copy()})
        u = np.clip(torque / self.torque_max, -1.0, 1.0)
        return u.astype(np.float32)
