"""Score a small grid of the ``mpc`` controller's knobs on a benchmark suite's reward.

Each point of the grid is run on every task of the suite (``crane_lab.benchmark``'s task
set, the same episodes the benchmark runs) and printed with its mean return, success rate
and compute per period; the defaults of :class:`baselines.mpc.MPCController` are the best
point found this way. Usage::

    python scripts/tune_mpc.py CraneGym/Crane1DRobust-v0
    python scripts/tune_mpc.py CraneGym/HoistCraneRobust-v0 handover=2,10 integral_time=None,2.0

(a ``knob=value,value`` argument replaces the default grid by the values given).
"""

from __future__ import annotations

import ast
import itertools
import sys

import numpy as np

import baselines
import crane_gym
from crane_lab.benchmark import SEED, _make_env, task_set

#: The knobs and the values tried.
GRID = {
    "force_margin": (0.8, 0.9, 1.0),
    "rate_margin": (0.8, 1.0),
}


def score(env_id: str, options: dict) -> tuple[float, float, float, float]:
    """Mean return, success rate, median and largest compute per period [ms] of ``mpc``
    with ``options`` over the suite's tasks."""
    returns, successes, compute = [], [], []
    for task in task_set(env_id):
        env = _make_env(env_id, {}, task)
        policy = baselines.make("mpc", env, **options)
        seed = SEED if task.seed is None else task.seed
        result = crane_gym.evaluate(policy, env, n_episodes=1, seed=seed, options=task.options or None)
        env.close()
        returns.append(result.episodes[0]["return"])
        successes.append(result.episodes[0]["success"])
        compute.append(np.asarray(result.trajectories[0]["compute"]) * 1e3)
    ms = np.concatenate(compute)
    return float(np.mean(returns)), float(np.mean(successes)), float(np.median(ms)), float(ms.max())


def parse_grid(arguments: list[str]) -> dict[str, tuple]:
    """``["knob=1,2", ...]`` as a grid; the default :data:`GRID` for none."""
    if not arguments:
        return dict(GRID)
    grid = {}
    for argument in arguments:
        key, sep, values = argument.partition("=")
        if not sep or not values:
            raise SystemExit(f"a grid argument is knob=value,value..., got {argument!r}")
        grid[key] = tuple(ast.literal_eval(v) for v in values.split(","))
    return grid


def main(env_id: str, grid: dict[str, tuple]) -> None:
    keys = list(grid)
    for values in itertools.product(*(grid[k] for k in keys)):
        options = dict(zip(keys, values))
        mean, success, median, worst = score(env_id, options)
        print(f"{options}: mean return {mean:.3f}, success {success:.0%}, ", end="")
        print(f"compute median {median:.2f} ms, max {worst:.1f} ms")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "CraneGym/Crane1DRobust-v0", parse_grid(sys.argv[2:]))
