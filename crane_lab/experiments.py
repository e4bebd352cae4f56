"""Experiments of several training runs: one config trained with several seeds
(``crane-gym train --seeds``), each run by an executor (:mod:`crane_lab.executors`).

Every seed is its own run of :func:`agents.train.train`, with its own run folder and
resolved config; the summary scores each run's best model on the config's evaluation tasks
and gathers the seeds' statistics (the IQM of the return over seeds x tasks with its 95 %
bootstrap interval, :mod:`crane_lab.statistics`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from crane_lab.executors import run_calls


def train_one(algo: str, env_id: str, seed: int, options: dict[str, Any]) -> str:
    """One seed's training run (a picklable call for any executor); its folder."""
    from agents.train import train

    return str(train(algo, env_id, seed=seed, **options))


def score_run(run_dir: str | Path) -> dict[str, Any]:
    """A run's best model (else its final one) on its config's evaluation tasks: the
    per-episode returns and successes, and the run's measured training record."""
    import yaml

    from agents.pretrained import load_run, score

    run_dir = Path(run_dir)
    config = yaml.safe_load((run_dir / "config.yml").read_text())
    training = json.loads((run_dir / "training.json").read_text())
    options = config.get("eval_options") or [{}]
    episodes = score(load_run(run_dir), config["env_id"], config["env_kwargs"], options, 0)
    return {
        "run": str(run_dir),
        "seed": int(config["seed"]),
        "returns": [float(ep["return"]) for ep in episodes],
        "success": [bool(ep["success"]) for ep in episodes],
        "timesteps": training["timesteps"],
        "train_seconds": training["train_seconds"],
        "best_timesteps": training.get("best_timesteps"),
    }


def train_seeds(
    algo: str,
    env_id: str,
    seeds: list[int],
    executor: str = "local",
    address: str | None = None,
    **options: Any,
) -> dict[str, Any]:
    """Train ``algo`` on ``env_id`` once per seed, and gather the runs.

    Parameters
    ----------
    algo, env_id :
        As :func:`agents.train.train`.
    seeds : list of int
        Distinct seeds, one run each.
    executor : {"local", "ray"}
        Who runs the seeds (one Ray task each; a single run stays on one machine).
    address : str, optional
        The Ray cluster's address.
    **options :
        :func:`agents.train.train`'s other arguments (``n_timesteps``, ``env_kwargs``,
        ``log_folder``, ``progress``, ``hyperparams``).

    Returns
    -------
    dict
        ``runs`` (each seed's :func:`score_run`), the ``iqm_return`` ``[point, low, high]``
        over seeds x tasks and the ``success`` rate; also written to
        ``<log_folder>/<algo>/<env>_seeds.json``.

    Raises
    ------
    ValueError
        For no seeds, or a seed given twice.
    """
    from crane_lab.statistics import iqm

    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds must be distinct integers, at least one, got {seeds!r}")
    runs = run_calls(
        train_one,
        [(algo, env_id, seed, options) for seed in seeds],
        executor=executor,
        address=address,
        progress=False,
    )
    scored = [score_run(run) for run in runs]
    point, low, high = iqm([r["returns"] for r in scored])
    summary = {
        "algo": algo,
        "env_id": env_id,
        "seeds": seeds,
        "runs": scored,
        "iqm_return": [point, low, high],
        "success": sum(sum(r["success"]) for r in scored) / sum(len(r["success"]) for r in scored),
    }
    path = Path(options.get("log_folder", "logs")) / algo / f"{env_id.split('/')[-1]}_seeds.json"
    path.write_text(json.dumps(summary, indent=2))
    summary["path"] = str(path)
    return summary


def seeds_table(summary: dict[str, Any]) -> str:
    """Markdown table of a :func:`train_seeds` summary: each seed's run and the IQM."""
    lines = [
        "| seed | mean return | success | timesteps | best at | train time [s] | run |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in summary["runs"]:
        mean = sum(r["returns"]) / len(r["returns"])
        ok = sum(r["success"]) / len(r["success"])
        lines.append(
            f"| {r['seed']} | {mean:.3f} | {ok:.0%} | {r['timesteps']:,} | {r['best_timesteps']} | "
            f"{r['train_seconds']} | {r['run']} |"
        )
    point, low, high = summary["iqm_return"]
    lines.append(f"| all | IQM {point:.3f} [{low:.3f}, {high:.3f}] | {summary['success']:.0%} | | | | |")
    return "\n".join(lines)
