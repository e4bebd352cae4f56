"""Sensitivity curves of the classical controllers, as input-shaping papers draw them:
success and residual swing against the error of the model a controller is designed on, and
against the wind.

Three sweeps on the 1D crane, each controller designed on the nominal parameters
(``baselines.make(name, env, nominal=...)``, a fixed design) while the crane it drives
differs:

- **rope length error** (acceleration drive): the true rope ``l0 (1 + e)`` for
  ``e`` in -40 % ... +40 %: the swing frequency the shapers and planners cancel is off;
- **payload mass error** (force drive, where the mass changes the motion): the true mass
  ``m0 (1 + e)``;
- **wind speed** (acceleration drive): a steady wind of 0 ... 10 m/s on the payload
  (:class:`crane_gym.conditions.Wind` with the robust set's drag area), which no design
  knows of.

Each point is the mean over :data:`DISTANCES`, one episode each.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import crane_gym
from crane_gym.conditions.robust import WIND
from crane_gym.render.plots import save_figure

#: Model errors of the sweeps (relative).
ERRORS = (-0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4)
#: Steady wind speeds of the wind sweep [m/s].
WIND_SPEEDS = (0.0, 2.0, 4.0, 6.0, 8.0, 10.0)
#: Transfer distances of every point [m].
DISTANCES = (1.0, 1.8, 2.5)
ENV_ID = "CraneGym/Crane1D-v0"
#: The controllers of the curves (those that cover the 1D crane on both drives).
CONTROLLERS = ("zv", "zvd", "ei", "time_optimal", "lqr", "lqr_digital_redesign")


@dataclass(frozen=True)
class Sweep:
    """One sweep: what varies, on which drive, and how it enters the env."""

    name: str
    label: str
    actuator: str
    values: tuple[float, ...]

    def env_kwargs(self, value: float, nominal: Any) -> tuple[dict[str, Any], dict[str, Any]]:
        """The env's arguments and the controller's fixed design for one value."""
        if self.name == "rope_length":
            return {"params": {"rope_length": nominal.rope_length * (1 + value)}}, {
                "rope_length": nominal.rope_length
            }
        if self.name == "payload_mass":
            return {"params": {"payload_mass": nominal.payload_mass * (1 + value)}}, {
                "payload_mass": nominal.payload_mass
            }
        return {"conditions": {"wind": {**WIND, "speed": value, "gust": 0.0}}}, {}


SWEEPS = (
    Sweep("rope_length", "rope length error [%]", "acceleration", ERRORS),
    Sweep("payload_mass", "payload mass error [%] (force drive)", "force", ERRORS),
    Sweep("wind", "steady wind speed [m/s]", "acceleration", WIND_SPEEDS),
)


def run_sweeps(progress: bool = True) -> dict[str, Any]:
    """Every sweep's points: ``{sweep: {"values": [...], "controllers": {name: {"success":
    [...], "residual_swing": [...]}}}}``."""
    import baselines

    nominal = gym.make(ENV_ID).unwrapped.nominal_params
    total = sum(len(s.values) for s in SWEEPS) * len(CONTROLLERS) * len(DISTANCES)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=total, desc="sensitivity", unit="ep")
    out: dict[str, Any] = {}
    for sweep in SWEEPS:
        curves: dict[str, dict[str, list[float]]] = {}
        for name in CONTROLLERS:
            success, swing = [], []
            for value in sweep.values:
                kwargs, design = sweep.env_kwargs(value, nominal)
                env = gym.make(ENV_ID, actuator=sweep.actuator, **kwargs)
                policy = baselines.make(name, env, **({"nominal": design} if design else {}))
                options = [{"distance": d} for d in DISTANCES]
                result = crane_gym.evaluate(policy, env, n_episodes=len(DISTANCES), seed=0, options=options)
                success.append(float(np.mean([ep["success"] for ep in result.episodes])))
                swing.append(float(np.mean([ep["residual_swing"] for ep in result.episodes])))
                env.close()
                if bar is not None:
                    bar.update(len(DISTANCES))
            curves[name] = {"success": success, "residual_swing": swing}
        out[sweep.name] = {"label": sweep.label, "values": list(sweep.values), "controllers": curves}
    if bar is not None:
        bar.close()
    return out


def _axis_values(sweep: dict[str, Any]) -> np.ndarray:
    values = np.array(sweep["values"])
    return values * 100 if "%" in sweep["label"] else values


def plot(results: dict[str, Any], path: Path) -> Path:
    """Success (top) and residual swing (bottom, log scale) against each sweep's value, one
    curve per controller."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(results), figsize=(5 * len(results), 7), sharey="row", squeeze=False)
    for col, sweep in enumerate(results.values()):
        x = _axis_values(sweep)
        for name, curve in sweep["controllers"].items():
            axes[0, col].plot(x, np.array(curve["success"]) * 100, marker="o", ms=3, label=name)
            axes[1, col].plot(x, np.maximum(curve["residual_swing"], 1e-3), marker="o", ms=3, label=name)
        axes[1, col].axhline(0.5, color="r", lw=0.8, ls=":")
        axes[1, col].set_yscale("log")
        axes[1, col].set_xlabel(sweep["label"])
        for row in (0, 1):
            axes[row, col].grid(True, alpha=0.3)
    axes[0, 0].set_ylabel("settled [%]")
    axes[1, 0].set_ylabel("residual swing [deg] (dotted: tolerance)")
    axes[0, -1].legend(fontsize=8)
    fig.suptitle("Sensitivity of the classical controllers (Crane1D, designed on the nominal crane)")
    return save_figure(fig, path)


def table(results: dict[str, Any]) -> str:
    """Markdown: per sweep, each controller's residual swing [deg] at every value, ``*``
    where some transfer did not settle."""
    parts = []
    for sweep in results.values():
        x = _axis_values(sweep)
        head = ["controller", *[f"{v:+.0f}" if "%" in sweep["label"] else f"{v:g}" for v in x]]
        lines = [f"Residual swing [deg] against {sweep['label']}:", ""]
        lines += ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
        for name, curve in sweep["controllers"].items():
            cells = [
                f"{s:.2f}" + ("" if ok == 1.0 else "*")
                for s, ok in zip(curve["residual_swing"], curve["success"])
            ]
            lines.append("| " + " | ".join([name, *cells]) + " |")
        parts.append("\n".join(lines))
    return "\n\n".join(parts)
