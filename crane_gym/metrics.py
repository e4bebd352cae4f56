"""Episode metrics, computed from a recorded trajectory, the same for every policy.

A trajectory holds one sample at reset and one after every step; :func:`episode_metrics`
reads the arrays ``time`` [s], ``position_error`` [m], ``trolley_speed`` [m/s],
``swing_angle`` [rad], ``swing_amplitude`` [rad], ``action`` and ``reward`` (one shorter,
per step). The settled set is re-evaluated here from the task's tolerances rather than
taken from the env's flags.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from crane_gym.tasks import TransferTask

METRIC_NAMES = (
    "transport_time",
    "residual_swing",
    "max_swing",
    "position_error",
    "effort",
    "success",
    "return",
)

METRIC_UNITS = {
    "transport_time": "s",
    "residual_swing": "deg",
    "max_swing": "deg",
    "position_error": "m",
    "effort": "s",
    "success": "",
    "return": "",
}


def episode_metrics(trajectory: dict[str, np.ndarray], task: TransferTask, success: bool) -> dict[str, Any]:
    """Metrics of one episode.

    Parameters
    ----------
    trajectory : dict of ndarray
        Samples as described in the module docstring.
    task : TransferTask
        Tolerances of the settled set.
    success : bool
        Whether the episode terminated settled (rather than truncated, or ended at the swing
        or the travel limit: ``trajectory["termination"]``, whose transport time is then the
        time limit).

    Returns
    -------
    dict
        ``transport_time`` [s]: time the payload entered the settled set for good, the hold
        not counted (the episode's end time when it never settled: censored);
        ``residual_swing`` [deg]: the largest swing amplitude from then on (at the end for an
        unsettled episode); ``max_swing`` [deg]: largest rope angle during transport;
        ``position_error`` [m]: at the end; ``effort`` [s]: integral of the squared
        normalized action; ``success``; ``return``; plus ``end_time`` [s].
    """
    t = np.asarray(trajectory["time"])
    amp = np.asarray(trajectory["swing_amplitude"])
    settled = task.in_settled_set(trajectory["position_error"], trajectory["trolley_speed"], amp)
    end = len(t) - 1
    if success and settled[end]:
        unsettled = np.flatnonzero(~settled)
        arrival = int(unsettled[-1]) + 1 if unsettled.size else 0
        residual = float(np.max(amp[arrival:]))
    else:
        arrival = end
        residual = float(amp[end])
    # An episode ended at the swing or the travel limit never arrives: its transport time is
    # the time limit (as its reward charges the rest of it), not the early end.
    failed = str(trajectory.get("termination", "")) in ("swing_limit", "travel_limit")
    actions = np.asarray(trajectory["action"], dtype=float).reshape(len(t) - 1, -1)
    dt = np.diff(t)
    return {
        "transport_time": float(task.time_limit) if failed and not success else float(t[arrival]),
        "residual_swing": math.degrees(residual),
        "max_swing": math.degrees(float(np.max(np.asarray(trajectory["swing_angle"])[: arrival + 1]))),
        "position_error": float(abs(np.asarray(trajectory["position_error"])[end])),
        "effort": float(np.sum(np.sum(actions**2, axis=1) * dt)),
        "success": bool(success),
        "return": float(np.sum(trajectory["reward"])),
        "end_time": float(t[end]),
    }


def summarize(episodes: list[dict[str, Any]]) -> dict[str, float]:
    """Mean (and standard deviation, ``<name>_std``) of each metric over episodes; the
    mean of ``success`` is the success rate.

    Parameters
    ----------
    episodes : list of dict
        Each episode's metrics (:func:`episode_metrics`).

    Returns
    -------
    dict of str to float
        ``episodes`` (their number), and ``<name>`` and ``<name>_std`` of every metric.
    """
    out: dict[str, float] = {"episodes": float(len(episodes))}
    for name in METRIC_NAMES:
        values = np.array([float(ep[name]) for ep in episodes])
        out[name] = float(values.mean())
        out[f"{name}_std"] = float(values.std())
    return out
