"""SB3 PPO and SAC train from random initial policies on every crane id without an exception.

Run: ``python benchmarks/sb3_smoke.py [--steps 20000]`` (prints one line per run: env,
algorithm, steps, wall time, episodes ended and how they ended). A short version of the same
run is in the test suite (``tests/test_sb3_smoke.py``).
"""

from __future__ import annotations

import argparse
import collections
import time

import gymnasium as gym
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

import crane_gym  # noqa: F401

CASES = [
    ("CraneGym/Crane1D-v0", {}),
    ("CraneGym/Crane1D-v0", {"preset": "paper001"}),
    ("CraneGym/Crane2D-v0", {}),
    ("CraneGym/Crane2D-v0", {"preset": "paper002"}),
    ("CraneGym/HoistCrane-v0", {}),
    ("CraneGym/PathPendulum-v0", {}),
    ("CraneGym/Crane1DFlexible-v0", {}),
]


class Endings(BaseCallback):
    """Counts how the episodes ended (``info["termination"]``, or truncated)."""

    def __init__(self) -> None:
        super().__init__()
        self.endings: collections.Counter[str] = collections.Counter()

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"]):
            if done:
                self.endings[info.get("termination") or "truncated"] += 1
        return True


def run(env_id: str, kwargs: dict, algo: str, steps: int, seed: int = 0) -> str:
    venv = make_vec_env(lambda: gym.make(env_id, **kwargs), n_envs=4 if algo == "ppo" else 1, seed=seed)
    if algo == "ppo":
        model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, seed=seed, device="cpu")
    else:
        model = SAC("MlpPolicy", venv, learning_starts=min(1000, steps // 4), seed=seed, device="cpu")
    endings = Endings()
    start = time.perf_counter()
    model.learn(steps, callback=endings)
    wall = time.perf_counter() - start
    label = ", ".join(f"{k}={v}" for k, v in kwargs.items()) or "defaults"
    ended = dict(endings.endings)
    return f"| `{env_id}` {label} | {algo} | {model.num_timesteps:,} | {wall:.0f} s | {ended} |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--algos", nargs="+", default=["ppo", "sac"], choices=["ppo", "sac"])
    parser.add_argument("--skip", type=int, default=0, help="skip the first SKIP cases (resume a run)")
    args = parser.parse_args()
    print("| env | algorithm | timesteps | wall | episode endings |")
    print("|---|---|---|---|---|")
    for algo in args.algos:
        for env_id, kwargs in CASES[args.skip :]:
            print(run(env_id, kwargs, algo, args.steps), flush=True)


if __name__ == "__main__":
    main()
