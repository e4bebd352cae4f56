"""MuJoCo as an independent physics check: ``backend="mujoco"`` against the analytic
equations under the same action sequences."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from crane_gym.envs import factories
from crane_gym.models.mjcf import crane1d_xml, crane2d_xml, hoist_xml

STEPS = 400  # 20 s at dt = 0.05 s
CASES = [
    ("CraneGym/Crane1D-v0", "acceleration", {"distance": 1.5, "initial_swing": 0.1}),
    ("CraneGym/Crane1D-v0", "velocity", {"distance": 1.5, "initial_swing": 0.1}),
    ("CraneGym/Crane1D-v0", "force", {"distance": 1.5, "initial_swing": 0.1}),
    ("CraneGym/Crane2D-v0", "acceleration", {"target": (1.2, -0.8), "initial_swing": (0.1, -0.15)}),
    ("CraneGym/Crane2D-v0", "velocity", {"target": (1.2, -0.8), "initial_swing": (0.1, -0.15)}),
    ("CraneGym/HoistCrane-v0", "acceleration", {"distance": 1.5, "initial_swing": 0.1}),
    ("CraneGym/HoistCrane-v0", "velocity", {"distance": 1.5, "initial_swing": 0.1}),
    ("CraneGym/HoistCrane-v0", "acceleration", {"target": (1.2, -0.8), "initial_swing": (0.1, -0.15)}),
    ("CraneGym/Crane2D-v0", "force", {"target": (1.2, -0.8), "initial_swing": (0.1, -0.15)}),
    ("CraneGym/HoistCrane-v0", "force", {"distance": 1.5, "initial_swing": 0.1}),
    ("CraneGym/HoistCrane-v0", "force", {"target": (1.2, -0.8), "initial_swing": (0.1, -0.15)}),
]
#: Extra arguments per case: the hoisting crane with trolley and girder; a heavier trolley
#: where the random forces would swing the payload past the limit on a hoisting rope.
HEAVY = {"trolley_mass": 800.0}
EXTRA = {7: {"axes": 2}, 9: {"params": HEAVY}, 10: {"axes": 2, "params": HEAVY}}


def swing_angles(env_id: str, state: dict[str, float]) -> np.ndarray:
    if "alpha" in state:
        return np.array([state["alpha"], state["beta"]])
    return np.array([state["theta"]])


def actions(shape: tuple[int, ...], seed: int = 3, steps: int = STEPS) -> np.ndarray:
    """Random actions held for 10 control periods each: hard, varied excitation of every axis."""
    rng = np.random.default_rng(seed)
    u = np.clip(rng.normal(0.0, 0.7, (steps // 10, *shape)), -1.0, 1.0)
    return np.repeat(u, 10, axis=0).astype(np.float32)


def rollout(env_id, backend, actuator, options, params=None, steps=STEPS, **kwargs):
    if actuator is not None:  # None: the env's only drive (paper 003's rig)
        kwargs["actuator"] = actuator
        # A long rail: the hard excitation may run the force-driven trolley past the 10 m one.
        kwargs.setdefault("task", {"max_distance": 50.0})
    env = gym.make(env_id, backend=backend, params=params, disable_env_checker=True, **kwargs)
    obs, _ = env.reset(seed=0, options=options)
    states, observations, rewards = [env.unwrapped.state_dict()], [obs], []
    for u in actions(env.action_space.shape, steps=steps):
        obs, reward, terminated, truncated, _ = env.step(u)
        states.append(env.unwrapped.state_dict())
        observations.append(obs)
        rewards.append(reward)
        assert not (terminated or truncated)
    return states, np.array(observations), np.array(rewards)


def rms_swing_difference(env_id, a, b) -> float:
    diff = np.array([swing_angles(env_id, sa) - swing_angles(env_id, sb) for sa, sb in zip(a, b)])
    return float(np.degrees(np.sqrt(np.mean(np.sum(diff**2, axis=1)))))


@pytest.mark.parametrize("case", range(len(CASES)))
def test_backends_agree_over_20_s(case):
    env_id, actuator, options = CASES[case]
    extra = EXTRA.get(case, {})
    analytic, obs_a, rew_a = rollout(env_id, "analytic", actuator, options, **extra)
    mujoco_, obs_m, rew_m = rollout(env_id, "mujoco", actuator, options, **extra)
    # The excitation is real: the payload swings by degrees, not hundredths.
    peak = max(np.degrees(np.max(np.abs(swing_angles(env_id, s)))) for s in analytic)
    assert peak > 3.0
    rms = rms_swing_difference(env_id, analytic, mujoco_)
    assert rms < 0.1, f"RMS swing difference {rms:.3g} deg"
    # In fact the two agree to integration error, far inside the bound.
    assert rms < 1e-3
    assert analytic[0].keys() == mujoco_[0].keys()
    for key in analytic[0]:
        a = np.array([s[key] for s in analytic])
        m = np.array([s[key] for s in mujoco_])
        np.testing.assert_allclose(m, a, atol=1e-5, err_msg=key)
    np.testing.assert_allclose(obs_m, obs_a, atol=1e-5)
    np.testing.assert_allclose(rew_m, rew_a, atol=1e-6)


@pytest.mark.parametrize(
    "env_id, actuator, options, bound",
    [
        ("CraneGym/Crane1D-v0", "force", {"distance": 1.5, "initial_swing": 0.1}, 1e-6),
        ("CraneGym/HoistCrane-v0", "force", {"distance": 1.5, "initial_swing": 0.1}, 1e-4),
        ("CraneGym/HoistCrane-v0", "acceleration", {"distance": 1.5, "initial_swing": 0.1}, 1e-4),
        # MuJoCo's hinge damping is a torque -c alpha' on the inertia m l^2 cos(beta)^2; the
        # analytic model damps alpha'' by -c alpha' / (m l^2). They differ off the x-z plane.
        ("CraneGym/Crane2D-v0", "acceleration", {"target": (1.2, -0.8), "initial_swing": (0.1, -0.15)}, 0.01),
    ],
)
def test_backends_agree_with_damping_and_friction(env_id, actuator, options, bound):
    params = {"pivot_damping": 5.0, "trolley_friction": 50.0}
    analytic, *_ = rollout(env_id, "analytic", actuator, options, params=params)
    mujoco_, *_ = rollout(env_id, "mujoco", actuator, options, params=params)
    assert rms_swing_difference(env_id, analytic, mujoco_) < bound


GANTRY_OPTIONS = {"target": (1.2, -0.8), "initial_swing": (0.1, -0.15)}


@pytest.mark.parametrize("actuator", ["torque", "acceleration"])
def test_paper002_gantry_backends_agree(actuator):
    """Paper 002's crane: motor torques through drums, a rigid-body payload (I_t, I_a) and
    the rope's torsion, against MuJoCo's rigid-body dynamics."""
    analytic, *_ = rollout("CraneGym/Crane2D-v0", "analytic", actuator, GANTRY_OPTIONS, preset="paper002")
    mujoco_, *_ = rollout("CraneGym/Crane2D-v0", "mujoco", actuator, GANTRY_OPTIONS, preset="paper002")
    assert max(np.degrees(abs(s["alpha"])) for s in analytic) > 3.0
    assert rms_swing_difference("CraneGym/Crane2D-v0", analytic, mujoco_) < 1e-4
    torsion = np.array([[a["torsion"], m["torsion"]] for a, m in zip(analytic, mujoco_)])
    assert np.max(np.abs(torsion[:, 0])) > 0.01
    np.testing.assert_allclose(torsion[:, 1], torsion[:, 0], atol=1e-5)


def test_paper002_torsion_is_checked_too():
    """With a rope 2e5 times stiffer in torsion than the preset's, torsion moves the swing by
    0.06 deg RMS; MuJoCo (torsion applied as a torque on the payload) follows it to 3 %."""
    run = {
        (backend, p): rollout(
            "CraneGym/Crane2D-v0",
            backend,
            "torque",
            GANTRY_OPTIONS,
            params={"torsion_stiffness": p},
            preset="paper002",
        )[0]
        for backend, p in (("analytic", 2e4), ("analytic", 0.0), ("mujoco", 2e4))
    }
    effect = rms_swing_difference("CraneGym/Crane2D-v0", run["analytic", 2e4], run["analytic", 0.0])
    error = rms_swing_difference("CraneGym/Crane2D-v0", run["analytic", 2e4], run["mujoco", 2e4])
    assert effect > 0.03
    assert error < 0.03 * effect


def test_paper003_path_pendulum_backends_agree():
    """Paper 003's rig: the head on its semicircle, the string length tied to its travel.
    MuJoCo holds the string's acceleration over each of its steps (midpoint value), so it
    agrees to a few thousandths of a degree rather than to integration error."""
    options = {"initial_swing": (0.05, -0.03)}
    env_id = "CraneGym/PathPendulum-v0"
    analytic, obs_a, _ = rollout(env_id, "analytic", None, options, steps=490)
    mujoco_, obs_m, _ = rollout(env_id, "mujoco", None, options, steps=490)
    assert max(np.degrees(abs(s["alpha"])) for s in analytic) > 3.0
    assert rms_swing_difference(env_id, analytic, mujoco_) < 0.01
    np.testing.assert_allclose(obs_m[:, [0, 1, 6, 7]], obs_a[:, [0, 1, 6, 7]], atol=1e-5)


def test_the_check_would_catch_a_two_percent_rope_error():
    """The 0.1 deg bound has teeth: a 2 % longer rope in the analytic model breaks it."""
    env_id, actuator, options = CASES[0]
    analytic, *_ = rollout(env_id, "analytic", actuator, options, params={"rope_length": 1.628 * 1.02})
    mujoco_, *_ = rollout(env_id, "mujoco", actuator, options)
    assert rms_swing_difference(env_id, analytic, mujoco_) > 0.1


def test_mujoco_free_swing_period():
    """MuJoCo's own pendulum, undriven: the small-angle period is 2 pi sqrt(l / g)."""
    core = factories.crane1d(1, dt=0.01, backend="mujoco")
    core.reset_one(0, np.random.default_rng(0), {"distance": 0.5, "initial_swing": 0.01})
    theta = []
    for _ in range(1100):
        core.step(np.zeros((1, 1)))
        theta.append(core.state[0, 2])
    theta = np.array(theta)
    t = 0.01 * np.arange(1, len(theta) + 1)
    up = np.flatnonzero((theta[:-1] < 0) & (theta[1:] >= 0))
    crossings = t[up] - theta[up] * 0.01 / (theta[up + 1] - theta[up])
    period = np.mean(np.diff(crossings))
    p = core.params
    assert period == pytest.approx(2 * np.pi * np.sqrt(p.rope_length / p.gravity), rel=2e-4)


@pytest.mark.parametrize(
    "env_id",
    ["CraneGym/Crane1D-v0", "CraneGym/Crane2D-v0", "CraneGym/HoistCrane-v0", "CraneGym/PathPendulum-v0"],
)
def test_mujoco_backend_passes_the_checker_and_is_deterministic(env_id):
    env = gym.make(env_id, backend="mujoco")
    check_env(env.unwrapped, skip_render_check=True)
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=7)
        trace = [obs]
        for u in actions(env.action_space.shape, seed=1)[:40]:
            trace.append(env.step(u)[0])
        runs.append(np.array(trace))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_vector_env_with_mujoco_equals_single_envs():
    vec = gym.make_vec(
        "CraneGym/Crane1D-v0", num_envs=3, vectorization_mode="vector_entry_point", backend="mujoco"
    )
    obs_v, _ = vec.reset(seed=5)
    singles = [gym.make("CraneGym/Crane1D-v0", backend="mujoco") for _ in range(3)]
    obs_s = [env.reset(seed=5 + i)[0] for i, env in enumerate(singles)]
    np.testing.assert_array_equal(obs_v, np.array(obs_s))
    u = actions((3, 1))[:30]
    for k in range(len(u)):
        obs_v, *_ = vec.step(u[k])
        obs_s = [env.step(u[k][i])[0] for i, env in enumerate(singles)]
        np.testing.assert_array_equal(obs_v, np.array(obs_s))


def test_models_are_built_from_the_parameters():
    import mujoco

    from crane_gym.models.parameters import make_params

    p = make_params("paper000", {"rope_length": 2.0, "payload_mass": 30.0, "pivot_damping": 0.5})
    for xml in (
        crane1d_xml(p, "force", 0.01),
        crane2d_xml(p, ("acceleration", "acceleration"), 0.01),
        hoist_xml(p, ("velocity", "velocity"), 0.01),
    ):
        model = mujoco.MjModel.from_xml_string(xml)
        payload = model.body("payload")
        assert payload.mass[0] == pytest.approx(30.0)
        assert model.opt.gravity[2] == pytest.approx(-9.81)
    model = mujoco.MjModel.from_xml_string(crane1d_xml(p, "force", 0.01))
    assert model.body("payload").ipos[2] == pytest.approx(-2.0)
    assert model.body("trolley").mass[0] == pytest.approx(p.trolley_mass)
    assert model.joint("theta").id >= 0 and model.dof_damping[model.joint("theta").dofadr[0]] == 0.5
    # The force-driven 2D crane: the girder's own mass, each slide's friction, no added inertia.
    model = mujoco.MjModel.from_xml_string(
        crane2d_xml(p.replace(trolley_friction=7.0), ("force", "force"), 0.01)
    )
    assert model.body("girder").mass[0] == pytest.approx(p.girder_mass)
    for axis in "xy":
        dof = model.joint(axis).dofadr[0]
        assert model.dof_damping[dof] == 7.0 and model.dof_armature[dof] == 0.0


def test_bad_backend_is_refused():
    with pytest.raises(ValueError, match="unknown backend 'bullet'; allowed: analytic, mujoco"):
        gym.make("CraneGym/Crane1D-v0", backend="bullet")
