"""Side-by-side animations: on each crane of the benchmark, its best classical controller and
its best shipped agent on the same task (the crane's longest benchmark move, or its first
seeded draw), drawn by MuJoCo, as one small GIF per crane.

``crane-gym animate --out docs/benchmark/animations`` writes ``<Env>.gif`` for every crane of
``docs/benchmark/results.json`` (the policies it picks are the headline's,
:func:`crane_lab.headline.best_policies`), on the crane's first benchmark task.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

#: Frames per second of the GIFs (a frame every ``1 / (FPS dt)`` control periods).
FPS = 10
#: Each side's frame [pixels].
WIDTH, HEIGHT = 240, 160
#: The longest animation [s]: both policies of the benchmark settle well within it.
MAX_SECONDS = 16.0


def _frames(env_id: str, spec: Any, task: Any) -> list[np.ndarray]:
    """The frames of ``spec``'s policy on ``task``, :data:`FPS` a second, at most
    :data:`MAX_SECONDS` of it."""
    import gymnasium as gym

    from crane_lab.benchmark import SEED, build_policy

    env = gym.make(env_id, render_mode="rgb_array", width=WIDTH, height=HEIGHT, params=dict(task.params))
    try:
        dt = env.unwrapped.dt
        every, limit = max(1, round(1.0 / (FPS * dt))), int(MAX_SECONDS / dt)
        policy = build_policy(spec, env)
        seed = SEED if task.seed is None else task.seed
        obs, _ = env.reset(seed=seed, options=task.options or None)
        frames, start, step = [env.render()], True, 0
        while step < limit:
            action, _ = policy.predict(obs, episode_start=np.array([start]), deterministic=True)
            obs, _, terminated, truncated, _ = env.step(action)
            start, step = False, step + 1
            if step % every == 0:
                frames.append(env.render())
            if terminated or truncated:
                break
    finally:
        env.close()
    return frames


def _label(frame: np.ndarray, text: str) -> np.ndarray:
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame)
    ImageDraw.Draw(image).text((6, 4), text, fill=(20, 20, 20))
    return np.asarray(image)


def animate(env_id: str, record: dict[str, Any], out: Path) -> Path:
    """Write ``out/<Env>.gif``: the crane's best controller (left) and best agent (right) on
    one benchmark task, each side holding its last frame once its episode has ended.

    Parameters
    ----------
    env_id : str
        The crane's id.
    record : dict
        The crane's entry of the benchmark's ``results.json`` (its policies' episodes and
        the tasks' bounds).
    out : Path
        The folder to write into.

    Returns
    -------
    Path
        The GIF written.
    """
    from PIL import Image

    from crane_lab.benchmark import policy_specs, task_set
    from crane_lab.headline import best_policies

    best = best_policies(record)
    specs = {s.name: s for s in policy_specs(env_id, None, False)}
    tasks, bounds = task_set(env_id), record.get("bounds") or []
    # The longest move where the tasks have bounds (the most to watch), else the first draw.
    task = tasks[int(np.argmax(bounds))] if bounds and None not in bounds else tasks[0]
    sides = []
    for kind in ("baseline", "agent"):
        if best[kind] is None:
            continue
        name = best[kind][0]
        frames = _frames(env_id, specs[name], task)
        sides.append([_label(f, name.removesuffix(" (agent)")) for f in frames])
    n = max(len(s) for s in sides)
    joined = [np.concatenate([s[min(i, len(s) - 1)] for s in sides], axis=1) for i in range(n)]
    images = [Image.fromarray(f).quantize(colors=48, method=Image.Quantize.MEDIANCUT) for f in joined]
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{env_id.split('/')[-1]}.gif"
    images[0].save(
        path, save_all=True, append_images=images[1:], duration=int(1000 / FPS), loop=0, optimize=True
    )
    return path


def animate_all(results_path: Path, out: Path, env_ids: list[str] | None = None) -> list[Path]:
    """:func:`animate` for every crane of the benchmark's ``results.json`` (or ``env_ids``)."""
    results = json.loads(Path(results_path).read_text())
    return [animate(e, results[e], out) for e in (env_ids or list(results))]
