"""Input shaping while hoisting: impulses on the accumulated swing phase of the changing rope."""

import math

import gymnasium as gym
import numpy as np
import pytest

import baselines
import crane_gym
from baselines.hoist_shaping import HoistShapedTransfer, shape_on_phase
from baselines.input_shaping import zvd, zvd_shaper
from baselines.profiles import trapezoid

ENV_ID = "CraneGym/HoistCrane-v0"
MOVES = [
    {"distance": 1.8, "initial_length": 2.5, "target_length": 1.0},  # lift while travelling
    {"distance": -2.2, "initial_length": 1.2, "target_length": 2.4},  # lower while travelling
]


def test_constant_phase_is_the_ordinary_convolution():
    w = 2.3
    rigid = trapezoid(1.8, 0.3, 0.5)
    a = shape_on_phase(rigid, zvd_shaper(), lambda t: w * t, horizon=60.0)
    b = rigid.shaped(*zvd(w))
    np.testing.assert_allclose(a.breaks, b.breaks, atol=1e-9)
    np.testing.assert_allclose(a.values, b.values, atol=1e-12)


class _FixedDelays(HoistShapedTransfer):
    """The ordinary ZVD convolution at the initial rope length, for comparison."""

    def plan(self, distance, initial_length, target_length):
        p = self.design
        hoist = trapezoid(target_length - initial_length, p.hoist_max_speed, p.hoist_max_accel)
        rigid = trapezoid(distance, p.max_speed, p.max_accel)
        return rigid.shaped(*zvd(math.sqrt(p.gravity / initial_length))), hoist


@pytest.mark.parametrize("actuator", ["acceleration", "velocity"])
def test_zvd_on_the_swing_phase_leaves_under_a_tenth_of_a_degree(actuator):
    env = gym.make(ENV_ID, actuator=actuator)
    policy = baselines.make("zvd_hoisting", env)
    result = crane_gym.evaluate(policy, env, 2, options=MOVES)
    fixed = crane_gym.evaluate(_FixedDelays(env, shaper="zvd"), env, 2, options=MOVES)
    for ep, traj, ref, move in zip(result.episodes, result.trajectories, fixed.trajectories, MOVES):
        trolley, hoist = policy.plan(move["distance"], move["initial_length"], move["target_length"])
        end = max(trolley.duration, hoist.duration)
        after = traj["time"] >= end
        assert ep["success"] and ep["position_error"] < 0.01
        residual = math.degrees(traj["swing_amplitude"][after].max())
        assert residual < 0.1
        assert np.max(np.abs(traj["trolley_x_dot"])) <= 0.3 + 1e-6
        # Shaping at fixed delays for the initial length leaves several times more.
        fixed_residual = math.degrees(ref["swing_amplitude"][ref["time"] >= end + 2.0].max())
        assert fixed_residual > max(0.5, 5 * residual)


def test_bad_input():
    with pytest.raises(ValueError, match="planar hoisting crane"):
        HoistShapedTransfer(gym.make("CraneGym/Crane1D-v0"))
    with pytest.raises(ValueError, match="unknown shaper"):
        HoistShapedTransfer(gym.make(ENV_ID), shaper="zvdd")
