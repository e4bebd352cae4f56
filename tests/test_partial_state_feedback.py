"""Paper 002's partial state feedback: Bass-Gura against scipy, the design models against
the paper's equations, and the controller on the torque-driven gantry."""

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.signal import place_poles

import baselines
from baselines.partial_state_feedback import PartialStateFeedback, bass_gura, damped_poles
from crane_gym.models.gantry import PAPER002

ID2 = "CraneGym/Crane2D-v0"
TASK = {"distance_range": (1.0, 10.0), "max_distance": 12.0, "time_limit": 40.0}


def test_bass_gura_equals_scipy_place_poles():
    rng = np.random.default_rng(0)
    for n in (2, 3, 4):
        for _ in range(5):
            A = rng.normal(size=(n, n))
            b = rng.normal(size=(n, 1))
            poles = -rng.uniform(0.5, 3.0, n)
            k = bass_gura(A, b, poles)
            want = place_poles(A, b, poles).gain_matrix.ravel()
            np.testing.assert_allclose(k, want, rtol=1e-7, atol=1e-9)
    with pytest.raises(ValueError, match="not controllable"):
        bass_gura(np.diag([1.0, 2.0]), [1.0, 0.0], [-1.0, -2.0])


def test_the_cranes_designs_place_the_poles():
    env = gym.make(ID2, preset="paper002", dt=0.1, task=TASK)
    pol = PartialStateFeedback(env)
    accel = (0.105, 0.105)
    A_a, B_a, _ = pol.accel_design(accel)
    q, k = pol.choose_ratio(accel)
    want = damped_poles(A_a, pol.zeta_accel)
    got = np.linalg.eigvals(A_a - np.outer(B_a @ q, k))
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(want), rtol=1e-6)
    # scipy agrees on the crane's single-input system too.
    want_k = place_poles(A_a, (B_a @ q)[:, None], want).gain_matrix.ravel()
    np.testing.assert_allclose(k, want_k, rtol=1e-6)
    # Eq. 15 (constant speed): A_0 = [[0, 1], [-g_l/(m_t - d1), 0]], b_0 = -1/(m_t - d1) per
    # unit u1 = T1 r1/(l J1); alpha = -theta in the x-z plane flips b_0's sign.
    p = PAPER002
    (A0, b0), (A0y, b0y) = pol.cruise_models
    g_l = p.gravity / p.rope_length
    np.testing.assert_allclose(A0, [[0, 1], [-g_l / (p.m_t - p.d1), 0]], rtol=1e-12)
    u_per_torque = p.drum_radius_x / (p.rope_length * p.mass_x * p.drum_radius_x**2)
    np.testing.assert_allclose(b0, [0, u_per_torque / (p.m_t - p.d1)], rtol=1e-12)
    np.testing.assert_allclose(A0y[1, 0], -g_l / (p.m_t - p.d2), rtol=1e-12)
    for (A, b), kc in zip(pol.cruise_models, pol.cruise_gains):
        np.testing.assert_allclose(
            np.sort_complex(np.linalg.eigvals(A - np.outer(b, kc))),
            np.sort_complex(damped_poles(A, pol.zeta_cruise)),
            rtol=1e-9,
        )


def test_needs_the_torque_gantry_and_checks_options():
    with pytest.raises(ValueError, match="paper002"):
        baselines.make("partial_state_feedback", gym.make(ID2))
    env = gym.make(ID2, preset="paper002", task=TASK)
    with pytest.raises(ValueError, match="accel_time"):
        baselines.make("partial_state_feedback", env, accel_time=-1.0)
    with pytest.raises(ValueError, match="zeta"):
        damped_poles(np.eye(2), 1.5)


def test_feedback_damps_the_swing_that_the_open_loop_move_leaves():
    env = gym.make(ID2, preset="paper002", dt=0.1, task=TASK)
    result = {}
    for feedback in (False, True):
        pol = baselines.make(
            "partial_state_feedback", env, feedback=feedback, nominal={"payload_mass": 8000.0}
        )
        obs, _ = env.reset(seed=0, options={"target": (7.875, 7.875)})
        theta = []
        for _ in range(300):
            action, _ = pol.predict(obs, episode_start=np.array([not theta]))
            obs, *_ = env.step(action)
            theta.append(env.unwrapped.state_dict()["theta"])
        result[feedback] = np.degrees(theta)
    # Open loop the payload keeps swinging after the move; the feedback brings it to rest.
    assert result[False][200:].max() > 0.5
    assert result[True][250:].max() < 0.05
    assert result[True].max() < result[False].max()
    assert math.isfinite(result[True].sum())


def test_scored_by_the_one_evaluation():
    from crane_gym import evaluate

    env = gym.make(ID2, preset="paper002", dt=0.1, task={**TASK, "time_limit": 25.0})
    policy = baselines.make("partial_state_feedback", env)
    result = evaluate(policy, env, n_episodes=1, options={"target": (7.875, 7.875)})
    ep = result.episodes[0]
    # The metric is in degrees; the default design is the reproduction's case B.
    assert ep["max_swing"] == pytest.approx(1.422, abs=0.01)
    # Positions are not fed back: the carts end about a metre past the target.
    assert 0.5 < ep["position_error"] < 2.0
