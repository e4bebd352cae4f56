import math

import gymnasium as gym
import numpy as np
import pytest

import baselines
import crane_gym
from crane_gym.evaluation import without_timing
from crane_gym.metrics import METRIC_NAMES, episode_metrics
from crane_gym.tasks import TransferTask
from crane_lab.cli import main

ENV_ID = "CraneGym/Crane1D-v0"


def _trajectory(errors, amplitudes, dt=0.5):
    n = len(errors)
    return {
        "time": np.arange(n) * dt,
        "position_error": np.asarray(errors, float),
        "trolley_speed": np.zeros(n),
        "swing_angle": np.asarray(amplitudes, float),
        "swing_amplitude": np.asarray(amplitudes, float),
        "action": np.ones((n - 1, 1)),
        "reward": np.full(n - 1, -0.5),
    }


def test_metrics_use_the_last_entry_into_the_settled_set():
    task = TransferTask()
    tol = math.radians(0.4)
    # Enters the settled set at t = 1.0, leaves at 1.5 (error), re-enters for good at 2.0.
    traj = _trajectory([1.0, 0.5, 0.0, 0.2, 0.0, 0.0, 0.0], [0.1, 0.05, tol, 0, 0.001, tol / 2, 0.0])
    m = episode_metrics(traj, task, success=True)
    assert m["transport_time"] == 2.0
    assert m["residual_swing"] == pytest.approx(math.degrees(tol / 2))
    assert m["max_swing"] == pytest.approx(math.degrees(0.1))
    assert m["effort"] == pytest.approx(3.0)
    assert m["return"] == pytest.approx(-3.0)
    assert m["success"] is True


def test_unsettled_episode_is_censored_at_its_end():
    m = episode_metrics(_trajectory([1.0, 0.5, 0.3], [0.1, 0.2, 0.05]), TransferTask(), success=False)
    assert m["transport_time"] == 1.0
    assert m["residual_swing"] == pytest.approx(math.degrees(0.05))
    assert m["max_swing"] == pytest.approx(math.degrees(0.2))
    assert m["position_error"] == pytest.approx(0.3)
    assert m["success"] is False


def test_zv_carries_1_8_m_and_settles_below_half_a_degree():
    env = gym.make(ENV_ID)
    result = crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=1, options={"distance": 1.8})
    ep = result.episodes[0]
    assert ep["success"]
    assert ep["residual_swing"] < 0.5
    assert ep["position_error"] < 0.01
    # The move itself: 1.8 m at 0.3 m/s with 0.5 m/s^2 ramps is 6.6 s, the ZV shaper adds T/2.
    period = env.unwrapped.params.period
    assert ep["transport_time"] == pytest.approx(6.6 + period / 2, abs=0.1)
    traj = result.trajectories[0]
    assert traj["trolley_x"][-1] == pytest.approx(1.8, abs=0.01)


@pytest.mark.parametrize("actuator", ["acceleration", "velocity", "force"])
def test_zv_beats_the_unshaped_move_on_every_actuator(actuator):
    env = gym.make(ENV_ID, actuator=actuator)
    options = [{"distance": 1.8}, {"distance": -2.2}]
    zv = crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=2, options=options)
    raw = crane_gym.evaluate(baselines.make("uncontrolled", env), env, n_episodes=2, options=options)
    assert zv.summary["success"] == 1.0
    assert zv.summary["residual_swing"] < 0.5
    # Paper 000, Fig. 7: the uncontrolled move leaves the payload swinging (several degrees).
    assert raw.summary["residual_swing"] > 2.0
    assert zv.summary["return"] > raw.summary["return"]


def test_evaluate_accepts_an_sb3_model_and_an_env_id():
    from stable_baselines3 import PPO

    env = gym.make(ENV_ID, task={"time_limit": 2.0})
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=32, seed=0)
    result = crane_gym.evaluate(model, ENV_ID, n_episodes=2, seed=5, task={"time_limit": 2.0})
    assert [ep["seed"] for ep in result.episodes] == [5, 6]
    for ep in result.episodes:
        assert set(METRIC_NAMES) <= set(ep)
        assert ep["success"] is False
        assert ep["transport_time"] == pytest.approx(2.0)
    assert result.summary["episodes"] == 2


def test_same_seed_gives_the_same_evaluation():
    env = gym.make(ENV_ID)
    a = crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=2, seed=11)
    b = crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=2, seed=11)
    assert [without_timing(e) for e in a.episodes] == [without_timing(e) for e in b.episodes]


def test_cli_prints_the_table_with_both_reference_policies(capsys):
    assert main(["evaluate", "--distances", "1.8", "2.2", "--no-progress", "--per-episode"]) == 0
    out = capsys.readouterr().out
    assert "| policy | transport_time [s] | residual_swing [deg]" in out
    rows = {line.split("|")[1].strip(): line for line in out.splitlines() if line.startswith("| ")}
    assert {"uncontrolled", "zv"} <= set(rows)
    zv_cells = [c.strip() for c in rows["zv"].split("|")[1:-1]]
    assert zv_cells[6] == "100%"


@pytest.mark.parametrize("env_id", ["CraneGym/Crane2D-v0", "CraneGym/HoistCrane-v0"])
def test_cli_evaluates_the_other_cranes_over_distances(env_id, capsys):
    assert main(["evaluate", "--env", env_id, "--distances", "1.0", "--policies", "zv", "--no-progress"]) == 0
    row = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("| zv "))
    assert row.split("|")[7].strip() == "100%"


def test_cli_writes_a_trajectory_plot(tmp_path, capsys):
    path = tmp_path / "plot.png"
    assert main(["evaluate", "--distances", "1.8", "--no-progress", "--plot", str(path)]) == 0
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 10_000
    assert str(path) in capsys.readouterr().out


def test_cli_reports_bad_input_cleanly(capsys):
    assert main(["evaluate", "--policies", "pid", "--no-progress"]) == 2
    assert "unknown controller 'pid'" in capsys.readouterr().err


def test_an_episode_ended_at_the_swing_limit_is_no_success():
    """It terminated, but by failing: success is settling, and it never arrived, so its
    transport time is the time limit (which its reward also charges)."""
    import gymnasium as gym

    from crane_gym.evaluation import evaluate

    class BangBang:
        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            self.k = 0 if episode_start is not None and episode_start[0] else self.k + 1
            return np.array([1.0 if (self.k // 3) % 2 else -1.0], np.float32), state

    env = gym.make("CraneGym/Crane1D-v0", preset="paper001", task={"swing_limit": 0.3})
    result = evaluate(BangBang(), env, n_episodes=1, seed=0)
    episode = result.episodes[0]
    assert result.trajectories[0]["termination"] == "swing_limit"
    assert episode["end_time"] < 10.0
    assert not episode["success"] and episode["transport_time"] == env.unwrapped.task.time_limit
