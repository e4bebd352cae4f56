"""The tasks' draws: the distance is exactly what ``rng.uniform`` draws over the task's range,
and the batched core draws what single envs seeded alike draw."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import crane_gym  # noqa: F401
from crane_gym.envs.factories import make_core
from crane_gym.tasks import TransferTask


def test_the_distance_is_exactly_what_rng_uniform_draws():
    task = TransferTask(distance_range=(0.5, 3.0))
    rng, ref = np.random.default_rng(7), np.random.default_rng(7)
    for _ in range(50):
        drawn = task.sample(rng, None)
        expected = ref.uniform(0.5, 3.0)
        sign = 1.0 if ref.random() < 0.5 else -1.0
        assert drawn["distance"] == sign * expected


@pytest.mark.parametrize("env_id", ["CraneGym/Crane1D-v0", "CraneGym/Crane2D-v0", "CraneGym/HoistCrane-v0"])
def test_the_batched_core_draws_what_single_envs_draw(env_id):
    n = 64
    task = {"distance_range": (0.5, 3.0)}
    core = make_core(env_id, num=n, task=task)
    columns = core.reset_rows(np.arange(n), [np.random.default_rng(i) for i in range(n)], None)
    env = gym.make(env_id, task=task).unwrapped
    for i in (0, 17, 63):
        single = env.task.sample(np.random.default_rng(i), None)
        for key, value in single.items():
            np.testing.assert_array_equal(columns[key][i], value, err_msg=key)


def test_an_unknown_task_setting_is_refused_by_name():
    with pytest.raises((TypeError, ValueError), match="distance_sampling"):
        gym.make("CraneGym/Crane1D-v0", task={"distance_sampling": "log_uniform"})
