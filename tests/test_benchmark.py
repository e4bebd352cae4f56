"""The benchmark on a tiny task set: every applicable baseline and every shipped agent,
the Markdown table with the time-optimal bound, and the plots."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest

import baselines
from baselines.time_optimal import hoist_time_optimal_bound
from crane_gym.evaluation import without_timing
from crane_lab.benchmark import Task, run_env, summary_table, task_set, time_optimal_bound
from crane_lab.cli import main

PNG = b"\x89PNG"


def test_benchmark_cli_writes_table_and_plots(tmp_path, capsys):
    rc = main(["benchmark", "CraneGym/Crane1D-v0", "--quick", "--out", str(tmp_path), "--no-progress"])
    assert rc == 0
    printed = capsys.readouterr().out
    text = (tmp_path / "BENCHMARK.md").read_text()
    assert text in printed
    assert "| policy | transport_time [s] | residual_swing [deg] | max_swing [deg]" in text
    assert "time-optimal bound" in text
    records = json.loads((tmp_path / "results.json").read_text())["CraneGym/Crane1D-v0"]
    assert len(records["tasks"]) == 2
    skipped = {line.split(":")[0] for line in records["skipped"]}
    for name in baselines.REGISTRY:
        assert name in records["policies"] or name in skipped, name
        if name in records["policies"]:
            assert f"| {name} |" in text
    assert any(p["kind"] == "agent" for p in records["policies"].values())
    # How each agent chose its checkpoint, in the table's text and in the records.
    assert "Checkpoint selection: ppo (agent), seeds 0, 1, 2" in text
    assert set(records["checkpoint_selection"]["ppo (agent)"]) == {"0", "1", "2"}
    # ... counted over the two tasks this quick run scored, not the whole task set.
    scored = {task["name"] for task in records["tasks"]}
    assert "of these 10 tasks" not in text
    for by_seed in records["checkpoint_selection"].values():
        assert all(set(overlap) <= scored for overlap in by_seed.values())
    for png in ("Crane1D-v0_tradeoff.png", "Crane1D-v0_trajectories.png"):
        data = (tmp_path / png).read_bytes()
        assert data[:4] == PNG and len(data) > 10_000, png


def test_bound_is_a_lower_bound_and_tables_use_it():
    """No policy settles faster than the time-optimal bound of the sampled linear crane."""
    tasks = [Task("d=+1.0 m", {}, {"distance": 1.0})]
    _, results, bounds, _ = run_env("CraneGym/Crane1D-v0", tasks, progress=False)
    assert bounds[0] is not None and bounds[0] > 1.0 / 0.3
    for r in results:
        if r.episodes[0]["success"]:
            assert r.episodes[0]["transport_time"] >= bounds[0] - 1e-9, r.name
    table = summary_table(results, bounds)
    assert "worst time / bound" in table
    # On Crane2D too, no classical controller beats the slower axis's bound.
    tasks = [Task("diagonal", {}, {"target": (1.2, 0.8)})]
    _, results, bounds, _ = run_env("CraneGym/Crane2D-v0", tasks, baselines_only=True, progress=False)
    assert bounds[0] is not None
    assert all(r.episodes[0]["transport_time"] >= bounds[0] - 1e-9 for r in results)


def test_task_sets_are_fixed_and_varied():
    tasks = task_set("CraneGym/Crane1D-v0")
    assert tasks == task_set("CraneGym/Crane1D-v0")
    assert {t.params.get("rope_length") for t in tasks} >= {None, 1.3, 1.95}
    assert any("payload_mass" in t.params for t in tasks)
    # Crane2D's bound is the slower axis's 1D bound; HoistCrane's the hoisting plan's.
    env = gym.make("CraneGym/Crane2D-v0")
    task = Task("diagonal", {}, {"target": (1.8, -1.0)})
    one_d = gym.make("CraneGym/Crane1D-v0")
    assert time_optimal_bound(env, task) == time_optimal_bound(one_d, Task("x", {}, {"distance": 1.8}))
    hoist = gym.make("CraneGym/HoistCrane-v0")
    first = task_set("CraneGym/HoistCrane-v0")[0]
    o = first.options
    want = hoist_time_optimal_bound(
        hoist.unwrapped.params, o["distance"], o["initial_length"], o["target_length"], 0.05
    )
    assert time_optimal_bound(hoist, first) == want
    assert time_optimal_bound(gym.make("CraneGym/HoistCrane-v0", actuator="velocity"), first) is None
    with pytest.raises(ValueError, match="no benchmark task set"):
        task_set("CraneGym/Nope-v0")


def test_robust_tasks_are_seeded_draws_and_the_suites_sit_side_by_side():
    from crane_lab.benchmark import suite_table

    tasks = task_set("CraneGym/Crane1DRobust-v0")[:2]
    assert [t.seed for t in tasks] == [0, 1] and not tasks[0].options
    runs = [
        run_env("CraneGym/Crane1DRobust-v0", tasks, baselines_only=True, progress=False) for _ in range(2)
    ]
    first, second = ({r.name: [without_timing(e) for e in r.episodes] for r in run[1]} for run in runs)
    assert first == second  # the seed fixes the draw, the disturbances and the noise
    lqr = first["lqr"]
    assert lqr[0]["task"] != lqr[1]["task"] or lqr[0]["return"] != lqr[1]["return"]
    nominal = run_env(
        "CraneGym/Crane1D-v0", task_set("CraneGym/Crane1D-v0")[:1], baselines_only=True, progress=False
    )
    records = {
        env_id: {"policies": {r.name: {"episodes": r.episodes} for r in results}}
        for env_id, results in (
            ("CraneGym/Crane1D-v0", nominal[1]),
            ("CraneGym/Crane1DRobust-v0", runs[0][1]),
        )
    }
    table = suite_table(records)
    assert "| Crane1D-v0 | lqr |" in table and "robust return" in table
    # An agent of the robust suite is not the nominal agent of its name: no nominal cells.
    for env_id, ret in (("CraneGym/Crane1D-v0", -4.0), ("CraneGym/Crane1DRobust-v0", -11.0)):
        records[env_id]["policies"]["ppo (agent)"] = {
            "kind": "agent",
            "episodes": [{"return": ret, "success": True}],
        }
    assert "| Crane1D-v0 | ppo (agent) |  | -11.000 |  | 100% |" in suite_table(records)


def test_sensitivity_curves_show_zvd_more_robust_than_zv(monkeypatch, tmp_path):
    """The input-shaping result the curves exist to show: a ZV shaper's residual swing grows
    fast with the rope-length error, a ZVD shaper's much less."""
    from crane_lab import sensitivity

    monkeypatch.setattr(sensitivity, "CONTROLLERS", ("zv", "zvd"))
    monkeypatch.setattr(sensitivity, "DISTANCES", (1.8,))
    monkeypatch.setattr(
        sensitivity,
        "SWEEPS",
        (sensitivity.Sweep("rope_length", "rope length error [%]", "acceleration", (-0.3, 0.0)),),
    )
    curves = sensitivity.run_sweeps(progress=False)["rope_length"]["controllers"]
    zv, zvd = curves["zv"]["residual_swing"], curves["zvd"]["residual_swing"]
    assert zv[1] < 0.5 and zvd[1] < 0.5  # both cancel the swing on the nominal crane
    assert zv[0] > 2 * zvd[0] and zv[0] > 0.5  # at -30 % ZV leaves the tolerance, ZVD does not
    path = sensitivity.plot({"rope_length": {"label": "rope length error [%]", "values": [-0.3, 0.0],
                                              "controllers": curves}}, tmp_path / "s.png")  # fmt: skip
    assert path.read_bytes()[:4] == PNG
    assert "| zv |" in sensitivity.table(
        {"rope_length": {"label": "x [%]", "values": [-0.3, 0.0], "controllers": curves}}
    )


def test_seed_statistics_report_every_seed_and_the_iqm_beside_the_best_controller():
    from scipy import stats

    from crane_lab.benchmark import PolicyResult, seed_statistics, seeds_table

    def run(name, kind, returns, group=None, seed=None):
        episodes = [
            {"return": r, "success": r > -10, "transport_time": 10.0, "residual_swing": 0.1}
            | {"max_swing": 1.0, "position_error": 0.0}
            for r in returns
        ]
        return PolicyResult(name, kind, episodes, [], group, seed)

    served = run("ppo (agent)", "agent", [-4.0, -5.0, -6.0, -20.0], "ppo (agent)", 0)
    other = run("ppo (agent, seed 1)", "seed", [-3.0, -4.5, -7.0, -8.0], "ppo (agent)", 1)
    zv, lqr = run("zv", "baseline", [-2.0, -3.0, -2.5, -4.0]), run("lqr", "baseline", [-5.0] * 4)
    assert seed_statistics([served, zv, lqr]) == {}  # one seed is no statistic
    stats_ = seed_statistics([served, other, zv, lqr], reps=500)
    assert set(stats_) == {"ppo (agent)", "zv"}  # the best controller only
    ppo = stats_["ppo (agent)"]
    assert ppo["seeds"] == [0, 1] and ppo["runs"] == 2 and ppo["success"] == 7 / 8
    assert ppo["mean_return"] == [-8.75, -5.625]
    point, low, high = ppo["iqm_return"]
    assert point == pytest.approx(stats.trim_mean([-4, -5, -6, -20, -3, -4.5, -7, -8], 0.25))
    assert low <= point <= high and low < high
    assert stats_["zv"]["iqm_return"][1] == stats_["zv"]["iqm_return"][2]  # one deterministic run
    # Over the best controller (zv: no mpc here) the two seeds are behind on every task; over
    # mpc's -5: both ahead on task 1, one ahead and one tied on task 2, none on tasks 3 and 4.
    assert list(ppo["improvement"]) == ["zv"]
    assert ppo["improvement"]["zv"][0] == 0.0
    mpc = run("mpc", "baseline", [-5.0] * 4)
    with_mpc = seed_statistics([served, other, zv, mpc], reps=200)["ppo (agent)"]["improvement"]
    assert list(with_mpc) == ["mpc", "zv"]
    assert with_mpc["mpc"][0] == pytest.approx((1 + 0.75 + 0 + 0) / 4)
    assert with_mpc["mpc"][1] <= with_mpc["mpc"][0] <= with_mpc["mpc"][2]
    table = seeds_table([served, other, zv, lqr], [8.0] * 4, stats_)
    assert "P(better than zv) [95 % CI]" in table
    assert "| ppo (agent) | 0 (served) | -8.750 |" in table
    assert "| ppo (agent) | 1 | -5.625 |" in table
    assert "| **ppo (agent)** | all 2 | -7.188 |" in table
    assert "| 0.00 [0.00, 0.00] |" in table
    assert "| **zv** | (classical, one run) | -2.875 |" in table
    assert table.count("1.250") == 4  # worst time / bound of each row
