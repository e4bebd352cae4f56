r"""The 2D crane's compiled step (:class:`~crane_gym.models.crane2d.Crane2DPlant`), the
``"acceleration"``, ``"velocity"`` and ``"force"`` drives (the same drive on both axes;
the force drive through ``Crane2DPlant.derivative_forced``: the swing at zero pivot
acceleration, the payload's acceleration of ``payload_acceleration``, and
``plane_forced_accelerations``).

The reference is :mod:`crane_gym.models.crane2d` (``swing_accelerations``,
``state_derivative``, ``external_swing_accelerations``, ``swing_amplitude``,
``swing_angle``, ``Crane2DPlant.out_of_model`` and ``observe``) and
:mod:`crane_gym.models.drives` stepped by
:class:`~crane_gym.envs.transfer_core.TransferCore` (``command``, ``derivative``,
``step_reference``) through :func:`crane_gym.models.integrators.rk4`; this is the same
arithmetic in the same order but for the sine and cosine (:data:`SINCOS`), so
it agrees with it to rounding (``tests/test_fast_path.py``: states within 1e-10 over its
episodes, every flag the same). A batch is integrated stage by stage over all its cranes
(:func:`_rk4_stages`, which LLVM vectorizes); a crane's result is the same in a batch of any
size. The swing amplitude's ``arcsin`` and the swing angle's ``arccos`` are the C
library's, which may differ from numpy's by an ulp: those values only enter the reward and
the info, never the motion.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crane_gym.fast import spherical
from crane_gym.fast.drive import ACCELERATION, CODES, FORCE, VELOCITY, drive_acceleration, trolley_command
from crane_gym.fast.rk4 import combine, later_input, second_input
from crane_gym.fast.spherical import by_force, swing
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
from crane_gym.models.crane2d import BETA_LIMIT
from crane_gym.models.drives import same_drive

#: The sine and cosine (of the motion and the swing's signals): the branch-free polynomial of
#: :mod:`crane_gym.fast.trig` (within 1 ulp of the C library's, which the reference calls).
SINCOS = "polynomial"

#: Drive codes of :data:`PARAM_FIELDS`' ``drive``.
DRIVE_CODES = {name: CODES[name] for name in ("acceleration", "velocity", "force")}

#: The parameters the kernel reads, in order.
PARAM_FIELDS = (
    "gravity",
    "rope_length",
    "damping_rate",
    "payload_mass",
    "max_speed",
    "max_accel",
    "servo_time_constant",
    "drive",
    "dt",
    "substeps",
    "beta_limit",
    "mass_x",
    "mass_y",
    "trolley_friction",
    "max_force",
)
G, L, BETA, MASS, VMAX, AMAX, TAU, DRIVE, DT, SUBSTEPS, BETA_MAX, MX, MY, FRICTION, FMAX = range(
    len(PARAM_FIELDS)
)


def params_vector(core) -> np.ndarray:
    """:data:`PARAM_FIELDS` of a core's plant, drive and period."""
    p = core.params
    drive = core.drives[0]
    plant = core.plant
    return np.array(
        [
            p.gravity,
            p.rope_length,
            p.damping_rate,
            p.payload_mass,
            p.max_speed,
            p.max_accel,
            p.servo_time_constant,
            DRIVE_CODES[drive.name],
            core.dt,
            core.substeps,
            BETA_LIMIT,
            plant.axis_mass("x"),
            plant.axis_mass("y"),
            p.trolley_friction,
            p.max_force,
        ]
    )


@njit(cache=True, inline="always", error_model="numpy")
def derivative(
    xd: float,
    yd: float,
    a: float,
    ad: float,
    b: float,
    bd: float,
    cmd_x: float,
    cmd_y: float,
    fx: float,
    fy: float,
    fz: float,
    drive: float,
    g: float,
    l: float,
    damping: float,
    m: float,
    mx: float,
    my: float,
    friction: float,
    tau: float,
    one: bool,
) -> tuple[float, float, float, float, float, float, float, float]:
    """``d/dt [x, x', y, y', alpha, alpha', beta, beta']`` under the held commands:
    ``Drive.acceleration`` of each axis into ``Crane2DPlant.derivative``
    (``state_derivative``, ``swing_accelerations``, ``external_swing_accelerations``), or
    the forces through ``Crane2DPlant.derivative_forced`` (:func:`by_force`). Crane by crane
    (``one``) only the crane's drive is computed; in a loop over cranes every drive's is
    computed and the crane's picked, so the loop has no branch (``drive`` is the same for
    every crane of a batch). Both give the same values."""
    sa, ca = sincos(a)
    sb, cb = sincos(b)
    if one:
        if drive == FORCE:
            ax, ay = by_force(
                xd, yd, sa, ca, sb, cb, ad, bd, cmd_x, cmd_y, fx, fy, fz, g, l, damping, m, mx, my, friction
            )
        elif drive == VELOCITY:  # ServoDrive.acceleration
            ax, ay = (
                drive_acceleration(VELOCITY, cmd_x, xd, tau),
                drive_acceleration(VELOCITY, cmd_y, yd, tau),
            )
        else:
            ax, ay = cmd_x, cmd_y
    else:
        force_x, force_y = by_force(
            xd, yd, sa, ca, sb, cb, ad, bd, cmd_x, cmd_y, fx, fy, fz, g, l, damping, m, mx, my, friction
        )
        servo_x, servo_y = (
            drive_acceleration(VELOCITY, cmd_x, xd, tau),
            drive_acceleration(VELOCITY, cmd_y, yd, tau),
        )
        ax = cmd_x if drive == ACCELERATION else (servo_x if drive == VELOCITY else force_x)
        ay = cmd_y if drive == ACCELERATION else (servo_y if drive == VELOCITY else force_y)
    add, bdd = swing(ax, ay, sa, ca, sb, cb, ad, bd, fx, fy, fz, g, l, damping, m)
    return xd, ax, yd, ay, ad, add, bd, bdd


@njit(cache=True, inline="always", error_model="numpy")
def command(u: float, qd: float, hold: bool, pp: np.ndarray) -> float:
    """One axis's held command (``Drive.command``, or ``Drive.brake`` while holding)."""
    return trolley_command(pp[DRIVE], u, qd, hold, pp[DT], pp[AMAX], pp[VMAX], pp[FMAX])


@njit(cache=True, error_model="numpy", nogil=True)
def observe(y, target, counts, episode, params, task, obs) -> None:
    """Observations of every crane (``TransferCore.observe``, ``Crane2DPlant.observe``)."""
    for i in range(y.shape[0]):
        pp = row_params(params, i)
        obs[i, 0] = y[i, 0] - target[i, 0]
        obs[i, 1] = y[i, 2] - target[i, 1]
        obs[i, 2] = y[i, 1]
        obs[i, 3] = y[i, 3]
        obs[i, 4] = y[i, 4]
        obs[i, 5] = y[i, 5]
        obs[i, 6] = y[i, 6]
        obs[i, 7] = y[i, 7]
        obs[i, 8] = pp[L]
        if task[OBSERVE_TIME] != 0.0:
            obs[i, 9] = time_fraction(i, counts, task)


@njit(cache=True, inline="always", error_model="numpy")
def finish_row(i, x, xd, yy, yd, a, ad, b, bd, cos_ab, amplitude, l, target, counts, episode, task, out, obs):
    """Crane ``i``'s bookkeeping and observation after its step (``step_reference``'s
    signals, :func:`~crane_gym.fast.transfer.book`, ``Crane2DPlant.observe``), from its
    new state and ``cos_ab = cos(alpha) cos(beta)``; shared with the gantry's kernel."""
    ex = x - target[i, 0]
    ey = yy - target[i, 1]
    angle = spherical.angle(cos_ab, 1.0)
    speed = math.sqrt(xd * xd + yd * yd)
    book(i, math.sqrt(ex * ex + ey * ey), speed, angle, amplitude, l, counts, episode, task, out)
    obs[i, 0] = ex
    obs[i, 1] = ey
    obs[i, 2] = xd
    obs[i, 3] = yd
    obs[i, 4] = a
    obs[i, 5] = ad
    obs[i, 6] = b
    obs[i, 7] = bd
    obs[i, 8] = l
    if task[OBSERVE_TIME] != 0.0:
        obs[i, 9] = time_fraction(i, counts, task)


#: Batches of at least this many cranes are integrated stage by stage over all cranes
#: (:func:`_rk4_stages`, which vectorizes); smaller ones crane by crane (:func:`_rk4_one`).
#: Both do each crane's arithmetic in the same order, so a crane's result does not depend on
#: the batch it is stepped in.
STAGE_LOOPS = 16
#: Rows of the per-crane parameter block of :func:`_rk4_stages`.
N_PARAMS = 8


@njit(cache=True, inline="always", error_model="numpy")
def _rk4_one(x, xd, yy, yd, a, ad, b, bd, cx, cy, fx, fy, fz, drive, pp, sub, h):
    """One crane's RK4 over the period, in registers; its new state."""
    half = 0.5 * h
    w = h / 6.0
    g, l, dmp, m, mx, my, fr, tau = pp[G], pp[L], pp[BETA], pp[MASS], pp[MX], pp[MY], pp[FRICTION], pp[TAU]
    for _ in range(sub):
        k1 = derivative(xd, yd, a, ad, b, bd, cx, cy, fx, fy, fz, drive, g, l, dmp, m, mx, my, fr, tau, True)
        k2 = derivative(
            xd + half * k1[1], yd + half * k1[3], a + half * k1[4], ad + half * k1[5], b + half * k1[6],
            bd + half * k1[7], cx, cy, fx, fy, fz, drive, g, l, dmp, m, mx, my, fr, tau, True,
        )  # fmt: skip
        k3 = derivative(
            xd + half * k2[1], yd + half * k2[3], a + half * k2[4], ad + half * k2[5], b + half * k2[6],
            bd + half * k2[7], cx, cy, fx, fy, fz, drive, g, l, dmp, m, mx, my, fr, tau, True,
        )  # fmt: skip
        k4 = derivative(
            xd + h * k3[1], yd + h * k3[3], a + h * k3[4], ad + h * k3[5], b + h * k3[6],
            bd + h * k3[7], cx, cy, fx, fy, fz, drive, g, l, dmp, m, mx, my, fr, tau, True,
        )  # fmt: skip
        x = x + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        xd = xd + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        yy = yy + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
        yd = yd + w * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
        a = a + w * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])
        ad = ad + w * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5])
        b = b + w * (k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6])
        bd = bd + w * (k1[7] + 2.0 * k2[7] + 2.0 * k3[7] + k4[7])
    return x, xd, yy, yd, a, ad, b, bd


@njit(cache=True, inline="always", error_model="numpy")
def _derive(k, j, i, xd, yd, a, ad, b, bd, c, f, drive, p) -> None:
    """Stage ``j``'s accelerations of crane ``i`` into ``k[j, :, i]`` (x'', y'', alpha'',
    beta''): four stores, so the loop over cranes around it vectorizes."""
    d = derivative(
        xd, yd, a, ad, b, bd, c[0, i], c[1, i], f[0, i], f[1, i], f[2, i], drive,
        p[0, i], p[1, i], p[2, i], p[3, i], p[4, i], p[5, i], p[6, i], p[7, i], False,
    )  # fmt: skip
    k[j, 0, i], k[j, 1, i], k[j, 2, i], k[j, 3, i] = d[1], d[3], d[5], d[7]


@njit(cache=True, error_model="numpy", nogil=True)
def _rk4_stages(s, c, f, drive, p, sub, h):
    """Every crane's RK4 over the period in place (``s`` (8, n), ``c`` (2, n), ``f`` (3, n),
    ``p`` (N_PARAMS, n)), each stage a loop over cranes (branch-free inside, so LLVM
    vectorizes it across cranes). Only the stages' accelerations are kept; a stage's
    velocities are recomputed from them (``v + h_j a_{j-1}``, the same operations as
    :func:`_rk4_one`'s, so the same values)."""
    n = s.shape[1]
    half = 0.5 * h
    k = np.empty((4, 4, n))
    for _ in range(sub):
        for i in range(n):
            _derive(k, 0, i, s[1, i], s[3, i], s[4, i], s[5, i], s[6, i], s[7, i], c, f, drive, p)
        for i in range(n):
            _, xd = second_input(s, k, 0, i, half)
            _, yd = second_input(s, k, 1, i, half)
            a, ad = second_input(s, k, 2, i, half)
            b, bd = second_input(s, k, 3, i, half)
            _derive(k, 1, i, xd, yd, a, ad, b, bd, c, f, drive, p)
        for j in range(2, 4):
            step_h = h if j == 3 else half
            for i in range(n):
                _, xd = later_input(s, k, j, 0, i, half, step_h)
                _, yd = later_input(s, k, j, 1, i, half, step_h)
                a, ad = later_input(s, k, j, 2, i, half, step_h)
                b, bd = later_input(s, k, j, 3, i, half, step_h)
                _derive(k, j, i, xd, yd, a, ad, b, bd, c, f, drive, p)
        for i in range(n):
            combine(s, k, i, 4, half, h)


@njit(cache=True, inline="always", error_model="numpy")
def _check(s, pp) -> tuple[float, float, bool]:
    """A crane's new state ``s`` (8 values): its swing amplitude, ``cos(alpha) cos(beta)``
    and whether it passes the divergence and model-range check (finite, and
    ``Crane2DPlant.out_of_model``: an amplitude below 90 deg, ``|beta| < BETA_LIMIT``)."""
    finite = True
    for q in range(8):
        finite &= abs(s[q]) < math.inf
    ca, cb = sincos(s[4])[1], sincos(s[6])[1]
    amplitude = spherical.amplitude(ca, s[5], cb, s[7], pp[L], pp[G]) if finite else 0.0
    return amplitude, ca * cb, finite and amplitude < math.pi / 2 and abs(s[6]) < pp[BETA_MAX]


@njit(cache=True, inline="always", error_model="numpy")
def _book(i, s, amplitude, cos_ab, l, y, target, counts, episode, task, out, obs) -> None:
    """Crane ``i``'s new state, bookkeeping and observation, after its check passed."""
    for q in range(8):
        y[i, q] = s[q]
    finish_row(
        i, s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], cos_ab, amplitude, l,
        target, counts, episode, task, out, obs,
    )  # fmt: skip


@njit(cache=True, inline="always", error_model="numpy")
def _inputs(i, u, y, force, counts, episode, dt, pp, p, c, f) -> None:
    """Crane ``i``'s parameters ``p``, held commands ``c`` and force ``f`` for the period."""
    p[0], p[1], p[2], p[3] = pp[G], pp[L], pp[BETA], pp[MASS]
    p[4], p[5], p[6], p[7] = pp[MX], pp[MY], pp[FRICTION], pp[TAU]
    hold = holding(i, counts, episode, dt)
    c[0] = command(clip_action(u[i, 0]), y[i, 1], hold, pp)
    c[1] = command(clip_action(u[i, 1]), y[i, 3], hold, pp)
    f[0], f[1], f[2] = force[i, 0], force[i, 1], force[i, 2]


@njit(cache=True, error_model="numpy", nogil=True)
def step(y, target, u, force, counts, episode, params, task, out, obs, bad) -> int:
    """One control period of every crane (``TransferCore.step_reference``): command, RK4,
    divergence check, bookkeeping (:func:`crane_gym.fast.transfer.book`) and observation.
    Returns :data:`~crane_gym.fast.transfer.OK`, ``BAD_ACTION`` (a non-finite action;
    nothing stepped) or the index of the first crane whose step diverged (its new state in
    ``bad``; cranes before it have stepped)."""
    n = y.shape[0]
    for i in range(n):
        if not ((abs(u[i, 0]) < math.inf) & (abs(u[i, 1]) < math.inf)):
            return BAD_ACTION
    dt = params[0, DT]
    sub = int(params[0, SUBSTEPS])
    h = dt / sub
    drive = params[0, DRIVE]
    if n < STAGE_LOOPS:
        for i in range(n):
            pp = row_params(params, i)
            hold = holding(i, counts, episode, dt)
            cx = command(clip_action(u[i, 0]), y[i, 1], hold, pp)
            cy = command(clip_action(u[i, 1]), y[i, 3], hold, pp)
            new = _rk4_one(
                y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4], y[i, 5], y[i, 6], y[i, 7],
                cx, cy, force[i, 0], force[i, 1], force[i, 2], drive, pp, sub, h,
            )  # fmt: skip
            amplitude, cos_ab, ok = _check(new, pp)
            if not ok:
                for q in range(8):
                    bad[q] = new[q]
                return i
            _book(i, new, amplitude, cos_ab, pp[L], y, target, counts, episode, task, out, obs)
        return OK
    # A batch: the state after the period, and each crane's inputs to it, as arrays.
    s, p, c, f = np.empty((8, n)), np.empty((N_PARAMS, n)), np.empty((2, n)), np.empty((3, n))
    for i in range(n):
        pp = row_params(params, i)
        _inputs(i, u, y, force, counts, episode, dt, pp, p[:, i], c[:, i], f[:, i])
        for q in range(8):
            s[q, i] = y[i, q]
    _rk4_stages(s, c, f, drive, p, sub, h)
    # Two passes: every crane's check (no early exit in the loop), then the bookkeeping of the
    # cranes before the first that failed (a loop with an exit in it costs more).
    amplitude, cos_ab = np.empty(n), np.empty(n)
    first = n
    for i in range(n):
        amplitude[i], cos_ab[i], ok = _check(s[:, i], row_params(params, i))
        first = min(first, n if ok else i)
    for i in range(first):
        _book(i, s[:, i], amplitude[i], cos_ab[i], p[1, i], y, target, counts, episode, task, out, obs)
    if first < n:
        for q in range(8):
            bad[q] = s[q, first]
        return first
    return OK


def supports(core) -> bool:
    """Both drives of the 2D crane step here, the same one on both axes (the analytic
    backend)."""
    drive = same_drive(core.drives)
    return drive is not None and drive.name in DRIVE_CODES
