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


def estimator(env: gym.Env) -> Any:
    """The Kalman filter and delay predictor for ``env`` (no controller of its own).

    Raises
    ------
    ValueError
        For an env the estimator has no model of, or one without a sensor or drive lag to
        estimate through (it names the env and what is covered).
    """
    from baselines.estimation import KalmanPredictor, covers

    if not covers(env):
        raise ValueError(
            "obs_estimator needs a point-mass 1D, 2D or hoisting crane whose conditions have a sensor "
            f"or a drive lag (e.g. the robust suite's CraneGym/Crane1DRobust-v0), got {env.unwrapped!r}"
        )
    return KalmanPredictor(None, env)


class VecEstimate(VecEnvWrapper):
    """An SB3 vector env whose observations are seen through one estimator per sub-env.

    Parameters
    ----------
    venv : VecEnv
        The cranes (same-step autoreset, the final observation in ``terminal_observation``).
    estimators : list
        One :func:`estimator` per sub-env.
    """

    def __init__(self, venv: VecEnv, estimators: list[Any]) -> None:
        if len(estimators) != venv.num_envs:
            raise ValueError(f"need one estimator per sub-env ({venv.num_envs}), got {len(estimators)}")
        self.estimators = list(estimators)
        super().__init__(venv)

    def _shown(self, i: int, obs: np.ndarray, start: bool) -> np.ndarray:
        return self.estimators[i].observe(obs, start).astype(obs.dtype)

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        return np.stack([self._shown(i, obs[i], True) for i in range(self.num_envs)])

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions)
        for i, est in enumerate(self.estimators):
            est.record(actions[i])
        self.venv.step_async(actions)

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        shown = np.empty_like(obs)
        for i in range(self.num_envs):
            if done[i]:
                # The final state as the estimator sees it, for the value bootstrap of a
                # truncated episode; then it starts on the next episode's first reading.
                infos[i]["terminal_observation"] = self._shown(i, infos[i]["terminal_observation"], False)
            shown[i] = self._shown(i, obs[i], bool(done[i]))
        return shown, reward, done, infos


class EstimatedPolicy:
    """A trained agent fed the estimate of its env's state, as one policy.

    ``predict`` takes the env's raw observation, one env at a time (the estimator is a
    filter with a state); :meth:`for_env` gives the same agent on the estimator designed for
    another env.

    Parameters
    ----------
    agent : object with ``predict``
        The model, taking the estimated observation (e.g. an
        :class:`agents.train.NormalizedPolicy`).
    env : gymnasium.Env
        The env the estimator is designed for (:func:`estimator`).
    """

    def __init__(self, agent: Any, env: gym.Env) -> None:
        self.agent = agent
        self.estimator = estimator(env)

    def for_env(self, env: gym.Env) -> EstimatedPolicy:
        """The same agent on the estimator designed for ``env``."""
        return EstimatedPolicy(self.agent, env)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float32)
        if obs.ndim > 1 and obs.shape[0] != 1:
            raise ValueError(
                f"EstimatedPolicy acts on one env at a time, got observations of shape {obs.shape}"
            )
        start = episode_start is not None and bool(np.asarray(episode_start).ravel()[0])
        shown = self.estimator.observe(obs.reshape(-1), start).astype(np.float32).reshape(obs.shape)
        action, state = self.agent.predict(
            shown, state=state, episode_start=episode_start, deterministic=deterministic
        )
        self.estimator.record(action)
        return action, state
