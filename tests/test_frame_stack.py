"""Stacked observations (``frame_stack``): the single-env policy sees what SB3's
``VecFrameStack`` fed the model in training, and a trained stacked agent reloads."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecFrameStack

import crane_gym
from agents.config import resolve_config
from agents.core_vec_env import CoreVecEnv
from agents.pretrained import load_run
from agents.train import stack_frames, train


def test_stack_frames_equals_sb3_vec_frame_stack_across_episode_ends():
    # Short episodes under a random policy, so that the stack is reset several times.
    venv = CoreVecEnv("CraneGym/Crane1DRobust-v0", 3, {"task": {"time_limit": 1.5, "hold_time": 0.5}})
    venv.seed(4)
    stacked = VecFrameStack(venv, 4)
    obs = stacked.reset()
    dim = venv.observation_space.shape[0]
    assert stacked.observation_space.shape == (4 * dim,)
    rng = np.random.default_rng(0)
    histories: list[np.ndarray | None] = [None] * 3
    starts = np.ones(3, dtype=bool)
    ends = 0
    for _ in range(70):
        for i in range(3):
            # The newest frame is the env's own observation; the rest is the history.
            histories[i] = stack_frames(histories[i], obs[i, -dim:], 4, bool(starts[i]))
            np.testing.assert_array_equal(histories[i], obs[i])
        obs, _, starts, infos = stacked.step(rng.uniform(-1, 1, (3, 1)))
        ends += int(starts.sum())
        for i in np.flatnonzero(starts):
            # The episode's last observation, stacked, is what PPO bootstraps from.
            last = stack_frames(histories[i], infos[i]["terminal_observation"][-dim:], 4, False)
            np.testing.assert_array_equal(last, infos[i]["terminal_observation"])
    assert ends >= 3


def test_a_stacked_agent_trains_and_its_loaded_policy_reproduces_its_evaluation(tmp_path):
    options = [{}, {}]
    hp = {
        "frame_stack": 3,
        "n_envs": 8,
        "n_steps": 32,
        "batch_size": 64,
        "n_epochs": 1,
        "eval_freq": 256,
        "eval_options": options,
        "train_task": {"time_limit": 5.0},
        "policy_kwargs": {"net_arch": [16], "activation_fn": "tanh"},
    }
    env_id = "CraneGym/HoistCraneRobust-v0"
    run = train(
        "ppo",
        env_id,
        seed=1,
        n_timesteps=512,
        env_kwargs={"task": {"time_limit": 6.0}},
        log_folder=tmp_path,
        progress=False,
        hyperparams=hp,
    )
    info = json.loads((run / "training.json").read_text())
    policy = load_run(run / "model.zip")
    assert policy.frame_stack == 3
    assert policy.model.observation_space.shape == (21,)
    env = gym.make(env_id, task={"time_limit": 6.0})
    result = crane_gym.evaluate(policy, env, n_episodes=2, seed=10_001, options=options)
    assert result.summary["return"] == pytest.approx(info["final"]["return"], abs=1e-9)
    # A stateless call (no history given) is the first step of an episode.
    obs, _ = env.reset(seed=3)
    first, history = policy.predict(obs)
    again, _ = policy.predict(obs, state=history, episode_start=np.array([True]))
    np.testing.assert_array_equal(first, again)
    assert history.shape == (21,) and np.all(history[:14] == 0)


@pytest.mark.parametrize("value", [0, -1, 2.0, "2", True])
def test_bad_frame_stack_is_named(value):
    with pytest.raises(ValueError, match=f"frame_stack must be an integer >= 1, got {value!r}"):
        resolve_config("ppo", "CraneGym/Crane1D-v0", hyperparams={"frame_stack": value})


def test_a_residual_agent_refuses_a_stack():
    with pytest.raises(ValueError, match="frame_stack must be 1"):
        resolve_config("ppo_residual", "CraneGym/Crane1D-v0", hyperparams={"frame_stack": 2})
