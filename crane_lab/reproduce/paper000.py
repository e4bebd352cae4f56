"""Reproduction of paper 000, "Control algorithm design for an anti-swing crane".

What is compared
----------------
On ``CraneGym/Crane1D-v0`` with the paper's rig (``preset="paper000"``: 1.628 m chain,
``v_max`` = 30 cm/s) driven by the ``"velocity"`` servo at the paper's 150 ms period:

* **Fig. 6**, the gain experiment: the anti-swing law alone (:mod:`baselines.anti_swing`,
  ``mode="damp"``) from a 10 deg swing at rest, ``K`` = 0, 2.5, 5, 10 cm/s/deg; the free
  period (K = 0), how fast the swing decays, whether the command returns to zero, and the
  settling time within 0.5 deg, once with an ideal angle sensor and once with the env's
  sensor of :mod:`crane_gym.conditions` whose reading jumps by :data:`SENSOR_HYSTERESIS`
  at zero (``conditions={"sensor": {"angle_jump": ...}}``; the paper blames the
  oscillation at large K on such a sensor; it gives no size, so this one is assumed), and
  the best gain for each jump in :data:`SENSOR_JUMPS`: with an ideal sensor K = 10 settles
  first, from a jump of about 0.5 deg on K = 10 keeps oscillating and K = 5 is best.
* **Fig. 7**, the uncontrolled move: a 20 cm/s speed step held 9 s, then stop.
* **Figs. 8 and 9**, the controlled transfers over 1.8 m and 2.2 m (``K`` = 5, ``K_p`` = 0.5):
  the phase switch times, when the trolley is at rest, the final position error and the
  residual swing.
* Beyond the paper, every 1D baseline on the same rig at 1.8 m and 2.2 m beside the
  time-optimal bound, and under +-20 % rope-length and payload-mass error (the design
  model keeps the nominal values, ``nominal=``; the plant changes via ``params=``).

"At rest" for the trolley is the time from which it stays within 1 cm of the target at
under 1 cm/s (the env's tolerances applied to the trolley alone); the paper's "at rest"
reads off its plots.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import baselines
from baselines.anti_swing import AntiSwingController
from baselines.time_optimal import time_optimal_bound
from crane_gym.errors import SimulationDivergedError
from crane_gym.evaluation import evaluate
from crane_gym.models import make_params
from crane_lab.reproduce.report import Report, Row

TITLE = "Control algorithm design for an anti-swing crane (velocity-form damping, profile, stop control)"
ENV_ID = "CraneGym/Crane1D-v0"
DT = 0.15
ACTUATOR = "velocity"
GAINS = (0.0, 2.5, 5.0, 10.0)
#: Assumed jump of the angle sensor's reading at zero [deg] (the paper gives none).
SENSOR_HYSTERESIS = 0.6
#: Sensor jumps [deg] over which the best gain of Fig. 6 is reported.
SENSOR_JUMPS = (0.0, 0.3, 0.5, 0.6, 0.8)
DISTANCES = (1.8, 2.2)
#: Paper Figs. 8-9 (experiment): switch-on, deceleration start and end, at rest [s].
PAPER_TIMES = {1.8: {"T1": 0.9, "T2": 4.9, "T4'": 9.75, "rest": 10.5}, 2.2: {"rest": 11.7}}
CONTROLLERS = ("uncontrolled", "zv", "zvd", "ei", "anti_swing", "lqr", "time_optimal", "lqr_digital_redesign")
#: Plant changes of the mismatch study, as factors of the nominal value.
MISMATCH = {
    "rope -20 %": {"rope_length": 0.8},
    "rope +20 %": {"rope_length": 1.2},
    "mass -20 %": {"payload_mass": 0.8},
    "mass +20 %": {"payload_mass": 1.2},
}
#: The payload mass only matters where the drive feels the payload: the force drive.
MASS_MISMATCH = {"mass -20 %": {"payload_mass": 0.8}, "mass +20 %": {"payload_mass": 1.2}}


def make_env(
    params: dict[str, Any] | None = None,
    actuator: str = ACTUATOR,
    sensor_jump: float = 0.0,
    **task: Any,
) -> gym.Env:
    """The paper's rig: velocity servo, 150 ms period, plant parameter overrides ``params``;
    ``sensor_jump`` [deg] > 0: its angle sensor, whose reading jumps at zero."""
    conditions = {"sensor": {"angle_jump": sensor_jump}} if sensor_jump else None
    return gym.make(
        ENV_ID,
        preset="paper000",
        actuator=actuator,
        dt=DT,
        params=params,
        task=task or None,
        conditions=conditions,
    )


def _trolley_rest_time(traj: dict[str, np.ndarray], tol: float = 0.01) -> float:
    """Time from which the trolley stays within ``tol`` m of the target at under ``tol`` m/s."""
    e = traj["trolley_x"] - traj["target_x"]
    moving = np.flatnonzero((np.abs(e) > tol) | (np.abs(traj["trolley_x_dot"]) > tol))
    if moving.size == 0:
        return 0.0
    if moving[-1] == len(e) - 1:
        return math.inf
    return float(traj["time"][moving[-1] + 1])


class _SpeedStep:
    """Paper 000, Fig. 7: the speed command ``speed`` [m/s] for ``duration`` [s], then zero."""

    def __init__(self, env: gym.Env, speed: float, duration: float) -> None:
        self.u = speed / env.unwrapped.params.max_speed
        self.steps = round(duration / env.unwrapped.dt)
        self._k = 0

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if episode_start is not None and bool(np.asarray(episode_start).ravel()[0]):
            self._k = 0
        self._k += 1
        return np.array([self.u if self._k <= self.steps else 0.0], dtype=np.float32), state


def free_period(duration: float = 20.0) -> float:
    """Period of the uncontrolled swing from 10 deg (Fig. 6, K = 0), from the upward zero
    crossings of the simulated angle [s]."""
    env = make_env(time_limit=duration, swing_tolerance=1e-9)
    policy = AntiSwingController(env, gain=0.0, mode="damp")
    traj = evaluate(
        policy, env, 1, options={"distance": 0.0, "initial_swing": math.radians(10)}
    ).trajectories[0]
    t, th = traj["time"], traj["theta"]
    i = np.flatnonzero((th[:-1] < 0) & (th[1:] >= 0))
    crossings = t[i] - th[i] * (t[i + 1] - t[i]) / (th[i + 1] - th[i])
    return float(np.mean(np.diff(crossings)))


def gain_sweep(
    gains: Sequence[float], hysteresis: float = 0.0, duration: float = 20.0
) -> dict[float, dict[str, Any]]:
    """Fig. 6: the anti-swing law alone from a 10 deg swing at rest, for each gain [cm/s/deg].

    Returns, per gain: ``traj`` (the episode), ``command`` [m/s] per step, ``amp_half`` and
    ``amp_period`` (swing amplitude after T/2 and T [deg]), ``settle`` (time from which the
    amplitude stays under 0.5 deg [s], inf if never), ``late_amp`` (largest amplitude over
    the last 10 s [deg]) and ``final_command`` (mean command over the last 10 s [m/s]).
    """
    env = make_env(sensor_jump=hysteresis, time_limit=duration, swing_tolerance=1e-9, max_distance=duration)
    period = env.unwrapped.params.period
    out: dict[float, dict[str, Any]] = {}
    for k in gains:
        policy = AntiSwingController(env, gain=k, mode="damp")
        traj = evaluate(
            policy, env, 1, options={"distance": 0.0, "initial_swing": math.radians(10)}
        ).trajectories[0]
        t, amp = traj["time"], np.degrees(traj["swing_amplitude"])
        command = np.array([row["command"] for row in policy.log])
        above = np.flatnonzero(amp > 0.5)
        settle = (
            math.inf
            if above.size and above[-1] == len(t) - 1
            else float(t[above[-1] + 1] if above.size else 0)
        )
        late = t[1:] > duration - 10.0
        out[k] = {
            "traj": traj,
            "command": command,
            "amp_half": float(np.interp(period / 2, t, amp)),
            "amp_period": float(np.interp(period, t, amp)),
            "settle": settle,
            "late_amp": float(amp[1:][late].max()),
            "final_command": float(command[late].mean()),
        }
    return out


def uncontrolled_move() -> dict[str, Any]:
    """Fig. 7: 20 cm/s for 9 s, then stop. Returns the episode and the swing amplitudes while
    cruising and after the stop [deg]."""
    env = make_env(time_limit=20.0)
    policy = _SpeedStep(env, 0.2, 9.0)
    traj = evaluate(policy, env, 1, options={"distance": 1.8}).trajectories[0]
    t, amp = traj["time"], np.degrees(traj["swing_amplitude"])
    return {
        "traj": traj,
        "cruise_amp": float(amp[(t > 1.0) & (t < 9.0)].max()),
        "stop_amp": float(amp[t > 10.0].max()),
        "distance": float(traj["trolley_x"][-1]),
    }


def anti_swing_transfer(distance: float, **options: Any) -> dict[str, Any]:
    """Figs. 8-9: paper 000's controller (K = 5, K_p = 0.5) over ``distance`` [m]."""
    env = make_env(time_limit=25.0)
    policy = AntiSwingController(env, **options)
    result = evaluate(policy, env, 1, options={"distance": distance})
    traj, ep = result.trajectories[0], result.episodes[0]
    t, amp = traj["time"], np.degrees(traj["swing_amplitude"])
    ev = dict(policy.events)
    return {
        "traj": traj,
        "command": np.array([row["command"] for row in policy.log]),
        "events": ev,
        "T4'": ev["T2"] + ev["D"],
        "rest": _trolley_rest_time(traj),
        "final_error": float(abs(traj["trolley_x"][-1] - distance)),
        "swing_at_T2": float(np.interp(ev["T2"], t, amp)),
        "residual_swing": float(amp[t >= ev["T2"] + ev["D"] + 1.0].max()),
        "cruise_speed": float(np.interp(ev["T2"], t, traj["trolley_x_dot"])),
        "episode": ep,
    }


def controller_table(
    distances: Sequence[float],
    controllers: Sequence[str],
    plants: dict[str, dict[str, float]],
    actuator: str = ACTUATOR,
) -> dict[tuple[str, str, float], dict[str, Any]]:
    """Every controller on each plant at each distance: ``{(plant, controller, distance):
    episode metrics + "rest"}``; plants are factors on the nominal parameters (``{}`` is the
    unchanged rig). Controllers missing from the registry, or refusing the actuator, are
    left out; one whose simulation diverges is recorded with ``diverged``."""
    nominal = make_params("paper000")
    out: dict[tuple[str, str, float], dict[str, Any]] = {}
    for plant, factors in plants.items():
        change = {k: getattr(nominal, k) * f for k, f in factors.items()}
        env = make_env(change or None, actuator=actuator)
        design = {k: getattr(nominal, k) for k in factors}
        for name in controllers:
            if name not in baselines.REGISTRY:
                continue
            try:
                policy = baselines.make(name, env, nominal=design or None)
            except ValueError:
                continue
            for d in distances:
                try:
                    result = evaluate(policy, env, 1, options={"distance": d})
                except SimulationDivergedError:
                    out[(plant, name, d)] = {"diverged": True}
                    continue
                ep, traj = result.episodes[0], result.trajectories[0]
                out[(plant, name, d)] = {**ep, "rest": _trolley_rest_time(traj), "diverged": False}
    return out


def _fmt_time(ep: dict[str, Any]) -> str:
    return f"{ep['transport_time']:.2f}" if ep["success"] else "not settled"


def _plot_panels(path: Path, runs: dict[str, dict[str, Any]], title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for label, run in runs.items():
        traj = run["traj"]
        t = traj["time"]
        axes[0].step(t[:-1], 100 * run["command"], where="post", label=label)
        axes[1].plot(t, 100 * traj["trolley_x_dot"], label=label)
        axes[2].plot(t, 100 * traj["trolley_x"], label=label)
        axes[3].plot(t, np.degrees(traj["theta"]), label=label)
    for ax, name in zip(
        axes, ("speed command [cm/s]", "trolley speed [cm/s]", "position [cm]", "angle [deg]")
    ):
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[3].set_xlabel("time [s]")
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def run(out_dir: str | Path, progress: bool = True) -> Report:
    """Run paper 000's experiments, write Figs. 6-9 into ``out_dir`` and return the report."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = print if progress else (lambda *a, **k: None)
    p = make_params("paper000")
    report = Report("paper000", TITLE)
    rows = report.rows

    say("paper000: free swing and gain sweep (Fig. 6)")
    period = free_period()
    rows += [
        Row("free swing period, 10 deg (Fig. 6, K = 0)", "2.57 (measured)", period, "s"),
        Row(
            "small-angle period 2 pi sqrt(l/g), l = 1.628 m",
            "2.60 (computed)",
            p.period,
            "s",
            "the paper's 2.60 s does not follow from its own 1.628 m chain: 2 pi sqrt(1.628/9.81) = 2.56 s",
        ),
    ]
    ideal = gain_sweep(GAINS)
    sensor = gain_sweep(GAINS, hysteresis=SENSOR_HYSTERESIS)
    for k in GAINS:
        r, s = ideal[k], sensor[k]
        rows += [
            Row(
                f"K = {k:g}: swing after one period from 10 deg",
                "decays faster with K",
                r["amp_period"],
                "deg",
            ),
            Row(
                f"K = {k:g}: command left after the swing (mean of last 10 s)",
                "does not return to 0 for large K (saturation)",
                r["final_command"] * 100,
                "cm/s",
            ),
            Row(
                f"K = {k:g}: time to stay within 0.5 deg, sensor jump {SENSOR_HYSTERESIS} deg",
                "K = 5 best" if k == 5 else "",
                s["settle"],
                "s",
                f"ideal sensor: {r['settle']:.2f} s; late oscillation {s['late_amp']:.2f} deg with the jump",
            ),
        ]
    for h in SENSOR_JUMPS:
        sweep = ideal if h == 0.0 else sensor if h == SENSOR_HYSTERESIS else gain_sweep(GAINS, hysteresis=h)
        best = min(GAINS, key=lambda k: sweep[k]["settle"])
        rows.append(
            Row(
                f"best K (first to stay within 0.5 deg), sensor jump {h:g} deg",
                "5",
                best,
                "cm/s/deg",
                "the paper gives no size for its sensor's hysteresis",
            )
        )
    figures = [out / "paper000_fig6_gain_sweep.png"]
    _plot_fig6(figures[0], ideal, sensor)

    say("paper000: uncontrolled move (Fig. 7)")
    unc = uncontrolled_move()
    rows += [
        Row("uncontrolled (Fig. 7): swing amplitude while cruising", "free swing", unc["cruise_amp"], "deg"),
        Row(
            "uncontrolled (Fig. 7): swing amplitude after the stop",
            "larger after the stop",
            unc["stop_amp"],
            "deg",
        ),
    ]
    figures.append(
        _plot_panels(
            out / "paper000_fig7_uncontrolled.png", {"20 cm/s for 9 s": {**unc, "command": _cmd(unc)}}, ""
        )
    )

    say("paper000: controlled transfers (Figs. 8-9)")
    transfers = {d: anti_swing_transfer(d) for d in PAPER_TIMES}
    a = transfers[1.8]
    why_slow = (
        f"our cruise after the anti-swing phase is {100 * a['cruise_speed']:.1f} cm/s: the law saturates at "
        "30 cm/s while the swing reverses and loses speed (the windup the paper describes); the paper's "
        "deceleration at 4.9 s implies a cruise near 30 cm/s"
    )
    rows += [
        Row(
            "1.8 m: anti-swing switch-on T1",
            "0.9",
            a["events"]["T1"],
            "s",
            "first 150 ms sample after T/4 = 0.64 s",
        ),
        Row("1.8 m: deceleration start T2", "4.9", a["events"]["T2"], "s", why_slow),
        Row("1.8 m: deceleration end T4'", "9.75", a["T4'"], "s", f"D stretched to {a['events']['D']:.2f} s"),
        Row("1.8 m: swing before the deceleration", "about 0", a["swing_at_T2"], "deg"),
    ]
    for d in PAPER_TIMES:
        t = transfers[d]
        rows += [
            Row(
                f"{d} m: trolley at rest",
                f"about {PAPER_TIMES[d]['rest']}",
                t["rest"],
                "s",
                "within 1 cm and 1 cm/s; our slower cruise and the profile's slow tail partly offset",
            ),
            Row(f"{d} m: final position error", "0", 100 * t["final_error"], "cm"),
            Row(
                f"{d} m: residual swing after the deceleration",
                "none",
                t["residual_swing"],
                "deg",
                "eq. 10's line starts with an acceleration step v(T2)/(0.6 D) that no choice of D cancels; "
                "it leaves about a/g of swing, which the paper's sensor, with its hysteresis near zero, "
                "may not have shown",
            ),
        ]
    rows.append(
        Row(
            "1.8 m: extra time over the uncontrolled move (9 s)",
            "about 1.5",
            transfers[1.8]["rest"] - 9.0,
            "s",
        )
    )
    for d, name in zip(PAPER_TIMES, ("fig8", "fig9")):
        figures.append(
            _plot_panels(
                out / f"paper000_{name}_transfer_{d}m.png", {f"x_d = {d} m": transfers[d]}, f"x_d = {d} m"
            )
        )

    say("paper000: every 1D controller, nominal and with model error")
    plants = {"nominal": {}, **MISMATCH}
    table = controller_table(DISTANCES, CONTROLLERS, plants)
    force_plants = {"nominal": {}, **MASS_MISMATCH}
    force_table = controller_table(DISTANCES, CONTROLLERS, force_plants, actuator="force")
    bounds = {d: time_optimal_bound(p, d, DT) for d in DISTANCES}
    for d in DISTANCES:
        rows.append(
            Row(f"{d} m: time-optimal bound (150 ms)", "", bounds[d], "s", "LP on the sampled linear model")
        )
    report.figures = figures
    report.text = "\n\n".join(
        [
            _tables(table, bounds, plants, "velocity servo (the paper's drive)"),
            _tables(force_table, bounds, force_plants, "force drive, for the payload-mass error"),
            "The velocity servo is stiff: the trolley does not feel the payload, so payload-mass error "
            "changes nothing on that drive; the force drive shows it.",
        ]
    )
    return report


def _cmd(run: dict[str, Any]) -> np.ndarray:
    traj = run["traj"]
    return np.asarray(traj["action"], dtype=float).ravel() * make_params("paper000").max_speed


def _plot_fig6(path: Path, ideal: dict, sensor: dict) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for k, r in ideal.items():
        (line,) = axes[1].plot(r["traj"]["time"], np.degrees(r["traj"]["theta"]), label=f"K = {k:g}")
        axes[0].step(r["traj"]["time"][:-1], 100 * r["command"], where="post", color=line.get_color())
        s = sensor[k]
        axes[1].plot(s["traj"]["time"], np.degrees(s["traj"]["theta"]), ls=":", color=line.get_color())
    axes[0].set_ylabel("speed command [cm/s]")
    axes[1].set_ylabel("angle [deg]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(fontsize=8, title=f"dotted: sensor jump {SENSOR_HYSTERESIS} deg")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 6: anti-swing law from a 10 deg swing")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _tables(table: dict, bounds: dict[float, float], plants: dict, drive: str) -> str:
    names = list(dict.fromkeys(name for (_, name, _) in table))
    lines = [
        f"Every 1D controller on paper 000's rig ({drive}, 150 ms): transport time [s] until "
        "settled (1 cm, 1 cm/s, 0.5 deg, held 1 s) / residual swing [deg]; the trolley's own rest "
        "time in brackets where the payload never settles.",
        "",
        "| | " + " | ".join(f"{d} m" for d in DISTANCES) + " |",
        "|---|" + "---|" * len(DISTANCES),
    ]
    lines.append("| time-optimal bound | " + " | ".join(f"{bounds[d]:.2f}" for d in DISTANCES) + " |")
    lines += ["", "| controller | plant | " + " | ".join(f"{d} m" for d in DISTANCES) + " |"]
    lines.append("|---|---|" + "---|" * len(DISTANCES))
    for name in names:
        for plant in plants:
            cells = []
            for d in DISTANCES:
                ep = table.get((plant, name, d))
                if ep is None:
                    cells.append("n/a")
                    continue
                if ep["diverged"]:
                    cells.append("diverged")
                    continue
                rest = "" if ep["success"] else f" (trolley at rest {ep['rest']:.2f})"
                cells.append(f"{_fmt_time(ep)} / {ep['residual_swing']:.2f}{rest}")
            lines.append(f"| {name} | {plant} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
