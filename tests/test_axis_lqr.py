"""Per-axis LQR on the 2D and the hoisting crane."""

import gymnasium as gym
import numpy as np
import pytest

import crane_gym
from baselines.axis_lqr import AxisLQR
from baselines.lqr import lqr_gain

CASES = [
    ("CraneGym/Crane2D-v0", {}, {"target": (1.5, 1.0)}),
    ("CraneGym/HoistCrane-v0", {}, {"distance": 2.0, "initial_length": 2.5, "target_length": 1.0}),
    ("CraneGym/HoistCrane-v0", {}, {"distance": -2.0, "initial_length": 1.0, "target_length": 2.5}),
    (
        "CraneGym/HoistCrane-v0",
        {"axes": 2},
        {"target": (1.5, 1.0), "initial_length": 2.5, "target_length": 1.0},
    ),
]


@pytest.mark.parametrize("actuator", ["acceleration", "velocity", "force"])
@pytest.mark.parametrize(("env_id", "kwargs", "options"), CASES, ids=["2d", "lift", "lower", "lift-2d"])
def test_settles_on_every_two_axis_and_hoisting_task(env_id, kwargs, options, actuator):
    env = gym.make(env_id, actuator=actuator, **kwargs)
    ep = crane_gym.evaluate(
        AxisLQR(env), env, n_episodes=1, seed=0, options=options, progress=False
    ).episodes[0]
    assert ep["success"] == 1, ep
    assert ep["transport_time"] < 12.0 and ep["residual_swing"] < 0.3 and ep["max_swing"] < 4.0


def test_every_scheduled_gain_stabilizes_its_sampled_model():
    env = gym.make("CraneGym/HoistCrane-v0")
    policy = AxisLQR(env)
    assert policy.lengths[0] == env.unwrapped.params.min_rope_length
    assert policy.lengths[-1] == env.unwrapped.params.max_rope_length
    for length, gain in zip(policy.lengths, policy.gains):
        design = policy.design.replace(rope_length=float(length))
        K, Phi, Gamma = lqr_gain(policy.drive, design, policy.dt)
        np.testing.assert_allclose(gain, K[0])
        assert np.max(np.abs(np.linalg.eigvals(Phi - Gamma @ K))) < 1.0


def test_settles_with_a_20_percent_rope_length_error_in_the_design():
    env = gym.make("CraneGym/Crane2D-v0")
    policy = AxisLQR(env, nominal={"rope_length": 1.628 * 1.2})
    ep = crane_gym.evaluate(policy, env, n_episodes=1, seed=0, options={"target": (1.5, 1.0)}, progress=False)
    assert ep.episodes[0]["success"] == 1


def test_rejects_envs_it_does_not_fit():
    with pytest.raises(ValueError, match="needs a Crane2D or HoistCrane env"):
        AxisLQR(gym.make("CraneGym/Crane1D-v0"))
