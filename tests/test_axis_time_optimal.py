"""Minimum-time planning on the 2D crane and while hoisting: against the per-axis 1D bounds,
the nonlinear hoist plant's own derivatives, and the other controllers on the same tasks."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import baselines
import crane_gym
from baselines.time_optimal import (
    HOISTING_SUBSTEPS,
    _solve_sequence,
    hoist_profile,
    hoist_states_within,
    hoist_time_optimal_bound,
    hoisting_model,
    hoisting_plan,
    time_optimal_bound,
    time_optimal_commands,
)
from crane_gym.models.hoisting import HoistPlant, state_derivative
from crane_lab.benchmark import PolicySpec, run_episode, task_bounds, task_set

DT = 0.05
SPEC = PolicySpec("time_optimal", "baseline", ("baseline", "time_optimal"))


def test_crane2d_every_task_at_its_bound_and_swing_free_on_the_nonlinear_plant():
    env_id = "CraneGym/Crane2D-v0"
    tasks = task_set(env_id)
    for task, bound in zip(tasks, task_bounds(env_id, {}, tasks)):
        ep = run_episode(env_id, {}, task, SPEC)["episode"]
        assert ep["success"], task.name
        assert ep["transport_time"] <= 1.01 * bound + DT, task.name
        assert ep["residual_swing"] <= 0.1, task.name


def test_crane2d_axis_plans_are_the_1d_plans():
    """Each axis plays the 1D crane's minimum-time move with that axis's limits, and the
    move's time is the slower axis's 1D bound."""
    env = gym.make("CraneGym/Crane2D-v0")
    policy = baselines.make("time_optimal", env)
    p = env.unwrapped.nominal_params
    axes, _ = policy.plan((1.2, -0.8))
    for (commands, states), d in zip(axes, (1.2, -0.8)):
        want_u, want_s = time_optimal_commands(policy.drives[0], p, d, DT)
        np.testing.assert_array_equal(commands, want_u)
        np.testing.assert_array_equal(states, want_s)
    policy.act(np.r_[-1.8, -0.7, np.zeros(7)], True)
    assert policy.duration == pytest.approx(max(time_optimal_bound(p, d, DT) for d in (1.8, 0.7)))
    env.close()


@pytest.mark.parametrize("actuator", ["velocity", "force"])
def test_crane2d_other_drives_settle_near_the_bound(actuator):
    env = gym.make("CraneGym/Crane2D-v0", actuator=actuator)
    result = crane_gym.evaluate(
        baselines.make("time_optimal", env), env, n_episodes=1, options={"target": (1.2, 1.2)}
    )
    ep = result.episodes[0]
    bound = time_optimal_bound(env.unwrapped.params, 1.2, DT)
    assert ep["success"] and ep["residual_swing"] <= 0.1
    assert bound <= ep["transport_time"] <= bound + 4 * DT
    env.close()


def test_hoist_time_optimal_settles_every_task_at_its_bound_never_slower_than_zv_or_lqr():
    env_id = "CraneGym/HoistCrane-v0"
    tasks = task_set(env_id)
    bounds = task_bounds(env_id, {}, tasks)
    assert all(b is not None for b in bounds)
    for task, bound in zip(tasks, bounds):
        ep = run_episode(env_id, {}, task, SPEC)["episode"]
        assert ep["success"] and ep["residual_swing"] <= 0.1, task.name
        assert ep["transport_time"] <= bound + DT, task.name
        for other in ("zv", "lqr"):
            theirs = run_episode(env_id, {}, task, PolicySpec(other, "baseline", ("baseline", other)))[
                "episode"
            ]
            assert ep["transport_time"] <= theirs["transport_time"], (task.name, other)


@pytest.mark.parametrize("kwargs", [{"actuator": "velocity"}, {"axes": 2}])
def test_hoist_time_optimal_on_the_velocity_drive_and_two_axes(kwargs):
    env = gym.make("CraneGym/HoistCrane-v0", **kwargs)
    options = {"initial_length": 2.0, "target_length": 1.2}
    options.update({"target": (1.5, -0.8)} if "axes" in kwargs else {"distance": 1.5})
    result = crane_gym.evaluate(baselines.make("time_optimal", env), env, n_episodes=1, options=options)
    ep = result.episodes[0]
    assert ep["success"] and ep["residual_swing"] <= 0.1
    p = env.unwrapped.nominal_params
    bound = hoist_time_optimal_bound(p, 1.5, 2.0, 1.2, DT)
    assert bound <= ep["transport_time"] <= bound + 4 * DT
    env.close()


def test_hoist_profile_is_the_sampled_trapezoid():
    p = gym.make("CraneGym/HoistCrane-v0").unwrapped.nominal_params
    hoist = HoistPlant(p).make_drives("acceleration")[-1]
    commands, states = hoist_profile(hoist, 2.0, 1.2, DT)
    np.testing.assert_allclose(states[-1], [1.2, 0.0], atol=1e-9)
    assert np.all(np.abs(states[:, 1]) <= p.hoist_max_speed + 1e-9)
    assert np.all(np.abs(commands) <= p.hoist_max_accel + 1e-9)
    # 0.8 m at 0.2 m/s with 0.4 s ramps: 4.4 s, which the 0.05 s grid holds exactly.
    assert len(commands) * DT == pytest.approx(
        0.8 / p.hoist_max_speed + p.hoist_max_speed / p.hoist_max_accel
    )


def test_hoist_bound_without_hoisting_is_the_1d_bound_and_never_below_the_hoist():
    p = gym.make("CraneGym/HoistCrane-v0").unwrapped.nominal_params
    for length in (1.2, 2.3):
        one_d = time_optimal_bound(p.replace(rope_length=length), 1.7, DT)
        assert hoist_time_optimal_bound(p, 1.7, length, length, DT) == pytest.approx(one_d)
    hoist = HoistPlant(p).make_drives("acceleration")[-1]
    assert hoist_time_optimal_bound(p, 0.3, 2.5, 1.0, DT) == pytest.approx(
        len(hoist_profile(hoist, 2.5, 1.0, DT)[0]) * DT
    )


def _nonlinear_period(p, s0, l0, ld0, a_x, a_l):
    """The nonlinear hoist plant over one period from ``[x, x', th, th']`` = ``s0`` at rope
    ``(l0, l'0)`` under held accelerations, by an independent adaptive integrator."""

    def rhs(_t, y):
        return state_derivative(y[None, :], np.array([a_x]), np.array([a_l]), p)[0]

    y0 = np.r_[s0, l0, ld0]
    return solve_ivp(rhs, (0.0, DT), y0, method="DOP853", rtol=1e-12, atol=1e-14).y[:4, -1]


def test_hoisting_model_is_the_nonlinear_plants_finite_difference_along_the_profile():
    """Phi_k and Gamma_k of the time-varying model equal central finite differences of the
    nonlinear hoist plant integrated over period k about the hanging payload on the
    profile, while reeling in and while paying out, on the acceleration and force drives."""
    base = gym.make("CraneGym/HoistCrane-v0").unwrapped.nominal_params.replace(pivot_damping=2.0)
    for l0, lt in ((2.0, 1.2), (1.3, 2.4)):
        plant = HoistPlant(base)
        drives = plant.make_drives("acceleration")
        commands, states = hoist_profile(drives[-1], l0, lt, DT)
        within = hoist_states_within(drives[-1], states, commands, DT, HOISTING_SUBSTEPS)
        model = hoisting_model(plant, drives, 0, within, DT, lt)
        for k in (0, len(commands) // 2, len(commands) - 1):
            (l, ld), a_l = states[k], commands[k]
            eps = 1e-5
            for i in range(4):
                e = np.zeros(4)
                e[i] = eps
                diff = (
                    _nonlinear_period(base, e, l, ld, 0.0, a_l) - _nonlinear_period(base, -e, l, ld, 0.0, a_l)
                ) / (2 * eps)
                np.testing.assert_allclose(model.Phi[k][:, i], diff, rtol=1e-6, atol=1e-7)
            du = 1e-4
            diff = (
                _nonlinear_period(base, np.zeros(4), l, ld, du, a_l)
                - _nonlinear_period(base, np.zeros(4), l, ld, -du, a_l)
            ) / (2 * du)
            np.testing.assert_allclose(model.Gamma[k], diff, rtol=1e-6, atol=1e-9)


def test_hoisting_plan_respects_every_limit_and_ends_at_rest():
    p = gym.make("CraneGym/HoistCrane-v0").unwrapped.nominal_params
    plant = HoistPlant(p)
    drives = plant.make_drives("acceleration")
    plan = hoisting_plan(plant, drives, (1.8,), 2.0, 1.2, DT)
    (u,), (s,) = plan.commands, plan.states
    np.testing.assert_allclose(s[-1], [1.8, 0.0, 0.0, 0.0], atol=1e-9)
    assert np.all(np.abs(u) <= p.max_accel + 1e-9) and np.all(np.abs(s[:, 1]) <= p.max_speed + 1e-9)
    assert plan.duration == pytest.approx(hoist_time_optimal_bound(p, 1.8, 2.0, 1.2, DT))
    # One period fewer is infeasible: that is what makes it the bound.
    within = hoist_states_within(drives[-1], plan.hoist_states, plan.hoist_commands, DT, HOISTING_SUBSTEPS)
    model = hoisting_model(plant, drives, 0, within, DT, 1.2)
    target = np.array([1.8, 0.0, 0.0, 0.0])
    assert _solve_sequence(model, p.max_accel, p.max_speed, p.max_accel, target, len(u) - 1) is None
    with pytest.raises(ValueError, match="initial_length must lie"):
        hoisting_plan(plant, drives, (1.0,), 0.2, 1.2, DT)
