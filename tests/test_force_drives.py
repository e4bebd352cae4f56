"""Force drives on the 2D and the hoisting cranes (:mod:`crane_gym.models.forced`): the
payload's mass changes the motion. Checked against physics -- momentum and energy of the
force-free crane integrated by scipy's own integrator, the momentum theorem under a drive
force, paper 001's closed form on the 1D crane -- and against the closed forms the
compiled kernels step."""

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import crane_gym  # noqa: F401
from crane_gym.models import crane2d
from crane_gym.models.crane1d import trolley_acceleration_under_force
from crane_gym.models.crane2d import Crane2DPlant
from crane_gym.models.forced import PointPayloadForces
from crane_gym.models.hoisting import Hoist2DPlant, HoistPlant, hoist2d_payload_kinematics, payload_kinematics
from crane_gym.models.parameters import make_params

LOSSY = {"pivot_damping": 3.0, "trolley_friction": 20.0}
FREE = {"pivot_damping": 0.0, "trolley_friction": 0.0}


def random_states(plant, n, rng):
    state = rng.normal(0.0, 0.4, (n, len(plant.state_names)))
    if "rope_length" in plant.state_names:
        state[:, plant.L] = rng.uniform(0.6, 2.8, n)
        state[:, plant.L_DOT] = rng.uniform(-0.2, 0.2, n)
    return state


def external(plant, n, rng):
    force = rng.normal(0.0, 30.0, (n, 3))
    if "y" not in plant.axes:
        force[:, 1] = 0.0
    return force


@pytest.mark.parametrize("plant_cls", [Crane2DPlant, HoistPlant])
def test_closed_form_equals_the_general_solution(plant_cls):
    """The kernels' closed forms (the 2x2 system of the 2D crane by Cramer's rule, paper
    001's formula on the hoisting crane) against the general linear solve built from the
    plant's kinematic equations."""
    rng = np.random.default_rng(0)
    plant = plant_cls(make_params("paper000", LOSSY))
    drives = plant.make_drives("force")
    state = random_states(plant, 20, rng)
    command = rng.normal(0.0, 300.0, (20, len(drives)))
    force = external(plant, 20, rng)
    closed = plant.derivative_forced(state, command, drives, force)
    general = PointPayloadForces.derivative_forced(plant, state, command, drives, force)
    np.testing.assert_allclose(closed, general, rtol=1e-12, atol=1e-12)


def test_general_solution_is_paper_001s_on_a_fixed_rope():
    """On a rope of constant length the force-driven trolley of the hoisting crane is the 1D
    crane's (paper 001, eqs. 32-33): its closed form against the general solve."""
    rng = np.random.default_rng(1)
    p = make_params("paper000", {**LOSSY, "rope_length": 1.4})
    plant = HoistPlant(p)
    drives = plant.make_drives("force")
    state = random_states(plant, 10, rng)
    state[:, plant.L], state[:, plant.L_DOT] = 1.4, 0.0
    command = np.column_stack((rng.normal(0.0, 300.0, 10), np.zeros(10)))
    force = external(plant, 10, rng)
    accel = PointPayloadForces.forced_accelerations(plant, state, command, drives, force)
    expected = trolley_acceleration_under_force(state[:, :4], command[:, 0], p, external_force=force)
    np.testing.assert_allclose(accel[:, 0], expected, rtol=1e-12)


@pytest.mark.parametrize("plant_cls", [Crane2DPlant, HoistPlant, Hoist2DPlant])
def test_force_for_inverts_the_dynamics(plant_cls):
    rng = np.random.default_rng(2)
    plant = plant_cls(make_params("paper000", LOSSY))
    drives = plant.make_drives("force")
    state = random_states(plant, 8, rng)
    command = rng.normal(0.0, 300.0, (8, len(drives)))
    if plant_cls is not Crane2DPlant:
        command[:, -1] = rng.normal(0.0, 0.3, 8)  # the winch's acceleration
    accel = plant.forced_accelerations(state, command, drives)
    forces = plant.force_for(state, accel, drives)
    np.testing.assert_allclose(forces, command[:, : forces.shape[1]], rtol=1e-10, atol=1e-9)


def momentum_and_energy(plant, state):
    """Horizontal momentum of every moving mass, and the total mechanical energy (the
    winch's work aside)."""
    p = plant.params
    if isinstance(plant, Hoist2DPlant):
        pos, vel = hoist2d_payload_kinematics(state)
    elif isinstance(plant, HoistPlant):
        x, z, vx, vz = payload_kinematics(state)
        pos, vel = np.array([x, 0.0, z]), np.array([vx, 0.0, vz])
    else:
        pos, vel = crane2d.payload_kinematics(state, p.rope_length)
    rates = plant.driven(state[None])[1][0]
    trolley = np.zeros(2)
    trolley[: len(rates) - ("l" in plant.axes)] = rates[: len(rates) - ("l" in plant.axes)]
    m, M, G = p.payload_mass, p.trolley_mass, p.girder_mass
    momentum = np.array([M * trolley[0], (M + G) * trolley[1]]) + m * vel[:2]
    if "y" not in plant.axes:
        momentum[1] = 0.0
    kinetic = 0.5 * M * trolley @ trolley + 0.5 * G * trolley[1] ** 2 + 0.5 * m * vel @ vel
    return momentum, kinetic + m * p.gravity * pos[2]


def integrate(plant, drives, state, command, seconds):
    def rhs(_, y):
        return plant.derivative_driven(y[None], command[None], drives)[0]

    sol = solve_ivp(rhs, (0.0, seconds), state, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    assert sol.success
    return sol


START_2D = np.array([0.0, 0.3, 0.0, -0.2, 0.5, 0.4, -0.3, 0.8])


def start(plant):
    if isinstance(plant, Hoist2DPlant):
        return np.append(START_2D, [1.6, 0.0])
    if isinstance(plant, HoistPlant):
        return np.array([0.0, 0.3, 0.5, 0.4, 1.6, 0.0])
    return START_2D.copy()


@pytest.mark.parametrize("plant_cls", [Crane2DPlant, HoistPlant, Hoist2DPlant])
def test_force_free_crane_keeps_its_momentum_and_energy(plant_cls):
    """No drive force, friction, damping or winch motion: the horizontal momentum of
    trolley, girder and payload and the total energy stay constant (scipy's DOP853 on the
    plant's equations), while trolley and payload trade them."""
    plant = plant_cls(make_params("paper000", FREE))
    drives = plant.make_drives("force")
    y0 = start(plant)
    sol = integrate(plant, drives, y0, np.zeros(len(drives)), 20.0)
    p0, e0 = momentum_and_energy(plant, y0)
    speeds = []
    for t in np.linspace(0.0, 20.0, 81):
        y = sol.sol(t)
        p, e = momentum_and_energy(plant, y)
        np.testing.assert_allclose(p, p0, atol=1e-7)
        assert e == pytest.approx(e0, abs=1e-6)
        speeds.append(plant.driven(y[None])[1][0, 0])
    assert np.ptp(speeds) > 0.05  # the trolley does swing back and forth with the payload


@pytest.mark.parametrize("plant_cls", [Crane2DPlant, HoistPlant, Hoist2DPlant])
def test_the_drive_force_is_the_momentum_rate(plant_cls):
    """Constant drive forces, no friction: the horizontal momentum grows by ``F t`` on
    each axis, whatever the payload's swing and the winch (reeling in at 0.2 m/s^2) do."""
    plant = plant_cls(make_params("paper000", FREE))
    drives = plant.make_drives("force")
    y0 = start(plant)
    command = np.array([120.0, -80.0, -0.2][: len(drives)])
    if "l" in plant.axes:
        command[-1] = -0.2
    forces = np.zeros(2)
    forces[: len(drives) - ("l" in plant.axes)] = command[: len(drives) - ("l" in plant.axes)]
    sol = integrate(plant, drives, y0, command, 3.0)
    p0, _ = momentum_and_energy(plant, y0)
    for t in np.linspace(0.0, 3.0, 13):
        p, _ = momentum_and_energy(plant, sol.sol(t))
        np.testing.assert_allclose(p - p0, forces * t, atol=1e-6)


@pytest.mark.parametrize("plant_cls", [Crane2DPlant, HoistPlant])
def test_linearization_is_the_equations_jacobian(plant_cls):
    plant = plant_cls(make_params("paper000", LOSSY))
    drives = plant.make_drives("force")
    A, B = plant.linearize(drives)
    rest = plant.rest_state()
    eps = 1e-6

    def f(y, u):
        return plant.derivative_driven(y[None], u[None], drives)[0]

    zero = np.zeros(len(drives))
    for j in range(len(rest)):
        d = np.zeros(len(rest))
        d[j] = eps
        np.testing.assert_allclose(A[:, j], (f(rest + d, zero) - f(rest - d, zero)) / (2 * eps), atol=1e-6)
    for j in range(len(drives)):
        d = np.zeros(len(drives))
        d[j] = eps
        np.testing.assert_allclose(B[:, j], (f(rest, d) - f(rest, -d)) / (2 * eps), atol=1e-6)


def trolley_path(env_id, mass, actuator, **kwargs):
    conditions = {"randomize": {"payload_mass": (mass, mass)}}
    env = gym.make(env_id, actuator=actuator, conditions=conditions, **kwargs)
    env.reset(seed=0, options={"initial_swing": 0.0} if "Hoist" in env_id else None)
    u = np.full(env.action_space.shape, 0.6, dtype=np.float32)
    path = []
    for _ in range(40):
        env.step(u)
        path.append(env.unwrapped.core.state[0, 0])
    return np.array(path)


@pytest.mark.parametrize("env_id", ["CraneGym/Crane2D-v0", "CraneGym/HoistCrane-v0"])
def test_the_payload_mass_changes_the_motion_on_the_force_drive_only(env_id):
    light, heavy = (trolley_path(env_id, m, "force") for m in (30.0, 120.0))
    assert light[-1] > heavy[-1] * 1.1  # the same force moves the heavier load less far
    np.testing.assert_array_equal(*(trolley_path(env_id, m, "acceleration") for m in (30.0, 120.0)))


@pytest.mark.parametrize(
    "env_id", ["CraneGym/Crane1DRobust-v0", "CraneGym/Crane2DRobust-v0", "CraneGym/HoistCraneRobust-v0"]
)
def test_every_robust_crane_is_force_driven_and_compiled(env_id):
    env = gym.make(env_id)
    base = env.unwrapped
    assert base.actuator == "force"
    assert base.core.fast is not None
    assert [d.kind for d in base.drives][: len(base.drives) - ("l" in base.plant.axes)] == ["force"] * (
        len(base.drives) - ("l" in base.plant.axes)
    )


def test_the_speed_bound_holds_on_a_random_force_run():
    """Bang-bang forces on the lightest trolley of the robust range: no speed exceeds the
    plant's bound, so the observation stays inside its space."""
    env = gym.make("CraneGym/Crane2D-v0", actuator="force")
    bound = env.unwrapped.core.speed_bound()
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    top = 0.0
    actions = np.repeat(np.sign(rng.uniform(-1, 1, (20, 2))), 20, axis=0).astype(np.float32)
    for u in actions:
        _, _, term, trunc, _ = env.step(u)
        top = max(top, float(np.max(np.abs(env.unwrapped.core.state[0, [1, 3]]))))
        if term or trunc:
            break
    assert 0.0 < top < bound
    assert math.isfinite(bound)
