"""Input shaping on the 2D and the hoisting crane: impulses on the accumulated swing phase."""

import math

import gymnasium as gym
import numpy as np
import pytest

import crane_gym
from baselines.profiles import trapezoid
from baselines.shaped_transfer import ShapedTransfer, swing_response

ID = "CraneGym/HoistCrane-v0"
LIFT = {"distance": 2.0, "initial_length": 2.5, "target_length": 1.0}
LOWER = {"distance": -2.0, "initial_length": 1.0, "target_length": 2.5}


def _final_amplitude(policy, env, options):
    """Swing amplitude [deg] when the episode ends, and the episode's metrics."""
    result = crane_gym.evaluate(policy, env, n_episodes=1, seed=0, options=options, progress=False)
    last = result.trajectories[0]
    return math.degrees(last["swing_amplitude"][-1]), result.episodes[0]


def test_swing_response_of_a_constant_rope_is_a_rotation():
    omega = 2.5
    grid = np.linspace(0.0, 10.0, 2001)
    phase, gain = swing_response(np.full(2000, omega), grid)
    np.testing.assert_allclose(phase, omega * grid, atol=1e-9)
    np.testing.assert_allclose(gain, 1.0 / omega, rtol=1e-9)


def test_swing_response_approaches_wkb_when_the_rope_changes_slowly():
    """Hoisting from 2.5 m to 1.0 m over 60 s: the exact phase is the integral of Omega and
    the gain 1 / sqrt(Omega(s) Omega(T)), as the WKB approximation says."""
    grid = np.linspace(0.0, 70.0, 14001)
    mids = 0.5 * (grid[:-1] + grid[1:])
    length = np.interp(mids, [0.0, 60.0], [2.5, 1.0])
    omega = np.sqrt(9.81 / length)
    phase, gain = swing_response(omega, grid)
    wkb_phase = np.concatenate(([0.0], np.cumsum(omega * np.diff(grid))))
    omega_edges = np.interp(grid, mids, omega)
    assert np.max(np.abs(phase - wkb_phase)) < 0.01
    np.testing.assert_allclose(gain, 1.0 / np.sqrt(omega_edges * omega[-1]), rtol=0.01)


@pytest.mark.parametrize("options", [LIFT, LOWER], ids=["lift", "lower"])
@pytest.mark.parametrize("actuator", ["acceleration", "velocity", "force"])
def test_phase_placed_zv_cancels_the_swing_that_hoisting_detunes(options, actuator):
    env = gym.make(ID, actuator=actuator)
    aware, ep = _final_amplitude(ShapedTransfer(env, "zv"), env, options)
    naive, naive_ep = _final_amplitude(ShapedTransfer(env, "zv", phase_aware=False), env, options)
    assert ep["success"] == 1 and ep["position_error"] < 0.01
    assert aware < 0.05, aware
    assert naive > 1.0, naive  # the textbook shaper, timed for the starting rope, is detuned
    assert naive_ep["success"] == 0


@pytest.mark.parametrize("shaper", ["zvd", "ei"])
def test_zvd_and_ei_on_the_phase_also_settle(shaper):
    env = gym.make(ID)
    amp, ep = _final_amplitude(ShapedTransfer(env, shaper), env, LIFT)
    assert ep["success"] == 1
    assert amp < 0.5


def test_two_axes_plan_moves_along_the_line_to_the_target():
    env = gym.make(ID, axes=2)
    options = {"target": (1.5, 1.0), "initial_length": 2.5, "target_length": 1.0}
    amp, ep = _final_amplitude(ShapedTransfer(env, "zv"), env, options)
    assert ep["success"] == 1 and amp < 0.05


@pytest.mark.parametrize("actuator", ["acceleration", "force"])
@pytest.mark.parametrize("shaper", ["zv", "zvd"])
def test_on_the_2d_crane_it_is_the_textbook_shaper_along_the_line_to_the_target(shaper, actuator):
    env = gym.make("CraneGym/Crane2D-v0", actuator=actuator)
    amp, ep = _final_amplitude(ShapedTransfer(env, shaper), env, {"target": (1.2, -1.0)})
    assert ep["success"] == 1 and amp < 0.05


def test_the_plan_respects_the_limits_and_covers_the_distance():
    env = gym.make(ID)
    p = env.unwrapped.params
    move, hoist = ShapedTransfer(env, "zv").plan(2.0, 2.5, 1.0)
    assert move.position(move.duration) == pytest.approx(2.0, abs=1e-12)
    assert abs(move.velocity(move.duration)) < 1e-6
    assert np.max(np.abs(move.values)) <= p.max_accel * (1 + 1e-9)
    speeds = np.cumsum(move.values * np.diff(move.breaks))
    assert np.max(np.abs(speeds)) <= p.max_speed * (1 + 1e-9)
    assert hoist.position(hoist.duration) == pytest.approx(-1.5)
    # Shaping costs time over the unshaped move, as on a constant rope (half a period or so).
    rigid = trapezoid(2.0, p.max_speed, p.max_accel)
    assert rigid.duration < move.duration < rigid.duration + 2 * math.pi / math.sqrt(p.gravity / 2.5)


def test_bad_input():
    with pytest.raises(ValueError, match="needs a CraneGym/HoistCrane-v0 or Crane2D-v0 env"):
        ShapedTransfer(gym.make("CraneGym/Crane1D-v0"))
    with pytest.raises(ValueError, match="acceleration, velocity and force drives, got 'torque'"):
        ShapedTransfer(gym.make("CraneGym/Crane2D-v0", preset="paper002"))
    env = gym.make(ID)
    with pytest.raises(ValueError, match="unknown shaper 'zzv'; allowed: None, zv, zvd, ei"):
        ShapedTransfer(env, "zzv")
    with pytest.raises(ValueError, match=r"cruise_speed must be in \(0, max_speed=0.3\]"):
        ShapedTransfer(env, cruise_speed=1.0)
