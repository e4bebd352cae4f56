"""Bad input gets a clear error naming the value and what is allowed; good input in numpy's
types is taken; wrappers that change what a controller reads are refused; the CLI's mistakes
are reported, not thrown."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import baselines
import crane_gym
from crane_lab.cli import main

ID = "CraneGym/Crane1D-v0"


# -- numbers ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs",
    [
        {"params": {"rope_length": np.float32(1.5)}},
        {"params": {"payload_mass": np.int64(50)}},
        {"dt": np.float32(0.05)},
        {"substeps": np.int64(6)},
        {"task": {"time_limit": np.float64(30.0), "distance_range": (np.float32(0.5), 2)}},
    ],
    ids=lambda k: str(k),
)
def test_numpy_scalars_are_accepted_as_numbers(kwargs):
    env = gym.make(ID, **kwargs)
    base = env.unwrapped
    assert type(base.dt) is float and type(base.params.rope_length) is float
    assert type(base.task.time_limit) is float
    env.reset(seed=0, options={"distance": np.float32(1.5), "initial_swing": np.int64(0)})


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"params": {"rope_length": True}}, "rope_length must be a finite real number > 0, got True"),
        ({"dt": True}, r"dt \(control period\) must be a real number in \(0, 1\] s, got True"),
        ({"substeps": True}, r"substeps must be an integer in \[1, 1000\], got True"),
        ({"substeps": 2.0}, r"substeps must be an integer"),
        ({"task": {"distance_range": (1, 2, 3)}}, r"distance_range must be a pair \(low, high\)"),
        ({"task": {"hold_time": True}}, "task hold_time must be a finite real number, got True"),
        ({"params": {"rope_length": 1e-6}}, "needs 6265 RK4 substeps.*check rope_length"),
        ({"width": 0}, r"width \(of rendered frames, pixels\) must be an integer in \[1, 8192\], got 0"),
        ({"height": 2.5}, "height"),
    ],
    ids=lambda v: str(v)[:40],
)
def test_bad_settings_name_the_value_and_what_is_allowed(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(ID, **kwargs)


def test_crane2d_unknown_preset_lists_paper002():
    with pytest.raises(ValueError, match="allowed: paper000, paper001, paper002"):
        gym.make("CraneGym/Crane2D-v0", preset="nope")


@pytest.mark.parametrize("options", [{"distance": True}, {"initial_swing": "0.1"}])
def test_bad_reset_options_are_refused(options):
    env = gym.make(ID)
    with pytest.raises(ValueError, match="must be a number"):
        env.reset(seed=0, options=options)


@pytest.mark.parametrize("action", [np.array([0.5 + 2j]), np.array([True]), np.array(["a"])])
def test_actions_must_be_real_numbers(action):
    # Before: a complex action silently lost its imaginary part.
    env = gym.make(ID)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be real numbers"):
        env.unwrapped.step(action)


# -- wrappers -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "wrap, what",
    [
        (gym.wrappers.NormalizeObservation, "observations"),
        (lambda e: gym.wrappers.RescaleAction(e, -2.0, 2.0), "actions"),
    ],
)
def test_controllers_refuse_wrappers_that_change_what_they_read(wrap, what):
    # Before: the controller ran on normalized observations and succeeded 0 % of the time.
    env = wrap(gym.make(ID))
    with pytest.raises(ValueError, match=f"changes its {what}"):
        baselines.make("zv", env)
    baselines.make("zv", gym.wrappers.RecordEpisodeStatistics(gym.make(ID)))  # changes neither


class _Recorder:
    """A policy that records the observations it is given."""

    def __init__(self):
        self.seen = []

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        self.seen.append(np.array(observation))
        return np.zeros(1, np.float32), state


class _Shift:
    def normalize_obs(self, obs):
        return obs - 1.0


def test_evaluate_feeds_a_policy_its_training_normalization():
    policy = _Recorder()
    env = gym.make(ID, task={"time_limit": 2.0})
    raw = env.reset(seed=0)[0]
    crane_gym.evaluate(policy, env, n_episodes=1, seed=0, obs_normalizer=_Shift())
    np.testing.assert_allclose(policy.seen[0], raw - 1.0)
    with pytest.raises(TypeError, match="normalize_obs"):
        crane_gym.evaluate(policy, env, n_episodes=1, obs_normalizer=object())


def test_evaluate_uses_an_sb3_models_own_vecnormalize():
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    venv = VecNormalize(make_vec_env(ID, n_envs=1, seed=0))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, seed=0, device="cpu")
    model.learn(64)
    assert model.get_vec_normalize_env() is venv
    seen = []
    original = model.predict

    def spy(observation, **kwargs):
        seen.append(np.array(observation))
        return original(observation, **kwargs)

    model.predict = spy
    env = gym.make(ID, task={"time_limit": 2.0})
    raw = env.reset(seed=0)[0]
    crane_gym.evaluate(model, env, n_episodes=1, seed=0)
    np.testing.assert_allclose(seen[0], venv.normalize_obs(raw), rtol=1e-6)


# -- the command line ---------------------------------------------------------------------
def test_cli_evaluate_per_episode_on_crane2d_and_path_pendulum(capsys):
    # Before: KeyError 'task_distance'.
    args = ["evaluate", "--env", "CraneGym/Crane2D-v0", "--policies", "zv", "--distances", "1.0"]
    assert main([*args, "--per-episode", "--no-progress"]) == 0
    assert "target=(+1.00, +0.00) m" in capsys.readouterr().out
    args = ["evaluate", "--env", "CraneGym/PathPendulum-v0", "--policies", "residual_vibration_input"]
    assert main([*args, "--episodes", "1", "--per-episode", "--no-progress"]) == 0
    assert "seed 0" in capsys.readouterr().out


def test_cli_reports_an_unknown_env_and_distances_it_cannot_use(capsys):
    assert main(["evaluate", "--env", "Nope-v0"]) == 2
    assert "unknown --env 'Nope-v0'" in capsys.readouterr().err
    assert main(["evaluate", "--env", "CraneGym/PathPendulum-v0", "--distances", "1.0"]) == 2
    assert "--distances does not apply" in capsys.readouterr().err


def test_cli_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert crane_gym.__version__ in capsys.readouterr().out


def test_cli_scores_a_pretrained_agent(capsys):
    args = ["evaluate", "--pretrained", "sac", "--distances", "1.8", "--no-progress"]
    assert main(args) == 0
    assert "sac (pretrained)" in capsys.readouterr().out


def test_a_run_never_overwrites_an_earlier_one(tmp_path):
    from agents.train import fresh_run_dir

    first = fresh_run_dir(tmp_path, "Crane1D-v0_0")
    (first / "model.zip").write_text("earlier run")
    second = fresh_run_dir(tmp_path, "Crane1D-v0_0")
    assert second.name == "Crane1D-v0_0_2" and (first / "model.zip").read_text() == "earlier run"


def test_ppo_rounding_of_the_budget_is_said(tmp_path):
    from agents.train import train

    small = {"eval_freq": 100_000, "n_envs": 32, "n_steps": 160, "batch_size": 1280}
    with pytest.warns(UserWarning, match=r"a budget of 500 timesteps trains 5,120"):
        run = train("ppo", ID, n_timesteps=500, log_folder=tmp_path, progress=False, hyperparams=small)
    assert (run / "model.zip").exists()
    # ... and crane-gym evaluate scores the trained run (with its VecNormalize statistics).
    assert main(["evaluate", "--agent", str(run), "--distances", "1.0", "--no-progress"]) == 0


def test_cli_agent_path_errors(tmp_path, capsys):
    assert main(["evaluate", "--agent", str(tmp_path), "--distances", "1.0"]) == 2
    assert "no best_model.zip or model.zip" in capsys.readouterr().err


def test_a_drive_that_can_swing_the_payload_past_the_model_in_one_period_is_refused():
    # paper001's light rig (0.3 m rope) with its 0.1 s velocity servo: a reversal of the
    # speed reference changes the swing amplitude by up to ~31 deg within one 50 ms period,
    # more than the 30 deg between the swing limit and the model's 90 deg.
    with pytest.raises(ValueError, match=r"up to 30.7 deg within one control period of dt=0.05 s"):
        gym.make("CraneGym/Crane1D-v0", preset="paper001", actuator="velocity")
    # Each remedy the message names makes it acceptable.
    for kwargs in (
        {"params": {"servo_time_constant": 0.15}},
        {"dt": 0.04},
        {"task": {"swing_limit": math.radians(55.0)}},
    ):
        gym.make("CraneGym/Crane1D-v0", preset="paper001", actuator="velocity", **kwargs).reset(seed=0)
    # A force drive strong enough to do the same on a light trolley (the fuzz found it).
    with pytest.raises(ValueError, match="force drive can change the swing amplitude"):
        gym.make(
            "CraneGym/Crane1D-v0",
            actuator="force",
            params={"trolley_mass": 31.3, "payload_mass": 2.3, "max_force": 3064.0},
        )
