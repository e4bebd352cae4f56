"""Paper 002's gantry crane (rigid-body payload, rope torsion, torque drives) against physics.

The symbolic Lagrange derivation of :mod:`crane_gym.models.gantry` lives here
(``_lagrange``), in two coordinate sets: the env's projected angles and the payload's
horizontal offsets (an independent reference for ``solve_ivp``).
"""

import math

import gymnasium as gym
import numpy as np
import pytest
import sympy as sp
from env_checks import assert_checkers_pass, assert_vector_env_equals_single_envs
from scipy.integrate import solve_ivp

from crane_gym.envs import factories
from crane_gym.models import crane1d, crane2d, gantry, rk4
from crane_gym.models.gantry import PAPER002

ID2 = "CraneGym/Crane2D-v0"
FULL = PAPER002.replace(drum_inertia_x=40.0, drum_inertia_y=90.0, torsion_stiffness=500.0)


def _lagrange(coords, speeds, kinetic, potential, forces):
    """``M(q) q'' = rhs`` of Lagrange's equations for ``L = T(q, q') - V(q)`` and
    generalized forces ``forces``, built from symbols (q, q' independent)."""
    q, qd = sp.Matrix(coords), sp.Matrix(speeds)
    M = sp.hessian(kinetic, qd)
    mom = M * qd
    rhs = sp.Matrix(forces) - mom.jacobian(q) * qd + sp.Matrix([kinetic]).jacobian(q).T
    rhs -= sp.Matrix([potential]).jacobian(q).T
    return M, rhs


def _symbols():
    names = "m m1 m2 l g I_t I_a p r1 r2 I1 I2 c T1 T2 phi"
    return sp.symbols(names, real=True)


def _values(pp, T1, T2):
    return [
        pp.payload_mass, pp.trolley_mass, pp.girder_mass, pp.rope_length, pp.gravity,
        pp.inertia_transverse, pp.inertia_axial, pp.torsion_stiffness, pp.drum_radius_x,
        pp.drum_radius_y, pp.drum_inertia_x, pp.drum_inertia_y, pp.pivot_damping, T1, T2,
    ]  # fmt: skip


def _angle_model():
    """The module's Lagrangian in the projected angles, derived from the payload's position
    and the Cardan suspension's angular velocity."""
    m, m1, m2, l, g, It, Ia, p, r1, r2, I1, I2, c, T1, T2, phi = _symbols()
    x, y, a, b, xd, yd, ad, bd = sp.symbols("x y a b xd yd ad bd", real=True)
    pos = sp.Matrix([x - l * sp.sin(a) * sp.cos(b), y - l * sp.sin(b), -l * sp.cos(a) * sp.cos(b)])
    q, qd = [x, y, a, b], [xd, yd, ad, bd]
    vel = pos.jacobian(q) * sp.Matrix(qd)
    # w = a' e_y + (-b') R_y(a) e_x; its component along the rope is the torsion rate.
    Ry = sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])
    w = ad * sp.Matrix([0, 1, 0]) - bd * Ry * sp.Matrix([1, 0, 0])
    e = (pos - sp.Matrix([x, y, 0])) / l
    wa = sp.simplify(w.dot(e))
    transverse = sp.simplify(w.dot(w) - wa**2)
    T = (m1 * (xd**2 + yd**2) + m2 * yd**2 + I1 * (xd / r1) ** 2 + I2 * (yd / r2) ** 2) / 2
    T += m * vel.dot(vel) / 2 + It * transverse / 2 + Ia * wa**2 / 2
    V = m * g * pos[2]
    forces = [T1 / r1, T2 / r2, -p * phi * sp.diff(wa, ad) - c * sp.cos(b) ** 2 * ad, -c * bd]
    M, rhs = _lagrange(q, qd, T, V, forces)
    return (q, qd), M, rhs, wa


def test_lagrange_equations_from_sympy_match_the_model():
    (q, qd), M, rhs, wa = _angle_model()
    assert sp.simplify(wa + qd[2] * sp.sin(q[3])) == 0  # phi' = -alpha' sin(beta)
    syms = _symbols()
    f = sp.lambdify([*syms, *q, *qd], [M, rhs], "numpy")
    rng = np.random.default_rng(2)
    pp = FULL.replace(pivot_damping=300.0)
    for _ in range(6):
        s = np.zeros(9)
        s[[gantry.X, gantry.Y]] = rng.uniform(-1, 1, 2)
        s[[gantry.X_DOT, gantry.Y_DOT]] = rng.uniform(-0.5, 0.5, 2)
        s[[gantry.ALPHA, gantry.BETA]] = rng.uniform(-0.9, 0.9, 2)
        s[[gantry.ALPHA_DOT, gantry.BETA_DOT]] = rng.uniform(-1, 1, 2)
        s[gantry.TORSION] = rng.uniform(-2, 2)
        T1, T2 = rng.uniform(-700, 700, 2)
        args = _values(pp, T1, T2)[:-2] + [T1, T2, s[8]]
        Mn, rn = f(*args, *s[[0, 2, 4, 6]], *s[[1, 3, 5, 7]])
        want = np.linalg.solve(np.array(Mn, float), np.array(rn, float).ravel())
        got = gantry.derivative_torque(s, T1, T2, pp)
        np.testing.assert_allclose(got[[1, 3, 5, 7]], want, rtol=1e-10, atol=1e-10)
        # Stiff drives: the swing rows with the cart accelerations given.
        ax, ay = rng.uniform(-0.5, 0.5, 2)
        Mn, rn = np.array(Mn, float), np.array(rn, float).ravel()
        sw = np.linalg.solve(Mn[2:, 2:], rn[2:] - Mn[2:, :2] @ [ax, ay])
        got = gantry.derivative_stiff(s, ax, ay, pp)
        np.testing.assert_allclose(got[[5, 7]], sw, rtol=1e-10, atol=1e-10)
        assert got[gantry.TORSION] == pytest.approx(-s[5] * math.sin(s[6]))


def test_paper_parameters_and_groups():
    p = PAPER002
    assert p.m_t == pytest.approx(1.2323)
    assert p.m_a == pytest.approx(0.02478)
    assert p.m_p == pytest.approx(0.1 / (8000 * 2.5**2))
    assert p.d1 == pytest.approx(8000 / 9150) and p.d2 == pytest.approx(8000 / 18650)
    # The 5 s acceleration to 0.525 m/s needs M a; the torque limits leave a factor 3 margin.
    for torque, r, mass in (
        (p.max_torque_x, p.drum_radius_x, p.mass_x),
        (p.max_torque_y, p.drum_radius_y, p.mass_y),
    ):
        assert torque / r / (mass * 0.525 / 5.0) > 3.0
    with pytest.raises(ValueError, match="girder_mass"):
        p.replace(girder_mass=-1.0)
    with pytest.raises(ValueError, match="unknown gantry preset"):
        gantry.make_gantry_params("paper009")


@pytest.mark.parametrize("actuator", ["torque", "acceleration", "velocity"])
def test_checkers_pass_without_warnings(actuator):
    env = gym.make(ID2, preset="paper002", actuator=actuator)
    assert_checkers_pass(env)


def test_torque_is_the_default_and_state_dict_names_the_torsion():
    env = gym.make(ID2, preset="paper002").unwrapped
    assert env.actuator == "torque"
    env.reset(seed=0, options={"target": (2.0, 1.0), "initial_swing": (0.1, -0.05)})
    for _ in range(20):
        env.step(np.array([0.5, -0.3], dtype=np.float32))
    d = env.state_dict()
    for key in ("torsion", "torsion_dot", "theta", "psi", "payload_x", "trolley_y_dot"):
        assert key in d
    assert d["torsion"] != 0.0
    assert d["theta"] == pytest.approx(math.acos(math.cos(d["alpha"]) * math.cos(d["beta"])))
    with pytest.raises(ValueError, match="allowed: acceleration, velocity"):
        gym.make(ID2, actuator="torque")
    with pytest.raises(ValueError, match="allowed: torque"):
        gym.make(ID2, preset="paper002", actuator="force")


def _run(p, s0, step, n, torque=(0.0, 0.0)):
    f = lambda y: gantry.derivative_torque(y, torque[0], torque[1], p)  # noqa: E731
    out = [np.array(s0, float)[None]]
    for _ in range(n):
        out.append(rk4(f, out[-1], step, 1))
    return np.concatenate(out)


def test_energy_is_conserved_without_input():
    s0 = np.zeros(9)
    s0[[4, 5, 6, 7, 8]] = (0.3, 0.1, -0.2, 0.25, 0.4)
    s0[[1, 3]] = (0.2, -0.1)
    p = FULL
    step = 0.025 / p.omega
    traj = _run(p, s0, step, int(60.0 / step))
    e = gantry.energy(traj, p)
    rest = -p.payload_mass * p.gravity * p.rope_length  # energy of the payload hanging at rest
    drift = np.max(np.abs(e - e[0])) / (e[0] - rest)
    assert drift < 1e-6
    assert np.ptp(traj[:, gantry.TORSION]) > 0.01  # the torsion takes part


def test_point_mass_limit_is_the_spherical_pendulum_on_free_carts():
    p = PAPER002.replace(inertia_transverse=0.0, inertia_axial=0.0, torsion_stiffness=0.0)
    rng = np.random.default_rng(4)
    for _ in range(5):
        s = rng.uniform(-0.8, 0.8, 9)
        T1, T2 = rng.uniform(-700, 700, 2)
        d = gantry.derivative_torque(s, T1, T2, p)
        # The swing follows the existing spherical pendulum on the carts' accelerations ...
        add, bdd = crane2d.swing_accelerations(
            s[4], s[5], s[6], s[7], d[1], d[3], p.rope_length, 0.0, p.gravity
        )
        np.testing.assert_allclose(d[[5, 7]], [add, bdd], rtol=1e-11, atol=1e-11)
        # ... and the carts feel the payload as Newton says: M x'' + m (payload accel - x'') = F.
        pay_acc_x = d[1] + p.rope_length * (
            -math.cos(s[4]) * math.cos(s[6]) * d[5] + math.sin(s[4]) * math.sin(s[6]) * d[7]
            + math.sin(s[4]) * math.cos(s[6]) * (s[5] ** 2 + s[7] ** 2)
            + 2 * math.cos(s[4]) * math.sin(s[6]) * s[5] * s[7]
        )  # fmt: skip
        assert p.trolley_mass * d[1] + p.payload_mass * pay_acc_x == pytest.approx(T1 / p.drum_radius_x)
        # The stiff drives: exactly the point-mass model.
        np.testing.assert_allclose(
            gantry.derivative_stiff(s, 0.3, -0.2, p)[:8],
            crane2d.state_derivative(s[:8], 0.3, -0.2, p.rope_length, p.gravity),
            rtol=1e-12, atol=1e-12,
        )  # fmt: skip
    # In the x-z plane (beta = 0) it is the 1D crane's force drive with the trolley mass m1.
    s = np.array([0.3, 0.2, 0.0, 0.0, 0.4, -0.3, 0.0, 0.0, 0.0])
    d = gantry.derivative_torque(s, 500.0, 0.0, p)
    p1 = p.replace(trolley_friction=0.0)
    s1 = s[[0, 1, 4, 5]]
    want = crane1d.state_derivative(
        s1, crane1d.trolley_acceleration_under_force(s1, 500.0 / p.drum_radius_x, p1), p1
    )
    np.testing.assert_allclose(d[[0, 1, 4, 5]], want, rtol=1e-11)
    assert d[3] == d[7] == 0.0


def _period(signal, step):
    """Mean period from the upward zero crossings (linear interpolation)."""
    i = np.flatnonzero((signal[:-1] < 0) & (signal[1:] >= 0))
    t = (i + signal[i] / (signal[i] - signal[i + 1])) * step
    return float(np.mean(np.diff(t)))


@pytest.mark.parametrize("axis", ["x", "y"])
def test_small_angle_periods_held_and_free_carts(axis):
    p = PAPER002
    col = gantry.ALPHA if axis == "x" else gantry.BETA
    s0 = np.zeros(9)
    s0[col] = 0.002
    step = 0.02
    # Pivot held: the compound pendulum, omega^2 = g l m / (m l^2 + I_t).
    f = lambda y: gantry.derivative_stiff(y, 0.0, 0.0, p)  # noqa: E731
    traj = [s0[None]]
    for _ in range(int(20 / step)):
        traj.append(rk4(f, traj[-1], step, 1))
    held = _period(np.concatenate(traj)[:, col], step)
    w2 = (
        p.gravity
        * p.rope_length
        * p.payload_mass
        / (p.payload_mass * p.rope_length**2 + p.inertia_transverse)
    )
    assert held == pytest.approx(2 * math.pi / math.sqrt(w2), rel=1e-5)
    # Free carts (no torque): omega^2 = (g/l) / (m_t - d), d = m/M of the moved mass.
    free = _period(_run(p, s0, step, int(20 / step))[:, col], step)
    d = p.payload_mass / (p.mass_x if axis == "x" else p.mass_y)
    w2 = p.gravity / p.rope_length / (p.m_t - d)
    assert free == pytest.approx(2 * math.pi / math.sqrt(w2), rel=1e-5)
    assert free == pytest.approx(2 * math.pi / p.torque_omega(axis), rel=1e-5)


def test_passing_through_the_vertical_in_both_axes_has_no_jump():
    env = gym.make(ID2, preset="paper002", params={"torsion_stiffness": 500.0}).unwrapped
    env.reset(seed=0, options={"target": (1.0, 1.0), "initial_swing": (0.15, 0.15)})
    rows = []
    for _ in range(120):
        env.step(np.zeros(2, dtype=np.float32))
        rows.append([env.state_dict()[k] for k in ("alpha", "beta", "alpha_dot", "beta_dot", "torsion")])
    rows = np.array(rows)
    assert np.all(np.isfinite(rows))
    for col in (0, 1):  # both angles change sign, smoothly
        assert rows[:, col].min() < -0.1 and rows[:, col].max() > 0.1
        assert np.max(np.abs(np.diff(rows[:, col], 2))) < 0.02


@pytest.mark.parametrize(
    ("actuator", "accel"),
    [
        ("torque", (0.0, 0.0)),
        ("torque", (0.105, 0.105)),
        ("acceleration", (0.2, -0.1)),
        ("velocity", (0.0, 0.0)),
    ],
)
def test_linearization_equals_finite_differences(actuator, accel):
    p = FULL.replace(pivot_damping=200.0)
    A, B = gantry.linearize(p, actuator, accel)
    a_e, b_e = gantry.equilibrium(p, accel)
    s0 = np.zeros(9)
    s0[[gantry.ALPHA, gantry.BETA]] = a_e, b_e
    if actuator == "torque":
        u0 = np.array([p.mass_x * accel[0] * p.drum_radius_x, p.mass_y * accel[1] * p.drum_radius_y])
        f = lambda s, u: gantry.derivative_torque(s, u[0], u[1], p)  # noqa: E731
    elif actuator == "acceleration":
        u0 = np.array(accel)
        f = lambda s, u: gantry.derivative_stiff(s, u[0], u[1], p)  # noqa: E731
    else:
        u0 = np.zeros(2)
        tau = p.servo_time_constant
        f = lambda s, u: gantry.derivative_stiff(s, (u[0] - s[1]) / tau, (u[1] - s[3]) / tau, p)  # noqa: E731
    d0 = f(s0, u0)
    # An equilibrium: swing at rest relative to the carts, which accelerate at accel.
    np.testing.assert_allclose(d0[[5, 7, 8]], 0.0, atol=1e-12)
    np.testing.assert_allclose(d0[[1, 3]], accel, atol=1e-12)
    h = 1e-6
    num_A = np.column_stack([(f(s0 + h * e, u0) - f(s0 - h * e, u0)) / (2 * h) for e in np.eye(9)])
    scale = np.array([1.0, 1.0]) if actuator != "torque" else np.array([100.0, 100.0])
    num_B = np.column_stack(
        [(f(s0, u0 + h * k * e) - f(s0, u0 - h * k * e)) / (2 * h * k) for e, k in zip(np.eye(2), scale)]
    )
    np.testing.assert_allclose(A, num_A, atol=1e-6, rtol=1e-6)
    np.testing.assert_allclose(B, num_B, atol=1e-9, rtol=1e-6)


def _offset_reference():
    """The same crane in the payload's horizontal offsets ``(u, v)`` from the pivot
    (paper 003's coordinates), derived separately: payload at ``(x + u, y + v, -w)``,
    ``w = sqrt(l^2 - u^2 - v^2)``; the Cardan angles ``alpha = atan2(-u, w)``,
    ``sin(beta) = -v/l`` give the torsion rate ``phi' = alpha' v / l``."""
    m, m1, m2, l, g, It, Ia, p, r1, r2, I1, I2, c, T1, T2, phi = _symbols()
    x, y, u, v, xd, yd, ud, vd = sp.symbols("x y u v xd yd ud vd", real=True)
    w = sp.sqrt(l**2 - u**2 - v**2)
    pos = sp.Matrix([x + u, y + v, -w])
    q, qd = [x, y, u, v], [xd, yd, ud, vd]
    vel = pos.jacobian(q) * sp.Matrix(qd)
    e_dot = (vel - sp.Matrix([xd, yd, 0])) / l
    alpha = sp.atan2(-u, w)
    alpha_dot = (sp.Matrix([alpha]).jacobian(q) * sp.Matrix(qd))[0]
    wa = alpha_dot * v / l
    T = (m1 * (xd**2 + yd**2) + m2 * yd**2 + I1 * (xd / r1) ** 2 + I2 * (yd / r2) ** 2) / 2
    T += m * vel.dot(vel) / 2 + It * e_dot.dot(e_dot) / 2 + Ia * wa**2 / 2
    forces = [T1 / r1, T2 / r2, -p * phi * sp.diff(wa, ud), -p * phi * sp.diff(wa, vd)]
    M, rhs = _lagrange(q, qd, T, m * g * pos[2], forces)
    syms = _symbols()
    return sp.lambdify([*syms, *q, *qd], [M, rhs, wa], "numpy")


def test_agrees_with_an_offset_coordinate_solve_ivp_reference():
    """30 s under torques held over each 0.1 s period, with torsion and drum inertias:
    within 1e-4 rad of a tight DOP853 solution of the offset-coordinate equations."""
    p = FULL
    f = _offset_reference()
    dt, n = 0.1, 300
    held = [(600.0 * math.sin(0.7 * k * dt), 1200.0 * math.cos(0.45 * k * dt) * (k < 120)) for k in range(n)]

    def rhs(t, z, T1, T2):
        args = _values(p, T1, T2)[:-2] + [T1, T2, z[8]]
        M, r, wa = f(*args, *z[[0, 2, 4, 6]], *z[[1, 3, 5, 7]])
        acc = np.linalg.solve(np.array(M, float), np.array(r, float).ravel())
        return [z[1], acc[0], z[3], acc[1], z[5], acc[2], z[7], acc[3], float(wa)]

    a0, b0 = 0.12, -0.08
    l = p.rope_length
    z = np.array([0, 0, 0, 0, -l * math.sin(a0) * math.cos(b0), 0, -l * math.sin(b0), 0, 0], float)
    core = factories.crane2d(
        1, preset="paper002", dt=dt, task={"time_limit": 60.0},
        params={"drum_inertia_x": 40.0, "drum_inertia_y": 90.0, "torsion_stiffness": 500.0},
    )  # fmt: skip
    core.reset_one(0, np.random.default_rng(0), {"target": (1.0, 0.0), "initial_swing": (a0, b0)})
    worst, signs = 0.0, set()
    for T1, T2 in held:
        core.step(np.array([[T1 / p.max_torque_x, T2 / p.max_torque_y]]))
        z = solve_ivp(rhs, (0, dt), z, args=(T1, T2), method="DOP853", rtol=1e-11, atol=1e-12).y[:, -1]
        s = core.state[0]
        u, v = -l * math.sin(s[4]) * math.cos(s[6]), -l * math.sin(s[6])
        worst = max(
            worst, abs(math.asin(u / l) - math.asin(z[4] / l)), abs(math.asin(v / l) - math.asin(z[6] / l))
        )
        worst = max(worst, abs(s[8] - z[8]))
        np.testing.assert_allclose(s[[0, 2]], z[[0, 2]], atol=1e-4)
        signs.add((s[4] > 0, s[6] > 0))
    assert worst < 1e-4
    assert len(signs) == 4  # the swing went through the vertical, in every quadrant
    assert abs(z[8]) > 1e-4  # and the torsion took part


def test_agrees_with_the_papers_spherical_equations_where_they_apply():
    """Paper 002 eqs. (5)-(8), solve_ivp, away from the vertical, with I_a = p = 0 where the
    paper's spin-free frame and ours give the same model; within 1e-4 rad over 30 s."""
    # Heavier carts (d1 = d2 = 0.29) keep the conical swing away from the vertical.
    p = PAPER002.replace(inertia_axial=0.0, torsion_stiffness=0.0, trolley_mass=2e4, girder_mass=2e4)
    th0, ps0 = 0.35, 0.6
    # A conical swing (psi' near the conical rate) keeps theta away from zero.
    psd0 = math.sqrt(p.gravity / (p.pendulum_length * math.cos(th0))) * 1.2
    z0 = np.array([0, 0, 0, 0, th0, 0, ps0, psd0, 0.0])
    a0 = math.atan2(-math.sin(th0) * math.cos(ps0), math.cos(th0))
    b0 = -math.asin(math.sin(th0) * math.sin(ps0))
    # The same initial rates in the env's angles, by finite differences of the map.
    h = 1e-7
    th1, ps1 = th0, ps0 + h * psd0
    a1 = math.atan2(-math.sin(th1) * math.cos(ps1), math.cos(th1))
    b1 = -math.asin(math.sin(th1) * math.sin(ps1))
    torque = (100.0, -150.0)
    sol = solve_ivp(
        lambda t, z: gantry.paper_spherical_derivative(z, *torque, p),
        (0, 30), z0, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True,
    )  # fmt: skip
    assert sol.y[4].min() > 0.1
    s0 = np.zeros(9)
    s0[[4, 5, 6, 7]] = a0, (a1 - a0) / h, b0, (b1 - b0) / h
    step = 0.01
    traj = _run(p, s0, step, int(30 / step), torque)
    t = np.arange(len(traj)) * step
    z = sol.sol(t)
    a_ref = np.arctan2(-np.sin(z[4]) * np.cos(z[6]), np.cos(z[4]))
    b_ref = -np.arcsin(np.sin(z[4]) * np.sin(z[6]))
    assert np.max(np.abs(traj[:, 4] - a_ref)) < 1e-4
    assert np.max(np.abs(traj[:, 6] - b_ref)) < 1e-4
    np.testing.assert_allclose(traj[:, [0, 2]], z[[0, 2]].T, atol=1e-4)


def test_vector_env_equals_single_envs_and_is_deterministic():
    kw = {"preset": "paper002", "params": {"torsion_stiffness": 50.0}}
    venv, singles = assert_vector_env_equals_single_envs(ID2, n=2, steps=40, seed=3, **kw)
    assert venv.state_dict(1)["torsion"] == singles[1].unwrapped.state_dict()["torsion"]
