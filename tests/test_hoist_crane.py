"""HoistCrane: the 1D crane with a hoist, checked against physics and against Crane1D."""

import math

import gymnasium as gym
import numpy as np
import pytest
from env_checks import assert_checkers_pass, assert_vector_env_equals_single_envs
from scipy.integrate import solve_ivp

from crane_gym.envs.factories import hoist_crane
from crane_gym.models import crane2d, hoisting

ID, ID1 = "CraneGym/HoistCrane-v0", "CraneGym/Crane1D-v0"
G = 9.81


@pytest.mark.parametrize("actuator", ["acceleration", "velocity"])
def test_checkers_pass_without_warnings(actuator):
    assert_checkers_pass(gym.make(ID, actuator=actuator))


@pytest.mark.parametrize("actuator", ["acceleration", "velocity"])
def test_hoist_held_equals_the_1d_crane(actuator):
    """With the hoist never commanded, the rope keeps its length and the crane is Crane1D."""
    hoist = gym.make(ID, actuator=actuator, substeps=5)
    crane = gym.make(ID1, actuator=actuator, substeps=5)
    hoist.reset(seed=0, options={"distance": 1.8, "initial_length": 1.628, "target_length": 1.628})
    crane.reset(seed=0, options={"distance": 1.8})
    rng = np.random.default_rng(1)
    for _ in range(400):
        u = rng.uniform(-1, 1)
        hoist.step(np.array([u, 0.0], np.float32))
        crane.step(np.array([u], np.float32))
        a, b = hoist.unwrapped.state_dict(), crane.unwrapped.state_dict()
        for key in ("trolley_x", "trolley_x_dot", "theta", "theta_dot", "payload_x", "payload_z"):
            assert a[key] == pytest.approx(b[key], abs=1e-9)
        assert a["rope_length"] == 1.628 and a["rope_length_dot"] == 0.0


def _run(env, actions):
    """Step ``env`` under ``actions``; return the states before each step and the held
    accelerations (exact for the acceleration drive: the speed change over the period)."""
    core = env.unwrapped.core
    states, accels = [core.state[0].copy()], []
    for u in actions:
        before = core.state[0].copy()
        env.step(np.asarray(u, np.float32))
        after = core.state[0]
        accels.append(
            (
                (after[hoisting.X_DOT] - before[hoisting.X_DOT]) / core.dt,
                (after[hoisting.L_DOT] - before[hoisting.L_DOT]) / core.dt,
            )
        )
        states.append(after.copy())
    return np.array(states), np.array(accels)


def test_payload_energy_changes_by_the_rope_tension_work():
    """Lift, traverse and lower with random commands: the payload's energy change equals the
    work of the rope tension ``T = m (g cos th + x'' sin th + l th'^2 - l'')`` along the
    payload's velocity, integrated alongside the motion."""
    env = gym.make(ID)
    env.reset(seed=0, options={"distance": 2.0, "initial_length": 2.5, "target_length": 1.0})
    p = env.unwrapped.params
    rng = np.random.default_rng(2)
    actions = np.repeat(rng.uniform(-1, 1, (40, 2)), 10, axis=0)
    states, accels = _run(env, actions)
    assert np.ptp(states[:, hoisting.L]) > 0.5  # the rope really changed length

    def rhs(_, z, ax, al):
        s = z[:6]
        ds = hoisting.state_derivative(s, ax, al, p)
        tension = hoisting.rope_tension(s, ax, al, p)
        power = tension * (s[hoisting.X_DOT] * math.sin(s[hoisting.THETA]) - s[hoisting.L_DOT])
        return np.append(ds, power)

    z = np.append(states[0], 0.0)
    e0 = hoisting.payload_energy(states[0], p)
    scale = p.payload_mass * G * 2.5
    for k, (ax, al) in enumerate(accels):
        z = solve_ivp(
            rhs, (0, env.unwrapped.dt), z, args=(ax, al), method="DOP853", rtol=1e-12, atol=1e-12
        ).y[:, -1]
        # The env's RK4 follows the tight integration...
        np.testing.assert_allclose(states[k + 1], z[:6], atol=1e-7)
        # ...and the energy balance holds along it.
        assert hoisting.payload_energy(z[:6], p) - e0 == pytest.approx(z[6], abs=1e-9 * scale)


def test_agrees_with_a_cartesian_reference_of_a_particle_on_a_shortening_rope():
    """Independent of the angle equation: the payload as a 2D particle held at distance
    ``l(t)`` from the pivot by a rope force along the rope (an index-1 DAE, the tension
    solved from the second derivative of the constraint), pivot and rope length following
    the env's own held accelerations. Agreement within 1e-4 rad over 30 s."""
    env = gym.make(ID)
    env.reset(seed=0, options={"distance": 2.0, "initial_length": 2.2, "target_length": 1.0})
    rng = np.random.default_rng(5)
    actions = np.repeat(rng.uniform(-1, 1, (60, 2)), 10, axis=0)
    states, accels = _run(env, actions)

    def rhs(_, z, ax, al):
        p, v = z[0:2], z[2:4]
        x, xd, l, ld = z[4:8]
        d, dv = p - np.array([x, 0.0]), v - np.array([xd, 0.0])
        g = np.array([0.0, -G])
        # |d|^2 = l^2  =>  d.(a - a_pivot) + |dv|^2 = l l'' + l'^2, with a = g - lam d.
        lam = (np.dot(dv, dv) + np.dot(d, g - np.array([ax, 0.0])) - l * al - ld**2) / np.dot(d, d)
        return np.concatenate((v, g - lam * d, [xd, ax, ld, al]))

    s0 = states[0]
    z = np.array([0.0, -s0[hoisting.L], 0.0, 0.0, 0.0, 0.0, s0[hoisting.L], 0.0])
    for k, (ax, al) in enumerate(accels):
        z = solve_ivp(
            rhs, (0, env.unwrapped.dt), z, args=(ax, al), method="DOP853", rtol=1e-11, atol=1e-12
        ).y[:, -1]
        d = z[0:2] - np.array([z[4], 0.0])
        theta_ref = math.atan2(-d[0], -d[1])
        assert states[k + 1, hoisting.THETA] == pytest.approx(theta_ref, abs=1e-4)
        assert states[k + 1, hoisting.L] == pytest.approx(np.linalg.norm(d), abs=1e-6)


def test_slow_reeling_in_grows_the_swing_as_the_adiabatic_invariant_says():
    """Reeling in slowly keeps the swing's action ``E / omega`` constant, so the amplitude
    grows as ``l^(-3/4)``: from 2.5 m to 1.0 m, by 2.5^(3/4) = 1.99."""
    env = gym.make(ID, actuator="velocity")
    amp0 = math.radians(2.0)
    env.reset(
        seed=0,
        options={"distance": 0.0, "initial_length": 2.5, "target_length": 1.0, "initial_swing": amp0},
    )
    core = env.unwrapped.core
    speed = -0.05 / env.unwrapped.params.hoist_max_speed  # 5 cm/s: 30 s for 1.5 m
    amps = []
    while core.state[0, hoisting.L] > 1.0 + 1e-3:
        env.step(np.array([0.0, speed], np.float32))
        amps.append(core.swing_amplitude()[0])
    for _ in range(100):  # hold at 1.0 m
        env.step(np.array([0.0, 0.0], np.float32))
        amps.append(core.swing_amplitude()[0])
    ratio = np.mean(amps[-50:]) / amp0
    assert ratio == pytest.approx(2.5**0.75, rel=0.02)


def test_small_angle_period_at_a_fixed_length():
    l = 1.0
    env = gym.make(ID)
    env.reset(
        seed=0, options={"distance": 0.0, "initial_length": l, "target_length": l, "initial_swing": 0.01}
    )
    core = env.unwrapped.core
    th = [core.state[0, hoisting.THETA]]
    for _ in range(400):
        env.step(np.zeros(2, np.float32))
        th.append(core.state[0, hoisting.THETA])
    th = np.array(th)
    t = np.arange(len(th)) * env.unwrapped.dt
    k = np.flatnonzero((th[:-1] > 0) & (th[1:] <= 0))
    crossings = t[k] + th[k] / (th[k] - th[k + 1]) * env.unwrapped.dt
    assert np.mean(np.diff(crossings)) == pytest.approx(2 * math.pi * math.sqrt(l / G), rel=1e-4)


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_hoist_stays_within_its_range_and_speed_limit(direction):
    env = gym.make(ID)
    env.reset(seed=0, options={"distance": 1.0, "initial_length": 1.5, "target_length": 1.5})
    p = env.unwrapped.params
    lengths, speeds = [], []
    for _ in range(400):
        env.step(np.array([0.0, direction], np.float32))
        s = env.unwrapped.state_dict()
        lengths.append(s["rope_length"])
        speeds.append(s["rope_length_dot"])
    assert max(np.abs(speeds)) <= p.hoist_max_speed + 1e-12
    end = p.max_rope_length if direction > 0 else p.min_rope_length
    assert lengths[-1] == pytest.approx(end, abs=p.hoist_max_speed * env.unwrapped.dt)
    assert abs(speeds[-1]) < 1e-12


def test_vector_env_equals_single_envs_and_runs_are_deterministic():
    assert_vector_env_equals_single_envs(ID)
    again = gym.make(ID)
    again.reset(seed=7)
    rng = np.random.default_rng(0)
    first = gym.make(ID)
    first.reset(seed=7)
    for _ in range(50):
        a = rng.uniform(-1, 1, 2).astype(np.float32)
        np.testing.assert_array_equal(first.step(a)[0], again.step(a)[0])


def test_a_vertical_lift_settles_with_the_closed_form_return():
    """A pure lift excites no swing; it settles at the target height, and the return is the
    reward's closed form ``(|e_0| + l_0 A_0)/v - t_end - (|e_end| + l_end A_end)/v``."""
    env = gym.make(ID)
    obs, info = env.reset(seed=0, options={"distance": 0.0, "initial_length": 2.0, "target_length": 1.2})
    s = env.unwrapped.state_dict()
    assert (s["target_x"], s["target_rope_length"], s["target_z"]) == (0.0, 1.2, -1.2)
    p = env.unwrapped.params
    total, done = 0.0, False
    while not done:
        e, v = obs[6], obs[5]
        # Hoist speed proportional to the length error, within the limits.
        wanted = np.clip(-1.5 * e, -p.hoist_max_speed, p.hoist_max_speed)
        u = (wanted - v) / (p.hoist_max_accel * env.unwrapped.dt)
        obs, r, term, trunc, info = env.step(np.array([0.0, np.clip(u, -1, 1)], np.float32))
        total += r
        done = term or trunc
    assert term, info
    s = env.unwrapped.state_dict()
    assert s["payload_z"] == pytest.approx(-1.2, abs=0.01)
    assert info["swing_amplitude"] == 0.0
    expected = 0.8 / p.max_speed - info["time"] - info["position_error"] / p.max_speed
    assert total == pytest.approx(expected, abs=1e-9)
    assert 0.8 / p.hoist_max_speed < info["time"] < 0.8 / p.hoist_max_speed + 4.0


def test_bad_input_names_the_value_and_what_is_allowed():
    env = gym.make(ID)
    with pytest.raises(ValueError, match=r"'initial_length' must be within \[0.5, 3.0\] m"):
        env.reset(options={"initial_length": 4.0})
    with pytest.raises(ValueError, match="unknown reset option.*target_length"):
        env.reset(options={"target": 1.0})
    with pytest.raises(ValueError, match="'target_length' must be a number"):
        env.reset(options={"target_length": "high"})
    with pytest.raises(ValueError, match="target_length_range .* must lie within the rope range"):
        gym.make(ID, task={"target_length_range": (0.1, 1.0)})
    with pytest.raises(ValueError, match="unknown actuator 'torque'.*acceleration, velocity, force"):
        gym.make(ID, actuator="torque")
    with pytest.raises(ValueError, match="min_rope_length must be below max_rope_length"):
        gym.make(ID, params={"min_rope_length": 3.5})
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        env.reset(seed=0)
        env.step(np.zeros(1, np.float32))


@pytest.mark.parametrize("actuator", ["acceleration", "velocity"])
@pytest.mark.parametrize("rope_length_dot", [0.0, 0.15, -0.15])
def test_linearization_equals_finite_differences(actuator, rope_length_dot):
    core = hoist_crane(1, params={"pivot_damping": 5.0, "rope_length": 2.0}, actuator=actuator)
    A, B = core.plant.linearize(core.drives, rope_length_dot=rope_length_dot)
    x0 = np.array([0.0, 0.0, 0.0, 0.0, 2.0, rope_length_dot])
    u0 = np.array([0.0, 0.0 if actuator == "acceleration" else rope_length_dot])

    def f(state, command):
        return core.derivative(state[None, :], command[None, :])[0]

    h = 1e-6
    A_fd = np.column_stack([(f(x0 + h * e, u0) - f(x0 - h * e, u0)) / (2 * h) for e in np.eye(6)])
    B_fd = np.column_stack([(f(x0, u0 + h * e) - f(x0, u0 - h * e)) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-8)
    # Paying out damps the linearized swing, reeling in excites it: the swing's growth rate
    # is -(2 l' / l + c / (m l^2)) / 2.
    swing = np.linalg.eigvals(A[np.ix_([2, 3], [2, 3])])
    rate = -(2 * rope_length_dot / 2.0 + 5.0 / (60.0 * 2.0**2)) / 2
    np.testing.assert_allclose(swing.real, rate, atol=1e-12)


# -- The two-axis variant (axes=2) -------------------------------------------------------------


@pytest.mark.parametrize("actuator", ["acceleration", "velocity"])
def test_two_axes_checkers_pass_without_warnings(actuator):
    env = gym.make(ID, axes=2, actuator=actuator)
    assert env.action_space.shape == (3,) and env.observation_space.shape == (11,)
    assert_checkers_pass(env)


def test_two_axes_with_the_girder_held_equal_the_1d_hoisting_crane():
    one_axis = gym.make(ID)
    both = gym.make(ID, axes=2)
    one_axis.reset(seed=0, options={"distance": 1.5, "initial_length": 2.4, "target_length": 1.0})
    both.reset(seed=0, options={"target": (1.5, 0.0), "initial_length": 2.4, "target_length": 1.0})
    rng = np.random.default_rng(8)
    for _ in range(400):
        ux, uh = rng.uniform(-1, 1, 2)
        one_axis.step(np.array([ux, uh], np.float32))
        both.step(np.array([ux, 0.0, uh], np.float32))
        a, b = one_axis.unwrapped.state_dict(), both.unwrapped.state_dict()
        assert b["alpha"] == pytest.approx(a["theta"], abs=1e-9)
        assert b["beta"] == 0.0 and b["payload_y"] == 0.0
        for key in ("trolley_x", "rope_length", "rope_length_dot", "payload_x", "payload_z", "payload_z_dot"):
            assert b[key] == pytest.approx(a[key], abs=1e-9)


def _crane2d_run(env, actions):
    core = env.unwrapped.core
    states, accels = [core.state[0].copy()], []
    cols = [crane2d.X_DOT, crane2d.Y_DOT, hoisting.HOIST2D_L_DOT]
    for u in actions:
        before = core.state[0].copy()
        env.step(np.asarray(u, np.float32))
        accels.append((core.state[0, cols] - before[cols]) / core.dt)
        states.append(core.state[0].copy())
    return np.array(states), np.array(accels)


def test_two_axes_energy_changes_by_the_tension_work_and_a_cartesian_reference_agrees():
    """Random three-axis commands through and around the vertical: (1) the payload's energy
    change equals the rope tension's work; (2) a 3D particle held at ``l(t)`` from the pivot
    by a force along the rope (independent of the two-angle equations) agrees within
    1e-4 rad over 30 s."""
    env = gym.make(ID, axes=2)
    env.reset(seed=0, options={"target": (1.0, 1.0), "initial_length": 2.2, "target_length": 1.0})
    p, dt = env.unwrapped.params, env.unwrapped.dt
    rng = np.random.default_rng(9)
    states, accels = _crane2d_run(env, np.repeat(rng.uniform(-1, 1, (60, 3)), 10, axis=0))
    assert np.ptp(states[:, hoisting.HOIST2D_L]) > 0.5
    assert np.min(np.abs(states[:, crane2d.ALPHA])) < 0.01 and np.min(np.abs(states[:, crane2d.BETA])) < 0.01

    def work_rhs(_, z, acc):
        s = z[:10]
        ds = hoisting.hoist2d_state_derivative(s, acc[0], acc[1], acc[2], p)
        pos, vel = hoisting.hoist2d_payload_kinematics(s)
        u = (pos - np.array([s[crane2d.X], s[crane2d.Y], 0.0])) / s[hoisting.HOIST2D_L]
        return np.append(ds, -hoisting.hoist2d_rope_tension(s, *acc, p) * np.dot(u, vel))

    def particle_rhs(_, z, acc):
        q, v = z[0:3], z[3:6]
        x, xd, y, yd, l, ld = z[6:12]
        d, dv = q - np.array([x, y, 0.0]), v - np.array([xd, yd, 0.0])
        g = np.array([0.0, 0.0, -G])
        lam = (np.dot(dv, dv) + np.dot(d, g - np.array([acc[0], acc[1], 0.0])) - l * acc[2] - ld**2) / np.dot(
            d, d
        )
        return np.concatenate((v, g - lam * d, [xd, acc[0], yd, acc[1], ld, acc[2]]))

    z_work = np.append(states[0], 0.0)
    l0 = states[0, hoisting.HOIST2D_L]
    z_ref = np.array([0.0, 0.0, -l0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, l0, 0.0])
    e0 = hoisting.hoist2d_payload_energy(states[0], p)
    opts = {"method": "DOP853", "rtol": 1e-11, "atol": 1e-12}
    for k, acc in enumerate(accels):
        z_work = solve_ivp(work_rhs, (0, dt), z_work, args=(acc,), **opts).y[:, -1]
        z_ref = solve_ivp(particle_rhs, (0, dt), z_ref, args=(acc,), **opts).y[:, -1]
        s = states[k + 1]
        assert hoisting.hoist2d_payload_energy(s, p) - e0 == pytest.approx(
            z_work[10], abs=1e-6 * p.payload_mass
        )
        d = z_ref[0:3] - np.array([z_ref[6], z_ref[8], 0.0])
        assert s[crane2d.ALPHA] == pytest.approx(math.atan2(-d[0], -d[2]), abs=1e-4)
        assert s[crane2d.BETA] == pytest.approx(math.asin(-d[1] / np.linalg.norm(d)), abs=1e-4)


def test_two_axes_vector_env_equals_single_envs():
    assert_vector_env_equals_single_envs(ID, n=2, steps=60, axes=2)


def test_two_axes_bad_input():
    with pytest.raises(ValueError, match="axes must be 1 .* or 2 .*got 3"):
        gym.make(ID, axes=3)
    env = gym.make(ID, axes=2)
    with pytest.raises(ValueError, match="unknown reset option.*'distance'"):
        env.reset(options={"distance": 1.0})
    with pytest.raises(ValueError, match="'target_length' must be within"):
        env.reset(options={"target": (1.0, 1.0), "target_length": 0.1})
