r"""Paper 002's gantry crane: trolley (x) on a girder (y), a rigid-body payload with rope
torsion, driven by motor torques through drums.

Model (paper 002, section 2, re-derived): the trolley of mass ``m1`` runs along the girder
(``x``); the girder of mass ``m2`` carries it along the runway (``y``). Motors drive both
through drums of radius ``r1``, ``r2`` and inertia ``I1``, ``I2`` with torques ``T1``, ``T2``.
The payload, mass ``m``, is a rigid body symmetric about the rope axis with inertia
``I_t`` transverse and ``I_a`` about the axis (both about its centre, which sits at the
rope's end, ``l`` below the pivot). The rope resists twisting with stiffness ``p``.

Swing representation: the two projected angles of :mod:`crane_gym.models.crane2d`
(``alpha`` about the y axis, then ``beta`` out of that plane), singularity-free at the
hanging position, with rope direction ``e = (-sin a cos b, -sin b, -cos a cos b)``.

The paper's torsion constraint (eq. 4), ``phi' = psi' cos(theta)``, says that the rope
twists at the payload's angular velocity about the rope, the payload being spin-free with
respect to the frame of its two swing angles (the spherical angles' frame, in the paper).
Written in this module's swing frame (a Cardan suspension: ``alpha`` about ``y``, then
``beta`` about the swung ``x`` axis), the payload's angular velocity is
``w = alpha' y + (-beta') R_y(alpha) x`` and the constraint reads

.. math:: \dot\phi = \omega \cdot e = -\dot\alpha \sin\beta .

The spherical-angle form is singular at the vertical (there ``psi'`` and the payload's
yaw rate the paper's constraint implies grow without bound); this one is not. The two
frames give the same model when ``I_a = p = 0``.

Lagrangian, with ``J = m l^2 + I_t``, ``M_x = m + m1 + I1/r1^2``,
``M_y = m + m1 + m2 + I2/r2^2`` and ``s = sin``, ``c = cos``:

.. math::

    L = \tfrac12 M_x \dot x^2 + \tfrac12 M_y \dot y^2
        + m l \dot x (-c_a c_b \dot\alpha + s_a s_b \dot\beta) - m l c_b \dot y \dot\beta
        + \tfrac12 (J c_b^2 + I_a s_b^2) \dot\alpha^2 + \tfrac12 J \dot\beta^2
        + m g l c_a c_b - \tfrac12 p \phi^2

(paper 002 eq. 3, whose OCR'd form is damaged; the torsion energy is potential,
``p phi^2/2``, as the paper's ``B_n`` shows). Generalized forces ``T1/r1`` on ``x``,
``T2/r2`` on ``y``, ``-p phi d(phi')/d(alpha') = p phi sin b`` on ``alpha`` (the
constraint's), and the pivot damping ``-c (cos^2 b alpha', beta')``. Lagrange's equations
(derived with sympy in ``tests/test_paper002_physics.py``), with ``K = J - I_a``:

.. math::

    M_x \ddot x - m l c_a c_b \ddot\alpha + m l s_a s_b \ddot\beta
        + m l [s_a c_b (\dot\alpha^2 + \dot\beta^2) + 2 c_a s_b \dot\alpha\dot\beta] = T_1/r_1

    M_y \ddot y - m l c_b \ddot\beta + m l s_b \dot\beta^2 = T_2/r_2

    (J c_b^2 + I_a s_b^2)\ddot\alpha - m l c_a c_b \ddot x - 2 K s_b c_b \dot\alpha\dot\beta
        + m g l s_a c_b - p \phi s_b = -c\, c_b^2 \dot\alpha

    J \ddot\beta + m l s_a s_b \ddot x - m l c_b \ddot y + s_b (K c_b \dot\alpha^2 + m g l c_a)
        = -c \dot\beta

Divided by ``m l^2`` these carry the paper's groups ``m_t = J/(m l^2)``,
``m_a = I_a/(m l^2)``, ``m_p = p/(m l^2)``, ``d1 = m/M_x``, ``d2 = m/M_y`` (eqs. 5-8).
With ``I_t = I_a = p = 0`` they are :mod:`crane_gym.models.crane2d`'s equations; with
stiff drives (``"acceleration"``, ``"velocity"``) ``x''`` and ``y''`` are given and only the
last two apply.

Small-angle frequencies: with the trolley position held, ``omega^2 = g l m / (m l^2 + I_t)``
(compound pendulum); under constant torques (free carts), eliminating ``x''`` gives
``(m_t - d) theta'' + (g/l) theta = 0``, ``omega^2 = (g/l) / (m_t - d)`` with ``d = d1`` on
the x axis and ``d2`` on the y axis (paper 002 eq. 15's ``A_0``).

State vector: ``[x, x', y, y', alpha, alpha', beta, beta', phi]`` with a leading batch axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.models import crane2d, mjcf
from crane_gym.models.drives import Drive, TorqueDrive, trolley_drive
from crane_gym.models.parameters import (
    CraneParams,
    _check_non_negative,
    _check_positive,
    with_overrides,
)

X, X_DOT, Y, Y_DOT, ALPHA, ALPHA_DOT, BETA, BETA_DOT, TORSION = range(9)
STATE_NAMES = (
    "trolley_x",
    "trolley_x_dot",
    "trolley_y",
    "trolley_y_dot",
    "alpha",
    "alpha_dot",
    "beta",
    "beta_dot",
    "torsion",
)


@dataclass(frozen=True)
class GantryCraneParams(CraneParams):
    """Parameters of paper 002's crane; the fields of
    :class:`~crane_gym.models.parameters.CraneParams` plus these.

    ``trolley_mass`` is the trolley's ``m1`` [kg]; the limits ``max_speed``, ``max_accel``
    and the servo apply per axis to the stiff drives.

    Attributes
    ----------
    girder_mass : float
        Girder mass ``m2`` [kg] (it carries the trolley along ``y``).
    inertia_transverse : float
        Payload inertia ``I_t`` about a transverse axis through its centre [kg m^2].
    inertia_axial : float
        Payload inertia ``I_a`` about the rope axis [kg m^2].
    torsion_stiffness : float
        Rope torsion stiffness ``p`` [N m/rad].
    drum_radius_x, drum_radius_y : float
        Equivalent drum radii ``r1`` (trolley), ``r2`` (girder) [m].
    drum_inertia_x, drum_inertia_y : float
        Motor and drum inertias ``I1``, ``I2`` [kg m^2].
    max_torque_x, max_torque_y : float
        Motor torques ``T1``, ``T2`` at action +-1 of the ``"torque"`` actuator [N m].
    """

    girder_mass: float = 9500.0
    inertia_transverse: float = 0.0
    inertia_axial: float = 0.0
    torsion_stiffness: float = 0.0
    drum_radius_x: float = 0.25
    drum_radius_y: float = 0.25
    drum_inertia_x: float = 0.0
    drum_inertia_y: float = 0.0
    max_torque_x: float = 750.0
    max_torque_y: float = 1500.0

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("girder_mass", "drum_radius_x", "drum_radius_y", "max_torque_x", "max_torque_y"):
            _check_positive(name, getattr(self, name))
        for name in (
            "inertia_transverse",
            "inertia_axial",
            "torsion_stiffness",
            "drum_inertia_x",
            "drum_inertia_y",
        ):
            _check_non_negative(name, getattr(self, name))

    @property
    def mass_x(self) -> float:
        """``M_x = m + m1 + I1/r1^2``: mass the trolley drive moves [kg] (``J1/r1^2``)."""
        return self.payload_mass + self.trolley_mass + self.drum_inertia_x / self.drum_radius_x**2

    @property
    def mass_y(self) -> float:
        """``M_y = m + m1 + m2 + I2/r2^2``: mass the girder drive moves [kg] (``J2/r2^2``)."""
        return (
            self.payload_mass
            + self.trolley_mass
            + self.girder_mass
            + self.drum_inertia_y / self.drum_radius_y**2
        )

    @property
    def m_t(self) -> float:
        """Paper 002's ``m_t = 1 + I_t/(m l^2)``."""
        return 1.0 + self.inertia_transverse / (self.payload_mass * self.rope_length**2)

    @property
    def m_a(self) -> float:
        """Paper 002's ``m_a = I_a/(m l^2)``."""
        return self.inertia_axial / (self.payload_mass * self.rope_length**2)

    @property
    def m_p(self) -> float:
        """Paper 002's ``m_p = p/(m l^2)`` [1/s^2]."""
        return self.torsion_stiffness / (self.payload_mass * self.rope_length**2)

    @property
    def d1(self) -> float:
        """Paper 002's ``d1 = m r1^2/J1 = m/M_x``."""
        return self.payload_mass / self.mass_x

    @property
    def d2(self) -> float:
        """Paper 002's ``d2 = m r2^2/J2 = m/M_y``."""
        return self.payload_mass / self.mass_y

    @property
    def pendulum_length(self) -> float:
        """Length of the simple pendulum with the payload's swing: ``l m_t`` [m]."""
        return self.rope_length * self.m_t

    @property
    def compound_omega(self) -> float:
        """Small-angle frequency with the pivot held, ``sqrt(g l m/(m l^2 + I_t))`` [rad/s]."""
        return math.sqrt(self.gravity / self.pendulum_length)

    def torque_omega(self, axis: str) -> float:
        """Small-angle frequency on ``axis`` (``"x"`` or ``"y"``) under constant motor
        torques, ``sqrt((g/l)/(m_t - d))`` [rad/s]."""
        if axis not in ("x", "y"):
            raise ValueError(f"axis must be 'x' or 'y', got {axis!r}")
        d = self.d1 if axis == "x" else self.d2
        return math.sqrt(self.gravity / self.rope_length / (self.m_t - d))

    @property
    def omega(self) -> float:
        """Fastest small-angle swing frequency over the drives [rad/s]: the torque-driven
        x axis's (light trolley), which bounds the pivot-held one."""
        return self.torque_omega("x")


#: Paper 002's numbers (section 5). Given: m1, m2, m, l, p, 0.525 m/s on both axes,
#: m_t = 1.2323, m_a = 0.02478 (so I_t = 0.2323 m l^2 = 11,615 kg m^2 and
#: I_a = 0.02478 m l^2 = 1,238.75 kg m^2), motor inertias neglected (I1 = I2 = 0).
#: Assumed (not printed): drum radii 0.25 m and the torque limits 750 N m (trolley) and
#: 1,500 N m (girder), i.e. 3,000 N and 6,000 N at the rails: 0.33 and 0.32 m/s^2 on the
#: moved masses, about 3.1 times the 0.105 m/s^2 of the paper's 5 s acceleration to
#: 0.525 m/s; max_accel 0.3 m/s^2 for the stiff drives.
PAPER002 = GantryCraneParams(
    rope_length=2.5,
    payload_mass=8000.0,
    trolley_mass=1150.0,
    girder_mass=9500.0,
    max_speed=0.525,
    max_accel=0.3,
    max_force=3000.0,
    inertia_transverse=0.2323 * 8000.0 * 2.5**2,
    inertia_axial=0.02478 * 8000.0 * 2.5**2,
    torsion_stiffness=0.1,
)

#: The gantry presets by name, built by :func:`make_gantry_params`.
GANTRY_PRESETS: dict[str, GantryCraneParams] = {"paper002": PAPER002}


def make_gantry_params(
    preset: str = "paper002", overrides: dict[str, Any] | None = None
) -> GantryCraneParams:
    """Build gantry parameters from a preset name and field overrides.

    Raises
    ------
    ValueError
        For an unknown preset, an unknown field or a non-physical value.
    """
    if preset not in GANTRY_PRESETS:
        raise ValueError(f"unknown gantry preset {preset!r}; allowed: {sorted(GANTRY_PRESETS)}")
    return with_overrides(GANTRY_PRESETS[preset], overrides)


def generalized_external_force(state: ArrayLike, force: NDArray, p: GantryCraneParams) -> tuple:
    r"""Generalized forces ``(Q_x, Q_y, Q_alpha, Q_beta)`` of a force :math:`F` [N] on the
    payload's centre ``p = P + l e``: :math:`Q_x = F_x`, :math:`Q_y = F_y`,
    :math:`Q_\alpha = l \cos\beta (-F_x \cos\alpha + F_z \sin\alpha)`,
    :math:`Q_\beta = l (F_x \sin\alpha \sin\beta - F_y \cos\beta + F_z \cos\alpha \sin\beta)`."""
    s = np.asarray(state, dtype=float)
    a, b = s[..., ALPHA], s[..., BETA]
    sa, ca, sb, cb = np.sin(a), np.cos(a), np.sin(b), np.cos(b)
    fx, fy, fz = force[..., 0], force[..., 1], force[..., 2]
    l = p.rope_length
    return fx, fy, l * cb * (-fx * ca + fz * sa), l * (fx * sa * sb - fy * cb + fz * ca * sb)


def _evaluate(
    drive: str, state: ArrayLike, u1: ArrayLike, u2: ArrayLike, p: GantryCraneParams, force: NDArray | None
) -> NDArray:
    """The equations of :func:`crane_gym.fast.gantry.derivative` (compiled, written once) for
    states of shape (..., 9), commands broadcast against their leading axes."""
    from crane_gym.fast import gantry as compiled  # imported here: the kernels import the models

    s = np.asarray(state, dtype=float)
    lead = s.shape[:-1]
    rows = np.ascontiguousarray(s.reshape(-1, 9))
    cmd = np.stack([np.broadcast_to(np.asarray(u, dtype=float), lead).reshape(-1) for u in (u1, u2)], axis=-1)
    if force is None:
        f = np.zeros((rows.shape[0], 3))
    else:
        f = np.ascontiguousarray(np.broadcast_to(np.asarray(force, dtype=float), (*lead, 3)).reshape(-1, 3))
    out = np.empty_like(rows)
    compiled.derivatives(rows, cmd, f, force is not None, compiled.params_row(p, drive), out)
    return out.reshape(s.shape)


def derivative_stiff(
    state: ArrayLike,
    accel_x: ArrayLike,
    accel_y: ArrayLike,
    p: GantryCraneParams,
    force: NDArray | None = None,
) -> NDArray:
    """State derivative with the cart accelerations given (stiff drives) [SI]; ``state``
    shape (..., 9), the accelerations broadcast against its leading axes; ``force`` the
    external force on the payload (..., 3) [N] (:func:`generalized_external_force`)."""
    return _evaluate("acceleration", state, accel_x, accel_y, p, force)


def derivative_torque(
    state: ArrayLike,
    torque_x: ArrayLike,
    torque_y: ArrayLike,
    p: GantryCraneParams,
    force: NDArray | None = None,
) -> NDArray:
    """State derivative under motor torques ``T1`` (trolley), ``T2`` (girder) [N m].

    The cart rows are eliminated (Schur complement of the mass matrix), leaving a 2x2
    positive-definite system in the swing accelerations.
    """
    return _evaluate("torque", state, torque_x, torque_y, p, force)


def energy(state: ArrayLike, p: GantryCraneParams) -> NDArray:
    """Total energy ``T + V`` [J] (gravity zero at the pivot's level, torsion ``p phi^2/2``);
    conserved without drive torques and damping."""
    s = np.asarray(state, dtype=float)
    xd, yd, ad, bd = s[..., X_DOT], s[..., Y_DOT], s[..., ALPHA_DOT], s[..., BETA_DOT]
    sa, ca, sb, cb = (f(s[..., q]) for q in (ALPHA, BETA) for f in (np.sin, np.cos))
    m, l = p.payload_mass, p.rope_length
    ml = m * l
    J = m * l**2 + p.inertia_transverse
    # The kinetic energy's mass matrix (that of the equations of motion).
    M_aa = (m * l * l + p.inertia_transverse) * (cb * cb) + p.inertia_axial * sb * sb
    M_xa, M_xb, M_yb = -ml * ca * cb, ml * sa * sb, -ml * cb
    kinetic = 0.5 * (p.mass_x * xd**2 + p.mass_y * yd**2 + M_aa * ad**2 + J * bd**2)
    kinetic = kinetic + M_xa * xd * ad + M_xb * xd * bd + M_yb * yd * bd
    height = -p.rope_length * np.cos(s[..., ALPHA]) * np.cos(s[..., BETA])
    return kinetic + p.payload_mass * p.gravity * height + 0.5 * p.torsion_stiffness * s[..., TORSION] ** 2


def equilibrium(p: GantryCraneParams, accel: tuple[float, float] = (0.0, 0.0)) -> tuple[float, float]:
    """Swing angles ``(alpha_e, beta_e)`` [rad] at which the payload rides along, at rest
    relative to the carts, while they accelerate at ``accel`` [m/s^2] (torsion untwisted):
    the rope along the apparent gravity, ``tan(alpha) = a_x/g``,
    ``tan(beta) = a_y/(g cos(alpha) + a_x sin(alpha))``; paper 002 eq. 13 in small angles."""
    ax, ay = accel
    a = math.atan2(ax, p.gravity)
    b = math.atan2(ay, p.gravity * math.cos(a) + ax * math.sin(a))
    return a, b


def linearize(
    p: GantryCraneParams, actuator: str = "torque", accel: tuple[float, float] = (0.0, 0.0)
) -> tuple[NDArray, NDArray]:
    """Analytic ``A`` (9x9) and ``B`` (9x2) about the relative equilibrium of constant cart
    acceleration ``accel`` (paper 002 eqs. 10-14, in this module's coordinates).

    The equilibrium (:func:`equilibrium`) is held by the torques ``T = M a r`` on the
    ``"torque"`` actuator (input: torques [N m]) or by the commanded accelerations on the
    ``"acceleration"`` actuator (input [m/s^2]); the ``"velocity"`` actuator (input [m/s])
    is linearized about rest only. The swing rates vanish there, so the velocity terms
    drop out and, with ``q'' = (a_x, a_y, 0, 0)``, ``d(q'')/dq = M^-1 (dF/dq - (dM/dq) q'')``.
    """
    if actuator not in ("torque", "acceleration", "velocity"):
        raise ValueError(f"unknown actuator {actuator!r}; allowed: torque, acceleration, velocity")
    ax, ay = (float(v) for v in accel)
    if actuator == "velocity" and (ax or ay):
        raise ValueError(f"the velocity actuator is linearized about rest only, got accel={accel!r}")
    a, b = equilibrium(p, (ax, ay))
    sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
    m, l, g, c = p.payload_mass, p.rope_length, p.gravity, p.pivot_damping
    mgl, ml = m * g * l, m * l
    # Swing rows' generalized forces with the cart accelerations moved in, G = f - M_sc a,
    # differentiated by (alpha, beta); rate terms are damping only.
    dGa = np.array([-mgl * ca * cb - ml * sa * cb * ax, mgl * sa * sb - ml * ca * sb * ax])
    dGb = np.array(
        [mgl * sa * sb - ml * ca * sb * ax, -mgl * ca * cb - ml * sa * cb * ax - ml * sb * ay],
    )
    M_aa = (m * l**2 + p.inertia_transverse) * cb**2 + p.inertia_axial * sb**2
    M_bb = m * l**2 + p.inertia_transverse
    M_xa, M_xb, M_yb = -ml * ca * cb, ml * sa * sb, -ml * cb
    A, B = np.zeros((9, 9)), np.zeros((9, 2))
    A[X, X_DOT] = A[Y, Y_DOT] = A[ALPHA, ALPHA_DOT] = A[BETA, BETA_DOT] = 1.0
    A[TORSION, ALPHA_DOT] = -sb
    # Generalized-force Jacobian on (x, y, alpha, beta) rows by state column.
    F = np.zeros((4, 9))
    F[2, [ALPHA, BETA]] = dGa
    F[3, [ALPHA, BETA]] = dGb
    F[2, TORSION] = p.torsion_stiffness * sb
    F[2, ALPHA_DOT] = -c * cb**2
    F[3, BETA_DOT] = -c
    acc_rows = [X_DOT, Y_DOT, ALPHA_DOT, BETA_DOT]
    if actuator == "torque":
        M = np.array(
            [
                [p.mass_x, 0.0, M_xa, M_xb],
                [0.0, p.mass_y, 0.0, M_yb],
                [M_xa, 0.0, M_aa, 0.0],
                [M_xb, M_yb, 0.0, M_bb],
            ]
        )
        Minv = np.linalg.inv(M)
        A[acc_rows] = Minv @ F
        B[acc_rows] = Minv[:, :2] / np.array([p.drum_radius_x, p.drum_radius_y])
        return A, B
    Ms = np.array([M_aa, M_bb])
    A[[ALPHA_DOT, BETA_DOT]] = F[2:] / Ms[:, None]
    # d(s'')/d(a_x, a_y) at the equilibrium.
    dS = -np.array([[M_xa, 0.0], [M_xb, M_yb]]) / Ms[:, None]
    if actuator == "acceleration":
        B[X_DOT, 0] = B[Y_DOT, 1] = 1.0
        B[[ALPHA_DOT, BETA_DOT]] = dS
        return A, B
    tau = p.servo_time_constant
    # a = (v_c - v)/tau on each axis.
    for k, col in enumerate((X_DOT, Y_DOT)):
        A[X_DOT + 2 * k, col] = -1.0 / tau
        A[[ALPHA_DOT, BETA_DOT], col] += -dS[:, k] / tau
        B[X_DOT + 2 * k, k] = 1.0 / tau
        B[[ALPHA_DOT, BETA_DOT], k] = dS[:, k] / tau
    return A, B


def spherical_angles(alpha: ArrayLike, beta: ArrayLike) -> tuple[NDArray, NDArray]:
    """Paper 002's spherical angles ``(theta, psi)`` [rad] of a rope direction: the payload
    at ``(x + l sin(theta) cos(psi), y + l sin(theta) sin(psi), -l cos(theta))``
    (eq. 2); ``theta >= 0``, ``psi = atan2(...)`` (0 at the vertical, where it is undefined)."""
    sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
    theta = np.arccos(np.clip(ca * cb, -1.0, 1.0))
    psi = np.arctan2(-sb, -sa * cb)
    return theta, psi


def paper_spherical_derivative(
    state: ArrayLike, torque_x: float, torque_y: float, p: GantryCraneParams
) -> NDArray[np.float64]:
    """Paper 002's own equations (5)-(8) in spherical angles, for comparison.

    State ``[x, x', y, y', theta, theta', psi, psi', phi]`` (one crane). The payload is
    spin-free in the spherical angles' frame, so it yaws with ``psi`` and
    ``phi' = psi' cos(theta)`` (eq. 4). Equations, with ``u_i = T_i r_i/(l J_i)`` (the OCR's
    ``I1 J1`` is ``l J1``) and ``s = sin``, ``c = cos``::

        d1 (th'' c_th c_ps - ps'' s_th s_ps - 2 th' ps' c_th s_ps - (th'^2 + ps'^2) s_th c_ps) + x''/l = u1
        d2 (th'' c_th s_ps + ps'' s_th c_ps + 2 th' ps' c_th c_ps - (th'^2 + ps'^2) s_th s_ps) + y''/l = u2
        m_t th'' + (x'' c_ps + y'' s_ps) c_th / l - (m_t - m_a) ps'^2 s_th c_th + (g/l) s_th = 0
        (m_t s_th^2 + m_a c_th^2) ps'' + (y'' c_ps - x'' s_ps) s_th / l
            + 2 (m_t - m_a) th' ps' s_th c_th + m_p phi c_th = 0

    (the OCR prints ``m_p phi'`` in eq. 8; its ``B_n`` has ``m_p phi``, as the torsion
    energy ``p phi^2/2`` gives). With ``m_a = 0`` it is singular at ``theta = 0``; with
    ``I_a = p = 0`` it is this module's model in other coordinates.
    """
    x, xd, y, yd, th, thd, ps, psd, phi = np.asarray(state, dtype=float)
    l, g = p.rope_length, p.gravity
    st, ct, sp_, cp = math.sin(th), math.cos(th), math.sin(ps), math.cos(ps)
    d1, d2, mt, ma = p.d1, p.d2, p.m_t, p.m_a
    u1 = torque_x / p.drum_radius_x / (p.mass_x * l)
    u2 = torque_y / p.drum_radius_y / (p.mass_y * l)
    # Unknowns [th'', ps'', x''/l, y''/l] (the paper's A_n, B_n of eq. 9).
    A = np.array(
        [
            [d1 * ct * cp, -d1 * st * sp_, 1.0, 0.0],
            [d2 * ct * sp_, d2 * st * cp, 0.0, 1.0],
            [mt, 0.0, ct * cp, ct * sp_],
            [0.0, mt * st**2 + ma * ct**2, -st * sp_, st * cp],
        ]
    )
    rhs = np.array(
        [
            u1 + d1 * (2.0 * thd * psd * ct * sp_ + (thd**2 + psd**2) * st * cp),
            u2 + d2 * (-2.0 * thd * psd * ct * cp + (thd**2 + psd**2) * st * sp_),
            (mt - ma) * psd**2 * st * ct - g / l * st,
            -2.0 * (mt - ma) * thd * psd * st * ct - p.m_p * phi * ct,
        ]
    )
    thdd, psdd, xdd_l, ydd_l = np.linalg.solve(A, rhs)
    return np.array([xd, xdd_l * l, yd, ydd_l * l, thd, thdd, psd, psdd, psd * ct])


class GantryPlant(crane2d.Crane2DPlant):
    """Paper 002's gantry (``CraneGym/Crane2D-v0`` with ``preset="paper002"``): the 2D
    crane with a rigid-body payload and rope torsion, the state gaining the torsion angle
    (:data:`STATE_NAMES`). Drives: ``"torque"`` (default; motor torques through the drums,
    the carts free), ``"acceleration"`` or ``"velocity"``.
    """

    kernel = "gantry"

    state_names = STATE_NAMES
    drive_names = ("torque", "acceleration", "velocity")

    @property
    def swing_length(self) -> float:
        return self.params.pendulum_length

    def make_drives(self, actuator: str | None) -> tuple[Drive, ...]:
        name = self.check_actuator(actuator, "paper002")
        p = self.params
        if name == "torque":
            return TorqueDrive(p.max_torque_x, p.drum_radius_x), TorqueDrive(p.max_torque_y, p.drum_radius_y)
        drive = trolley_drive(name, p)
        return drive, drive

    def derivative(self, state: NDArray, accel: NDArray, external_force: NDArray | None = None) -> NDArray:
        return derivative_stiff(state, accel[:, 0], accel[:, 1], self.params, external_force)

    def derivative_forced(
        self,
        state: NDArray,
        command: NDArray,
        drives: tuple[Drive, ...],
        external_force: NDArray | None = None,
    ) -> NDArray:
        return derivative_torque(state, command[:, 0], command[:, 1], self.params, external_force)

    def speed_bound(self, drives: tuple[Drive, ...], time_limit: float) -> float:
        """Per-axis speed bound [m/s]: ``max_speed`` for the stiff drives. Under torques
        the momentum of an axis grows at most by ``F_max`` per second, and the cart moves
        faster than the momentum's share by at most the swing's part,
        ``|x'| <= F_max t_lim / M + m l (|alpha'| + |beta'|) / M``."""
        if drives[0].kind != "force":
            return self.params.max_speed
        p = self.params
        rate = np.sqrt(2.0) * p.omega / np.cos(crane2d.BETA_LIMIT)
        bounds = [
            torque / r * time_limit / mass + p.payload_mass * p.rope_length * 2.0 * rate / mass
            for torque, r, mass in (
                (p.max_torque_x, p.drum_radius_x, p.mass_x),
                (p.max_torque_y, p.drum_radius_y, p.mass_y),
            )
        ]
        return float(max(bounds))

    def _extra_state(self, state: NDArray) -> dict[str, float]:
        # The payload's angular velocity about the rope: the torsion angle's rate.
        out = {"torsion_dot": float(-state[ALPHA_DOT] * np.sin(state[BETA]))}
        theta, psi = spherical_angles(state[ALPHA], state[BETA])
        out.update({"theta": float(theta), "psi": float(psi)})
        return out

    def linearize(self, drives: tuple[Drive, ...], **point: Any) -> tuple[NDArray, NDArray]:
        """:func:`linearize` (9x9, 9x2) for the drives; ``accel=(a_x, a_y)`` picks the
        relative equilibrium of constant cart acceleration."""
        return linearize(self.params, drives[0].name, **point)

    def mjcf(self, drives: tuple[Drive, ...], timestep: float) -> str:
        return mjcf.gantry_xml(self.params, drives[0].name, timestep)

    def to_mujoco(self, state: NDArray, data: Any, sim: Any = None) -> None:
        super().to_mujoco(state, data, sim)
        sim.scratch["torsion"] = float(state[TORSION])

    def from_mujoco(self, data: Any, sim: Any = None) -> NDArray:
        return np.append(super().from_mujoco(data, sim), sim.scratch["torsion"])

    def mujoco_advance(self, sim: Any, data: Any, command: NDArray) -> None:
        """MuJoCo over one period, with the rope torsion beside it.

        Paper 002's rope torsion ``phi`` (the rope twists at the payload's angular velocity
        about the rope, ``phi' = w . e``, and resists with the torque ``-p phi e``) is not a
        MuJoCo joint: ``phi`` is integrated beside MuJoCo, one MuJoCo step at a time by the
        trapezoidal rule on MuJoCo's own ``w . e``, and applied as a torque on the payload
        held over each step (first order in the step; the preset's ``p = 0.1 N m/rad``
        against ``m g l = 2e5 N m`` makes its effect on the swing ~1e-6 of it).
        """
        mujoco, m = sim.mujoco, sim.model
        h, p = m.opt.timestep, self.params.torsion_stiffness
        body = sim.payload
        velocity = np.zeros(6)

        def twist_rate() -> tuple[float, NDArray]:
            mujoco.mj_kinematics(m, data)
            mujoco.mj_comPos(m, data)
            mujoco.mj_comVel(m, data)
            mujoco.mj_objectVelocity(m, data, mujoco.mjtObj.mjOBJ_BODY, body, velocity, 0)
            rope = data.xipos[body] - data.xpos[body]
            e = rope / np.linalg.norm(rope)
            return float(velocity[:3] @ e), e

        rate, e = twist_rate()
        torsion = sim.scratch["torsion"]
        for _ in range(sim.steps):
            data.xfrc_applied[body, 3:] = -p * torsion * e
            mujoco.mj_step(m, data)
            new_rate, e = twist_rate()
            torsion += 0.5 * h * (rate + new_rate)
            rate = new_rate
        sim.scratch["torsion"] = torsion
