"""Paper 001's controller: the printed gains, poles and observer, the redesign's algebra
(Theorem I), and the policy in closed loop against an independent sampled-data simulation."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.signal import cont2discrete

import baselines
import crane_gym
from baselines.lqr_redesign import (
    LQRDigitalRedesign,
    bilinear_inverse,
    bilinear_redesign,
    continuous_lqr,
    discrete_lqr,
    minimal_order_observer,
    paper_model,
    tustin,
)
from crane_gym.models import make_params

Q = np.diag([1.0, 10.0, 0.0, 0.0])
R = np.array([[0.02]])

#: g / l = 32.67 (9.8 / 0.3 rounded), 1 / l = 1 / 0.3: gives the printed F.
MODEL_F = {"rope_length": 0.3, "gravity": 0.3 * 32.67}
#: g / l = 32.67, 1 / l = 3.333 (rounded): gives the printed poles, Fbar and observer.
MODEL_ROUNDED = {"rope_length": 1.0 / 3.333, "gravity": 32.67 / 3.333}

PAPER_F = np.array([7.07106781, 20.1807096, 6.57734314, 1.68483177])
#: The LQR gain of MODEL_ROUNDED (not printed; it gives the printed poles and Fbar).
F_ROUNDED = [7.07106781, 20.1805427, 6.57710349, 1.68489296]
PAPER_POLES = np.array([-1.14638441 + 1.23337767j, -4.94994146 + 7.54752452j])
PAPER_FBAR = {
    0.005: [7.29686008, 20.6787145, 6.80536472, 1.79039149],
    0.007: [7.39324599, 20.8902286, 6.90265160, 1.83477733],
}
#: 3 ms as printed: [7.20402454, 20.43701, 6.711577828, 1.7428542]; the last three with a
#: digit dropped or doubled, read here as 20.4743701, 6.71157828, 1.74728542.
PAPER_FBAR_3MS_READ = [7.20402454, 20.4743701, 6.71157828, 1.74728542]
#: 10 ms, printed truncated to these decimals.
PAPER_FBAR_10MS = [(7.5448, 4), (21.2217, 4), (7.055, 3), (1.9038, 4)]


def model(overrides: dict) -> tuple[np.ndarray, np.ndarray]:
    return paper_model(make_params("paper001", overrides))


def upper_poles(A: np.ndarray, B: np.ndarray, F: np.ndarray) -> np.ndarray:
    ev = np.linalg.eigvals(A - B @ np.atleast_2d(F))
    ev = ev[ev.imag > 0]
    return ev[np.argsort(-ev.real)]


def test_design_model_is_paper_eq_34():
    A, B = model(MODEL_F)
    expected_A = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0], [0, -32.67, 0, 0]])
    np.testing.assert_allclose(A, expected_A, atol=1e-12)
    np.testing.assert_allclose(B.ravel(), [0, 0, 1, 1 / 0.3], atol=1e-12)


def test_continuous_gain_matches_paper_to_printed_digits():
    F = continuous_lqr(*model(MODEL_F), Q, R).ravel()
    np.testing.assert_allclose(F, PAPER_F, rtol=1e-8, atol=0)
    # F[0] = sqrt(q_r / R) whatever the model.
    assert F[0] == pytest.approx(math.sqrt(50.0), rel=1e-12)


def test_plain_g_over_l_misses_the_printed_gain():
    # 9.8 / 0.3 unrounded (or the preset's 9.81) moves F[1] in its 5th digit.
    for g in (9.8, 9.81):
        F = continuous_lqr(*model({"rope_length": 0.3, "gravity": g}), Q, R).ravel()
        assert abs(F[1] - PAPER_F[1]) > 1e-4


def test_closed_loop_poles_from_the_rounded_model():
    A, B = model(MODEL_ROUNDED)
    F = continuous_lqr(A, B, Q, R)
    np.testing.assert_allclose(F.ravel(), F_ROUNDED, rtol=1e-8)
    poles = upper_poles(A, B, F)
    # Three of the four printed numbers to all digits ...
    assert poles[0].imag == pytest.approx(PAPER_POLES[0].imag, abs=1e-8)
    assert poles[1] == pytest.approx(PAPER_POLES[1], abs=1e-8)
    # ... and the fourth with one misprinted digit: -1.14648441, printed -1.14638441.
    assert poles[0].real == pytest.approx(PAPER_POLES[0].real - 1e-4, abs=1e-8)
    # With the printed F's own model the poles miss in the 4th-5th digit.
    A_f, B_f = model(MODEL_F)
    assert np.max(np.abs(upper_poles(A_f, B_f, PAPER_F) - PAPER_POLES)) > 1e-4


@pytest.mark.parametrize("T", sorted(PAPER_FBAR))
def test_redesigned_gain_matches_paper(T):
    A, B = model(MODEL_ROUNDED)
    Fbar = bilinear_redesign(A, B, continuous_lqr(A, B, Q, R), T, "paper").ravel()
    np.testing.assert_allclose(Fbar, PAPER_FBAR[T], rtol=1e-8)


def test_redesigned_gain_3ms_and_10ms():
    A, B = model(MODEL_ROUNDED)
    F = continuous_lqr(A, B, Q, R)
    np.testing.assert_allclose(bilinear_redesign(A, B, F, 0.003).ravel(), PAPER_FBAR_3MS_READ, rtol=1e-8)
    Fbar = bilinear_redesign(A, B, F, 0.010).ravel()
    for ours, (printed, decimals) in zip(Fbar, PAPER_FBAR_10MS):
        assert math.floor(ours * 10**decimals) == round(printed * 10**decimals)


def test_printed_redesign_uses_a_plus_bf():
    # The printed gains grow with T: the formula was applied to A + B F with the F of
    # u = -F x. The consistent redesign shrinks and is the optimal discrete gain.
    A, B = model(MODEL_ROUNDED)
    F = continuous_lqr(A, B, Q, R)
    for T in (0.003, 0.005, 0.007, 0.010):
        paper = bilinear_redesign(A, B, F, T, "paper").ravel()
        consistent = bilinear_redesign(A, B, F, T, "consistent").ravel()
        optimal = discrete_lqr(A, B, Q, R, T).ravel()
        assert np.all(paper > F.ravel())
        assert consistent[0] < F[0, 0]
        # consistent - optimal is O(T^2) (1.2e-4 at 3 ms, 1.3e-3 at 10 ms); paper's 3.7-13 %
        np.testing.assert_allclose(consistent, optimal, rtol=15 * T**2)
        assert np.min(np.abs(paper / optimal - 1)) > 10 * T


@pytest.mark.parametrize("convention", ["paper", "consistent"])
def test_theorem_one_maps_poles_and_inverts(convention):
    A, B = model(MODEL_ROUNDED)
    F = continuous_lqr(A, B, Q, R)
    sign = 1.0 if convention == "paper" else -1.0
    for T in (0.003, 0.01, 0.05):
        Fbar = bilinear_redesign(A, B, F, T, convention)
        Psi, Gamma = tustin(A, B, T)
        # eq. 21: Psi + Gamma Fbar (the paper's sign) is the Tustin image of A + B F.
        lam = np.linalg.eigvals(A + sign * B @ F)
        mapped = (1 + T * lam / 2) / (1 - T * lam / 2)
        got = np.linalg.eigvals(Psi + sign * Gamma @ Fbar)
        np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(mapped), rtol=1e-10, atol=1e-12)
        # eq. 26c recovers F.
        np.testing.assert_allclose(bilinear_inverse(A, B, Fbar, T, convention), F, rtol=1e-10)
    # eq. 30: the series to T^2 is third-order accurate.
    Acl = A + sign * B @ F
    errors = []
    for T in (0.004, 0.002):
        series = F + T / 2 * F @ Acl + T**2 / 4 * F @ Acl @ Acl
        errors.append(np.max(np.abs(bilinear_redesign(A, B, F, T, convention) - series)))
    assert 6.0 < errors[0] / errors[1] < 10.0


def test_observer_matches_paper():
    A, B = model(MODEL_ROUNDED)
    obs = minimal_order_observer(A, B, (-10.0, -10.0))
    np.testing.assert_allclose(obs.A_hat, -10 * np.eye(2), atol=1e-9)
    np.testing.assert_allclose(obs.B_hat, [[-100, 0], [0, -132.67]], atol=1e-9)
    # printed [1, 33.333]: it is [1, 1/l], as the printed discrete J_D confirm.
    np.testing.assert_allclose(obs.J_hat.ravel(), [1, 3.333], atol=1e-9)
    np.testing.assert_allclose(obs.C_hat, [[0, 0], [0, 0], [1, 0], [0, 1]])
    np.testing.assert_allclose(obs.D_hat, [[1, 0], [0, 1], [10, 0], [0, 10]], atol=1e-9)
    printed = {  # A_D diagonal, B_D diagonal, J_D (4-5 decimals, some truncated)
        0.003: (0.9704, (-0.2955, -0.3921), (0.00295, 0.00985)),
        0.005: (0.9512, (-0.4877, -0.6470), (0.00487, 0.01625)),
        0.007: (0.9323, (-0.6760, None), (0.00676, 0.02253)),  # B_D[1,1] printed -0.6760: -0.8969
        0.010: (0.9048, (-0.9516, -1.2625), (0.00951, 0.03172)),
    }
    for T, (a_d, b_d, j_d) in printed.items():
        d = obs.discretized(T)
        np.testing.assert_allclose(d.A_hat, a_d * np.eye(2), atol=1e-4)
        assert d.B_hat[0, 0] == pytest.approx(b_d[0], abs=1e-4)
        if b_d[1] is not None:
            assert d.B_hat[1, 1] == pytest.approx(b_d[1], abs=1e-4)
        assert abs(d.B_hat[0, 1]) < 1e-12 and abs(d.B_hat[1, 0]) < 1e-12
        np.testing.assert_allclose(d.J_hat.ravel(), j_d, atol=1e-5)
    assert obs.discretized(0.007).B_hat[1, 1] == pytest.approx(-0.8969, abs=1e-4)


def test_sampled_loops_are_stable_with_observer():
    A, B = model(MODEL_ROUNDED)
    F = continuous_lqr(A, B, Q, R)
    C = np.eye(2, 4)
    for T in (0.003, 0.005, 0.007, 0.010):
        Phi, Gam, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), T)
        ob = minimal_order_observer(A, B).discretized(T)
        for K in (bilinear_redesign(A, B, F, T, "paper"), discrete_lqr(A, B, Q, R, T)):
            # x(k+1) = Phi x - Gam K (C_hat m + D_hat C x); m(k+1) = A_D m + B_D C x - J_D K x_hat
            KD, KC = K @ ob.D_hat @ C, K @ ob.C_hat
            top = np.hstack([Phi - Gam @ KD, -Gam @ KC])
            bottom = np.hstack([ob.B_hat @ C - ob.J_hat @ KD, ob.A_hat - ob.J_hat @ KC])
            assert np.max(np.abs(np.linalg.eigvals(np.vstack([top, bottom])))) < 1.0


def make_env(dt: float, **kw) -> gym.Env:
    return gym.make("CraneGym/Crane1D-v0", preset="paper001", dt=dt, **kw)


def test_registry_and_gains():
    env = make_env(0.005, params=MODEL_ROUNDED)
    policy = baselines.make("lqr_digital_redesign", env, sample_time=0.005)
    assert isinstance(policy, LQRDigitalRedesign)
    np.testing.assert_allclose(policy.discrete_gain, PAPER_FBAR[0.005], rtol=1e-8)
    np.testing.assert_allclose(policy.continuous_gain, F_ROUNDED, rtol=1e-8)
    optimal = baselines.make("lqr_digital_redesign", env, design="discrete")
    A, B = policy.A, policy.B
    np.testing.assert_allclose(optimal.discrete_gain, discrete_lqr(A, B, Q, R, 0.005).ravel())
    # nominal overrides replace the env's parameters in the design
    other = baselines.make("lqr_digital_redesign", env, nominal=MODEL_F)
    np.testing.assert_allclose(other.continuous_gain, PAPER_F, rtol=1e-8)


def test_bad_options():
    env = make_env(0.005)
    with pytest.raises(ValueError, match="whole multiple"):
        LQRDigitalRedesign(env, sample_time=0.007)
    with pytest.raises(ValueError, match="sample_time"):
        LQRDigitalRedesign(env, sample_time=-0.01)
    with pytest.raises(ValueError, match="design"):
        LQRDigitalRedesign(env, design="tustin")
    with pytest.raises(ValueError, match="redesign_convention"):
        LQRDigitalRedesign(env, redesign_convention="other")
    with pytest.raises(ValueError, match="observation"):
        LQRDigitalRedesign(env).predict(np.zeros(3))


def test_uses_only_position_and_angle_and_holds_the_command():
    env = make_env(0.005)
    a = LQRDigitalRedesign(env, sample_time=0.01)
    b = LQRDigitalRedesign(env, sample_time=0.01)
    obs, _ = env.reset(options={"distance": 0.6})
    rng = np.random.default_rng(0)
    actions = []
    for k in range(60):
        act_a, _ = a.predict(obs, episode_start=np.array([k == 0]))
        garbled = obs.copy()
        garbled[[1, 3]] = rng.normal(size=2)  # the velocity entries are not used
        act_b, _ = b.predict(garbled, episode_start=np.array([k == 0]))
        assert act_a == act_b
        actions.append(float(act_a[0]))
        obs, *_ = env.step(act_a)
    actions = np.array(actions)
    assert np.all(actions[0::2] == actions[1::2])  # held over two env steps
    assert len(set(actions[0::2])) > 20


def test_closed_loop_equals_independent_sampled_data_simulation():
    """On the acceleration drive (the design model itself) a 1 cm step must follow the
    linear sampled-data loop of plant, observer and gain computed here from scratch."""
    T, d, n = 0.01, 0.01, 500
    params = {**MODEL_F, "max_accel": 50.0, "max_speed": 5.0}
    task = {"position_tolerance": 1e-9, "time_limit": 30.0}
    env = make_env(T, params=params, actuator="acceleration", task=task)
    policy = LQRDigitalRedesign(env)
    obs, _ = env.reset(options={"distance": d})
    xs = []
    for k in range(n):
        act, _ = policy.predict(obs, episode_start=np.array([k == 0]))
        obs, *_ = env.step(act)
        xs.append([obs[0], obs[2]])
    xs = np.array(xs)

    A, B = model(MODEL_F)
    Phi, Gam, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), T)
    ob = minimal_order_observer(A, B).discretized(T)
    K = bilinear_redesign(A, B, continuous_lqr(A, B, Q, R), T)
    x = np.array([-d, 0.0, 0.0, 0.0])
    m = -ob.L @ x[:2]
    ref = []
    for _ in range(n):
        y = x[:2]
        u = -(K @ (ob.C_hat @ m + ob.D_hat @ y)).item()
        m = ob.A_hat @ m + ob.B_hat @ y + ob.J_hat[:, 0] * u
        x = Phi @ x + Gam[:, 0] * u
        ref.append(x[:2].copy())
    ref = np.array(ref)
    assert np.max(np.abs(xs[:, 0] - ref[:, 0])) < 2e-3 * d
    assert np.max(np.abs(xs[:, 1] - ref[:, 1])) < 2e-3 * np.max(np.abs(ref[:, 1]))
    assert abs(xs[-1, 0]) < 0.01 * d


def test_force_drive_step_settles_without_error():
    env = make_env(0.01, task={"time_limit": 12.0})
    policy = LQRDigitalRedesign(env)
    obs, _ = env.reset(options={"distance": 0.6})
    terminated = truncated = False
    k, max_swing = 0, 0.0
    while not (terminated or truncated):
        act, _ = policy.predict(obs, episode_start=np.array([k == 0]))
        obs, _, terminated, truncated, info = env.step(act)
        max_swing = max(max_swing, abs(float(obs[2])))
        k += 1
    assert terminated and info["is_success"]
    assert k * 0.01 < 6.0
    # the linear loop predicts 7.1 deg of swing for a 0.6 m step
    assert 6.0 < math.degrees(max_swing) < 8.0


@pytest.mark.parametrize(
    "actuator, design_model",
    [("velocity", "paper"), ("acceleration", "paper"), ("force", "actuator"), ("velocity", "actuator")],
)
def test_other_drives_and_design_models_settle(actuator, design_model):
    env = make_env(0.01, actuator=actuator, task={"time_limit": 15.0})
    policy = LQRDigitalRedesign(env, design_model=design_model)
    if design_model == "actuator":
        assert not np.allclose(policy.A, paper_model(env.unwrapped.params)[0])
        np.testing.assert_allclose(np.linalg.eigvals(policy.observer.A_hat), np.exp(-10 * 0.01), rtol=1e-6)
    result = crane_gym.evaluate(policy, env, n_episodes=1, options={"distance": 0.3}).episodes[0]
    assert result["success"] and result["transport_time"] < 6.0
