"""Learning curves of the shipped agents: each run's periodic evaluation against its
training timesteps, as recorded in the json beside the agent (``training["evaluations"]``,
kept by :func:`agents.pretrained.export`; agents exported before it was kept have none and
are left out)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from agents.pretrained import agent_name, available, metadata, seeds
from crane_gym.render.plots import save_figure


def curves(
    env_ids: list[str] | None = None, folder: str | Path | None = None
) -> dict[str, list[dict[str, Any]]]:
    """Every shipped run with a recorded evaluation history, per env.

    Returns
    -------
    dict
        Env id to a list of ``{"label", "served", "timesteps", "return", "success",
        "best_timesteps"}``, one per shipped seed of each agent (the served seed first);
        ``timesteps``, ``return`` and ``success`` are lists over the run's evaluations.
    """
    out: dict[str, list[dict[str, Any]]] = {}
    for env_id, algo in available(folder):
        if env_ids is not None and env_id not in env_ids:
            continue
        shipped = seeds(env_id, algo, folder)
        for seed in shipped:
            meta = metadata(env_id, algo, folder, seed=seed)
            training = meta["training"]
            history = training.get("evaluations")
            if not history:
                continue
            out.setdefault(env_id, []).append(
                {
                    "label": agent_name(algo, meta["config"], seed),
                    "served": seed == shipped[0],
                    "timesteps": [e["timesteps"] for e in history],
                    "return": [e["return"] for e in history],
                    "success": [e["success"] for e in history],
                    "best_timesteps": training.get("best_timesteps"),
                }
            )
    return out


def plot(runs: dict[str, list[dict[str, Any]]], path: str | Path) -> Path | None:
    """Evaluation return and success against training timesteps, one column per env; the
    served model (the best evaluation) marked on its run. ``None`` where no run has a
    history (nothing is written)."""
    if not runs:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    envs = sorted(runs)
    fig, axes = plt.subplots(2, len(envs), figsize=(3.6 * len(envs), 5.5), sharex="col", squeeze=False)
    for j, env_id in enumerate(envs):
        top, bottom = axes[0, j], axes[1, j]
        for run in runs[env_id]:
            steps = [t / 1e6 for t in run["timesteps"]]
            style = {"lw": 1.8} if run["served"] else {"lw": 1.0, "ls": "--", "alpha": 0.8}
            (line,) = top.plot(steps, run["return"], marker="o", ms=3, label=run["label"], **style)
            success = [100 * s for s in run["success"]]
            bottom.plot(steps, success, marker="o", ms=3, color=line.get_color(), **style)
            if run["best_timesteps"] in run["timesteps"]:
                k = run["timesteps"].index(run["best_timesteps"])
                top.plot(steps[k], run["return"][k], marker="*", ms=11, color=line.get_color())
        top.set_title(env_id.split("/")[-1], fontsize=10)
        top.set_ylabel("evaluation return")
        bottom.set_ylabel("evaluation success [%]")
        bottom.set_ylim(-5, 105)
        bottom.set_xlabel("training timesteps [M]")
        top.legend(fontsize=7, loc="lower right")
        for ax in (top, bottom):
            ax.grid(True, alpha=0.3)
    fig.suptitle("Periodic evaluation during training (solid: the served seed; star: its shipped model)")
    return save_figure(fig, path)
