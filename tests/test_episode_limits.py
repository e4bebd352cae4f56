"""Random exploration never crashes a run: a swing past the safety limit, or a trolley run off
the rail, ends the episode (terminated, with the reason in ``info``) at a cost that makes it
the worst outcome there is; only a non-finite state raises."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import crane_gym  # noqa: F401
from crane_gym.reward import crash_return, potential

ALL_IDS = [
    ("CraneGym/Crane1D-v0", {}),
    ("CraneGym/Crane1D-v0", {"preset": "paper001"}),
    ("CraneGym/Crane1D-v0", {"actuator": "velocity"}),
    ("CraneGym/Crane2D-v0", {}),
    ("CraneGym/Crane2D-v0", {"preset": "paper002"}),
    ("CraneGym/HoistCrane-v0", {}),
    ("CraneGym/HoistCrane-v0", {"axes": 2}),
    ("CraneGym/PathPendulum-v0", {}),
]


def _episode(env, seed, policy):
    obs, info = env.reset(seed=seed)
    base = env.unwrapped
    phi0 = float(potential(info["position_error"], info["swing_amplitude"], base.core.rope_length()[0],
                           base.params.max_speed))  # fmt: skip
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        assert env.observation_space.contains(obs), obs
        assert math.isfinite(reward)
        total += reward
        steps += 1
        if terminated or truncated:
            return total, steps, terminated, info, phi0


def test_random_exploration_on_paper001_ends_episodes_at_the_swing_limit():
    # Before: SimulationDivergedError within 50-250 steps of every episode.
    env = gym.make("CraneGym/Crane1D-v0", preset="paper001")
    env.action_space.seed(0)
    reasons = []
    for seed in range(8):
        total, steps, terminated, info, phi0 = _episode(env, seed, lambda _: env.action_space.sample())
        reasons.append(info["termination"])
        if info["termination"] == "swing_limit":
            assert terminated and not info["is_success"]
            assert info["swing_amplitude"] >= env.unwrapped.task.swing_limit
            core = env.unwrapped.core
            # The closed form: the floor, less the start's potential, less the whole time limit.
            expected = crash_return(phi0, core.potential_floor, env.unwrapped.task.time_limit)
            assert total == pytest.approx(expected, abs=1e-9)
    assert "swing_limit" in reasons


@pytest.mark.parametrize("env_id, kwargs", ALL_IDS, ids=lambda v: str(v))
def test_uniform_random_actions_never_raise(env_id, kwargs):
    env = gym.make(env_id, **kwargs)
    env.action_space.seed(1)
    _episode(env, 0, lambda _: env.action_space.sample())


@pytest.mark.parametrize("kwargs", [{}, {"preset": "paper001"}])
def test_a_crash_is_never_better_than_carrying_on(kwargs):
    """Every state an episode visits has a potential above the floor, so every episode that
    carries on (truncated or settled) returns more than one that ends at a limit from the
    same start."""
    env = gym.make("CraneGym/Crane1D-v0", **kwargs)
    core = env.unwrapped.core
    rng = np.random.default_rng(3)
    T = env.unwrapped.task.time_limit
    for seed in range(3):
        scale = rng.uniform(0.0, 0.3)

        def policy(obs, scale=scale):
            return (scale * rng.uniform(-1, 1, 1)).astype(np.float32)

        total, _, _, info, phi0 = _episode(env, seed, policy)
        worst = crash_return(phi0, core.potential_floor, T)
        if info["termination"] not in ("swing_limit", "travel_limit"):
            assert total > worst
        assert core.phi[0] >= core.potential_floor


def test_running_off_the_rail_ends_the_episode():
    env = gym.make("CraneGym/Crane1D-v0", actuator="velocity", task={"max_distance": 3.0})
    env.reset(seed=0, options={"distance": 1.0})
    for _ in range(800):
        _, reward, terminated, truncated, info = env.step(np.array([-1.0], np.float32))  # away
        if terminated or truncated:
            break
    assert terminated and info["termination"] == "travel_limit"
    assert info["position_error"] > 3.0
    assert reward < -30.0  # the rest of the time limit and the floor are charged


def test_a_settled_episode_says_so():
    import baselines

    env = gym.make("CraneGym/Crane1D-v0")
    policy = baselines.make("zv", env)
    obs, _ = env.reset(seed=0)
    start = True
    while True:
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        start = False
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert info["termination"] == "settled" and info["is_success"]


def test_the_vector_env_reports_the_termination_per_crane():
    env = gym.make_vec("CraneGym/Crane1D-v0", num_envs=3, vectorization_mode="vector_entry_point",
                       preset="paper001")  # fmt: skip
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(300):
        _, _, terminated, _, info = env.step(rng.uniform(-1, 1, (3, 1)).astype(np.float32))
        seen |= set(info["termination"][terminated])
    assert "swing_limit" in seen


@pytest.mark.parametrize(
    "options, match",
    [
        ({"initial_swing_rate": 1e9}, "swing_limit"),
        ({"initial_swing": 1.2}, "swing_limit"),
    ],
)
def test_a_start_past_the_swing_limit_is_refused(options, match):
    env = gym.make("CraneGym/Crane1D-v0")
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)


def test_swing_limit_is_validated():
    with pytest.raises(ValueError, match="swing_limit"):
        gym.make("CraneGym/Crane1D-v0", task={"swing_limit": 2.0})
    env = gym.make("CraneGym/Crane1D-v0", task={"swing_limit": math.radians(30)})
    assert env.unwrapped.task.swing_limit == pytest.approx(math.radians(30))


# -- MuJoCo's instability reset is divergence, not a teleport -----------------------------
def _bang_bang(env, steps=400, period=20):
    env.reset(seed=0)
    for k in range(steps):
        _, _, terminated, truncated, info = env.step(
            np.array([1.0 if (k // period) % 2 == 0 else -1.0], np.float32)
        )
        if terminated or truncated:
            return info
    return info


def _fast_flexible_chain():
    return gym.make("CraneGym/Crane1DFlexible-v0", actuator="velocity", params={"max_speed": 1.0},
                    task={"swing_limit": math.radians(89.0)})  # fmt: skip


def test_mujoco_reporting_an_unstable_step_raises_instead_of_resetting_the_crane(monkeypatch):
    from crane_gym.envs import mujoco_integrator
    from crane_gym.errors import SimulationDivergedError

    # Before: MuJoCo reset the chain to rest at the start, the env carried on and paid +1.355.
    # With no retries at shorter steps, the unstable period is reported.
    monkeypatch.setattr(mujoco_integrator, "REFINEMENTS", (1,))
    env = _fast_flexible_chain()
    with pytest.raises(SimulationDivergedError, match="MuJoCo reported the step unstable"):
        _bang_bang(env)


@pytest.mark.parametrize("retries", [False, True])
def test_an_unstable_period_is_retried_with_shorter_steps(retries, monkeypatch):
    from crane_gym.envs import mujoco_integrator
    from crane_gym.errors import SimulationDivergedError

    # A heavy load on a fast servo (the fuzz found it): MuJoCo finds some periods unstable
    # at the model's step, and they go through at a shorter one.
    params = {
        "max_accel": 0.10716367446911963,
        "trolley_mass": 1493.569513993394,
        "payload_mass": 1378.3408844124822,
        "servo_time_constant": 0.023678185283739998,
        "max_speed": 1.0446278190617668,
    }
    env = gym.make("CraneGym/Crane1DFlexible-v0", actuator="velocity", params=params)
    if not retries:
        monkeypatch.setattr(mujoco_integrator, "REFINEMENTS", (1,))
        with pytest.raises(SimulationDivergedError, match="MuJoCo reported the step unstable"):
            _bang_bang(env, 200, period=12)
        return
    _bang_bang(env, 200, period=12)
    assert np.all(np.isfinite(env.unwrapped.core.state))


def test_the_same_bang_bang_ends_at_the_swing_limit_under_the_default_task():
    env = gym.make("CraneGym/Crane1DFlexible-v0", actuator="velocity", params={"max_speed": 1.0})
    info = _bang_bang(env)
    assert info["termination"] == "swing_limit"


def test_strong_damping_gets_the_mujoco_steps_it_needs_or_a_clear_error():
    # Before: pivot damping 50 N m s on the flexible chain reset the state every step.
    env = gym.make("CraneGym/Crane1DFlexible-v0", params={"pivot_damping": 50.0})
    assert env.unwrapped.substeps > 200
    info = _bang_bang(env, 100)
    assert info["termination"] == "" and math.isfinite(info["swing_amplitude"])
    with pytest.raises(ValueError, match=r"needs at least \d+ substeps per dt=0.05 s.*got substeps=24"):
        gym.make("CraneGym/Crane1DFlexible-v0", params={"pivot_damping": 50.0}, substeps=24)


def test_a_stiff_servo_gets_the_rk4_steps_it_needs():
    env = gym.make("CraneGym/Crane1D-v0", actuator="velocity", params={"servo_time_constant": 1e-3})
    assert env.unwrapped.substeps >= 0.05 / 1e-3 * 2
    env.reset(seed=0)
    for _ in range(50):
        obs, *_ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
