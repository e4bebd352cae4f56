"""The mirror-symmetric policy (``mirror``): the crane's reflection symmetry on its physics,
the policy's on its outputs, its round trip through a saved agent, and the config's checks."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecNormalize

import crane_gym  # noqa: F401
from agents.config import resolve_config
from agents.core_vec_env import CoreVecEnv
from agents.mirror import MirroredRunningMeanStd, MirrorPolicy, check_mirror, mirror_normalizer, mirror_signs
from agents.pretrained import load_run
from agents.train import train
from agents.zoom import VecZoom

ENV = "CraneGym/Crane1D-v0"
MIRROR = [0, 1, 2, 3]  # x - x_t, x', theta, theta'; the rope length keeps its sign


@pytest.mark.parametrize("rope", [1.0, 1.628, 2.5])
def test_the_reflected_crane_under_the_reflected_command_is_the_crane_reflected(rope):
    """What ``mirror: [0, 1, 2, 3]`` asserts about Crane1D, checked on the physics: start
    the crane reflected (the other direction, the opposite swing) and drive it with the
    negated commands, and every step's observation is the original's with entries 0-3
    negated, its reward and its end the same."""
    env, env_m = (gym.make(ENV, params={"rope_length": rope}) for _ in range(2))
    rng = np.random.default_rng(3)
    actions = rng.uniform(-1, 1, size=(120, 1)).astype(np.float32)
    start = {"distance": 1.3, "initial_swing": 0.05, "initial_swing_rate": -0.02}
    reflected = {k: -v for k, v in start.items()}
    sign = np.array([-1, -1, -1, -1, 1], dtype=np.float32)
    obs, _ = env.reset(seed=0, options=start)
    obs_m, _ = env_m.reset(seed=0, options=reflected)
    np.testing.assert_allclose(obs_m, sign * obs, atol=1e-7)
    for a in actions:
        obs, reward, term, trunc, _ = env.step(a)
        obs_m, reward_m, term_m, trunc_m, _ = env_m.step(-a)
        np.testing.assert_allclose(obs_m, sign * obs, rtol=1e-6, atol=1e-7)
        assert reward_m == pytest.approx(reward, rel=1e-9, abs=1e-12)
        assert (term_m, trunc_m) == (term, trunc)
        if term or trunc:
            break
    # it moved, swung and went both ways: not a check passed by a crane at rest
    assert abs(obs[0] + 1.3) > 0.05


def _model(use_sde: bool, zoom: list | None = None) -> PPO:
    venv = CoreVecEnv(ENV, 4, {})
    spec = [(0, 0.2), (4, 0.5)] if zoom is None else zoom
    venv = VecZoom(venv, [list(z) for z in spec])
    signs = mirror_signs(MIRROR, 5, spec)
    return PPO(
        MirrorPolicy,
        venv,
        n_steps=8,
        batch_size=32,
        use_sde=use_sde,
        seed=0,
        device="cpu",
        policy_kwargs={"mirror_signs": signs, "net_arch": [16, 16]},
    )


@pytest.mark.parametrize("use_sde", [False, True])
def test_the_policy_is_odd_and_its_value_even_under_the_reflection(use_sde):
    model = _model(use_sde)
    policy = model.policy
    sign = th.tensor(policy.mirror_signs)
    # the zoom of the position error (entry 5) changes sign with it, the rope length's does not
    assert policy.mirror_signs == [-1, -1, -1, -1, 1, -1, 1]
    obs = th.randn(64, 7)
    with th.no_grad():
        mean = policy.get_distribution(obs).distribution.mean
        mean_m = policy.get_distribution(obs * sign).distribution.mean
        value, value_m = policy.predict_values(obs), policy.predict_values(obs * sign)
        values_eval, _, _ = policy.evaluate_actions(obs, th.zeros(64, 1))
        _, values_fwd, _ = policy(obs, deterministic=True)
    np.testing.assert_allclose(mean_m.numpy(), -mean.numpy(), atol=1e-6)
    np.testing.assert_allclose(value_m.numpy(), value.numpy(), atol=1e-6)
    np.testing.assert_allclose(values_eval.numpy(), value.numpy(), atol=1e-6)
    np.testing.assert_allclose(values_fwd.numpy(), value.numpy(), atol=1e-6)
    # and not trivially: the policy acts, and differently on different states
    assert mean.abs().max() > 1e-3 and mean.std() > 1e-4


def test_the_odd_mean_is_what_ppo_trains_and_what_a_saved_agent_predicts(tmp_path):
    model = _model(use_sde=True)
    model.learn(64)
    policy = model.policy
    obs = np.random.default_rng(0).normal(size=(16, 7)).astype(np.float32)
    sign = np.array(policy.mirror_signs, dtype=np.float32)
    actions, _ = model.predict(obs, deterministic=True)
    actions_m, _ = model.predict(obs * sign, deterministic=True)
    # the env's action bounds are symmetric, so clipping keeps the oddness
    np.testing.assert_allclose(actions_m, -actions, atol=1e-6)
    model.save(tmp_path / "m.zip")
    loaded = PPO.load(tmp_path / "m.zip", device="cpu")
    assert isinstance(loaded.policy, MirrorPolicy) and loaded.policy.mirror_signs == policy.mirror_signs
    np.testing.assert_allclose(loaded.predict(obs, deterministic=True)[0], actions, atol=1e-7)


def test_a_mirror_config_trains_evaluates_and_loads(tmp_path):
    hp = {
        "n_envs": 8,
        "n_steps": 64,
        "batch_size": 64,
        "n_epochs": 2,
        "eval_freq": 512,
        "obs_zoom": [[0, 0.2], [1, 0.2]],
        "mirror": MIRROR,
        "eval_options": [{"distance": 0.5}, {"distance": -0.5}],
    }
    run = train("ppo", ENV, 1, 512, {"task": {"time_limit": 6.0}}, tmp_path, progress=False, hyperparams=hp)
    agent = load_run(run / "model.zip")
    assert isinstance(agent.model.policy, MirrorPolicy)
    env = gym.make(ENV, task={"time_limit": 6.0})
    obs, _ = env.reset(seed=0, options={"distance": 0.5})
    obs_m, _ = env.reset(seed=0, options={"distance": -0.5})
    a, _ = agent.predict(obs, deterministic=True)
    a_m, _ = agent.predict(obs_m, deterministic=True)
    # odd on the raw observation: the normalization's statistics are the reflection's too
    np.testing.assert_allclose(a_m, -a, atol=1e-6)
    assert abs(float(a[0])) > 1e-3
    rms = agent.normalizer.obs_rms
    assert isinstance(rms, MirroredRunningMeanStd) and rms.count > 512
    assert np.all(rms.mean[[0, 1, 2, 3, 5, 6]] == 0.0) and rms.mean[4] > 1.0


def test_mirrored_statistics_are_those_of_the_batches_and_their_reflections():
    rng = np.random.default_rng(1)
    signs = [-1.0, 1.0, -1.0]
    batches = [rng.normal(loc=(0.3, 2.0, -0.1), scale=(1.0, 0.5, 0.2), size=(50, 3)) for _ in range(4)]
    mirrored, reference = MirroredRunningMeanStd(signs), RunningMeanStd(shape=(3,))
    for batch in batches:
        mirrored.update(batch)
        reference.update(np.concatenate([batch, batch * signs]))
    # equal but for the prior's weight (SB3's epsilon of 1e-4 counts, against 200 and 400)
    np.testing.assert_allclose(mirrored.mean, reference.mean, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(mirrored.var, reference.var, rtol=1e-5)
    assert mirrored.mean[0] == 0.0 and mirrored.mean[2] == 0.0
    # the count is of the observations seen, not of the reflections added
    assert mirrored.count == pytest.approx(200, abs=1e-3)


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ([], "non-empty list of observation indices"),
        ("0", "non-empty list of observation indices"),
        ([0, -1], "integers >= 0, got -1"),
        ([0, 1.5], "integers >= 0, got 1.5"),
        ([0, True], "integers >= 0, got True"),
        ([1, 0, 1], "lists an observation twice"),
    ],
)
def test_bad_mirror_is_named(spec, match):
    with pytest.raises(ValueError, match=match):
        check_mirror(spec)


def test_mirror_indices_past_the_observation_and_bad_signs_are_refused():
    with pytest.raises(ValueError, match="mirror index 5 is past the observation's 5 entries"):
        mirror_signs([0, 5], 5)
    with pytest.raises(ValueError, match="mirror_signs must be 5 entries of"):
        PPO(MirrorPolicy, CoreVecEnv(ENV, 1, {}), device="cpu", policy_kwargs={"mirror_signs": [1, -1]})


def test_config_checks_its_mirror():
    assert resolve_config("ppo", ENV, hyperparams={"mirror": [3, 0]})["mirror"] == [3, 0]
    with pytest.raises(ValueError, match="integers >= 0, got -2"):
        resolve_config("ppo", ENV, hyperparams={"mirror": [-2]})
    with pytest.raises(ValueError, match="mirror needs ppo with MlpPolicy, got sac"):
        resolve_config("sac", ENV, hyperparams={"mirror": MIRROR})
    with pytest.raises(ValueError, match="cannot be combined with frame_stack"):
        resolve_config("ppo", ENV, hyperparams={"mirror": MIRROR, "frame_stack": 4})


def test_only_a_fresh_normalizer_is_mirrored():
    venv = VecNormalize(CoreVecEnv(ENV, 2, {}))
    mirror_normalizer(venv, [-1.0, -1.0, -1.0, -1.0, 1.0])
    assert isinstance(venv.obs_rms, MirroredRunningMeanStd)
    used = VecNormalize(CoreVecEnv(ENV, 2, {}))
    used.reset()
    used.step(np.zeros((2, 1), dtype=np.float32))
    with pytest.raises(ValueError, match="replaces a fresh normalizer's statistics"):
        mirror_normalizer(used, [-1.0, -1.0, -1.0, -1.0, 1.0])
