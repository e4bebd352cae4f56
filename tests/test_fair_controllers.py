"""Classical controllers under operating conditions stay fair: designed on the nominal
parameters and the rope length measured at each start, never on the randomized truth, and
fed through the Kalman filter and delay predictor a control engineer would add."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import baselines
import crane_gym  # noqa: F401  (registers the envs)
from baselines.estimation import KalmanPredictor
from baselines.lqr import LQRController
from baselines.measured import MeasuredRopeLength
from crane_gym.evaluation import evaluate


def test_controllers_are_designed_on_the_nominal_parameters():
    env = gym.make(
        "CraneGym/Crane1D-v0", actuator="force", conditions={"randomize": {"payload_mass": (90.0, 120.0)}}
    )
    env.reset(seed=0)
    assert env.unwrapped.params.payload_mass >= 90.0
    for name in ("lqr", "zv", "time_optimal", "lqr_digital_redesign"):
        controller = baselines.make(name, env)
        design = controller.params if name == "lqr_digital_redesign" else controller.design
        assert design.payload_mass == 60.0, name


def test_without_conditions_a_controller_is_what_it_was():
    assert type(baselines.make("lqr", gym.make("CraneGym/Crane1D-v0"))) is LQRController


def test_the_design_follows_the_rope_length_measured_at_each_start():
    spec = {"randomize": {"rope_length": (0.8, 2.6)}, "sensor": {"rope_length_error": 0.03}}
    env = gym.make("CraneGym/Crane1D-v0", conditions=spec)
    controller = baselines.make("zv", env, estimator=False)
    assert isinstance(controller, MeasuredRopeLength)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        controller.predict(obs, episode_start=np.array([True]))
        measured = float(obs[env.unwrapped.observation_names.index("rope_length")])
        assert controller.design_length == measured
        assert controller.controller.design.rope_length == measured
        assert measured != pytest.approx(env.unwrapped.params.rope_length, abs=1e-4)  # with its error
    # A design fixed by the user stays fixed (a model-mismatch study).
    fixed = baselines.make("zv", env, estimator=False, nominal={"rope_length": 1.0})
    assert not isinstance(fixed, MeasuredRopeLength) and fixed.design.rope_length == 1.0


def test_the_kalman_filter_recovers_the_swing_rate_from_a_noisy_sensor():
    """The swing rate estimated from noisy, quantized angles and rates is far closer to the
    truth than the rate the sensor shows."""
    sensor = {"angle_noise": 0.1, "angle_quantization": 0.05, "rate_noise": 1.0, "position_noise": 0.005}
    env = gym.make("CraneGym/Crane1D-v0", conditions={"sensor": sensor})
    controller = baselines.make("lqr", env)
    assert isinstance(controller, KalmanPredictor)
    obs, _ = env.reset(seed=0, options={"distance": 2.0})
    names = env.unwrapped.observation_names
    raw, filtered = [], []
    start = True
    for _ in range(200):
        action, _ = controller.predict(obs, episode_start=np.array([start]))
        start = False
        truth = env.unwrapped.state_dict()["theta_dot"]
        raw.append(obs[names.index("theta_dot")] - truth)
        filtered.append(controller.estimate[3] - truth)
        obs, *_ = env.step(action)
    raw_rms, filtered_rms = np.sqrt(np.mean(np.square(raw))), np.sqrt(np.mean(np.square(filtered[20:])))
    assert raw_rms == pytest.approx(math.radians(1.0), rel=0.2)
    assert filtered_rms < 0.3 * raw_rms


@pytest.mark.parametrize(
    "env_id", ["CraneGym/Crane1DRobust-v0", "CraneGym/Crane2DRobust-v0", "CraneGym/HoistCraneRobust-v0"]
)
def test_lqr_through_the_estimator_settles_the_robust_suite_where_raw_lqr_does_not(env_id):
    env = gym.make(env_id)
    raw = evaluate(baselines.make("lqr", env, estimator=False), env, n_episodes=4, seed=0).summary
    est = evaluate(baselines.make("lqr", env), env, n_episodes=4, seed=0).summary
    assert est["success"] == 1.0 and est["residual_swing"] < 0.5
    assert est["return"] > raw["return"] + 10.0


def test_the_estimator_covers_the_point_mass_cranes_only():
    two_axes = gym.make("CraneGym/HoistCrane-v0", axes=2, conditions="robust")
    assert isinstance(baselines.make("lqr", two_axes), KalmanPredictor)
    gantry = gym.make("CraneGym/Crane2D-v0", preset="paper002", conditions={"sensor": {"delay": 1}})
    assert not isinstance(baselines.make("partial_state_feedback", gantry), KalmanPredictor)
    with pytest.raises(ValueError, match="covers the point-mass 1D, 2D and hoisting cranes"):
        KalmanPredictor(baselines.make("partial_state_feedback", gantry), gantry)


@pytest.mark.parametrize("actuator", ["acceleration", "force"])
def test_the_two_axis_hoist_model_is_its_axes_model(actuator):
    """Each trolley axis of the two-axis hoisting crane, linearized, is the one-axis crane's
    (the axes decouple about the hanging payload); checked against finite differences of
    its own equations (a force-driven girder axis with girder and trolley moved)."""
    env = gym.make("CraneGym/HoistCrane-v0", axes=2, actuator=actuator)
    plant, drives = env.unwrapped.plant, env.unwrapped.drives
    A, B = plant.linearize(drives)
    rest = np.zeros(10)
    rest[8] = plant.params.rope_length
    eps = 1e-6

    def f(state, command):
        return plant.derivative_driven(state[None], command[None], drives)[0]

    zero = np.zeros(3)
    for j in range(10):
        dx = np.zeros(10)
        dx[j] = eps
        np.testing.assert_allclose(A[:, j], (f(rest + dx, zero) - f(rest - dx, zero)) / (2 * eps), atol=1e-6)
    for j in range(3):
        du = np.zeros(3)
        du[j] = eps
        np.testing.assert_allclose(B[:, j], (f(rest, du) - f(rest, -du)) / (2 * eps), atol=1e-6)
