"""Short single-thread trainings whose evaluations a refactor of ``agents/`` must keep.

``python benchmarks/training_determinism.py --out before.json`` before a change and
``--check before.json`` after it: four runs (PPO on Crane1D and Crane2D with their shipped
knobs, residual PPO on Crane1DRobust, SAC with demonstrations on Crane1D), each a few
thousand steps, and every evaluation's metrics compared for equality.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from agents.train import train

#: (agent, env id, hyperparameter overrides, timesteps): small budgets, the shipped knobs kept.
RUNS = [
    ("ppo", "CraneGym/Crane1D-v0", {"n_envs": 16, "n_steps": 32, "batch_size": 256, "eval_freq": 1024,
                                    "eval_options": [{"distance": 1.0}, {"distance": 2.5}]}, 2048),
    ("ppo", "CraneGym/Crane2D-v0", {"n_envs": 16, "n_steps": 32, "batch_size": 256, "eval_freq": 1024,
                                    "eval_options": [{}]}, 2048),
    ("ppo_residual", "CraneGym/Crane1DRobust-v0", {"n_envs": 16, "n_steps": 32, "batch_size": 256,
                                                   "eval_freq": 1024, "eval_options": [{}]}, 2048),
    ("sac", "CraneGym/Crane1D-v0", {"n_envs": 10, "learning_starts": 200, "batch_size": 64, "eval_freq": 400,
                                    "eval_options": [{}], "demonstrations": {"controller": "time_optimal",
                                    "episodes": 2, "bc_steps": 50, "critic_steps": 50}}, 800),
]  # fmt: skip


def evaluations() -> dict[str, list[dict]]:
    """Every run's evaluations (``training.json``), by ``agent:env id``."""
    out = {}
    with tempfile.TemporaryDirectory() as logs:
        for algo, env_id, hyperparams, n in RUNS:
            run = train(
                algo, env_id, seed=1, n_timesteps=n, log_folder=logs, progress=False, hyperparams=hyperparams
            )
            out[f"{algo}:{env_id}"] = json.loads((run / "training.json").read_text())["evaluations"]
            print(
                f"{algo:14s} {env_id:28s} returns {[round(e['return'], 6) for e in out[f'{algo}:{env_id}']]}"
            )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--out", type=Path, help="record the evaluations to this json")
    group.add_argument("--check", type=Path, help="compare the evaluations with this json")
    args = parser.parse_args(argv)
    got = evaluations()
    if args.out is not None:
        args.out.write_text(json.dumps(got, indent=1))
        return 0
    want = json.loads(args.check.read_text())
    same = [key for key in want if got.get(key) == want[key]]
    print(f"{len(same)} of {len(want)} runs with identical evaluations")
    return 0 if len(same) == len(want) else 1


if __name__ == "__main__":
    sys.exit(main())
