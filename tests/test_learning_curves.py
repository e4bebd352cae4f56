"""The learning curves of the shipped agents: the evaluation history each json keeps, read
back per env (served seed first, agents without a history left out) and plotted."""

from __future__ import annotations

import json

from agents.pretrained import available, metadata
from crane_lab.learning_curves import curves, plot

PNG = b"\x89PNG"


def _history(returns):
    return [
        {"timesteps": 1000 * (k + 1), "return": r, "success": float(r > -10), "best": r == max(returns)}
        for k, r in enumerate(returns)
    ]


def _ship(folder, stem, env_id, seed, evaluations=None, best=None, algo="ppo", **config):
    training = {"timesteps": 3000}
    if evaluations is not None:
        training.update(evaluations=evaluations, best_timesteps=best)
    record = {"env_id": env_id, "algo": algo, "config": {"seed": seed, **config}, "training": training}
    (folder / f"{stem}.json").write_text(json.dumps(record))
    (folder / f"{stem}.zip").write_bytes(b"")


def test_curves_read_each_seed_served_first_and_skip_agents_without_history(tmp_path):
    _ship(tmp_path, "Crane1D-v0_ppo", "CraneGym/Crane1D-v0", 1, _history([-30, -8, -9]), 2000)
    _ship(tmp_path, "Crane1D-v0_ppo_seed0", "CraneGym/Crane1D-v0", 0, _history([-35, -20, -12]), 3000)
    _ship(tmp_path, "Crane2D-v0_ppo", "CraneGym/Crane2D-v0", 0)  # exported before histories were kept
    residual = {"algo": "ppo_residual", "residual": {"base": "zv"}}
    _ship(
        tmp_path,
        "Crane1D-v0_ppo_residual",
        "CraneGym/Crane1D-v0",
        4,
        _history([-9, -5, -6]),
        2000,
        **residual,
    )
    runs = curves(folder=tmp_path)
    assert list(runs) == ["CraneGym/Crane1D-v0"]
    served, other, corrected = runs["CraneGym/Crane1D-v0"]
    # Named as the benchmark names them: a residual agent keeps its controller's name.
    assert corrected["label"] == "ppo_residual on zv (agent, seed 4)" and corrected["served"]
    assert served["label"] == "ppo (agent, seed 1)" and served["served"] and served["best_timesteps"] == 2000
    assert served["timesteps"] == [1000, 2000, 3000] and served["return"] == [-30, -8, -9]
    assert other["label"] == "ppo (agent, seed 0)" and not other["served"]
    assert other["success"] == [0.0, 0.0, 0.0]
    assert curves(["CraneGym/Crane2D-v0"], tmp_path) == {}

    data = plot(runs, tmp_path / "curves.png").read_bytes()
    assert data[:4] == PNG and len(data) > 10_000
    assert plot({}, tmp_path / "none.png") is None and not (tmp_path / "none.png").exists()


def test_shipped_histories_end_in_the_shipped_model():
    """Where a shipped agent keeps its history, the model it ships is its best evaluation."""
    for env_id, algo in available():
        meta = metadata(env_id, algo)
        history = meta["training"].get("evaluations")
        if not history or meta["model"] != "best":
            continue
        best = max(history, key=lambda e: e["return"])
        assert meta["training"]["best_timesteps"] == best["timesteps"], env_id
