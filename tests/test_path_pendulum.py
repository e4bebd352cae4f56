import math

import gymnasium as gym
import numpy as np
import pytest
from env_checks import assert_checkers_pass, assert_vector_env_equals_single_envs
from scipy.integrate import solve_ivp

from crane_gym.models import path
from crane_gym.reward import expected_return

ID = "CraneGym/PathPendulum-v0"
G = 9.81


def _quintic_action(env, k):
    """Period-mean quintic path acceleration (paper 003, eq. 38) as a normalized action."""
    base = env.unwrapped
    p, dt, tf = base.params, base.dt, 2.0
    zd = [path.quintic_path(t, tf, p.path_angle)[1] for t in (k * dt, (k + 1) * dt)]
    return (zd[1] - zd[0]) / dt * p.radius / p.max_accel


@pytest.mark.parametrize("sign", [1, -1])
def test_checkers_pass_without_warnings(sign):
    env = gym.make(ID, params={"length_sign": sign})
    assert_checkers_pass(env)


@pytest.mark.parametrize("sign", [1, -1])
def test_path_and_string_length_follow_paper_003(sign):
    p = path.PathPendulumParams(length_sign=sign)
    z = np.linspace(0.0, math.pi, 2001)
    pos, _, _ = path.head_kinematics(z, 0.0, 0.0, p.radius)
    # eqs. 40-41: r_x = 2R sin^2(zeta/2), r_y = 2R sin(zeta/2) cos(zeta/2); a semicircle to (2R, 0).
    np.testing.assert_allclose(pos[:, 0], 2 * p.radius * np.sin(z / 2) ** 2, atol=1e-15)
    np.testing.assert_allclose(pos[:, 1], 2 * p.radius * np.sin(z / 2) * np.cos(z / 2), atol=1e-15)
    np.testing.assert_allclose(np.hypot(pos[:, 0] - p.radius, pos[:, 1]), p.radius, atol=1e-15)
    l, _, _ = path.string_length(z, 0.0, 0.0, p)
    np.testing.assert_allclose(l, p.base_length + sign * (pos[:, 0] + pos[:, 1]), atol=1e-15)
    # eq. 29 (sign +1): the length increases, then decreases; extreme R (1 + sqrt 2) at 3 pi / 4.
    k = int(np.argmax(sign * l))
    assert z[k] == pytest.approx(0.75 * math.pi, abs=2e-3)
    assert l[k] == pytest.approx(p.base_length + sign * p.radius * (1 + math.sqrt(2)), abs=1e-9)
    assert l[-1] == pytest.approx(p.base_length + sign * 2 * p.radius)
    # eqs. 42-45 (and l', l'') against finite differences along a moving path.
    t, h = np.linspace(0.1, 1.9, 7), 1e-5
    zeta = lambda t: path.quintic_path(t, 2.0, math.pi)  # noqa: E731
    for f in (
        lambda t: path.head_kinematics(*zeta(t), p.radius),
        lambda t: path.string_length(*zeta(t), p),
    ):
        for order in (1, 2):
            fd = (np.asarray(f(t + h)[order - 1]) - np.asarray(f(t - h)[order - 1])) / (2 * h)
            np.testing.assert_allclose(f(t)[order], fd, atol=1e-7)


def test_analytic_linearization_equals_finite_differences():
    rng = np.random.default_rng(0)
    for sign in (1, -1):
        p = path.PathPendulumParams(length_sign=sign)
        for _ in range(6):
            x, w, h = rng.uniform(-0.8, 0.8, 6), rng.uniform(-5, 5), 1e-6
            A, B = path.jacobian(x, w, p)
            f = lambda x, w, p=p: path.state_derivative(x, w, p)  # noqa: E731
            A_fd = np.column_stack([(f(x + h * e, w) - f(x - h * e, w)) / (2 * h) for e in np.eye(6)])
            np.testing.assert_allclose(A, A_fd, atol=1e-7)
            np.testing.assert_allclose(B, (f(x, w + h) - f(x, w - h)) / (2 * h), atol=1e-7)


def _drive(p, u, zeta_dot, active, dt):
    """The drive of the env docstring, written out again: zeta'' for a held period."""
    v = p.radius * zeta_dot
    if active:
        a = np.clip(u * p.max_accel, min((-p.max_speed - v) / dt, 0.0), max((p.max_speed - v) / dt, 0.0))
    else:
        a = np.clip(-v / dt, -p.max_accel, p.max_accel)
    return a / p.radius


@pytest.mark.parametrize("sign", [1, -1])
def test_agrees_with_a_cartesian_constrained_particle_reference(sign):
    """Reference: the payload as a 3D point on a string of prescribed length l(t) to a head
    on the prescribed path, the string force from the length constraint (index-1 DAE),
    solved with solve_ivp; independent of the angle equations. Over the 2 s move (quintic
    plus random input) and 30 s after."""
    env = gym.make(ID, params={"length_sign": sign}, task={"time_limit": 33.0}).unwrapped
    env.reset(seed=0, options={"initial_swing": (0.1, -0.05), "initial_swing_rate": (0.0, 0.2)})
    p, dt, R, l0 = env.params, env.dt, env.params.radius, env.params.base_length
    rng = np.random.default_rng(1)

    def rhs(_, z, zdd):
        pv, vv, ze, zd = z[:3], z[3:6], z[6], z[7]
        head = R * np.array([1 - math.cos(ze), math.sin(ze), 0.0])
        head_v = R * zd * np.array([math.sin(ze), math.cos(ze), 0.0])
        head_a = R * np.array(
            [math.sin(ze) * zdd + math.cos(ze) * zd**2, math.cos(ze) * zdd - math.sin(ze) * zd**2, 0.0]
        )
        c = 1 - math.cos(ze) + math.sin(ze)
        c1, c2 = math.sin(ze) + math.cos(ze), math.cos(ze) - math.sin(ze)
        l, ld, ldd = l0 + sign * R * c, sign * R * c1 * zd, sign * R * (c1 * zdd + c2 * zd**2)
        d, dv = pv - head, vv - head_v
        # a = g + lam d, with |d|^2 = l^2: d.(a - head_a) + |dv|^2 = l l'' + l'^2.
        grav = np.array([0.0, 0.0, -G])
        lam = (l * ldd + ld**2 - dv @ dv - d @ (grav - head_a)) / (l * l)
        return np.concatenate((vv, grav + lam * d, [zd, zdd]))

    s = env.state_dict()
    z = np.array([s["payload_x"], s["payload_y"], s["payload_z"], s["payload_x_dot"], s["payload_y_dot"]])
    z = np.concatenate((z, [s["payload_z_dot"], 0.0, 0.0]))

    def angles(z):
        d = z[:3] - R * np.array([1 - math.cos(z[6]), math.sin(z[6]), 0.0])
        return math.atan2(-d[0], -d[2]), math.asin(-d[1] / np.linalg.norm(d))

    worst, moving = 0.0, 110  # the move, then the brake's stop; afterwards the head rests
    for k in range(moving):
        u = float(np.float32(np.clip(_quintic_action(env, k) + 0.05 * rng.standard_normal(), -1, 1)))
        zdd = _drive(p, u, z[7], k * dt < 2.0 - 1e-9, dt)
        z = solve_ivp(rhs, (0, dt), z, args=(zdd,), method="DOP853", rtol=1e-11, atol=1e-12).y[:, -1]
        env.step(np.array([u], dtype=np.float32))
        s = env.state_dict()
        worst = max(worst, abs(s["alpha"] - angles(z)[0]), abs(s["beta"] - angles(z)[1]))
        assert s["path_angle"] == pytest.approx(z[6], abs=1e-9)
    assert abs(z[7]) < 1e-12 and abs(s["path_angle_dot"]) < 1e-12
    steps = env.core.max_steps - moving
    ref = solve_ivp(
        rhs, (0, steps * dt), z, args=(0.0,), method="DOP853", rtol=1e-11, atol=1e-12,
        t_eval=dt * np.arange(1, steps + 1),
    )  # fmt: skip
    for k in range(steps):
        env.step(np.array([1.0], dtype=np.float32))  # ignored: the drive holds the head
        s = env.state_dict()
        a, b = angles(ref.y[:, k])
        worst = max(worst, abs(s["alpha"] - a), abs(s["beta"] - b))
    assert s["time"] == pytest.approx(33.0)
    assert worst < 1e-6  # measured 3e-8 (sign +1) and 1.1e-7 rad (sign -1); the issue asks 1e-4


@pytest.mark.parametrize("sign", [1, -1])
def test_payload_energy_changes_by_the_string_tensions_work(sign):
    p = path.PathPendulumParams(length_sign=sign)

    def zdd(t):
        return float(path.quintic_path(t, 2.0, p.path_angle)[2]) if t < 2.0 else 0.0

    def rhs(t, y):
        s = y[:6]
        pos, vel = path.payload_kinematics(s, p)
        u = (pos - np.append(path.head_kinematics(s[0], s[1], 0.0, p.radius)[0], 0.0)) / np.linalg.norm(
            pos - np.append(path.head_kinematics(s[0], s[1], 0.0, p.radius)[0], 0.0)
        )
        power = -path.string_tension(s, zdd(t), p) * (u @ vel)
        return np.append(path.state_derivative(s, zdd(t), p), power)

    def energy(s):
        pos, vel = path.payload_kinematics(s, p)
        return p.payload_mass * (0.5 * vel @ vel + G * pos[2])

    y0 = np.array([0.0, 0.0, 0.05, 0.0, -0.03, 0.1, 0.0])
    t_eval = np.linspace(0.0, 6.0, 121)
    sol = solve_ivp(rhs, (0.0, 6.0), y0, method="DOP853", rtol=1e-11, atol=1e-13, t_eval=t_eval)
    e = np.array([energy(sol.y[:6, i]) for i in range(len(t_eval))])
    work = sol.y[6]
    assert np.max(np.abs(work)) > 1e-3  # the string does real work while its length changes
    np.testing.assert_allclose(e - e[0], work, atol=1e-8 * np.max(np.abs(work)) + 1e-12)
    # Once the head is at rest the string length is fixed and the tension does no work.
    after = t_eval >= 2.0
    assert np.ptp(e[after]) < 1e-9 * np.max(np.abs(work))


def test_the_drive_stops_obeying_at_the_move_time_and_the_residual_swing_stays():
    env = gym.make(ID)
    obs, info = env.reset(seed=0)
    assert obs[8] == pytest.approx(2.0)
    amps, infos = [], []
    for k in range(env.unwrapped.core.max_steps):
        u = _quintic_action(env, k) if k < 100 else 1.0
        obs, reward, terminated, truncated, info = env.step(np.array([u], dtype=np.float32))
        amps.append(info["swing_amplitude"])
        infos.append((obs, reward))
    assert truncated and not terminated  # the nominal input leaves a residual vibration
    s = env.unwrapped.state_dict()
    assert s["path_angle"] == pytest.approx(math.pi, abs=1e-7)
    assert abs(s["path_angle_dot"]) == 0.0 and s["rope_length"] == pytest.approx(0.65)
    assert abs(obs[0]) < 1e-6 and obs[8] == 0.0
    # The residual amplitude (paper 003's nominal response) is constant once the head rests.
    np.testing.assert_allclose(amps[100:], amps[100], rtol=1e-7)
    assert math.degrees(amps[100]) == pytest.approx(12.384, abs=1e-3)
    # The one reward: its sum is the closed form of crane_gym.reward.
    pot = lambda e, a, l: -(abs(e) + l * a) / env.unwrapped.params.max_speed  # noqa: E731
    total = sum(r for _, r in infos)
    phi0, phi1 = pot(math.pi * 0.075, 0.0, 0.5), pot(obs[0], amps[-1], 0.65)
    assert total == pytest.approx(expected_return(phi0, phi1, 10.0), abs=1e-6)


def test_vector_env_equals_single_envs():
    kw = {"params": {"length_sign": -1}, "task": {"move_time_range": (1.5, 3.0)}}
    venv, _ = assert_vector_env_equals_single_envs(ID, steps=200, action_scale=0.3, **kw)
    _, vinfo = venv.reset(seed=7)
    assert len(set(vinfo["task"]["move_time"])) == 3


def test_determinism_and_bad_input():
    def roll():
        env = gym.make(ID, task={"move_time_range": (1.0, 4.0), "max_distance": 3.0})
        env.reset(seed=4)
        return np.array([env.step(np.array([0.2], np.float32))[0] for _ in range(150)])

    np.testing.assert_array_equal(roll(), roll())
    env = gym.make(ID)
    with pytest.raises(ValueError, match="'move_time' must be in"):
        env.reset(options={"move_time": 20.0})
    with pytest.raises(ValueError, match="must be a number"):
        env.reset(options={"move_time": "soon"})
    with pytest.raises(ValueError, match="unknown reset option.*target"):
        env.reset(options={"target": (1.0, 0.0)})
    with pytest.raises(ValueError, match="'initial_swing' must be a pair"):
        env.reset(options={"initial_swing": 0.1})
    with pytest.raises(ValueError, match=r"shape \(1,\)"):
        env.reset(seed=0)
        env.step(np.zeros(2, np.float32))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan], np.float32))
    with pytest.raises(ValueError, match="length_sign must be \\+1 or -1"):
        gym.make(ID, params={"length_sign": 0})
    with pytest.raises(ValueError, match="too short.*need base_length > 0.19"):
        gym.make(ID, params={"base_length": 0.15, "length_sign": -1})
    with pytest.raises(ValueError, match="unknown parameter.*rope_length"):
        gym.make(ID, params={"rope_length": 1.0})
    with pytest.raises(ValueError, match="radius must be a finite real number > 0"):
        gym.make(ID, params={"radius": -0.1})
    with pytest.raises(ValueError, match="move_time_range must satisfy"):
        gym.make(ID, task={"move_time_range": (3.0, 1.0)})
