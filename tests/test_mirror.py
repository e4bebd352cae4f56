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
from agents.mirror import (
    MirroredRunningMeanStd,
    MirrorPolicy,
    check_mirror,
    group,
    mirror_normalizer,
    mirror_signs,
)
from agents.obs_zoom import VecZoom
from agents.pretrained import load_run
from agents.train import train

ENV = "CraneGym/Crane1D-v0"


C1D = [{"obs": [0, 1, 2, 3], "action": [0]}]  # x - x_t, x', theta, theta'; not the rope length
SWING = {"distance": 1.3, "initial_swing": 0.05, "initial_swing_rate": -0.02}
SWING_2D = {"target": (1.2, 0.7), "initial_swing": (0.05, 0.03), "initial_swing_rate": (-0.02, 0.01)}


CASES = [
    ("CraneGym/Crane1D-v0", {"params": {"rope_length": 1.0}}, SWING, (-1,), C1D[0]),
    ("CraneGym/Crane1D-v0", {}, SWING, (-1,), C1D[0]),
    ("CraneGym/Crane1D-v0", {"params": {"rope_length": 2.5}}, SWING, (-1,), C1D[0]),
    (
        "CraneGym/HoistCrane-v0",
        {},
        {**SWING, "initial_length": 1.2, "target_length": 2.0},
        (-1,),
        {"obs": [0, 1, 2, 3], "action": [0]},
    ),
    # the rail x reflected: alpha is the swing in x; the rail y: beta the swing in y
    ("CraneGym/Crane2D-v0", {}, SWING_2D, (-1, 1), {"obs": [0, 2, 4, 5], "action": [0]}),
    ("CraneGym/Crane2D-v0", {}, SWING_2D, (1, -1), {"obs": [1, 3, 6, 7], "action": [1]}),
]


@pytest.mark.parametrize(("env_id", "kwargs", "start", "flip", "reflection"), CASES)
def test_the_reflected_crane_under_the_reflected_command_is_the_crane_reflected(
    env_id, kwargs, start, flip, reflection
):
    """What a ``mirror`` reflection asserts about a crane, checked on its physics: start
    the crane reflected (the other direction, the opposite swing) and drive it with the
    reflected commands, and every step's observation is the original's reflected, its
    reward and its end the same."""
    env, env_m = (gym.make(env_id, **kwargs) for _ in range(2))
    n, m = env.observation_space.shape[0], env.action_space.shape[0]
    [[obs_signs, act_signs]] = mirror_signs([reflection], n, m)
    obs_signs, act_signs = np.array(obs_signs, np.float32), np.array(act_signs, np.float32)
    reflected = dict(start)
    for key in ("distance", "target", "initial_swing", "initial_swing_rate"):
        if key in start:
            value = start[key]
            reflected[key] = tuple(f * v for f, v in zip(flip, value)) if isinstance(value, tuple) else -value
    actions = np.random.default_rng(3).uniform(-1, 1, size=(120, m)).astype(np.float32)
    obs, _ = env.reset(seed=0, options=start)
    obs_m, _ = env_m.reset(seed=0, options=reflected)
    first = obs
    np.testing.assert_allclose(obs_m, obs_signs * obs, atol=1e-7)
    for a in actions:
        obs, reward, term, trunc, _ = env.step(a)
        obs_m, reward_m, term_m, trunc_m, _ = env_m.step(act_signs * a)
        np.testing.assert_allclose(obs_m, obs_signs * obs, rtol=1e-6, atol=1e-7)
        assert reward_m == pytest.approx(reward, rel=1e-9, abs=1e-12)
        assert (term_m, trunc_m) == (term, trunc)
        if term or trunc:
            break
    # it moved and swung: not a check passed by a crane at rest
    assert np.abs(obs[:2] - first[:2]).max() > 0.05


def _model(use_sde: bool, zoom: list | None = None) -> PPO:
    venv = CoreVecEnv(ENV, 4, {})
    spec = [(0, 0.2), (4, 0.5)] if zoom is None else zoom
    venv = VecZoom(venv, [list(z) for z in spec])
    signs = mirror_signs(C1D, 5, 1, spec)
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
    sign = th.tensor(policy.mirror_signs[0][0])
    # the zoom of the position error (entry 5) changes sign with it, the rope length's does not
    assert policy.mirror_signs == [[[-1, -1, -1, -1, 1, -1, 1], [-1]]]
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
    sign = np.array(policy.mirror_signs[0][0], dtype=np.float32)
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
        "n_envs": 16,
        "n_steps": 32,
        "batch_size": 64,
        "n_epochs": 2,
        "eval_freq": 512,
        "obs_zoom": [[0, 0.2], [1, 0.2]],
        "mirror": C1D,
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
    signs = np.array([-1.0, 1.0, -1.0])
    batches = [rng.normal(loc=(0.3, 2.0, -0.1), scale=(1.0, 0.5, 0.2), size=(50, 3)) for _ in range(4)]
    mirrored, reference = MirroredRunningMeanStd([True, False, True]), RunningMeanStd(shape=(3,))
    for batch in batches:
        mirrored.update(batch)
        reference.update(np.concatenate([batch, batch * signs]))
    # equal but for the prior's weight (SB3's epsilon of 1e-4 counts, against 200 and 400)
    np.testing.assert_allclose(mirrored.mean, reference.mean, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(mirrored.var, reference.var, rtol=1e-5)
    assert mirrored.mean[0] == 0.0 and mirrored.mean[2] == 0.0
    # the count is of the observations seen, not of the reflections added
    assert mirrored.count == pytest.approx(200, abs=1e-3)


def test_two_reflections_average_over_their_four_combinations():
    """Crane2D's two rails: the policy is symmetric under each reflection and under both."""
    env = "CraneGym/Crane2D-v0"
    spec = [{"obs": [0, 2, 4, 5], "action": [0]}, {"obs": [1, 3, 6, 7], "action": [1]}]
    reflections = mirror_signs(spec, 9, 2)
    obs_group, act_group = group(reflections)
    assert obs_group.shape == (4, 9) and np.all(obs_group[0] == 1) and np.all(act_group[3] == -1)
    model = PPO(
        MirrorPolicy,
        CoreVecEnv(env, 2, {}),
        n_steps=8,
        batch_size=16,
        seed=0,
        device="cpu",
        policy_kwargs={"mirror_signs": reflections, "net_arch": [16, 16]},
    )
    obs = th.randn(32, 9)
    with th.no_grad():
        mean = model.policy.get_distribution(obs).distribution.mean
        value = model.policy.predict_values(obs)
        for o, a in zip(obs_group[1:], act_group[1:]):
            o, a = th.tensor(o, dtype=th.float32), th.tensor(a, dtype=th.float32)
            np.testing.assert_allclose(
                model.policy.get_distribution(obs * o).distribution.mean, a * mean, atol=1e-6
            )
            np.testing.assert_allclose(model.policy.predict_values(obs * o), value, atol=1e-6)
    assert mean.abs().max() > 1e-3


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ([], "non-empty list of"),
        ([0, 1], "reflections are {obs: \\[...\\], action: \\[...\\]}, got 0"),
        ([{"obs": [0]}], "reflections are"),
        ([{"obs": [], "action": [0]}], "changes the sign of some observation"),
        ([{"obs": [0, -1], "action": [0]}], "obs indices are integers >= 0, got -1"),
        ([{"obs": [0], "action": [1.5]}], "action indices are integers >= 0, got 1.5"),
        ([{"obs": [0, True], "action": [0]}], "integers >= 0, got True"),
        ([{"obs": [1, 0, 1], "action": [0]}], "obs lists an index twice"),
        ([{"obs": [0], "action": "0"}], "action must be a list of indices"),
        ([{"obs": [0], "action": [0]}, {"obs": [0], "action": [0]}], "lists a reflection twice"),
        ([{"obs": [i], "action": []} for i in range(4)], "lists 4 reflections; at most 3"),
    ],
)
def test_bad_mirror_is_named(spec, match):
    with pytest.raises(ValueError, match=match):
        check_mirror(spec)


def test_mirror_indices_past_the_observation_or_action_and_bad_signs_are_refused():
    with pytest.raises(ValueError, match="mirror obs index 5 is past the obs's 5 entries"):
        mirror_signs([{"obs": [0, 5], "action": [0]}], 5, 1)
    with pytest.raises(ValueError, match="mirror action index 1 is past the action's 1 entries"):
        mirror_signs([{"obs": [0], "action": [1]}], 5, 1)
    with pytest.raises(ValueError, match="mirror_signs must be 1-3 reflections"):
        PPO(
            MirrorPolicy,
            CoreVecEnv(ENV, 1, {}),
            device="cpu",
            policy_kwargs={"mirror_signs": [[[1, -1], [-1]]]},
        )


def test_config_checks_its_mirror():
    assert resolve_config("ppo", ENV, hyperparams={"mirror": C1D})["mirror"] == C1D
    with pytest.raises(ValueError, match="integers >= 0, got -2"):
        resolve_config("ppo", ENV, hyperparams={"mirror": [{"obs": [-2], "action": [0]}]})
    with pytest.raises(ValueError, match="mirror needs ppo with MlpPolicy, got sac"):
        resolve_config("sac", ENV, hyperparams={"mirror": C1D})


def test_only_a_fresh_normalizer_is_mirrored():
    reflections = mirror_signs(C1D, 5, 1)
    venv = VecNormalize(CoreVecEnv(ENV, 2, {}))
    mirror_normalizer(venv, reflections)
    assert isinstance(venv.obs_rms, MirroredRunningMeanStd)
    assert venv.obs_rms.flipped.tolist() == [True, True, True, True, False]
    used = VecNormalize(CoreVecEnv(ENV, 2, {}))
    used.reset()
    used.step(np.zeros((2, 1), dtype=np.float32))
    with pytest.raises(ValueError, match="replaces a fresh normalizer's statistics"):
        mirror_normalizer(used, reflections)


def test_a_crane_in_wind_is_not_mirrored(tmp_path):
    """The robust suite's wind blows one way: no reflection of the rail leaves it unchanged."""
    hp = {"n_envs": 4, "n_steps": 8, "batch_size": 32, "mirror": C1D}
    with pytest.raises(ValueError, match="conditions blow wind .* not symmetric under a reflection"):
        train("ppo", "CraneGym/Crane1DRobust-v0", 0, 32, None, tmp_path, progress=False, hyperparams=hp)
