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
``Plant.derivative_driven``); this is the same arithmetic in the same order but for the
sine and cosine of the motion (:data:`SINCOS`), so it agrees with it to rounding
(``tests/test_fast_path.py``: states within 1e-10, every flag the same). A batch is
integrated stage by stage over all its cranes (:func:`_rk4_stages`, which LLVM vectorizes);
a crane's result is the same in a batch of any size.

The helpers here (:func:`trolley_command`, :func:`hoist_command`, :func:`damping`) and the
parameter layout :data:`PARAM_FIELDS` are shared with the two-axis crane's kernels
(:mod:`crane_gym.fast.hoist2d`).

The hoisting tasks draw no ``move_time``, so the drives never brake and hold (the reference's
:class:`~crane_gym.models.drives.HoistDrive` has no ``brake``): the kernels follow the action.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crane_gym.fast import drive as drives
from crane_gym.fast import pendulum
from crane_gym.fast.drive import ACCELERATION, FORCE, VELOCITY, drive_acceleration
from crane_gym.fast.rk4 import combine, later_input, second_input
from crane_gym.fast.transfer import (
    BAD_ACTION,
    OBSERVE_TIME,
    OK,
    book,
    clip_action,
    row_params,
    time_fraction,
)
from crane_gym.fast.trig import sincos
from crane_gym.models import crane2d
from crane_gym.models.drives import AccelerationDrive, ForceDrive, HoistDrive, ServoDrive

#: The sine and cosine of the one-axis crane's motion: the branch-free polynomial of
#: :mod:`crane_gym.fast.trig` (within 1 ulp of the C library's). The two-axis crane's kernel
#: (:mod:`crane_gym.fast.hoist2d`) keeps the C library's.
SINCOS = "polynomial"

#: Drive codes of :data:`PARAM_FIELDS`' ``trolley_drive`` and ``hoist_drive`` (the force
#: drive on the one-axis crane's trolley only).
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
    """A trolley (or girder) drive's held command (``AccelerationDrive.command``,
    ``ServoDrive.command`` or ``ForceDrive.command``; the hoisting tasks never brake)."""
    return drives.trolley_command(pp[TROLLEY_DRIVE], u, qd, False, pp[DT], pp[AMAX], pp[VMAX], pp[FMAX])


@njit(cache=True, inline="always", error_model="numpy")
def hoist_command(u: float, q: float, qd: float, pp: np.ndarray) -> float:
    """The hoist's held command at rope length ``q`` and rate ``qd`` (``HoistDrive.command``)."""
    return drives.hoist_command(pp[HOIST_DRIVE], u, q, qd, pp[DT], pp[HAMAX], pp[HVMAX], pp[HLMIN], pp[HLMAX])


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
    trolley: float,
    hoist: float,
    g: float,
    pivot_damping: float,
    m: float,
    trolley_mass: float,
    friction: float,
    tau: float,
    hoist_tau: float,
    one: bool,
) -> tuple[float, float, float, float, float, float]:
    """``d/dt [x, x', theta, theta', l, l']`` under the held trolley and hoist commands
    ``cx``, ``ch`` (``Plant.derivative_driven`` into ``HoistPlant.derivative``, or
    ``HoistPlant.derivative_forced`` with a force-driven trolley); the external force's
    terms are added as they are (zeros without a force). Crane by crane (``one``) only the
    crane's trolley drive is computed; in a loop over cranes every drive's acceleration is
    computed and the crane's picked, so the loop has no branch (``trolley`` and ``hoist``,
    the drive codes, are the same for every crane of a batch). Both give the same values."""
    ah = drive_acceleration(hoist, ch, ld, hoist_tau)
    s, c = sincos(th)
    beta = pivot_damping / (m * (l * l))  # hoisting.damping_rate
    if one:
        if trolley == FORCE:
            a = pendulum.trolley_by_force(
                cx, xd, s, c, thd, l, ah, beta, g, m, trolley_mass, friction, fx, fz
            )
        elif trolley == VELOCITY:
            a = drive_acceleration(VELOCITY, cx, xd, tau)
        else:
            a = cx
    else:
        by_force = pendulum.trolley_by_force(
            cx, xd, s, c, thd, l, ah, beta, g, m, trolley_mass, friction, fx, fz
        )
        servo = drive_acceleration(VELOCITY, cx, xd, tau)
        a = cx if trolley == ACCELERATION else (servo if trolley == VELOCITY else by_force)
    return xd, a, thd, pendulum.swing(a, s, c, thd, l, ld, beta, g, m, fx, fz), ld, ah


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


#: Batches of at least this many cranes are integrated stage by stage over all cranes
#: (:func:`_rk4_stages`, which vectorizes); smaller ones crane by crane (:func:`_rk4_one`).
#: Both do each crane's arithmetic in the same order, so a crane's result does not depend on
#: the batch it is stepped in.
STAGE_LOOPS = 16
#: Rows of the per-crane parameter block: g, pivot damping, m, trolley mass, friction, the
#: trolley's and the hoist's time constants.
N_PARAMS = 7


@njit(cache=True, inline="always", error_model="numpy")
def _derive(k, j, i, xd, th, thd, l, ld, c, f, trolley, hoist, p) -> None:
    """Stage ``j``'s accelerations of crane ``i`` into ``k[j, :, i]`` (x'', theta'', l'')."""
    d = derivative(
        xd, th, thd, l, ld, c[0, i], c[1, i], f[0, i], f[1, i], trolley, hoist,
        p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i], p[6, i], False,
    )  # fmt: skip
    k[j, 0, i], k[j, 1, i], k[j, 2, i] = d[1], d[3], d[5]


@njit(cache=True, error_model="numpy", nogil=True)
def _rk4_stages(s, c, f, trolley, hoist, p, sub, h):
    """Every crane's RK4 over the period in place (``s`` (6, n), ``c`` (2, n) the trolley's and
    hoist's commands, ``f`` (2, n) the force's x and z, ``p`` (N_PARAMS, n)), each stage a
    loop over cranes (:mod:`crane_gym.fast.rk4`; branch-free inside, so LLVM vectorizes it)."""
    n = s.shape[1]
    half = 0.5 * h
    k = np.empty((4, 3, n))
    for _ in range(sub):
        for i in range(n):
            _derive(k, 0, i, s[1, i], s[2, i], s[3, i], s[4, i], s[5, i], c, f, trolley, hoist, p)
        for i in range(n):
            _, xd = second_input(s, k, 0, i, half)
            th, thd = second_input(s, k, 1, i, half)
            l, ld = second_input(s, k, 2, i, half)
            _derive(k, 1, i, xd, th, thd, l, ld, c, f, trolley, hoist, p)
        for j in range(2, 4):
            step_h = h if j == 3 else half
            for i in range(n):
                _, xd = later_input(s, k, j, 0, i, half, step_h)
                th, thd = later_input(s, k, j, 1, i, half, step_h)
                l, ld = later_input(s, k, j, 2, i, half, step_h)
                _derive(k, j, i, xd, th, thd, l, ld, c, f, trolley, hoist, p)
        for i in range(n):
            combine(s, k, i, 3, half, h)


@njit(cache=True, inline="always", error_model="numpy")
def _rk4_one(x, xd, th, thd, l, ld, cx, ch, fx, fz, trolley, hoist, pp, sub, h):
    """One crane's RK4 over the period, in registers; its new state."""
    half = 0.5 * h
    w = h / 6.0
    g, cd, m, M = pp[G], pp[DAMPING], pp[MASS], pp[TROLLEY_MASS]
    fr, tau, htau = pp[FRICTION], pp[TAU], pp[HTAU]
    for _ in range(sub):
        a0, a1, a2, a3, a4, a5 = derivative(
            xd, th, thd, l, ld, cx, ch, fx, fz, trolley, hoist, g, cd, m, M, fr, tau, htau, True
        )
        b0, b1, b2, b3, b4, b5 = derivative(
            xd + half * a1, th + half * a2, thd + half * a3, l + half * a4, ld + half * a5,
            cx, ch, fx, fz, trolley, hoist, g, cd, m, M, fr, tau, htau, True,
        )  # fmt: skip
        c0, c1, c2, c3, c4, c5 = derivative(
            xd + half * b1, th + half * b2, thd + half * b3, l + half * b4, ld + half * b5,
            cx, ch, fx, fz, trolley, hoist, g, cd, m, M, fr, tau, htau, True,
        )  # fmt: skip
        d0, d1, d2, d3, d4, d5 = derivative(
            xd + h * c1, th + h * c2, thd + h * c3, l + h * c4, ld + h * c5,
            cx, ch, fx, fz, trolley, hoist, g, cd, m, M, fr, tau, htau, True,
        )  # fmt: skip
        x = x + w * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
        xd = xd + w * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        th = th + w * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
        thd = thd + w * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
        l = l + w * (a4 + 2.0 * b4 + 2.0 * c4 + d4)
        ld = ld + w * (a5 + 2.0 * b5 + 2.0 * c5 + d5)
    return x, xd, th, thd, l, ld


@njit(cache=True, inline="always", error_model="numpy")
def _inputs(i, u, y, pp, p, c) -> None:
    """Crane ``i``'s parameters ``p`` and held commands ``c`` (trolley, hoist)."""
    p[0], p[1], p[2], p[3] = pp[G], pp[DAMPING], pp[MASS], pp[TROLLEY_MASS]
    p[4], p[5], p[6] = pp[FRICTION], pp[TAU], pp[HTAU]
    c[0] = trolley_command(clip_action(u[i, 0]), y[i, 1], pp)
    c[1] = hoist_command(clip_action(u[i, 1]), y[i, 4], y[i, 5], pp)


@njit(cache=True, inline="always", error_model="numpy")
def _check(x, xd, th, thd, l, ld, pp) -> tuple[float, bool]:
    """A crane's new state's swing amplitude and whether it passes the divergence and
    model-range check (finite, and ``HoistPlant.out_of_model``)."""
    finite = (
        (abs(x) < math.inf)
        & (abs(xd) < math.inf)
        & (abs(th) < math.inf)
        & (abs(thd) < math.inf)
        & (abs(l) < math.inf)
        & (abs(ld) < math.inf)
    )
    amplitude = pendulum.amplitude(th, thd, l, pp[G]) if finite else 0.0
    return amplitude, finite and amplitude < math.pi / 2 and l >= pp[LENGTH_LO] and l <= pp[LENGTH_HI]


@njit(cache=True, inline="always", error_model="numpy")
def _book(i, x, xd, th, thd, l, ld, amplitude, y, target, counts, episode, task, out, obs) -> None:
    """Crane ``i``'s new state, bookkeeping and observation, after its check passed."""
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
    trolley, hoist = params[0, TROLLEY_DRIVE], params[0, HOIST_DRIVE]
    if n < STAGE_LOOPS:
        for i in range(n):
            pp = row_params(params, i)
            cx = trolley_command(clip_action(u[i, 0]), y[i, 1], pp)
            ch = hoist_command(clip_action(u[i, 1]), y[i, 4], y[i, 5], pp)
            x, xd, th, thd, l, ld = _rk4_one(
                y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4], y[i, 5],
                cx, ch, force[i, 0], force[i, 2], trolley, hoist, pp, sub, h,
            )  # fmt: skip
            amplitude, ok = _check(x, xd, th, thd, l, ld, pp)
            if not ok:
                bad[0], bad[1], bad[2], bad[3], bad[4], bad[5] = x, xd, th, thd, l, ld
                return i
            _book(i, x, xd, th, thd, l, ld, amplitude, y, target, counts, episode, task, out, obs)
        return OK
    # A batch: the state after the period, and each crane's inputs to it, as arrays.
    s, p, c, f = np.empty((6, n)), np.empty((N_PARAMS, n)), np.empty((2, n)), np.empty((2, n))
    for i in range(n):
        _inputs(i, u, y, row_params(params, i), p[:, i], c[:, i])
        f[0, i], f[1, i] = force[i, 0], force[i, 2]
        for q in range(6):
            s[q, i] = y[i, q]
    _rk4_stages(s, c, f, trolley, hoist, p, sub, h)
    # Two passes: every crane's check (no early exit in the loop), then the bookkeeping of the
    # cranes before the first that failed (a loop with an exit in it costs more).
    amplitude = np.empty(n)
    first = n
    for i in range(n):
        amplitude[i], ok = _check(s[0, i], s[1, i], s[2, i], s[3, i], s[4, i], s[5, i], row_params(params, i))
        first = min(first, n if ok else i)
    for i in range(first):
        _book(
            i,
            s[0, i],
            s[1, i],
            s[2, i],
            s[3, i],
            s[4, i],
            s[5, i],
            amplitude[i],
            y,
            target,
            counts,
            episode,
            task,
            out,
            obs,
        )
    if first < n:
        for q in range(6):
            bad[q] = s[q, first]
        return first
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
