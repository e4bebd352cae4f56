"""An SB3 ``VecEnv`` stepping the cranes' batched transfer core directly.

Gymnasium's vector envs and SB3's ``VecEnv`` disagree on autoreset: the crane vector env
resets a finished sub-env on the *next* step, SB3 expects the reset observation in the
*same* step with the final one in ``info["terminal_observation"]``. This adapter drives the
same :class:`~crane_gym.envs.transfer_core.TransferCore` the Gymnasium envs wrap (built by
:func:`crane_gym.envs.factories.make_core`, the public factory), so the
physics, task, reward and termination are the env's own, and resets a finished crane at
once. It also accepts a parameter pool (one core per parameter combination), so training
can see several rope lengths in one batch.
"""

from __future__ import annotations

import itertools
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from crane_gym.envs.factories import make_core


def pool_combinations(pool: dict[str, list[float]] | None) -> list[dict[str, float]]:
    """Every combination of a parameter pool's values, as parameter overrides (``[{}]`` for no
    pool); ``ValueError`` unless each entry is a non-empty list."""
    if not pool:
        return [{}]
    if not isinstance(pool, dict) or not all(isinstance(v, list) and v for v in pool.values()):
        raise ValueError(f"param_pool must map parameter names to non-empty lists, got {pool!r}")
    names = list(pool)
    return [dict(zip(names, values)) for values in itertools.product(*(pool[n] for n in names))]


class CoreVecEnv(VecEnv):
    """``num_envs`` cranes of ``env_id`` as one SB3 vector env, same-step autoreset.

    Parameters
    ----------
    env_id : str
        A crane env id (its ``gym.make`` kwargs are accepted in ``env_kwargs``).
    num_envs : int
        Number of cranes; with a pool, split evenly over the pool's members (so it must be
        a multiple of the number of combinations).
    env_kwargs : dict
        ``gym.make`` kwargs of the env (``preset``, ``params``, ``actuator``, ``dt``, ``task``,
        ``backend``, ``observe_time``, ``fast``); the rendering ones are refused (the batched
        core does not render). Reset options come through SB3's ``set_options`` and apply
        to the next ``reset()``, as with ``DummyVecEnv``.
    pool : dict, optional
        ``{parameter: [values]}``; one core per combination.
    """

    def __init__(
        self, env_id: str, num_envs: int, env_kwargs: dict[str, Any], pool: dict[str, list] | None = None
    ) -> None:
        kwargs = dict(env_kwargs)
        for name in ("render_mode", "width", "height"):
            if name in kwargs:
                raise ValueError(
                    f"CoreVecEnv steps the batched core, which does not render ({name!r} given): record "
                    f"videos with a single env, gym.make(env_id, render_mode='rgb_array')"
                )
        base = dict(kwargs.pop("params", None) or {})
        combos = pool_combinations(pool)
        if num_envs < 1 or num_envs % len(combos):
            raise ValueError(
                f"num_envs must be a positive multiple of the pool's {len(combos)} "
                f"combinations, got {num_envs}"
            )
        per = num_envs // len(combos)
        self.cores = [make_core(env_id, per, params={**base, **c}, **kwargs) for c in combos]
        self.per = per
        #: Each core's own task, whose tolerances :meth:`scale_tolerances` scales.
        self.tasks = [core.task for core in self.cores]
        #: ``gym.make`` arguments of each core's cranes (sub-envs ``k * per`` to ``(k + 1) * per - 1``).
        self.member_kwargs = [{**kwargs, "params": {**base, **c}} for c in combos]
        highs = [core.observation_bounds().astype(np.float32) for core in self.cores]
        high = np.max(highs, axis=0)
        obs_space = gym.spaces.Box(-high, high, dtype=np.float32)
        act_space = gym.spaces.Box(-1.0, 1.0, shape=(self.cores[0].action_dim,), dtype=np.float32)
        self.render_mode = None
        super().__init__(num_envs, obs_space, act_space)
        self._rngs = [seeding.np_random(None)[0] for _ in range(num_envs)]
        self._actions = np.zeros((num_envs, act_space.shape[0]))
        self._returns = np.zeros(num_envs)
        self._lengths = np.zeros(num_envs, dtype=np.int64)

    def _where(self, i: int) -> tuple[Any, int]:
        return self.cores[i // self.per], i % self.per

    def _observe(self) -> np.ndarray:
        return np.concatenate([core.observe() for core in self.cores]).astype(np.float32)

    def reset(self) -> np.ndarray:
        for i, seed in enumerate(self._seeds if self._seeds else [None] * self.num_envs):
            if seed is not None:
                self._rngs[i] = seeding.np_random(int(seed))[0]
            core, j = self._where(i)
            core.reset_one(j, self._rngs[i], self._options[i] or None)
        self._seeds = []
        self._reset_options()
        self._returns[:] = 0.0
        self._lengths[:] = 0
        return self._observe()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.clip(np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1), -1.0, 1.0)

    def step_wait(self):
        parts = [
            core.step(self._actions[k * self.per : (k + 1) * self.per]) for k, core in enumerate(self.cores)
        ]
        reward = np.concatenate([p[0] for p in parts]).astype(np.float32)
        terminated, truncated = np.concatenate([p[1] for p in parts]), np.concatenate([p[2] for p in parts])
        success = np.concatenate([p[3]["is_success"] for p in parts])
        termination = np.concatenate([p[3]["termination"] for p in parts])
        done = terminated | truncated
        self._returns += reward
        self._lengths += 1
        obs = self._observe()
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        ended = np.flatnonzero(done)
        for i in ended:
            infos[i] = {
                "terminal_observation": obs[i].copy(),
                "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                "is_success": bool(success[i]),
                "termination": str(termination[i]),
                "episode": {"r": float(self._returns[i]), "l": int(self._lengths[i])},
            }
        if ended.size:
            for k, core in enumerate(self.cores):  # only the finished cranes, as one batch per core
                mine = ended[(ended >= k * self.per) & (ended < (k + 1) * self.per)]
                core.reset_rows(mine - k * self.per, [self._rngs[i] for i in mine], None)
            self._returns[ended] = 0.0
            self._lengths[ended] = 0
            obs = self._observe()
        return obs, reward, done, infos

    def scale_tolerances(self, factor: float) -> None:
        """Every crane settles within ``factor`` times its task's own tolerances from the next
        step on (a training curriculum, :mod:`agents.curriculum`); 1 restores the task's own."""
        from agents.curriculum import scale_settled_set

        for core, task in zip(self.cores, self.tasks):
            scale_settled_set(core, task, factor)

    def close(self) -> None:
        return None

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        raise AttributeError(f"CoreVecEnv has no sub-env objects to call {method_name!r} on")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False] * len(self._get_indices(indices))


def per_crane(venv: Any, env_id: str, build: Any, who: str) -> list[Any]:
    """``build(env)`` once per sub-env of a :class:`~agents.core_vec_env.CoreVecEnv`, each on
    an env made for its core's crane (its member of the parameter pool); ``who`` names the
    caller in the error for another vector env."""
    members = getattr(venv, "member_kwargs", None)
    if members is None:
        raise ValueError(f"{who} trains on the batched core (CoreVecEnv), got {type(venv).__name__}")
    out = []
    for kwargs in members:
        design = gym.make(env_id, **kwargs)
        out += [build(design) for _ in range(venv.per)]
        design.close()
    return out
