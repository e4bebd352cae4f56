"""Several seeds of one config ship together: the best is served, the others beside it,
and exporting keeps the set consistent (one config per served agent)."""

from __future__ import annotations

import json

import pytest

from agents.pretrained import available, export, load_pretrained, metadata, seeds
from agents.train import train

ENV = "CraneGym/Crane1D-v0"
#: A few gradient steps of PPO on short episodes: enough to write a run folder.
TINY = {
    "n_envs": 16,
    "n_steps": 8,
    "batch_size": 64,
    "n_epochs": 1,
    "eval_freq": 10**9,
    "eval_options": [{"distance": 0.5}],
}
KWARGS = {"task": {"time_limit": 3.0}}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Runs of seeds 0-2 of one config, and seed 0 of another (a different learning rate)."""
    root = tmp_path_factory.mktemp("runs")
    same = {
        seed: train("ppo", ENV, seed, 128, KWARGS, root / "a", progress=False, hyperparams=TINY)
        for seed in range(3)
    }
    other = train(
        "ppo", ENV, 0, 128, KWARGS, root / "b", progress=False, hyperparams={**TINY, "learning_rate": 1e-5}
    )
    return same, other


def test_seeds_ship_beside_the_served_agent(runs, tmp_path):
    same, other = runs
    export(same[0], tmp_path, which="final")
    export(same[2], tmp_path, which="final", serve=False)
    assert available(tmp_path) == [(ENV, "ppo")]
    assert seeds(ENV, "ppo", tmp_path) == [0, 2]
    assert metadata(ENV, "ppo", tmp_path)["config"]["seed"] == 0
    assert metadata(ENV, "ppo", tmp_path, seed=2)["config"]["seed"] == 2
    # The run's periodic evaluations (its learning curve) ship in the json.
    history = json.loads((same[2] / "training.json").read_text())["evaluations"]
    assert history and metadata(ENV, "ppo", tmp_path, seed=2)["training"]["evaluations"] == history
    served, second = load_pretrained(ENV, "ppo", tmp_path), load_pretrained(ENV, "ppo", tmp_path, seed=2)
    assert load_pretrained(ENV, "ppo", tmp_path, seed=0).model.seed == served.model.seed == 0
    assert second.model.seed == 2
    with pytest.raises(ValueError, match=r"no seed 1 of the pretrained .*shipped seeds: 0, 2"):
        load_pretrained(ENV, "ppo", tmp_path, seed=1)
    # A seed of another config, or the served seed again, is refused.
    with pytest.raises(ValueError, match="does not have the config of the served"):
        export(other, tmp_path, which="final", serve=False)
    with pytest.raises(ValueError, match="seed 0 is the served"):
        export(same[0], tmp_path, which="final", serve=False)

    # Serving another seed of the same config keeps the one it replaces as a seed.
    export(same[1], tmp_path, which="final")
    assert metadata(ENV, "ppo", tmp_path)["config"]["seed"] == 1
    assert seeds(ENV, "ppo", tmp_path) == [1, 0, 2]  # the served seed first
    record = json.loads((tmp_path / "Crane1D-v0_ppo_seed0.json").read_text())
    assert record["config"]["seed"] == 0 and len(record["score"]["episodes"]) == 1
    assert not (tmp_path / "Crane1D-v0_ppo_seed1.json").exists()

    # Serving another config drops the seeds of the old one.
    export(other, tmp_path, which="final")
    assert seeds(ENV, "ppo", tmp_path) == [0]
    assert metadata(ENV, "ppo", tmp_path)["config"]["learning_rate"] == 1e-5
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "Crane1D-v0_ppo.json",
        "Crane1D-v0_ppo.zip",
        "Crane1D-v0_ppo_vecnormalize.pkl",
    ]


def test_shipped_seeds_share_the_served_config():
    for env_id, algo in available():
        served = metadata(env_id, algo)["config"]
        for seed in seeds(env_id, algo):
            config = metadata(env_id, algo, seed=seed)["config"]
            assert config["seed"] == seed
            assert {k: v for k, v in config.items() if k != "seed"} == {
                k: v for k, v in served.items() if k != "seed"
            }
