r"""The estimator a control engineer adds between an imperfect sensor and a controller: a
steady-state Kalman filter on the nominal linear model, with prediction through the known
sensor and drive delays.

Under :mod:`crane_gym.conditions` a controller sees the state through a sensor with noise,
a dead band, quantization and a delay, and acts through a drive with a delay and a rate
limit. A designer knows those from the data sheets (the spec in
``env.unwrapped.conditions``), not the randomized truth. :class:`KalmanPredictor` then

1. filters each measurement with the steady-state Kalman gain of the nominal model
   discretized at the control period (zero-order hold; :func:`scipy.signal.cont2discrete`,
   the gain from :func:`scipy.linalg.solve_discrete_are`), the measurement noise the
   sensor's (noise, plus the uniform error of its quantization step and dead band), the
   process noise an unknown acceleration of the trolley and the swing (wind, pushes, a mass
   the model does not know);
2. predicts the state from the measurement's time to the present with the actions already
   applied, and on to the period the new action reaches the plant (the drive's delay; the
   rate limit is simulated as the drive applies it);
3. hands the controller the observation of that predicted state, the other entries (the
   rope length, ``time_left``) as measured.

This is the classical predictor-observer for dead-time plants; it covers the 1D and the 2D
crane (whose axes decouple about the hanging rest), linearized on the rope length measured
at each episode's start, and the hoisting crane (one or two trolley axes, the second
decoupled about the hanging payload as the 2D crane's), linearized about the hanging
payload at the estimated rope length and redesigned as the hoist moves it (a gain schedule
in steps of :data:`LENGTH_STEP`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solve_discrete_are
from scipy.signal import cont2discrete

from baselines.policy import Wrapped
from crane_gym.conditions import DriveLag, Sensor
from crane_gym.conditions.parts import ANGLES, POSITIONS, RATES, SPEEDS
from crane_gym.models.crane1d import Crane1DPlant
from crane_gym.models.crane2d import Crane2DPlant
from crane_gym.models.hoisting import Hoist2DPlant, HoistPlant

#: Standard deviation of the unknown trolley acceleration the filter allows for [m/s^2].
TROLLEY_NOISE = 0.1
#: Standard deviation of the unknown swing acceleration the filter allows for [rad/s^2].
SWING_NOISE = 0.05
#: Variance of a measurement taken as exact (keeps the filter's equations regular).
EXACT = 1e-12
#: Rope-length step of the hoisting crane's gain schedule [m].
LENGTH_STEP = 0.05
#: The cranes the estimator has a model of.
COVERED = (Crane1DPlant, Crane2DPlant, HoistPlant, Hoist2DPlant)
#: Observation names of a state that the observation shows as an error to the target.
ERRORS = {"trolley_x": ("position_error", "error_x"), "trolley_y": ("error_y",)}


def covers(env: Any) -> bool:
    """Whether :class:`KalmanPredictor` has a model of the env's crane (the point-mass 1D
    and 2D cranes, the hoisting crane) and the env has a sensor or a drive lag to estimate
    through."""
    base = env.unwrapped
    spec = getattr(base, "conditions", None)
    if spec is None or (spec.sensor is None and spec.drive is None):
        return False
    return type(base.plant) in COVERED


class KalmanPredictor(Wrapped):
    """A controller fed the Kalman-filtered, delay-predicted observation.

    Parameters
    ----------
    controller : policy
        Any controller with ``predict`` that reads the env's observation by name.
    env : gymnasium.Env
        A point-mass 1D, 2D or hoisting crane env with ``conditions`` (:func:`covers`).

    Attributes
    ----------
    gain : ndarray
        The steady-state Kalman gain, (states, measured entries).
    estimate : ndarray
        The present estimate of the state (error coordinates), after each step.
    """

    def __init__(self, controller: Any, env: Any) -> None:
        base = env.unwrapped
        if not covers(env):
            raise ValueError(
                "KalmanPredictor covers the point-mass 1D, 2D and hoisting cranes under conditions, "
                f"not {base!r}"
            )
        self.controller = controller
        self.base = base
        spec = base.conditions
        self.sensor = spec.sensor or Sensor()
        self.drive = spec.drive or DriveLag()
        self.dt = base.dt
        names = base.observation_names
        states = base.plant.state_names
        pairs = []
        for s, state in enumerate(states):
            for name in (state, *ERRORS.get(state, ())):
                if name in names:
                    pairs.append((s, names.index(name)))
                    break
        self.state_rows = np.array([s for s, _ in pairs], dtype=np.intp)
        self.obs_cols = np.array([o for _, o in pairs], dtype=np.intp)
        self.variance = np.array([self._variance(names[o]) for o in self.obs_cols])
        self.rope_col = names.index("rope_length") if "rope_length" in names else None
        self.scale = np.array([d.scale for d in base.drives])
        self.states = len(states)
        self.hoisting = type(base.plant) in (HoistPlant, Hoist2DPlant)
        self.length_row = states.index("rope_length") if self.hoisting else None
        self._designs: dict[float, tuple] = {}
        self.length = math.nan
        self._design(base.nominal_params.rope_length)
        self._reset(np.zeros(len(names)))

    def _variance(self, name: str) -> float:
        s = self.sensor
        kind = self.base.plant.sensor_kind(name)
        if kind in ANGLES:
            q, half = math.radians(s.angle_quantization), math.radians(s.angle_deadband) / 2
            return math.radians(s.angle_noise) ** 2 + q * q / 12 + half * half / 3 + EXACT
        if kind in RATES:
            return math.radians(s.rate_noise) ** 2 + EXACT
        if kind in POSITIONS:
            return s.position_noise**2 + EXACT
        if kind in SPEEDS:
            return s.speed_noise**2 + EXACT
        return EXACT

    def _design(self, length: float) -> None:
        """The discrete model and the steady-state gain on the rope length ``length``."""
        if self.hoisting:  # a gain schedule over the hoist's range
            length = round(length / LENGTH_STEP) * LENGTH_STEP
        if length == self.length:
            return
        self.length = length
        if length in self._designs:
            self.Ad, self.Bd, self.C, self.gain = self._designs[length]
            return
        nominal = self.base.nominal_params
        A, B = self.base.plant.with_params(nominal.replace(rope_length=length)).linearize(self.base.drives)
        n = A.shape[0]
        C = np.eye(n)[self.state_rows]
        Ad, Bd, *_ = cont2discrete((A, B, C, np.zeros((C.shape[0], B.shape[1]))), self.dt, method="zoh")
        q = np.zeros(n)
        for k, name in enumerate(self.base.plant.state_names):
            if name.endswith("_dot"):
                swing = self.base.plant.observation_sensors.get(name[:-4]) in ANGLES
                q[k] = (SWING_NOISE if swing else TROLLEY_NOISE) * self.dt
        Q, R = np.diag(q**2), np.diag(self.variance)
        P = solve_discrete_are(Ad.T, C.T, Q + EXACT * np.eye(n), R)
        self.Ad, self.Bd, self.C = Ad, Bd * self.scale, C
        self.gain = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
        if self.hoisting:
            self._designs[length] = (self.Ad, self.Bd, self.C, self.gain)

    def _reset(self, obs: NDArray) -> None:
        self.estimate = np.zeros(self.states)
        self.estimate[self.state_rows] = obs[self.obs_cols]
        self.post, self.post_time, self.step = self.estimate.copy(), 0, 0
        self.actions: list[NDArray] = []  # the controller's actions, one per period
        self.applied: list[NDArray] = []  # what the drive applied in each period

    def _applied(self, t: int) -> NDArray:
        """The action the drive applies in period ``t`` (the known delay and rate limit)."""
        while len(self.applied) <= t:
            k = len(self.applied)
            j = k - self.drive.delay
            wanted = self.actions[j] if 0 <= j < len(self.actions) else np.zeros_like(self.scale)
            last = self.applied[-1] if self.applied else np.zeros_like(self.scale)
            if math.isfinite(self.drive.rate_limit):
                limit = self.drive.rate_limit * self.dt
                wanted = last + np.clip(wanted - last, -limit, limit)
            self.applied.append(wanted)
        return self.applied[t]

    def observe(self, observation: NDArray, episode_start: bool = False) -> NDArray:
        """The observation of the state predicted to the period the next action reaches the
        plant, from the newest ``observation`` (filtered) and the actions :meth:`record`
        was told of; the entries the filter does not estimate are as measured."""
        obs = np.asarray(observation, dtype=float).reshape(-1)
        if episode_start:
            if self.rope_col is not None:
                self._design(float(obs[self.rope_col]))
            self._reset(obs)
        else:
            self.step += 1
            measured_at = max(self.step - self.sensor.delay, 0)
            y = obs[self.obs_cols]
            while self.post_time < measured_at:
                prior = self.Ad @ self.post + self.Bd @ self._applied(self.post_time)
                self.post_time += 1
                # Only the newest measurement is this one; older periods had theirs.
                newest = self.post_time == measured_at
                self.post = prior + self.gain @ (y - self.C @ prior) if newest else prior
        if self.hoisting:
            self._design(float(self.post[self.length_row]))
        z = self.post.copy()
        for t in range(self.post_time, self.step):
            z = self.Ad @ z + self.Bd @ self._applied(t)
        self.estimate = z.copy()
        for t in range(self.step, self.step + self.drive.delay):
            z = self.Ad @ z + self.Bd @ self._applied(t)
        shown = obs.copy()
        shown[self.obs_cols] = z[self.state_rows]
        return shown

    def record(self, action: NDArray) -> None:
        """Tell the filter the action sent in the present period (normalized; clipped to
        [-1, 1] as the env clips it)."""
        self.actions.append(np.clip(np.asarray(action, dtype=float).reshape(-1), -1.0, 1.0))

    def predict(
        self,
        observation: NDArray,
        state: Any = None,
        episode_start: NDArray | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray, Any]:
        """The controller's action on the predicted observation."""
        start = episode_start is not None and bool(np.asarray(episode_start).ravel()[0])
        shown = self.observe(observation, start)
        action, state = self.controller.predict(shown.astype(np.float32), state, episode_start, deterministic)
        self.record(action)
        return action, state
