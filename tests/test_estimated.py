"""``obs_estimator``: an agent sees the robust sensor through the Kalman filter and delay
predictor the classical controllers get -- the same estimate, in training and wherever it
acts -- and the estimate is closer to the crane's true state than the sensor is."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecEnvWrapper

import baselines
import crane_gym
from agents.config import resolve_config
from agents.core_vec_env import CoreVecEnv, per_crane
from agents.estimated import EstimatedPolicy, VecEstimate, estimator
from agents.pretrained import load_run
from agents.train import train

ENV = "CraneGym/Crane1DRobust-v0"


def test_a_controller_fed_the_agents_estimate_is_the_benchmarks_controller():
    """EstimatedPolicy around a controller on the raw sensor is exactly the controller the
    benchmark scores on the robust suite (which sees through the estimator)."""
    env = gym.make(ENV)
    raw = baselines.make("lqr_digital_redesign", env, estimator=False)
    through = crane_gym.evaluate(EstimatedPolicy(raw, env), env, n_episodes=3, seed=11)
    scored = crane_gym.evaluate(baselines.make("lqr_digital_redesign", env), env, n_episodes=3, seed=11)
    assert [e["return"] for e in through.episodes] == [e["return"] for e in scored.episodes]
    assert [e["return"] for e in through.episodes] != [
        e["return"] for e in crane_gym.evaluate(raw, env, n_episodes=3, seed=11).episodes
    ]


def test_the_estimate_is_closer_to_the_true_state_than_the_sensor():
    """On the batched core, under the robust draws (delays, noise, quantization, wind),
    the filter's present estimate of the swing angle and the trolley speed tracks the true
    state better than the delayed, noisy reading does."""
    n = 8
    venv = CoreVecEnv(ENV, n, {"task": {"time_limit": 25.0}})
    wrapped = VecEstimate(venv, per_crane(venv, ENV, estimator, "test"))
    controllers = per_crane(venv, ENV, lambda e: baselines.make("lqr", e, estimator=False), "test")
    wrapped.seed(3)
    shown = wrapped.reset()
    names = gym.make(ENV).unwrapped.observation_names
    cols = [names.index("theta"), names.index("trolley_x_dot")]
    est_err, raw_err = [], []
    start = np.ones(n, dtype=bool)
    for _ in range(300):
        actions = np.stack(
            [c.predict(shown[i], episode_start=start[i : i + 1])[0] for i, c in enumerate(controllers)]
        )
        shown, _, done, _ = wrapped.step(actions)
        start = done
        truth = np.concatenate([core.true_observation() for core in venv.cores])
        raw = np.concatenate([core.observe() for core in venv.cores])
        batch = wrapped.batch
        for i in range(n):
            if done[i]:
                continue
            present = dict(zip(batch.obs_cols, batch.estimate[i, batch.state_rows]))
            est_err.append([present[c] - truth[i, c] for c in cols])
            raw_err.append([raw[i, c] - truth[i, c] for c in cols])
    est_rms = np.sqrt(np.mean(np.square(est_err), axis=0))
    raw_rms = np.sqrt(np.mean(np.square(raw_err), axis=0))
    assert np.all(est_rms < 0.8 * raw_rms), (est_rms, raw_rms)


def test_the_wrapper_keeps_the_space_and_restarts_each_filter_with_its_episode():
    venv = CoreVecEnv(ENV, 2, {"task": {"time_limit": 2.0}})
    wrapped = VecEstimate(venv, per_crane(venv, ENV, estimator, "test"))
    assert wrapped.observation_space == venv.observation_space
    wrapped.seed(0)
    wrapped.reset()
    for _ in range(45):  # 2 s episodes of 50 ms steps end by the 40th
        obs, _, done, infos = wrapped.step(np.zeros((2, 1)))
        if done.any():
            break
    assert done.all()
    assert all(info["terminal_observation"].shape == obs[0].shape for info in infos)
    assert np.all(wrapped.batch.step == 0)
    with pytest.raises(ValueError, match=r"need one estimator per sub-env \(2\), got 1"):
        VecEstimate(venv, wrapped.estimators[:1])


def test_bad_estimator_configs_are_named():
    with pytest.raises(ValueError, match="obs_estimator must be true or false, got 'yes'"):
        resolve_config("ppo", ENV, hyperparams={"obs_estimator": "yes"})
    with pytest.raises(ValueError, match="vec_env must be core, got 'dummy'"):
        resolve_config("ppo", ENV, hyperparams={"obs_estimator": True, "vec_env": "dummy"})
    with pytest.raises(ValueError, match="already sees through the estimator"):
        resolve_config("ppo_residual", ENV, hyperparams={"obs_estimator": True})
    with pytest.raises(ValueError, match=r"obs_estimator needs a point-mass 1D, 2D or hoisting crane"):
        estimator(gym.make("CraneGym/Crane1D-v0"))


def test_an_agent_trained_with_the_estimator_acts_through_it_in_evaluation(tmp_path):
    hp = {
        "n_envs": 8,
        "n_steps": 64,
        "batch_size": 64,
        "n_epochs": 2,
        "eval_freq": 256,
        "obs_estimator": True,
        "eval_options": [{}, {}],
    }
    env_kwargs = {"task": {"time_limit": 10.0}}
    run = train("ppo", ENV, 2, 512, env_kwargs, tmp_path, progress=False, hyperparams=hp)
    policy = load_run(run / "model.zip")
    assert isinstance(policy, EstimatedPolicy)
    env = gym.make(ENV, **env_kwargs)
    result = crane_gym.evaluate(policy, env, n_episodes=2, seed=10_000 + 2, options=hp["eval_options"])
    final = json.loads((run / "training.json").read_text())["final"]
    assert result.summary["return"] == pytest.approx(final["return"], abs=1e-9)


class _Raw(VecEnvWrapper):
    """Keeps each step's raw observations and final observations, before the estimator."""

    def reset(self):
        self.obs = self.venv.reset()
        return self.obs.copy()

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        self.obs = obs.copy()
        self.last = [np.array(info["terminal_observation"]) if d else None for d, info in zip(done, infos)]
        return obs, reward, done, infos


@pytest.mark.parametrize("env_id", [ENV, "CraneGym/Crane2DRobust-v0", "CraneGym/HoistCraneRobust-v0"])
def test_the_batched_filters_are_the_estimator_row_by_row(env_id):
    """VecEstimate's batched filters show what one KalmanPredictor per crane shows, through
    random actions, autoresets and the hoist's gain schedule (to 1e-12: the batch sums the
    same products in another order)."""
    n = 6
    venv = CoreVecEnv(env_id, n, {"task": {"time_limit": 3.0}})
    raw = _Raw(venv)
    wrapped = VecEstimate(raw, per_crane(venv, env_id, estimator, "test"))
    reference = per_crane(venv, env_id, estimator, "test")
    wrapped.seed(5)
    rng = np.random.default_rng(0)

    def close(shown, expected):
        np.testing.assert_allclose(shown, np.float32(expected), rtol=1e-6, atol=1e-6)

    shown = wrapped.reset()
    for i, est in enumerate(reference):
        close(shown[i], est.observe(raw.obs[i], True))
    lengths, restarts = set(), 0
    for _ in range(150):  # 3 s episodes of 50 ms steps: each crane restarts twice or more
        actions = rng.uniform(-1.0, 1.0, (n, venv.action_space.shape[0]))
        for i, est in enumerate(reference):
            est.record(actions[i])
        shown, _, done, infos = wrapped.step(actions)
        for i, est in enumerate(reference):
            if done[i]:
                close(infos[i]["terminal_observation"], est.observe(raw.last[i], False))
                restarts += 1
            close(shown[i], est.observe(raw.obs[i], bool(done[i])))
            assert np.abs(est.estimate - wrapped.batch.estimate[i]).max() < 1e-12
            lengths.add(float(wrapped.batch.length[i]))
    assert restarts >= 2 * n
    if "Hoist" in env_id:
        assert len(lengths) > n  # the gain schedule moved


def test_the_batch_names_what_its_rows_disagree_on_and_a_wrong_number_of_rows():
    from dataclasses import replace

    from baselines.estimation import BatchKalmanPredictor

    env = gym.make(ENV)
    same, other = estimator(env), estimator(env)
    other.sensor = replace(other.sensor, delay=other.sensor.delay + 1)
    with pytest.raises(ValueError, match="need one sensor delay, drive delay, rate limit"):
        BatchKalmanPredictor([same, other])
    with pytest.raises(ValueError, match="needs at least one designer, got none"):
        BatchKalmanPredictor([])
    batch = BatchKalmanPredictor([same, same])
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match=r"one observation and one episode_start per row \(2\), got 1 and 2"):
        batch.observe(obs[None], np.ones(2, dtype=bool))
