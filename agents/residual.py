"""Residual RL: an agent that learns a correction on top of a named classical controller.

The crane receives ``clip(a_base + scale * a_agent, -1, 1)``: ``a_base`` is the classical
controller's action (:mod:`baselines`, designed for the crane as its paper designs it) and
``a_agent`` the learned residual. The agent observes the env's observation with ``a_base``
appended, so it knows what the controller is about to do. This is residual policy learning
(Silver et al., 2018; Johannink et al., 2019), a method of its own: such an agent is named
``<algo>_residual`` and reported beside the from-scratch agents, never in their place.

Its configs are ``hyperparams/<algo>_residual.yml``; each entry's ``residual`` key names
the controller and the scale, e.g. ``{"base": "zv", "scale": 0.5}``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from crane_gym.checks import in_range

#: Keys of a config's ``residual`` entry.
RESIDUAL_KEYS = ("base", "scale")


def check_residual(spec: Any) -> dict[str, Any]:
    """The ``residual`` entry of a config, checked: ``base`` a classical controller's name,
    ``scale`` in (0, 2].

    Raises
    ------
    ValueError
        Naming the bad value and what is allowed.
    """
    import baselines

    if not isinstance(spec, dict) or set(spec) != set(RESIDUAL_KEYS):
        raise ValueError(f"residual must be a dict with the keys base and scale, got {spec!r}")
    if spec["base"] not in baselines.REGISTRY:
        raise ValueError(f"residual base {spec['base']!r} unknown; allowed: {', '.join(baselines.REGISTRY)}")
    scale = in_range("residual scale", spec["scale"], 0, 2, low_open=True)
    return {"base": spec["base"], "scale": float(scale)}


def augmented_space(space: gym.spaces.Box, action_dim: int) -> gym.spaces.Box:
    """The observation space with the base action (in [-1, 1]) appended."""
    low = np.concatenate([space.low, -np.ones(action_dim, dtype=space.dtype)])
    high = np.concatenate([space.high, np.ones(action_dim, dtype=space.dtype)])
    return gym.spaces.Box(low, high, dtype=space.dtype)


def combine(base: np.ndarray, residual: np.ndarray, scale: float) -> np.ndarray:
    """The crane's action: ``clip(base + scale * clip(residual, -1, 1), -1, 1)``."""
    return np.clip(base + scale * np.clip(residual, -1.0, 1.0), -1.0, 1.0)


class ResidualVecEnv(VecEnvWrapper):
    """An SB3 vector env whose actions are residuals on one classical controller per sub-env.

    Parameters
    ----------
    venv : VecEnv
        The cranes (e.g. :class:`agents.core_vec_env.CoreVecEnv`, same-step autoreset).
    bases : list
        One controller per sub-env, each with SB3's ``predict`` (:mod:`baselines`); it is
        told of each episode start, when planning controllers plan.
    scale : float
        Authority of the residual, in normalized action units.
    """

    def __init__(self, venv: VecEnv, bases: list[Any], scale: float) -> None:
        if len(bases) != venv.num_envs:
            raise ValueError(f"need one base controller per sub-env ({venv.num_envs}), got {len(bases)}")
        self.bases = list(bases)
        self.scale = float(scale)
        self.action_dim = int(venv.action_space.shape[0])
        super().__init__(venv, observation_space=augmented_space(venv.observation_space, self.action_dim))
        self._base = np.zeros((venv.num_envs, self.action_dim))

    def _base_action(self, i: int, obs: np.ndarray, starting: bool) -> np.ndarray:
        action, _ = self.bases[i].predict(obs, episode_start=np.array([starting]), deterministic=True)
        return np.asarray(action, dtype=float).reshape(self.action_dim)

    def _augment(self, obs: np.ndarray, base: np.ndarray) -> np.ndarray:
        return np.concatenate([obs, base.astype(obs.dtype)], axis=-1)

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self._base = np.stack([self._base_action(i, obs[i], True) for i in range(self.num_envs)])
        return self._augment(obs, self._base)

    def step_async(self, actions: np.ndarray) -> None:
        residual = np.asarray(actions, dtype=float).reshape(self.num_envs, self.action_dim)
        self.venv.step_async(combine(self._base, residual, self.scale))

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        for i in range(self.num_envs):
            if done[i]:
                # The controller's view of the final state, for the value bootstrap of a
                # truncated episode; then it starts the next episode's plan.
                final = infos[i]["terminal_observation"]
                infos[i]["terminal_observation"] = self._augment(final, self._base_action(i, final, False))
            self._base[i] = self._base_action(i, obs[i], bool(done[i]))
        return self._augment(obs, self._base), reward, done, infos


def training_bases(venv: Any, env_id: str, spec: dict[str, Any]) -> list[Any]:
    """One ``spec["base"]`` controller per sub-env of a :class:`~agents.core_vec_env.CoreVecEnv`,
    each designed for its core's crane (its member of the parameter pool)."""
    import baselines
    from agents.core_vec_env import per_crane

    return per_crane(venv, env_id, lambda design: baselines.make(spec["base"], design), "a residual agent")


def residual_env(venv: VecEnv, spec: dict[str, Any], ctx: Any) -> ResidualVecEnv:
    """The knob's training env (:data:`agents.knobs.KNOBS`): the batched core's actions as
    residuals on one controller per crane."""
    return ResidualVecEnv(venv, training_bases(venv, ctx.env_id, spec), spec["scale"])


class ResidualPolicy:
    """A trained residual agent on its classical controller, as one policy.

    ``predict`` takes the env's raw observation. The controller is designed for one env:
    :meth:`for_env` gives the agent on the controller designed for another (e.g. a crane of
    another rope length), the way every classical baseline is built.

    Parameters
    ----------
    agent : object with ``predict``
        The residual model, taking the augmented observation (e.g. an
        :class:`agents.train.NormalizedPolicy`).
    spec : dict
        The config's ``residual`` entry (``base``, ``scale``).
    env : gymnasium.Env
        The env the controller is designed for.
    """

    def __init__(self, agent: Any, spec: dict[str, Any], env: gym.Env) -> None:
        import baselines

        self.agent = agent
        self.spec = check_residual(spec)
        self.base = baselines.make(self.spec["base"], env)

    def for_env(self, env: gym.Env) -> ResidualPolicy:
        """The same agent on the controller designed for ``env``.

        Parameters
        ----------
        env : gymnasium.Env
            The env whose crane the base controller is designed for.

        Returns
        -------
        ResidualPolicy
            A new policy sharing this one's network.
        """
        return ResidualPolicy(self.agent, self.spec, env)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float32).reshape(-1)
        base, _ = self.base.predict(obs, episode_start=episode_start, deterministic=True)
        base = np.asarray(base, dtype=float).reshape(-1)
        residual, _ = self.agent.predict(
            np.concatenate([obs, base.astype(np.float32)]), deterministic=deterministic
        )
        action = combine(base, np.asarray(residual, dtype=float).reshape(-1), self.spec["scale"])
        return action.astype(np.float32), state
