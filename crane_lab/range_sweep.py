"""``crane-gym sweep``: on Crane1D, each policy's transport time against the time-optimal
bound over a grid of transfer distances and rope lengths, between and beyond the
benchmark's ten tasks.

The benchmark scores a fixed task set; a policy could fit those tasks and fail in between.
The sweep runs every cell of ``distances x rope_lengths`` (the crane's rope set by
``params={"rope_length": l}``, the transfer by ``reset(options={"distance": d})``, as the
benchmark builds its tasks, :func:`crane_lab.benchmark.run_episode`) and divides each
settled episode's transport time by the cell's time-optimal bound
(:func:`crane_lab.benchmark.time_optimal_bound`: the swing-free minimum-time transfer at the
control period, the linear program of :mod:`baselines.time_optimal`).

The default grid: distances of 0.5-2.5 m, the task's documented range, in both directions,
at magnitudes none of the benchmark's distances but its ends; rope lengths 1.25-2.2 m, each
between two of the lengths the shipped PPO config trains on (``param_pool``: 1.2, 1.3,
1.45, 1.628, 1.8, 1.95, 2.1, 2.3 m), and 1.0 m and 2.5 m beyond them.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from crane_lab.benchmark import PolicySpec, Task, policy_specs, run_episode, task_bounds

#: The crane of the sweep (the one with a time-optimal bound on every transfer).
ENV_ID = "CraneGym/Crane1D-v0"
#: Transfer distances [m]: the task's range 0.5-2.5 m, both directions.
DISTANCES = (-2.5, -2.0, -1.4, -0.8, 0.5, 0.8, 1.1, 1.4, 1.7, 2.0, 2.3, 2.5)
#: Rope lengths [m]: between the shipped config's training lengths, and beyond them.
ROPE_LENGTHS = (1.0, 1.25, 1.375, 1.54, 1.71, 1.875, 2.025, 2.2, 2.5)
#: The classical controllers swept beside the agents.
BASELINES = ("time_optimal", "zv")
#: The issue's target ratio of transport time to the bound.
TARGET = 1.10


def _finite_values(name: str, values: Any, nonzero: bool = False) -> tuple[float, ...]:
    """``values`` as a non-empty tuple of finite floats (non-zero where asked); ValueError
    naming the bad value otherwise."""
    try:
        out = tuple(float(v) for v in values)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a list of numbers, got {values!r}") from exc
    if not out:
        raise ValueError(f"{name} must list at least one value, got {values!r}")
    for v in out:
        if not math.isfinite(v) or (nonzero and v == 0.0):
            allowed = "finite and non-zero" if nonzero else "finite"
            raise ValueError(f"{name} must be {allowed}, got {v!r} in {list(values)!r}")
    return out


@dataclass
class SweepResult:
    """One policy over the grid: ``time[i, j]`` the transport time [s] at rope length
    ``rope_lengths[i]`` and distance ``distances[j]``, ``settled[i, j]`` whether it settled."""

    name: str
    kind: str
    seed: int | None
    time: np.ndarray
    settled: np.ndarray

    def ratio(self, bound: np.ndarray) -> np.ndarray:
        """Transport time over the bound per cell; ``inf`` where the episode did not settle."""
        return np.where(self.settled, self.time / bound, np.inf)

    def summary(self, bound: np.ndarray) -> dict[str, Any]:
        """Cells, settled, within :data:`TARGET`, the median and worst ratio (None where
        that cell did not settle)."""
        r = self.ratio(bound)
        median, worst = float(np.median(r)), float(r.max())
        return {
            "cells": int(r.size),
            "settled": int(self.settled.sum()),
            "within_target": int((r <= TARGET).sum()),
            "median_ratio": None if math.isinf(median) else median,
            "worst_ratio": None if math.isinf(worst) else worst,
        }


def sweep_tasks(distances: tuple[float, ...], rope_lengths: tuple[float, ...]) -> list[Task]:
    """The grid's tasks, rope length major."""
    return [
        Task(f"d={d:+.2f} m, l={length:.3f} m", {"rope_length": length}, {"distance": d})
        for length in rope_lengths
        for d in distances
    ]


def _episode(env_id: str, task: Task, spec: PolicySpec) -> dict[str, Any]:
    """One cell: :func:`crane_lab.benchmark.run_episode` without the trajectory."""
    out = run_episode(env_id, {}, task, spec)
    if "skipped" in out:
        raise ValueError(f"{spec.name} refuses the sweep's crane: {out['skipped']}")
    return out["episode"]


def run_sweep(
    distances: Any = DISTANCES,
    rope_lengths: Any = ROPE_LENGTHS,
    baselines: Any = BASELINES,
    algos: Any = None,
    progress: bool = True,
    executor: str = "local",
    address: str | None = None,
) -> tuple[np.ndarray, list[SweepResult], tuple[float, ...], tuple[float, ...]]:
    """Run the grid for ``baselines`` (names of :data:`baselines.REGISTRY`) and every
    shipped Crane1D agent of ``algos`` (default: every one; empty: none), each of its seeds.

    Returns
    -------
    bound, results, distances, rope_lengths
        The time-optimal bound per cell (rope lengths x distances) [s], one
        :class:`SweepResult` per policy, and the grid's axes.
    """
    import baselines as registry
    from crane_lab.executors import run_calls

    distances = tuple(sorted(set(_finite_values("distances", distances, nonzero=True))))
    rope_lengths = tuple(sorted(set(_finite_values("rope_lengths", rope_lengths))))
    names = list(baselines)
    unknown = [n for n in names if n not in registry.REGISTRY]
    if unknown:
        raise ValueError(f"unknown baseline {unknown[0]!r}; allowed: {', '.join(registry.REGISTRY)}")
    tasks = sweep_tasks(distances, rope_lengths)
    bounds = task_bounds(ENV_ID, {}, tasks)
    for task, value in zip(tasks, bounds):
        if value is None:
            raise ValueError(f"no time-optimal bound for the sweep's task {task.name}")
    shape = (len(rope_lengths), len(distances))
    specs = policy_specs(ENV_ID, None, algos is not None and not list(algos))
    if algos is not None:
        shipped = sorted({s.source[2] for s in specs if s.kind != "baseline"})
        missing = [a for a in algos if a not in shipped]
        if missing:
            raise ValueError(f"no shipped {ENV_ID} agent of {missing[0]!r}; shipped: {', '.join(shipped)}")
    # The agents in the benchmark's order, then the baselines in the order asked for.
    classical = {s.name: s for s in specs if s.kind == "baseline"}
    agents = [s for s in specs if s.kind != "baseline" and (algos is None or s.source[2] in algos)]
    specs = agents + [classical[name] for name in names]
    calls = [(ENV_ID, task, spec) for spec in specs for task in tasks]
    episodes = run_calls(_episode, calls, executor=executor, address=address, progress=progress, desc="sweep")
    results = []
    for k, spec in enumerate(specs):
        mine = episodes[k * len(tasks) : (k + 1) * len(tasks)]
        time = np.array([float(ep["transport_time"]) for ep in mine]).reshape(shape)
        settled = np.array([bool(ep["success"]) for ep in mine]).reshape(shape)
        results.append(SweepResult(spec.name, spec.kind, spec.seed, time, settled))
    return np.array(bounds).reshape(shape), results, distances, rope_lengths


def _label(r: SweepResult) -> str:
    """The policy's name, a served agent's with its seed."""
    return r.name.replace("(agent)", f"(agent, seed {r.seed}, served)") if r.kind == "agent" else r.name


def summary_table(bound: np.ndarray, results: list[SweepResult]) -> str:
    """Markdown: per policy, the cells settled, those within :data:`TARGET` of the bound,
    the median and the worst ratio."""
    head = ["policy", "settled", f"within {TARGET:.2f}x", "median time / bound", "worst time / bound"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in results:
        s = r.summary(bound)
        median, worst = (
            "not settled" if s[k] is None else f"{s[k]:.3f}" for k in ("median_ratio", "worst_ratio")
        )
        cells = [_label(r), f"{s['settled']}/{s['cells']}", f"{s['within_target']}/{s['cells']}"]
        lines.append("| " + " | ".join([*cells, median, worst]) + " |")
    return "\n".join(lines)


def grid_table(bound: np.ndarray, r: SweepResult, distances: tuple, rope_lengths: tuple) -> str:
    """Markdown: one policy's ratio per cell, ``*`` where it did not settle, bold over
    :data:`TARGET`."""
    head = ["l [m] \\ d [m]", *[f"{d:+.2f}" for d in distances]]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    ratio = r.ratio(bound)
    for i, length in enumerate(rope_lengths):
        cells = [f"{length:.3f}"]
        for j in range(len(distances)):
            v = ratio[i, j]
            cells.append("*" if math.isinf(v) else (f"**{v:.2f}**" if v > TARGET else f"{v:.2f}"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


#: Grids of more cells than this are drawn without the figure in each cell (unreadable there).
ANNOTATE_CELLS = 400


def period_travel(rope_lengths: Any) -> np.ndarray:
    """The distance [m] the sweep's crane (:data:`ENV_ID`, its default parameters) covers at
    its speed limit over one swing period ``2 pi sqrt(l / g)`` of each rope length: a move
    that coasts a whole number of periods at the limit ends swing-free in the rigid crane's
    time, so the fastest move changes its form where the distance passes a whole number of
    these."""
    env = gym.make(ENV_ID)
    params = env.unwrapped.params
    env.close()
    return np.array(
        [params.max_speed * replace(params, rope_length=float(length)).period for length in rope_lengths]
    )


def plot(
    bound: np.ndarray, results: list[SweepResult], distances: tuple, rope_lengths: tuple, path: Path
) -> Path:
    """One heat map per policy of time / bound over the grid, the cells over
    :data:`TARGET` outlined, unsettled ones crossed, and (dashed, where the distances
    increase) the distances of one, two and three periods' travel at the speed limit
    (:func:`period_travel`)."""
    import matplotlib.pyplot as plt

    cols = min(3, len(results))
    rows = math.ceil(len(results) / cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(5.2 * cols, 3.6 * rows), squeeze=False, layout="constrained"
    )
    annotate = len(distances) * len(rope_lengths) <= ANNOTATE_CELLS
    d = np.asarray(distances, dtype=float)
    travel = period_travel(rope_lengths) if d.size > 1 and np.all(np.diff(d) > 0) else None
    image = None
    for ax, r in zip(axes.flat, results):
        ratio = r.ratio(bound)
        image = ax.imshow(
            np.where(np.isinf(ratio), np.nan, ratio),
            cmap="viridis_r",
            vmin=1.0,
            vmax=1.5,
            aspect="auto",
            origin="lower",
        )
        for i in range(len(rope_lengths)):
            for j in range(len(distances)):
                v = ratio[i, j]
                if math.isinf(v):
                    ax.text(j, i, "x", ha="center", va="center", color="red", fontsize=8)
                elif annotate:
                    ax.text(
                        j,
                        i,
                        f"{v:.2f}",
                        ha="center",
                        va="center",
                        fontsize=5.5,
                        color="white" if v > 1.3 else "black",
                        weight="bold" if v > TARGET else "normal",
                    )
                elif v > TARGET:
                    ax.plot(j, i, "s", mfc="none", mec="red", ms=3.5, mew=0.8)
        if travel is not None:
            for n in (1, 2, 3):
                x = np.where((n * travel >= d[0]) & (n * travel <= d[-1]), n * travel, np.nan)
                ax.plot(np.interp(x, d, np.arange(d.size)), np.arange(len(rope_lengths)), "w--", lw=0.8)
        xs = range(0, len(distances), max(1, len(distances) // 12))
        ys = range(0, len(rope_lengths), max(1, len(rope_lengths) // 12))
        ax.set_xticks(list(xs), [f"{distances[k]:g}" for k in xs], fontsize=7)
        ax.set_yticks(list(ys), [f"{rope_lengths[k]:g}" for k in ys], fontsize=7)
        ax.set_xlabel("distance [m]")
        ax.set_ylabel("rope length [m]")
        worst = r.summary(bound)["worst_ratio"]
        ax.set_title(f"{_label(r)}: worst {'not settled' if worst is None else f'{worst:.2f}x'}", fontsize=8)
    for ax in list(axes.flat)[len(results) :]:
        ax.axis("off")
    if image is not None:
        fig.colorbar(image, ax=axes.ravel().tolist(), label="transport time / time-optimal bound", shrink=0.8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def sweep(
    out: str | Path | None = "sweep",
    distances: Any = DISTANCES,
    rope_lengths: Any = ROPE_LENGTHS,
    baselines: Any = BASELINES,
    algos: Any = None,
    progress: bool = True,
    executor: str = "local",
    address: str | None = None,
) -> str:
    """Run the sweep (:func:`run_sweep`), write ``SWEEP.md``, ``sweep.json`` and
    ``sweep.png`` into ``out`` (None: nothing); returns the Markdown text."""
    bound, results, distances, rope_lengths = run_sweep(
        distances, rope_lengths, baselines, algos, progress, executor, address
    )
    text = [
        f"## {ENV_ID}: transport time / time-optimal bound over distances x rope lengths",
        "",
        summary_table(bound, results),
    ]
    for r in results:
        if r.kind == "agent":
            text += ["", f"### {_label(r)}", "", grid_table(bound, r, distances, rope_lengths)]
    text += ["", f"Per cell: transport time / bound; * did not settle; bold over {TARGET:.2f}x."]
    markdown = "\n".join(text) + "\n"
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "SWEEP.md").write_text(markdown + "\n![time / bound](sweep.png)\n")
        record = {
            "env_id": ENV_ID,
            "distances": list(distances),
            "rope_lengths": list(rope_lengths),
            "bound": bound.tolist(),
            "policies": [
                {
                    "name": r.name,
                    "kind": r.kind,
                    "seed": r.seed,
                    "time": r.time.tolist(),
                    "settled": r.settled.tolist(),
                    "summary": r.summary(bound),
                }
                for r in results
            ],
        }
        (out / "sweep.json").write_text(json.dumps(record, indent=1, allow_nan=False) + "\n")
        plot(bound, results, distances, rope_lengths, out / "sweep.png")
    return markdown
