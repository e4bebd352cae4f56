"""The shipped agents load, take raw observations, and reproduce their recorded scores."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import crane_gym
from agents import load_pretrained
from agents.config import resolve_config
from agents.pretrained import available, metadata, recorded_tasks, score, seeds

PAIRS = available()
#: Every shipped seed of every served agent.
SEEDED = [(env_id, algo, seed) for env_id, algo in PAIRS for seed in seeds(env_id, algo)]
#: Episodes of each recorded task set replayed here (the rest stay for the benchmark).
SUBSET = 2


def test_agents_are_shipped_for_every_crane():
    envs = {env_id for env_id, _ in PAIRS}
    assert {"CraneGym/Crane1D-v0", "CraneGym/Crane2D-v0"} <= envs


@pytest.mark.parametrize(("env_id", "algo", "seed"), SEEDED)
def test_shipped_agent_reaches_its_recorded_score(env_id, algo, seed):
    meta = metadata(env_id, algo, seed=seed)
    # The record of how it was trained: the shipped config's budget, spent in full, and
    # the measured wall-clock time (machine-dependent, reported rather than pinned).
    assert meta["training"]["timesteps"] >= meta["config"]["n_timesteps"]
    assert meta["training"]["train_seconds"] > 0
    # Trained with the shipped hyperparameters: the recorded config is the yml entry.
    recorded = {k: v for k, v in meta["config"].items() if k not in ("algo", "env_id", "seed")}
    # The records name the batched core they trained on (vec_env: core), the trainer's only
    # vector env since the key was retired.
    assert recorded.pop("vec_env", "core") == "core"
    assert recorded == resolve_config(algo, env_id)
    env_kwargs, options, base_seed = recorded_tasks(meta)
    policy = load_pretrained(env_id, algo, seed=seed)
    got = score(policy, env_id, env_kwargs, options[:SUBSET], base_seed)
    for ep, want in zip(got, meta["score"]["episodes"][:SUBSET]):
        assert ep["success"] == want["success"]
        assert ep["transport_time"] == pytest.approx(want["transport_time"], abs=1e-9)
        assert ep["residual_swing"] == pytest.approx(want["residual_swing"], abs=1e-6)
        assert ep["return"] == pytest.approx(want["return"], abs=1e-6)


@pytest.mark.parametrize(("env_id", "algo"), PAIRS[:1])
def test_normalization_is_folded_in(env_id, algo):
    """predict() takes the env's raw observation: scoring through crane_gym.evaluate works
    like any policy, and the action differs from the model's on the unnormalized input."""
    policy = load_pretrained(env_id, algo)
    env = gym.make(env_id)
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs, deterministic=True)
    assert action.shape == env.action_space.shape
    assert np.all(np.abs(action) <= 1.0)
    if policy.normalizer is not None:
        # Along a transfer (a bang-bang start saturates either way).
        differs, done = False, False
        while not (differs or done):
            action, _ = policy.predict(obs, deterministic=True)
            # The model's own input is the observation with its zoom features, unnormalized.
            seen = policy.features(obs)
            raw, _ = policy.model.predict(seen, deterministic=True)
            differs = not np.allclose(raw, action)
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
        assert differs
    result = crane_gym.evaluate(policy, env, n_episodes=1, seed=0, options={"distance": 1.0})
    assert result.summary["episodes"] == 1


def test_missing_agent_names_the_available_pairs():
    listed = ", ".join(f"({e}, {a})" for e, a in PAIRS)
    with pytest.raises(ValueError) as err:
        load_pretrained("CraneGym/Nope-v0", "sac")
    assert "no pretrained agent for (CraneGym/Nope-v0, sac)" in str(err.value)
    assert listed in str(err.value)
    with pytest.raises(ValueError, match="unknown algorithm 'dqn'"):
        load_pretrained("CraneGym/Crane1D-v0", "dqn")
