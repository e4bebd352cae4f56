"""Reproduction of paper 001, "Control of crane systems by a digital redesign method".

What is compared
----------------
* The design numbers of section 5: the continuous LQR gain ``F``, its closed-loop poles and
  the redesigned gains ``Fbar`` at T = 3, 5, 7, 10 ms (:mod:`baselines.lqr_redesign` explains
  which rounded model constants and which sign reproduce them).
* Table 1 and Figs. 2-5, in simulation on ``CraneGym/Crane1D-v0`` with ``preset="paper001"``
  (force drive) at each sampling time, for the optimal discrete regulator and the digital
  redesign, both with the discretized minimal-order observer:

  - **step reference**: the cart starts at rest, the reference is 1.5 V; settling time (2 %
    band of the step) and the largest swing of the start ("initial oscillator");
  - **push disturbance**: the cart at rest on the reference, the pendulum released from the
    angle Table 1 gives for that run ("Disturbance (angle)"); the recovery time is the last
    time the cart is off the reference by more than the 2 % band or the swing amplitude is
    above 2 % of the push ("response speed about disturbance");
  - **reference changes** 1.5 -> 0.5 -> 2.0 -> 1.5 -> 1.0 V every 8 s; the position error at
    the end of each segment (the paper: no steady-state error).

Assumptions
-----------
The paper measures the cart position as a potentiometer voltage and does not give the
volts-to-metres factor; :data:`METRES_PER_VOLT` = 0.4 m/V is chosen so that the linear loop's
initial swing for the 1.5 V step (11.9 deg per metre, i.e. 7.1 deg) lies in the middle of
Table 1's 3.6-10.8 deg. The rig's ``M``, ``m``, ``D`` and force limit are the preset's
assumed values; the design model (eq. 34) does not depend on them. The plant and the design
use ``g = 0.3 * 32.67`` m/s^2, the ``g / l`` that reproduces the printed ``F``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.lqr_redesign import (
    PAPER_Q,
    PAPER_R,
    LQRDigitalRedesign,
    bilinear_redesign,
    continuous_lqr,
    paper_model,
)
from crane_gym.evaluation import evaluate
from crane_gym.models import make_params
from crane_lab.reproduce.report import Report, Row

TITLE = "Control of crane systems by a digital redesign method (LQR, bilinear redesign, observer)"
SAMPLE_TIMES = (0.003, 0.005, 0.007, 0.010)
#: Table 1's two columns: the paper's name -> the ``design`` option.
DESIGNS = {"optimal regulator": "discrete", "digital redesign": "redesign"}
#: The model constants: ``g / l = 32.67`` with ``1 / l = 1 / 0.3`` gives the printed F; with
#: ``1 / l = 3.333`` it gives the printed poles and Fbar.
MODEL_F = {"rope_length": 0.3, "gravity": 0.3 * 32.67}
MODEL_ROUNDED = {"rope_length": 1.0 / 3.333, "gravity": 32.67 / 3.333}
PAPER_F = (7.07106781, 20.1807096, 6.57734314, 1.68483177)
PAPER_POLES = ((-1.14638441, 1.23337767), (-4.94994146, 7.54752452))
PAPER_FBAR = {
    0.003: (7.20402454, 20.43701, 6.711577828, 1.7428542),
    0.005: (7.29686008, 20.6787145, 6.80536472, 1.79039149),
    0.007: (7.39324599, 20.8902286, 6.90265160, 1.83477733),
    0.010: (7.54480, 21.22170, 7.055, 1.9038),
}
#: Table 1 (experiment): (settling time s, push angle deg, recovery s, initial swing deg).
TABLE1 = {
    ("optimal regulator", 0.003): (3.11, 46.8, 2.78, 3.6),
    ("optimal regulator", 0.005): (6.3, 43.2, 2.9, 7.2),
    ("optimal regulator", 0.007): (6.84, 43.2, 3.24, 8.6),
    ("optimal regulator", 0.010): (11.66, 57.6, 3.34, 10.8),
    ("digital redesign", 0.003): (2.8, 36.0, 2.7, 10.0),
    ("digital redesign", 0.005): (5.3, 70.0, 3.29, 8.6),
    ("digital redesign", 0.007): (5.4, 61.0, 3.36, 7.9),
    ("digital redesign", 0.010): (12.88, 50.4, 4.4, 3.6),
}
METRES_PER_VOLT = 0.4
STEP_VOLTS = 1.5
REFERENCE_VOLTS = (1.5, 0.5, 2.0, 1.5, 1.0)
SEGMENT_S = 8.0
BAND = 0.02


def _env(sample_time: float, duration: float) -> gym.Env:
    # position_tolerance 1e-9: the episode never counts as settled and runs its full length;
    # the swing limit lifted to 89 deg: the paper's push releases the pendulum from 57.6 deg.
    task = {"time_limit": duration, "position_tolerance": 1e-9, "swing_limit": math.radians(89.0)}
    return gym.make("CraneGym/Crane1D-v0", preset="paper001", params=MODEL_F, dt=sample_time, task=task)


def _rollout(
    sample_time: float,
    design: str,
    duration: float,
    options: dict[str, float],
    reference: Callable[[float], float] | None = None,
) -> dict[str, np.ndarray]:
    env = _env(sample_time, duration)
    policy = LQRDigitalRedesign(env, sample_time=sample_time, design=design, reference=reference)
    traj = evaluate(policy, env, n_episodes=1, options=options).trajectories[0]
    env.close()
    return traj


def last_exit_time(t: np.ndarray, outside: np.ndarray) -> float:
    """First time after which ``outside`` stays false (``t[0]`` if it never holds, ``nan``
    if it holds at the end)."""
    idx = np.flatnonzero(outside)
    if idx.size == 0:
        return float(t[0])
    if idx[-1] + 1 >= len(t):
        return math.nan
    return float(t[idx[-1] + 1])


def step_experiment(sample_time: float, design: str) -> tuple[dict[str, np.ndarray], float, float]:
    """The 1.5 V step: trajectory, 2 % settling time [s] and largest swing [deg]."""
    step = STEP_VOLTS * METRES_PER_VOLT
    traj = _rollout(sample_time, design, SEGMENT_S, {"distance": step})
    error = traj["trolley_x"] - traj["target_x"]
    settling = last_exit_time(traj["time"], np.abs(error) > BAND * step)
    return traj, settling, math.degrees(float(np.max(np.abs(traj["theta"]))))


def push_experiment(sample_time: float, design: str, angle_deg: float) -> tuple[dict[str, np.ndarray], float]:
    """The push: the pendulum released from ``angle_deg`` with the cart at rest on the
    reference; trajectory and recovery time [s]."""
    traj = _rollout(
        sample_time, design, SEGMENT_S, {"distance": 0.0, "initial_swing": math.radians(angle_deg)}
    )
    band = BAND * STEP_VOLTS * METRES_PER_VOLT
    outside = (np.abs(traj["trolley_x"] - traj["target_x"]) > band) | (
        traj["swing_amplitude"] > BAND * math.radians(angle_deg)
    )
    return traj, last_exit_time(traj["time"], outside)


def reference_volts(t: float) -> float:
    """The reference-change schedule [V] at time ``t`` [s]."""
    k = min(int(t // SEGMENT_S), len(REFERENCE_VOLTS) - 1)
    return REFERENCE_VOLTS[k]


def reference_experiment(
    sample_time: float, design: str
) -> tuple[dict[str, np.ndarray], list[float], list[float]]:
    """The reference changes: trajectory, settling time of each change [s] and the position
    error at the end of each segment [m]."""
    final = REFERENCE_VOLTS[-1] * METRES_PER_VOLT

    def offset(t: float) -> float:
        return reference_volts(t) * METRES_PER_VOLT - final

    duration = SEGMENT_S * len(REFERENCE_VOLTS)
    traj = _rollout(sample_time, design, duration, {"distance": final}, reference=offset)
    t, x = traj["time"], traj["trolley_x"]  # cart position from its start [m]
    settling, errors = [], []
    previous = 0.0
    for k, volts in enumerate(REFERENCE_VOLTS):
        lo, hi = k * SEGMENT_S, (k + 1) * SEGMENT_S
        seg = (t >= lo - 1e-9) & (t <= hi + 1e-9)
        r = volts * METRES_PER_VOLT
        change = abs(r - previous)
        settling.append(last_exit_time(t[seg], np.abs(x[seg] - r) > BAND * change) - lo)
        errors.append(float(abs(x[seg][-1] - r)))
        previous = r
    return traj, settling, errors


def gain_rows() -> list[Row]:
    """Section 5's printed design numbers against ours."""
    A, B = paper_model(make_params("paper001", MODEL_F))
    Q, R = np.diag(PAPER_Q), np.array([[PAPER_R]])
    F = continuous_lqr(A, B, Q, R).ravel()
    rows = [
        Row(
            "F (eq. 35), max relative deviation",
            str(list(PAPER_F)),
            float(np.max(np.abs(F / np.array(PAPER_F) - 1))),
            "",
            f"ours {np.array2string(F, precision=8)} with g/l = 32.67, 1/l = 1/0.3",
        )
    ]
    Ar, Br = paper_model(make_params("paper001", MODEL_ROUNDED))
    Fr = continuous_lqr(Ar, Br, Q, R)
    poles = np.linalg.eigvals(Ar - Br @ Fr)
    poles = sorted(poles[poles.imag > 0], key=lambda z: -z.real)
    for (re, im), ours in zip(PAPER_POLES, poles):
        note = "1/l = 3.333 (rounded), g/l = 32.67, with that model's own LQR gain"
        if abs(ours.real - re) > 1e-6:
            note += f"; real part misprinted, ours {ours.real:.8f} differs in one digit"
        rows.append(
            Row(f"closed-loop pole {re:+.4f} (real part)", f"{re:.8f}", float(ours.real), "1/s", note)
        )
        rows.append(
            Row(
                f"closed-loop pole {re:+.4f} (imag part)",
                f"{im:.8f}",
                float(ours.imag),
                "1/s",
                f"ours {ours:.8f}",
            )
        )
    for T, printed in PAPER_FBAR.items():
        Fbar = bilinear_redesign(Ar, Br, Fr, T, "paper").ravel()
        dev = np.abs(Fbar / np.array(printed) - 1)
        note = f"ours {np.array2string(Fbar, precision=8)}; F (I - T/2 (A + BF))^-1 with the u = -Fx gain"
        if T == 0.003:
            note += (
                "; printed entries 2-4 have a digit dropped or doubled (20.4743701, 6.71157828, 1.74728542)"
            )
        if T == 0.010:
            note += "; the printed values are truncated to 4-5 digits"
        rows.append(
            Row(
                f"Fbar, T = {T * 1e3:.0f} ms, max relative deviation",
                str(list(printed)),
                float(dev.max()),
                "",
                note,
            )
        )
    return rows


def _plot(out_dir: Path, T: float, runs: dict[str, dict[str, Any]], fig_no: int) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 2, figsize=(11, 11), sharex="row")
    for col, (name, run) in enumerate(runs.items()):
        step, push = run["step"], run["push"]
        t = np.concatenate([step["time"], push["time"] + SEGMENT_S])
        x = np.concatenate([step["trolley_x"], push["trolley_x"] + STEP_VOLTS * METRES_PER_VOLT])
        th = np.concatenate([step["theta"], push["theta"]])
        ref = run["reference"]
        axes[0, col].plot(t, x / METRES_PER_VOLT)
        axes[0, col].axvline(SEGMENT_S, color="k", lw=0.6, ls=":")
        axes[0, col].set_ylabel("cart [V]")
        axes[0, col].set_title(f"({fig_no}-{col + 1}) {name}\na) cart, step then push at {SEGMENT_S:g} s")
        axes[1, col].plot(t, np.degrees(th))
        axes[1, col].set_ylabel("pendulum [deg]")
        axes[1, col].set_title("b) pendulum, step then push")
        tr = ref["time"]
        axes[2, col].plot(tr, ref["trolley_x"] / METRES_PER_VOLT, label="cart")
        axes[2, col].plot(tr, [reference_volts(s) for s in tr], "k--", lw=0.8, label="reference")
        axes[2, col].set_ylabel("cart [V]")
        axes[2, col].set_title("c) cart, reference changes")
        axes[2, col].legend(loc="lower right", fontsize=8)
        axes[3, col].plot(tr, np.degrees(ref["theta"]))
        axes[3, col].set_ylabel("pendulum [deg]")
        axes[3, col].set_title("d) pendulum, reference changes")
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
        axes[1, col].set_xlabel("time [s]")
        axes[3, col].set_xlabel("time [s]")
    fig.suptitle(
        f"Paper 001, Fig. {fig_no} in simulation: sampling time {T * 1e3:.0f} ms ({METRES_PER_VOLT} m/V)"
    )
    fig.tight_layout()
    path = out_dir / f"paper001_fig{fig_no}_T{T * 1e3:.0f}ms.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def run(out_dir: str | Path, progress: bool = True, sample_times: Sequence[float] = SAMPLE_TIMES) -> Report:
    """Simulate paper 001's experiments, write Figs. 2-5 into ``out_dir`` and compare.

    Parameters
    ----------
    out_dir : str or Path
        Folder for the figures (created if missing).
    progress : bool
        Show a progress bar over the runs.
    sample_times : sequence of float
        Sampling times to run [s], a subset of :data:`SAMPLE_TIMES` (default: all four).

    Returns
    -------
    Report
    """
    unknown = [T for T in sample_times if T not in SAMPLE_TIMES]
    if unknown or not sample_times:
        raise ValueError(
            f"sample_times must be a non-empty subset of {SAMPLE_TIMES}, got {list(sample_times)}"
        )
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    report = Report("paper001", TITLE, rows=gain_rows())
    jobs = [(T, name) for T in sample_times for name in DESIGNS]
    iterator: Any = jobs
    if progress:
        from tqdm.auto import tqdm

        iterator = tqdm(jobs, desc="paper001", unit="run")
    results: dict[float, dict[str, dict[str, Any]]] = {T: {} for T in sample_times}
    for T, name in iterator:
        design = DESIGNS[name]
        settle_p, push_deg, recovery_p, swing_p = TABLE1[(name, T)]
        step, settling, swing = step_experiment(T, design)
        push, recovery = push_experiment(T, design, push_deg)
        ref, ref_settling, ref_errors = reference_experiment(T, design)
        results[T][name] = {"step": step, "push": push, "reference": ref}
        ms = f"{T * 1e3:.0f} ms"
        report.rows += [
            Row(f"{name}, {ms}: settling time, 1.5 V step", f"{settle_p}", settling, "s", _SETTLING_NOTE),
            Row(f"{name}, {ms}: initial swing, 1.5 V step", f"{swing_p}", swing, "deg", _SWING_NOTE),
            Row(
                f"{name}, {ms}: recovery after a {push_deg:g} deg push",
                f"{recovery_p}",
                recovery,
                "s",
                _PUSH_NOTE,
            ),
            Row(
                f"{name}, {ms}: largest error at the end of a reference segment",
                "0 (no steady-state error)",
                max(ref_errors) * 1e3,
                "mm",
                "settling after each change [s]: " + ", ".join(f"{s:.2f}" for s in ref_settling),
            ),
        ]
    for i, T in enumerate(SAMPLE_TIMES):
        if T in results:
            report.figures.append(_plot(out, T, results[T], fig_no=2 + i))
    report.text = _TEXT
    return report


_SETTLING_NOTE = (
    "the sampled linear loop hardly depends on T at 3-10 ms (pole magnitude * T <= 0.09); the paper's "
    "growth with T and its spread come from the rig, not from the sampling"
)
_SWING_NOTE = (
    "scales with the assumed 0.4 m/V; the paper's values vary 3.6-10.8 deg between runs of the same "
    "step, ours are deterministic"
)
_PUSH_NOTE = "push modelled as a release from the paper's angle with the cart at rest on the reference"

_TEXT = """
**Design numbers.** The printed F is reproduced to all its digits with g/l = 32.67 (9.8/0.3
rounded) and 1/l = 1/0.3. The printed closed-loop poles and redesigned gains come from a
slightly different model, g/l = 32.67 with 1/l = 3.333 (rounded), and that model's own LQR
gain [7.07106781, 20.1805427, 6.57710349, 1.68489296]; with it they are reproduced to all
printed digits, except for one misprinted digit in a pole's real part (-1.14648441, printed
-1.14638441) and dropped or doubled digits in three of the 3 ms gains. The observer matrices
(poles -10, -10, zero-order-hold discretization) match the printed ones to their 4-5 digits,
apart from misprints (the continuous J-hat is [1, 3.333], printed [1, 33.333]; the 7 ms
B_D[1,1] is -0.8969, printed -0.6760).

**The redesign's sign.** The printed gains are F (I - T/2 (A + B F))^-1 with the positive F of
u = -F x, i.e. eq. 25c applied to A + B F, which is not the closed loop (A - B F). They grow
with T (+3.7 % to +13 % against the optimal discrete gain at 3-10 ms), whereas the
consistent bilinear equivalent F (I - T/2 (A - B F))^-1 shrinks and agrees with the optimal
discrete gain within 1.2e-4 (3 ms) to 1.3e-3 (10 ms) -- the agreement the paper claims. Both
sampled loops are stable; the simulations use the paper's gains.

**Experiments.** In simulation the two designs and the four sampling times give nearly the
same responses: settling 3.5-3.7 s for the 1.5 V step (the continuous loop: 3.71 s), recovery
2.6-2.8 s after the push (Table 1: 2.7-4.4 s, and 2.78 / 2.7 s at 3 ms), no steady-state error
after the reference changes (the force drive's inverse dynamics and viscous friction leave
none), each change settling like the first step. Table 1's experimental settling times grow from about 3 s at
3 ms to about 12 s at 10 ms and its initial swings vary between 3.6 and 10.8 deg for the
same step; the sampled linear loop cannot produce this (the slowest closed-loop pole times T
is below 0.09), so the differences come from what the rig adds and the model lacks: the DC
servo and its amplifier, dry friction and backlash, potentiometer noise and quantization,
and single hand-made runs (the push angle itself varies 36-70 deg). The paper's conclusion
that both designs behave alike holds here too; its finding that shorter T tracks better is
not reproduced by the model. The position is in volts in the paper; 0.4 m/V is assumed.
"""
