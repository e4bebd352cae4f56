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
arithmetic in the same order, one crane at a time in registers, so states and observations
are bit-identical to it (``tests/test_fast_path.py``). The swing amplitude's ``arcsin`` and
the swing angle's ``arccos`` are the C library's, which may differ from numpy's by an ulp:
those values only enter the reward and the info, never the motion.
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
from crane_gym.models.crane2d import BETA_LIMIT
from crane_gym.models.drives import same_drive

#: Drive codes of :data:`PARAM_FIELDS`' ``drive``.
ACCELERATION, VELOCITY, FORCE = 0.0, 1.0, 2.0
DRIVE_CODES = {"acceleration": ACCELERATION, "velocity": VELOCITY, "force": FORCE}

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
def swing(
    ax: float,
    ay: float,
    sa: float,
    ca: float,
    sb: float,
    cb: float,
    ad: float,
    bd: float,
    fx: float,
    fy: float,
    fz: float,
    pushed: bool,
    pp: np.ndarray,
) -> tuple[float, float]:
    """``(alpha'', beta'')`` for pivot accelerations ``ax``, ``ay`` (``swing_accelerations``,
    plus ``external_swing_accelerations`` when ``pushed``)."""
    g, l, damping = pp[G], pp[L], pp[BETA]
    k = 2.0 * 0.0 / l + damping  # (2 l' / l + beta_d) at l' = 0
    add = (ax * ca - g * sa + 2.0 * l * sb * ad * bd) / (l * cb) - k * ad
    bdd = (ay * cb - ax * sa * sb - g * ca * sb - l * sb * cb * (ad * ad)) / l - k * bd
    if pushed:
        ml = pp[MASS] * l
        add += (-fx * ca + fz * sa) / (ml * cb)
        bdd += (fx * sa * sb - fy * cb + fz * ca * sb) / ml
    return add, bdd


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
    pushed: bool,
    pp: np.ndarray,
) -> tuple[float, float, float, float, float, float, float, float]:
    """``d/dt [x, x', y, y', alpha, alpha', beta, beta']`` under the held commands:
    ``Drive.acceleration`` of each axis into ``Crane2DPlant.derivative``
    (``state_derivative``, ``swing_accelerations``, plus ``external_swing_accelerations``
    when ``pushed``), or the forces through ``Crane2DPlant.derivative_forced``."""
    sa, ca = math.sin(a), math.cos(a)
    sb, cb = math.sin(b), math.cos(b)
    if pp[DRIVE] == ACCELERATION:
        ax, ay = cmd_x, cmd_y
    elif pp[DRIVE] == VELOCITY:  # ServoDrive.acceleration
        ax = (cmd_x - xd) / pp[TAU]
        ay = (cmd_y - yd) / pp[TAU]
    else:
        # The payload's acceleration at zero pivot acceleration (payload_acceleration with
        # l' = l'' = 0: l times u's second derivative), then the 2x2 system.
        add0, bdd0 = swing(0.0, 0.0, sa, ca, sb, cb, ad, bd, fx, fy, fz, pushed, pp)
        l, m = pp[L], pp[MASS]
        px = l * (
            -ca * cb * add0
            + sa * sb * bdd0
            + sa * cb * (ad * ad)
            + 2.0 * ca * sb * ad * bd
            + sa * cb * (bd * bd)
        )
        py = l * (-cb * bdd0 + sb * (bd * bd))
        wx = sa * cb
        wy = sb
        rx = cmd_x - pp[FRICTION] * xd - m * px
        ry = cmd_y - pp[FRICTION] * yd - m * py
        if pushed:
            rx = rx + fx
            ry = ry + fy
        a11 = pp[MX] + m * wx * wx
        a22 = pp[MY] + m * wy * wy
        a12 = m * wx * wy
        det = a11 * a22 - a12 * a12
        ax = (rx * a22 - a12 * ry) / det
        ay = (a11 * ry - a12 * rx) / det
    add, bdd = swing(ax, ay, sa, ca, sb, cb, ad, bd, fx, fy, fz, pushed, pp)
    return xd, ax, yd, ay, ad, add, bd, bdd


@njit(cache=True, inline="always", error_model="numpy")
def command(u: float, qd: float, hold: bool, pp: np.ndarray) -> float:
    """One axis's held command (``Drive.command``, or ``Drive.brake`` while holding)."""
    dt = pp[DT]
    if pp[DRIVE] == ACCELERATION:
        if hold:
            return min(max(-qd / dt, -pp[AMAX]), pp[AMAX])
        lo = (-pp[VMAX] - qd) / dt
        hi = (pp[VMAX] - qd) / dt
        return min(max(u * pp[AMAX], min(lo, 0.0)), max(hi, 0.0))
    if pp[DRIVE] == FORCE:
        return u * pp[FMAX]
    return 0.0 if hold else u * pp[VMAX]


@njit(cache=True, inline="always", error_model="numpy")
def amplitude_of(a: float, ad: float, b: float, bd: float, pp: np.ndarray) -> float:
    """The swing amplitude (``crane2d.swing_amplitude`` through ``swing_energy_rate``)."""
    cb = math.cos(b)
    height = 1.0 - math.cos(a) * cb
    speed2 = (cb * cb) * (ad * ad) + bd * bd
    half = 0.5 * height + pp[L] * speed2 / (4.0 * pp[G])
    return 2.0 * math.asin(math.sqrt(min(half, 1.0)))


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
    angle = math.acos(min(max(cos_ab, -1.0), 1.0))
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


@njit(cache=True, error_model="numpy", nogil=True)
def step(y, target, u, force, counts, episode, params, task, out, obs, bad) -> int:
    """One control period of every crane (``TransferCore.step_reference``): command, RK4,
    divergence check (not finite, or ``Crane2DPlant.out_of_model``: an amplitude of 90 deg
    or more, or ``|beta| >= BETA_LIMIT``), bookkeeping
    (:func:`crane_gym.fast.transfer.book`) and observation. Returns
    :data:`~crane_gym.fast.transfer.OK`, ``BAD_ACTION`` (a non-finite action; nothing
    stepped) or the index of the first crane whose step diverged (its new state in
    ``bad``; cranes before it have stepped)."""
    n = y.shape[0]
    for i in range(n):
        if not ((abs(u[i, 0]) < math.inf) & (abs(u[i, 1]) < math.inf)):
            return BAD_ACTION
    # The reference adds the force's terms for every crane when any crane has a force.
    pushed = False
    for i in range(n):
        pushed |= forced(force, i)
    dt = params[0, DT]
    sub = int(params[0, SUBSTEPS])
    h = dt / sub
    half = 0.5 * h
    w = h / 6.0
    for i in range(n):
        pp = row_params(params, i)
        l = pp[L]
        x, xd, yy, yd = y[i, 0], y[i, 1], y[i, 2], y[i, 3]
        a, ad, b, bd = y[i, 4], y[i, 5], y[i, 6], y[i, 7]
        fx, fy, fz = force[i, 0], force[i, 1], force[i, 2]
        hold = holding(i, counts, episode, dt)
        cx = command(clip_action(u[i, 0]), xd, hold, pp)
        cy = command(clip_action(u[i, 1]), yd, hold, pp)
        for _ in range(sub):
            k1 = derivative(xd, yd, a, ad, b, bd, cx, cy, fx, fy, fz, pushed, pp)
            k2 = derivative(
                xd + half * k1[1],
                yd + half * k1[3],
                a + half * k1[4],
                ad + half * k1[5],
                b + half * k1[6],
                bd + half * k1[7],
                cx,
                cy,
                fx,
                fy,
                fz,
                pushed,
                pp,
            )
            k3 = derivative(
                xd + half * k2[1],
                yd + half * k2[3],
                a + half * k2[4],
                ad + half * k2[5],
                b + half * k2[6],
                bd + half * k2[7],
                cx,
                cy,
                fx,
                fy,
                fz,
                pushed,
                pp,
            )
            k4 = derivative(
                xd + h * k3[1],
                yd + h * k3[3],
                a + h * k3[4],
                ad + h * k3[5],
                b + h * k3[6],
                bd + h * k3[7],
                cx,
                cy,
                fx,
                fy,
                fz,
                pushed,
                pp,
            )
            x = x + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
            xd = xd + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
            yy = yy + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
            yd = yd + w * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
            a = a + w * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])
            ad = ad + w * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5])
            b = b + w * (k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6])
            bd = bd + w * (k1[7] + 2.0 * k2[7] + 2.0 * k3[7] + k4[7])
        finite = (
            (abs(x) < math.inf)
            & (abs(xd) < math.inf)
            & (abs(yy) < math.inf)
            & (abs(yd) < math.inf)
            & (abs(a) < math.inf)
            & (abs(ad) < math.inf)
            & (abs(b) < math.inf)
            & (abs(bd) < math.inf)
        )
        amplitude = amplitude_of(a, ad, b, bd, pp) if finite else 0.0
        if not (finite and amplitude < math.pi / 2 and abs(b) < pp[BETA_MAX]):
            bad[0], bad[1], bad[2], bad[3] = x, xd, yy, yd
            bad[4], bad[5], bad[6], bad[7] = a, ad, b, bd
            return i
        y[i, 0], y[i, 1], y[i, 2], y[i, 3] = x, xd, yy, yd
        y[i, 4], y[i, 5], y[i, 6], y[i, 7] = a, ad, b, bd
        finish_row(
            i,
            x,
            xd,
            yy,
            yd,
            a,
            ad,
            b,
            bd,
            math.cos(a) * math.cos(b),
            amplitude,
            l,
            target,
            counts,
            episode,
            task,
            out,
            obs,
        )
    return OK


def supports(core) -> bool:
    """Both drives of the 2D crane step here, the same one on both axes (the analytic
    backend)."""
    drive = same_drive(core.drives)
    return drive is not None and drive.name in DRIVE_CODES
