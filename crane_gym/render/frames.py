"""Still frames of every crane in mid-transfer, as shown in the README.

Run: ``python -m crane_gym.render.frames [FOLDER]`` (default ``docs``); writes
``frame_<crane>.png`` for each crane below.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import crane_gym  # noqa: F401  (registers the env ids)

#: name -> (env id, make kwargs, reset options, held action, seconds to run it).
SHOTS: dict[str, tuple[str, dict[str, Any], dict[str, Any], tuple[float, ...], float]] = {
    "crane1d": ("CraneGym/Crane1D-v0", {}, {"distance": 1.8}, (1.0,), 2.0),
    "crane2d": ("CraneGym/Crane2D-v0", {}, {"target": (1.6, 1.2)}, (1.0, 0.8), 2.0),
    "hoistcrane": (
        "CraneGym/HoistCrane-v0",
        {},
        {"distance": 1.8, "initial_length": 2.5, "target_length": 1.2},
        (1.0, -1.0),
        2.0,
    ),
    "pathpendulum": ("CraneGym/PathPendulum-v0", {}, {}, (0.06,), 1.0),
    "crane1dflexible": (
        "CraneGym/Crane1DFlexible-v0",
        {"rope": {"hook_mass_ratio": 0.5, "sling_fraction": 0.4}},
        {"distance": 1.8},
        (1.0,),
        1.6,
    ),
}


def frame(name: str, width: int = 480, height: int = 300) -> np.ndarray:
    """The frame of shot ``name`` (see :data:`SHOTS`)."""
    env_id, kwargs, options, action, seconds = SHOTS[name]
    env = gym.make(env_id, render_mode="rgb_array", width=width, height=height, **kwargs)
    env.reset(seed=0, options=options)
    u = np.array(action, dtype=np.float32)
    for _ in range(int(round(seconds / env.unwrapped.dt))):
        env.step(u)
    image = env.render()
    env.close()
    return image


def main(argv: list[str] | None = None) -> None:
    """Write ``frame_<crane>.png`` for every crane into the folder given (default ``docs``)."""
    parser = argparse.ArgumentParser(description="Write frame_<crane>.png for every crane.")
    parser.add_argument("folder", nargs="?", default="docs")
    args = parser.parse_args(argv)
    from PIL import Image

    folder = Path(args.folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name in SHOTS:
        path = folder / f"frame_{name}.png"
        Image.fromarray(frame(name)).save(path, optimize=True)
        print(path)


if __name__ == "__main__":
    main()
