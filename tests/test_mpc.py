"""The minimum-time MPC (``baselines.mpc``) against theory: its QP core against the
finite-horizon LQR's Riccati recursion, its limits on the plant, its fallback, and its
transfer times against the time-optimal bound."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import baselines
import crane_gym
from baselines.mpc import Form, MPCController, solve_horizon
from baselines.time_optimal import discrete_crane
from crane_gym.models import CraneParams

TIGHT = {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iter": 200000, "polishing": True}


def _riccati_first_gain(Phi, Gamma, Q, R, P, N):
    """The first-period gain of the finite-horizon LQR (backward Riccati recursion)."""
    K = None
    for _ in range(N):
        K = (Gamma @ P @ Phi) / (R + Gamma @ P @ Gamma)
        P = Q + Phi.T @ P @ Phi - np.outer(Phi.T @ P @ Gamma, K)
    return K


@pytest.mark.parametrize("N", [1, 5, 40])
def test_unconstrained_first_move_is_the_finite_horizon_lqr(N):
    p = CraneParams()
    Phi, Gamma = discrete_crane(p, 0.05)
    Gamma = Gamma[:, 0]
    Q, R, P = np.diag([400.0, 10.0, 100.0, 10.0]), 2.0, np.diag([900.0, 50.0, 300.0, 20.0])
    K = _riccati_first_gain(Phi, Gamma, Q, R, P, N)
    s0 = np.array([-0.3, 0.05, 0.01, -0.02])
    # No constraint, and limits far away (inactive): the same first move.
    for forms, speed in (((), math.inf), ((Form(np.zeros(4), np.array(1.0), -50.0, 50.0, 100.0),), 10.0)):
        sol = solve_horizon(
            Phi, Gamma, s0, N, Q, R, terminal_cost=P, forms=forms, speed_limit=speed, settings=TIGHT
        )
        assert sol.ok
        assert sol.inputs[0] == pytest.approx(-K @ s0, abs=1e-6)


def test_bad_options_name_the_value():
    env = gym.make("CraneGym/Crane1D-v0")
    with pytest.raises(ValueError, match="force_margin.*1.5"):
        MPCController(env, force_margin=1.5)
    with pytest.raises(ValueError, match="handover.*-1"):
        MPCController(env, handover=-1)
    with pytest.raises(ValueError, match="horizon_margin.*-3"):
        MPCController(env, horizon_margin=-3)
    with pytest.raises(ValueError, match="hoist_gain.*0"):
        MPCController(env, hoist_gain=0.0)
    with pytest.raises(ValueError, match="progress.*nan"):
        MPCController(env, progress=float("nan"))
    with pytest.raises(ValueError, match="horizon N"):
        solve_horizon(np.eye(4), np.ones(4), np.zeros(4), 0, np.eye(4), 1.0)
    with pytest.raises(ValueError, match="input weight R"):
        solve_horizon(np.eye(4), np.ones(4), np.zeros(4), 3, np.eye(4), -1.0)
    env.close()


def test_infeasible_solve_falls_back_and_counts():
    """Terminal rest made unreachable on purpose (no command at all allowed): the controller
    takes the named safe action and counts it, never raises."""
    env = gym.make("CraneGym/Crane1D-v0")
    policy = baselines.make("mpc", env)
    axis = policy._axes[0]
    # A command box with its lower end above its upper: no move satisfies it.
    axis.forms = lambda t, N, previous: (Form(np.zeros(4), np.array(1.0), 0.5, -0.5),)
    obs, _ = env.reset(seed=0, options={"distance": 1.0})
    action, _ = policy.predict(obs, episode_start=np.ones(1, dtype=bool))
    assert np.all(np.isfinite(action))
    info = policy.episode_info()
    assert info["fallbacks"] >= 1 and info["solves"] >= 1
    env.close()


def test_episode_info_reaches_through_the_wrappers():
    env = gym.make("CraneGym/Crane1DRobust-v0")
    policy = baselines.make("mpc", env)
    assert type(policy).__name__ == "KalmanPredictor"
    crane_gym.evaluate(policy, env, n_episodes=1, seed=3)
    info = policy.episode_info()
    assert set(info) >= {"fallbacks", "solves"} and info["solves"] > 0
    env.close()


@pytest.mark.parametrize("env_id", ["CraneGym/Crane1D-v0", "CraneGym/Crane2D-v0"])
def test_nominal_benchmark_tasks_within_5_percent_of_the_bound(env_id):
    """Every nominal benchmark task (the benchmark's own task set and bound) arrives
    within 1.05x of the time-optimal bound, settled, its residual swing <= 0.2 deg."""
    from crane_lab.benchmark import SEED, _make_env, task_bounds, task_set

    tasks = task_set(env_id)
    for task, bound in zip(tasks, task_bounds(env_id, {}, tasks)):
        env = _make_env(env_id, {}, task)
        result = crane_gym.evaluate(
            baselines.make("mpc", env),
            env,
            n_episodes=1,
            seed=SEED if task.seed is None else task.seed,
            options=task.options or None,
        )
        episode = result.episodes[0]
        assert episode["success"], task
        assert episode["transport_time"] <= 1.05 * bound + 1e-9, (task, episode["transport_time"], bound)
        assert episode["residual_swing"] <= 0.2, task
        env.close()


def test_regulator_with_integral_action_is_the_augmented_lqr():
    """With ``integral_time`` the gain is the DARE's (scipy) on the model augmented by the
    position error's running sum, and under a constant push on the payload the closed
    loop comes to rest at the target, where the plain LQR holds an offset."""
    from scipy.linalg import solve_discrete_are
    from scipy.signal import cont2discrete

    from baselines.mpc import regulator_gain
    from crane_gym.models.crane1d import Crane1DPlant
    from crane_gym.models.drives import AccelerationDrive

    p, dt, Ti = CraneParams(rope_length=2.0), 0.05, 2.0
    drive = AccelerationDrive(p.max_accel, p.max_speed)
    A, B = Crane1DPlant(p).linearize((drive,))
    Phi, Gam, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), dt, method="zoh")
    Pa = np.block([[np.ones((1, 1)), dt * np.eye(1, 4)], [np.zeros((4, 1)), Phi]])
    Ga = np.vstack([np.zeros((1, 1)), Gam])
    th = math.radians(1.0)
    Qa = np.diag([1 / (0.05 * Ti) ** 2, 1 / 0.05**2, 1 / p.max_speed**2, 1 / th**2, 1 / (p.omega * th) ** 2])
    Ra = np.array([[1.0 / drive.scale**2]])
    X = solve_discrete_are(Pa, Ga, Qa, Ra)
    expected = np.linalg.solve(Ra + Ga.T @ X @ Ga, Ga.T @ X @ Pa)[0]
    K = regulator_gain(drive, p, dt, integral_time=Ti)
    assert K == pytest.approx(expected, rel=1e-8, abs=1e-8)
    # A constant push on the swing (a wind of 0.02 rad/s^2 on theta'').
    push = np.array([0.0, 0.0, 0.5 * dt**2, dt]) * 0.02
    ends = {}
    for name, gain in (("integral", K), ("plain", regulator_gain(drive, p, dt))):
        s, z = np.zeros(4), 0.0
        for _ in range(4000):
            w = -(gain[1:] @ s + gain[0] * z) if len(gain) == 5 else -(gain @ s)
            z += dt * s[0]
            s = Phi @ s + Gam[:, 0] * w + push
        ends[name] = s
    assert abs(ends["integral"][0]) <= 1e-6
    assert abs(ends["plain"][0]) >= 1e-3


@pytest.mark.parametrize("actuator", ["velocity", "force"])
def test_limits_hold_on_the_plant(actuator):
    """With the limits active (a long move at the speed limit), the plant never exceeds the
    speed limit and the action stays in its box; on the force drive, which has no speed
    limit of its own, within the sampling's slack."""
    env = gym.make("CraneGym/Crane1D-v0", actuator=actuator)
    result = crane_gym.evaluate(baselines.make("mpc", env), env, n_episodes=1, options={"distance": 2.0})
    traj = result.trajectories[0]
    vmax = env.unwrapped.params.max_speed
    assert result.episodes[0]["success"]
    assert np.max(np.abs(traj["trolley_speed"])) <= vmax * 1.01
    assert np.max(np.abs(traj["action"])) <= 1.0
    env.close()


def test_rate_limit_holds_under_the_robust_conditions():
    env = gym.make("CraneGym/Crane1DRobust-v0")
    policy = baselines.make("mpc", env)
    result = crane_gym.evaluate(policy, env, n_episodes=1, seed=2)
    actions = np.asarray(result.trajectories[0]["action"]).ravel()
    rate = env.unwrapped.conditions.drive.rate_limit * env.unwrapped.dt
    assert result.episodes[0]["success"]
    assert np.max(np.abs(np.diff(actions))) <= rate + 1e-6
    env.close()


def test_regulator_gain_is_the_discrete_lqr():
    """Without integral action the regulator is :func:`baselines.lqr.lqr_gain`'s gain."""
    from baselines.lqr import lqr_gain
    from baselines.mpc import regulator_gain
    from crane_gym.models.drives import AccelerationDrive, ServoDrive

    for length in (0.5, 1.628, 3.0):
        p = CraneParams(rope_length=length)
        for drive in (
            AccelerationDrive(p.max_accel, p.max_speed),
            ServoDrive(p.max_speed, p.servo_time_constant),
        ):
            expected = lqr_gain(drive, p, 0.05)[0][0]
            assert regulator_gain(drive, p, 0.05) == pytest.approx(expected, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("CraneGym/Crane1D-v0", {"actuator": "velocity"}),
        ("CraneGym/Crane1D-v0", {"actuator": "force"}),
        ("CraneGym/Crane1DFlexible-v0", {}),
        ("CraneGym/HoistCrane-v0", {"axes": 2}),
    ],
)
def test_settles_every_crane_and_drive(env_id, kwargs):
    """Every crane and drive the issue lists, the flexible rope designed on the rigid
    model: seeded episodes settled, the fallbacks counted in the episode's metrics."""
    env = gym.make(env_id, **kwargs)
    result = crane_gym.evaluate(baselines.make("mpc", env), env, n_episodes=2, seed=1)
    for episode in result.episodes:
        assert episode["success"], episode
        assert episode["fallbacks"] >= 0 and episode["solves"] > 0
    env.close()
