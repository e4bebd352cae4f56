"""The checkpoints the benchmark scores are chosen on tasks it does not score (held out)."""

from __future__ import annotations

import pytest

import agents.config
from agents.config import AGENTS, evaluation_episodes, load_hyperparams, resolve_config
from crane_lab.benchmark import TASK_SETS, selection_note, selection_overlap, selections


def test_an_evaluation_on_a_benchmark_task_is_found_and_named():
    config = {
        "env_id": "CraneGym/Crane2D-v0",
        "seed": 1,
        "env_kwargs": {},
        "eval_options": [{"target": [1.8, 0.0]}, {"target": [0.3, 0.3]}, {"target": (1.2, 1.2)}],
    }
    shared = ["target=(+1.8, +0.0) m", "target=(+1.2, +1.2) m"]
    assert selection_overlap("CraneGym/Crane2D-v0", config) == shared
    # The same transfer on another crane is another task: the benchmark's crane with a 1.3 m rope.
    on_rope = {**config, "env_kwargs": {"params": {"rope_length": 1.3}}}
    assert selection_overlap("CraneGym/Crane2D-v0", on_rope) == ["target=(+1.2, +1.2) m, l=1.3 m"]
    # An override equal to the preset's value is the preset's crane.
    preset = {**config, "env_kwargs": {"params": {"rope_length": 1.628}}}
    assert selection_overlap("CraneGym/Crane2D-v0", preset) == shared
    # Another drive, or another crane id, shares no task with this benchmark.
    assert selection_overlap("CraneGym/Crane2D-v0", {**config, "env_kwargs": {"actuator": "force"}}) == []
    assert selection_overlap("CraneGym/Crane2DRobust-v0", config) == []


def test_a_robust_evaluation_overlaps_only_on_a_shared_seed(monkeypatch):
    config = {"env_id": "CraneGym/HoistCraneRobust-v0", "seed": 2, "eval_options": [{}] * 8}
    assert [seed for _, seed in evaluation_episodes(config)] == list(range(10_002, 10_010))
    assert selection_overlap("CraneGym/HoistCraneRobust-v0", config) == []
    monkeypatch.setattr(agents.config, "EVAL_SEED", 0)  # evaluations seeded 2 ... 9
    assert selection_overlap("CraneGym/HoistCraneRobust-v0", config) == [f"seed {k}" for k in range(2, 10)]


@pytest.mark.parametrize("algo", AGENTS)
def test_no_config_chooses_on_benchmark_tasks_but_the_record_of_a_shipped_agent(algo):
    # A config whose evaluations share benchmark tasks is only ever the exact record of the
    # agents it shipped (tests/test_pretrained.py holds them to it), awaiting retraining.
    from agents.pretrained import available, metadata

    shipped = set(available())
    for env_id in load_hyperparams(algo):
        if env_id not in TASK_SETS:
            continue
        for seed in (0, 1, 2):
            config = {**resolve_config(algo, env_id), "env_id": env_id, "seed": seed}
            overlap = selection_overlap(env_id, config)
            if overlap:
                assert (env_id, algo) in shipped, (algo, env_id, overlap)
                recorded = metadata(env_id, algo)["config"]
                assert recorded["eval_options"] == config["eval_options"], (algo, env_id)


def test_the_benchmark_says_how_each_agent_chose_its_checkpoint():
    note = selection_note(selections("CraneGym/Crane1DRobust-v0"), 8)
    assert note.startswith("Checkpoint selection: ") and "ppo (agent), seeds 0, 1, 2: held out" in note
    assert selections("CraneGym/PathPendulum-v0") == {} and selection_note({}, 3) is None
    found = {"ppo (agent)": {0: [], 1: [], 2: ["d=+0.5 m"]}, "sac (agent)": {0: ["d=+0.5 m", "d=+1.0 m"]}}
    assert selection_note(found, 10) == (
        "Checkpoint selection: ppo (agent), seeds 0, 1: held out (on evaluation tasks that are none of "
        "these); ppo (agent), seed 2: on 1 of these 10 tasks (`d=+0.5 m`), not held out; sac (agent), "
        "seed 0: on 2 of these 10 tasks (`d=+0.5 m`, `d=+1.0 m`), not held out."
    )


def test_the_selection_counts_only_the_tasks_a_run_scored():
    # A quick run scores the first two tasks; the note names no task outside them.
    env_id = "CraneGym/Crane1D-v0"
    scored = TASK_SETS[env_id]()[:2]
    every, first_two = selections(env_id), selections(env_id, tasks=scored)
    assert every.keys() == first_two.keys()
    names = {task.name for task in scored}
    for name, by_seed in first_two.items():
        for seed, overlap in by_seed.items():
            assert set(overlap) <= names
            assert overlap == [task for task in every[name][seed] if task in names]


def test_the_sweeps_cells_are_held_out_from_every_shipped_crane1d_agent():
    # Every sweep grid of docs/ (sweep, sweep_fine, sweep_dense) against every seed's selection.
    import json
    from pathlib import Path

    from agents.pretrained import available, metadata, seeds
    from crane_lab.range_sweep import sweep_tasks

    root = Path(__file__).resolve().parents[1] / "docs"
    for folder in ("sweep", "sweep_fine", "sweep_dense"):
        grid = json.loads((root / folder / "sweep.json").read_text())
        cells = sweep_tasks(tuple(grid["distances"]), tuple(grid["rope_lengths"]))
        for env_id, algo in available():
            if env_id != "CraneGym/Crane1D-v0":
                continue
            for seed in seeds(env_id, algo):
                config = metadata(env_id, algo, seed=seed)["config"]
                assert selection_overlap(env_id, config, cells) == [], (folder, algo, seed)
