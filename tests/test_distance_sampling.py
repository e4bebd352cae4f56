"""The task's ``distance_sampling``: the log-uniform draw is what it says (checked against
the distribution with a Kolmogorov-Smirnov test), the batched core draws what single envs
seeded alike draw, the default leaves every draw as it was, and bad settings are refused
with the value and what is allowed."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy import stats

import crane_gym  # noqa: F401
from crane_gym.envs.factories import make_core
from crane_gym.tasks import HoistTransferTask, PlaneTransferTask, TransferTask

LOG = {"distance_sampling": "log_uniform", "distance_range": (0.5, 3.0)}


def _magnitudes(task, draws):
    rng = np.random.default_rng(1)
    out = []
    for _ in range(draws):
        drawn = task.sample(rng, None)
        out.append(math.hypot(*drawn["target"]) if "target" in drawn else abs(drawn["distance"]))
    return np.array(out)


@pytest.mark.parametrize("cls", [TransferTask, PlaneTransferTask, HoistTransferTask])
def test_log_uniform_draws_are_uniform_in_the_logarithm(cls):
    d = _magnitudes(cls(**LOG), 4000)
    lo, hi = math.log(0.5), math.log(3.0)
    assert stats.kstest(np.log(d), stats.uniform(lo, hi - lo).cdf).pvalue > 1e-3
    # ... and not uniform in the distance: short moves are drawn far more often.
    assert stats.kstest(d, stats.uniform(0.5, 2.5).cdf).pvalue < 1e-6
    assert np.mean(d < 1.1) == pytest.approx(math.log(1.1 / 0.5) / math.log(6.0), abs=0.03)


def test_the_default_draws_exactly_what_rng_uniform_draws():
    task = TransferTask(distance_range=(0.5, 3.0))
    assert task.distance_sampling == "uniform"
    rng, ref = np.random.default_rng(7), np.random.default_rng(7)
    for _ in range(50):
        drawn = task.sample(rng, None)
        expected = ref.uniform(0.5, 3.0)
        sign = 1.0 if ref.random() < 0.5 else -1.0
        assert drawn["distance"] == sign * expected


#: A task drawing 30 % of its distances from two short ranges (``distance_focus``, tested in
#: ``test_distance_focus.py``).
FOCUS = {"distance_range": (0.5, 3.0), "distance_focus": ((0.6, 0.7), (1.2, 1.25)), "focus_fraction": 0.3}


@pytest.mark.parametrize("task", [LOG, FOCUS], ids=["log_uniform", "focus"])
@pytest.mark.parametrize("env_id", ["CraneGym/Crane1D-v0", "CraneGym/Crane2D-v0", "CraneGym/HoistCrane-v0"])
def test_the_batched_core_draws_what_single_envs_draw(env_id, task):
    n = 64
    core = make_core(env_id, num=n, task=task)
    columns = core.reset_rows(np.arange(n), [np.random.default_rng(i) for i in range(n)], None)
    env = gym.make(env_id, task=task).unwrapped
    for i in (0, 17, 63):
        single = env.task.sample(np.random.default_rng(i), None)
        for key, value in single.items():
            np.testing.assert_array_equal(columns[key][i], value, err_msg=key)


@pytest.mark.parametrize(
    ("task", "message"),
    [
        (
            {"distance_sampling": "log"},
            r"distance_sampling must be one of \('uniform', 'log_uniform'\), got 'log'",
        ),
        ({"distance_sampling": 1}, "distance_sampling must be one of"),
        (
            {"distance_sampling": "log_uniform", "distance_range": (0.0, 3.0)},
            r"'log_uniform' needs distance_range's low end > 0, got \(0.0, 3.0\)",
        ),
    ],
)
def test_bad_settings_are_refused_by_name(task, message):
    with pytest.raises(ValueError, match=message):
        gym.make("CraneGym/Crane1D-v0", task=task)
