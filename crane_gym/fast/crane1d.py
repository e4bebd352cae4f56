r"""The 1D crane's compiled step (:class:`~crane_gym.models.crane1d.Crane1DPlant`), each drive.

The reference is :mod:`crane_gym.models.crane1d` and :mod:`crane_gym.models.drives` stepped
by :class:`~crane_gym.envs.transfer_core.TransferCore`; this is the same arithmetic in the
same order, one crane at a time in registers, so it is bit-identical to it
(``tests/test_fast_path.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crane_gym.fast.transfer import (
    BAD_ACTION,
    OBSERVE_TIME,
    OK,
    book,
    clip_action,
    forced,
    holding,
    row_params,
    time_fraction,
)

#: Drive codes of :data:`PARAM_FIELDS`' ``drive``.
ACCELERATION, VELOCITY, FORCE = 0.0, 1.0, 2.0
DRIVE_CODES = {"acceleration": ACCELERATION, "velocity": VELOCITY, "force": FORCE}

#: The parameters the kernel reads, in order.
PARAM_FIELDS = (
    "gravity",
    "rope_length",
    "damping_rate",
    "payload_mass",
    "trolley_mass",
    "trolley_friction",
    "max_speed",
    "max_accel",
    "servo_time_constant",
    "max_force",
    "drive",
    "dt",
    "substeps",
)
G, L, BETA, MASS, TROLLEY_MASS, FRICTION, VMAX, AMAX, TAU, FMAX, DRIVE, DT, SUBSTEPS = range(
    len(PARAM_FIELDS)
)


def params_vector(core) -> np.ndarray:
    """:data:`PARAM_FIELDS` of a core's plant, drive and period."""
    p = core.params
    drive = core.drives[0]
    return np.array(
        [
            p.gravity,
            p.rope_length,
            p.damping_rate,
            p.payload_mass,
            p.trolley_mass,
            p.trolley_friction,
            p.max_speed,
            p.max_accel,
            p.servo_time_constant,
            p.max_force,
            DRIVE_CODES[drive.name],
            core.dt,
            core.substeps,
        ]
    )


@njit(cache=True, inline="always", error_model="numpy")
def derivative(
    xd: float, th: float, thd: float, cmd: float, fx: float, fz: float, pushed: bool, pp: np.ndarray
) -> tuple[float, float, float, float]:
    """``d/dt [x, x', theta, theta']`` under the held command (``Crane1DPlant.derivative``
    or ``derivative_forced`` with the drive's acceleration)."""
    g, l, b = pp[G], pp[L], pp[BETA]
    drive = pp[DRIVE]
    s, c = math.sin(th), math.cos(th)
    if drive == ACCELERATION:
        a = cmd
    elif drive == VELOCITY:
        a = (cmd - xd) / pp[TAU]
    else:  # trolley_acceleration_under_force
        m, M = pp[MASS], pp[TROLLEY_MASS]
        num = cmd - pp[FRICTION] * xd + m * s * (0.0 - l * thd**2 - g * c) - m * l * b * thd * c
        if pushed:
            num = num + s * (fx * s + fz * c)
        a = num / (M + m * s**2)
    thdd = (a * c - g * s - 2.0 * 0.0 * thd) / l - b * thd
    if pushed:
        thdd += (-fx * c + fz * s) / (pp[MASS] * l)
    return xd, a, thd, thdd


@njit(cache=True, inline="always", error_model="numpy")
def command(u: float, xd: float, hold: bool, pp: np.ndarray) -> float:
    """The drive's held command (``Drive.command``, or ``Drive.brake`` while holding)."""
    drive, dt = pp[DRIVE], pp[DT]
    if drive == ACCELERATION:
        if hold:
            return min(max(-xd / dt, -pp[AMAX]), pp[AMAX])
        lo = (-pp[VMAX] - xd) / dt
        hi = (pp[VMAX] - xd) / dt
        return min(max(u * pp[AMAX], min(lo, 0.0)), max(hi, 0.0))
    if drive == VELOCITY:
        return 0.0 if hold else u * pp[VMAX]
    return u * pp[FMAX]


@njit(cache=True, error_model="numpy", nogil=True)
def observe(y, target, counts, episode, params, task, obs) -> None:
    """Observations of every crane (``TransferCore.observe``)."""
    for i in range(y.shape[0]):
        pp = row_params(params, i)
        obs[i, 0] = y[i, 0] - target[i, 0]
        obs[i, 1] = y[i, 1]
        obs[i, 2] = y[i, 2]
        obs[i, 3] = y[i, 3]
        obs[i, 4] = pp[L]
        if task[OBSERVE_TIME] != 0.0:
            obs[i, 5] = time_fraction(i, counts, task)


@njit(cache=True, error_model="numpy", nogil=True)
def step(y, target, u, force, counts, episode, params, task, out, obs, bad) -> int:
    """One control period of every crane: command, RK4, divergence check, bookkeeping
    (:func:`crane_gym.fast.transfer.book`) and observation. Returns
    :data:`~crane_gym.fast.transfer.OK`, ``BAD_ACTION`` (a non-finite action; nothing
    stepped) or the index of the first crane whose step diverged (its new state in
    ``bad``; cranes before it have stepped)."""
    n = y.shape[0]
    for i in range(n):
        if not abs(u[i, 0]) < math.inf:
            return BAD_ACTION
    dt = params[0, DT]
    sub = int(params[0, SUBSTEPS])
    h = dt / sub
    half = 0.5 * h
    w = h / 6.0
    for i in range(n):
        pp = row_params(params, i)
        g, l = pp[G], pp[L]
        omega2 = g / l
        x, xd, th, thd = y[i, 0], y[i, 1], y[i, 2], y[i, 3]
        fx, fz = force[i, 0], force[i, 2]
        pushed = forced(force, i)
        cmd = command(clip_action(u[i, 0]), xd, holding(i, counts, episode, dt), pp)
        for _ in range(sub):
            a0, a1, a2, a3 = derivative(xd, th, thd, cmd, fx, fz, pushed, pp)
            b0, b1, b2, b3 = derivative(
                xd + half * a1, th + half * a2, thd + half * a3, cmd, fx, fz, pushed, pp
            )
            c0, c1, c2, c3 = derivative(
                xd + half * b1, th + half * b2, thd + half * b3, cmd, fx, fz, pushed, pp
            )
            d0, d1, d2, d3 = derivative(xd + h * c1, th + h * c2, thd + h * c3, cmd, fx, fz, pushed, pp)
            x = x + w * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
            xd = xd + w * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
            th = th + w * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
            thd = thd + w * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
        hh = math.sin(0.5 * th) ** 2 + thd**2 / (4.0 * omega2)
        amplitude = 2.0 * math.asin(math.sqrt(min(hh, 1.0)))
        finite = (abs(x) < math.inf) & (abs(xd) < math.inf) & (abs(th) < math.inf) & (abs(thd) < math.inf)
        if not (finite and amplitude < math.pi / 2):
            bad[0], bad[1], bad[2], bad[3] = x, xd, th, thd
            return i
        y[i, 0], y[i, 1], y[i, 2], y[i, 3] = x, xd, th, thd
        error = x - target[i, 0]
        book(
            i, math.sqrt(error * error), math.sqrt(xd * xd), abs(th), amplitude, l, counts, episode, task, out
        )
        obs[i, 0] = error
        obs[i, 1] = xd
        obs[i, 2] = th
        obs[i, 3] = thd
        obs[i, 4] = l
        if task[OBSERVE_TIME] != 0.0:
            obs[i, 5] = time_fraction(i, counts, task)
    return OK


def supports(core) -> bool:
    """Every 1D crane drive steps here (the analytic backend)."""
    return core.drives[0].name in DRIVE_CODES
