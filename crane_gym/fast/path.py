r"""Paper 003's path pendulum's compiled step (:class:`~crane_gym.models.path.PathPlant`).

The reference is :mod:`crane_gym.models.path` (``state_derivative``, ``string_length``,
``swing_amplitude``, ``PathPlant.derivative``, ``observe``, ``out_of_model``), the swing
equations of :mod:`crane_gym.models.crane2d` (``swing_accelerations``,
``external_swing_accelerations``, ``swing_amplitude``, ``swing_angle``) and the
:class:`~crane_gym.models.drives.AccelerationDrive` on the head's arc length (its
``command``, and its ``brake`` from the task's ``move_time`` on), stepped by
:class:`~crane_gym.envs.transfer_core.TransferCore`; this is the same arithmetic in the same
order, one rig at a time in registers, so it is bit-identical to it
(``tests/test_fast_path.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crane_gym.fast import spherical
from crane_gym.fast.drive import ACCELERATION, trolley_command
from crane_gym.fast.transfer import (
    BAD_ACTION,
    OBSERVE_TIME,
    OK,
    book,
    clip_action,
    holding,
    row_params,
    time_fraction,
    time_left,
)
from crane_gym.fast.transfer import DT as TASK_DT
from crane_gym.models import crane2d

#: The parameters the kernel reads, in order (``length_step``: ``length_sign * radius``,
#: as the reference forms it).
PARAM_FIELDS = (
    "radius",
    "base_length",
    "length_step",
    "gravity",
    "payload_mass",
    "max_speed",
    "max_accel",
    "beta_limit",
    "dt",
    "substeps",
)
R, L0, K, G, MASS, VMAX, AMAX, BETA_LIMIT, DT, SUBSTEPS = range(len(PARAM_FIELDS))


def params_vector(core) -> np.ndarray:
    """:data:`PARAM_FIELDS` of a core's plant, drive and period."""
    p = core.params
    drive = core.drives[0]
    return np.array(
        [
            p.radius,
            p.base_length,
            p.length_sign * p.radius,
            p.gravity,
            p.payload_mass,
            drive.max_speed,
            drive.max_accel,
            crane2d.BETA_LIMIT,
            core.dt,
            core.substeps,
        ]
    )


@njit(cache=True, inline="always", error_model="numpy")
def string_length(sz: float, cz: float, zd: float, pp: np.ndarray) -> tuple[float, float]:
    r"""The string's length and rate :math:`l, \dot l` from ``sin(zeta)``, ``cos(zeta)`` and
    ``zeta'`` (``path.string_length``)."""
    k = pp[K]
    return pp[L0] + k * (1.0 - cz + sz), k * (sz + cz) * zd


@njit(cache=True, inline="always", error_model="numpy")
def derivative(
    z: float,
    zd: float,
    a: float,
    ad: float,
    b: float,
    bd: float,
    zdd: float,
    fx: float,
    fy: float,
    fz: float,
    pp: np.ndarray,
) -> tuple[float, float, float, float, float, float]:
    """``d/dt [zeta, zeta', alpha, alpha', beta, beta']`` under the held path acceleration
    ``zdd`` (``PathPlant.derivative``: ``path.state_derivative`` with the swing of
    :func:`crane_gym.fast.spherical.swing`, the external force's terms zeros without one)."""
    R_, g = pp[R], pp[G]
    sz, cz = math.sin(z), math.cos(z)
    zd2 = zd * zd
    ax = R_ * (sz * zdd + cz * zd2)
    ay = R_ * (cz * zdd - sz * zd2)
    l, ld = string_length(sz, cz, zd, pp)
    sa, ca = math.sin(a), math.cos(a)
    sb, cb = math.sin(b), math.cos(b)
    # The swing on a string of changing length: its damping rate is 2 l' / l.
    add, bdd = spherical.swing(ax, ay, sa, ca, sb, cb, ad, bd, fx, fy, fz, g, l, 2.0 * ld / l, pp[MASS])
    return zd, zdd, ad, add, bd, bdd


@njit(cache=True, inline="always", error_model="numpy")
def command(u: float, qd: float, hold: bool, pp: np.ndarray) -> float:
    """The head's held tangential acceleration for the arc-length rate ``qd``
    (``AccelerationDrive.command``, or ``AccelerationDrive.brake`` while holding)."""
    return trolley_command(ACCELERATION, u, qd, hold, pp[DT], pp[AMAX], pp[VMAX], 0.0)


@njit(cache=True, inline="always", error_model="numpy")
def observe_row(i, z, zd, a, ad, b, bd, target, counts, episode, pp, task, obs) -> None:
    """Rig ``i``'s observation row (``PathPlant.observe`` with ``TransferCore.observe``'s
    ``time_left`` and, when observed, ``time_fraction``)."""
    R_ = pp[R]
    l, ld = string_length(math.sin(z), math.cos(z), zd, pp)
    obs[i, 0] = R_ * (z - target[i, 0])
    obs[i, 1] = R_ * zd
    obs[i, 2] = a
    obs[i, 3] = ad
    obs[i, 4] = b
    obs[i, 5] = bd
    obs[i, 6] = l
    obs[i, 7] = ld
    obs[i, 8] = time_left(i, counts, episode, task[TASK_DT])
    if task[OBSERVE_TIME] != 0.0:
        obs[i, 9] = time_fraction(i, counts, task)


@njit(cache=True, error_model="numpy", nogil=True)
def observe(y, target, counts, episode, params, task, obs) -> None:
    """Observations of every rig (``TransferCore.observe``)."""
    for i in range(y.shape[0]):
        pp = row_params(params, i)
        observe_row(
            i, y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4], y[i, 5], target, counts, episode, pp, task, obs
        )


@njit(cache=True, error_model="numpy", nogil=True)
def step(y, target, u, force, counts, episode, params, task, out, obs, bad) -> int:
    """One control period of every rig: command, RK4, divergence check
    (``PathPlant.out_of_model``), bookkeeping (:func:`crane_gym.fast.transfer.book`) and
    observation (``TransferCore.step_reference``). Returns
    :data:`~crane_gym.fast.transfer.OK`, ``BAD_ACTION`` (a non-finite action; nothing
    stepped) or the index of the first rig whose step diverged (its new state in ``bad``;
    rigs before it have stepped)."""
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
        R_, g = pp[R], pp[G]
        z, zd, a, ad, b, bd = y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4], y[i, 5]
        fx, fy, fz = force[i, 0], force[i, 1], force[i, 2]
        cmd = command(clip_action(u[i, 0]), R_ * zd, holding(i, counts, episode, dt), pp)
        zdd = cmd / R_
        for _ in range(sub):
            k0, k1, k2, k3, k4, k5 = derivative(z, zd, a, ad, b, bd, zdd, fx, fy, fz, pp)
            m0, m1, m2, m3, m4, m5 = derivative(
                z + half * k0,
                zd + half * k1,
                a + half * k2,
                ad + half * k3,
                b + half * k4,
                bd + half * k5,
                zdd,
                fx,
                fy,
                fz,
                pp,
            )
            n0, n1, n2, n3, n4, n5 = derivative(
                z + half * m0,
                zd + half * m1,
                a + half * m2,
                ad + half * m3,
                b + half * m4,
                bd + half * m5,
                zdd,
                fx,
                fy,
                fz,
                pp,
            )
            p0, p1, p2, p3, p4, p5 = derivative(
                z + h * n0,
                zd + h * n1,
                a + h * n2,
                ad + h * n3,
                b + h * n4,
                bd + h * n5,
                zdd,
                fx,
                fy,
                fz,
                pp,
            )
            z = z + w * (k0 + 2.0 * m0 + 2.0 * n0 + p0)
            zd = zd + w * (k1 + 2.0 * m1 + 2.0 * n1 + p1)
            a = a + w * (k2 + 2.0 * m2 + 2.0 * n2 + p2)
            ad = ad + w * (k3 + 2.0 * m3 + 2.0 * n3 + p3)
            b = b + w * (k4 + 2.0 * m4 + 2.0 * n4 + p4)
            bd = bd + w * (k5 + 2.0 * m5 + 2.0 * n5 + p5)
        finite = (
            (abs(z) < math.inf)
            & (abs(zd) < math.inf)
            & (abs(a) < math.inf)
            & (abs(ad) < math.inf)
            & (abs(b) < math.inf)
            & (abs(bd) < math.inf)
        )
        amplitude = 0.0
        l = pp[L0]
        if finite:
            l, _ = string_length(math.sin(z), math.cos(z), zd, pp)
            amplitude = spherical.amplitude(math.cos(a), ad, math.cos(b), bd, l, g)
        if not (finite and amplitude < math.pi / 2 and abs(b) < pp[BETA_LIMIT]):
            bad[0], bad[1], bad[2], bad[3], bad[4], bad[5] = z, zd, a, ad, b, bd
            return i
        y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4], y[i, 5] = z, zd, a, ad, b, bd
        error = R_ * (z - target[i, 0])
        speed = R_ * zd
        angle = spherical.angle(math.cos(a), math.cos(b))
        book(
            i,
            math.sqrt(error * error),
            math.sqrt(speed * speed),
            angle,
            amplitude,
            l,
            counts,
            episode,
            task,
            out,
        )
        observe_row(i, z, zd, a, ad, b, bd, target, counts, episode, pp, task, obs)
    return OK


def supports(core) -> bool:
    """The path rig's one drive, the acceleration drive on its arc length (the analytic
    backend)."""
    return len(core.drives) == 1 and core.drives[0].name == "acceleration"
