"""Reproduction of paper 003, "Input design to reduce residual vibration for a nonlinear
time-varying system" (Pang & Park).

What is compared
----------------
The paper reports no residual-vibration numbers, only curves (Figs. 10-11): the nominal
quintic input leaves a clear residual vibration, the controlled input (nominal plus the 3rd
improved additional input) reduces it markedly, and the 1st -> 2nd -> 3rd improved inputs
reduce it further. Ours, on ``CraneGym/PathPendulum-v0``'s rig (semicircle of radius
7.5 cm in 2 s, ``l = l0 + r_x + r_y``):

* the method as the paper describes it (:mod:`baselines.residual_vibration`: continuous
  polynomial input, linearization about the nominal response, the terminal error of each
  nonlinear run as the next boundary condition): the residual swing amplitude after the
  nominal input and after each of the first three improved inputs;
* the same design held over the env's 20 ms control period and played on the env;
* the variants: the string shortening with the travel (eq. 30), and re-linearizing about
  the latest response each iteration (Newton's method);
* the same method on ``CraneGym/HoistCrane-v0``: a 1.2 m trolley move in 9 s while the hoist
  lifts the payload from 2.2 m to 1.4 m below the trolley on a prescribed quintic, the
  trolley acceleration corrected.

Assumptions
-----------
The paper does not print the string's initial length ``l0`` (Fig. 8 plots length and
frequency without legible numbers); 0.5 m is assumed (swing period 1.42 s at the start,
below the 2 s move). The residual vibration is measured as the swing amplitude over both
axes (the angle from the vertical at which the swing energy would be all potential), which
stays constant once the head rests; the paper plots the rotations about the local x and y
axes, which here are ``-beta`` and ``alpha``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from scipy.integrate import solve_ivp

from baselines import residual_vibration as rv
from crane_gym.models import hoisting, path
from crane_lab.reproduce.report import Report, Row

TITLE = "Input design to reduce residual vibration for a nonlinear time-varying system"
MOVE_TIME = 2.0
ITERATIONS = 3
#: The HoistCrane case: distance [m], rope length at the start and the end [m], move time [s].
HOIST_CASE = (1.2, 2.2, 1.4, 9.0)
#: Free swing shown after the move [s].
AFTER = 6.0

_ITER_NAMES = ("nominal input", "1st improved input", "2nd improved input", "3rd improved input")
_PAPER = (
    "clear residual vibration (Fig. 10, dashed)",
    "reduced (Fig. 11)",
    "reduced further (Fig. 11)",
    "smallest; used as the control input (Figs. 10-11)",
)


def free_swing(plant: rv.TerminalPlant, terminal: np.ndarray, times: np.ndarray) -> np.ndarray:
    """States after the move, the head (trolley, hoist) at rest: rows per time."""
    sol = solve_ivp(
        lambda t, z: plant.derivative(plant.move_time + 1.0, z, 0.0), (0.0, times[-1]), terminal,
        method="DOP853", rtol=1e-10, atol=1e-12, t_eval=times,
    )  # fmt: skip
    return sol.y.T


def path_designs(params: path.PathPendulumParams) -> dict[str, rv.Design]:
    """The paper's design, its Newton variant, and the design held at the env's period."""
    plant = rv.path_plant(params, MOVE_TIME)
    return {
        "paper": rv.design(plant, ITERATIONS),
        "newton": rv.design(plant, ITERATIONS, relinearize=True),
        "held": rv.design(plant, ITERATIONS, hold=0.02),
    }


def hoist_case() -> tuple[rv.Design, list[float]]:
    """The method on HoistCrane: the design (held at the env's period) and the residual
    amplitude [rad] the env leaves after each iteration's input."""
    distance, l0, lf, tf = HOIST_CASE
    env = gym.make("CraneGym/HoistCrane-v0", task={"time_limit": tf + 1.0})
    base = env.unwrapped
    p = base.params
    plant = rv.hoist_plant(p, distance, l0, lf, tf)
    d = rv.design(plant, ITERATIONS, hold=base.dt)
    sched = rv.InputSchedule(plant, base.dt)
    hoist = sched.means(plant.prescribed)
    played = []
    for i in range(ITERATIONS + 1):
        env.reset(seed=0, options={"distance": distance, "initial_length": l0, "target_length": lf})
        actions = np.column_stack((d.held_inputs(i) / p.max_accel, hoist / p.hoist_max_accel))
        for a in actions:
            env.step(a.astype(np.float32))
        played.append(float(hoisting.swing_amplitude(base.core.state[0], p)))
    return d, played


def run(out_dir: str | Path, progress: bool = True) -> Report:
    """Simulate paper 003's experiment, write Figs. 10-11 into ``out_dir`` and compare.

    Parameters
    ----------
    out_dir : str or Path
        Folder for the figures (created if missing).
    progress : bool
        Show a progress bar over the cases.

    Returns
    -------
    Report
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    steps: Any = ["rig", "shortening", "env", "hoist"]
    if progress:
        from tqdm.auto import tqdm

        steps = tqdm(steps, desc="paper003", unit="case")
    report = Report("paper003", TITLE)
    rig = path.PathPendulumParams()
    results: dict[str, Any] = {}
    for step in steps:
        if step == "rig":
            results["rig"] = path_designs(rig)
        elif step == "shortening":
            results["shortening"] = rv.design(
                rv.path_plant(rig.replace(length_sign=-1), MOVE_TIME), ITERATIONS
            )
        elif step == "env":
            results["env"] = _play_held(results["rig"]["held"], rig)
        else:
            results["hoist"] = hoist_case()
    paper, newton = results["rig"]["paper"], results["rig"]["newton"]
    for i, name in enumerate(_ITER_NAMES):
        report.rows.append(
            Row(
                f"semicircle rig, {name}: residual swing amplitude",
                _PAPER[i],
                math.degrees(paper.residuals[i]),
                "deg",
                "paper's method (linearization about the nominal response kept)",
            )
        )
    for i, name in enumerate(_ITER_NAMES):
        report.rows.append(
            Row(
                f"semicircle rig on the env (20 ms hold), {name}",
                _PAPER[i],
                math.degrees(results["env"][i]),
                "deg",
                "the design held over the env's control period, played on CraneGym/PathPendulum-v0",
            )
        )
    for i, name in enumerate(_ITER_NAMES[1:], start=1):
        report.rows.append(
            Row(
                f"re-linearized each iteration (semicircle rig), {name}",
                "(not in the paper)",
                math.degrees(newton.residuals[i]),
                "deg",
                "Newton's method: linearized about the latest response",
            )
        )
    short = results["shortening"]
    for i, name in enumerate(_ITER_NAMES):
        report.rows.append(
            Row(
                f"string shortening with the travel (eq. 30), {name}",
                "(not shown: the paper's rig lengthens, then shortens)",
                math.degrees(short.residuals[i]),
                "deg",
                "",
            )
        )
    hoist, played = results["hoist"]
    for i, name in enumerate(_ITER_NAMES):
        report.rows.append(
            Row(
                f"HoistCrane 1.2 m in 9 s, lift 2.2 -> 1.4 m, {name}",
                "(not in the paper)",
                math.degrees(played[i]),
                "deg",
                f"played on CraneGym/HoistCrane-v0; design model {math.degrees(hoist.residuals[i]):.3g} deg"
                + ("; the env's integration floor" if i >= 2 else ""),
            )
        )
    report.figures += _plots(out, paper, rig)
    held = results["rig"]["held"]
    gap = max(abs(a - b) for a, b in zip(held.residuals, results["env"]))
    peak = max(float(np.max(np.abs(held.held_inputs(i)))) for i in range(1, ITERATIONS + 1)) * rig.radius
    report.text = _text(paper, newton, short, results["env"], hoist, played, math.degrees(gap), peak)
    return report


def _play_held(d: rv.Design, params: path.PathPendulumParams) -> list[float]:
    """Residual amplitude [rad] the env leaves after each iteration's held input."""
    env = gym.make("CraneGym/PathPendulum-v0", params={"length_sign": params.length_sign})
    base = env.unwrapped
    out = []
    for i in range(ITERATIONS + 1):
        env.reset(seed=0, options={"move_time": MOVE_TIME})
        for w in d.held_inputs(i):
            env.step(np.array([w * params.radius / params.max_accel], dtype=np.float32))
        out.append(float(base.core.swing_amplitude()[0]))
    return out


def _plots(out: Path, d: rv.Design, params: path.PathPendulumParams) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plant = d.plant
    t_move = np.linspace(0.0, MOVE_TIME, 201)
    t_after = np.linspace(0.0, AFTER, 601)

    def history(i: int) -> tuple[np.ndarray, np.ndarray]:
        resp = d.pick(i).response
        during = np.array([resp(t) for t in t_move])
        after = free_swing(plant, resp.final, t_after)
        return np.concatenate((t_move, MOVE_TIME + t_after[1:])), np.vstack((during, after[1:]))

    runs = {i: history(i) for i in range(ITERATIONS + 1)}
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for ax, (label, col, sign) in zip(
        axes,
        (
            ("(a) rotation about local x axis", path.BETA, -1.0),
            ("(b) rotation about local y axis", path.ALPHA, 1.0),
        ),
    ):
        for i, style, name in ((0, "--", "nominal"), (ITERATIONS, "-", "control (3rd improved)")):
            t, z = runs[i]
            ax.plot(t, np.degrees(sign * z[:, col]), style, label=f"simulation ({name})")
        ax.axvline(MOVE_TIME, color="k", lw=0.6, ls=":")
        ax.set_ylabel("angle [deg]")
        ax.set_title(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(
        f"Fig. 10: response of the pendulum (semicircle R = {params.radius * 100:g} cm in {MOVE_TIME:g} s, "
        f"l0 = {params.base_length:g} m)"
    )
    fig.tight_layout()
    f10 = out / "paper003_fig10_response.png"
    fig.savefig(f10, dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for ax, (axis, col, sign) in zip(axes, (("x", path.BETA, -1.0), ("y", path.ALPHA, 1.0))):
        for i, style in zip(range(1, ITERATIONS + 1), ("-", "--", "-.")):
            t, z = runs[i]
            after = t >= MOVE_TIME
            ax.plot(t[after], np.degrees(sign * z[after, col]), style, label=f"{_ITER_NAMES[i]}")
        ax.set_ylabel(f"about local {axis} [deg]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[0].set_title("Fig. 11: effect of the improved additional input (simulation, residual rotation)")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    f11 = out / "paper003_fig11_iterations.png"
    fig.savefig(f11, dpi=110)
    plt.close(fig)

    # Figs. 8-9: string length and swing frequency along the move; head accelerations.
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True)
    for i, style, name in ((0, "--", "nominal"), (ITERATIONS, "-", "control (3rd improved)")):
        resp = d.pick(i).response
        z = np.array([resp(t) for t in t_move])
        w = np.array([d.input(t, i) for t in t_move])
        l, _, _ = path.string_length(z[:, path.ZETA], z[:, path.ZETA_DOT], 0.0, params)
        _, _, acc = path.head_kinematics(z[:, path.ZETA], z[:, path.ZETA_DOT], w, params.radius)
        if i == 0:
            axes[0].plot(t_move, l, "k-", label="string length [m]")
            axes[0].plot(t_move, np.sqrt(params.gravity / l) / (2 * np.pi), "k:", label="frequency [Hz]")
        axes[1].plot(t_move, acc[:, 0], style, label=name)
        axes[2].plot(t_move, acc[:, 1], style, label=name)
    axes[0].set_title("Fig. 8: string length and small-angle swing frequency (nominal move)")
    axes[1].set_title("Fig. 9 (a): head acceleration in x [m/s^2]")
    axes[2].set_title("Fig. 9 (b): head acceleration in y [m/s^2]")
    axes[-1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    f9 = out / "paper003_fig08_09_length_and_input.png"
    fig.savefig(f9, dpi=110)
    plt.close(fig)
    return [f9, f10, f11]


def _text(paper, newton, short, env, hoist, played, gap_deg: float, peak_accel: float) -> str:
    r = np.degrees(paper.residuals)
    factors = ", ".join(f"{a / b:.1f}" for a, b in zip(r[1:-1], r[2:]))
    s = np.degrees(short.residuals)
    return f"""
**Qualitative results reproduced.** The nominal quintic move along the semicircle leaves a
residual swing of {r[0]:.2f} deg on the assumed 0.5 m string; the 1st, 2nd and 3rd improved
inputs leave {r[1]:.2f}, {r[2]:.2f} and {r[3]:.2f} deg: each iteration reduces the residual
vibration, as Fig. 11 shows, and the 3rd-iteration input reduces it by a factor of
{r[0] / r[3]:.0f} (Fig. 10). The head still ends at rest at the path's end (the path angle is
linear in its input, so eq. 64 holds exactly). The paper prints no numbers, so only the
trend is compared.

**Why it converges slowly.** The nominal response is not small here ({r[0]:.0f} deg), so the
linearization about it (eq. 14) predicts the correction's effect only roughly, and keeping
that linearization through the iterations (the paper's Fig. 2 as we read it) is a chord
iteration: it converges linearly (factors {factors} per iteration after the first). Re-linearizing about
the latest response (Newton's method) gives {np.degrees(newton.residuals[1]):.2f},
{np.degrees(newton.residuals[2]):.3f} and {np.degrees(newton.residuals[3]):.2g} deg. With the
string shortening along the travel (eq. 30) the iterations give {s[0]:.2f} -> {s[1]:.2f} ->
{s[2]:.2f} -> {s[3]:.2f} deg. Convergence is not guaranteed (the paper says so): with much
longer strings (period >= the move time) the polynomial input grows far beyond the drive
and the iteration stalls.

**On the env.** The design held over the env's 20 ms period and played on
CraneGym/PathPendulum-v0 leaves {", ".join(f"{math.degrees(v):.3f}" for v in env)} deg
(nominal, 1st-3rd), within {gap_deg:.1g} deg of the design's own nonlinear simulation. The
improved inputs need head accelerations up to {peak_accel:.2f} m/s^2 (the nominal: 0.34
m/s^2); the env's drive limit is set to 5 m/s^2 for this reason. Eq. 59's six coefficients
are all spent on the six terminal conditions, so the improved path acceleration does not
vanish at the start and the end: the head's acceleration steps there (Fig. 9), which a real
drive would round off.

**On HoistCrane.** A 1.2 m trolley move in 9 s while the hoist lifts the payload from 2.2 m
to 1.4 m (prescribed quintic), the trolley acceleration corrected by a cubic (four terminal
conditions): the env is left with {", ".join(f"{math.degrees(v):.2g}" for v in played)} deg.
The design model reaches {math.degrees(hoist.residuals[2]):.1g} and
{math.degrees(hoist.residuals[3]):.1g} deg after the 2nd and 3rd iterations; on the env
those sit at its integration floor (about 2e-5 deg). The swing is small here, so the
linearization is accurate and one iteration does most of the work.
"""
