"""Operating conditions (``conditions=``): each part against physics or against its own
definition on a twin env without it, the fast path against the reference, vector envs
against single envs, both backends, the robust ids, and bad specs."""

from __future__ import annotations

import itertools
import math

import gymnasium as gym
import numpy as np
import pytest

import crane_gym  # noqa: F401  (registers the envs)
from crane_gym.conditions import AIR_DENSITY, parse_conditions
from crane_gym.conditions.parts import Gusty
from crane_gym.registration import ROBUST_IDS
from tests.test_fast_path import _assert_same, _assert_same_state, _loose

WIND_5 = {"speed": 5.0}
ROBUST_CASES = [
    ("CraneGym/Crane1DRobust-v0", {}),
    ("CraneGym/Crane2DRobust-v0", {}),
    ("CraneGym/HoistCraneRobust-v0", {}),
    ("CraneGym/HoistCrane-v0", {"axes": 2, "conditions": "robust"}),
    ("CraneGym/Crane1D-v0", {"conditions": {"randomize": {"payload_mass": (30.0, 90.0)}, "wind": WIND_5}}),
]


def _ids(case):
    env_id, kwargs = case
    return env_id.split("/")[1] + ("-" + "-".join(kwargs) if kwargs else "")


def _still(env):
    return np.zeros(env.action_space.shape, np.float32)


# -- the fast path, vector envs -------------------------------------------------------------------
@pytest.mark.parametrize("case", ROBUST_CASES, ids=_ids)
def test_fast_equals_reference_under_conditions(case):
    env_id, kwargs = case
    envs = [
        gym.make_vec(env_id, num_envs=5, vectorization_mode="vector_entry_point", fast=fast, **kwargs)
        for fast in (True, False)
    ]
    assert envs[0].unwrapped.core.fast is not None and envs[1].unwrapped.core.fast is None
    # Kernels with the branch-free sine and cosine agree with the reference to rounding.
    loose = _loose(envs[0])
    outs = [env.reset(seed=11) for env in envs]
    _assert_same(outs[0], outs[1], "reset", loose)
    rng = np.random.default_rng(0)
    for k in range(150):
        actions = rng.uniform(-1, 1, envs[0].action_space.shape).astype(np.float32)
        outs = [env.step(actions) for env in envs]
        _assert_same(outs[0], outs[1], f"step {k}", loose)
        _assert_same_state(*(env.unwrapped.core.state for env in envs), f"state after step {k}", loose)


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_vector_env_equals_single_envs_under_conditions(mode):
    """Sub-env i seeded s + i draws its task, its parameters and every step's noise from its
    own generator, as a single env seeded s + i does, through autoresets."""
    env_id, n = "CraneGym/Crane1DRobust-v0", 3
    vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", autoreset_mode=mode)
    singles = [gym.make(env_id) for _ in range(n)]
    obs, _ = vec.reset(seed=5)
    for i, env in enumerate(singles):
        o, _ = env.reset(seed=5 + i)
        np.testing.assert_array_equal(obs[i], o)
    rng = np.random.default_rng(2)
    pending = [False] * n
    ended = 0
    for _ in range(700):
        actions = np.sign(rng.uniform(-1, 1, vec.action_space.shape)).astype(np.float32)
        obs, reward, term, trunc, info = vec.step(actions)
        for i, env in enumerate(singles):
            if pending[i]:  # NEXT_STEP: this step is the sub-env's reset
                o, _ = env.reset()
                pending[i] = False
                np.testing.assert_array_equal(obs[i], o)
                continue
            o, r, te, tr, _ = env.step(actions[i])
            done = te or tr
            if done and mode == "SameStep":
                np.testing.assert_array_equal(info["final_obs"][i], o)
                o, _ = env.reset()
            elif done:
                pending[i] = True
            ended += done
            np.testing.assert_array_equal(obs[i], o)
            assert reward[i] == r and term[i] == te and trunc[i] == tr
    assert ended >= 3  # bang-bang actions end episodes at the swing limit


# -- randomized parameters --------------------------------------------------------------------------
def test_randomized_parameters_are_drawn_per_episode_reproducibly():
    spec = {"randomize": {"payload_mass": (30.0, 120.0), "rope_length": (1.2, 2.2)}}
    env = gym.make("CraneGym/Crane1D-v0", actuator="force", conditions=spec)
    draws = []
    for seed in (0, 0, 1):
        _, info = env.reset(seed=seed)
        truth, nominal = env.unwrapped.params, env.unwrapped.nominal_params
        assert (nominal.payload_mass, nominal.rope_length) == (60.0, 1.628)
        assert 30.0 <= truth.payload_mass <= 120.0 and 1.2 <= truth.rope_length <= 2.2
        assert info["task"]["payload_mass"] == truth.payload_mass
        assert info["task"]["rope_length"] == truth.rope_length
        draws.append((truth.payload_mass, truth.rope_length))
    assert draws[0] == draws[1] != draws[2]
    # The observation shows the rope length, never the mass.
    names = env.unwrapped.observation_names
    assert "rope_length" in names and not any("mass" in n for n in names)
    obs, _ = env.reset(seed=0)
    assert obs[names.index("rope_length")] == np.float32(draws[0][1])


def test_a_vector_env_draws_per_crane_and_the_nominal_never_changes():
    spec = {"randomize": {"payload_mass": (30.0, 120.0)}}
    vec = gym.make_vec("CraneGym/Crane1D-v0", num_envs=4, vectorization_mode="vector_entry_point",
                       actuator="force", conditions=spec)  # fmt: skip
    nominal = vec.unwrapped.nominal_params
    seen = []
    for seed in (0, 1):
        _, info = vec.reset(seed=seed)
        masses = [p.payload_mass for p in vec.unwrapped.params]
        assert len(set(masses)) == 4 and all(30.0 <= m <= 120.0 for m in masses)
        np.testing.assert_array_equal(info["task"]["payload_mass"], masses)
        # Sub-env i draws what a single env seeded seed + i draws.
        single = gym.make("CraneGym/Crane1D-v0", actuator="force", conditions=spec)
        for i, m in enumerate(masses):
            single.reset(seed=seed + i)
            assert single.unwrapped.params.payload_mass == m
        seen.append(masses)
        assert vec.unwrapped.nominal_params == nominal and nominal.payload_mass == 60.0
    assert seen[0] != seen[1]


def _swing_period(env, steps=400):
    """Period of the small free swing from the zero crossings of the swing angle [s]."""
    angles = []
    for _ in range(steps):
        env.step(_still(env))
        angles.append(env.unwrapped.state_dict()["theta"])
    a = np.array(angles)
    k = np.flatnonzero((a[:-1] < 0) & (a[1:] >= 0))
    t = (k + a[k] / (a[k] - a[k + 1])) * env.unwrapped.dt  # interpolated upward crossings
    return float(np.mean(np.diff(t)))


def test_a_drawn_rope_length_swings_at_its_own_period():
    env = gym.make("CraneGym/Crane1D-v0", conditions={"randomize": {"rope_length": (0.6, 2.8)}})
    for seed in range(3):
        env.reset(seed=seed, options={"distance": 0.0, "initial_swing": math.radians(1.0)})
        l, g = env.unwrapped.params.rope_length, env.unwrapped.params.gravity
        assert _swing_period(env) == pytest.approx(2 * math.pi * math.sqrt(l / g), rel=2e-3)


def _trajectory(env, seed, actions):
    env.reset(seed=seed, options={"distance": 2.0})
    out = []
    for u in actions:
        env.step(u)
        out.append(list(env.unwrapped.state_dict().values()))
    return np.array(out)


def test_the_mass_changes_the_motion_under_the_force_drive_only():
    actions = [np.array([0.3], np.float32)] * 40 + [np.array([-0.3], np.float32)] * 40
    spec = {"randomize": {"payload_mass": (30.0, 120.0)}}
    force = gym.make("CraneGym/Crane1D-v0", actuator="force", conditions=spec)
    a, b = _trajectory(force, 0, actions), _trajectory(force, 1, actions)
    assert np.max(np.abs(a - b)) > 0.05
    accel = gym.make("CraneGym/Crane1D-v0", conditions=spec)
    a, b = _trajectory(accel, 0, actions), _trajectory(accel, 1, actions)
    assert accel.unwrapped.params.payload_mass != accel.unwrapped.nominal_params.payload_mass
    np.testing.assert_array_equal(a, b)


def test_randomized_ranges_set_the_substeps_for_the_shortest_rope():
    env = gym.make("CraneGym/Crane1D-v0", conditions={"randomize": {"rope_length": (0.5, 3.0)}})
    short = gym.make("CraneGym/Crane1D-v0", params={"rope_length": 0.5})
    nominal = gym.make("CraneGym/Crane1D-v0")
    assert env.unwrapped.substeps == short.unwrapped.substeps > nominal.unwrapped.substeps


# -- wind and pushes ---------------------------------------------------------------------------------
WIND = {"speed": 12.0, "drag_area": 1.0}


def _settled_in_wind(env_id, damping, steps, options, wind=WIND, **kwargs):
    """An env held still in a steady ``wind`` from a hanging rest for ``steps`` periods,
    pivot damping ``damping`` settling it, and the tilt ``atan(F / (m g))`` it should
    settle at."""
    env = gym.make(
        env_id,
        params={"pivot_damping": damping},
        conditions={"wind": wind},
        task={"time_limit": 100.0},
        **kwargs,
    )
    env.reset(seed=0, options=options)
    for _ in range(steps):
        env.step(_still(env))
    p = env.unwrapped.params
    drag = 0.5 * AIR_DENSITY * wind["drag_area"] * wind["speed"] ** 2
    return env, math.atan(drag / (p.payload_mass * p.gravity))


@pytest.mark.parametrize("backend", ["analytic", "mujoco"])
def test_steady_wind_holds_the_payload_at_atan_drag_over_weight(backend):
    """From rest, hanging straight down, a steady wind swings the payload out; pivot damping
    settles it where drag, weight and rope balance, ``atan(F / (m g))`` downwind."""
    env, expected = _settled_in_wind("CraneGym/Crane1D-v0", 300.0, 800, {"distance": 0.0}, backend=backend)
    assert expected > math.radians(5)
    state = env.unwrapped.state_dict()
    # Downwind (+x) is a negative angle (theta is positive towards -x).
    assert state["theta"] == pytest.approx(-expected, abs=1e-3)
    assert abs(state["theta_dot"]) < 1e-4


@pytest.mark.parametrize("backend", ["analytic", "mujoco"])
def test_steady_wind_in_2d_blows_along_its_direction(backend):
    direction = math.radians(30.0)
    wind = {**WIND, "direction": direction}
    env, expected = _settled_in_wind(
        "CraneGym/Crane2D-v0", 300.0, 800, {"target": (0.0, 0.0)}, wind=wind, backend=backend
    )
    s = env.unwrapped.state_dict()
    # The payload hangs along m g + F: its offset from the pivot points downwind.
    tilt = math.acos(math.cos(s["alpha"]) * math.cos(s["beta"]))
    assert tilt == pytest.approx(expected, abs=1e-3)
    dx, dy = -math.sin(s["alpha"]) * math.cos(s["beta"]), -math.sin(s["beta"])
    assert math.atan2(dy, dx) == pytest.approx(direction, abs=1e-3)


def test_the_gust_process_has_the_configured_mean_spread_and_correlation_time():
    """Over a long run of 64 independent cranes the wind speed along its direction has the
    steady speed as its mean, the gust's variance, and the gust time as its correlation
    time (each within 5 %), and its innovations are white."""
    speed, gust, gust_time, dt = 4.0, 1.5, 2.0, 0.05
    spec = {"wind": {"speed": speed, "gust": gust, "gust_time": gust_time}}
    env = gym.make_vec(
        "CraneGym/Crane1D-v0",
        num_envs=64,
        vectorization_mode="vector_entry_point",
        conditions=spec,
        task={"time_limit": 1e4},
    )
    env.reset(seed=0, options={"distance": 5.0})  # far from the target: never settles
    layer = env.unwrapped.core.conditions
    still = np.zeros(env.action_space.shape, np.float32)
    winds = []
    for _ in range(6000):
        env.step(still)
        winds.append(speed + layer.part(Gusty).gust.copy())
    w = np.array(winds)  # (steps, cranes)
    g = w - speed
    assert np.mean(w) == pytest.approx(speed, rel=0.05)
    assert np.var(g) == pytest.approx(gust**2, rel=0.05)
    a = np.sum(g[1:] * g[:-1]) / np.sum(g[:-1] ** 2)
    assert -dt / math.log(a) == pytest.approx(gust_time, rel=0.05)
    innovation = (g[1:] - a * g[:-1]).ravel()
    assert abs(np.corrcoef(innovation[:-64], innovation[64:])[0, 1]) < 0.01


@pytest.mark.parametrize("backend", ["analytic", "mujoco"])
def test_a_push_changes_the_swing_rate_by_j_over_m_l(backend):
    impulse = 20.0
    env = gym.make(
        "CraneGym/Crane1D-v0", backend=backend, conditions={"push": {"rate": 1e4, "impulse": impulse}}
    )
    env.reset(seed=0, options={"distance": 0.0})
    env.step(_still(env))
    force = env.unwrapped.core.external_force[0, 0]
    assert abs(force) == pytest.approx(impulse / env.unwrapped.dt)
    p = env.unwrapped.params
    rate = env.unwrapped.state_dict()["theta_dot"]
    jump = -math.copysign(impulse / (p.payload_mass * p.rope_length), force)
    # The impulse is spread over one period: the swing rate a constant force gives from
    # rest, J/(m l) sin(w dt)/(w dt), is J/(m l) to 0.3 %.
    w_dt = p.omega * env.unwrapped.dt
    assert rate == pytest.approx(jump * math.sin(w_dt) / w_dt, rel=1e-4)
    assert rate == pytest.approx(jump, rel=5e-3)


def test_pushes_come_at_the_poisson_rate_in_random_directions():
    env = gym.make(
        "CraneGym/Crane2D-v0", conditions={"push": {"rate": 0.5, "impulse": 1.0}}, task={"time_limit": 1000.0}
    )
    env.reset(seed=0, options={"target": (5.0, 0.0)})  # far from the target: never settles
    forces = []
    for _ in range(20000):
        env.step(_still(env))
        forces.append(env.unwrapped.core.external_force[0, :2].copy())
    f = np.array(forces)
    hits = np.flatnonzero(np.linalg.norm(f, axis=1) > 0)
    expected = 20000 * (1 - math.exp(-0.5 * 0.05))
    assert len(hits) == pytest.approx(expected, rel=0.1)
    angles = np.arctan2(f[hits, 1], f[hits, 0])
    assert abs(np.mean(np.cos(angles))) < 0.1 and abs(np.mean(np.sin(angles))) < 0.1


# -- the sensor ------------------------------------------------------------------------------------
def _twin(spec, env_id="CraneGym/Crane1D-v0", **kwargs):
    """An env with ``conditions=spec`` and its twin without, reset alike."""
    envs = [gym.make(env_id, conditions=spec, **kwargs), gym.make(env_id, **kwargs)]
    for env in envs:
        env.reset(seed=0, options={"distance": 1.5, "initial_swing": math.radians(3.0)})
    return envs


def test_a_delayed_sensor_shows_the_observation_of_periods_ago():
    envs = _twin({"sensor": {"delay": 2}})
    shown, true = [], []
    for k in range(60):
        u = np.array([math.sin(k / 5.0)], np.float32)
        shown.append(envs[0].step(u)[0])
        true.append(envs[1].step(u)[0])
    np.testing.assert_array_equal(np.array(shown)[2:], np.array(true)[:-2])
    np.testing.assert_array_equal(envs[0].unwrapped.core.state, envs[1].unwrapped.core.state)


def test_the_reward_and_the_state_do_not_depend_on_the_sensor():
    sensor = {"angle_noise": 0.3, "angle_deadband": 0.5, "angle_quantization": 0.1, "position_noise": 0.01,
              "rate_noise": 1.0, "rope_length_error": 0.05, "delay": 2}  # fmt: skip
    envs = _twin({"sensor": sensor})
    rng = np.random.default_rng(0)
    for _ in range(200):
        u = rng.uniform(-1, 1, (1,)).astype(np.float32)
        a, b = envs[0].step(u), envs[1].step(u)
        assert a[1:4] == b[1:4]  # reward, terminated, truncated
        assert a[4]["position_error"] == b[4]["position_error"]
        np.testing.assert_array_equal(envs[0].unwrapped.core.state, envs[1].unwrapped.core.state)
        if a[2] or a[3]:
            break


def test_the_angle_dead_band_is_a_play_with_hysteresis_and_quantized():
    band, step = 0.5, 0.05
    envs = _twin({"sensor": {"angle_deadband": band, "angle_quantization": step}})
    theta = envs[0].unwrapped.observation_names.index("theta")
    half, q = math.radians(band) / 2, math.radians(step)
    held = math.radians(3.0)
    frozen = 0
    for _ in range(200):
        shown = envs[0].step(_still(envs[0]))[0][theta]
        true = float(envs[1].step(_still(envs[1]))[0][theta])
        held = min(max(held, true - half), true + half)
        assert shown == np.float32(round(held / q) * q)
        frozen += abs(true - held) > 1e-6
    assert frozen > 20  # the reading lags the swing through the band at every turn


def test_sensor_noise_has_the_given_spread_and_the_rope_length_a_per_episode_error():
    spec = {"sensor": {"angle_noise": 0.2, "position_noise": 0.01, "rope_length_error": 0.05}}
    envs = _twin(spec, task={"time_limit": 200.0})
    names = envs[0].unwrapped.observation_names
    diffs = []
    for _ in range(2000):
        diffs.append(envs[0].step(_still(envs[0]))[0] - envs[1].step(_still(envs[1]))[0])
    d = np.array(diffs, dtype=np.float64)
    assert np.std(d[:, names.index("theta")]) == pytest.approx(math.radians(0.2), rel=0.1)
    assert np.std(d[:, names.index("position_error")]) == pytest.approx(0.01, rel=0.1)
    bias = d[:, names.index("rope_length")]
    assert np.ptp(bias) < 1e-6 and abs(bias[0]) > 1e-4
    assert np.all(d[:, names.index("trolley_x_dot")] == 0.0)
    _, info = envs[0].reset(seed=1)
    assert info["task"]["rope_length_error"] != pytest.approx(bias[0], abs=1e-6)


def test_readings_saturate_at_the_observation_space():
    env = gym.make("CraneGym/Crane1D-v0", conditions={"sensor": {"position_noise": 1e3}})
    env.reset(seed=0)
    for _ in range(50):
        obs = env.step(_still(env))[0]
        assert env.observation_space.contains(obs)


# -- the drive --------------------------------------------------------------------------------------
def test_a_delayed_drive_applies_each_action_periods_later():
    envs = _twin({"drive": {"delay": 3}})
    actions = [np.array([math.sin(k / 4.0)], np.float32) for k in range(80)]
    late = [np.zeros(1, np.float32)] * 3 + actions[:-3]
    for u, v in zip(actions, late):
        np.testing.assert_array_equal(envs[0].step(u)[0], envs[1].step(v)[0])


def test_a_rate_limited_drive_ramps_the_action():
    rate, dt = 2.0, 0.05
    envs = _twin({"drive": {"rate_limit": rate}})
    applied = 0.0
    for k in range(80):
        u = np.array([1.0 if k < 40 else -1.0], np.float32)
        applied += float(np.clip(float(u[0]) - applied, -rate * dt, rate * dt))
        a = envs[0].step(u)[0]
        b = envs[1].step(np.array([applied], np.float64))[0]
        np.testing.assert_array_equal(a, b)
    assert envs[0].unwrapped.core.conditions.applied[0, 0] == -1.0  # 20 periods from +1 to -1


# -- observe ----------------------------------------------------------------------------------------
def test_observe_picks_quantities_by_name_and_the_space_follows():
    env = gym.make("CraneGym/Crane2D-v0", conditions={"observe": ["error", "swing_angle", "rope_length"]})
    assert env.unwrapped.observation_names == ("error_x", "error_y", "alpha", "beta", "rope_length")
    assert env.observation_space.shape == (5,)
    full = gym.make("CraneGym/Crane2D-v0")
    obs, _ = env.reset(seed=0)
    ref, _ = full.reset(seed=0)
    names = full.unwrapped.observation_names
    np.testing.assert_array_equal(obs, ref[[names.index(n) for n in env.unwrapped.observation_names]])
    np.testing.assert_array_equal(env.observation_space.high, full.observation_space.high[[0, 1, 4, 6, 8]])


# -- both backends, randomized ---------------------------------------------------------------------
def test_backends_agree_on_randomized_cranes():
    spec = {"randomize": {"payload_mass": (30.0, 120.0), "rope_length": (1.0, 2.5)}, "wind": {"speed": 6.0}}
    out = {}
    for backend in ("analytic", "mujoco"):
        env = gym.make("CraneGym/Crane1D-v0", actuator="force", backend=backend, conditions=spec)
        traj = []
        for seed in (0, 1):
            env.reset(seed=seed, options={"distance": 1.0})
            for k in range(100):
                env.step(np.array([0.5 if k < 30 else -0.3], np.float32))
                traj.append(list(env.unwrapped.state_dict().values()))
        out[backend] = np.array(traj)
    assert np.ptp(out["analytic"][:, 3]) > 0.05  # it swings
    np.testing.assert_allclose(out["mujoco"], out["analytic"], atol=1e-5)


# -- the robust ids ----------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", list(ROBUST_IDS.values()))
def test_robust_ids_pass_gymnasiums_checker(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.unwrapped.conditions.name == "robust"
    spec = env.unwrapped.conditions
    nominal = env.unwrapped.nominal_params
    assert spec.randomize["payload_mass"] == (0.5 * nominal.payload_mass, 2.0 * nominal.payload_mass)
    assert spec.wind and spec.push and spec.sensor.delay == 1 and spec.drive.delay == 1


def test_the_robust_1d_crane_drives_by_force():
    assert gym.make("CraneGym/Crane1DRobust-v0").unwrapped.actuator == "force"


# -- bad specs ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ({"gale": {}}, "unknown conditions key"),
        ({"wind": {"speed": -1.0}}, "wind.speed"),
        ({"wind": {"gusts": 1.0}}, "unknown conditions wind field"),
        ({"wind": {"gust_time": 0.0}}, "gust_time"),
        ({"randomize": {"payload_mass": (2.0, 1.0)}}, "low <= high"),
        ({"randomize": {"max_speed": (0.1, 0.2)}}, "cannot draw 'max_speed'"),
        ({"randomize": {"payload_mass": (-1.0, 10.0)}}, "payload_mass"),
        ({"sensor": {"delay": 1.5}}, "sensor.delay"),
        ({"sensor": {"angle_noise": float("nan")}}, "angle_noise"),
        ({"drive": {"rate_limit": 0.0}}, "rate_limit"),
        ({"observe": ["theta", "mass"]}, "does not observe"),
        ({"observe": "theta"}, "list of names"),
        ("stormy", "unknown conditions set"),
    ],
)
def test_bad_specs_are_refused_with_the_value_and_what_is_allowed(spec, match):
    with pytest.raises((ValueError, TypeError), match=match):
        gym.make("CraneGym/Crane1D-v0", conditions=spec)


def test_a_spec_with_nothing_in_it_changes_nothing():
    assert parse_conditions({}).empty
    env = gym.make("CraneGym/Crane1D-v0", conditions={})
    assert env.unwrapped.core.conditions is None


def test_non_finite_actions_are_refused_under_conditions():
    env = gym.make("CraneGym/Crane1DRobust-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan], np.float32))


def test_an_angle_reading_that_jumps_at_zero():
    """Paper 000's joystick sensor: the reading is ``theta + h/2 sign(theta)``."""
    jump = 0.6
    envs = _twin({"sensor": {"angle_jump": jump}})
    theta = envs[0].unwrapped.observation_names.index("theta")
    signs = set()
    for _ in range(80):
        shown = envs[0].step(_still(envs[0]))[0][theta]
        true = float(envs[1].step(_still(envs[1]))[0][theta])
        assert shown == np.float32(true + 0.5 * math.radians(jump) * np.sign(true))
        signs.add(np.sign(true))
    assert signs == {-1.0, 1.0}


PARTS = {
    "randomize": {"payload_mass": (30.0, 120.0), "rope_length": (0.8, 2.5)},
    "wind": {"speed": 3.0, "gust": 1.0, "direction": 0.3},
    "push": {"rate": 0.5, "impulse": 4.0},
    "sensor": {
        "angle_noise": 0.1,
        "angle_deadband": 0.2,
        "angle_quantization": 0.05,
        "rate_noise": 0.2,
        "position_noise": 0.002,
        "speed_noise": 0.002,
        "rope_length_error": 0.02,
        "delay": 1,
    },  # fmt: skip
    "drive": {"delay": 1, "rate_limit": 5.0},
    "observe": ["error", "trolley_speed", "swing_angle", "swing_rate", "rope_length"],
}
COMBINATIONS = [
    dict(combo) for k in range(1, len(PARTS) + 1) for combo in itertools.combinations(PARTS.items(), k)
]


@pytest.mark.parametrize("spec", COMBINATIONS, ids=lambda spec: "+".join(spec))
def test_every_combination_passes_gymnasiums_and_sb3s_checkers(spec):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make("CraneGym/Crane1D-v0", actuator="force", conditions=spec)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(gym.make("CraneGym/Crane1D-v0", actuator="force", conditions=spec), warn=False)


@pytest.mark.parametrize("env_id", ["CraneGym/Crane2D-v0", "CraneGym/HoistCrane-v0"])
def test_every_part_at_once_passes_the_checkers_on_the_other_cranes(env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    spec = {k: v for k, v in PARTS.items() if k != "randomize" or env_id.endswith("Crane2D-v0")}
    check_env(gym.make(env_id, conditions=spec).unwrapped, skip_render_check=True)
    sb3_check_env(gym.make(env_id, conditions=spec), warn=False)


def test_wind_on_the_flexible_rope_tilts_its_sling_downwind():
    """The massless sling carries the payload alone: at rest in a steady wind it hangs at
    ``atan(F / (m g))`` downwind, whatever the rope and hook above it do."""
    env, expected = _settled_in_wind("CraneGym/Crane1DFlexible-v0", 3.0, 1600, {"distance": 0.0})
    s = env.unwrapped.state_dict()
    sling = math.atan2(s["payload_x"] - s["hook_x"], s["hook_z"] - s["payload_z"])
    assert sling == pytest.approx(expected, abs=2e-3)


def test_a_randomized_flexible_rope_measures_on_its_own_length():
    env = gym.make("CraneGym/Crane1DFlexible-v0", conditions={"randomize": {"rope_length": (1.0, 2.5)}})
    env.reset(seed=0, options={"distance": 0.0})
    truth = env.unwrapped.params.rope_length
    state = env.unwrapped.state_dict()
    assert truth != 1.628
    # The payload hangs a rope length below the pivot, on the drawn rope.
    assert -state["payload_z"] == pytest.approx(truth, rel=1e-9)


@pytest.mark.parametrize("env_id", ["CraneGym/Crane1DRobust-v0", "CraneGym/HoistCraneRobust-v0"])
def test_a_pickled_env_under_conditions_goes_on_as_the_original(env_id):
    """The generators, the drawn plants, the gusts, the queues and the sensor's state travel
    with the env (SubprocVecEnv and checkpoints pickle it)."""
    import pickle

    env = gym.make(env_id)
    env.reset(seed=3)
    for _ in range(30):
        env.step(np.full(env.action_space.shape, 0.3, np.float32))
    twin = pickle.loads(pickle.dumps(env))
    for k in range(100):
        u = np.full(env.action_space.shape, math.sin(k / 7), np.float32)
        a, b = env.step(u), twin.step(u)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]
        if a[2] or a[3]:
            break


def test_wind_on_a_randomized_flexible_rope_takes_the_payload_velocity_of_its_own_rope():
    """The flexible rope measures its payload on its own MuJoCo model, so a drawn rope
    length changes its payload's velocity beyond the length itself: the drag reads each
    crane's true plant."""
    spec = {"randomize": {"rope_length": (1.0, 2.5)}, "wind": {"speed": 3.0}}
    env = gym.make("CraneGym/Crane1DFlexible-v0", conditions=spec)
    env.reset(seed=0, options={"distance": 0.0, "initial_swing": 0.05})
    for _ in range(5):
        env.step(np.array([0.5], np.float32))
    core = env.unwrapped.core
    truth = core.row_plant(0).payload_velocity(core.state)
    np.testing.assert_array_equal(core.conditions.truth_payload_velocity(core), truth)
    assert not np.allclose(core.plant.payload_velocity(core.state), truth)


@pytest.mark.parametrize(
    "env_id, kwargs, kind",
    [
        ("CraneGym/Crane1D-v0", {"actuator": "force"}, "pendulum"),
        ("CraneGym/HoistCrane-v0", {}, "hoist"),
        ("CraneGym/Crane2D-v0", {}, "spherical"),
        ("CraneGym/HoistCrane-v0", {"axes": 2}, "hoist2d"),
    ],
)
def test_the_compiled_drag_reads_the_payload_velocity_of_the_plant(env_id, kwargs, kind):
    """The compiled step's wind drag (crane_gym.fast.conditions) takes the payload's velocity
    of the plant's own kinematics: on swinging, hoisting states, with rope lengths drawn per
    crane, its force equals the drag law evaluated on ``Plant.payload_velocity``."""
    from crane_gym.conditions.spec import AIR_DENSITY

    spec = {"wind": {"speed": 4.0, "direction": 0.4, "drag_area": 0.3}}
    if kind in ("pendulum", "spherical"):
        spec["randomize"] = {"rope_length": (0.8, 2.5)}
    env = gym.make_vec(env_id, 16, vectorization_mode="vector_entry_point", conditions=spec, **kwargs)
    env.reset(seed=5)
    core = env.unwrapped.core
    layer = core.conditions
    assert layer._velocity_kind == kind
    rng = np.random.default_rng(0)
    for _ in range(3):
        env.step(rng.uniform(-1, 1, (16, *env.single_action_space.shape)).astype(np.float32))
    core.state[:] += rng.normal(0.0, 0.2, core.state.shape) * (np.abs(core.state) > 0)
    layer.before_step(core, np.zeros((16, core.action_dim)))
    velocity = layer.truth_plant().payload_velocity(core.state)
    wind = layer.spec.wind
    relative = (
        np.column_stack(
            (
                np.full(16, wind.speed * math.cos(wind.direction)),
                np.full(16, 0.0 if layer.planar else wind.speed * math.sin(wind.direction)),
                np.zeros(16),
            )
        )
        - velocity
    )
    if layer.planar:
        relative[:, 1] = 0.0
    drag = 0.5 * AIR_DENSITY * wind.drag_area * np.linalg.norm(relative, axis=1, keepdims=True) * relative
    np.testing.assert_allclose(core.external_force, drag, rtol=1e-14, atol=1e-14)
    assert np.any(core.external_force != 0.0)


def test_a_drawn_plant_has_the_parameters_the_checked_constructor_gives():
    """The drawn parameter sets skip the checks (their box's corners passed them): each equals
    the one the checked ``replace`` builds from the same draws, field for field."""
    spec = {
        "randomize": {"payload_mass": (30.0, 90.0), "rope_length": (1.0, 2.5), "pivot_damping": (0.0, 2.0)}
    }
    env = gym.make_vec("CraneGym/Crane2D-v0", 6, vectorization_mode="vector_entry_point", conditions=spec)
    env.reset(seed=2)
    layer = env.unwrapped.core.conditions
    nominal = layer.nominal.params
    for i, plant in enumerate(layer.plants):
        drawn = {name: float(values[i]) for name, values in layer.draws.items()}
        assert len(drawn) == 3
        assert plant.params == nominal.replace(**drawn)
        assert plant.params != nominal


def test_every_crane_declares_the_sensor_of_each_observation_entry():
    """Each plant says which kind of sensor measures each of its observation entries (what the
    sensor noise acts on); a plant that leaves one out is refused by name, not left noiseless."""
    from crane_gym.models.crane1d import Crane1DPlant
    from crane_gym.models.plant import SENSOR_KINDS

    for env_id, kwargs in [
        ("CraneGym/Crane1D-v0", {}),
        ("CraneGym/Crane2D-v0", {}),
        ("CraneGym/Crane2D-v0", {"preset": "paper002"}),
        ("CraneGym/HoistCrane-v0", {}),
        ("CraneGym/HoistCrane-v0", {"axes": 2}),
        ("CraneGym/PathPendulum-v0", {}),
        ("CraneGym/Crane1DFlexible-v0", {}),
    ]:
        core = gym.make(env_id, **kwargs).unwrapped.core
        assert all(core.plant.sensor_kind(name) in SENSOR_KINDS for name in core.observation_names)

    class Renamed(Crane1DPlant):
        observation_names = ("position_error", "trolley_x_dot", "sway", "theta_dot", "rope_length")

    with pytest.raises(ValueError, match=r"Renamed.observation_sensors does not say .* 'sway'"):
        Renamed.sensor_kind("sway")


@pytest.mark.parametrize(
    "env_id", ["CraneGym/Crane1DRobust-v0", "CraneGym/Crane2DRobust-v0", "CraneGym/HoistCraneRobust-v0"]
)
def test_the_row_methods_of_drawn_plants_equal_each_cranes_own_bit_for_bit(env_id):
    """RowPlants calls a plant's ``row_methods`` once with the drawn parameters as arrays
    (one row per crane): each crane's result is its own plant's, exactly."""
    from crane_gym.envs.factories import make_core
    from crane_gym.models.plant import RowPlants

    core = make_core(env_id, num=6)
    rng = [np.random.default_rng(k) for k in range(6)]
    columns = core.reset_rows(np.arange(6), rng, None)
    for _ in range(30):
        core.step(np.random.default_rng(1).uniform(-1, 1, (6, core.action_dim)))
    stacked = core.truth()
    assert isinstance(stacked, RowPlants) and stacked.stacked is not None
    one_by_one = RowPlants(stacked.plants)
    state, target = core.state, core.target
    calls = {
        "error": (state, target),
        "velocity": (state,),
        "swing_angle": (state,),
        "swing_amplitude": (state,),
        "rope_length": (state,),
        "start_rows": ({k: v for k, v in columns.items() if k in core.task.sample_rows(rng[:1])},),
    }
    assert set(calls) == set(type(stacked.stacked).row_methods)
    for name, args in calls.items():
        got, want = getattr(stacked, name)(*args), getattr(one_by_one, name)(*args)
        for a, b in zip(
            got if isinstance(got, tuple) else (got,), want if isinstance(want, tuple) else (want,)
        ):
            np.testing.assert_array_equal(a, b, err_msg=name)
