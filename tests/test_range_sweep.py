"""``crane-gym sweep``: Crane1D's transport time against the time-optimal bound over
distances x rope lengths, and the recorded sweep of the shipped agents."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from crane_lab.cli import main
from crane_lab.range_sweep import ROPE_LENGTHS, TARGET, period_travel, run_sweep, sweep

RECORD = Path(__file__).resolve().parents[1] / "docs" / "sweep" / "sweep.json"
#: The finer grid (every 0.05 m of rope, the positive distances) the README reports beside it.
FINE_RECORD = Path(__file__).resolve().parents[1] / "docs" / "sweep_fine" / "sweep.json"
#: The dense grid (every 0.05 m of distance and of rope) where the README locates the misses.
DENSE_RECORD = Path(__file__).resolve().parents[1] / "docs" / "sweep_dense" / "sweep.json"


@pytest.fixture(scope="module")
def classical():
    """The two classical controllers on a 2 x 2 grid: a short and a long move, a rope
    below and one above every length the agents train on."""
    return run_sweep([-0.5, 2.3], [1.0, 2.5], ("time_optimal", "zv"), algos=[], progress=False)


def test_time_optimal_meets_its_bound_and_zv_is_slower(classical):
    bound, results, distances, lengths = classical
    assert distances == (-0.5, 2.3) and lengths == (1.0, 2.5)
    by_name = {r.name: r for r in results}
    assert list(by_name) == ["time_optimal", "zv"]
    # The planner's own plan ends settled at its bound (the bound is its plan's duration at
    # the control period); a shaper's trapezoid is slower everywhere.
    assert by_name["time_optimal"].settled.all()
    np.testing.assert_allclose(by_name["time_optimal"].ratio(bound), 1.0, atol=1e-9)
    zv = by_name["zv"].ratio(bound)
    assert by_name["zv"].settled.all() and (zv > 1.0).all()
    # The bound grows with the distance, and a longer rope (a slower swing) costs time.
    assert (bound[:, 1] > bound[:, 0]).all()
    assert bound[1, 1] > bound[0, 1]


def test_summary_counts_unsettled_cells_as_misses(classical):
    bound, results, *_ = classical
    r = results[1]
    r.settled[0, 0] = False
    s = r.summary(bound)
    assert s["settled"] == 3 and s["worst_ratio"] is None
    assert s["within_target"] <= 3


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"distances": [0.0, 1.0]}, "distances must be finite and non-zero, got 0.0"),
        ({"distances": []}, "distances must list at least one value"),
        ({"rope_lengths": [float("nan")]}, "rope_lengths must be finite, got nan"),
        ({"baselines": ["bangbang"]}, "unknown baseline 'bangbang'; allowed: "),
        ({"algos": ["dqn"]}, "no shipped CraneGym/Crane1D-v0 agent of 'dqn'; shipped: "),
    ],
)
def test_bad_grid_names_the_value(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        run_sweep(**{"distances": [1.0], "rope_lengths": [1.5], "baselines": [], "algos": [], **kwargs})


def test_cli_writes_the_table_json_and_heat_maps(tmp_path, capsys):
    out = tmp_path / "sweep"
    rc = main(
        ["sweep", "--out", str(out), "--distances", "1.1", "--rope-lengths", "1.54", "--baselines", "zv"]
        + ["--no-agents", "--no-progress"]
    )
    assert rc == 0
    assert "| zv | 1/1 | " in capsys.readouterr().out
    record = json.loads((out / "sweep.json").read_text())
    assert record["distances"] == [1.1] and record["rope_lengths"] == [1.54]
    assert [p["name"] for p in record["policies"]] == ["zv"]
    assert (out / "sweep.png").stat().st_size > 0 and "sweep.png" in (out / "SWEEP.md").read_text()


def test_bad_grid_on_the_cli_is_an_error_not_a_traceback(tmp_path, capsys):
    out = str(tmp_path / "sweep")
    assert main(["sweep", "--out", out, "--distances", "0", "--no-agents", "--no-progress"]) == 2
    assert "distances must be finite and non-zero, got 0.0" in capsys.readouterr().err


def test_recorded_sweep_is_the_shipped_agents():
    """docs/sweep/sweep.json was written by the shipped agents: its served PPO reproduces
    three recorded cells (the shortest and the longest rope, and one between the training
    lengths), episode for episode."""
    record = json.loads(RECORD.read_text())
    assert tuple(record["rope_lengths"]) == ROPE_LENGTHS
    served = next(p for p in record["policies"] if p["kind"] == "agent" and p["name"] == "ppo (agent)")
    from agents.pretrained import metadata

    assert served["seed"] == metadata("CraneGym/Crane1D-v0", "ppo")["config"]["seed"]
    cells = [(0, 0), (len(ROPE_LENGTHS) // 2, 5), (len(ROPE_LENGTHS) - 1, len(record["distances"]) - 1)]
    for i, j in cells:
        d, length = record["distances"][j], record["rope_lengths"][i]
        _, results, *_ = run_sweep([d], [length], (), algos=["ppo"], progress=False)
        got = next(r for r in results if r.kind == "agent")
        assert got.time[0, 0] == pytest.approx(served["time"][i][j], abs=1e-9)
        assert bool(got.settled[0, 0]) == served["settled"][i][j]


def test_recorded_fine_sweep_is_the_shipped_agents():
    """docs/sweep_fine/sweep.json was written by the shipped agents too: the served PPO
    reproduces its worst cell (the miss the README reports) and its neighbour on the next
    rope, episode for episode, and the recorded bound is the time-optimal one."""
    from baselines.time_optimal import time_optimal_bound

    record = json.loads(FINE_RECORD.read_text())
    served = next(p for p in record["policies"] if p["kind"] == "agent" and p["name"] == "ppo (agent)")
    ratio = np.array(served["time"]) / np.array(record["bound"])
    i, j = np.unravel_index(np.argmax(ratio), ratio.shape)
    neighbour = i + 1 if i + 1 < len(record["rope_lengths"]) else i - 1
    for row in (i, neighbour):
        d, length = record["distances"][j], record["rope_lengths"][row]
        _, results, *_ = run_sweep([d], [length], (), algos=["ppo"], progress=False)
        got = next(r for r in results if r.kind == "agent")
        assert got.time[0, 0] == pytest.approx(served["time"][row][j], abs=1e-9)
        env = gym.make("CraneGym/Crane1D-v0", params={"rope_length": length})
        bound = time_optimal_bound(env.unwrapped.params, d, env.unwrapped.dt)
        env.close()
        assert bound == pytest.approx(record["bound"][row][j], abs=1e-9)


def test_recorded_dense_sweep_misses_lie_just_past_whole_periods_at_full_speed():
    """docs/sweep_dense/sweep.json: the served PPO reproduces its worst cell, and every cell
    it takes more than 1.10x the bound on lies within 8 cm past a whole number n = 1, 2 of
    the distance ``v T`` the trolley covers at its speed limit in one swing period
    ``T = 2 pi sqrt(l / g)``: where a move that coasts a whole number of periods (and so
    ends swing-free in the rigid crane's time) just stops being possible, the README's
    account of the misses."""
    record = json.loads(DENSE_RECORD.read_text())
    served = next(p for p in record["policies"] if p["kind"] == "agent" and p["name"] == "ppo (agent)")
    assert all(all(row) for row in served["settled"])
    ratio = np.array(served["time"]) / np.array(record["bound"])
    lengths, distances = np.array(record["rope_lengths"]), np.array(record["distances"])
    rows, cols = np.nonzero(ratio > TARGET)
    assert rows.size  # the band is there to be located
    travel = period_travel(lengths[rows])
    past = distances[cols] / travel
    n = np.floor(past)
    assert set(n.tolist()) <= {1.0, 2.0}
    np.testing.assert_array_less(distances[cols] - n * travel, 0.08)
    i, j = np.unravel_index(np.argmax(ratio), ratio.shape)
    _, results, *_ = run_sweep([distances[j]], [lengths[i]], (), algos=["ppo"], progress=False)
    got = next(r for r in results if r.kind == "agent" and r.name == "ppo (agent)")
    assert got.time[0, 0] == pytest.approx(served["time"][i][j], abs=1e-9)


def test_sweep_without_out_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    text = sweep(None, [1.1], [1.54], ("zv",), algos=[], progress=False)
    assert "| zv | 1/1 |" in text and not list(tmp_path.iterdir())
