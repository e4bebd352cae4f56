"""The external-force seam (:attr:`crane_gym.envs.transfer_core.TransferCore.external_force`):
a constant horizontal force on the payload holds it at the angle ``atan(F / (m g))`` from the
vertical, the equilibrium of gravity, the force and the rope -- in the analytic equations
and in MuJoCo (``xfrc_applied``), which share no code."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import crane_gym  # noqa: F401  (registers the envs)

FORCE = (90.0, 0.0, 0.0)  # N on the 60 kg payload: 8.7 deg
FORCE_2D = (60.0, -45.0, 0.0)
STEPS = 200  # 10 s at 50 ms


def equilibrium(force, mass, gravity):
    """Projected swing angles ``(alpha, beta)`` of the rope along ``m g + F``: the payload
    hangs towards the force, ``alpha`` positive towards ``-x``, ``beta`` towards ``-y``."""
    fx, fy, _ = force
    norm = math.sqrt(fx**2 + fy**2 + (mass * gravity) ** 2)
    return math.atan2(-fx, mass * gravity), math.asin(-fy / norm)


CASES = [
    ("CraneGym/Crane1D-v0", {}, "1d"),
    ("CraneGym/Crane1D-v0", {"actuator": "velocity"}, "1d"),
    ("CraneGym/Crane2D-v0", {}, "2d"),
    ("CraneGym/HoistCrane-v0", {}, "1d"),
    ("CraneGym/HoistCrane-v0", {"axes": 2}, "2d"),
]


def held_at_equilibrium(env_id, kwargs, layout, backend, force):
    """Swing angles over ``STEPS`` held periods, starting at the equilibrium the force
    should hold, and that equilibrium."""
    env = gym.make(env_id, backend=backend, **kwargs)
    p = env.unwrapped.params
    alpha, beta = equilibrium(force, p.payload_mass, p.gravity)
    if layout == "1d":
        options, names, expected = {"distance": 0.0, "initial_swing": alpha}, ["theta"], [alpha]
    else:
        options = {"target": (0.0, 0.0), "initial_swing": (alpha, beta)}
        names, expected = ["alpha", "beta"], [alpha, beta]
    if env_id.startswith("CraneGym/HoistCrane"):
        options.update(initial_length=p.rope_length, target_length=p.rope_length)
    env.reset(seed=0, options=options)
    env.unwrapped.core.external_force[:] = force
    angles = []
    for _ in range(STEPS):
        env.step(np.zeros(env.action_space.shape, np.float32))
        state = env.unwrapped.state_dict()
        angles.append([state[n] for n in names])
    return np.array(angles), np.array(expected)


@pytest.mark.parametrize("backend", ["analytic", "mujoco"])
@pytest.mark.parametrize(("env_id", "kwargs", "layout"), CASES)
def test_constant_force_holds_the_payload_at_atan_f_over_mg(env_id, kwargs, layout, backend):
    force = FORCE if layout == "1d" else FORCE_2D
    angles, expected = held_at_equilibrium(env_id, kwargs, layout, backend, force)
    np.testing.assert_allclose(angles, np.broadcast_to(expected, angles.shape), atol=1e-6)
    # The angle from the vertical is atan(|F| / (m g)).
    p = gym.make(env_id, **kwargs).unwrapped.params
    tilt = math.acos(math.cos(expected[0]) * math.cos(expected[-1] if layout == "2d" else 0.0))
    assert tilt == pytest.approx(math.atan(math.hypot(*force) / (p.payload_mass * p.gravity)), rel=1e-12)


@pytest.mark.parametrize("backend", ["analytic", "mujoco"])
def test_without_the_force_the_tilted_payload_swings(backend):
    """The check has teeth: the same start without the force swings back through the vertical."""
    env = gym.make("CraneGym/Crane1D-v0", backend=backend)
    env.reset(seed=0, options={"distance": 0.0, "initial_swing": math.atan2(-90.0, 60.0 * 9.81)})
    swing = []
    for _ in range(40):
        env.step(np.zeros(1, np.float32))
        swing.append(env.unwrapped.state_dict()["theta"])
    assert max(swing) > 0.1


@pytest.mark.parametrize("backend", ["analytic", "mujoco"])
def test_a_force_from_rest_swings_the_payload_about_the_new_equilibrium(backend):
    """From rest at the vertical, the force swings the payload between 0 and twice the
    equilibrium angle (the undamped pendulum about its shifted rest)."""
    env = gym.make("CraneGym/Crane1D-v0", backend=backend)
    env.reset(seed=0, options={"distance": 0.0})
    env.unwrapped.core.external_force[:] = FORCE
    theta = []
    for _ in range(80):  # over one period, 2.56 s
        env.step(np.zeros(1, np.float32))
        theta.append(env.unwrapped.state_dict()["theta"])
    alpha, _ = equilibrium(FORCE, 60.0, 9.81)
    assert min(theta) == pytest.approx(2 * alpha, rel=5e-3)
