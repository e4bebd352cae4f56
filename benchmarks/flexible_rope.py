"""The classical 1D controllers, designed on the rigid pendulum, scored on the rigid crane and
on the flexible-rope crane (``CraneGym/Crane1DFlexible-v0``) with the same tasks, reward and
metrics.

Run: ``python benchmarks/flexible_rope.py [--distances 1.0 1.8 2.2]`` (prints Markdown
tables; not part of the test suite). Each controller gets the first drive it accepts of
``acceleration``, ``velocity``, ``force``; controllers for other cranes are listed as skipped.
"""

from __future__ import annotations

import argparse
import math

import gymnasium as gym

import baselines
import crane_gym
from crane_gym.evaluation import format_table

PLANTS = {
    "rigid (Crane1D-v0)": ("CraneGym/Crane1D-v0", {}),
    "flexible, default rope": ("CraneGym/Crane1DFlexible-v0", {}),
    "flexible, heavy hook": (
        "CraneGym/Crane1DFlexible-v0",
        {"rope": {"hook_mass_ratio": 0.5, "sling_fraction": 0.4}},
    ),
}
DRIVES = ("acceleration", "velocity", "force")


def build(name: str, env_id: str, kwargs: dict) -> tuple[gym.Env, object] | None:
    """The env and controller, on the first drive the controller accepts."""
    for drive in DRIVES:
        env = gym.make(env_id, actuator=drive, **kwargs)
        try:
            return env, baselines.make(name, env)
        except (ValueError, TypeError, KeyError, AttributeError, IndexError):
            env.close()
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--distances", type=float, nargs="+", default=[1.0, 1.8, 2.2])
    args = parser.parse_args()
    options = [{"distance": d} for d in args.distances]
    for plant, (env_id, kwargs) in PLANTS.items():
        env = gym.make(env_id, **kwargs)
        modes = getattr(env.unwrapped, "mode_frequencies", None)
        rigid = env.unwrapped.params.period
        first = rigid if modes is None else 2 * math.pi / modes[0]
        print(f"\n### {plant}: first swing mode {first:.3f} s (rigid pendulum {rigid:.3f} s)")
        rows, skipped = {}, []
        for name in baselines.REGISTRY:
            built = build(name, env_id, kwargs)
            if built is None:
                skipped.append(name)
                continue
            env, policy = built
            ev = crane_gym.evaluate(policy, env, n_episodes=len(options), seed=0, options=options)
            rows[f"{name} ({env.unwrapped.actuator})"] = ev.summary
        print(format_table(rows))
        if skipped:
            print(f"\nnot 1D controllers, skipped: {', '.join(skipped)}")


if __name__ == "__main__":
    main()
