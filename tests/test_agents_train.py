"""Training through the CLI, for every algorithm, and the batched training env."""

from __future__ import annotations

import json
import pickle

import gymnasium as gym
import numpy as np
import pytest
import yaml

import agents.train
from agents.config import ALGOS, evaluation_episodes, load_hyperparams, resolve_config, schedules
from agents.core_vec_env import CoreVecEnv
from agents.train import algo_class, evaluate_options
from crane_lab.cli import main

#: Just enough for every algorithm to take gradient steps within a few hundred env steps.
SMALL = {
    "ppo": {"n_envs": 16, "n_steps": 32, "batch_size": 64, "n_epochs": 2, "eval_freq": 160},
    "sac": {"learning_starts": 100, "eval_freq": 150},
    "td3": {"learning_starts": 100, "eval_freq": 150},
    "ppo_lstm": {"n_envs": 16, "n_steps": 32, "batch_size": 64, "n_epochs": 2, "eval_freq": 160},
}


def small(algo: str) -> dict:
    """:data:`SMALL`, with the config's demonstrations (if any) cut to a couple of episodes."""
    hp = dict(SMALL[algo])
    demos = load_hyperparams(algo)["CraneGym/Crane1D-v0"].get("demonstrations")
    if demos:
        hp["demonstrations"] = {**demos, "episodes": 2, "bc_steps": 20, "critic_steps": 10}
    return hp


@pytest.mark.parametrize("algo", ALGOS)
def test_train_cli_writes_model_config_and_logs(algo, tmp_path, capsys, monkeypatch):
    hp = {**small(algo), "eval_options": [{"distance": 0.5}, {"distance": -1.0}]}
    played = []

    def spy(policy, env, options, seed):
        result = evaluate_options(policy, env, options, seed)
        played.append([(option, episode["seed"]) for option, episode in zip(options, result.episodes)])
        return result

    monkeypatch.setattr(agents.train, "evaluate_options", spy)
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
    # Every evaluation played the episodes that choose the checkpoint, as the held-out check reads them.
    assert played and all(episodes == evaluation_episodes(config) for episodes in played)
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
    # Normalization statistics saved where the config normalizes, over the observation and
    # its zoom features (agents/obs_zoom.py) where the config has them.
    entry = load_hyperparams(algo)["CraneGym/Crane1D-v0"]
    seen = 5 + len(entry.get("obs_zoom") or [])
    if entry.get("normalize"):
        with (run / "vecnormalize.pkl").open("rb") as fh:
            norm = pickle.load(fh)
        assert norm.obs_rms.mean.shape == (seen,)
    model = algo_class(algo).load(run / "model.zip", device="cpu")
    action, _ = model.predict(np.zeros(seen, dtype=np.float32), deterministic=True)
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


def test_a_bad_parameter_pool_is_named():
    with pytest.raises(ValueError, match="param_pool must map parameter names to non-empty lists"):
        CoreVecEnv("CraneGym/Crane1D-v0", 2, {}, {"rope_length": []})


@pytest.mark.parametrize("key", ["vec_env", "frame_stack", "obs_estimator", "period_focus"])
def test_a_retired_trainer_key_is_refused_by_name(key):
    with pytest.raises(ValueError, match=f"{key}: no longer a trainer key"):
        resolve_config("ppo", "CraneGym/Crane1D-v0", hyperparams={key: 1})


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


#: A PPO run of a few gradient steps, for the commands that train several.
TINY_PPO = {"n_envs": 16, "n_steps": 8, "batch_size": 64, "n_epochs": 1, "eval_freq": 10**6}
TINY_PPO["eval_options"] = [{"distance": 0.5}, {"distance": 1.0}]


def tiny_train_args(folder) -> list[str]:
    return [
        "train", "--algo", "ppo", "--env", "CraneGym/Crane1D-v0", "--n-timesteps", "128",
        "--log-folder", str(folder), "--no-progress", "--env-kwargs", '{"task": {"time_limit": 3.0}}',
        "--hyperparams", json.dumps(TINY_PPO),
    ]  # fmt: skip


def test_train_seeds_writes_one_run_per_seed_and_their_statistics(tmp_path, capsys):
    assert main([*tiny_train_args(tmp_path), "--seeds", "4", "7"]) == 0
    printed = capsys.readouterr().out
    runs = sorted(p.name for p in (tmp_path / "ppo").iterdir() if p.is_dir())
    assert runs == ["Crane1D-v0_4", "Crane1D-v0_7"]
    for seed in (4, 7):
        config = yaml.safe_load((tmp_path / "ppo" / f"Crane1D-v0_{seed}" / "config.yml").read_text())
        assert config["seed"] == seed and config["n_steps"] == TINY_PPO["n_steps"]
    summary = json.loads((tmp_path / "ppo" / "Crane1D-v0_seeds.json").read_text())
    assert [r["seed"] for r in summary["runs"]] == [4, 7]
    assert all(len(r["returns"]) == 2 for r in summary["runs"])
    point, low, high = summary["iqm_return"]
    assert low <= point <= high
    assert "| 4 |" in printed and "| all | IQM" in printed
    with pytest.raises(ValueError, match=r"seeds must be distinct integers, at least one, got \[1, 1\]"):
        from crane_lab.experiments import train_seeds

        train_seeds("ppo", "CraneGym/Crane1D-v0", [1, 1])
    assert main([*tiny_train_args(tmp_path), "--executor", "ray"]) == 2
    assert "give them with --seeds" in capsys.readouterr().err


SPACE = """learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}
policy_kwargs.log_std_init: {choices: [-1.0, -2.0]}
"""


def tiny_tune_args(storage, space, trials) -> list[str]:
    return [
        "tune", "--algo", "ppo", "--env", "CraneGym/Crane1D-v0", "--trials", str(trials),
        "--search-space", str(space), "--storage", str(storage), "--n-timesteps", "128",
        "--env-kwargs", '{"task": {"time_limit": 3.0}}', "--hyperparams", json.dumps(TINY_PPO),
    ]  # fmt: skip


def test_tune_finishes_resumes_and_writes_a_yml_entry(tmp_path, capsys):
    import optuna

    from crane_lab.tune import _study

    space = tmp_path / "space.yml"
    space.write_text(SPACE)
    storage = tmp_path / "sweep"
    assert main(tiny_tune_args(storage, space, 1)) == 0
    assert "1 trials finished (1 by this call)" in capsys.readouterr().out
    # Stopped mid-trial: a trial left running in the study.
    _study(storage.resolve(), "ppo", "CraneGym/Crane1D-v0", 0).ask()
    assert main(tiny_tune_args(storage, space, 2)) == 0
    out = capsys.readouterr().out
    assert "2 trials finished (1 by this call; 1 interrupted trial(s) run again)" in out
    assert sorted(p.name for p in (storage / "runs").iterdir()) == ["trial_0", "trial_2"]
    study = optuna.load_study(
        study_name="ppo-CraneGym/Crane1D-v0", storage=f"sqlite:///{storage / 'study.db'}"
    )
    states = [t.state.name for t in study.trials]
    assert states == ["COMPLETE", "FAIL", "COMPLETE"]
    # The entry: the config with the best trial's values, the file's own budget.
    entry = yaml.safe_load((storage / "best.yml").read_text())["CraneGym/Crane1D-v0"]
    best = study.best_trial.params
    assert entry["learning_rate"] == best["learning_rate"]
    assert entry["policy_kwargs"]["log_std_init"] == best["policy_kwargs.log_std_init"]
    assert entry["policy_kwargs"]["net_arch"] == [64, 64]
    assert entry["n_timesteps"] == resolve_config("ppo", "CraneGym/Crane1D-v0")["n_timesteps"]
    assert entry == {**resolve_config("ppo", "CraneGym/Crane1D-v0", hyperparams=entry)}
    # Nothing left to run.
    assert main(tiny_tune_args(storage, space, 2)) == 0
    assert "2 trials finished (0 by this call)" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("gama: {low: 0.9, high: 0.99}\n", r"'gama' is not a key of the ppo config .*gamma"),
        ("gamma: {low: 0.99, high: 0.9}\n", r"needs low < high"),
        ("learning_rate: {low: 0.0, high: 0.1, log: true}\n", r"low > 0 with log"),
        ("gamma: {choices: []}\n", r"choices must be a non-empty list"),
        ("gamma: [0.9, 0.99]\n", r"'gamma' must be a dict"),
        ("n_epochs: {low: 1, high: 5, type: long}\n", r"type must be float or int, got 'long'"),
    ],
)
def test_bad_search_spaces_are_named(tmp_path, text, message):
    from crane_lab.tune import load_space

    path = tmp_path / "space.yml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_space(path, "ppo", "CraneGym/Crane1D-v0")


def test_recurrent_agent_carries_its_memory_through_evaluation(tmp_path):
    """``ppo_lstm``: the loaded agent returns its LSTM state, the state changes the next
    action (the same observation with a fresh memory acts otherwise), and the run's own
    final evaluation is reproduced from the saved model."""
    import crane_gym
    from agents.pretrained import load_run
    from agents.train import train

    hp = {**SMALL["ppo_lstm"], "eval_options": [{"distance": 0.5}, {"distance": -1.0}]}
    env_kwargs = {"task": {"time_limit": 10.0}}
    run = train(
        "ppo_lstm", "CraneGym/Crane1D-v0", 1, 512, env_kwargs, tmp_path, progress=False, hyperparams=hp
    )
    policy = load_run(run / "model.zip")
    obs = np.array([0.3, 0.1, 0.05, -0.2, 1.0], dtype=np.float32)
    first, state = policy.predict(obs, episode_start=np.array([True]))
    assert state is not None and len(state) == 2  # the actor's and the critic's (h, c)
    again, _ = policy.predict(obs, state=state, episode_start=np.array([False]))
    fresh, _ = policy.predict(obs, state=state, episode_start=np.array([True]))
    assert np.array_equal(fresh, first) and not np.array_equal(again, first)
    env = gym.make("CraneGym/Crane1D-v0", **env_kwargs)
    result = crane_gym.evaluate(policy, env, n_episodes=2, seed=10_000 + 1, options=hp["eval_options"])
    final = json.loads((run / "training.json").read_text())["final"]
    assert result.summary["return"] == pytest.approx(final["return"], abs=1e-9)


def test_every_trainer_knob_is_set_by_a_shipped_config():
    """The trainer reads only knobs a shipped config sets (the rest went to
    docs/experiments.md); ``env_kwargs`` is the command line's (``--env-kwargs``)."""
    from agents.config import AGENTS
    from agents.knobs import TRAINER_KEYS

    used = {"env_kwargs"}
    for algo in AGENTS:
        for entry in load_hyperparams(algo).values():
            used |= set(entry) & set(TRAINER_KEYS)
    assert used == set(TRAINER_KEYS), set(TRAINER_KEYS) - used


def test_the_env_package_knows_no_training_knob():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "crane_gym"
    words = ("distance_focus", "focus_fraction", "distance_sampling", "set_tolerances", "period_travel")
    hits = [(p.name, w) for p in root.rglob("*.py") for w in words if w in p.read_text()]
    assert hits == []


def test_configs_are_configs():
    """A hyperparameter file carries a line or two of comment per entry; the probes are in
    docs/experiments.md."""
    from importlib import resources

    for path in resources.files("agents").joinpath("hyperparams").iterdir():
        comments = [line for line in path.read_text().splitlines() if line.lstrip().startswith("#")]
        assert len(comments) <= 40, (path.name, len(comments))
