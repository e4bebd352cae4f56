"""The benchmark's episodes on Ray: the same results as the local run, a worker killed
mid-episode retried without changing anything, and a run across two Ray nodes."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ray = pytest.importorskip("ray")

from crane_gym.evaluation import without_timing  # noqa: E402
from crane_lab import executors  # noqa: E402
from crane_lab.benchmark import run_env, run_episode, task_set  # noqa: E402
from crane_lab.cli import main  # noqa: E402

ENV = "CraneGym/Crane1D-v0"


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def _untimed(records):
    """``results.json`` without the measured compute times of each episode."""
    for env in records.values():
        for policy in env["policies"].values():
            policy["episodes"] = [without_timing(e) for e in policy["episodes"]]
    return records


def _same(a, b):
    assert [r.name for r in a[1]] == [r.name for r in b[1]]
    for x, y in zip(a[1], b[1]):
        assert [without_timing(e) for e in x.episodes] == [without_timing(e) for e in y.episodes], x.name
        for tx, ty in zip(x.trajectories, y.trajectories):
            assert tx.keys() == ty.keys()
            tx, ty = without_timing(tx), without_timing(ty)
            assert all(np.array_equal(tx[k], ty[k]) for k in tx), x.name
    assert a[2:] == b[2:]


def test_benchmark_on_ray_equals_the_local_run(local_ray):
    """Episodes and trajectories alike, for controllers on the robust suite's seeded
    disturbances and for the shipped agents (loaded in the workers); the command line's
    ``results.json`` is compared on the two-node cluster below."""
    robust = task_set("CraneGym/Crane2DRobust-v0")[:1]
    _same(
        run_env("CraneGym/Crane2DRobust-v0", robust, baselines_only=True, progress=False),
        run_env("CraneGym/Crane2DRobust-v0", robust, baselines_only=True, progress=False, executor="ray"),
    )
    nominal = task_set(ENV)[:1]
    pairs = [(ENV, "ppo"), (ENV, "ppo_residual")]
    local = run_env(ENV, nominal, agents=pairs, progress=False)
    remote = run_env(ENV, nominal, agents=pairs, progress=False, executor="ray")
    _same(local, remote)
    assert {r.kind for r in remote[1]} == {"baseline", "agent", "seed"}


def test_a_worker_killed_mid_episode_is_retried_and_nothing_changes(local_ray, tmp_path):
    from crane_lab.benchmark import PolicySpec

    tasks = task_set(ENV)[:3]
    spec = PolicySpec("zv", "baseline", ("baseline", "zv"))
    calls = [(ENV, {}, task, spec) for task in tasks]
    marker = tmp_path / "killed"

    def dies_once(*args):
        if args[2].name == tasks[1].name and not marker.exists():
            marker.write_text("the worker dies here, mid-run")
            os._exit(1)
        return run_episode(*args)

    got = executors.run_calls(dies_once, calls, executor="ray", progress=False)
    assert marker.exists()
    want = [run_episode(*c) for c in calls]
    assert [without_timing(g["episode"]) for g in got] == [without_timing(w["episode"]) for w in want]


def test_train_seeds_on_ray_writes_one_run_per_seed(local_ray, tmp_path):
    from test_agents_train import tiny_train_args

    assert main([*tiny_train_args(tmp_path), "--seeds", "0", "1", "--executor", "ray"]) == 0
    runs = sorted(p.name for p in (tmp_path / "ppo").iterdir() if p.is_dir())
    assert runs == ["Crane1D-v0_0", "Crane1D-v0_1"]
    summary = json.loads((tmp_path / "ppo" / "Crane1D-v0_seeds.json").read_text())
    assert [r["seed"] for r in summary["runs"]] == [0, 1]
    assert all((tmp_path / "ppo" / f"Crane1D-v0_{s}" / "model.zip").exists() for s in (0, 1))


def test_without_ray_the_error_says_how_to_install_it(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(executors.MissingExtra, match=r"pip install 'crane-gym\[distributed\]'"):
        executors.require_ray()
    assert (
        main(["benchmark", ENV, "--quick", "--no-progress", "--out", str(tmp_path), "--executor", "ray"]) == 2
    )
    assert "crane-gym[distributed]" in capsys.readouterr().err


def test_bad_executor_and_address_are_named():
    with pytest.raises(ValueError, match="executor must be one of local, ray, got 'dask'"):
        executors.run_calls(len, [("a",)], executor="dask", progress=False)
    with pytest.raises(ValueError, match="a Ray address \\('1.2.3.4:6379'\\) needs executor 'ray'"):
        executors.run_calls(len, [("a",)], address="1.2.3.4:6379", progress=False)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_benchmark_across_two_ray_nodes(tmp_path):
    """A head node and a second node, each its own ``ray start --block`` process with one
    CPU and its own ports, stopped at the end."""
    from crane_lab.benchmark import PolicySpec

    if ray.is_initialized():
        ray.shutdown()
    ray_bin = shutil.which("ray", path=str(Path(sys.executable).parent)) or "ray"
    port, temp = _free_port(), Path("/tmp") / f"crane-gym-ray-{os.getpid()}"
    address = f"127.0.0.1:{port}"
    common = ["--num-cpus", "1", "--disable-usage-stats", "--block"]
    head = [ray_bin, "start", "--head", "--port", str(port), "--temp-dir", str(temp)]
    head += ["--include-dashboard", "false", *common]
    worker = [ray_bin, "start", "--address", address, "--node-manager-port", str(_free_port()), *common]
    nodes = [subprocess.Popen(head, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(120):  # the head takes a few seconds to come up
            if subprocess.run([ray_bin, "status", "--address", address], capture_output=True).returncode == 0:
                break
            time.sleep(1)
        nodes.append(subprocess.Popen(worker, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        ray.init(address=address, log_to_driver=False)
        for _ in range(120):
            if len([n for n in ray.nodes() if n["Alive"]]) == 2:
                break
            time.sleep(1)
        assert len([n for n in ray.nodes() if n["Alive"]]) == 2

        def node_of(*args):  # defined here, so that Ray ships it by value
            return ray.get_runtime_context().get_node_id(), run_episode(*args)

        spec = PolicySpec("zv", "baseline", ("baseline", "zv"))
        calls = [(ENV, {}, task, spec) for task in task_set(ENV)[:4]] * 2
        ran = executors.run_calls(node_of, calls, executor="ray", progress=False)
        assert len({node for node, _ in ran}) == 2  # both nodes took episodes
        assert [without_timing(o["episode"]) for _, o in ran] == [
            without_timing(run_episode(*c)["episode"]) for c in calls
        ]
        ray.shutdown()
        # The command line, as a user runs it on a cluster.
        args = ["benchmark", ENV, "--quick", "--baselines-only", "--no-progress", "--no-sensitivity", "--out"]
        assert main([*args, str(tmp_path / "cluster"), "--executor", "ray", "--ray-address", address]) == 0
        ray.shutdown()
        assert main([*args, str(tmp_path / "local")]) == 0
        runs = ("cluster", "local")
        cluster, local = (json.loads((tmp_path / d / "results.json").read_text()) for d in runs)
        assert _untimed(cluster) == _untimed(local)
    finally:
        if ray.is_initialized():
            ray.shutdown()
        for node in reversed(nodes):
            node.terminate()
            try:
                node.wait(timeout=60)
            except subprocess.TimeoutExpired:
                node.kill()
        shutil.rmtree(temp, ignore_errors=True)


def test_tune_on_ray_runs_its_trials_through_optuna_search(local_ray, tmp_path, capsys):
    import yaml
    from test_agents_train import SPACE, tiny_tune_args

    space = tmp_path / "space.yml"
    space.write_text(SPACE)
    storage = tmp_path / "sweep"
    assert main([*tiny_tune_args(storage, space, 2), "--executor", "ray"]) == 0
    assert "2 trials finished (2 by this call)" in capsys.readouterr().out
    assert len(list((storage / "runs").iterdir())) == 2
    entry = yaml.safe_load((storage / "best.yml").read_text())["CraneGym/Crane1D-v0"]
    assert entry["policy_kwargs"]["log_std_init"] in (-1.0, -2.0)
    # Resumed with one more trial: the study keeps the first two.
    assert main([*tiny_tune_args(storage, space, 3), "--executor", "ray"]) == 0
    assert "3 trials finished (1 by this call)" in capsys.readouterr().out
