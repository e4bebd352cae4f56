"""Evaluation entries with crane ``params`` (agents/eval_tasks.py): each such episode runs on
its own crane, the rest as before, with the task set's seeds."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest

import baselines
import crane_gym
from agents.eval_tasks import check_entries, evaluate_entries
from agents.train import train
from crane_gym.evaluation import without_timing

ENV_ID = "CraneGym/Crane1D-v0"


def zv_for(env: gym.Env):
    return baselines.make("zv", env)


def test_an_entry_with_params_runs_on_that_crane_and_the_others_do_not_change():
    entries = [{"distance": 1.8}, {"distance": 0.5, "params": {"rope_length": 2.2}}, {"distance": -1.5}]
    env = gym.make(ENV_ID)
    got = evaluate_entries(zv_for, env, {}, entries, seed=7)
    plain = crane_gym.evaluate(
        zv_for(env), env, n_episodes=3, seed=7, options=[{"distance": d} for d in (1.8, 0.5, -1.5)]
    )
    env.close()
    long = gym.make(ENV_ID, params={"rope_length": 2.2})
    alone = crane_gym.evaluate(zv_for(long), long, n_episodes=1, seed=8, options=[{"distance": 0.5}])
    long.close()
    assert [ep["seed"] for ep in got.episodes] == [7, 8, 9]
    for k in (0, 2):
        assert got.episodes[k]["transport_time"] == plain.episodes[k]["transport_time"]
        assert got.episodes[k]["return"] == plain.episodes[k]["return"]
    # The 2.2 m rope swings slower: zv's shaped move is another one than on the 1.628 m rope.
    assert got.episodes[1]["transport_time"] == alone.episodes[0]["transport_time"]
    assert got.episodes[1]["transport_time"] != plain.episodes[1]["transport_time"]
    assert got.summary["return"] == pytest.approx(sum(ep["return"] for ep in got.episodes) / 3)


def test_a_set_without_params_is_the_plain_evaluation():
    entries = [{"distance": 1.0}, {"distance": 2.5}]
    env = gym.make(ENV_ID)
    got = evaluate_entries(zv_for, env, {}, entries, seed=0)
    plain = crane_gym.evaluate(zv_for(env), env, n_episodes=2, seed=0, options=entries)
    env.close()
    assert [without_timing(e) for e in got.episodes] == [without_timing(e) for e in plain.episodes]


@pytest.mark.parametrize(
    ("entries", "message"),
    [
        ([], "eval_options must be a non-empty list"),
        (["distance"], "eval_options entries are dicts of reset options, got 'distance'"),
        ([{"distance": 1.0, "params": {}}], "eval_options params must be a non-empty dict"),
        ([{"params": {"rope_length": "long"}}], "finite numbers, got 'rope_length': 'long'"),
        ([{"params": {"rope_length": float("inf")}}], "finite numbers, got 'rope_length': inf"),
    ],
)
def test_bad_entries_name_the_value(entries, message):
    with pytest.raises(ValueError, match=message):
        check_entries(entries)


def test_an_unknown_parameter_is_refused_by_the_env():
    env = gym.make(ENV_ID)
    with pytest.raises((ValueError, TypeError), match="rope_lenght"):
        evaluate_entries(zv_for, env, {}, [{"distance": 1.0, "params": {"rope_lenght": 2.0}}], seed=0)
    env.close()


def test_training_keeps_the_checkpoint_scored_on_every_entrys_crane(tmp_path):
    hp = {
        "n_envs": 16,
        "n_steps": 16,
        "batch_size": 64,
        "n_epochs": 1,
        "eval_freq": 256,
        "obs_zoom": [[0, 0.2]],
        "eval_options": [{"distance": 1.0}, {"distance": 1.0, "params": {"rope_length": 2.3}}],
    }
    run = train("ppo", ENV_ID, seed=0, n_timesteps=512, log_folder=tmp_path, progress=False, hyperparams=hp)
    info = json.loads((run / "training.json").read_text())
    assert len(info["evaluations"]) >= 2
    from agents.pretrained import export, metadata

    export(run, folder=tmp_path / "shipped")
    meta = metadata(ENV_ID, "ppo", tmp_path / "shipped")
    assert [ep["success"] is not None for ep in meta["score"]["episodes"]] == [True, True]
    assert meta["score"]["options"][1]["params"] == {"rope_length": 2.3}
