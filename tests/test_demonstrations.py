"""Seeding SAC with a classical controller's demonstrations."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import SAC

import baselines
from agents.demonstrations import (
    DemonstrationCallback,
    check_demonstrations,
    clone_behaviour,
    collect,
    fill_replay_buffer,
    filtered_cloning_step,
)
from agents.train import train

ENV = "CraneGym/Crane1D-v0"
TASK = {"task": {"time_limit": 15.0}}


@pytest.fixture(scope="module")
def demos():
    return collect("zv", ENV, TASK, [{"rope_length": 1.2}, {"rope_length": 2.0}], episodes=4, seed=7)


def test_collect_records_the_controllers_own_transfers(demos):
    assert demos.successes == 4 and len(demos.returns) == 4
    n = len(demos)
    assert demos.observations.shape == demos.next_observations.shape == (n, 5)
    assert demos.actions.shape == (n, 1) and np.all(np.abs(demos.actions) <= 1.0)
    # Episodes are contiguous: each step's next observation is the following step's observation.
    ends = np.flatnonzero(demos.terminated | demos.truncated)
    assert len(ends) == 4 and ends[-1] == n - 1
    inner = np.setdiff1d(np.arange(n - 1), ends)
    np.testing.assert_array_equal(demos.next_observations[inner], demos.observations[inner + 1])
    # Replaying the first episode's actions on a fresh env gives the same observations (the
    # members alternate, so episode 0 ran on the 1.2 m rope with seed 7).
    env = gym.make(ENV, params={"rope_length": 1.2}, **TASK)
    obs, _ = env.reset(seed=7)
    np.testing.assert_allclose(obs, demos.observations[0], atol=1e-6)
    for k in range(ends[0] + 1):
        obs, reward, *_ = env.step(demos.actions[k])
        np.testing.assert_allclose(obs, demos.next_observations[k], atol=1e-5)
        assert reward == pytest.approx(demos.rewards[k], abs=1e-5)
    # The returns are the controller's own: the evaluation scores the same episodes alike.
    policy = baselines.make("zv", env)
    obs, _ = env.reset(seed=7)
    start, total = True, 0.0
    while True:
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        start = False
        obs, reward, term, trunc, _ = env.step(action)
        total += reward
        if term or trunc:
            break
    assert demos.returns[0] == pytest.approx(total, abs=1e-4)


def test_noisy_demonstrations_record_the_controllers_action_at_the_perturbed_state():
    noisy = collect("lqr", ENV, TASK, [{}], episodes=1, seed=3, noise=0.2)
    gap = np.abs(noisy.executed - noisy.actions)
    assert 0.1 < float(np.mean(gap)) < 0.3
    env = gym.make(ENV, **TASK)
    policy = baselines.make("lqr", env)
    obs, _ = env.reset(seed=3)
    for k in range(len(noisy)):
        np.testing.assert_allclose(obs, noisy.observations[k], atol=1e-5)
        action, _ = policy.predict(obs, episode_start=np.array([k == 0]))
        np.testing.assert_allclose(np.clip(action, -1.0, 1.0), noisy.actions[k], atol=1e-6)
        obs, *_ = env.step(noisy.executed[k])
    # The feedback law recovers from the noise: the episode still ends settled.
    assert noisy.successes == 1


def _sac(n_envs: int = 2) -> SAC:
    from stable_baselines3.common.env_util import make_vec_env

    venv = make_vec_env(lambda: gym.make(ENV, **TASK), n_envs=n_envs)
    return SAC("MlpPolicy", venv, batch_size=64, learning_rate=1e-3, seed=0, device="cpu")


def test_replay_buffer_holds_the_demonstrations(demos):
    model = _sac(n_envs=2)
    added = fill_replay_buffer(model, demos)
    assert added == (len(demos) // 2) * 2
    buf = model.replay_buffer
    assert buf.size() * 2 == added
    np.testing.assert_allclose(buf.observations[0], demos.observations[:2])
    np.testing.assert_allclose(buf.actions[0], demos.executed[:2])
    np.testing.assert_allclose(buf.rewards[0], demos.rewards[:2])
    # A settled end is a true end; the rest are not.
    ends = np.flatnonzero(demos.terminated[:added])
    flat_dones = buf.dones[: buf.size()].reshape(-1)
    np.testing.assert_array_equal(np.flatnonzero(flat_dones), ends)


def test_behaviour_cloning_fits_the_controllers_actions(demos):
    model = _sac()
    obs_t = torch.as_tensor(demos.observations)

    def gap() -> float:
        with torch.no_grad():
            act = model.actor(obs_t, deterministic=True).numpy()
        return float(np.mean(np.abs(act - demos.actions)))

    before = gap()
    mse = clone_behaviour(model, demos.observations, demos.actions, steps=1500, seed=0, std=0.2)
    after = gap()
    assert np.isfinite(mse)
    assert after < 0.1 < before, (before, after)
    # The exploration is the given constant spread everywhere.
    with torch.no_grad():
        _, log_std, _ = model.actor.get_action_dist_params(obs_t)
    np.testing.assert_allclose(log_std.numpy(), np.log(0.2), rtol=1e-6)


def test_q_filter_clones_only_where_the_critic_prefers_the_demonstration(demos):
    model = _sac()
    obs = demos.observations[:256]
    obs_t = torch.as_tensor(obs)
    with torch.no_grad():
        own = model.actor(obs_t, deterministic=True).numpy()
    before = [p.detach().clone() for p in model.actor.parameters()]
    # Demonstrating the actor's own actions: the critic cannot prefer them, nothing is kept
    # and the actor does not move.
    assert filtered_cloning_step(model, obs, own) == 0.0
    for p, q in zip(model.actor.parameters(), before):
        torch.testing.assert_close(p.detach(), q)
    # Against the controller's actions the untrained critic prefers some and not others.
    kept = filtered_cloning_step(model, obs, demos.actions[:256])
    assert 0.0 < kept < 1.0
    with torch.no_grad():
        q_demo = torch.min(torch.cat(model.critic(obs_t, torch.as_tensor(demos.actions[:256])), 1), 1).values
        q_own = torch.min(torch.cat(model.critic(obs_t, model.actor(obs_t, deterministic=True)), 1), 1).values
    assert 0.0 < float((q_demo > q_own).float().mean()) < 1.0


def test_bad_demonstration_entries_are_named():
    assert check_demonstrations({"controller": "zv"}, "sac")["episodes"] == 100
    with pytest.raises(ValueError, match="sac only.*'td3'"):
        check_demonstrations({"controller": "zv"}, "td3")
    with pytest.raises(ValueError, match="controller 'pid' unknown; allowed: uncontrolled, zv"):
        check_demonstrations({"controller": "pid"}, "sac")
    with pytest.raises(ValueError, match=r"unknown demonstrations key\(s\) \['epochs'\]"):
        check_demonstrations({"controller": "zv", "epochs": 3}, "sac")
    with pytest.raises(ValueError, match="episodes must be an integer >= 1, got 0"):
        check_demonstrations({"controller": "zv", "episodes": 0}, "sac")
    with pytest.raises(ValueError, match=r"std must be a number in \[0.001, 1\], got 0"):
        check_demonstrations({"controller": "zv", "std": 0}, "sac")
    with pytest.raises(ValueError, match=r"noise must be a number in \[0, 1\], got -0.1"):
        check_demonstrations({"controller": "zv", "noise": -0.1}, "sac")
    with pytest.raises(ValueError, match="keep_cloning must be true or false, got 'yes'"):
        check_demonstrations({"controller": "zv", "keep_cloning": "yes"}, "sac")
    with pytest.raises(ValueError, match="must be a dict"):
        check_demonstrations("zv", "sac")


def test_training_seeded_with_demonstrations_starts_from_the_controller(tmp_path):
    run = train(
        "sac",
        ENV,
        seed=1,
        n_timesteps=200,
        log_folder=tmp_path,
        progress=False,
        env_kwargs=TASK,
        hyperparams={
            "n_envs": 2,
            "param_pool": None,
            "learning_starts": 0,
            "eval_freq": 100,
            "eval_options": [{"distance": 1.0}, {"distance": -1.5}],
            "demonstrations": {
                "controller": "zv",
                "episodes": 6,
                "bc_steps": 800,
                "critic_steps": 50,
                "keep_cloning": True,
            },
        },
    )
    info = json.loads((run / "training.json").read_text())
    record = info["demonstrations"]
    assert record["controller"] == "zv" and record["demo_success"] == 1.0 and record["transitions"] > 0
    # The evaluation at the start scores the cloned controller: it already moves the payload
    # to the target, where a fresh SAC actor does not.
    first = info["evaluations"][0]
    assert first["timesteps"] == 0
    assert first["position_error"] < 0.2, first


def test_demonstration_callback_records_nothing_before_training():
    cb = DemonstrationCallback({"controller": "zv"}, ENV, TASK, [{}], seed=0)
    assert cb.record == {}
