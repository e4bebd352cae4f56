"""Steps per second and memory of every crane env, single and vectorized, by drive and backend.

Run: ``python benchmarks/step_speed.py`` (prints a table; not part of the test suite).
Memory is the peak of Python allocations (``tracemalloc``) while building the env and
stepping it, which for these small-array envs is what grows with ``num_envs``.
"""

from __future__ import annotations

import time
import tracemalloc

import gymnasium as gym
import numpy as np

import crane_gym  # noqa: F401

#: (env id, gym.make kwargs) measured.
CASES = [
    ("CraneGym/Crane1D-v0", {"actuator": "acceleration"}),
    ("CraneGym/Crane1D-v0", {"actuator": "velocity"}),
    ("CraneGym/Crane1D-v0", {"actuator": "force"}),
    ("CraneGym/Crane1D-v0", {"backend": "mujoco"}),
    ("CraneGym/Crane2D-v0", {}),
    ("CraneGym/Crane2D-v0", {"preset": "paper002"}),
    ("CraneGym/HoistCrane-v0", {}),
    ("CraneGym/HoistCrane-v0", {"axes": 2}),
    ("CraneGym/PathPendulum-v0", {}),
    ("CraneGym/Crane1DFlexible-v0", {}),
]


def _run(env_id: str, kwargs: dict, num_envs: int | None, steps: int) -> float:
    """Wall time [s] of ``steps`` steps under random actions (single env if ``num_envs`` is None)."""
    if num_envs is None:
        env = gym.make(env_id, **kwargs).unwrapped
    else:
        env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-0.3, 0.3, size=(steps, *env.action_space.shape))
    actions = actions.astype(np.float32)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if num_envs is None and (terminated or truncated):
            env.reset()
    return time.perf_counter() - start


def rate_and_memory(env_id: str, kwargs: dict, num_envs: int | None, steps: int) -> tuple[float, float]:
    """(Env-)steps per second, and the peak of Python allocations [KiB] of building the env
    and stepping it 100 times (measured separately: tracing slows the stepping)."""
    rate = steps * (num_envs or 1) / _run(env_id, kwargs, num_envs, steps)
    tracemalloc.start()
    _run(env_id, kwargs, num_envs, 100)
    peak = tracemalloc.get_traced_memory()[1] / 2**10
    tracemalloc.stop()
    return rate, peak


def main() -> None:
    print("| env | kwargs | single env [steps/s] | peak [KiB] | vector, 64 envs [env-steps/s] | peak [KiB] |")
    print("|---|---|---|---|---|---|")
    for env_id, kwargs in CASES:
        single, single_mem = rate_and_memory(env_id, kwargs, None, 2000)
        vector, vector_mem = rate_and_memory(env_id, kwargs, 64, 200)
        label = ", ".join(f"{k}={v}" for k, v in kwargs.items()) or "defaults"
        cells = [f"`{env_id}`", label, f"{single:,.0f}", f"{single_mem:,.0f}"]
        cells += [f"{vector:,.0f}", f"{vector_mem:,.0f}"]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
