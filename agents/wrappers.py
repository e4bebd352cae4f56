"""Training-time env wrappers."""

from __future__ import annotations

import itertools
from typing import Any

import gymnasium as gym
import numpy as np


def pool_combinations(pool: dict[str, list[float]] | None) -> list[dict[str, float]]:
    """Every combination of a parameter pool's values, as parameter overrides (``[{}]`` for no
    pool); ``ValueError`` unless each entry is a non-empty list."""
    if not pool:
        return [{}]
    if not isinstance(pool, dict) or not all(isinstance(v, list) and v for v in pool.values()):
        raise ValueError(f"param_pool must map parameter names to non-empty lists, got {pool!r}")
    names = list(pool)
    return [dict(zip(names, values)) for values in itertools.product(*(pool[n] for n in names))]


class ParameterPool(gym.Env):
    """A crane env whose physical parameters change from episode to episode.

    One env is built per combination of the listed parameter values; each reset picks one
    uniformly with the env's own ``np_random``, so training sees every rope length (say)
    while the observation, which carries the rope length, tells the policy which one it got.

    Parameters
    ----------
    env_id : str
        Gymnasium id.
    env_kwargs : dict
        ``gym.make`` arguments shared by every member; ``params`` entries are kept unless
        the pool overrides them.
    pool : dict of str to list
        ``{CraneParams field: [values]}``.
    """

    def __init__(self, env_id: str, env_kwargs: dict[str, Any], pool: dict[str, list[float]]) -> None:
        if not pool:
            raise ValueError(f"param_pool must map parameter names to non-empty lists, got {pool!r}")
        base = dict(env_kwargs.get("params") or {})
        combos = pool_combinations(pool)
        self.members = [gym.make(env_id, **{**env_kwargs, "params": {**base, **c}}) for c in combos]
        # The members' bounds differ with their parameters: expose the box that holds them all.
        high = np.max([np.asarray(m.observation_space.high) for m in self.members], axis=0)
        self.observation_space = gym.spaces.Box(-high, high, dtype=np.float32)
        self.action_space = self.members[0].action_space
        self.metadata = self.members[0].metadata
        self._active = self.members[0]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._active = self.members[int(self.np_random.integers(len(self.members)))]
        member_seed = int(self.np_random.integers(2**31 - 1))
        obs, info = self._active.reset(seed=member_seed, options=options)
        return np.asarray(obs, dtype=np.float32), info

    def step(self, action):
        return self._active.step(action)

    def close(self) -> None:
        for env in self.members:
            env.close()
