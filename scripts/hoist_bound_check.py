"""Cross-check of the hoisting crane's linear time-optimal bound against a nonlinear
minimum-time optimal-control solve, on every nominal HoistCrane benchmark task.

For each task of ``crane_lab.benchmark.task_set("CraneGym/HoistCrane-v0")`` it prints and
writes to ``docs/benchmark/hoist_bound_check.md``:

- the linear bound ``baselines.time_optimal.hoist_time_optimal_bound`` (moves sampled at the
  env's period on the linear time-varying model, the hoist on its own fastest profile);
- the nonlinear minimum-time solve (:mod:`crane_lab.min_time_ocp`: CasADi, IPOPT, direct
  multiple shooting, free final time, the full nonlinear plant and its limits) with the hoist
  on the same fastest profile and with the hoist chosen jointly with the trolley, each in
  continuous time and with the controls held on the period's grid;
- the difference in control periods, the nonlinear solution's largest swing and rope range,
  and the rigid-body limit no move can beat.

Usage: ``python scripts/hoist_bound_check.py [--out PATH]``.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import casadi
import gymnasium as gym
import numpy as np

import crane_gym  # noqa: F401  (registers the envs)
from baselines.profiles import trapezoid
from baselines.time_optimal import hoist_time_optimal_bound
from crane_lab.benchmark import task_set
from crane_lab.min_time_ocp import MinTimeResult, hoist_min_periods, hoist_min_time

ENV_ID = "CraneGym/HoistCrane-v0"
ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "benchmark" / "hoist_bound_check.md"


@dataclass(frozen=True)
class Row:
    """One task's numbers (times in s)."""

    name: str
    distance: float
    initial_length: float
    target_length: float
    rigid: float
    hoist_alone: float
    bound: float
    fastest: MinTimeResult
    fastest_periods: int
    joint: MinTimeResult
    joint_periods: int
    statuses: tuple[str, ...]


def check_task(params, task, dt: float) -> Row:
    """Bound and nonlinear solves of one task."""
    p = params.replace(**task.params)
    o = task.options
    d, l0, lt = float(o["distance"]), float(o["initial_length"]), float(o["target_length"])
    bound = hoist_time_optimal_bound(p, d, l0, lt, dt)
    fastest = hoist_min_time(p, d, l0, lt, hoist="fastest")
    joint = hoist_min_time(p, d, l0, lt, hoist="joint")
    kf, held_f = hoist_min_periods(p, d, l0, lt, dt, hoist="fastest", guess=fastest)
    kj, held_j = hoist_min_periods(p, d, l0, lt, dt, hoist="joint", guess=joint)
    for res in (fastest, joint, held_f, held_j):
        if not res.success:
            raise RuntimeError(f"{task.name}: IPOPT did not converge ({res.status})")
    return Row(
        task.name, d, l0, lt,
        rigid=trapezoid(d, p.max_speed, p.max_accel).duration,
        hoist_alone=fastest.profile.duration,
        bound=bound, fastest=fastest, fastest_periods=kf, joint=joint, joint_periods=kj,
        statuses=tuple(res.status for res in (fastest, joint, held_f, held_j)),
    )  # fmt: skip


def swing_phase(res: MinTimeResult, params, start: float, stop: float) -> float:
    """Swing phase ``int sqrt(g / l(t)) dt`` [rad] accumulated from ``start`` to ``stop`` [s]
    along the solution's rope length."""
    t = np.linspace(start, stop, 4001)
    length = np.interp(t, res.times, res.states[:, 4])
    return float(np.trapezoid(np.sqrt(params.gravity / length), t))


def _periods(seconds: float, dt: float, digits: int) -> str:
    """``seconds`` in periods of ``dt``, without a negative zero."""
    value = round(seconds / dt, digits)
    return f"{value + 0.0:.{digits}f}"


def render(rows: list[Row], params, dt: float) -> str:
    """The markdown page."""
    per = dt
    lines = [
        "# The hoisting bound against a nonlinear minimum-time solve",
        "",
        f"Every nominal task of `{ENV_ID}` (the benchmark's task set, control period dt = {dt:g} s, "
        f'the `"acceleration"` drives: |a_x| <= {params.max_accel:g} m/s^2, |x\'| <= '
        f"{params.max_speed:g} m/s, |a_l| <= {params.hoist_max_accel:g} m/s^2, |l'| <= "
        f"{params.hoist_max_speed:g} m/s, {params.min_rope_length:g} m <= l <= "
        f"{params.max_rope_length:g} m), "
        "each a rest-to-rest move from `[0, 0, 0, 0, l0, 0]` to `[d, 0, 0, 0, lt, 0]`.",
        "",
        "- **linear bound**: `baselines.time_optimal.hoist_time_optimal_bound`, the least time of any "
        "trolley move sampled at dt on the linear time-varying model along the hoist's own fastest "
        "profile, and at least the hoist's own time.",
        "- **nonlinear OCP**: `crane_lab.min_time_ocp.hoist_min_time`, the minimum-time problem on the "
        "full nonlinear hoisting plant (`l th'' + 2 l' th' + g sin th = a_x cos th - l beta(l) th'`) with "
        f"all the limits above, by direct multiple shooting (CasADi {casadi.CasadiMeta.version()}, IPOPT; "
        f"{rows[0].joint.intervals} piecewise-constant control intervals, RK4 inside each, the final "
        "time free). "
        "*Hoist fastest*: the hoist held on the same fastest profile as the bound, only the trolley "
        "optimized; *joint*: the hoist acceleration a control chosen jointly with the trolley's. "
        "*dt grid*: the least k for which a move with the controls held on the dt grid "
        "(`hoist_min_periods`, T = k dt fixed) exists.",
        "- **rigid-body limit**: the later of the trolley's fastest trapezoid (no swing at all "
        "considered) and the hoist's own fastest move; no move can arrive sooner.",
        "",
        "| task | rigid-body limit [s] | linear bound [s] | OCP hoist fastest, dt grid / continuous [s] "
        "| OCP joint, dt grid / continuous [s] | bound - joint OCP [periods] | max swing, joint [deg] "
        "| rope range, joint [m] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lo, hi = r.joint.states[:, 4].min(), r.joint.states[:, 4].max()
        lines.append(
            f"| {r.name} | {max(r.rigid, r.hoist_alone):.3f} | {r.bound:.2f} "
            f"| {r.fastest_periods * dt:.2f} / {r.fastest.time:.3f} "
            f"| {r.joint_periods * dt:.2f} / {r.joint.time:.3f} "
            f"| {_periods(r.bound - r.joint.time, per, 1)} | {math.degrees(r.joint.max_swing):.2f} "
            f"| {lo:.3f} ... {hi:.3f} |"
        )
    lines += [
        "",
        "Where the difference comes from, in periods of dt (bound minus OCP):",
        "",
        "| task | linear vs nonlinear (bound - OCP hoist fastest, dt grid) "
        "| sampled vs continuous time (OCP hoist fastest, dt grid - continuous) "
        "| joint hoist (OCP hoist fastest - OCP joint, continuous) | max swing, hoist fastest [deg] |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.name} | {_periods(r.bound - r.fastest_periods * dt, per, 2)} "
            f"| {_periods(r.fastest_periods * dt - r.fastest.time, per, 2)} "
            f"| {_periods(r.fastest.time - r.joint.time, per, 2)} | {math.degrees(r.fastest.max_swing):.2f} |"
        )
    lin = max(abs(r.bound - r.fastest_periods * dt) for r in rows) / per
    samp = max(r.fastest_periods * dt - r.fastest.time for r in rows) / per
    big = [r for r in rows if r.bound - r.joint.time > per]
    worst = max(rows, key=lambda r: r.bound - r.joint.time)
    lines += ["", "## Why they differ", ""]
    swing = max(r.fastest.max_swing for r in rows)
    agree = (
        "exactly the bound's number of periods on every task"
        if lin < 0.5
        else f"the bound's number of periods within {lin:.0f} on every task"
    )
    lines.append(
        "**The bound's own problem agrees.** With the hoist on its fastest profile, as the bound "
        f"assumes, the nonlinear solve with the controls held on the dt grid needs {agree}: "
        "linearizing the swing about the hanging payload costs nothing at these swings (at most "
        f"{math.degrees(swing):.1f} deg, where sin th and th differ by {100 * swing**2 / 6:.2f} %). "
        "Letting the final time be continuous rather than a multiple of dt gains less than a "
        f"period (at most {samp:.2f} periods)."
    )
    if params.pivot_damping == 0.0:
        lines += [
            "",
            "(Without pivot damping the payload mass does not enter the motion under the "
            "acceleration drives, so the 120 kg task repeats its nominal-mass twin.)",
        ]
    lines.append("")
    if big:
        names = ", ".join(f"{r.name} ({(r.bound - r.joint.time) / per:.1f} periods)" for r in big)
        lines.append(
            "**Choosing the hoist jointly is faster by more than a period** on "
            f"{len(big)} of {len(rows)} tasks: {names}. The bound is not wrong there; it "
            "bounds a narrower class of moves, those with the hoist on its own fastest profile "
            "(the trolley's problem is then a linear program; with the hoist free, the swing's "
            "coupling `2 l' th'` and its frequency `sqrt(g / l)` make the dynamics bilinear in the "
            "trolley's and the hoist's motion, and the problem is no longer a linear program). "
            "The joint solutions use the hoist's spare time to shape the "
            "swing: the rope is shortened or lengthened mid-move (the rope-range column) so that "
            "the swing the trolley's acceleration excites is cancelled by its deceleration, and the "
            "trolley keeps close to its rigid-body trapezoid instead of spending time on shaping."
        )
        lines.append("")
    flat = [r for r in rows if r.initial_length == r.target_length]
    if flat:
        r = flat[0]
        t_a = params.max_speed / params.max_accel
        phase_fixed = math.sqrt(params.gravity / r.initial_length) * (r.rigid - t_a)
        phase_joint = swing_phase(r.joint, params, 0.5 * t_a, r.joint.time - 0.5 * t_a)
        lines.append(
            f"The pure trolley task ({r.name}) shows the mechanism in numbers. Its rigid-body "
            f"trapezoid takes {r.rigid:.3f} s: {t_a:.1f} s at full acceleration, a cruise, {t_a:.1f} s "
            "at full deceleration. On the linear pendulum the swing the two pulses leave cancels "
            "when the swing phase between their centres (`int sqrt(g / l) dt`) is a whole number "
            "of turns. On the fixed "
            f"{r.initial_length:g} m rope that phase is {phase_fixed:.2f} rad = "
            f"{phase_fixed / (2 * math.pi):.3f} turns, so the trolley must reshape its move and "
            f"takes {r.fastest.time:.3f} s (the 1D bound, {r.bound:.2f} s on the dt grid). The joint "
            f"solution shortens the rope to {r.joint.states[:, 4].min():.3f} m mid-move and pays it "
            f"out again, which turns the phase to {phase_joint:.2f} rad = "
            f"{phase_joint / (2 * math.pi):.3f} turns: the trapezoid becomes swing-free as it is, "
            f"and the move takes {r.joint.time:.3f} s, {1000 * (r.joint.time - r.rigid):.1f} ms above "
            "the rigid body's."
        )
        lines.append("")
    lines.append(
        f"The largest gap is {worst.name}: the bound's hoist runs {worst.initial_length:g} -> "
        f"{worst.target_length:g} m in its first {worst.hoist_alone:.2f} s and the trolley then "
        f"brakes on the {worst.target_length:g} m rope, needing {worst.bound:.2f} s; the joint "
        f"solution takes the rope over {worst.joint.states[:, 4].min():.3f} ... "
        f"{worst.joint.states[:, 4].max():.3f} m on the way, arriving at {worst.joint.time:.3f} s, "
        f"{1000 * (worst.joint.time - max(worst.rigid, worst.hoist_alone)):.0f} ms "
        "above the rigid-body limit."
    )
    hoist_bound = [r for r in rows if r.hoist_alone >= r.rigid]
    if hoist_bound:
        lines[-1] += (
            " Where the hoist's own move is the longer one ("
            + ", ".join(r.name for r in hoist_bound)
            + "), the bound, both solves and the rigid-body limit coincide: the trolley has time "
            "to spare."
        )
    statuses = ", ".join(f"`{x}`" for x in sorted({x for r in rows for x in r.statuses}))
    lines += [
        "",
        "So the bound is what it says, the least time of the moves sampled at dt with the hoist "
        "on its fastest profile, confirmed on the nonlinear plant to the period; a controller "
        "that moves the hoist off that profile may beat it, by up to "
        f"{(worst.bound - worst.joint.time) / per:.1f} periods on these tasks. IPOPT's status on "
        f"every solve above: {statuses}.",
        "",
        "Regenerate with `python scripts/hoist_bound_check.py`; `tests/test_min_time_ocp.py` checks "
        "the solver (its right-hand side against the project's model, its solutions re-simulated "
        "by `scipy.integrate.solve_ivp`) and the agreement stated above.",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=OUT, help="markdown file to write")
    args = parser.parse_args(argv)
    env = gym.make(ENV_ID)
    params, dt = env.unwrapped.nominal_params, float(env.unwrapped.dt)
    env.close()
    rows = []
    for task in task_set(ENV_ID):
        rows.append(check_task(params, task, dt))
        print(f"{task.name}: bound {rows[-1].bound:.2f} s, joint OCP {rows[-1].joint.time:.3f} s", flush=True)
    text = render(rows, params, dt)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
