"""Physics of the 1D crane checked against physics: the small-angle and the exact
pendulum period, conservation and dissipation of energy, an independent Lagrangian
reference integrated with scipy, the analytic linearization and the swing amplitude.

Every reference here is written from the Lagrangian of a trolley (mass ``M``, position
``x``) carrying a point payload (mass ``m``) on a rigid massless rope of length ``l``, the
payload at ``(x - l sin(theta), -l cos(theta))`` (``theta > 0`` when it hangs behind,
towards ``-x``), with viscous trolley friction ``D`` and a viscous pivot torque
``-c theta_dot``:

    T = (M + m) x'^2 / 2 - m l cos(theta) x' theta' + m l^2 theta'^2 / 2,
    V = -m g l cos(theta),

    (M + m) x'' - m l cos(theta) theta'' = F - D x' - m l sin(theta) theta'^2,
    -m l cos(theta) x'' + m l^2 theta''  = -m g l sin(theta) - c theta'.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.special import ellipk

from crane_gym.envs.crane1d import Crane1DEnv
from crane_gym.models import crane1d, make_params, rk4

DT = 0.05
SUBSTEPS = 5


class DrivenCrane:
    """The 1D crane's plant under one drive (:class:`crane_gym.models.crane1d.Crane1DPlant`,
    :mod:`crane_gym.models.drives`), called on a state of shape (..., 4) and a command of
    shape (...,): the equations under test."""

    def __init__(self, actuator):
        self.actuator = actuator

    def _plant(self, p):
        plant = crane1d.Crane1DPlant(p)
        return plant, plant.make_drives(self.actuator)

    def derivative(self, state, command, p):
        plant, drives = self._plant(p)
        s = np.asarray(state, dtype=float)
        rows = s.reshape(-1, 4)
        c = np.broadcast_to(np.asarray(command, dtype=float), rows.shape[:1]).reshape(-1, 1)
        return plant.derivative_driven(rows, c, drives).reshape(s.shape)

    def command(self, u, state, p, dt):
        plant, drives = self._plant(p)
        q, qd = plant.driven(np.atleast_2d(state))
        return drives[0].command(np.asarray(u, dtype=float)[:, None], q, qd, dt)[:, 0]

    def linearize(self, p):
        plant, drives = self._plant(p)
        return plant.linearize(drives)


make_actuator = DrivenCrane
PAPER001_SUBSTEPS = Crane1DEnv(preset="paper001").substeps
assert (SUBSTEPS, PAPER001_SUBSTEPS) == (Crane1DEnv().substeps, 12)


# -- independent reference ----------------------------------------------------------------
def lagrange_rhs(y, drive, command, p):
    """Right-hand side of the nonlinear crane from the Lagrange equations above.

    ``drive`` is ``"force"`` (``command`` = F [N], the 2x2 mass-matrix system solved
    numerically), ``"acceleration"`` (``command`` = prescribed x'' [m/s^2]) or
    ``"velocity"`` (``command`` = commanded speed [m/s], x'' = (v_c - x') / tau).
    """
    _, v, th, om = y
    s, c = math.sin(th), math.cos(th)
    m, M, l, g = p.payload_mass, p.trolley_mass, p.rope_length, p.gravity
    D, cp = p.trolley_friction, p.pivot_damping
    if drive == "force":
        mass = np.array([[M + m, -m * l * c], [-m * l * c, m * l * l]])
        rhs = np.array([command - D * v - m * l * s * om * om, -m * g * l * s - cp * om])
        a, th_dd = np.linalg.solve(mass, rhs)
    else:
        a = command if drive == "acceleration" else (command - v) / p.servo_time_constant
        # theta row of the Lagrange equations with x'' prescribed.
        th_dd = (m * l * c * a - m * g * l * s - cp * om) / (m * l * l)
    return np.array([v, a, om, th_dd])


def held_command(drive, u, v, p, dt):
    """Physical command held over one period for the normalized action ``u``."""
    if drive == "acceleration":
        return float(np.clip(u * p.max_accel, (-p.max_speed - v) / dt, (p.max_speed - v) / dt))
    if drive == "velocity":
        return u * p.max_speed
    return u * p.max_force


def reference_trajectory(y0, actions, drive, p, dt):
    """States after each period, integrated with DOP853 under a zero-order hold."""
    y = np.asarray(y0, dtype=float)
    out = []
    for u in actions:
        command = held_command(drive, float(u), y[1], p, dt)
        sol = solve_ivp(
            lambda t, z, command=command: lagrange_rhs(z, drive, command, p),
            (0.0, dt),
            y,
            method="DOP853",
            rtol=1e-11,
            atol=1e-12,
        )
        assert sol.success, sol.message
        y = sol.y[:, -1]
        out.append(y)
    return np.array(out)


def free_pendulum_rhs(omega2):
    def f(t, y):
        return [y[1], -omega2 * math.sin(y[0])]

    return f


def mechanical_energy(state, p):
    """Kinetic plus potential energy written out here, zero at the hanging rest state [J]."""
    x_dot, th, th_dot = state[..., 1], state[..., 2], state[..., 3]
    m, M, l, g = p.payload_mass, p.trolley_mass, p.rope_length, p.gravity
    kinetic = 0.5 * (M + m) * x_dot**2 - m * l * np.cos(th) * x_dot * th_dot + 0.5 * m * l**2 * th_dot**2
    return kinetic + m * g * l * (1.0 - np.cos(th))


def simulate(actuator, p, state0, command, seconds, dt=DT, substeps=SUBSTEPS):
    """States at every control period under a constant command, with the library's RK4 and
    the actuator's derivative (the equations under test)."""
    act = make_actuator(actuator)
    y = np.asarray(state0, dtype=float).reshape(1, 4)
    cmd = np.full(1, float(command))
    states = [y[0]]
    for _ in range(int(round(seconds / dt))):
        y = rk4(lambda z: act.derivative(z, cmd, p), y, dt, substeps)
        states.append(y[0])
    return np.array(states)


def zero_crossing_times(t, theta):
    """Times of the sign changes of ``theta``, linearly interpolated between samples."""
    k = np.flatnonzero(np.signbit(theta[:-1]) != np.signbit(theta[1:]))
    return t[k] + (t[k + 1] - t[k]) * theta[k] / (theta[k] - theta[k + 1])


def period_from_crossings(t, theta):
    """Period as twice the least-squares slope of crossing time against crossing index."""
    tc = zero_crossing_times(t, theta)
    assert len(tc) >= 10
    slope = np.polyfit(np.arange(len(tc)), tc, 1)[0]
    return 2.0 * slope


def free_swing_through_env(preset, swing, seconds):
    # The swing limit, a safety margin of the task, is lifted: the physics is tested to 60 deg.
    # A weak drive (the trolley stays at rest anyway), so that a limit this close to 90 deg is
    # not refused for what the drive could do within one period.
    task = {"time_limit": seconds + 1.0, "swing_limit": math.radians(89.0)}
    env = Crane1DEnv(preset=preset, actuator="acceleration", params={"max_accel": 0.05}, task=task)
    env.reset(seed=0, options={"initial_swing": swing})
    t, theta = [0.0], [env.state_dict()["theta"]]
    for _ in range(int(round(seconds / env.dt))):
        _, _, terminated, truncated, _ = env.step(np.zeros(1, dtype=np.float32))
        assert not (terminated or truncated)
        sd = env.state_dict()
        t.append(sd["time"])
        theta.append(sd["theta"])
    return env, np.array(t), np.array(theta)


# -- period -------------------------------------------------------------------------------
@pytest.mark.parametrize("preset", ["paper000", "paper001"])
def test_small_angle_period(preset):
    env, t, theta = free_swing_through_env(preset, math.radians(0.5), 40.0)
    l, g = env.params.rope_length, env.params.gravity
    expected = 2.0 * math.pi * math.sqrt(l / g)
    if preset == "paper001":
        assert l == pytest.approx(0.3)
    assert np.all(np.abs(theta) <= math.radians(0.5) * (1 + 1e-6))
    assert period_from_crossings(t, theta) == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("preset", ["paper000", "paper001"])
@pytest.mark.parametrize("amplitude_deg", [20.0, 60.0])
def test_large_amplitude_period_is_elliptic(preset, amplitude_deg):
    """The nonlinear pendulum's period 4 K(sin(A/2)) / omega, not the small-angle one."""
    amplitude = math.radians(amplitude_deg)
    env, t, theta = free_swing_through_env(preset, amplitude, 30.0)
    omega = math.sqrt(env.params.gravity / env.params.rope_length)
    k = math.sin(amplitude / 2.0)
    expected = 4.0 * ellipk(k * k) / omega
    measured = period_from_crossings(t, theta)
    assert measured == pytest.approx(expected, rel=2e-5)
    # ... and clearly not the small-angle period (20 deg: +0.77 %, 60 deg: +7.3 %).
    assert measured > 2.0 * math.pi / omega * (1.0 + 0.5 * (k * k) / 4.0)


# -- energy -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("preset", "substeps", "trolley_speed"),
    [
        ("paper000", SUBSTEPS, 0.0),
        ("paper000", SUBSTEPS, 0.2),
        # The 0.3 m rope swings 2.3x faster: RK4's (non-symplectic) energy drift over 60 s
        # would be 2.8e-6 at 5 substeps; the env's default for it is 12.
        ("paper001", PAPER001_SUBSTEPS, 0.0),
    ],
)
def test_pendulum_energy_conserved_without_input(preset, substeps, trolley_speed):
    p = make_params(preset, {"pivot_damping": 0.0})
    # Acceleration drive, action 0 -> command 0: the trolley keeps its speed.
    command = make_actuator("acceleration").command(
        np.zeros(1), np.array([[0.0, trolley_speed, 0.0, 0.0]]), p, DT
    )
    assert command[0] == 0.0
    states = simulate(
        "acceleration", p, [0.0, trolley_speed, math.radians(20.0), 0.0], 0.0, 60.0, DT, substeps
    )
    energy = crane1d.pendulum_energy(states, p)
    m, l, g = p.payload_mass, p.rope_length, p.gravity
    assert energy[0] == pytest.approx(m * g * l * (1.0 - math.cos(math.radians(20.0))), rel=1e-14)
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift < 1e-6, f"relative pendulum-energy drift {drift:.3e} over 60 s"
    np.testing.assert_allclose(states[:, 1], trolley_speed, rtol=0, atol=1e-15)


@pytest.mark.parametrize(("preset", "substeps"), [("paper000", SUBSTEPS), ("paper001", PAPER001_SUBSTEPS)])
def test_total_energy_and_momentum_conserved_force_drive(preset, substeps):
    """Force 0, no friction, no pivot damping: energy and horizontal momentum are conserved.

    The drift is measured relative to the energy above the hanging rest state (the total
    energy's zero is at the pivot, so ``-m g l`` would otherwise dilute it). Both presets
    run at the env's default substeps (5 and 12).
    """
    p = make_params(preset, {"trolley_friction": 0.0, "pivot_damping": 0.0})
    states = simulate("force", p, [0.0, 0.2, math.radians(20.0), 0.0], 0.0, 60.0, DT, substeps)
    energy = crane1d.total_energy(states, p)
    rest = -p.payload_mass * p.gravity * p.rope_length
    np.testing.assert_allclose(energy - rest, mechanical_energy(states, p), rtol=1e-9)
    drift = np.max(np.abs(energy - energy[0])) / (energy[0] - rest)
    assert drift < 1e-6, f"relative total-energy drift {drift:.3e} over 60 s"
    m, M, l = p.payload_mass, p.trolley_mass, p.rope_length
    momentum = (M + m) * states[:, 1] - m * l * np.cos(states[:, 2]) * states[:, 3]
    # Not a linear invariant of the state, so RK4 keeps it only to its accuracy (~1e-9).
    assert np.max(np.abs(momentum - momentum[0])) < 1e-7 * abs(momentum[0])
    # The payload really does exchange energy with the trolley.
    assert np.ptp(states[:, 1]) > 0.01


def simulate_with_dissipation(actuator, p, state0, seconds, substeps):
    """Like :func:`simulate` with command 0, plus the energy dissipated so far,
    ``integral (D x'^2 + c theta'^2) dt``, integrated alongside the state by the same RK4."""
    act = make_actuator(actuator)
    cmd = np.zeros(1)

    def f(z):
        y = z[:, :4]
        power = p.trolley_friction * y[:, 1] ** 2 + p.pivot_damping * y[:, 3] ** 2
        return np.column_stack((act.derivative(y, cmd, p), power))

    z = np.append(np.asarray(state0, dtype=float), 0.0).reshape(1, 5)
    out = [z[0]]
    for _ in range(int(round(seconds / DT))):
        z = rk4(f, z, DT, substeps)
        out.append(z[0])
    out = np.array(out)
    return out[:, :4], out[:, 4]


def test_pivot_damping_dissipates_pendulum_energy():
    p = make_params("paper000", {"pivot_damping": 5.0})
    states, lost = simulate_with_dissipation("acceleration", p, [0.0, 0.0, math.radians(20.0), 0.0], 60.0, 5)
    energy = crane1d.pendulum_energy(states, p)
    assert np.all(np.diff(energy) < 0.0)
    assert energy[-1] < 0.3 * energy[0]
    # Energy balance: dE/dt = -c theta'^2.
    np.testing.assert_allclose(energy[0] - energy, lost, rtol=0, atol=1e-7 * energy[0])
    # Small damping: the energy decays on average as exp(-c t / (m l^2)).
    rate = 5.0 / (p.payload_mass * p.rope_length**2)
    assert energy[-1] / energy[0] == pytest.approx(math.exp(-rate * 60.0), rel=0.03)


@pytest.mark.parametrize(
    ("preset", "overrides"),
    [("paper000", {"trolley_friction": 40.0, "pivot_damping": 3.0}), ("paper001", {"pivot_damping": 0.002})],
)
def test_friction_and_pivot_damping_dissipate_total_energy(preset, overrides):
    p = make_params(preset, overrides)
    assert p.trolley_friction > 0 and p.pivot_damping > 0
    states, lost = simulate_with_dissipation("force", p, [0.0, 0.3, math.radians(20.0), -1.0], 20.0, 10)
    energy = crane1d.total_energy(states, p)
    assert np.all(np.diff(energy) < 0.0)
    drop = energy[0] - energy
    assert drop[-1] > 0.5 * (energy[0] + p.payload_mass * p.gravity * p.rope_length)
    # Energy balance: dE/dt = -D x'^2 - c theta'^2.
    np.testing.assert_allclose(drop, lost, rtol=0, atol=1e-7 * drop[-1])


# -- linearization ------------------------------------------------------------------------
LINEARIZATION_CASES = [
    ("paper000", {}),
    ("paper001", {}),
    ("paper000", {"trolley_friction": 80.0, "pivot_damping": 3.0}),
    ("paper001", {"pivot_damping": 0.004}),
]


@pytest.mark.parametrize("actuator", ["acceleration", "velocity", "force"])
@pytest.mark.parametrize(("preset", "overrides"), LINEARIZATION_CASES)
def test_linearization_matches_finite_differences(actuator, preset, overrides):
    p = make_params(preset, overrides)
    act = make_actuator(actuator)
    A, B = act.linearize(p)
    assert A.shape == (4, 4) and B.shape == (4, 1)
    rest = np.zeros(4)
    np.testing.assert_array_equal(act.derivative(rest, np.float64(0.0), p), np.zeros(4))

    def f(y, u):
        return act.derivative(np.asarray(y, dtype=float), np.float64(u), p)

    A_fd = np.zeros((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = 1e-6
        A_fd[:, j] = (f(rest + e, 0.0) - f(rest - e, 0.0)) / 2e-6
    hu = 1e-6 * {"acceleration": p.max_accel, "velocity": p.max_speed, "force": p.max_force}[actuator]
    B_fd = ((f(rest, hu) - f(rest, -hu)) / (2 * hu)).reshape(4, 1)
    np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-6 * np.max(np.abs(A)))
    np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-6 * np.max(np.abs(B)))


# -- equations of motion against the Lagrangian, pointwise -------------------------------
@pytest.mark.parametrize("actuator", ["acceleration", "velocity", "force"])
@pytest.mark.parametrize(
    ("preset", "overrides"),
    [("paper000", {"trolley_friction": 30.0, "pivot_damping": 4.0}), ("paper001", {})],
)
def test_derivative_matches_lagrange_equations(actuator, preset, overrides):
    p = make_params(preset, overrides)
    act = make_actuator(actuator)
    rng = np.random.default_rng(7)
    n = 200
    states = np.column_stack(
        (
            rng.uniform(-3, 3, n),
            rng.uniform(-0.6, 0.6, n),
            rng.uniform(-1.4, 1.4, n),
            rng.uniform(-3, 3, n),
        )
    )
    scale = {"acceleration": p.max_accel, "velocity": p.max_speed, "force": p.max_force}[actuator]
    commands = rng.uniform(-1, 1, n) * scale
    got = act.derivative(states, commands, p)
    want = np.array([lagrange_rhs(s, actuator, c, p) for s, c in zip(states, commands)])
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12)


# -- the env against an independent reference ---------------------------------------------
@pytest.mark.parametrize(
    ("preset", "actuator", "overrides", "action_scale"),
    [
        ("paper000", "acceleration", {}, 1.0),
        ("paper000", "velocity", {}, 1.0),
        ("paper000", "force", {}, 1.0),
        ("paper000", "force", {"trolley_friction": 40.0, "pivot_damping": 3.0}, 1.0),
        # On the 0.3 m rope, full-range white-noise actions swing the payload past 150 deg,
        # where RK4 at the default 5 substeps is off by ~1e-4 rad after 30 s (it converges
        # at 4th order: the integrator's resolution, not the equations); half range keeps
        # the swing within ~50 deg.
        ("paper001", "acceleration", {}, 0.5),
        # paper001's rig with its 0.1 s servo is refused (its speed can swing the payload
        # 31 deg within a period); a 0.15 s servo is allowed.
        ("paper001", "velocity", {"servo_time_constant": 0.15}, 0.5),
        ("paper001", "force", {"pivot_damping": 0.002}, 0.5),
    ],
)
def test_env_matches_independent_reference(preset, actuator, overrides, action_scale):
    # A long rail: the force-driven trolley under white noise may run past the 10 m one.
    env = Crane1DEnv(preset=preset, params=overrides, actuator=actuator, task={"max_distance": 100.0})
    p = env.params
    rng = np.random.default_rng(12345)
    actions = (action_scale * rng.uniform(-1.0, 1.0, size=(600, 1))).astype(np.float32)
    env.reset(seed=3, options={"initial_swing": math.radians(3.0)})
    sd = env.state_dict()
    y0 = [sd["trolley_x"], sd["trolley_x_dot"], sd["theta"], sd["theta_dot"]]
    assert y0 == [0.0, 0.0, math.radians(3.0), 0.0]
    env_states = []
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        assert not (terminated or truncated)
        sd = env.state_dict()
        env_states.append([sd["trolley_x"], sd["trolley_x_dot"], sd["theta"], sd["theta_dot"]])
    env_states = np.array(env_states)
    ref = reference_trajectory(y0, actions[:, 0].astype(np.float64), actuator, p, env.dt)
    err = np.abs(env_states[:, 2] - ref[:, 2])
    assert np.max(err) < 1e-4, f"theta differs by up to {np.max(err):.3e} rad (step {np.argmax(err) + 1})"
    # The sequence really exercises the dynamics: a swing of more than 1 deg.
    assert np.max(np.abs(ref[:, 2])) > math.radians(1.0)
    np.testing.assert_allclose(env_states[:, 0], ref[:, 0], rtol=0, atol=1e-4)
    if actuator == "acceleration":
        assert np.all(np.abs(env_states[:, 1]) <= p.max_speed + 1e-12)


# -- force drive: forward and inverse dynamics --------------------------------------------
@pytest.mark.parametrize(
    ("preset", "overrides"),
    [("paper000", {"trolley_friction": 25.0, "pivot_damping": 2.0}), ("paper001", {})],
)
def test_force_drive_inverse_dynamics(preset, overrides):
    p = make_params(preset, overrides)
    rng = np.random.default_rng(11)
    n = 500
    states = np.column_stack(
        (rng.uniform(-3, 3, n), rng.uniform(-1, 1, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-4, 4, n))
    )
    accel = rng.uniform(-2 * p.max_accel, 2 * p.max_accel, n)
    force = crane1d.force_for_trolley_acceleration(states, accel, p)
    np.testing.assert_allclose(
        crane1d.trolley_acceleration_under_force(states, force, p), accel, rtol=1e-11, atol=1e-12
    )
    force = rng.uniform(-p.max_force, p.max_force, n)
    accel = crane1d.trolley_acceleration_under_force(states, force, p)
    np.testing.assert_allclose(
        crane1d.force_for_trolley_acceleration(states, accel, p), force, rtol=1e-11, atol=1e-9 * p.max_force
    )
    # The payload reaction matters: at large angles the map is not the rigid-body F / (M + m).
    assert np.max(np.abs(accel - force / (p.trolley_mass + p.payload_mass))) > 0.1 * p.max_accel


# -- swing amplitude ----------------------------------------------------------------------
@pytest.mark.parametrize("preset", ["paper000", "paper001"])
def test_swing_amplitude_small_angle_form(preset):
    p = make_params(preset)
    omega = math.sqrt(p.gravity / p.rope_length)
    rng = np.random.default_rng(5)
    for scale in (1e-2, 1e-3, 1e-4):
        theta = rng.uniform(-scale, scale, 100)
        theta_dot = rng.uniform(-scale, scale, 100) * omega
        linear = np.sqrt(theta**2 + (theta_dot / omega) ** 2)
        amp = crane1d.swing_amplitude(theta, theta_dot, p.rope_length, p.gravity)
        # Relative difference of second order in the amplitude.
        assert np.all(np.abs(amp - linear) <= 0.1 * linear**3 + 1e-15)
    assert crane1d.swing_amplitude(0.0, 0.0, p.rope_length, p.gravity) == 0.0


@pytest.mark.parametrize("amplitude_deg", [0.5, 10.0, 45.0, 89.0, 150.0])
def test_swing_amplitude_constant_along_free_swing(amplitude_deg):
    """A free pendulum released at rest at angle A keeps amplitude A along its trajectory
    (integrated independently with DOP853)."""
    p = make_params("paper000")
    amplitude = math.radians(amplitude_deg)
    omega2 = p.gravity / p.rope_length
    sol = solve_ivp(
        free_pendulum_rhs(omega2),
        (0.0, 10.0),
        [amplitude, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-13,
        t_eval=np.linspace(0.0, 10.0, 2001),
    )
    theta, theta_dot = sol.y
    assert np.min(theta) < -0.99 * amplitude  # it swung through
    amp = crane1d.swing_amplitude(theta, theta_dot, p.rope_length, p.gravity)
    np.testing.assert_allclose(amp, amplitude, rtol=1e-8, atol=1e-12)


def test_swing_amplitude_is_the_turning_angle():
    """From any state, the free pendulum's next turning angle equals the amplitude."""
    p = make_params("paper001")
    omega2 = p.gravity / p.rope_length
    rng = np.random.default_rng(9)

    def turning(t, y):
        return y[1]

    for _ in range(20):
        theta0 = rng.uniform(-1.2, 1.2)
        theta_dot0 = rng.uniform(-4.0, 4.0)
        amp = crane1d.swing_amplitude(theta0, theta_dot0, p.rope_length, p.gravity)
        if amp > 3.0:
            continue
        sol = solve_ivp(
            free_pendulum_rhs(omega2),
            (1e-9, 10.0),
            [theta0, theta_dot0],
            method="DOP853",
            rtol=1e-12,
            atol=1e-13,
            events=turning,
        )
        assert abs(sol.y_events[0][0][0]) == pytest.approx(float(amp), rel=1e-8)


def test_swing_amplitude_constant_in_env():
    env = Crane1DEnv(preset="paper000", actuator="acceleration")
    env.reset(seed=0, options={"initial_swing": math.radians(20.0)})
    amps = []
    for _ in range(400):
        _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
        amps.append(info["swing_amplitude"])
    np.testing.assert_allclose(amps, math.radians(20.0), rtol=1e-7)
