"""The native vector env keeps Gymnasium's vector contract exactly as SyncVectorEnv does:
seeded resets that later unseeded resets continue, both autoreset modes, and the reset info
on an autoreset step."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import crane_gym

ID = "CraneGym/Crane1D-v0"


def _pair(mode, **kwargs):
    native = gym.make_vec(ID, 3, vectorization_mode="vector_entry_point", autoreset_mode=mode, **kwargs)
    sync = gym.make_vec(ID, 3, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}, **kwargs)
    return native, sync


def _same_masked(a, b, key):
    np.testing.assert_array_equal(a[f"_{key}"], b[f"_{key}"], err_msg=key)
    mask = a[f"_{key}"]
    if a[key].dtype.kind in "US":
        assert list(a[key][mask]) == list(b[key][mask])
    else:
        np.testing.assert_allclose(a[key][mask], b[key][mask], rtol=0, atol=1e-6, err_msg=key)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_native_vector_env_equals_sync_vector_env(mode):
    # paper001 under random actions: episodes end at the swing limit every few dozen steps.
    native, sync = _pair(mode, preset="paper001")
    assert native.metadata["autoreset_mode"] == mode
    np.testing.assert_array_equal(native.reset(seed=0)[0], sync.reset(seed=0)[0])
    # Before: an unseeded reset drew fresh OS entropy instead of continuing the seeded RNG.
    np.testing.assert_array_equal(native.reset()[0], sync.reset()[0])
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(300):
        action = rng.uniform(-1, 1, (3, 1)).astype(np.float32)
        (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) = native.step(action), sync.step(action)
        np.testing.assert_allclose(o1, o2, rtol=0, atol=1e-6)
        np.testing.assert_allclose(r1, r2, rtol=0, atol=1e-9)
        np.testing.assert_array_equal(te1, te2)
        np.testing.assert_array_equal(tr1, tr2)
        assert ("task" in i1) == ("task" in i2)
        if "task" in i1:  # an autoreset step carries the reset info
            ended += 1
            np.testing.assert_array_equal(i1["_task"], i2["_task"])
            _same_masked(i1["task"], i2["task"], "distance")
        for key in ("position_error", "swing_amplitude", "termination"):
            _same_masked(i1, i2, key)
        assert ("final_obs" in i1) == ("final_obs" in i2)
        if "final_obs" in i1:
            np.testing.assert_array_equal(i1["_final_obs"], i2["_final_obs"])
            for j in np.flatnonzero(i1["_final_obs"]):
                np.testing.assert_allclose(i1["final_obs"][j], i2["final_obs"][j], atol=1e-6)
            _same_masked(i1["final_info"], i2["final_info"], "termination")
    assert ended > 3


def test_an_unknown_autoreset_mode_is_refused():
    with pytest.raises(ValueError, match="autoreset_mode must be one of"):
        gym.make_vec(ID, 2, vectorization_mode="vector_entry_point", autoreset_mode="sometimes")


def test_the_registered_time_limit_carries_the_episode_length():
    env = gym.make(ID)
    assert env.spec.max_episode_steps == 800  # 40 s at 50 ms
    assert gym.make(ID, dt=0.1).spec.max_episode_steps == 400
    timed = gym.wrappers.TimeAwareObservation(env)  # before: raised, no max_episode_steps
    obs, _ = timed.reset(seed=0)
    assert obs.shape == (6,)
    steps, truncated = 0, False
    while not truncated:
        obs, _, terminated, truncated, _ = timed.step(np.zeros(1, np.float32))
        steps += 1
        assert not terminated
    assert steps == 800 and obs[-1] == 800


def test_time_in_the_observation_as_an_option():
    import baselines

    env = gym.make(ID, observe_time=True)
    assert env.unwrapped.observation_names[-1] == "time_left"
    obs, _ = env.reset(seed=0)
    assert obs[-1] == 1.0
    for _ in range(400):
        obs, *_ = env.step(np.zeros(1, np.float32))
    assert obs[-1] == pytest.approx(0.5) and env.observation_space.contains(obs)
    # Controllers read by name, so the extra entry changes nothing for them.
    assert crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=1).summary["success"] == 1.0
    venv = gym.make_vec("CraneGym/Crane2D-v0", 2, vectorization_mode="vector_entry_point", observe_time=True)
    assert venv.reset(seed=0)[0].shape == (2, 10)
    with pytest.raises(ValueError, match="observe_time must be True or False"):
        gym.make(ID, observe_time="yes")
