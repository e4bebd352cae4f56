"""Paper 002's reproduction: the 5 s / 10 s / 5 s transfer on both axes of the torque-driven
gantry crane, open loop and under partial state feedback (cases A and B, Fig. 3)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from crane_gym.models import gantry, rk4
from crane_lab.reproduce.report import Report, Row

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


def simulate_paper_scheme(zeta_accel: float, zeta_cruise: float = 0.7) -> dict[str, np.ndarray]:
    """The paper's controller on the paper's own model: feedback of the spherical
    ``[theta - theta_e, theta', psi - psi_e, psi']`` (``x_m`` of Fig. 2) through a torque
    ratio while accelerating and decelerating, ``k_c`` on ``theta`` through the trolley
    torque at constant speed (eq. 15), on :func:`crane_gym.models.gantry.paper_spherical_derivative`
    with RK4 at 0.1 s from ``theta = psi = 0``. ``A_a``, ``B_a`` by central differences of
    the paper's equations about ``theta_e = -a_t/g``, ``psi_e = atan2(y'', x'')`` (eq. 12);
    poles and ``q`` chosen as in :class:`baselines.partial_state_feedback.PartialStateFeedback`;
    torques clipped at the assumed limits."""
    from baselines.partial_state_feedback import bass_gura, damped_poles

    p = gantry.PAPER002
    a = SPEED / ACCEL_TIME
    ff = np.array([p.mass_x * a * p.drum_radius_x, p.mass_y * a * p.drum_radius_y])
    t_max = np.array([p.max_torque_x, p.max_torque_y])
    swing = [4, 5, 6, 7]

    def f(z: np.ndarray, torque: np.ndarray) -> np.ndarray:
        return gantry.paper_spherical_derivative(z, torque[0], torque[1], p)

    designs = {}
    for sign in (1.0, -1.0):
        ax = ay = sign * a
        psi_e = math.atan2(ay, ax)
        theta_e = math.atan(-(ax * math.cos(psi_e) + ay * math.sin(psi_e)) / p.gravity)
        z_e = np.zeros(9)
        z_e[4], z_e[6] = theta_e, psi_e
        t0, h = sign * ff, 1e-6
        A = np.column_stack([(f(z_e + h * e, t0) - f(z_e - h * e, t0)) / (2 * h) for e in np.eye(9)])
        B = np.column_stack(
            [(f(z_e, t0 + 100 * h * e) - f(z_e, t0 - 100 * h * e)) / (200 * h) for e in np.eye(2)]
        )
        A_a, B_a = A[np.ix_(swing, swing)], B[swing]
        poles = damped_poles(A_a, zeta_accel)
        best = None
        for chi in (np.arange(72) + 0.5) * np.pi / 72:
            q = t_max * np.array([math.cos(chi), math.sin(chi)])
            k = bass_gura(A_a, B_a @ q, poles)
            cost = np.linalg.norm(np.outer(q / t_max, k))
            if best is None or cost < best[0]:
                best = (cost, q, k)
        designs[sign] = (best[1], best[2], np.array([theta_e, 0.0, psi_e, 0.0]))
    # Eq. 15: theta through u1 = T1 r1/(l J1) alone.
    g_l, den = p.gravity / p.rope_length, p.m_t - p.d1
    A0 = np.array([[0.0, 1.0], [-g_l / den, 0.0]])
    b0 = np.array([0.0, -p.drum_radius_x / (p.rope_length * p.mass_x * p.drum_radius_x**2) / den])
    k_c = bass_gura(A0, b0, damped_poles(A0, zeta_cruise))
    z = np.zeros(9)
    out = []
    for k in range(int(round(DURATION / DT))):
        t = k * DT
        sign = 1.0 if t < ACCEL_TIME else (0.0 if t < ACCEL_TIME + CRUISE_TIME else -1.0)
        sign = 0.0 if t >= 2 * ACCEL_TIME + CRUISE_TIME else sign
        torque = sign * ff
        if sign:
            q, gain, x_m = designs[sign]
            torque = torque + q * (-gain @ (z[swing] - x_m))
        else:
            torque = torque - np.array([k_c @ z[4:6], 0.0])
        torque = np.clip(torque, -t_max, t_max)
        z = rk4(lambda y, tq=torque: f(y[0], tq)[None], z[None], DT, 1)[0]
        if not np.all(np.isfinite(z)):
            raise RuntimeError(f"the paper's scheme diverged at t = {t:.1f} s (zeta_accel = {zeta_accel})")
        out.append((t + DT, z[4], z[6], z[0], z[2]))
    o = np.array(out)
    return {"time": o[:, 0], "theta": np.abs(o[:, 1]), "psi": o[:, 2], "x": o[:, 3], "y": o[:, 4]}


#: Damping ratios of the paper's scheme on the paper's model shown in the report.
PAPER_SCHEME_ZETAS = (0.2, 0.5, 0.8)


def _plot(runs: dict[str, dict[str, np.ndarray]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    for name, r in runs.items():
        t = r["time"]
        axes[0, 0].plot(t, np.degrees(r["theta"]), label=name)
        # psi is undefined with the rope vertical: drawn only where theta > 0.05 deg.
        psi = np.where(r["theta"] > np.radians(0.05), np.degrees(np.unwrap(r["psi"])), np.nan)
        axes[0, 1].plot(t, psi, label=name)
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
    for zeta in PAPER_SCHEME_ZETAS:
        log(f"paper002: the paper's scheme on its own model, zeta {zeta}")
        r = simulate_paper_scheme(zeta)
        rows.append(
            Row(
                f"paper's scheme on the paper's model, zeta_accel={zeta}: theta_max",
                "14.1 (A), 11.1 (B)",
                float(deg(r["theta"].max())),
                "deg",
                f"girder ends at y = {r['y'][-1]:.2f} m, lowest {r['y'].min():.2f} m (plan: 7.875 m)",
            )
        )
    text = """
Paper 002 prints no open-loop result; its controlled transfers swing to 14.1 deg (A) and
11.1 deg (B), about seven times the 2 deg the open-loop move gives on its parameters (ours,
1.95 deg; 1.76 deg on the paper's own equations). The paper prints neither its poles nor
its torque ratios q nor how q was re-chosen every 0.1 s, and says of A and B only that A
swings more, with a larger psi and a longer travel: A and B are two designs we cannot
recover. Our controller feeds back the singularity-free swing angles about the operating
point (the same closed-loop poles in the linear model), keeps the open-loop frequencies and
adds damping (A: 0.2, B: 0.5). Its theta_max stays below the open-loop one, A above B as
in the paper, and the swing converges at constant speed, as the paper says. The carts end
past the target: positions are not fed back, as in the paper.

The paper's scheme on the paper's own model (its spherical equations, feedback of
psi - psi_e from psi = 0 at the start, k_c on theta alone at constant speed) shows where
its large swings come from: psi is undefined at the start (theta = 0) and set to 0 while
psi_e = 45 deg, and the paper's psi mode is slow (0.19 rad/s, held back by the payload's
yaw inertia m_a), so this 45 deg azimuth error dominates the feedback. The swing grows to
several times the open-loop one, by an amount that depends strongly on the design (3 to 36
deg over the table's damping ratios), and for some designs the girder travels backwards,
as the paper reports (y decreasing). Without torque limits most such designs diverge at the
paper's 0.1 s RK4 step.

The model: the paper's payload is spin-free in the spherical angles' frame, so it yaws with
psi (its eq. 4), which is singular at the vertical; ours is spin-free in the env's Cardan
swing frame (phi' = -alpha' sin(beta)). With I_a = p = 0 the two are the same model (tested
to 1e-4 rad over 30 s); with the paper's I_a the paper's payload resists any turn of its
swing plane at small theta (its psi inertia m_t sin^2 theta + m_a cos^2 theta is mostly
m_a). Drum radii 0.25 m and torque limits of 750 N m and 1,500 N m are assumed (not
printed).
"""
    return Report("paper002", "Partial state feedback of a two-axis gantry crane", rows, [figure], text)
