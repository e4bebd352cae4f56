"""Trajectory plots of evaluated episodes, one figure comparing policies."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_trajectories(
    trajectories: dict[str, dict[str, np.ndarray]], path: str | Path, title: str = ""
) -> Path:
    """Save trolley position, swing angle and swing amplitude against time for one episode of
    each policy.

    Parameters
    ----------
    trajectories : dict
        Policy name to one trajectory of :class:`crane_gym.evaluation.Evaluation`.
    path : str or Path
        Image file to write (any format matplotlib knows, e.g. ``.png``).
    title : str
        Figure title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for name, traj in trajectories.items():
        t = traj["time"]
        axes[0].plot(t, traj["trolley_x"], label=name)
        angle = traj["theta"] if "theta" in traj else traj["alpha"]
        axes[1].plot(t, np.degrees(angle), label=name)
        axes[2].plot(t, np.degrees(traj["swing_amplitude"]), label=name)
    if trajectories:
        target = next(iter(trajectories.values()))["target_x"][0]
        axes[0].axhline(target, color="k", lw=0.8, ls="--", label="target")
    axes[2].axhline(0.5, color="r", lw=0.8, ls=":", label="settled tolerance")
    axes[0].set_ylabel("trolley x [m]")
    axes[1].set_ylabel("rope angle [deg]")
    axes[2].set_ylabel("swing amplitude [deg]")
    axes[2].set_xlabel("time [s]")
    axes[2].set_yscale("symlog", linthresh=0.1)
    axes[2].set_ylim(bottom=0.0)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="lower right", fontsize=8)
    axes[2].legend(loc="upper right", fontsize=8)
    fig.suptitle(title)
    return save_figure(fig, path)


def save_figure(fig, path: str | Path, dpi: int = 100) -> Path:
    """Lay out ``fig``, write it to ``path`` (its folder made where missing), close it."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
