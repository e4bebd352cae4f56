r"""The 1D crane's compiled step (:class:`~crane_gym.models.crane1d.Crane1DPlant`), each drive.

The reference is :mod:`crane_gym.models.crane1d` and :mod:`crane_gym.models.drives` stepped
by :class:`~crane_gym.envs.transfer_core.TransferCore`; this is the same arithmetic in the
same order but for the sine and cosine (:data:`SINCOS`), so it agrees with it to rounding
(``tests/test_fast_path.py``: states within 1e-10 over its episodes, every flag the same).
A batch is integrated stage by stage over all its cranes (:func:`_rk4_stages`), which
LLVM vectorizes; a crane's result is the same in a batch of any size.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crane_gym.fast import pendulum
from crane_gym.fast.drive import ACCELERATION, CODES, VELOCITY, drive_acceleration, trolley_command
from crane_gym.fast.transfer import (
    BAD_ACTION,
    OBSERVE_TIME,
    OK,
    book,
    clip_action,
    holding,
    row_params,
    time_fraction,
)
from crane_gym.fast.trig import sincos

#: The sine and cosine the kernel uses: the branch-free polynomial of
#: :mod:`crane_gym.fast.trig` (within 1 ulp of the C library's, which the numpy reference
#: calls), so its states agree with the reference's to rounding, not bit for bit.
SINCOS = "polynomial"

#: Drive codes of :data:`PARAM_FIELDS`' ``drive``.
DRIVE_CODES = {name: CODES[name] for name in ("acceleration", "velocity", "force")}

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
    xd: float,
    th: float,
    thd: float,
    cmd: float,
    fx: float,
    fz: float,
    code: float,
    g: float,
    l: float,
    b: float,
    m: float,
    M: float,
    friction: float,
    tau: float,
) -> tuple[float, float, float, float]:
    """``d/dt [x, x', theta, theta']`` under the held command (``Crane1DPlant.derivative``
    or ``derivative_forced`` with the drive's acceleration), without a branch: every
    drive's acceleration is computed and the crane's picked (``code``, the drive's, is the same for
    every crane of a batch), and the external force's terms are added as they are (zeros
    without a force), so a loop over cranes of it vectorizes."""
    s, c = sincos(th)
    velocity = drive_acceleration(VELOCITY, cmd, xd, tau)
    by_force = pendulum.trolley_by_force(cmd, xd, s, c, thd, l, 0.0, b, g, m, M, friction, fx, fz)
    a = cmd if code == ACCELERATION else (velocity if code == VELOCITY else by_force)
    return xd, a, thd, pendulum.swing(a, s, c, thd, l, 0.0, b, g, m, fx, fz)


@njit(cache=True, inline="always", error_model="numpy")
def command(u: float, xd: float, hold: bool, pp: np.ndarray) -> float:
    """The drive's held command (``Drive.command``, or ``Drive.brake`` while holding)."""
    return trolley_command(pp[DRIVE], u, xd, hold, pp[DT], pp[AMAX], pp[VMAX], pp[FMAX])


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


#: Batches of at least this many cranes are integrated stage by stage over all cranes
#: (:func:`_rk4_stages`, which vectorizes); smaller ones crane by crane (:func:`_rk4_one`,
#: without the arrays' allocations). Both do each crane's arithmetic in the same order,
#: so a crane's result does not depend on the batch it is stepped in.
STAGE_LOOPS = 16


@njit(cache=True, inline="always", error_model="numpy")
def _rk4_one(x, xd, th, thd, cmd, fx, fz, drive, g, l, b, m, M, fr, tau, sub, h):
    """One crane's RK4 over the period."""
    half = 0.5 * h
    w = h / 6.0
    for _ in range(sub):
        a0, a1, a2, a3 = derivative(xd, th, thd, cmd, fx, fz, drive, g, l, b, m, M, fr, tau)
        b0, b1, b2, b3 = derivative(
            xd + half * a1, th + half * a2, thd + half * a3, cmd, fx, fz, drive, g, l, b, m, M, fr, tau
        )
        c0, c1, c2, c3 = derivative(
            xd + half * b1, th + half * b2, thd + half * b3, cmd, fx, fz, drive, g, l, b, m, M, fr, tau
        )
        d0, d1, d2, d3 = derivative(
            xd + h * c1, th + h * c2, thd + h * c3, cmd, fx, fz, drive, g, l, b, m, M, fr, tau
        )
        x = x + w * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
        xd = xd + w * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        th = th + w * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
        thd = thd + w * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
    return x, xd, th, thd


@njit(cache=True, error_model="numpy", nogil=True)
def _rk4_stages(x, xd, th, thd, cmd, fx, fz, drive, p, sub, h):
    """Every crane's RK4 over the period in place, each stage a loop over cranes (the
    arrays' structure; branch-free, so LLVM vectorizes it across cranes)."""
    n = x.size
    half = 0.5 * h
    w = h / 6.0
    g, l, b, m, M, fr, tau = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    k = np.empty((4, 4, n))
    for _ in range(sub):
        for i in range(n):
            k[0, 0, i], k[0, 1, i], k[0, 2, i], k[0, 3, i] = derivative(
                xd[i], th[i], thd[i], cmd[i], fx[i], fz[i], drive, g[i], l[i], b[i], m[i], M[i], fr[i], tau[i]
            )
        for j in range(1, 4):
            step_h = h if j == 3 else half
            for i in range(n):
                k[j, 0, i], k[j, 1, i], k[j, 2, i], k[j, 3, i] = derivative(
                    xd[i] + step_h * k[j - 1, 1, i],
                    th[i] + step_h * k[j - 1, 2, i],
                    thd[i] + step_h * k[j - 1, 3, i],
                    cmd[i],
                    fx[i],
                    fz[i],
                    drive,
                    g[i],
                    l[i],
                    b[i],
                    m[i],
                    M[i],
                    fr[i],
                    tau[i],
                )
        for i in range(n):
            x[i] = x[i] + w * (k[0, 0, i] + 2.0 * k[1, 0, i] + 2.0 * k[2, 0, i] + k[3, 0, i])
            xd[i] = xd[i] + w * (k[0, 1, i] + 2.0 * k[1, 1, i] + 2.0 * k[2, 1, i] + k[3, 1, i])
            th[i] = th[i] + w * (k[0, 2, i] + 2.0 * k[1, 2, i] + 2.0 * k[2, 2, i] + k[3, 2, i])
            thd[i] = thd[i] + w * (k[0, 3, i] + 2.0 * k[1, 3, i] + 2.0 * k[2, 3, i] + k[3, 3, i])


@njit(cache=True, inline="always", error_model="numpy")
def _check(x, xd, th, thd, g, l) -> tuple[float, bool]:
    """A crane's new state's swing amplitude and whether it passes the divergence and
    model-range check (finite, amplitude below 90 deg)."""
    amplitude = pendulum.amplitude(th, thd, l, g)
    finite = (abs(x) < math.inf) & (abs(xd) < math.inf) & (abs(th) < math.inf) & (abs(thd) < math.inf)
    return amplitude, finite & (amplitude < math.pi / 2)


@njit(cache=True, inline="always", error_model="numpy")
def _book(i, x, xd, th, thd, amplitude, l, y, target, counts, episode, task, out, obs, observe_time) -> None:
    """Crane ``i``'s new state, bookkeeping (:func:`crane_gym.fast.transfer.book`) and
    observation, after its check passed."""
    y[i, 0], y[i, 1], y[i, 2], y[i, 3] = x, xd, th, thd
    error = x - target[i, 0]
    book(i, math.sqrt(error * error), math.sqrt(xd * xd), abs(th), amplitude, l, counts, episode, task, out)
    obs[i, 0] = error
    obs[i, 1] = xd
    obs[i, 2] = th
    obs[i, 3] = thd
    obs[i, 4] = l
    if observe_time:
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
    drive = params[0, DRIVE]
    observe_time = task[OBSERVE_TIME] != 0.0
    if n < STAGE_LOOPS:
        for i in range(n):
            pp = row_params(params, i)
            cmd = command(clip_action(u[i, 0]), y[i, 1], holding(i, counts, episode, dt), pp)
            x, xd, th, thd = _rk4_one(
                y[i, 0], y[i, 1], y[i, 2], y[i, 3], cmd, force[i, 0], force[i, 2], drive,
                pp[G], pp[L], pp[BETA], pp[MASS], pp[TROLLEY_MASS], pp[FRICTION], pp[TAU], sub, h,
            )  # fmt: skip
            amplitude, ok = _check(x, xd, th, thd, pp[G], pp[L])
            if not ok:
                bad[0], bad[1], bad[2], bad[3] = x, xd, th, thd
                return i
            _book(
                i, x, xd, th, thd, amplitude, pp[L], y, target, counts, episode, task, out, obs, observe_time
            )
        return OK
    # A batch: the state after the period, and each crane's inputs to it, as arrays.
    x, xd, th, thd = y[:, 0].copy(), y[:, 1].copy(), y[:, 2].copy(), y[:, 3].copy()
    p = np.empty((7, n))  # g, l, b, m, M, friction, tau
    cmd, fx, fz = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        pp = row_params(params, i)
        p[0, i], p[1, i], p[2, i], p[3, i] = pp[G], pp[L], pp[BETA], pp[MASS]
        p[4, i], p[5, i], p[6, i] = pp[TROLLEY_MASS], pp[FRICTION], pp[TAU]
        fx[i], fz[i] = force[i, 0], force[i, 2]
        cmd[i] = command(clip_action(u[i, 0]), xd[i], holding(i, counts, episode, dt), pp)
    _rk4_stages(x, xd, th, thd, cmd, fx, fz, drive, p, sub, h)
    # Two passes: every crane's check (no early exit in the loop), then the bookkeeping of the
    # cranes before the first that failed (a loop with an exit in it costs twice as much).
    amplitude = np.empty(n)
    first = n
    for i in range(n):
        amplitude[i], ok = _check(x[i], xd[i], th[i], thd[i], p[0, i], p[1, i])
        first = min(first, n if ok else i)
    for i in range(first):
        _book(
            i,
            x[i],
            xd[i],
            th[i],
            thd[i],
            amplitude[i],
            p[1, i],
            y,
            target,
            counts,
            episode,
            task,
            out,
            obs,
            observe_time,
        )
    if first < n:
        bad[0], bad[1], bad[2], bad[3] = x[first], xd[first], th[first], thd[first]
        return first
    return OK


def supports(core) -> bool:
    """Every 1D crane drive steps here (the analytic backend)."""
    return core.drives[0].name in DRIVE_CODES
