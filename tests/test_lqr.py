"""Saturated discrete LQR: the Riccati solution, its continuous limit, and the closed loop on
the nonlinear crane for every actuator."""

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

import baselines
import crane_gym
from baselines.lqr import lqr_gain
from crane_gym.models import make_params, trolley_drive
from crane_gym.models.crane1d import Crane1DPlant

ENV_ID = "CraneGym/Crane1D-v0"
ACTUATORS = ["acceleration", "velocity", "force"]
P = make_params("paper000")


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_gain_solves_the_discrete_riccati_equation_and_is_stable(actuator):
    Q = np.diag([1.0, 2.0, 3.0, 0.5])
    K, Phi, Gamma = lqr_gain(trolley_drive(actuator, P), P, 0.05, Q, 0.7)
    # The optimal cost P_ of u = -K x satisfies the Lyapunov equation of the closed loop and
    # no perturbation of K lowers it.
    closed = Phi - Gamma @ K
    assert np.max(np.abs(np.linalg.eigvals(closed))) < 1.0

    def cost(gain):
        c = Phi - Gamma @ gain
        weight = Q + gain.T * 0.7 @ gain
        from scipy.linalg import solve_discrete_lyapunov

        return np.trace(solve_discrete_lyapunov(c.T, weight))

    best = cost(K)
    rng = np.random.default_rng(0)
    for _ in range(10):
        assert cost(K + 1e-3 * np.abs(K).max() * rng.standard_normal(K.shape)) > best


def test_continuous_limit_is_the_continuous_lqr():
    # Sampled LQR with Q dt and R dt tends to the continuous LQR as dt -> 0.
    act = trolley_drive("acceleration", P)
    A, B = Crane1DPlant(P).linearize((act,))
    Q, R = np.diag([4.0, 1.0, 10.0, 0.1]), 0.5
    X = solve_continuous_are(A, B, Q, np.array([[R]]))
    Kc = B.T @ X / R
    dt = 1e-3
    Kd, *_ = lqr_gain(act, P, dt, Q * dt, R * dt)
    np.testing.assert_allclose(Kd, Kc, rtol=5e-3)


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_transfers_and_damping_on_the_nonlinear_crane(actuator):
    env = gym.make(ENV_ID, actuator=actuator, dt=0.15)
    options = [{"distance": 1.8}, {"distance": -2.2}, {"distance": 0.0, "initial_swing": math.radians(10)}]
    result = crane_gym.evaluate(baselines.make("lqr", env), env, n_episodes=3, options=options)
    for ep, traj in zip(result.episodes, result.trajectories):
        assert ep["success"]
        assert ep["residual_swing"] < 0.5
        assert ep["position_error"] < 0.01
        # The governor keeps the cruise at the speed limit.
        assert np.max(np.abs(traj["trolley_x_dot"])) < 1.1 * P.max_speed
    t18, t22, t_damp = (ep["transport_time"] for ep in result.episodes)
    assert 8.0 < t18 < 11.0 and t18 < t22 < 12.5
    assert t_damp < 7.0


@pytest.mark.parametrize("change", [{"rope_length": 1.628 * 1.2}, {"rope_length": 1.628 * 0.8}])
def test_robust_to_rope_length_error(change):
    env = gym.make(ENV_ID, actuator="force", params=change)
    policy = baselines.make("lqr", env, nominal={"rope_length": 1.628})
    result = crane_gym.evaluate(policy, env, n_episodes=1, options={"distance": 1.8})
    assert result.episodes[0]["success"]


def test_bad_input():
    env = gym.make(ENV_ID)
    with pytest.raises(ValueError, match="Q must be"):
        baselines.make("lqr", env, Q=np.eye(3))
    with pytest.raises(ValueError, match="R must be"):
        baselines.make("lqr", env, R=-1.0)
