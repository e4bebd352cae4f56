"""Paper 000's anti-swing controller: the profile's algebra, the closed-loop damping against
eq. 4, and its refusals."""

import math

import gymnasium as gym
import numpy as np
import pytest

import baselines
import crane_gym
from baselines.anti_swing import CM_S_PER_DEG, AntiSwingController, deceleration_area, deceleration_shape

ENV_ID = "CraneGym/Crane1D-v0"


def test_gain_unit():
    # 1 cm/s per degree is 0.01 m/s per pi/180 rad.
    assert CM_S_PER_DEG == pytest.approx(0.5729578, rel=1e-6)


def test_deceleration_profile_is_continuous_in_speed_and_slope():
    # Paper 000, eqs. 9-10: the line hands over to the parabola at 1/5 of the deceleration
    # with the same speed and slope; the parabola ends at zero with zero slope.
    h = 1e-7
    for phi in (0.1, 0.2, 0.4):
        assert deceleration_shape(phi - h, phi) == pytest.approx(deceleration_shape(phi + h, phi), abs=1e-6)
        left = (deceleration_shape(phi - h, phi) - deceleration_shape(phi - 2 * h, phi)) / h
        right = (deceleration_shape(phi + 2 * h, phi) - deceleration_shape(phi + h, phi)) / h
        assert left == pytest.approx(right, rel=1e-4)
        assert deceleration_shape(1.0 - 1e-4, phi) < 1e-6
        tau = np.linspace(0, 1, 200001)
        area = np.trapezoid([deceleration_shape(x, phi) for x in tau], tau)
        assert deceleration_area(phi) == pytest.approx(area, abs=1e-8)
    # With the paper's 1/5 the speed is 2/3 of v(T2) at the switch, the area 31/90.
    assert deceleration_shape(0.2) == pytest.approx(2 / 3)
    assert deceleration_area(0.2) == pytest.approx(31 / 90)


@pytest.mark.parametrize("gain", [1.0, 2.5])
def test_closed_loop_damping_matches_eq4(gain):
    # x'' = -K theta' in l theta'' + g theta = x'' gives zeta = K / (2 sqrt(g l)); a 1 deg
    # swing keeps the command far from saturation. Sampled at 150 ms through the servo,
    # the measured decay is within 8 % of it (the OCR'd eq. 4 without the 2 would be 2x off).
    env = gym.make(ENV_ID, actuator="velocity", dt=0.15, task={"swing_tolerance": 1e-9, "time_limit": 6.0})
    policy = AntiSwingController(env, gain=gain, mode="damp")
    traj = crane_gym.evaluate(
        policy, env, 1, options={"distance": 0.0, "initial_swing": math.radians(1)}
    ).trajectories[0]
    t, amp = traj["time"], traj["swing_amplitude"]
    keep = (t > 1.0) & (t < 5.0)
    slope = np.polyfit(t[keep], np.log(amp[keep]), 1)[0]
    p = env.unwrapped.params
    zeta = gain * CM_S_PER_DEG / (2 * math.sqrt(p.gravity * p.rope_length))
    assert -slope / p.omega == pytest.approx(zeta, rel=0.08)


def test_transfer_in_both_directions_ends_at_the_target():
    env = gym.make(ENV_ID, actuator="velocity", dt=0.15, task={"time_limit": 20.0})
    policy = baselines.make("anti_swing", env)
    result = crane_gym.evaluate(policy, env, 2, options=[{"distance": 1.8}, {"distance": -1.8}])
    a, b = result.trajectories
    # Mirror-symmetric: the move to the left is the move to the right, mirrored.
    np.testing.assert_allclose(a["trolley_x"], -b["trolley_x"], atol=1e-9)
    np.testing.assert_allclose(a["theta"], -b["theta"], atol=1e-9)
    assert abs(a["trolley_x"][-1] - 1.8) < 1e-3
    assert policy.events["T1"] == pytest.approx(0.75)  # first 150 ms sample after T/4 = 0.64 s


def test_damping_to_rest_option_removes_the_deceleration_swing():
    env = gym.make(ENV_ID, actuator="velocity", dt=0.15)
    plain = crane_gym.evaluate(baselines.make("anti_swing", env), env, 1, options={"distance": 2.2})
    damped = crane_gym.evaluate(
        baselines.make("anti_swing", env, damp_to_rest=True), env, 1, options={"distance": 2.2}
    )
    assert plain.episodes[0]["residual_swing"] > 0.5
    assert damped.episodes[0]["success"] and damped.episodes[0]["residual_swing"] < 0.1


def test_refusals():
    with pytest.raises(ValueError, match="needs actuator='velocity', got 'acceleration'"):
        baselines.make("anti_swing", gym.make(ENV_ID))
    with pytest.raises(ValueError, match="needs dt <= T/8"):
        baselines.make("anti_swing", gym.make(ENV_ID, actuator="velocity", dt=0.5))
    env = gym.make(ENV_ID, actuator="velocity", dt=0.15)
    with pytest.raises(ValueError, match="gain out of range"):
        baselines.make("anti_swing", env, gain=-1.0)
    with pytest.raises(ValueError, match="mode must be one of"):
        baselines.make("anti_swing", env, mode="hover")
    # The sensor is the env's (conditions={"sensor": {"angle_jump": ...}}), not an option.
    with pytest.raises(ValueError, match="bad options.*angle_hysteresis"):
        baselines.make("anti_swing", env, angle_hysteresis=0.5)
