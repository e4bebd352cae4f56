r"""The two-axis hoisting crane's compiled step (:class:`~crane_gym.models.hoisting.Hoist2DPlant`),
each drive.

The reference is :mod:`crane_gym.models.hoisting` (``hoist2d_state_derivative``,
``damping_rate``, ``hoist2d_swing_amplitude``, ``Hoist2DPlant.derivative``, ``driven``,
``swing_angle``, ``out_of_model``, ``observe``), the spherical pendulum of
:mod:`crane_gym.models.crane2d` (``swing_accelerations``, ``external_swing_accelerations``,
``swing_amplitude``, ``swing_angle``) and the drives of :mod:`crane_gym.models.drives`
(trolley and girder one :class:`~crane_gym.models.drives.AccelerationDrive` or
:class:`~crane_gym.models.drives.ServoDrive`, the hoist a
:class:`~crane_gym.models.drives.HoistDrive`), stepped by
:class:`~crane_gym.envs.transfer_core.TransferCore` through ``Plant.derivative_driven``; this
is the same arithmetic in the same order, one crane at a time in registers, so it is
bit-identical to it (``tests/test_fast_path.py``; the swing angle's ``arccos`` and the
amplitude's ``arcsin``, which only the info and the reward read, within an ulp).

The parameters, the drives' commands and accelerations and the damping rate are the
one-axis crane's (:mod:`crane_gym.fast.hoist`). As there, the drives never brake and hold
(the hoisting tasks draw no ``move_time``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crane_gym.fast import spherical
from crane_gym.fast.hoist import (
    BETA_LIMIT,
    DT,
    HOIST_DRIVE,
    HTAU,
    LENGTH_HI,
    LENGTH_LO,
    MASS,
    PARAM_FIELDS,
    SUBSTEPS,
    TAU,
    TROLLEY_DRIVE,
    G,
    damping,
    drive_acceleration,
    hoist_command,
    params_vector,
    supports,
    trolley_command,
)
from crane_gym.fast.spherical import swing
from crane_gym.fast.transfer import (
    BAD_ACTION,
    OBSERVE_TIME,
    OK,
    book,
    clip_action,
    row_params,
    time_fraction,
)

__all__ = ["PARAM_FIELDS", "observe", "params_vector", "step", "supports"]


@njit(cache=True, inline="always", error_model="numpy")
def derivative(
    xd: float,
    yd: float,
    a: float,
    ad: float,
    b: float,
    bd: float,
    l: float,
    ld: float,
    cx: float,
    cy: float,
    ch: float,
    fx: float,
    fy: float,
    fz: float,
    pp: np.ndarray,
) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """``d/dt [x, x', y, y', alpha, alpha', beta, beta', l, l']`` under the held trolley,
    girder and hoist commands ``cx``, ``cy``, ``ch`` (``Plant.derivative_driven`` into
    ``Hoist2DPlant.derivative``: ``hoist2d_state_derivative``, ``crane2d.swing_accelerations``
    and ``crane2d.external_swing_accelerations``)."""
    trolley, tau = pp[TROLLEY_DRIVE], pp[TAU]
    ax = drive_acceleration(trolley, cx, xd, tau)
    ay = drive_acceleration(trolley, cy, yd, tau)
    ah = drive_acceleration(pp[HOIST_DRIVE], ch, ld, pp[HTAU])
    g = pp[G]
    sa, ca = math.sin(a), math.cos(a)
    sb, cb = math.sin(b), math.cos(b)
    # The 2D crane's swing with the damping rate of a rope of changing length (the force's
    # terms are zeros without a force).
    rate = 2.0 * ld / l + damping(l, pp)
    add, bdd = swing(ax, ay, sa, ca, sb, cb, ad, bd, fx, fy, fz, g, l, rate, pp[MASS])
    return xd, ax, yd, ay, ad, add, bd, bdd, ld, ah


@njit(cache=True, error_model="numpy", nogil=True)
def observe(y, target, counts, episode, params, task, obs) -> None:
    """Observations of every crane (``TransferCore.observe``, ``Hoist2DPlant.observe``)."""
    for i in range(y.shape[0]):
        obs[i, 0] = y[i, 0] - target[i, 0]
        obs[i, 1] = y[i, 2] - target[i, 1]
        obs[i, 2] = y[i, 1]
        obs[i, 3] = y[i, 3]
        obs[i, 4] = y[i, 4]
        obs[i, 5] = y[i, 5]
        obs[i, 6] = y[i, 6]
        obs[i, 7] = y[i, 7]
        obs[i, 8] = y[i, 8]
        obs[i, 9] = y[i, 9]
        obs[i, 10] = y[i, 8] - target[i, 2]
        if task[OBSERVE_TIME] != 0.0:
            obs[i, 11] = time_fraction(i, counts, task)


@njit(cache=True, error_model="numpy", nogil=True)
def step(y, target, u, force, counts, episode, params, task, out, obs, bad) -> int:
    """One control period of every crane: commands, RK4, divergence check
    (``Hoist2DPlant.out_of_model``), bookkeeping (:func:`crane_gym.fast.transfer.book`) and
    observation (``TransferCore.step_reference``). Returns
    :data:`~crane_gym.fast.transfer.OK`, ``BAD_ACTION`` (a non-finite action; nothing
    stepped) or the index of the first crane whose step diverged (its new state in
    ``bad``; cranes before it have stepped)."""
    n = y.shape[0]
    for i in range(n):
        if not (abs(u[i, 0]) < math.inf and abs(u[i, 1]) < math.inf and abs(u[i, 2]) < math.inf):
            return BAD_ACTION
    dt = params[0, DT]
    sub = int(params[0, SUBSTEPS])
    h = dt / sub
    half = 0.5 * h
    w = h / 6.0
    for i in range(n):
        pp = row_params(params, i)
        g = pp[G]
        x, xd, yy, yd = y[i, 0], y[i, 1], y[i, 2], y[i, 3]
        a, ad, b, bd = y[i, 4], y[i, 5], y[i, 6], y[i, 7]
        l, ld = y[i, 8], y[i, 9]
        fx, fy, fz = force[i, 0], force[i, 1], force[i, 2]
        cx = trolley_command(clip_action(u[i, 0]), xd, pp)
        cy = trolley_command(clip_action(u[i, 1]), yd, pp)
        ch = hoist_command(clip_action(u[i, 2]), l, ld, pp)
        for _ in range(sub):
            k0, k1, k2, k3, k4, k5, k6, k7, k8, k9 = derivative(
                xd, yd, a, ad, b, bd, l, ld, cx, cy, ch, fx, fy, fz, pp
            )
            m0, m1, m2, m3, m4, m5, m6, m7, m8, m9 = derivative(
                xd + half * k1,
                yd + half * k3,
                a + half * k4,
                ad + half * k5,
                b + half * k6,
                bd + half * k7,
                l + half * k8,
                ld + half * k9,
                cx,
                cy,
                ch,
                fx,
                fy,
                fz,
                pp,
            )
            n0, n1, n2, n3, n4, n5, n6, n7, n8, n9 = derivative(
                xd + half * m1,
                yd + half * m3,
                a + half * m4,
                ad + half * m5,
                b + half * m6,
                bd + half * m7,
                l + half * m8,
                ld + half * m9,
                cx,
                cy,
                ch,
                fx,
                fy,
                fz,
                pp,
            )
            p0, p1, p2, p3, p4, p5, p6, p7, p8, p9 = derivative(
                xd + h * n1,
                yd + h * n3,
                a + h * n4,
                ad + h * n5,
                b + h * n6,
                bd + h * n7,
                l + h * n8,
                ld + h * n9,
                cx,
                cy,
                ch,
                fx,
                fy,
                fz,
                pp,
            )
            x = x + w * (k0 + 2.0 * m0 + 2.0 * n0 + p0)
            xd = xd + w * (k1 + 2.0 * m1 + 2.0 * n1 + p1)
            yy = yy + w * (k2 + 2.0 * m2 + 2.0 * n2 + p2)
            yd = yd + w * (k3 + 2.0 * m3 + 2.0 * n3 + p3)
            a = a + w * (k4 + 2.0 * m4 + 2.0 * n4 + p4)
            ad = ad + w * (k5 + 2.0 * m5 + 2.0 * n5 + p5)
            b = b + w * (k6 + 2.0 * m6 + 2.0 * n6 + p6)
            bd = bd + w * (k7 + 2.0 * m7 + 2.0 * n7 + p7)
            l = l + w * (k8 + 2.0 * m8 + 2.0 * n8 + p8)
            ld = ld + w * (k9 + 2.0 * m9 + 2.0 * n9 + p9)
        finite = (
            (abs(x) < math.inf)
            & (abs(xd) < math.inf)
            & (abs(yy) < math.inf)
            & (abs(yd) < math.inf)
            & (abs(a) < math.inf)
            & (abs(ad) < math.inf)
            & (abs(b) < math.inf)
            & (abs(bd) < math.inf)
            & (abs(l) < math.inf)
            & (abs(ld) < math.inf)
        )
        # hoist2d_swing_amplitude (crane2d.swing_energy_rate, crane2d.swing_amplitude).
        ca, cb = math.cos(a), math.cos(b)
        amplitude = spherical.amplitude(ca, ad, cb, bd, l, g)
        if (
            not finite
            or amplitude >= math.pi / 2
            or l < pp[LENGTH_LO]
            or l > pp[LENGTH_HI]
            or abs(b) >= pp[BETA_LIMIT]
        ):
            bad[0], bad[1], bad[2], bad[3], bad[4] = x, xd, yy, yd, a
            bad[5], bad[6], bad[7], bad[8], bad[9] = ad, b, bd, l, ld
            return i
        y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4] = x, xd, yy, yd, a
        y[i, 5], y[i, 6], y[i, 7], y[i, 8], y[i, 9] = ad, b, bd, l, ld
        ex = x - target[i, 0]
        ey = yy - target[i, 1]
        el = l - target[i, 2]
        book(
            i,
            math.sqrt((ex * ex + ey * ey) + el * el),
            math.sqrt((xd * xd + yd * yd) + ld * ld),
            spherical.angle(ca, cb),
            amplitude,
            l,
            counts,
            episode,
            task,
            out,
        )
        obs[i, 0] = ex
        obs[i, 1] = ey
        obs[i, 2] = xd
        obs[i, 3] = yd
        obs[i, 4] = a
        obs[i, 5] = ad
        obs[i, 6] = b
        obs[i, 7] = bd
        obs[i, 8] = l
        obs[i, 9] = ld
        obs[i, 10] = el
        if task[OBSERVE_TIME] != 0.0:
            obs[i, 11] = time_fraction(i, counts, task)
    return OK
