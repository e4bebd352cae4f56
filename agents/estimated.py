"""The estimate a classical controller gets, as an agent's observation: the config's
``obs_estimator``.

Under the robust suite's conditions the sensor is delayed, noisy, quantized and has a dead
band, and the drive lags. Every classical controller there sees the state through
:class:`baselines.estimation.KalmanPredictor` -- the steady-state Kalman filter on the
nominal model with prediction through the known delays -- which a control engineer adds
between such a sensor and a controller. With ``obs_estimator: true`` an agent sees the
same: each observation's estimated entries (positions, speeds, angles, rates) are replaced
by the filter's prediction to the period its action reaches the plant, and the filter is
told each action the agent sends. The env, its reward and its observation space are not
changed; the same estimator runs in training (:class:`VecEstimate`, one filter per crane,
designed for that crane's member of the parameter pool) and wherever the agent acts
(:class:`EstimatedPolicy`, designed for the env it acts on, like every classical baseline).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from baselines.estimation import BatchKalmanPredictor, KalmanPredictor, covers


def check_covered(env: gym.Env) -> None:
    """ValueError, naming the env and what is covered, for an env the estimator has no
    model of or one without a sensor or drive lag to estimate through."""
    if not covers(env):
        raise ValueError(
            "obs_estimator needs a point-mass 1D, 2D or hoisting crane whose conditions have a sensor "
            f"or a drive lag (e.g. the robust suite's CraneGym/Crane1DRobust-v0), got {env.unwrapped!r}"
        )


def estimator(env: gym.Env) -> KalmanPredictor:
    """The Kalman filter and delay predictor for ``env`` (no controller of its own); its
    :meth:`~baselines.estimation.KalmanPredictor.observe` and ``record`` are the filter.

    Raises
    ------
    ValueError
        For an env it does not cover (:func:`check_covered`).
    """
    check_covered(env)
    return KalmanPredictor(None, env)


class VecEstimate(VecEnvWrapper):
    """An SB3 vector env whose observations are seen through one estimator per sub-env.

    The filters run as one :class:`~baselines.estimation.BatchKalmanPredictor` (the
    estimator's equations on arrays, one row per sub-env), each row on the design of its
    estimator.

    Parameters
    ----------
    venv : VecEnv
        The cranes (same-step autoreset, the final observation in ``terminal_observation``).
    estimators : list
        One :func:`estimator` per sub-env: the design of its row.

    Attributes
    ----------
    batch : BatchKalmanPredictor
        The filters; ``batch.estimate[i]`` is sub-env ``i``'s present estimate.
    """

    def __init__(self, venv: VecEnv, estimators: list[Any]) -> None:
        if len(estimators) != venv.num_envs:
            raise ValueError(f"need one estimator per sub-env ({venv.num_envs}), got {len(estimators)}")
        self.estimators = list(estimators)
        self.batch = BatchKalmanPredictor(self.estimators)
        super().__init__(venv)

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        return self.batch.observe(obs, np.ones(self.num_envs, dtype=bool)).astype(obs.dtype)

    def step_async(self, actions: np.ndarray) -> None:
        self.batch.record(actions)
        self.venv.step_async(actions)

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        ended = np.flatnonzero(done)
        last = obs.copy()
        for i in ended:
            last[i] = infos[i]["terminal_observation"]
        # The final state as the estimator sees it, for the value bootstrap of a truncated
        # episode; then the finished rows start on the next episode's first reading.
        seen = self.batch.observe(last, np.zeros(self.num_envs, dtype=bool)).astype(obs.dtype)
        for i in ended:
            infos[i]["terminal_observation"] = seen[i].copy()
        if ended.size:
            seen[ended] = self.batch.observe(obs[ended], np.ones(ended.size, dtype=bool), ended).astype(
                obs.dtype
            )
        return seen, reward, done, infos


class EstimatedPolicy(KalmanPredictor):
    """A trained agent fed the estimate of its env's state, as one policy: the
    :class:`~baselines.estimation.KalmanPredictor` a classical controller gets, around the
    agent.

    ``predict`` takes the env's raw observation, one env at a time (the estimator is a
    filter with a state); :meth:`for_env` gives the same agent on the estimator designed for
    another env.

    Parameters
    ----------
    agent : object with ``predict``
        The model, taking the estimated observation (e.g. an
        :class:`agents.train.NormalizedPolicy`).
    env : gymnasium.Env
        The env the estimator is designed for (:func:`check_covered`).
    """

    def __init__(self, agent: Any, env: gym.Env) -> None:
        check_covered(env)
        super().__init__(agent, env)

    def for_env(self, env: gym.Env) -> EstimatedPolicy:
        """The same agent on the estimator designed for ``env``."""
        return EstimatedPolicy(self.controller, env)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        if obs.ndim > 1 and obs.shape[0] != 1:
            raise ValueError(
                f"EstimatedPolicy acts on one env at a time, got observations of shape {obs.shape}"
            )
        return super().predict(observation, state, episode_start, deterministic)
