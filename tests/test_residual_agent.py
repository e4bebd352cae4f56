"""Residual RL: the agent's action is a bounded correction on a named classical controller,
the controller is told of each episode start in training and in evaluation alike, and the
residual agent ships and is benchmarked under its own name."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import baselines
import crane_gym
from agents.config import AGENTS, base_algo, resolve_config
from agents.core_vec_env import CoreVecEnv
from agents.pretrained import available, export, load_pretrained
from agents.residual import ResidualPolicy, ResidualVecEnv, check_residual, combine, training_bases
from agents.train import train

ENV = "CraneGym/Crane1D-v0"
SPEC = {"base": "zv", "scale": 0.5}


class Constant:
    """A stand-in residual model: always the same action (it sees the augmented observation)."""

    def __init__(self, value: float) -> None:
        self.value = value
        self.seen: list[np.ndarray] = []

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        self.seen.append(np.asarray(observation))
        return np.full(1, self.value, dtype=np.float32), state


def test_a_zero_residual_is_the_controller_itself():
    env = gym.make(ENV)
    zero = ResidualPolicy(Constant(0.0), SPEC, env)
    options = {"distance": 1.8}
    with_residual = crane_gym.evaluate(zero, env, n_episodes=1, seed=0, options=options).episodes[0]
    alone = crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=1, seed=0, options=options)
    assert with_residual["return"] == alone.episodes[0]["return"]
    assert with_residual["transport_time"] == alone.episodes[0]["transport_time"]
    # The agent saw the observation with the controller's action appended.
    assert zero.agent.seen[0].shape == (env.observation_space.shape[0] + 1,)


def test_on_the_robust_suite_the_controller_sees_through_its_estimator():
    """Under a delayed, noisy sensor the residual agent's controller is the one the benchmark
    scores: fed through the Kalman filter and delay predictor, in training and evaluation."""
    env_id = "CraneGym/Crane1DRobust-v0"
    spec = {"base": "lqr_digital_redesign", "scale": 0.5}
    env = gym.make(env_id)
    zero = ResidualPolicy(Constant(0.0), spec, env)
    assert isinstance(zero.base, baselines.KalmanPredictor)
    with_residual = crane_gym.evaluate(zero, env, n_episodes=2, seed=3)
    alone = crane_gym.evaluate(baselines.make(spec["base"], env), env, n_episodes=2, seed=3)
    assert [e["return"] for e in with_residual.episodes] == [e["return"] for e in alone.episodes]
    venv = CoreVecEnv(env_id, 2, {"task": {"time_limit": 25.0}})
    assert all(isinstance(b, baselines.KalmanPredictor) for b in training_bases(venv, env_id, spec))


def test_the_correction_is_scaled_and_the_action_stays_in_bounds():
    base = np.array([[0.2], [0.9], [-0.95]])
    assert combine(base, np.ones((3, 1)), 0.5) == pytest.approx(np.array([[0.7], [1.0], [-0.45]]))
    assert combine(base, np.full((3, 1), -7.0), 0.5) == pytest.approx(np.array([[-0.3], [0.4], [-1.0]]))


def test_the_vector_env_steps_the_controllers_it_corrects():
    """With a zero residual, every crane of the batch runs its own controller's transfer:
    the first episode's return equals the controller's on the Gymnasium env."""
    venv = CoreVecEnv(ENV, 4, {"task": {"time_limit": 20.0}}, {"rope_length": [1.3, 1.95]})
    residual = ResidualVecEnv(venv, training_bases(venv, ENV, SPEC), SPEC["scale"])
    assert residual.observation_space.shape == (venv.observation_space.shape[0] + 1,)
    venv.set_options({"distance": 1.2})
    residual.seed(5)
    obs = residual.reset()
    assert np.all(np.abs(obs[:, -1]) <= 1.0)
    returns = {}
    while len(returns) < 4:
        obs, _, done, infos = residual.step(np.zeros((4, 1)))
        for i in np.flatnonzero(done):
            returns.setdefault(int(i), infos[i]["episode"]["r"])
            assert infos[i]["terminal_observation"].shape == obs[i].shape
    for i, length in enumerate((1.3, 1.3, 1.95, 1.95)):
        env = gym.make(ENV, params={"rope_length": length}, task={"time_limit": 20.0})
        want = crane_gym.evaluate(baselines.make("zv", env), env, 1, seed=0, options={"distance": 1.2})
        assert returns[i] == pytest.approx(want.episodes[0]["return"], abs=1e-4), i


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"base": "pid", "scale": 0.5}, r"residual base 'pid' unknown; allowed: .*zv"),
        ({"base": "zv", "scale": 0.0}, r"scale must be a number in \(0, 2\], got 0.0"),
        ({"base": "zv", "scale": "big"}, r"scale must be a number in \(0, 2\], got 'big'"),
        ({"base": "zv"}, r"keys base and scale, got \{'base': 'zv'\}"),
    ],
)
def test_bad_residual_specs_are_named(spec, message):
    with pytest.raises(ValueError, match=message):
        check_residual(spec)


def test_residual_agents_have_their_own_configs(monkeypatch):
    from agents import config as cfg

    assert "ppo_residual" in AGENTS and base_algo("ppo_residual") == "ppo"
    config = resolve_config("ppo_residual", ENV)
    assert config["residual"] == check_residual(config["residual"])
    with pytest.raises(ValueError, match="ppo learns from scratch; a residual config goes to ppo_residual"):
        resolve_config("ppo", ENV, hyperparams={"residual": SPEC})
    with pytest.raises(ValueError, match="has no entry for 'CraneGym/Crane2D-v0'"):
        resolve_config("sac_residual", "CraneGym/Crane2D-v0")
    entry = {k: v for k, v in config.items() if k != "residual"}
    monkeypatch.setattr(cfg, "load_hyperparams", lambda algo: {ENV: entry})
    with pytest.raises(ValueError, match="lacks residual"):
        resolve_config("ppo_residual", ENV)


def test_a_trained_residual_agent_ships_and_is_benchmarked_under_its_name(tmp_path):
    from crane_lab.benchmark import Task, run_env

    tiny = {"n_envs": 8, "n_steps": 16, "batch_size": 64, "n_epochs": 1, "eval_freq": 10**9}
    tiny["eval_options"] = [{"distance": 0.5}]
    run = train("ppo_residual", ENV, 0, 128, {"task": {"time_limit": 5.0}}, tmp_path / "runs", False, tiny)
    assert run.parent.name == "ppo_residual"
    export(run, tmp_path / "shipped")
    assert available(tmp_path / "shipped") == [(ENV, "ppo_residual")]
    policy = load_pretrained(ENV, "ppo_residual", tmp_path / "shipped")
    assert isinstance(policy, ResidualPolicy) and policy.spec == SPEC
    # Designed for each task's crane, like the classical controllers.
    other = gym.make(ENV, params={"rope_length": 1.3})
    assert policy.for_env(other).base.design.rope_length == pytest.approx(1.3)
    tasks = [Task("d=+1.0 m", {}, {"distance": 1.0})]
    _, results, _, _ = run_env(ENV, tasks, progress=False, folder=tmp_path / "shipped")
    kinds = {r.name: r.kind for r in results}
    assert kinds["ppo_residual on zv (agent)"] == "agent"
    assert "ppo (agent)" not in kinds
