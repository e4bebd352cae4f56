"""Gymnasium API of ``CraneGym/Crane1D-v0``: the env checkers, determinism, the vector env
against single envs, next-step autoreset, pickling, the closed-form return and the
registration."""

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import crane_gym
from crane_gym.envs.crane1d import Crane1DEnv
from crane_gym.models import crane1d
from crane_gym.reward import expected_return

ENV_ID = "CraneGym/Crane1D-v0"
ACTUATORS = ["acceleration", "velocity", "force"]


def _messages(records):
    return [f"{r.category.__name__}: {r.message}" for r in records]


def random_actions(n, seed=0, num_envs=None):
    rng = np.random.default_rng(seed)
    shape = (n, 1) if num_envs is None else (n, num_envs, 1)
    return rng.uniform(-1.0, 1.0, size=shape).astype(np.float32)


# -- env checkers -------------------------------------------------------------------------
@pytest.mark.parametrize("actuator", ACTUATORS)
def test_gymnasium_check_env(actuator):
    env = gym.make(ENV_ID, actuator=actuator)
    with warnings.catch_warnings(record=True) as records:
        warnings.simplefilter("always")
        gym_check_env(env.unwrapped)
    assert not records, _messages(records)
    assert np.all(np.isfinite(env.unwrapped.observation_space.high))


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_sb3_check_env(actuator):
    env = gym.make(ENV_ID, actuator=actuator)
    with warnings.catch_warnings(record=True) as records:
        warnings.simplefilter("always")
        sb3_check_env(env)
    assert not records, _messages(records)


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_plain_use_warns_nothing(actuator):
    """Through ``gym.make`` (passive checker and order enforcing included), a reset and an
    episode's worth of steps emit no warning at all."""
    with warnings.catch_warnings(record=True) as records:
        warnings.simplefilter("always")
        env = gym.make(ENV_ID, actuator=actuator, task={"time_limit": 2.0})
        env.reset(seed=0)
        for a in random_actions(40):
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        env.close()
    assert not records, _messages(records)


# -- determinism --------------------------------------------------------------------------
def rollout(env, seed, actions, options=None):
    obs, _ = env.reset(seed=seed, options=options)
    observations, rewards, flags = [obs], [], []
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        observations.append(obs)
        rewards.append(reward)
        flags.append((terminated, truncated))
        if terminated or truncated:
            obs, _ = env.reset()
            observations.append(obs)
    return np.array(observations), np.array(rewards), flags


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_same_seed_same_actions_bit_identical(actuator):
    actions = random_actions(150, seed=1)
    kwargs = {"actuator": actuator, "task": {"time_limit": 3.0}}
    a = rollout(gym.make(ENV_ID, **kwargs), 42, actions)
    env = gym.make(ENV_ID, **kwargs)
    b = rollout(env, 42, actions)
    assert a[0].dtype == np.float32 and a[0].shape == (len(a[0]), 5)
    assert a[0].tobytes() == b[0].tobytes()
    assert a[1].tobytes() == b[1].tobytes()
    assert a[2] == b[2]
    assert any(truncated for _, truncated in a[2])  # the episodes ended and were reset
    # Re-seeding the same env replays it.
    c = rollout(env, 42, actions)
    assert a[0].tobytes() == c[0].tobytes() and a[1].tobytes() == c[1].tobytes()
    # A different seed draws a different transfer.
    d = rollout(gym.make(ENV_ID, **kwargs), 43, actions)
    assert d[0][0, 0] != a[0][0, 0]


# -- vector env ---------------------------------------------------------------------------
INFO_KEYS = ("time", "position_error", "trolley_speed", "swing_amplitude", "settled", "is_success")


def lockstep(actuator, seed, actions, task=None, options=None, num_envs=4):
    """Step a vector env and ``num_envs`` single envs (seeds ``seed + i``) with the same
    actions, the singles autoresetting on the step after their episode ends (next-step
    mode), and check that everything is exactly equal at every step.

    Returns the per-step ``(resetting, terminated, truncated)`` of the vector env."""
    kwargs = {"actuator": actuator, "task": task}
    venv = gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    singles = [gym.make(ENV_ID, **kwargs) for _ in range(num_envs)]
    vobs, vinfo = venv.reset(seed=seed, options=options)
    for i, env in enumerate(singles):
        obs, info = env.reset(seed=seed + i, options=options)
        assert np.array_equal(vobs[i], obs)
        assert vinfo["task"]["distance"][i] == info["task"]["distance"]
    done = np.zeros(num_envs, dtype=bool)
    history = []
    for k, a in enumerate(actions):
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(a)
        for i, env in enumerate(singles):
            where = f"sub-env {i}, step {k + 1}"
            if done[i]:
                obs, reset_info = env.reset()
                reward, terminated, truncated = 0.0, False, False
                # The autoreset step's info is the reset info, as SyncVectorEnv gives it.
                assert not vinfo["_reward_time"][i], where
                assert vinfo["_task"][i] and vinfo["time"][i] == reset_info["time"] == 0.0, where
            else:
                obs, reward, terminated, truncated, info = env.step(a[i])
                for key in INFO_KEYS:
                    assert vinfo[f"_{key}"][i], where
                    assert vinfo[key][i] == info[key], (where, key)
            assert vobs[i].tobytes() == obs.tobytes(), where
            assert vrew[i] == reward, where
            assert (vterm[i], vtrunc[i]) == (terminated, truncated), where
        history.append((done.copy(), vterm.copy(), vtrunc.copy()))
        done = vterm | vtrunc
    return history


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_vector_env_equals_single_envs(actuator):
    """Exactly equal until (and through) the first episode end, at the time limit."""
    history = lockstep(actuator, 100, random_actions(100, seed=2, num_envs=4), task={"time_limit": 5.0})
    first_end = next(k for k, (_, term, trunc) in enumerate(history) if np.any(term | trunc))
    assert first_end == 99  # 5 s / 0.05 s
    assert np.all(history[first_end][2])


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_vector_env_next_step_autoreset_on_truncation(actuator):
    task = {"time_limit": 1.0, "hold_time": 0.5}  # hold_time must stay below time_limit
    venv = gym.make_vec(
        ENV_ID, num_envs=4, vectorization_mode="vector_entry_point", actuator=actuator, task=task
    )
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    actions = random_actions(45, seed=3, num_envs=4)
    venv.reset(seed=7)
    for k in range(20):
        _, reward, terminated, truncated, _ = venv.step(actions[k])
    assert np.all(truncated) and not np.any(terminated)
    obs, reward, terminated, truncated, info = venv.step(actions[20])
    assert np.all(reward == 0.0)
    assert not np.any(terminated) and not np.any(truncated)
    # The info of an autoreset step is the reset's, as SyncVectorEnv gives it.
    assert np.all(info["_task"]) and np.all(info["time"] == 0.0)
    assert not np.any(info["_reward_time"])
    for i in range(4):
        single = gym.make(ENV_ID, actuator=actuator, task=task)
        single.reset(seed=7 + i)
        for k in range(20):
            single.step(actions[k, i])
        reset_obs, _ = single.reset()
        assert obs[i].tobytes() == reset_obs.tobytes()
        assert reset_obs[1] == 0.0 and reset_obs[2] == 0.0 and reset_obs[3] == 0.0
    # The whole sequence, through two autoresets, matches single envs.
    history = lockstep(actuator, 7, actions, task=task)
    resetting = np.array([h[0] for h in history])
    assert np.array_equal(np.flatnonzero(resetting.all(axis=1)), [20, 41])


def test_vector_env_autoreset_of_one_sub_env():
    """Sub-env 0 stays at rest on a zero-distance target and terminates after the hold; the
    others keep moving; only sub-env 0 resets, on the step after it terminated."""
    actions = random_actions(70, seed=4, num_envs=4)
    actions[:, 0] = 0.0
    task = {"time_limit": 2.0, "hold_time": 1.0}
    history = lockstep("acceleration", 0, actions, task=task, options={"distance": 0.0})
    terminated = np.array([h[1] for h in history])
    resetting = np.array([h[0] for h in history])
    assert np.flatnonzero(terminated[:, 0]).tolist() == [19]  # hold of 1 s = 20 steps, from step 0
    assert resetting[20, 0] and not resetting[20, 1:].any()
    assert not terminated[:, 1:].any()


# -- pickling -----------------------------------------------------------------------------
@pytest.mark.parametrize("actuator", ACTUATORS)
def test_env_pickles_and_continues_identically(actuator):
    env = gym.make(ENV_ID, actuator=actuator, task={"time_limit": 4.0}).unwrapped
    actions = random_actions(120, seed=5)
    env.reset(seed=9)
    for a in actions[:30]:
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    assert clone is not env and clone.state_dict() == env.state_dict()
    assert clone.params == env.params and clone.actuator == env.actuator and clone.dt == env.dt
    for a in actions[30:]:
        out_a, out_b = env.step(a), clone.step(a)
        assert out_a[0].tobytes() == out_b[0].tobytes()
        assert out_a[1:4] == out_b[1:4]
        assert out_a[4] == out_b[4]
        if out_a[2] or out_a[3]:
            # The random generator travelled too: the next reset draws the same transfer.
            obs_a, info_a = env.reset()
            obs_b, info_b = clone.reset()
            assert obs_a.tobytes() == obs_b.tobytes() and info_a == info_b
    assert env.state_dict() == clone.state_dict()


def test_vector_env_pickles_and_continues_identically():
    venv = gym.make_vec(
        ENV_ID,
        num_envs=3,
        vectorization_mode="vector_entry_point",
        task={"time_limit": 1.0, "hold_time": 0.5},
    )
    actions = random_actions(50, seed=6, num_envs=3)
    venv.reset(seed=1)
    for a in actions[:10]:
        venv.step(a)
    clone = pickle.loads(pickle.dumps(venv))
    for a in actions[10:]:
        out_a, out_b = venv.step(a), clone.step(a)
        for x, y in zip(out_a[:4], out_b[:4]):
            assert np.array_equal(x, y)


# -- the return identity of crane_gym/reward.py -------------------------------------------
def phi_from_state(sd, params):
    """Phi = -(|e| + l A) / v_max from the named physical state."""
    e = sd["trolley_x"] - sd["target_x"]
    amplitude = float(
        crane1d.swing_amplitude(sd["theta"], sd["theta_dot"], sd["rope_length"], params.gravity)
    )
    return -(abs(e) + sd["rope_length"] * amplitude) / params.max_speed, e, amplitude


def play_episode(env, policy, seed, options=None):
    base = env.unwrapped
    _, info = env.reset(seed=seed, options=options)
    phi0, e0, a0 = phi_from_state(base.state_dict(), base.params)
    assert abs(e0) == abs(info["position_error"]) and a0 == info["swing_amplitude"]
    total, k = 0.0, 0
    while True:
        _, reward, terminated, truncated, info = env.step(policy(k))
        assert reward == pytest.approx(info["reward_time"] + info["reward_progress"], abs=1e-12)
        total += reward
        k += 1
        if terminated or truncated:
            break
    sd = base.state_dict()
    phi_end, e_end, a_end = phi_from_state(sd, base.params)
    assert abs(e_end) == pytest.approx(abs(info["position_error"]), abs=1e-15)
    assert a_end == pytest.approx(info["swing_amplitude"], rel=1e-12, abs=1e-15)
    assert sd["time"] == pytest.approx(k * base.dt) and info["time"] == sd["time"]
    return total, phi0, phi_end, sd["time"], terminated


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_return_identity_truncated_episode(actuator):
    env = gym.make(ENV_ID, actuator=actuator, task={"time_limit": 6.0})
    actions = random_actions(200, seed=8)
    total, phi0, phi_end, t_end, terminated = play_episode(
        env, lambda k: actions[k], seed=21, options={"initial_swing": math.radians(4.0)}
    )
    assert not terminated and t_end == pytest.approx(6.0)
    assert total == pytest.approx(phi_end - phi0 - t_end, abs=1e-9)
    assert phi_end != phi0


def test_return_identity_settled_episode():
    """A swing-free transfer on the acceleration drive: accelerate for one pendulum period
    (the payload comes back to rest relative to the trolley), coast, decelerate for one
    period, then hold; the episode terminates."""
    env = gym.make(ENV_ID, actuator="acceleration")
    p = env.unwrapped.params
    dt = env.unwrapped.dt
    n_ramp = round(2 * math.pi * math.sqrt(p.rope_length / p.gravity) / dt)
    n_coast = 27
    u = np.float32(0.2)
    accel = float(u) * p.max_accel
    distance = accel * (n_ramp * dt) ** 2 + accel * n_ramp * dt * n_coast * dt

    def policy(k):
        if k < n_ramp:
            return np.array([u])
        if k < n_ramp + n_coast:
            return np.zeros(1, dtype=np.float32)
        if k < 2 * n_ramp + n_coast:
            return np.array([-u])
        return np.zeros(1, dtype=np.float32)

    total, phi0, phi_end, t_end, terminated = play_episode(
        env, policy, seed=0, options={"distance": distance}
    )
    assert terminated
    assert t_end < (2 * n_ramp + n_coast) * dt + 1.5
    assert phi0 == pytest.approx(-distance / p.max_speed)
    assert total == pytest.approx(phi_end - phi0 - t_end, abs=1e-9)
    assert expected_return(phi0, phi_end, t_end) == pytest.approx(total, abs=1e-9)


# -- registration -------------------------------------------------------------------------
def test_registration_is_idempotent():
    spec = gym.spec(ENV_ID)
    with warnings.catch_warnings(record=True) as records:
        warnings.simplefilter("always")
        crane_gym.register_envs()
        crane_gym.register_envs()
    assert not records, _messages(records)
    assert gym.spec(ENV_ID) is spec
    assert set(crane_gym.ENV_IDS) <= set(gym.registry)
    # gym.make builds the env and wraps it in TimeLimit at its own episode length; the
    # entry points are strings, so the spec round-trips through JSON.
    assert spec.entry_point == "crane_gym.envs.crane1d:make_env"
    assert gym.envs.registration.EnvSpec.from_json(spec.to_json()) == spec
    assert spec.vector_entry_point == "crane_gym.envs.crane1d:Crane1DVectorEnv"
    assert isinstance(gym.make(ENV_ID).unwrapped, Crane1DEnv)
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    assert venv.num_envs == 2
