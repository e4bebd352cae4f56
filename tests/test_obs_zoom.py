"""The magnified observation features (``obs_zoom``): the transform, its vector-env wrapper
and an agent trained with it acting the same in evaluation as in training."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import crane_gym
from agents.config import resolve_config
from agents.core_vec_env import CoreVecEnv
from agents.obs_zoom import VecZoom, check_zoom, zoom
from agents.pretrained import load_run
from agents.train import train

ENV = "CraneGym/Crane1D-v0"
SPEC = [[0, 0.05], [1, 0.05]]


@given(st.lists(st.floats(-1e3, 1e3), min_size=5, max_size=5))
def test_zoom_appends_a_bounded_feature_with_the_observation_sign(values):
    obs = np.array(values, dtype=np.float32)
    out = zoom(obs, check_zoom(SPEC))
    assert out.shape == (7,) and np.array_equal(out[:5], obs)
    assert np.all(np.abs(out[5:]) <= 1.0)
    assert np.all(np.sign(out[5:]) == np.sign(obs[:2]))


def test_zoom_magnifies_the_last_centimetres():
    # Within the 0.01 m tolerance the feature moves 20x the observation (slope 1/0.05),
    # and saturates a metre out.
    out = zoom(np.array([[0.01, 0.0, 0, 0, 1.6], [1.0, 0.0, 0, 0, 1.6]]), check_zoom(SPEC))
    assert out[0, 5] == pytest.approx(np.tanh(0.2)) and out[0, 5] / 0.01 > 19
    assert out[1, 5] == pytest.approx(1.0, abs=1e-6) and out[0, 6] == 0.0


def test_one_observation_at_two_scales_gives_a_coarse_and_a_fine_view():
    # 2 cm from the target: the 0.2 m view reads about 0.1, the 0.02 m view tanh(1), in
    # the order listed.
    obs = np.array([0.02, 0.0, 0.0, 0.0, 1.6])
    out = zoom(obs, check_zoom([[0, 0.2], [0, 0.02]]))
    assert out.shape == (7,)
    assert out[5] == pytest.approx(np.tanh(0.1)) and out[6] == pytest.approx(np.tanh(1.0))


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ([], "non-empty list"),
        ({"0": 0.05}, "non-empty list"),
        ([[0]], r"\[index >= 0, scale > 0\]"),
        ([[-1, 0.05]], r"\[index >= 0, scale > 0\]"),
        ([[True, 0.05]], r"\[index >= 0, scale > 0\]"),
        ([[0, 0.0]], "scale must be a finite number > 0, got 0.0"),
        ([[0, float("nan")]], "scale must be a finite number > 0, got nan"),
        ([[0, 0.05], [1, 0.1], [0, 0.05]], "lists observation 0 at scale 0.05 twice"),
        ([[0, 0.3, 4]], r"\[index >= 0, scale > 0\]"),
    ],
)
def test_bad_zoom_is_named(spec, match):
    with pytest.raises(ValueError, match=match):
        check_zoom(spec)


def test_config_checks_its_zoom():
    with pytest.raises(ValueError, match="scale must be a finite number > 0, got -1"):
        resolve_config("ppo", ENV, hyperparams={"obs_zoom": [[0, -1]]})
    with pytest.raises(ValueError, match="a residual agent .*: no obs_zoom"):
        resolve_config("ppo_residual", ENV, hyperparams={"obs_zoom": SPEC})


def test_vec_zoom_widens_the_space_and_zooms_final_observations():
    venv = VecZoom(CoreVecEnv(ENV, 3, {"task": {"time_limit": 2.0}}), SPEC)
    assert venv.observation_space.shape == (7,)
    assert np.all(venv.observation_space.low[5:] == -1) and np.all(venv.observation_space.high[5:] == 1)
    venv.seed(0)
    obs = venv.reset()
    assert obs.shape == (3, 7) and np.allclose(obs[:, 5], np.tanh(obs[:, 0] / 0.05), atol=1e-6)
    for _ in range(45):  # past the 2 s limit: every crane's episode ends once
        obs, _, dones, infos = venv.step(np.zeros((3, 1), dtype=np.float32))
        if dones.any():
            break
    final = infos[int(np.flatnonzero(dones)[0])]["terminal_observation"]
    assert final.shape == (7,) and final[5] == pytest.approx(np.tanh(final[0] / 0.05), abs=1e-6)
    with pytest.raises(ValueError, match="index 5 is past the observation's 5 entries"):
        VecZoom(CoreVecEnv(ENV, 1, {}), [[5, 0.1]])


def test_an_agent_trained_with_zoom_acts_through_it_in_evaluation(tmp_path):
    hp = {
        "n_envs": 16,
        "n_steps": 32,
        "batch_size": 64,
        "n_epochs": 2,
        "eval_freq": 256,
        "obs_zoom": SPEC,
        "eval_options": [{"distance": 0.5}, {"distance": -1.0}],
    }
    env_kwargs = {"task": {"time_limit": 10.0}}
    run = train("ppo", ENV, 2, 512, env_kwargs, tmp_path, progress=False, hyperparams=hp)
    policy = load_run(run / "model.zip")
    assert policy.model.observation_space.shape == (7,)
    env = gym.make(ENV, **env_kwargs)
    result = crane_gym.evaluate(policy, env, n_episodes=2, seed=10_000 + 2, options=hp["eval_options"])
    final = json.loads((run / "training.json").read_text())["final"]
    assert result.summary["return"] == pytest.approx(final["return"], abs=1e-9)
