r"""Paper 002's gantry's compiled step (:class:`~crane_gym.models.gantry.GantryPlant`), each drive.

The gantry's equations of motion are written here once (:func:`derivative`);
:mod:`crane_gym.models.gantry` evaluates them through :func:`derivatives`, and
``tests/test_paper002_physics.py`` checks them against the paper's spherical-angle equations,
energy and a ``solve_ivp`` reference. The step is the reference's
(:class:`~crane_gym.envs.transfer_core.TransferCore` with the drives of
:mod:`crane_gym.models.drives` and the swing signals of :mod:`crane_gym.models.crane2d`): the
``"torque"`` drives through ``GantryPlant.derivative_forced``, the ``"acceleration"`` and
``"velocity"`` drives (one drive on both axes) through ``GantryPlant.derivative`` with the
drive's acceleration, one crane at a time in registers, bit-identical to it
(``tests/test_fast_path.py``).
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

from crane_gym.fast import spherical
from crane_gym.fast.crane2d import finish_row
from crane_gym.fast.drive import ACCELERATION, FORCE, VELOCITY, drive_acceleration, trolley_command
from crane_gym.fast.transfer import (
    BAD_ACTION,
    OBSERVE_TIME,
    OK,
    clip_action,
    forced,
    holding,
    row_params,
    time_fraction,
)
from crane_gym.models.crane2d import BETA_LIMIT

#: Drive codes of :data:`PARAM_FIELDS`' ``drive``.
TORQUE = FORCE
DRIVE_CODES = {"acceleration": ACCELERATION, "velocity": VELOCITY, "torque": TORQUE}

#: The parameters the kernel reads, in order: the plant's (the derived ones computed as
#: :mod:`crane_gym.models.gantry` computes them), the drives', the period's.
PARAM_FIELDS = (
    "gravity",
    "rope_length",
    "swing_length",
    "ml",
    "mgl",
    "inertia_terms",
    "inertia_axial",
    "twist_inertia",
    "inertia_rows",
    "torsion_stiffness",
    "pivot_damping",
    "mass_x",
    "mass_y",
    "drum_radius_x",
    "drum_radius_y",
    "max_torque_x",
    "max_torque_y",
    "max_speed",
    "max_accel",
    "servo_time_constant",
    "drive",
    "dt",
    "substeps",
)
(
    G,
    L,
    SWING_LENGTH,
    ML,
    MGL,
    J_TERMS,
    I_A,
    K,
    J_ROWS,
    P,
    C,
    MX,
    MY,
    R1,
    R2,
    TMAX_X,
    TMAX_Y,
    VMAX,
    AMAX,
    TAU,
    DRIVE,
    DT,
    SUBSTEPS,
) = range(len(PARAM_FIELDS))


@functools.lru_cache(maxsize=64)
def params_row(p, drive: str, dt: float = 0.0, substeps: int = 1) -> np.ndarray:
    """:data:`PARAM_FIELDS` of a gantry's parameters ``p``, its drive's name and the period
    (the derived constants: ``ml``, ``mgl``, the swing rows' inertias ``J``, ``K``)."""
    m, l, g = p.payload_mass, p.rope_length, p.gravity
    inertia_terms = m * l * l + p.inertia_transverse
    row = np.array(
        [
            g,
            l,
            p.pendulum_length,
            m * l,
            m * g * l,
            inertia_terms,
            p.inertia_axial,
            inertia_terms - p.inertia_axial,
            p.payload_mass * p.rope_length**2 + p.inertia_transverse,
            p.torsion_stiffness,
            p.pivot_damping,
            p.mass_x,
            p.mass_y,
            p.drum_radius_x,
            p.drum_radius_y,
            p.max_torque_x,
            p.max_torque_y,
            p.max_speed,
            p.max_accel,
            p.servo_time_constant,
            DRIVE_CODES[drive],
            dt,
            substeps,
        ]
    )
    row.flags.writeable = False
    return row


def params_vector(core) -> np.ndarray:
    """:data:`PARAM_FIELDS` of a core's plant, drives and period."""
    return params_row(core.params, core.drives[0].name, core.dt, core.substeps).copy()


@njit(cache=True, inline="always", error_model="numpy")
def derivative(
    xd: float,
    yd: float,
    a: float,
    ad: float,
    b: float,
    bd: float,
    phi: float,
    cx: float,
    cy: float,
    fx: float,
    fy: float,
    fz: float,
    pushed: bool,
    pp: np.ndarray,
) -> tuple[float, float, float, float, float]:
    """``(x'', y'', alpha'', beta'', phi')`` under the held commands ``cx``, ``cy``
    (paper 002's eqs. 10-12 re-derived in this package's coordinates: the mass matrix and
    generalized forces of the carts, the swing and the torsion; under the torque drives the
    carts are free and the cart rows are eliminated, the Schur complement leaving a 2x2
    positive-definite system in the swing accelerations; under the kinematic drives the carts'
    accelerations are the drive's; the external force on the payload adds its generalized
    forces (``gantry.generalized_external_force``) when ``pushed``)."""
    sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
    ml, mgl, kk, c = pp[ML], pp[MGL], pp[K], pp[C]
    cb2 = cb * cb
    m_aa = pp[J_TERMS] * cb2 + pp[I_A] * sb * sb
    m_xa = -ml * ca * cb
    m_xb = ml * sa * sb
    m_yb = -ml * cb
    f_a = 2.0 * kk * sb * cb * ad * bd - mgl * sa * cb + pp[P] * phi * sb - c * cb2 * ad
    f_b = -sb * (kk * cb * ad * ad + mgl * ca) - c * bd
    phid = -ad * sb
    j = pp[J_ROWS]
    drive = pp[DRIVE]
    if drive == TORQUE:
        h_x = -ml * (sa * cb * (ad * ad + bd * bd) + 2.0 * ca * sb * ad * bd)
        h_y = -ml * sb * bd * bd
        if pushed:
            l = pp[L]
            h_x = h_x + fx
            h_y = h_y + fy
            f_a = f_a + l * cb * (-fx * ca + fz * sa)
            f_b = f_b + l * (fx * sa * sb - fy * cb + fz * ca * sb)
        mx, my = pp[MX], pp[MY]
        hx = cx / pp[R1] + h_x
        hy = cy / pp[R2] + h_y
        a11 = m_aa - m_xa * m_xa / mx
        a12 = -m_xa * m_xb / mx
        a22 = j - m_xb * m_xb / mx - m_yb * m_yb / my
        r1 = f_a - m_xa * hx / mx
        r2 = f_b - m_xb * hx / mx - m_yb * hy / my
        det = a11 * a22 - a12 * a12
        add = (a22 * r1 - a12 * r2) / det
        bdd = (a11 * r2 - a12 * r1) / det
        return (hx - m_xa * add - m_xb * bdd) / mx, (hy - m_yb * bdd) / my, add, bdd, phid
    if drive == ACCELERATION:
        ax, ay = cx, cy
    else:  # ServoDrive.acceleration
        ax = drive_acceleration(VELOCITY, cx, xd, pp[TAU])
        ay = drive_acceleration(VELOCITY, cy, yd, pp[TAU])
    if pushed:
        l = pp[L]
        f_a = f_a + l * cb * (-fx * ca + fz * sa)
        f_b = f_b + l * (fx * sa * sb - fy * cb + fz * ca * sb)
    add = (f_a - m_xa * ax) / m_aa
    bdd = (f_b - m_xb * ax - m_yb * ay) / j
    return ax, ay, add, bdd, phid


@njit(cache=True, error_model="numpy", nogil=True)
def derivatives(state, cmd, force, pushed, pp, out) -> None:
    """The state derivatives ``out`` (n, 9) of the gantries ``state`` (n, 9) under the held
    commands ``cmd`` (n, 2): :func:`derivative` for the models' ``derivative_stiff`` (``pp``'s
    drive the acceleration drive) and ``derivative_torque`` (the torque drive)."""
    for i in range(state.shape[0]):
        s = state[i]
        xdd, ydd, add, bdd, phid = derivative(
            s[1], s[3], s[4], s[5], s[6], s[7], s[8], cmd[i, 0], cmd[i, 1],
            force[i, 0], force[i, 1], force[i, 2], pushed, pp,
        )  # fmt: skip
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = s[1], xdd, s[3], ydd
        out[i, 4], out[i, 5], out[i, 6], out[i, 7], out[i, 8] = s[5], add, s[7], bdd, phid


@njit(cache=True, inline="always", error_model="numpy")
def command(u: float, qd: float, hold: bool, tmax: float, pp: np.ndarray) -> float:
    """One axis's held command (``Drive.command``, or ``Drive.brake`` while holding;
    ``tmax`` the axis's ``TorqueDrive.max_torque``, which has no brake)."""
    return trolley_command(pp[DRIVE], u, qd, hold, pp[DT], pp[AMAX], pp[VMAX], tmax)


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


@njit(cache=True, error_model="numpy", nogil=True)
def step(y, target, u, force, counts, episode, params, task, out, obs, bad) -> int:
    """One control period of every crane: commands, RK4, divergence check
    (``Crane2DPlant.out_of_model``), bookkeeping (:func:`crane_gym.fast.transfer.book`)
    and observation (``TransferCore.step_reference``). Returns
    :data:`~crane_gym.fast.transfer.OK`, ``BAD_ACTION`` (a non-finite action; nothing
    stepped) or the index of the first crane whose step diverged (its new state in
    ``bad``; cranes before it have stepped)."""
    n = y.shape[0]
    for i in range(n):
        if not ((abs(u[i, 0]) < math.inf) & (abs(u[i, 1]) < math.inf)):
            return BAD_ACTION
    dt = params[0, DT]
    sub = int(params[0, SUBSTEPS])
    h = dt / sub
    half = 0.5 * h
    w = h / 6.0
    for i in range(n):
        pp = row_params(params, i)
        l, ls = pp[L], pp[SWING_LENGTH]
        x, xd, yy, yd = y[i, 0], y[i, 1], y[i, 2], y[i, 3]
        a, ad, b, bd, phi = y[i, 4], y[i, 5], y[i, 6], y[i, 7], y[i, 8]
        fx, fy, fz = force[i, 0], force[i, 1], force[i, 2]
        pushed = forced(force, i)
        hold = holding(i, counts, episode, dt)
        cx = command(clip_action(u[i, 0]), xd, hold, pp[TMAX_X], pp)
        cy = command(clip_action(u[i, 1]), yd, hold, pp[TMAX_Y], pp)
        for _ in range(sub):
            k1xd, k1yd, k1a, k1b, k1p = derivative(xd, yd, a, ad, b, bd, phi, cx, cy, fx, fy, fz, pushed, pp)
            s1xd, s1yd = xd + half * k1xd, yd + half * k1yd
            s1a, s1ad, s1b, s1bd = a + half * ad, ad + half * k1a, b + half * bd, bd + half * k1b
            s1p = phi + half * k1p
            k2xd, k2yd, k2a, k2b, k2p = derivative(
                s1xd, s1yd, s1a, s1ad, s1b, s1bd, s1p, cx, cy, fx, fy, fz, pushed, pp
            )
            s2xd, s2yd = xd + half * k2xd, yd + half * k2yd
            s2a, s2ad, s2b, s2bd = a + half * s1ad, ad + half * k2a, b + half * s1bd, bd + half * k2b
            s2p = phi + half * k2p
            k3xd, k3yd, k3a, k3b, k3p = derivative(
                s2xd, s2yd, s2a, s2ad, s2b, s2bd, s2p, cx, cy, fx, fy, fz, pushed, pp
            )
            s3xd, s3yd = xd + h * k3xd, yd + h * k3yd
            s3a, s3ad, s3b, s3bd = a + h * s2ad, ad + h * k3a, b + h * s2bd, bd + h * k3b
            s3p = phi + h * k3p
            k4xd, k4yd, k4a, k4b, k4p = derivative(
                s3xd, s3yd, s3a, s3ad, s3b, s3bd, s3p, cx, cy, fx, fy, fz, pushed, pp
            )
            # The position rows' derivatives are the stages' rates.
            x = x + w * (xd + 2.0 * s1xd + 2.0 * s2xd + s3xd)
            yy = yy + w * (yd + 2.0 * s1yd + 2.0 * s2yd + s3yd)
            a = a + w * (ad + 2.0 * s1ad + 2.0 * s2ad + s3ad)
            b = b + w * (bd + 2.0 * s1bd + 2.0 * s2bd + s3bd)
            xd = xd + w * (k1xd + 2.0 * k2xd + 2.0 * k3xd + k4xd)
            yd = yd + w * (k1yd + 2.0 * k2yd + 2.0 * k3yd + k4yd)
            ad = ad + w * (k1a + 2.0 * k2a + 2.0 * k3a + k4a)
            bd = bd + w * (k1b + 2.0 * k2b + 2.0 * k3b + k4b)
            phi = phi + w * (k1p + 2.0 * k2p + 2.0 * k3p + k4p)
        # crane2d.swing_amplitude on the swing length, crane2d.swing_angle.
        ca, cb = math.cos(a), math.cos(b)
        amplitude = spherical.amplitude(ca, ad, cb, bd, ls, pp[G])
        finite = (
            (abs(x) < math.inf)
            & (abs(xd) < math.inf)
            & (abs(yy) < math.inf)
            & (abs(yd) < math.inf)
            & (abs(a) < math.inf)
            & (abs(ad) < math.inf)
            & (abs(b) < math.inf)
            & (abs(bd) < math.inf)
            & (abs(phi) < math.inf)
        )
        if not (finite and amplitude < math.pi / 2 and abs(b) < BETA_LIMIT):
            bad[0], bad[1], bad[2], bad[3], bad[4] = x, xd, yy, yd, a
            bad[5], bad[6], bad[7], bad[8] = ad, b, bd, phi
            return i
        y[i, 0], y[i, 1], y[i, 2], y[i, 3] = x, xd, yy, yd
        y[i, 4], y[i, 5], y[i, 6], y[i, 7], y[i, 8] = a, ad, b, bd, phi
        finish_row(
            i, x, xd, yy, yd, a, ad, b, bd, ca * cb, amplitude, l, target, counts, episode, task, out, obs
        )
    return OK


def supports(core) -> bool:
    """Every gantry drive steps here (the analytic backend)."""
    return core.drives[0].name in DRIVE_CODES
