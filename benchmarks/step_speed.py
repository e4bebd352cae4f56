"""Steps per second of the single and the vector Crane1D env, by actuator.

Run: ``python benchmarks/step_speed.py`` (prints a table; not part of the test suite).
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

import crane_gym  # noqa: F401

ENV_ID = "CraneGym/Crane1D-v0"


def single_rate(actuator: str, steps: int = 3000) -> float:
    env = gym.make(ENV_ID, actuator=actuator).unwrapped
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, 1)).astype(np.float32)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def vector_rate(actuator: str, num_envs: int, steps: int = 300) -> float:
    env = gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point", actuator=actuator)
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, num_envs, 1)).astype(np.float32)
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    return steps * num_envs / (time.perf_counter() - start)


def main() -> None:
    print("| actuator | single env [steps/s] | vector env, 64 envs [env-steps/s] |")
    print("|---|---|---|")
    for actuator in ("acceleration", "velocity", "force"):
        print(f"| {actuator} | {single_rate(actuator):,.0f} | {vector_rate(actuator, 64):,.0f} |")


if __name__ == "__main__":
    main()
