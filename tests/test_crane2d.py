import math

import gymnasium as gym
import numpy as np
import pytest
import sympy as sp
from env_checks import assert_checkers_pass, assert_vector_env_equals_single_envs
from scipy.integrate import solve_ivp

from crane_gym.models import crane2d, rk4

ID2, ID1 = "CraneGym/Crane2D-v0", "CraneGym/Crane1D-v0"
G = 9.81


@pytest.mark.parametrize("actuator", ["acceleration", "velocity"])
def test_checkers_pass_without_warnings(actuator):
    env = gym.make(ID2, actuator=actuator)
    assert_checkers_pass(env)


def test_lagrange_equations_from_sympy_match_the_model():
    """Re-derive the two-angle spherical pendulum on a moving, hoisting pivot."""
    t = sp.symbols("t")
    g, m = sp.symbols("g m", positive=True)
    x, y, a, b, l = (sp.Function(n)(t) for n in ("x", "y", "a", "b", "l"))
    r = sp.Matrix([x - l * sp.sin(a) * sp.cos(b), y - l * sp.sin(b), -l * sp.cos(a) * sp.cos(b)])
    v = r.diff(t)
    lag = m * v.dot(v) / 2 - m * g * r[2]
    eqs = [sp.diff(lag.diff(q.diff(t)), t) - lag.diff(q) for q in (a, b)]
    sol = sp.solve(eqs, [a.diff(t, 2), b.diff(t, 2)], dict=True)[0]
    rng = np.random.default_rng(1)
    for _ in range(5):
        n = dict(zip(("a", "ad", "b", "bd", "xdd", "ydd", "l", "ld"), rng.uniform(-0.8, 0.8, 8)))
        n["l"] = 1.0 + abs(n["l"])
        subs = {x.diff(t, 2): n["xdd"], y.diff(t, 2): n["ydd"], l.diff(t, 2): 0.0}
        subs2 = {a.diff(t): n["ad"], b.diff(t): n["bd"], l.diff(t): n["ld"]}
        subs3 = {a: n["a"], b: n["b"], l: n["l"], g: G}
        want = [float(sol[q.diff(t, 2)].subs(subs).subs(subs2).subs(subs3)) for q in (a, b)]
        got = crane2d.swing_accelerations(
            n["a"], n["ad"], n["b"], n["bd"], n["xdd"], n["ydd"], n["l"], n["ld"], G
        )
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("actuator", ["acceleration", "velocity"])
def test_y_axis_held_equals_the_1d_crane(actuator):
    e2 = gym.make(ID2, actuator=actuator).unwrapped
    e1 = gym.make(ID1, actuator=actuator).unwrapped
    e2.reset(seed=0, options={"target": (1.5, 0.0), "initial_swing": (0.2, 0.0)})
    e1.reset(seed=0, options={"distance": 1.5, "initial_swing": 0.2})
    rng = np.random.default_rng(0)
    for u in rng.uniform(-1, 1, 400):
        e2.step(np.array([u, 0.0], dtype=np.float32))
        e1.step(np.array([u], dtype=np.float32))
        s2, s1 = e2.state_dict(), e1.state_dict()
        assert s2["trolley_y"] == 0.0 and s2["beta"] == 0.0
        for k2, k1 in (("trolley_x", "trolley_x"), ("alpha", "theta"), ("alpha_dot", "theta_dot")):
            assert s2[k2] == pytest.approx(s1[k1], abs=1e-9)


def _free_swing(state, seconds, dt=0.05, substeps=5, l=1.628):
    f = lambda y: crane2d.state_derivative(y, 0.0, 0.0, l, G)  # noqa: E731
    out = [np.asarray(state, float)]
    for _ in range(int(round(seconds / dt))):
        out.append(rk4(f, out[-1], dt, substeps))
    return np.array(out)


def test_energy_is_conserved_without_input_or_damping():
    # A conical-ish swing through both axes at constant trolley velocity, 60 s.
    traj = _free_swing([0, 0.2, 0, -0.1, math.radians(15), 0.3, math.radians(-10), -0.4], 60.0)
    e = crane2d.pendulum_energy(traj, 1.628, 1.0, G)
    assert np.max(np.abs(e / e[0] - 1)) < 1e-6


@pytest.mark.parametrize("axis", ["alpha", "beta"])
def test_small_angle_period_on_both_axes(axis):
    start = [0.0] * 8
    start[crane2d.ALPHA if axis == "alpha" else crane2d.BETA] = math.radians(0.5)
    traj = _free_swing(start, 20.0, dt=0.01, substeps=2)
    angle = traj[:, crane2d.ALPHA if axis == "alpha" else crane2d.BETA]
    t = np.arange(len(angle)) * 0.01
    idx = np.flatnonzero((angle[:-1] > 0) & (angle[1:] <= 0))
    crossings = t[idx] + 0.01 * angle[idx] / (angle[idx] - angle[idx + 1])
    period = np.mean(np.diff(crossings))
    assert period == pytest.approx(2 * math.pi * math.sqrt(1.628 / G), rel=1e-3)


def test_passing_through_the_vertical_in_both_axes_has_no_jump():
    # Started off-vertical with a rate aimed through the origin: passes alpha = beta = 0.
    traj = _free_swing([0, 0, 0, 0, 0.1, -0.5, 0.1, -0.5], 5.0, dt=0.01, substeps=2)
    assert np.all(np.isfinite(traj))
    near = np.min(np.hypot(traj[:, crane2d.ALPHA], traj[:, crane2d.BETA]))
    assert near < 1e-3
    jumps = np.abs(np.diff(traj[:, [crane2d.ALPHA, crane2d.BETA]], axis=0))
    assert np.max(jumps) < 0.01
    # The payload's path is smooth through the vertical: its finite-difference velocity is
    # the model's payload velocity, and its swing energy is unchanged.
    pos, vel = crane2d.payload_kinematics(traj, 1.628)
    np.testing.assert_allclose((pos[2:] - pos[:-2]) / 0.02, vel[1:-1], atol=2e-4)
    e = crane2d.pendulum_energy(traj, 1.628, 1.0, G)
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8


def test_agrees_with_a_tight_solve_ivp_reference_written_in_cartesian_coordinates():
    """Reference: the payload as a 3D point constrained to a sphere about the pivot (index-1
    DAE, Lagrange multiplier solved each evaluation), independent of the angle equations."""
    env = gym.make(ID2).unwrapped
    env.reset(seed=0, options={"target": (2.0, 1.0)})
    p, dt = env.params, env.dt
    rng = np.random.default_rng(3)
    actions = rng.uniform(-1, 1, (600, 2))
    l = p.rope_length

    def rhs(_, z, acc):
        pv, vv = z[:3], z[3:6]
        piv_p = np.array([z[6], z[8], 0.0])
        piv_v = np.array([z[7], z[9], 0.0])
        piv_a = np.array([acc[0], acc[1], 0.0])
        d, dv = pv - piv_p, vv - piv_v
        # m a = -m g e_z + lam d, with |d| = l: lam from d.(a - piv_a) + |dv|^2 = 0.
        lam = -(np.dot(dv, dv) + np.dot(d, np.array([0, 0, -G]) - piv_a)) / (l * l)
        a = np.array([0, 0, -G]) + lam * d
        return np.concatenate((vv, a, [z[7], acc[0], z[9], acc[1]]))

    z = np.array([0, 0, -l, 0, 0, 0, 0, 0, 0, 0], float)
    for u in actions:
        s = env.state_dict()
        acc = []
        for k, axis in enumerate("xy"):
            v = s[f"trolley_{axis}_dot"]
            lo, hi = min((-p.max_speed - v) / dt, 0), max((p.max_speed - v) / dt, 0)
            acc.append(np.clip(u[k] * p.max_accel, lo, hi))
        z = solve_ivp(rhs, (0, dt), z, args=(acc,), method="DOP853", rtol=1e-11, atol=1e-12).y[:, -1]
        env.step(u.astype(np.float32))
        s = env.state_dict()
        d = z[:3] - np.array([z[6], z[8], 0.0])
        alpha_ref = math.atan2(-d[0], -d[2])
        beta_ref = math.asin(-d[1] / np.linalg.norm(d))
        assert s["alpha"] == pytest.approx(alpha_ref, abs=1e-4)
        assert s["beta"] == pytest.approx(beta_ref, abs=1e-4)


def test_vector_env_equals_single_envs():
    assert_vector_env_equals_single_envs(ID2)


def test_determinism_and_bad_options():
    def roll():
        env = gym.make(ID2)
        env.reset(seed=4)
        return np.array([env.step(np.array([0.5, -0.5], np.float32))[0] for _ in range(50)])

    np.testing.assert_array_equal(roll(), roll())
    env = gym.make(ID2)
    with pytest.raises(ValueError, match="'target' must be a pair"):
        env.reset(options={"target": 1.0})
    with pytest.raises(ValueError, match="unknown reset option.*distance"):
        env.reset(options={"distance": 1.0})
    with pytest.raises(ValueError, match="unknown actuator 'torque'.*acceleration, velocity, force"):
        gym.make(ID2, actuator="torque")
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        env.reset(seed=0)
        env.step(np.zeros(1, np.float32))


@pytest.mark.parametrize("actuator", ["acceleration", "velocity", "force"])
@pytest.mark.parametrize("overrides", [{}, {"pivot_damping": 5.0, "rope_length": 2.5}])
def test_linearization_equals_finite_differences(actuator, overrides):
    from crane_gym.envs import factories

    core = factories.crane2d(1, params=overrides, actuator=actuator)
    A, B = core.plant.linearize(core.drives)

    def f(state, command):
        return core.derivative(state[None, :], command[None, :])[0]

    x0, u0, h = np.zeros(8), np.zeros(2), 1e-6
    A_fd = np.column_stack([(f(x0 + h * e, u0) - f(x0 - h * e, u0)) / (2 * h) for e in np.eye(8)])
    B_fd = np.column_stack([(f(x0, u0 + h * e) - f(x0, u0 - h * e)) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-8)
    p = core.params
    omega = np.sqrt(p.gravity / p.rope_length)
    if actuator != "force":
        # Both axes swing at the pendulum frequency.
        swing = np.linalg.eigvals(A[np.ix_([4, 5], [4, 5])])
        assert np.max(np.abs(np.abs(swing) - omega)) < 1e-9
    elif not overrides:
        # A free cart under the swing: each axis at the coupled frequency
        # omega sqrt(1 + m / M), M the mass the axis moves (the girder's heavier).
        for idx, moved in (([0, 1, 4, 5], p.trolley_mass), ([2, 3, 6, 7], p.trolley_mass + p.girder_mass)):
            coupled = np.max(np.abs(np.linalg.eigvals(A[np.ix_(idx, idx)]).imag))
            assert coupled == pytest.approx(omega * np.sqrt(1.0 + p.payload_mass / moved), rel=1e-12)
