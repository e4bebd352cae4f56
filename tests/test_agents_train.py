"""Training through the CLI, for every algorithm, and the batched training env."""

from __future__ import annotations

import json
import pickle

import gymnasium as gym
import numpy as np
import pytest
import yaml

from agents.config import ALGOS, load_hyperparams, resolve_config, schedules
from agents.core_vec_env import CoreVecEnv
from agents.train import algo_class
from crane_lab.cli import main

#: Just enough for every algorithm to take gradient steps within a few hundred env steps.
SMALL = {
    "ppo": {"n_envs": 8, "n_steps": 64, "batch_size": 64, "n_epochs": 2, "eval_freq": 160},
    "sac": {"learning_starts": 100, "eval_freq": 150},
    "td3": {"learning_starts": 100, "eval_freq": 150},
}


def small(algo: str) -> dict:
    """:data:`SMALL`, with the config's demonstrations (if any) cut to a couple of episodes."""
    hp = dict(SMALL[algo])
    demos = load_hyperparams(algo)["CraneGym/Crane1D-v0"].get("demonstrations")
    if demos:
        hp["demonstrations"] = {**demos, "episodes": 2, "bc_steps": 20, "critic_steps": 10}
    return hp


@pytest.mark.parametrize("algo", ALGOS)
def test_train_cli_writes_model_config_and_logs(algo, tmp_path, capsys):
    hp = {**small(algo), "eval_options": [{"distance": 0.5}, {"distance": -1.0}]}
    rc = main(
        [
            "train",
            "--algo",
            algo,
            "--env",
            "CraneGym/Crane1D-v0",
            "--seed",
            "3",
            "--n-timesteps",
            "300",
            "--log-folder",
            str(tmp_path),
            "--no-progress",
            "--env-kwargs",
            '{"task": {"time_limit": 10.0}}',
            "--hyperparams",
            json.dumps(hp),
        ]
    )
    assert rc == 0
    run = tmp_path / algo / "Crane1D-v0_3"
    assert str(run) in capsys.readouterr().out
    for name in ("model.zip", "best_model.zip", "config.yml", "training.json"):
        assert (run / name).stat().st_size > 0, name
    config = yaml.safe_load((run / "config.yml").read_text())
    assert (config["algo"], config["env_id"], config["seed"], config["n_timesteps"]) == (
        algo,
        "CraneGym/Crane1D-v0",
        3,
        300,
    )
    assert config["env_kwargs"]["task"] == {"time_limit": 10.0}
    info = json.loads((run / "training.json").read_text())
    assert info["timesteps"] >= 300 and info["train_seconds"] > 0
    # An evaluation ran during training and the crane metrics were logged.
    assert len(info["evaluations"]) >= 2
    assert set(info["final"]) >= {"transport_time", "residual_swing", "success", "return"}
    # A config seeded with demonstrations ran the seeding and evaluated the clone first.
    if "demonstrations" in config:
        assert info["demonstrations"]["transitions"] > 0
        assert info["evaluations"][0]["timesteps"] == 0
    events = list((run / "tb").rglob("events.out.tfevents.*"))
    assert events and events[0].stat().st_size > 0
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(events[0].parent))
    acc.Reload()
    assert {"eval/transport_time", "eval/residual_swing", "eval/success", "eval/return"} <= set(
        acc.Tags()["scalars"]
    )
    # Normalization statistics saved where the config normalizes.
    if load_hyperparams(algo)["CraneGym/Crane1D-v0"].get("normalize"):
        with (run / "vecnormalize.pkl").open("rb") as fh:
            norm = pickle.load(fh)
        assert norm.obs_rms.mean.shape == (5,)
    model = algo_class(algo).load(run / "model.zip", device="cpu")
    action, _ = model.predict(np.zeros(5, dtype=np.float32), deterministic=True)
    assert action.shape == (1,)


def test_every_algo_has_both_cranes():
    for algo in ALGOS:
        table = load_hyperparams(algo)
        assert {"CraneGym/Crane1D-v0", "CraneGym/Crane2D-v0"} <= set(table)


def test_linear_schedules_decay_to_zero_and_bad_ones_are_named():
    out = schedules({"learning_rate": "lin_3e-4", "clip_range": 0.2, "gamma": 0.99})
    lr = out["learning_rate"]
    assert lr(1.0) == pytest.approx(3e-4) and lr(0.5) == pytest.approx(1.5e-4) and lr(0.0) == 0.0
    assert out["clip_range"] == 0.2 and out["gamma"] == 0.99
    for bad in ("lin_", "lin_-1", "exp_3e-4", "lin_nan"):
        with pytest.raises(ValueError, match=f"learning_rate must be a number or 'lin_<value>'.*{bad!r}"):
            schedules({"learning_rate": bad})


def test_bad_algo_and_env_are_named():
    assert main(["train", "--algo", "a2c", "--log-folder", "/nonexistent"]) == 2
    with pytest.raises(ValueError, match="no entry for 'CraneGym/Nope-v0'.*CraneGym/Crane1D-v0"):
        resolve_config("sac", "CraneGym/Nope-v0")
    with pytest.raises(ValueError, match="n_timesteps"):
        resolve_config("sac", "CraneGym/Crane1D-v0", n_timesteps=0)


@pytest.mark.parametrize("env_id", ["CraneGym/Crane1D-v0", "CraneGym/Crane2D-v0"])
def test_core_vec_env_equals_the_gymnasium_env(env_id):
    """Same seed and actions: the batched training env gives the single env's observations,
    rewards and episode ends, and resets in the same step with the final observation kept."""
    kwargs = {"task": {"time_limit": 2.0}, "params": {"rope_length": 1.4}}
    venv = CoreVecEnv(env_id, 2, kwargs)
    venv.seed(7)
    obs_v = venv.reset()
    envs = [gym.make(env_id, **kwargs) for _ in range(2)]
    obs_s = [env.reset(seed=7 + i)[0] for i, env in enumerate(envs)]
    np.testing.assert_array_equal(obs_v, np.stack(obs_s))
    rng = np.random.default_rng(0)
    n_act = envs[0].action_space.shape[0]
    seen_done = 0
    for _ in range(60):
        actions = rng.uniform(-1, 1, size=(2, n_act)).astype(np.float32)
        obs_v, rew_v, done_v, infos = venv.step(actions)
        for i, env in enumerate(envs):
            obs, rew, term, trunc, _ = env.step(actions[i])
            assert rew_v[i] == pytest.approx(rew, abs=1e-6)
            assert done_v[i] == (term or trunc)
            if term or trunc:
                seen_done += 1
                np.testing.assert_allclose(infos[i]["terminal_observation"], obs, atol=1e-6)
                assert infos[i]["TimeLimit.truncated"] == (trunc and not term)
                obs, _ = env.reset()
            np.testing.assert_allclose(obs_v[i], obs, atol=1e-6)
    assert seen_done >= 2


def test_core_vec_env_pool_covers_every_rope_length():
    venv = CoreVecEnv("CraneGym/Crane1D-v0", 4, {}, {"rope_length": [1.2, 2.0]})
    venv.seed(0)
    obs = venv.reset()
    assert sorted({round(float(v), 3) for v in obs[:, 4]}) == [1.2, 2.0]
    with pytest.raises(ValueError, match="multiple"):
        CoreVecEnv("CraneGym/Crane1D-v0", 3, {}, {"rope_length": [1.2, 2.0]})


def test_parameter_pool_draws_every_member_reproducibly():
    from agents.wrappers import ParameterPool

    pool = ParameterPool("CraneGym/Crane1D-v0", {}, {"rope_length": [1.2, 2.0]})
    lengths = [pool.reset(seed=s)[0][4] for s in range(20)]
    assert {round(float(v), 3) for v in lengths} == {1.2, 2.0}
    again = [pool.reset(seed=s)[0][4] for s in range(20)]
    assert lengths == again
    obs, _ = pool.reset(seed=0)
    assert pool.observation_space.contains(obs)
    with pytest.raises(ValueError, match="param_pool"):
        ParameterPool("CraneGym/Crane1D-v0", {}, {"rope_length": []})


def test_core_vec_env_reports_why_an_episode_ended():
    # paper001 under random actions ends at the swing limit: a termination, not a success.
    venv = CoreVecEnv("CraneGym/Crane1D-v0", 4, {"preset": "paper001"})
    venv.seed(0)
    venv.reset()
    rng = np.random.default_rng(0)
    seen = []
    for _ in range(200):
        _, _, dones, infos = venv.step(rng.uniform(-1, 1, (4, 1)))
        seen += [(info["termination"], info["is_success"]) for done, info in zip(dones, infos) if done]
    assert ("swing_limit", False) in seen


def test_core_vec_env_takes_the_backend_and_reset_options_and_refuses_rendering():
    venv = CoreVecEnv("CraneGym/Crane1D-v0", 2, {"backend": "mujoco"})
    assert all(core.backend == "mujoco" for core in venv.cores)
    venv = CoreVecEnv("CraneGym/Crane1D-v0", 2, {})
    venv.set_options({"distance": 1.25})
    obs = venv.reset()
    index = venv.cores[0].observation_names.index("position_error")
    np.testing.assert_allclose(obs[:, index], -1.25)
    obs = venv.reset()  # the options held for one reset, as with DummyVecEnv
    assert not np.allclose(obs[:, index], -1.25)
    with pytest.raises(ValueError, match="does not render.*render_mode='rgb_array'"):
        CoreVecEnv("CraneGym/Crane1D-v0", 2, {"render_mode": "rgb_array"})
