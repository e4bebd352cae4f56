"""The flexible-rope crane (``CraneGym/Crane1DFlexible-v0``) against pendulum physics."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import baselines
import crane_gym
from crane_gym.envs.factories import crane1d_flexible
from crane_gym.models import crane1d
from crane_gym.models.parameters import make_params

ENV_ID = "CraneGym/Crane1DFlexible-v0"
LIGHT = {"hook_mass_ratio": 0.01, "rope_mass_ratio": 0.005}
P = make_params("paper000")
RIGID_PERIOD = 2 * math.pi * math.sqrt(P.rope_length / P.gravity)


def free_swing_period(env: gym.Env, theta0: float = 0.02, seconds: float = 12.0) -> float:
    """Mean period between upward zero crossings of the observed chord angle."""
    obs, _ = env.reset(seed=0, options={"distance": 0.5, "initial_swing": theta0})
    dt = env.unwrapped.dt
    theta = [obs[2]]
    for _ in range(int(seconds / dt)):
        theta.append(env.step(np.zeros(1, dtype=np.float32))[0][2])
    theta = np.array(theta, dtype=float)
    t = dt * np.arange(len(theta))
    k = np.flatnonzero((theta[:-1] < 0) & (theta[1:] >= 0))
    crossings = t[k] - theta[k] * dt / (theta[k + 1] - theta[k])
    return float(np.mean(np.diff(crossings)))


def test_light_hook_first_mode_is_the_rigid_pendulum():
    env = gym.make(ENV_ID, rope=LIGHT)
    modes = env.unwrapped.mode_frequencies
    first = 2 * math.pi / modes[0]
    assert first == pytest.approx(RIGID_PERIOD, rel=0.02)
    assert first == pytest.approx(RIGID_PERIOD, rel=0.002)  # in fact within 0.2 %
    assert modes[1] > 10 * modes[0]  # the hook's mode is far faster
    # Measured, not linearized: the free swing of the simulated chain.
    assert free_swing_period(env) == pytest.approx(RIGID_PERIOD, rel=0.02)


def test_double_pendulum_modes_match_the_closed_form():
    """One rod (nearly massless) with a hook, a sling and the payload is the textbook
    double pendulum: m1 l1 l2 w^4 - (m1 + m2) g (l1 + l2) w^2 + (m1 + m2) g^2 = 0."""
    rope = {"links": 1, "hook_mass_ratio": 0.5, "rope_mass_ratio": 1e-6, "sling_fraction": 0.4}
    env = gym.make(ENV_ID, rope=rope)
    m2, m1 = P.payload_mass, 0.5 * P.payload_mass
    l2, l1, g = 0.4 * P.rope_length, 0.6 * P.rope_length, P.gravity
    a, b, c = m1 * l1 * l2, -(m1 + m2) * g * (l1 + l2), (m1 + m2) * g**2
    expected = np.sqrt(np.sort(np.roots([a, b, c])))
    np.testing.assert_allclose(env.unwrapped.mode_frequencies, expected, rtol=1e-4)


def test_a_heavy_hook_moves_the_first_mode_away_from_the_rigid_period():
    env = gym.make(ENV_ID, rope={"hook_mass_ratio": 1.0, "sling_fraction": 0.5})
    assert 2 * math.pi / env.unwrapped.mode_frequencies[0] < 0.95 * RIGID_PERIOD


def test_swing_energy_is_conserved_and_the_amplitude_is_the_rigid_one_in_the_limit():
    core = crane1d_flexible(1, substeps=1, rope={"hook_mass_ratio": 1e-6, "rope_mass_ratio": 1e-6})
    core.reset_one(
        0, np.random.default_rng(0), {"distance": 1.0, "initial_swing": 0.3, "initial_swing_rate": 0.2}
    )
    rigid = crane1d.swing_amplitude(0.3, 0.2, P.rope_length, P.gravity)
    assert core.swing_amplitude()[0] == pytest.approx(rigid, rel=1e-5)
    core = crane1d_flexible(1)  # the default hook, sling and rope
    core.reset_one(
        0, np.random.default_rng(0), {"distance": 1.0, "initial_swing": 0.3, "initial_swing_rate": 0.2}
    )
    start = core.plant.measure(core.state)[0, 4]
    for _ in range(400):  # 20 s, the trolley held
        core.step(np.zeros((1, 1)))
    assert core.plant.measure(core.state)[0, 4] == pytest.approx(start, rel=1e-6)


def test_light_hook_plant_is_the_rigid_crane():
    """Under the same controller the light-hook plant's chord angle is the rigid crane's."""
    angles = []
    for env_id, kwargs in (("CraneGym/Crane1D-v0", {}), (ENV_ID, {"rope": LIGHT})):
        env = gym.make(env_id, **kwargs)
        policy = baselines.make("zv", env)
        obs, _ = env.reset(seed=0, options={"distance": 1.8})
        theta = [obs[2]]
        for _ in range(170):  # 8.5 s, up to just before the rigid crane settles
            obs = env.step(policy.predict(obs)[0])[0]
            theta.append(obs[2])
        angles.append(np.array(theta, dtype=float))
    assert np.degrees(np.max(np.abs(angles[0]))) > 1.0
    assert np.degrees(np.sqrt(np.mean((angles[0] - angles[1]) ** 2))) < 0.01


def test_the_flexible_plant_is_not_the_rigid_one_for_a_rigid_design():
    """ZV, designed on the rigid pendulum, leaves the light-hook plant as it leaves the
    rigid crane, and a heavy hook block on a long sling swinging beyond the settling band."""
    residual = {}
    for name, env_id, kwargs in (
        ("rigid", "CraneGym/Crane1D-v0", {}),
        ("light", ENV_ID, {"rope": LIGHT}),
        ("heavy", ENV_ID, {"rope": {"hook_mass_ratio": 0.5, "sling_fraction": 0.4}}),
    ):
        env = gym.make(env_id, **kwargs)
        ev = crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=1, options={"distance": 1.8})
        residual[name] = ev.episodes[0]["residual_swing"]  # deg
    assert residual["light"] == pytest.approx(residual["rigid"], rel=0.05)
    assert residual["heavy"] > 0.5 > 4 * residual["light"]


def test_checkers_determinism_and_vector_env():
    env = gym.make(ENV_ID)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped)
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=3)
        trace = [obs]
        for k in range(30):
            trace.append(env.step(np.array([math.sin(0.3 * k)], dtype=np.float32))[0])
        runs.append(np.array(trace))
    np.testing.assert_array_equal(runs[0], runs[1])
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    obs_v, _ = vec.reset(seed=3)
    np.testing.assert_array_equal(obs_v[0], runs[0][0])
    for k in range(30):
        obs_v, *_ = vec.step(np.full((2, 1), math.sin(0.3 * k), dtype=np.float32))
    np.testing.assert_array_equal(obs_v[0], runs[0][-1])


def test_state_dict_and_frame_show_the_hook():
    env = gym.make(ENV_ID, render_mode="rgb_array", width=160, height=100)
    env.reset(seed=0, options={"distance": 1.0, "initial_swing": 0.1})
    s = env.unwrapped.state_dict()
    hook_depth = (1 - 0.2) * P.rope_length
    assert math.hypot(s["hook_x"] - s["trolley_x"], s["hook_z"]) == pytest.approx(hook_depth)
    assert math.hypot(s["payload_x"] - s["trolley_x"], s["payload_z"]) == pytest.approx(P.rope_length)
    assert s["theta"] == pytest.approx(0.1)
    assert {"rope_node_1_x", "rope_node_3_z", "joint_5"} <= s.keys()
    assert env.render().shape == (100, 160, 3)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"backend": "analytic"}, "MuJoCo only"),
        ({"rope": {"links": 0}}, r"links must be an integer in \[1, 20\]"),
        ({"rope": {"hook_mass_ratio": -1.0}}, "hook_mass_ratio must be a finite number >= 0"),
        ({"rope": {"sling_fraction": 1.0}}, r"sling_fraction must be a finite number in \(0, 1\)"),
        ({"rope": {"stiffness": 1.0}}, r"unknown rope setting\(s\) \['stiffness'\]"),
    ],
)
def test_bad_settings(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(ENV_ID, **kwargs)
