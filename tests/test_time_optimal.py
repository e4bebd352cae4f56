"""The minimum-time swing-free move: bounds from physics, minimality, and the nonlinear plant."""

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import baselines
import crane_gym
from baselines.input_shaping import zv
from baselines.profiles import trapezoid
from baselines.time_optimal import _solve, time_optimal_bound, time_optimal_commands, time_optimal_plan
from crane_gym.models import make_params

ENV_ID = "CraneGym/Crane1D-v0"
P = make_params("paper000")


@pytest.mark.parametrize("dt", [0.05, 0.15])
@pytest.mark.parametrize("distance", [0.5, 1.8, 2.2])
def test_bound_between_the_rigid_body_and_the_zv_trapezoid(distance, dt):
    bound = time_optimal_bound(P, distance, dt)
    rigid = trapezoid(distance, P.max_speed, P.max_accel).duration
    shaped = trapezoid(distance, P.max_speed, P.max_accel).shaped(*zv(P.omega)).duration
    assert rigid <= bound <= shaped + dt
    # One step less is infeasible: the bisection found the least number of steps.
    n = round(bound / dt)
    assert _solve(P, distance, dt, n - 1) is None
    assert _solve(P, distance, dt, n) is not None


def test_pinned_bounds_on_the_paper000_rig():
    # Measured values, at the 150 ms period and at the default 50 ms.
    assert time_optimal_bound(P, 1.8, 0.15) == pytest.approx(7.35)
    assert time_optimal_bound(P, 2.2, 0.15) == pytest.approx(8.10)
    assert time_optimal_bound(P, 1.8, 0.05) == pytest.approx(7.35)
    assert time_optimal_bound(P, -2.2, 0.05) == pytest.approx(8.10)


def test_plan_respects_limits_and_ends_at_rest_on_the_nonlinear_pendulum():
    plan = time_optimal_plan(P, 1.8, 0.05)
    assert np.all(np.abs(plan.values) <= P.max_accel + 1e-9)
    v = np.cumsum(plan.values) * 0.05
    assert np.all(np.abs(v) <= P.max_speed + 1e-9)
    assert plan.position(plan.duration) == pytest.approx(1.8, abs=1e-9)
    assert plan.velocity(plan.duration) == pytest.approx(0.0, abs=1e-9)
    # Independent check: the full nonlinear pendulum (l th'' + g sin th = a cos th),
    # integrated by solve_ivp with the planned acceleration, is left nearly at rest.
    g, l = P.gravity, P.rope_length

    def rhs(t, y):
        a = float(plan.at(np.array([t]))[0])
        return [y[1], (a * math.cos(y[0]) - g * math.sin(y[0])) / l]

    sol = solve_ivp(rhs, (0, plan.duration), [0.0, 0.0], rtol=1e-10, atol=1e-12, max_step=0.01)
    th, thd = sol.y[:, -1]
    amplitude = math.degrees(math.hypot(th, thd / P.omega))
    assert amplitude < 0.02


@pytest.mark.parametrize("actuator", ["acceleration", "velocity", "force"])
def test_policy_on_the_nonlinear_plant(actuator):
    env = gym.make(ENV_ID, actuator=actuator, dt=0.15)
    policy = baselines.make("time_optimal", env)
    result = crane_gym.evaluate(policy, env, n_episodes=2, options=[{"distance": 1.8}, {"distance": -2.2}])
    for ep, traj, distance in zip(result.episodes, result.trajectories, (1.8, -2.2)):
        bound = time_optimal_bound(P, distance, 0.15)
        commands, states = time_optimal_commands(env.unwrapped.drives[0], P, distance, 0.15)
        np.testing.assert_allclose(states[-1], [distance, 0, 0, 0], atol=1e-7)
        assert ep["success"]
        assert ep["position_error"] < 0.01
        assert ep["residual_swing"] < 0.02
        assert np.max(np.abs(traj["trolley_x_dot"])) <= P.max_speed * 1.001
        # Settled when the move ends: at the bound on the acceleration and force drives; the
        # velocity servo, whose acceleration decays within each period, needs a few more.
        assert ep["transport_time"] == pytest.approx(len(commands) * 0.15)
        if actuator == "velocity":
            assert bound < ep["transport_time"] <= bound + 4 * 0.15
        else:
            assert ep["transport_time"] == pytest.approx(bound)


def test_faster_than_zvd_and_zv():
    env = gym.make(ENV_ID)
    opts = {"distance": 1.8}
    t = {
        name: crane_gym.evaluate(baselines.make(name, env), env, n_episodes=1, options=opts).episodes[0][
            "transport_time"
        ]
        for name in ("time_optimal", "zv", "zvd")
    }
    assert t["time_optimal"] < t["zv"] < t["zvd"]


def test_bad_input():
    with pytest.raises(ValueError, match="distance must be a finite number"):
        time_optimal_bound(P, math.nan, 0.05)
    with pytest.raises(ValueError, match="dt must be a number in"):
        time_optimal_bound(P, 1.0, 0.0)
    with pytest.raises(ValueError, match="params must be a CraneParams"):
        time_optimal_bound({"rope_length": 1.0}, 1.0, 0.05)
    assert time_optimal_bound(P, 0.0, 0.05) == 0.0
