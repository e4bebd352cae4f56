"""Paper 002's reproduction: the 5 s / 10 s / 5 s transfer on both axes of the torque-driven
gantry crane, open loop and under partial state feedback (cases A and B, Fig. 3)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from crane_gym.models import gantry, rk4
from crane_gym.reproduce.report import Report, Row

ENV_ID = "CraneGym/Crane2D-v0"
#: The paper's move: 0.525 m/s on both axes, 5 s up, 10 s cruise, 5 s down.
SPEED, ACCEL_TIME, CRUISE_TIME = 0.525, 5.0, 10.0
TARGET = (SPEED * (ACCEL_TIME + CRUISE_TIME),) * 2
DT, DURATION = 0.1, 40.0
TASK = {"distance_range": (1.0, 10.0), "max_distance": 12.0, "time_limit": DURATION}
#: The paper prints neither its poles nor its torque ratios; cases A and B are two of its
#: designs, A with the larger swing (and, it says, the larger psi and travel). Ours: the
#: open-loop frequencies kept, damping ratio 0.2 (A) and 0.5 (B) while accelerating.
CASES = {"A": {"zeta_accel": 0.2}, "B": {"zeta_accel": 0.5}}
PAPER_THETA_MAX = {"A": 14.1, "B": 11.1}


def simulate(feedback: bool = True, substeps: int | None = None, **options: Any) -> dict[str, np.ndarray]:
    """The paper's move on ``Crane2D`` (``paper002``, torques) with ``partial_state_feedback``
    (``feedback=False``: the feedforward torques alone). Returns time series: ``time`` [s],
    ``theta``, ``psi`` [rad] (paper's spherical angles), ``x``, ``y`` [m], ``torque`` [N m]."""
    from baselines import make

    env = gym.make(ENV_ID, preset="paper002", dt=DT, substeps=substeps, task=TASK)
    policy = make("partial_state_feedback", env, feedback=feedback, **options)
    obs, _ = env.reset(seed=0, options={"target": TARGET})
    rows = []
    for k in range(int(round(DURATION / DT))):
        action, _ = policy.predict(obs, episode_start=np.array([k == 0]))
        obs, _, terminated, truncated, _ = env.step(action)
        d = env.unwrapped.state_dict()
        rows.append(
            (d["time"], d["theta"], d["psi"], d["trolley_x"], d["trolley_y"], *policy.log[-1]["torque"])
        )
        if terminated or truncated:
            break
    a = np.array(rows)
    return {"time": a[:, 0], "theta": a[:, 1], "psi": a[:, 2], "x": a[:, 3], "y": a[:, 4], "torque": a[:, 5:]}


def simulate_paper_model(step: float = DT) -> dict[str, np.ndarray]:
    """The same open-loop torques on the paper's own spherical-angle equations
    (:func:`crane_gym.models.gantry.paper_spherical_derivative`, payload yawing with ``psi``),
    RK4 at the paper's 0.1 s, from rest with ``theta = psi = 0``."""
    p = gantry.PAPER002
    a = SPEED / ACCEL_TIME
    ff = np.array([p.mass_x * a * p.drum_radius_x, p.mass_y * a * p.drum_radius_y])
    z = np.zeros(9)
    out = []
    for k in range(int(round(DURATION / step))):
        t = k * step
        sign = 1.0 if t < ACCEL_TIME else (0.0 if t < ACCEL_TIME + CRUISE_TIME else -1.0)
        sign = 0.0 if t >= 2 * ACCEL_TIME + CRUISE_TIME else sign
        torque = sign * ff
        f = lambda y, tq=torque: gantry.paper_spherical_derivative(y[0], *tq, p)[None]  # noqa: E731
        z = rk4(f, z[None], step, 1)[0]
        out.append((t + step, z[4], z[6]))
    o = np.array(out)
    return {"time": o[:, 0], "theta": np.abs(o[:, 1]), "psi": o[:, 2]}


def _plot(runs: dict[str, dict[str, np.ndarray]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    for name, r in runs.items():
        t = r["time"]
        axes[0, 0].plot(t, np.degrees(r["theta"]), label=name)
        axes[0, 1].plot(t, np.degrees(np.unwrap(r["psi"])), label=name)
        axes[1, 0].plot(t, r["x"], label=name)
        axes[1, 1].plot(t, r["y"], label=name)
    for ax, title in zip(axes.flat, ("(a) theta [deg]", "(b) psi [deg]", "(c) x [m]", "(d) y [m]")):
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend()
    fig.suptitle("Paper 002 Fig. 3: gantry crane under partial state feedback (ours)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run(out_dir: str | Path, progress: bool = True) -> Report:
    """Simulate paper 002's transfer open loop and under the two feedback cases; write the
    Fig. 3 counterpart to ``out_dir``; return the comparison."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    log = print if progress else (lambda *a, **k: None)
    log("paper002: open-loop transfer")
    open_loop = simulate(feedback=False)
    open_loop_rk01 = simulate(feedback=False, substeps=1)
    paper_model = simulate_paper_model()
    runs = {}
    for name, opts in CASES.items():
        log(f"paper002: partial state feedback, case {name}")
        runs[f"case {name}"] = simulate(**opts)
    figure = _plot({"open loop": open_loop, **runs}, out / "paper002_fig3.png")
    deg = np.degrees
    rows = [
        Row(
            "open-loop 5/10/5 s transfer, max swing theta",
            "not printed",
            float(deg(open_loop["theta"].max())),
            "deg",
            "feedforward torques M a r alone; ours with RK4 sub-steps",
        ),
        Row(
            "open loop, one RK4 step per 0.1 s (the paper's step)",
            "not printed",
            float(deg(open_loop_rk01["theta"].max())),
            "deg",
            "the step size does not matter here",
        ),
        Row(
            "open loop on the paper's own spherical equations (payload yaws with psi)",
            "not printed",
            float(deg(paper_model["theta"].max())),
            "deg",
            "its payload starts at psi = 0 and its yaw inertia I_a resists turning the swing plane",
        ),
        Row(
            "open loop, residual swing after the move (t = 20-40 s), max",
            "not printed",
            float(deg(open_loop["theta"][open_loop["time"] > 20.0].max())),
            "deg",
            "no damping in the model",
        ),
    ]
    for name in CASES:
        r = runs[f"case {name}"]
        rows.append(
            Row(
                f"case {name}: partial state feedback, theta_max",
                f"{PAPER_THETA_MAX[name]}",
                float(deg(r["theta"].max())),
                "deg",
                "poles and q not printed in the paper; ours: "
                + ", ".join(f"{k}={v}" for k, v in CASES[name].items()),
            )
        )
        rows.append(
            Row(
                f"case {name}: theta at 40 s",
                "converges",
                float(deg(r["theta"][-1])),
                "deg",
                "",
            )
        )
    text = """
Paper 002 prints no open-loop result; its controlled transfers swing to 14.1 deg (A) and
11.1 deg (B), about seven times the 2 deg the open-loop move gives on its own parameters
(ours, and about the same on the paper's own equations). Feedback that damps the swing
cannot make it seven times larger, so the printed maxima come from the paper's particular
designs, none of whose numbers it prints (desired poles, torque ratios q and how q was
re-chosen every 0.1 s). Two things in the paper point to where the large swing came from:
its feedback acts on the spherical azimuth error psi - psi_e with psi_e = 45 deg while psi
is undefined at the start (theta = 0), and it reports the girder moving backwards (y
decreasing) although the move is forwards on both axes -- feedback torques far above the
feedforward's. Ours feeds back the singularity-free swing angles about the operating point
(the same closed-loop poles in the linear model), keeps the open-loop frequencies and adds
damping (A: 0.2, B: 0.5): theta_max falls below the open-loop value, A above B as in the
paper, and the swing converges at constant speed, as the paper says. The carts end past
the target: positions are not fed back, as in the paper.

The model: the paper's spin-free payload in spherical angles yaws with psi (its eq. 4),
which is singular at the vertical; ours is spin-free in the env's Cardan swing frame
(phi' = -alpha' sin(beta)). With I_a = p = 0 the two are the same model (tested to 1e-4
rad over 30 s); with the paper's I_a the paper's payload resists any turn of its swing
plane at small theta (its psi inertia m_t sin^2 theta + m_a cos^2 theta is mostly m_a).
Drum radii 0.25 m and torque limits of 750 N m and 1,500 N m are assumed (not printed).
"""
    return Report("paper002", "Partial state feedback of a two-axis gantry crane", rows, [figure], text)
