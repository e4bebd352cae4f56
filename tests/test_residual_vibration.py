import math

import gymnasium as gym
import numpy as np
import pytest

import baselines
from baselines import residual_vibration as rv
from crane_gym import evaluate
from crane_gym.models import path
from crane_gym.models.parameters import make_params

RIG = path.PathPendulumParams()


@pytest.fixture(scope="module")
def paper_design():
    """Paper 003's design on its rig: continuous input, linearization about the nominal
    response kept through the iterations (Fig. 2)."""
    return rv.design(rv.path_plant(RIG, 2.0), iterations=3)


def test_the_residual_vibration_falls_with_each_iteration_on_the_semicircle_rig(paper_design):
    res = np.degrees(paper_design.residuals)
    # Nominal quintic (eq. 38), then the 1st, 2nd and 3rd improved inputs (Fig. 11).
    np.testing.assert_allclose(res, [12.387, 3.426, 1.532, 0.855], rtol=2e-3)
    assert np.all(np.diff(res) < 0)
    # The head still ends at rest at the path's end (eq. 64): zeta is linear in its input.
    for it in paper_design.iterations:
        assert it.terminal_state[path.ZETA] == pytest.approx(math.pi, abs=1e-8)
        assert it.terminal_state[path.ZETA_DOT] == pytest.approx(0.0, abs=1e-8)
    # Eq. 59: the additional input is a quintic polynomial in t, six coefficients.
    assert paper_design.iterations[0].coefficients.shape == (6,)
    t = 0.7
    extra = sum(a * t**j for j, a in enumerate(paper_design.iterations[-1].coefficients))
    assert paper_design.input(t) == pytest.approx(path.quintic_path(t, 2.0, math.pi)[2] + extra)


def test_relinearizing_about_the_latest_response_converges_faster():
    d = rv.design(rv.path_plant(RIG, 2.0), iterations=3, relinearize=True)
    res = np.degrees(d.residuals)
    np.testing.assert_allclose(res[:2], [12.387, 3.426], rtol=2e-3)
    assert res[2] == pytest.approx(0.358, rel=1e-2)
    assert res[3] < 0.01


def test_the_transition_matrix_and_the_input_map_predict_the_nonlinear_response():
    """Eqs. 2 and 8 against the nonlinear simulation: small changes of the initial state and
    of the polynomial coefficients move the terminal state as Phi and M say."""
    plant = rv.path_plant(RIG, 2.0)
    sched = rv.InputSchedule(plant, None)
    base = rv.simulate(plant, sched, np.zeros(6))
    phi, M = rv.sensitivity(plant, sched, base, np.zeros(6))
    rng = np.random.default_rng(0)
    dc = 1e-4 * rng.standard_normal(6)
    moved = rv.simulate(plant, sched, dc).final - base.final
    np.testing.assert_allclose(moved, M @ dc, rtol=0, atol=2e-3 * np.max(np.abs(M @ dc)))
    dz0 = 1e-5 * np.array([0.0, 0.0, 1.0, -2.0, 0.5, 1.0])
    shifted = rv.TerminalPlant(**{**plant.__dict__, "initial_state": plant.initial_state + dz0})
    moved = rv.simulate(shifted, sched, np.zeros(6)).final - base.final
    np.testing.assert_allclose(moved, phi @ dz0, rtol=0, atol=2e-3 * np.max(np.abs(phi @ dz0)))


def test_analytic_and_finite_difference_linearizations_agree():
    plant = rv.path_plant(RIG.replace(length_sign=-1), 2.0)
    sched = rv.InputSchedule(plant, None)
    base = rv.simulate(plant, sched, np.zeros(6))
    phi_a, m_a = rv.sensitivity(plant, sched, base, np.zeros(6), "analytic")
    phi_f, m_f = rv.sensitivity(plant, sched, base, np.zeros(6), "finite_difference")
    np.testing.assert_allclose(phi_a, phi_f, atol=1e-6 * np.max(np.abs(phi_a)))
    np.testing.assert_allclose(m_a, m_f, atol=1e-6 * np.max(np.abs(m_a)))


def test_the_policy_plays_the_design_on_the_path_pendulum_env():
    env = gym.make("CraneGym/PathPendulum-v0")
    played = []
    for iterations in (1, 2, 3):
        policy = baselines.make("residual_vibration_input", env, iterations=iterations)
        ev = evaluate(policy, env, n_episodes=1)
        traj = ev.trajectories[0]
        k = int(round(2.0 / env.unwrapped.dt))
        # From t_f on the head rests at the path's end and the swing keeps its amplitude.
        assert traj["path_angle"][k] == pytest.approx(math.pi, abs=1e-6)
        amp = np.degrees(traj["swing_amplitude"][k:])
        np.testing.assert_allclose(amp, amp[0], rtol=1e-6)
        # The env's simulation is the design's (same zero-order hold, float32 actions).
        assert amp[0] == pytest.approx(np.degrees(policy.design.residuals[-1]), abs=1e-5)
        played.append(amp[0])
    np.testing.assert_allclose(np.degrees(policy.design.residuals), [12.384, 3.426, 1.530, 0.853], rtol=2e-3)
    np.testing.assert_allclose(played, [3.426, 1.530, 0.853], rtol=2e-3)


def test_the_same_method_on_the_hoisting_crane():
    """Trolley acceleration corrected, hoist profile (quintic, 2.2 m -> 1.4 m) prescribed,
    a 1.2 m move in 9 s."""
    env = gym.make("CraneGym/HoistCrane-v0", task={"time_limit": 12.0})
    opts = {"distance": 1.2, "initial_length": 2.2, "target_length": 1.4}
    played = []
    for iterations in (0, 1, 2):
        policy = baselines.make("residual_vibration_input", env, iterations=iterations, move_time=9.0)
        traj = evaluate(policy, env, n_episodes=1, options=opts).trajectories[0]
        k = int(round(9.0 / env.unwrapped.dt))
        assert traj["trolley_x"][k] == pytest.approx(1.2, abs=1e-6)
        assert traj["rope_length"][k] == pytest.approx(1.4, abs=1e-6)
        played.append(math.degrees(traj["swing_amplitude"][k]))
    res = np.degrees(policy.design.residuals)
    assert res[0] == pytest.approx(0.60899, rel=1e-3)
    assert res[1] == pytest.approx(9.35e-4, rel=2e-2)
    assert res[2] < 1e-5
    assert played[0] == pytest.approx(res[0], abs=1e-4)
    assert played[1] == pytest.approx(res[1], abs=5e-5)
    assert played[2] < 5e-5  # the env's integration floor; the design's residual is below it


def test_on_the_force_driven_trolley_the_design_plays_through_the_inverse_dynamics():
    """The same design on the force-driven trolley, commanded through the design model's
    inverse dynamics: the move ends on target inside the settling tolerance, but not to the
    design's 0.001 deg -- a force held over a period does not hold the acceleration constant
    while the swing changes the payload's pull (0.24 deg here). With a heavier payload than
    designed for the forces fall short: the trolley stops short and the swing stays."""
    opts = {"distance": 1.2, "initial_length": 2.2, "target_length": 1.4}
    k = int(round(9.0 / 0.05))
    swing = {}
    for mass in (60.0, 90.0):
        env = gym.make("CraneGym/HoistCrane-v0", actuator="force", task={"time_limit": 12.0},
                       conditions={"randomize": {"payload_mass": (mass, mass)}})  # fmt: skip
        policy = baselines.make("residual_vibration_input", env, iterations=1, move_time=9.0)
        traj = evaluate(policy, env, n_episodes=1, options=opts).trajectories[0]
        swing[mass] = math.degrees(traj["swing_amplitude"][k])
        if mass == 60.0:
            assert traj["trolley_x"][k] == pytest.approx(1.2, abs=1e-4)
        else:
            assert traj["trolley_x"][k] < 1.1
    assert 0.05 < swing[60.0] < 0.3
    assert swing[90.0] > 1.0


def test_the_method_runs_on_the_mujoco_hoisting_crane():
    """The controller reads the env's public face only, so MuJoCo's hoisting crane takes the
    same design and plays it to the same residual swing (the two backends agree)."""
    opts = {"distance": 1.2, "initial_length": 2.2, "target_length": 1.4}
    k = int(round(9.0 / 0.05))
    swing = {}
    for backend in ("analytic", "mujoco"):
        env = gym.make("CraneGym/HoistCrane-v0", backend=backend, task={"time_limit": 12.0})
        policy = baselines.make("residual_vibration_input", env, iterations=1, move_time=9.0)
        traj = evaluate(policy, env, n_episodes=1, options=opts).trajectories[0]
        assert traj["trolley_x"][k] == pytest.approx(1.2, abs=1e-6)
        swing[backend] = math.degrees(traj["swing_amplitude"][k])
    assert swing["mujoco"] == pytest.approx(policy.design.residuals[1] * 180 / math.pi, abs=5e-5)
    assert swing["mujoco"] == pytest.approx(swing["analytic"], abs=1e-5)


def test_bad_input_gives_clear_errors():
    env = gym.make("CraneGym/PathPendulum-v0")
    with pytest.raises(ValueError, match="'residual_vibration_input' covers HoistCrane, PathPendulum only"):
        baselines.make("residual_vibration_input", gym.make("CraneGym/Crane1D-v0"))
    with pytest.raises(ValueError, match="needs CraneGym/PathPendulum-v0 or CraneGym/HoistCrane-v0"):
        rv.ResidualVibrationInput(gym.make("CraneGym/Crane1D-v0"))
    with pytest.raises(ValueError, match="iterations must be an integer"):
        rv.design(rv.path_plant(RIG), iterations=-1)
    with pytest.raises(ValueError, match="unknown jacobian 'exact'"):
        rv.design(rv.path_plant(RIG), iterations=1, jacobian="exact")
    with pytest.raises(ValueError, match="move_time must be a finite number"):
        rv.path_plant(RIG, move_time=0.0)
    with pytest.raises(ValueError, match="hold must be None or a control period"):
        rv.design(rv.path_plant(RIG), hold=-0.1)
    with pytest.raises(ValueError, match="bad options"):
        baselines.make("residual_vibration_input", env, iteration=3)
    policy = baselines.make("residual_vibration_input", env, iterations=1, nominal={"max_accel": 1.0})
    with pytest.raises(ValueError, match="times the drive's acceleration limit; give a longer move time"):
        policy.predict(env.reset(seed=0)[0], episode_start=np.ones(1, bool))
    hoist = gym.make("CraneGym/HoistCrane-v0")
    policy = baselines.make("residual_vibration_input", hoist, iterations=1, move_time=7.0)
    obs, _ = hoist.reset(options={"distance": 1.5, "initial_length": 2.0, "target_length": 1.5})
    with pytest.raises(ValueError, match="beyond max_speed=0.3 m/s"):
        policy.predict(obs, episode_start=np.ones(1, bool))
    assert make_params("paper000").max_speed == 0.3
