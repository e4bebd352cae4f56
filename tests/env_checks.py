"""Checks every crane env must pass, shared by the env test files."""

import warnings

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env


def assert_checkers_pass(env: gym.Env) -> None:
    """Gymnasium's and Stable-Baselines3's env checkers pass without a single warning."""
    with warnings.catch_warnings(record=True) as records:
        warnings.simplefilter("always")
        gym_check_env(env.unwrapped)
        sb3_check_env(env)
    assert not records, [str(r.message) for r in records]


def assert_vector_env_equals_single_envs(
    env_id: str, n: int = 3, steps: int = 100, seed: int = 7, action_scale: float = 1.0, **kwargs
):
    """The native vector env of ``env_id`` gives exactly what ``n`` single envs give, sub-env
    ``i`` seeded ``seed + i``, under the same random actions (uniform within
    ``+-action_scale``). Returns the vector env and the single envs for further checks."""
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    vobs, _ = venv.reset(seed=seed)
    singles = [gym.make(env_id, **kwargs) for _ in range(n)]
    obs = [e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]
    np.testing.assert_array_equal(vobs, np.array(obs))
    rng = np.random.default_rng(0)
    shape = venv.action_space.shape
    for _ in range(steps):
        a = rng.uniform(-action_scale, action_scale, shape).astype(np.float32)
        vobs, vrew, *_ = venv.step(a)
        for i, e in enumerate(singles):
            o, r, *_ = e.step(a[i])
            np.testing.assert_array_equal(vobs[i], o)
            assert vrew[i] == r
    return venv, singles
