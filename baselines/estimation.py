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


class BatchKalmanPredictor:
    """:class:`KalmanPredictor`'s filter and delay prediction for a batch of cranes, with no
    controller: the same equations on ``(N, ...)`` arrays, one design per row.

    Each row is the filter of one crane; ``designers[i]`` is the :class:`KalmanPredictor`
    whose design (model, gain, gain schedule) row ``i`` uses, so the rows of a parameter
    pool keep their own nominal models. Rows whose designers were built on the same env
    share one of them, and with it the hoist's cached gain schedule. The sensor and drive
    specs (delays, rate limit) must agree across the rows.

    Parameters
    ----------
    designers : list of KalmanPredictor
        One per row (the same object may serve several rows).

    Attributes
    ----------
    estimate : ndarray
        ``(N, states)``: each row's present estimate of its state, after each observation.
    step : ndarray
        ``(N,)``: the periods since each row's episode started.
    """

    def __init__(self, designers: list[KalmanPredictor]) -> None:
        if not designers:
            raise ValueError("BatchKalmanPredictor needs at least one designer, got none")
        first = designers[0]

        def timing(d: KalmanPredictor) -> tuple:
            return d.sensor.delay, d.drive.delay, d.drive.rate_limit, d.dt, tuple(d.obs_cols)

        for d in designers:
            if timing(d) != timing(first):
                raise ValueError(
                    "the rows of a BatchKalmanPredictor need one sensor delay, drive delay, rate limit, "
                    f"period and set of estimated entries; got {d!r} beside {first!r}"
                )
        shared: dict[int, KalmanPredictor] = {}
        self.designers = [shared.setdefault(id(d.base), d) for d in designers]
        n, m = len(designers), first.scale.size
        self.sensor_delay, self.drive_delay = first.sensor.delay, first.drive.delay
        self.rate_limit, self.dt = first.drive.rate_limit, first.dt
        self.state_rows, self.obs_cols = first.state_rows, first.obs_cols
        self.rope_col, self.hoisting, self.length_row = first.rope_col, first.hoisting, first.length_row
        self.states = first.states
        # The periods a prediction reaches back and forward, plus the one being recorded.
        self.horizon = self.sensor_delay + self.drive_delay + 2
        self.length = np.full(n, math.nan)
        self.Ad = np.empty((n, self.states, self.states))
        self.Bd = np.empty((n, self.states, m))
        self.gain = np.empty((n, self.states, first.gain.shape[1]))
        for i, d in enumerate(designers):
            self.length[i] = d.length
            self.Ad[i], self.Bd[i], self.gain[i] = d.Ad, d.Bd, d.gain
        self.post = np.zeros((n, self.states))
        self.estimate = np.zeros((n, self.states))
        self.step = np.zeros(n, dtype=np.int64)
        self.post_time = np.zeros(n, dtype=np.int64)
        self.applied = np.zeros((n, self.horizon, m))

    def _design(self, rows: NDArray, lengths: NDArray) -> None:
        """Each of ``rows`` redesigned on its rope length (as :meth:`KalmanPredictor._design`:
        rounded to the gain schedule's step on the hoisting crane); only the rows whose
        length changed are touched."""
        lengths = np.asarray(lengths, dtype=float)
        if self.hoisting:
            lengths = np.round(lengths / LENGTH_STEP) * LENGTH_STEP
        changed = lengths != self.length[rows]
        for i, length in zip(rows[changed], lengths[changed]):
            d = self.designers[i]
            d._design(float(length))  # the hoist's designer looks its schedule up
            self.length[i] = length
            self.Ad[i], self.Bd[i], self.gain[i] = d.Ad, d.Bd, d.gain

    def _advance(self, z: NDArray, t: NDArray, rows: NDArray) -> NDArray:
        """The model's step of ``rows`` from their states ``z`` in their periods ``t``."""
        u = self.applied[rows, t % self.horizon]
        return np.einsum("nij,nj->ni", self.Ad[rows], z) + np.einsum("nij,nj->ni", self.Bd[rows], u)

    def observe(self, observation: NDArray, episode_start: NDArray, rows: NDArray | None = None) -> NDArray:
        """The observations of the states predicted to the period each row's next action
        reaches its plant (:meth:`KalmanPredictor.observe`, row by row); a row with
        ``episode_start`` starts its filter afresh on this reading.

        ``rows`` (indices) restricts the call to those rows, ``observation`` and
        ``episode_start`` then holding theirs only; the others are not touched.
        """
        obs = np.array(observation, dtype=float, ndmin=2)
        rows = np.arange(len(self.step)) if rows is None else np.asarray(rows, dtype=np.intp)
        start = np.asarray(episode_start, dtype=bool).reshape(-1)
        if obs.shape[0] != rows.size or start.size != rows.size:
            raise ValueError(
                f"need one observation and one episode_start per row ({rows.size}), "
                f"got {obs.shape[0]} and {start.size}"
            )
        self.step[rows[~start]] += 1
        measured = ~start & (self.step[rows] > self.sensor_delay)
        if measured.any():
            update = rows[measured]
            prior = self._advance(self.post[update], self.post_time[update], update)
            self.post_time[update] += 1
            innovation = obs[measured][:, self.obs_cols] - prior[:, self.state_rows]
            self.post[update] = prior + np.einsum("nij,nj->ni", self.gain[update], innovation)
        fresh = rows[start]
        if fresh.size:
            if self.rope_col is not None:
                self._design(fresh, obs[start, self.rope_col])
            self.post[fresh] = 0.0
            self.post[np.ix_(fresh, self.state_rows)] = obs[start][:, self.obs_cols]
            self.step[fresh] = 0
            self.post_time[fresh] = 0
            self.applied[fresh] = 0.0
        if self.hoisting:
            self._design(rows, self.post[rows, self.length_row])
        z = self.post[rows]
        post_time, step = self.post_time[rows], self.step[rows]
        for j in range(self.sensor_delay):  # from the measurement's period to the present
            due = post_time + j < step
            if due.any():
                z[due] = self._advance(z[due], (post_time + j)[due], rows[due])
        self.estimate[rows] = z
        for j in range(self.drive_delay):  # on to the period the next action arrives
            z = self._advance(z, step + j, rows)
        shown = obs.copy()
        shown[:, self.obs_cols] = z[:, self.state_rows]
        return shown

    def record(self, actions: NDArray) -> None:
        """Tell every row's filter the action it sent in the present period (normalized;
        clipped to [-1, 1] as the env clips it), as applied by the drive after its delay."""
        wanted = np.clip(np.asarray(actions, dtype=float).reshape(len(self.step), -1), -1.0, 1.0)
        t = self.step + self.drive_delay
        if math.isfinite(self.rate_limit):
            limit = self.rate_limit * self.dt
            # At a row's first period this is a slot its restart zeroed: the drive at rest.
            last = self.applied[np.arange(t.size), (t - 1) % self.horizon]
            wanted = last + np.clip(wanted - last, -limit, limit)
        self.applied[np.arange(t.size), t % self.horizon] = wanted
