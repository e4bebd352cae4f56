r"""The hoisting crane's compiled step (:class:`~crane_gym.models.hoisting.HoistPlant`), each
drive.

The reference is :mod:`crane_gym.models.hoisting` (``state_derivative``, ``damping_rate``,
``swing_amplitude``, ``HoistPlant.derivative``, ``driven``, ``out_of_model``, ``observe``),
:func:`crane_gym.models.crane1d.swing_acceleration`,
:func:`~crane_gym.models.crane1d.external_swing_acceleration` and
:func:`~crane_gym.models.crane1d.swing_amplitude`, and the drives of
:mod:`crane_gym.models.drives` (the trolley's :class:`~crane_gym.models.drives.AccelerationDrive`,
:class:`~crane_gym.models.drives.ServoDrive` or, on the one-axis crane,
:class:`~crane_gym.models.drives.ForceDrive` through ``HoistPlant.derivative_forced``, the hoist's
:class:`~crane_gym.models.drives.HoistDrive` within :func:`~crane_gym.models.drives.hoist_speed_window`),
stepped by :class:`~crane_gym.envs.transfer_core.TransferCore` (the drives differ, so through
``Plant.derivative_driven``); this is the same arithmetic in the same order, one crane at a
time in registers, so it is bit-identical to it (``tests/test_fast_path.py``).

The helpers here (:func:`trolley_command`, :func:`hoist_command`, :func:`drive_acceleration`,
:func:`damping`) and the parameter layout :data:`PARAM_FIELDS` are shared with the two-axis
crane's kernels (:mod:`crane_gym.fast.hoist2d`).

The hoisting tasks draw no ``move_time``, so the drives never brake and hold (the reference's
:class:`~crane_gym.models.drives.HoistDrive` has no ``brake``): the kernels follow the action.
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
    row_params,
    time_fraction,
)
from crane_gym.models import crane2d
from crane_gym.models.drives import AccelerationDrive, ForceDrive, HoistDrive, ServoDrive

#: Drive codes of :data:`PARAM_FIELDS`' ``trolley_drive`` and ``hoist_drive`` (the force
#: drive on the one-axis crane's trolley only).
ACCELERATION, VELOCITY, FORCE = 0.0, 1.0, 2.0
DRIVE_CODES = {"acceleration": ACCELERATION, "velocity": VELOCITY}

#: The parameters the kernels read, in order: the plant's, the trolley (and girder) drive's,
#: the hoist drive's, the rope-length range of :meth:`HoistPlant.out_of_model` (``length_lo``,
#: ``length_hi``: ``min_rope_length - margin``, ``max_rope_length + margin``, as the reference
#: forms them), the two-axis crane's ``beta_limit`` and the period.
PARAM_FIELDS = (
    "gravity",
    "pivot_damping",
    "payload_mass",
    "trolley_drive",
    "max_speed",
    "max_accel",
    "servo_time_constant",
    "hoist_drive",
    "hoist_max_speed",
    "hoist_max_accel",
    "hoist_time_constant",
    "hoist_min_length",
    "hoist_max_length",
    "length_lo",
    "length_hi",
    "beta_limit",
    "dt",
    "substeps",
    "trolley_mass",
    "trolley_friction",
    "max_force",
)
(
    G,
    DAMPING,
    MASS,
    TROLLEY_DRIVE,
    VMAX,
    AMAX,
    TAU,
    HOIST_DRIVE,
    HVMAX,
    HAMAX,
    HTAU,
    HLMIN,
    HLMAX,
    LENGTH_LO,
    LENGTH_HI,
    BETA_LIMIT,
    DT,
    SUBSTEPS,
    TROLLEY_MASS,
    FRICTION,
    FMAX,
) = range(len(PARAM_FIELDS))


def _trolley_values(drive) -> tuple[float, float, float, float]:
    """``(code, max_speed, max_accel, time_constant)`` of a trolley drive (0 where it has none)."""
    if isinstance(drive, AccelerationDrive):
        return ACCELERATION, drive.max_speed, drive.max_accel, 0.0
    if isinstance(drive, ForceDrive):
        return FORCE, 0.0, 0.0, 0.0
    return VELOCITY, drive.max_speed, 0.0, drive.time_constant


def params_vector(core) -> np.ndarray:
    """:data:`PARAM_FIELDS` of a core's plant, drives and period."""
    p = core.params
    hoist = core.drives[-1]
    margin = core.plant.margin(core.dt)
    return np.array(
        [
            p.gravity,
            p.pivot_damping,
            p.payload_mass,
            *_trolley_values(core.drives[0]),
            DRIVE_CODES[hoist.mode],
            hoist.max_speed,
            hoist.max_accel,
            hoist.time_constant,
            hoist.min_length,
            hoist.max_length,
            p.min_rope_length - margin,
            p.max_rope_length + margin,
            crane2d.BETA_LIMIT,
            core.dt,
            core.substeps,
            p.trolley_mass,
            p.trolley_friction,
            p.max_force,
        ]
    )


@njit(cache=True, inline="always", error_model="numpy")
def trolley_command(u: float, qd: float, pp: np.ndarray) -> float:
    """A trolley (or girder) drive's held command (``AccelerationDrive.command`` or
    ``ServoDrive.command``)."""
    if pp[TROLLEY_DRIVE] == ACCELERATION:
        dt = pp[DT]
        lo = (-pp[VMAX] - qd) / dt
        hi = (pp[VMAX] - qd) / dt
        return min(max(u * pp[AMAX], min(lo, 0.0)), max(hi, 0.0))
    if pp[TROLLEY_DRIVE] == FORCE:
        return u * pp[FMAX]
    return u * pp[VMAX]


@njit(cache=True, inline="always", error_model="numpy")
def hoist_command(u: float, q: float, qd: float, pp: np.ndarray) -> float:
    """The hoist's held command at rope length ``q`` and rate ``qd`` (``HoistDrive.command``
    within ``hoist_speed_window``)."""
    amax, vmax = pp[HAMAX], pp[HVMAX]
    up = min(vmax, math.sqrt(2.0 * amax * max(pp[HLMAX] - q, 0.0)))
    down = min(vmax, math.sqrt(2.0 * amax * max(q - pp[HLMIN], 0.0)))
    lo = -down
    if pp[HOIST_DRIVE] == ACCELERATION:
        dt = pp[DT]
        return min(max(u * amax, (lo - qd) / dt), (up - qd) / dt)
    return min(max(u * vmax, lo), up)


@njit(cache=True, inline="always", error_model="numpy")
def drive_acceleration(code: float, cmd: float, qd: float, tau: float) -> float:
    """A kinematic drive's acceleration under its held command (``Drive.acceleration``:
    the command, or the servo's ``(command - q') / tau``)."""
    if code == ACCELERATION:
        return cmd
    return (cmd - qd) / tau


@njit(cache=True, inline="always", error_model="numpy")
def damping(l: float, pp: np.ndarray) -> float:
    """The pivot damping rate ``c / (m l^2)`` at rope length ``l`` (``hoisting.damping_rate``)."""
    return pp[DAMPING] / (pp[MASS] * (l * l))


@njit(cache=True, inline="always", error_model="numpy")
def derivative(
    xd: float,
    th: float,
    thd: float,
    l: float,
    ld: float,
    cx: float,
    ch: float,
    fx: float,
    fz: float,
    pushed: bool,
    pp: np.ndarray,
) -> tuple[float, float, float, float, float, float]:
    """``d/dt [x, x', theta, theta', l, l']`` under the held trolley and hoist commands
    ``cx``, ``ch`` (``Plant.derivative_driven`` into ``HoistPlant.derivative``, or
    ``HoistPlant.derivative_forced`` with a force-driven trolley)."""
    ah = drive_acceleration(pp[HOIST_DRIVE], ch, ld, pp[HTAU])
    s, c = math.sin(th), math.cos(th)
    if pp[TROLLEY_DRIVE] == FORCE:  # HoistPlant.derivative_forced
        m, g = pp[MASS], pp[G]
        num = cx - pp[FRICTION] * xd + m * s * (ah - l * thd**2 - g * c) - m * l * damping(l, pp) * thd * c
        if pushed:
            num = num + s * (fx * s + fz * c)
        a = num / (pp[TROLLEY_MASS] + m * s**2)
    else:
        a = drive_acceleration(pp[TROLLEY_DRIVE], cx, xd, pp[TAU])
    thdd = (a * c - pp[G] * s - 2.0 * ld * thd) / l - damping(l, pp) * thd
    if pushed:
        thdd += (-fx * c + fz * s) / (pp[MASS] * l)
    return xd, a, thd, thdd, ld, ah


@njit(cache=True, inline="always", error_model="numpy")
def amplitude_of(th: float, thd: float, l: float, g: float) -> float:
    """The swing amplitude (``crane1d.swing_amplitude``)."""
    omega2 = g / l
    sh = math.sin(0.5 * th)
    half = sh * sh + thd * thd / (4.0 * omega2)
    return 2.0 * math.asin(math.sqrt(min(half, 1.0)))


@njit(cache=True, error_model="numpy", nogil=True)
def observe(y, target, counts, episode, params, task, obs) -> None:
    """Observations of every crane (``TransferCore.observe``, ``HoistPlant.observe``)."""
    for i in range(y.shape[0]):
        obs[i, 0] = y[i, 0] - target[i, 0]
        obs[i, 1] = y[i, 1]
        obs[i, 2] = y[i, 2]
        obs[i, 3] = y[i, 3]
        obs[i, 4] = y[i, 4]
        obs[i, 5] = y[i, 5]
        obs[i, 6] = y[i, 4] - target[i, 1]
        if task[OBSERVE_TIME] != 0.0:
            obs[i, 7] = time_fraction(i, counts, task)


@njit(cache=True, error_model="numpy", nogil=True)
def step(y, target, u, force, counts, episode, params, task, out, obs, bad) -> int:
    """One control period of every crane: commands, RK4, divergence check
    (``HoistPlant.out_of_model``), bookkeeping (:func:`crane_gym.fast.transfer.book`) and
    observation (``TransferCore.step_reference``). Returns
    :data:`~crane_gym.fast.transfer.OK`, ``BAD_ACTION`` (a non-finite action; nothing
    stepped) or the index of the first crane whose step diverged (its new state in
    ``bad``; cranes before it have stepped)."""
    n = y.shape[0]
    for i in range(n):
        if not (abs(u[i, 0]) < math.inf and abs(u[i, 1]) < math.inf):
            return BAD_ACTION
    dt = params[0, DT]
    sub = int(params[0, SUBSTEPS])
    h = dt / sub
    half = 0.5 * h
    w = h / 6.0
    for i in range(n):
        pp = row_params(params, i)
        g = pp[G]
        x, xd, th, thd, l, ld = y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4], y[i, 5]
        fx, fz = force[i, 0], force[i, 2]
        pushed = forced(force, i)
        cx = trolley_command(clip_action(u[i, 0]), xd, pp)
        ch = hoist_command(clip_action(u[i, 1]), l, ld, pp)
        for _ in range(sub):
            a0, a1, a2, a3, a4, a5 = derivative(xd, th, thd, l, ld, cx, ch, fx, fz, pushed, pp)
            b0, b1, b2, b3, b4, b5 = derivative(
                xd + half * a1,
                th + half * a2,
                thd + half * a3,
                l + half * a4,
                ld + half * a5,
                cx,
                ch,
                fx,
                fz,
                pushed,
                pp,
            )
            c0, c1, c2, c3, c4, c5 = derivative(
                xd + half * b1,
                th + half * b2,
                thd + half * b3,
                l + half * b4,
                ld + half * b5,
                cx,
                ch,
                fx,
                fz,
                pushed,
                pp,
            )
            d0, d1, d2, d3, d4, d5 = derivative(
                xd + h * c1, th + h * c2, thd + h * c3, l + h * c4, ld + h * c5, cx, ch, fx, fz, pushed, pp
            )
            x = x + w * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
            xd = xd + w * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
            th = th + w * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
            thd = thd + w * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
            l = l + w * (a4 + 2.0 * b4 + 2.0 * c4 + d4)
            ld = ld + w * (a5 + 2.0 * b5 + 2.0 * c5 + d5)
        finite = (
            (abs(x) < math.inf)
            & (abs(xd) < math.inf)
            & (abs(th) < math.inf)
            & (abs(thd) < math.inf)
            & (abs(l) < math.inf)
            & (abs(ld) < math.inf)
        )
        amplitude = amplitude_of(th, thd, l, g) if finite else 0.0
        if not finite or amplitude >= math.pi / 2 or l < pp[LENGTH_LO] or l > pp[LENGTH_HI]:
            bad[0], bad[1], bad[2], bad[3], bad[4], bad[5] = x, xd, th, thd, l, ld
            return i
        y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4], y[i, 5] = x, xd, th, thd, l, ld
        ex = x - target[i, 0]
        el = l - target[i, 1]
        book(
            i,
            math.sqrt(ex * ex + el * el),
            math.sqrt(xd * xd + ld * ld),
            abs(th),
            amplitude,
            l,
            counts,
            episode,
            task,
            out,
        )
        obs[i, 0] = ex
        obs[i, 1] = xd
        obs[i, 2] = th
        obs[i, 3] = thd
        obs[i, 4] = l
        obs[i, 5] = ld
        obs[i, 6] = el
        if task[OBSERVE_TIME] != 0.0:
            obs[i, 7] = time_fraction(i, counts, task)
    return OK


def supports(core) -> bool:
    """The kinematic drives of the hoisting crane: trolley (and girder, the same drive)
    ``"acceleration"`` or ``"velocity"``, the hoist a :class:`HoistDrive`; and the
    one-axis crane's force-driven trolley beside its winch."""
    *trolleys, hoist = core.drives
    kinds = (
        (AccelerationDrive, ServoDrive, ForceDrive) if len(trolleys) == 1 else (AccelerationDrive, ServoDrive)
    )
    return (
        isinstance(hoist, HoistDrive)
        and hoist.mode in DRIVE_CODES
        and isinstance(trolleys[0], kinds)
        and all(d == trolleys[0] for d in trolleys)
    )
