"""Discrete LQR state feedback to the target: the feedback baseline for every 1D actuator.

The design model is the actuator's own linearization about the hanging rest state
(:meth:`crane_gym.models.crane1d.Crane1DPlant.linearize`, state ``[x, x', theta, theta']``, input in the
physical command's units: acceleration, servo speed reference or force; the velocity
servo's state is the trolley speed itself, so all three are 4-state models), discretized
exactly at the env's control period with a zero-order hold
(:func:`scipy.signal.cont2discrete`). The gain minimizes
``sum_k e_k^T Q e_k + u_k^T R u_k`` for the error ``e = [x - x_t, x', theta, theta']``
(:func:`scipy.linalg.solve_discrete_are`), and the command ``u = -K e`` is saturated to
the action box.

Weights (Bryson's rule, chosen here; no paper gives them): ``Q = diag(1/x_s^2, 1/v_s^2,
1/th_s^2, 1/(omega th_s)^2)`` with ``x_s = 0.05 m``, ``v_s = max_speed``, ``th_s = 1 deg``,
and ``R = 1/u_max^2`` for the command's full scale ``u_max``.

A linear feedback on a 2 m error would ask for far more than the drive gives, and once
saturated it would overspeed the trolley on the force drive. So the position error fed
to the gain is clipped to the value at which the closed loop's steady cruise is
``max_speed`` (a simple reference governor): the trolley then cruises at the speed limit
and the LQR takes over near the target. The command is also bounded so that the speed the
linear model predicts for the end of the period stays within ``max_speed`` (the force
drive has no speed limit of its own).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solve_discrete_are
from scipy.signal import cont2discrete

from baselines.policy import Policy, trolley_index
from crane_gym.models import CraneParams
from crane_gym.models.crane1d import Crane1DPlant
from crane_gym.models.drives import Drive


def bryson_weights(params: CraneParams) -> NDArray:
    """The default state weight of :func:`lqr_gain`, Bryson's rule on the errors one would
    accept: 5 cm of position, the top speed, 1 deg of swing and its rate at the swing
    frequency."""
    th = np.radians(1.0)
    return np.diag([1 / 0.05**2, 1 / params.max_speed**2, 1 / th**2, 1 / (params.omega * th) ** 2])


def lqr_gain(
    drive: Drive, params: CraneParams, dt: float, Q: NDArray | None = None, R: float | None = None
) -> tuple[NDArray, NDArray, NDArray]:
    """Discrete LQR gain of the 1D crane ``params`` with ``drive`` at period ``dt``.

    Parameters
    ----------
    drive : Drive
        The trolley's drive (acceleration, velocity servo or force).
    params : CraneParams
        Design model.
    dt : float
        Control period [s]; the model is discretized with a zero-order hold.
    Q : ndarray, shape (4, 4), optional
        State weight on ``(x, x', theta, theta')``; default Bryson's rule
        (:func:`bryson_weights`).
    R : float, optional
        Command weight; default one over the drive's full scale squared.

    Returns
    -------
    K : ndarray, shape (1, 4)
        ``u_k = -K e_k`` in physical command units.
    Phi, Gamma : ndarray
        The exact discretization the gain was designed on.
    """
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a finite number > 0, got {dt!r}")
    A, B = Crane1DPlant(params).linearize((drive,))
    Phi, Gamma, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), dt, method="zoh")
    Q = np.asarray(bryson_weights(params) if Q is None else Q, dtype=float)
    if Q.shape != (4, 4) or not np.all(np.isfinite(Q)) or np.any(np.linalg.eigvalsh((Q + Q.T) / 2) < -1e-12):
        raise ValueError(f"Q must be a finite positive semi-definite 4x4 matrix, got {Q!r}")
    R_arr = np.array([[1.0 / drive.scale**2 if R is None else float(R)]])
    if not (np.isfinite(R_arr[0, 0]) and R_arr[0, 0] > 0):
        raise ValueError(f"R must be a finite number > 0, got {R!r}")
    P = solve_discrete_are(Phi, Gamma, Q, R_arr)
    K = np.linalg.solve(R_arr + Gamma.T @ P @ Gamma, Gamma.T @ P @ Phi)
    return K, Phi, Gamma


def cruise_error_limit(K: NDArray, drive: Drive, params: CraneParams) -> float:
    """Position error [m] at which ``u = -K e`` holds the trolley at ``max_speed`` with the rope
    hanging straight (steady cruise of the linear model)."""
    A, B = Crane1DPlant(params).linearize((drive,))
    v = params.max_speed
    # The speed row at theta = theta' = 0: A[1, 1] v + B[1] u = 0.
    u_cruise = -A[1, 1] * v / B[1, 0]
    return abs((-u_cruise - K[0, 1] * v) / K[0, 0])


class LQRController(Policy):
    """Saturated discrete LQR to the target, as a policy with SB3's ``predict``.

    Parameters
    ----------
    env : gymnasium.Env
        A ``CraneGym/Crane1D-v0`` env (its unwrapped ``params``, ``dt`` and ``actuator``).
    nominal : dict, optional
        Parameter overrides for the design model (model-mismatch studies).
    Q : array_like, shape (4, 4), optional
        State weight; default Bryson's rule (module docstring).
    R : float, optional
        Input weight in physical units; default ``1 / u_max^2``.
    govern : bool
        Clip the position error so the cruise stays at ``max_speed``, and bound the command
        so that the speed predicted at the period's end stays within ``max_speed``.

    Attributes
    ----------
    gain : ndarray, shape (1, 4)
        ``K`` in physical units.
    closed_loop_poles : ndarray
        Eigenvalues of ``Phi - Gamma K`` (inside the unit circle).
    """

    def __init__(
        self,
        env: Any,
        nominal: dict[str, Any] | None = None,
        Q: Any = None,
        R: float | None = None,
        govern: bool = True,
    ) -> None:
        base = env.unwrapped
        self.design = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.drive = Crane1DPlant(self.design).make_drives(base.actuator)[0]
        self.dt = base.dt
        self._obs = trolley_index(env)[0]
        self.gain, self._Phi, self._Gamma = lqr_gain(self.drive, self.design, self.dt, Q, R)
        self.closed_loop_poles = np.linalg.eigvals(self._Phi - self._Gamma @ self.gain)
        self.scale = self.drive.scale
        self.govern = bool(govern)
        self.error_limit = cruise_error_limit(self.gain, self.drive, self.design) if govern else np.inf

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        state = obs[self._obs]
        e = state.copy()
        e[0] = np.clip(e[0], -self.error_limit, self.error_limit)
        u = -(self.gain @ e)[0]
        if self.govern:
            # Keep the predicted speed at the period's end within the limit (linear model).
            free = self._Phi[1] @ state
            g = self._Gamma[1, 0]
            lo, hi = sorted(((self.design.max_speed - free) / g, (-self.design.max_speed - free) / g))
            u = float(np.clip(u, lo, hi))
        u /= self.scale
        return np.clip(np.array([u], dtype=np.float32), -1.0, 1.0)
