r"""MuJoCo as the physics of the transfer cores: ``gym.make(..., backend="mujoco")``.

Each crane is rebuilt as an MJCF model from the same parameters -- slide joints for the
trolley (``x``), the girder (``y``) and the hoist (``l``), hinges for the swing -- and
stepped by MuJoCo's own RK4 integrator. Only the physics changes: the command of each
drive (clipping, servo reference), the observation, reward, settling, metrics and
``state_dict()`` are the analytic core's, inherited. None of the analytic equations of
motion enter the model, so agreement of the two backends checks them independently.

How the drives become MuJoCo actuators (:func:`drive_xml`):

* ``"acceleration"``: the drive is stiff, the axis' acceleration is prescribed whatever
  the payload does. The slide gets a reflected drive inertia (MuJoCo's ``armature``)
  ``J = STIFF_DRIVE_RATIO`` times the crane's moving mass and a motor of gear ``J``, so
  ``ctrl = a`` gives :math:`\ddot q = a` up to the payload's reaction over ``J``, a
  relative error below ``1 / STIFF_DRIVE_RATIO``.
* ``"velocity"``: the same inertia driven by MuJoCo's velocity servo with gain
  ``kv = J / tau``: :math:`J \ddot q = (J/\tau)(v_c - \dot q)`, the first-order servo.
* ``"force"``: no added inertia; the trolley body has mass ``M``, joint damping ``D`` and
  a motor of gear 1, ``ctrl = F``: the payload's reaction comes from MuJoCo's dynamics.
* ``"torque"`` (paper 002's gantry): a drum of radius ``r`` and inertia ``I`` per axis,
  ``armature = I / r^2`` and gear ``1 / r``, ``ctrl = T`` (:func:`gantry_xml`).

The rope is a massless rigid link: the payload body sits on the swing joints with its
point mass at the rope's end (a vanishing rotational inertia, ``POINT_INERTIA`` times
:math:`m l^2`); pivot damping is the hinge's joint damping, a torque :math:`-c \dot q`.
For the planar cranes that is the analytic model's rate :math:`c / (m l^2)`; for the 2D
crane the ``alpha`` hinge's inertia is :math:`m l^2 \cos^2\beta`, so off the x-z plane
MuJoCo damps ``alpha`` slightly more than the analytic
:mod:`crane_gym.models.spatial` (a difference of ~1e-3 deg RMS over 20 s at
``pivot_damping = 5``; none without damping).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from crane_gym.envs.hoist_core import HoistTransferCore, SpatialHoistTransferCore, make_hoist_core
from crane_gym.envs.path_core import PathTransferCore
from crane_gym.envs.planar_core import PlanarTransferCore
from crane_gym.envs.spatial_core import SpatialTransferCore
from crane_gym.envs.transfer_core import TransferCore
from crane_gym.models import hoisting, path, planar, spatial
from crane_gym.render.gl import select_gl_backend

select_gl_backend()
import mujoco  # noqa: E402

#: Drive inertia of a stiff axis over the crane's moving mass.
STIFF_DRIVE_RATIO = 1e9
#: Rotational inertia of the point payload, as a fraction of ``m l^2``.
POINT_INERTIA = 1e-12


def drive_xml(joint: str, drive: str, moving_mass: float, servo_time_constant: float) -> tuple[str, str]:
    """Joint attributes and the actuator element of one driven slide (see the module table).

    Returns
    -------
    joint_attrs : str
        Extra attributes of the ``<joint>`` element (``armature``).
    actuator : str
        The ``<motor>`` or ``<velocity>`` element.
    """
    if drive == "force":
        return "", f'<motor name="{joint}" joint="{joint}" gear="1"/>'
    inertia = STIFF_DRIVE_RATIO * moving_mass
    attrs = f'armature="{inertia:.17g}"'
    if drive == "acceleration":
        return attrs, f'<motor name="{joint}" joint="{joint}" gear="{inertia:.17g}"/>'
    if drive == "velocity":
        return attrs, f'<velocity name="{joint}" joint="{joint}" kv="{inertia / servo_time_constant:.17g}"/>'
    raise ValueError(f"unknown drive {drive!r}; allowed: acceleration, velocity, force")


def _option(timestep: float, gravity: float) -> str:
    return (
        f'<option timestep="{timestep:.17g}" gravity="0 0 {-gravity:.17g}" integrator="RK4">'
        '<flag contact="disable"/></option>'
    )


def _payload(mass: float, depth: float) -> str:
    i = POINT_INERTIA * mass * depth**2
    return f'<inertial pos="0 0 {-depth:.17g}" mass="{mass:.17g}" diaginertia="{i:.6g} {i:.6g} {i:.6g}"/>'


def planar_xml(params: Any, drive: str, timestep: float) -> str:
    """MJCF of the planar crane: trolley slide ``x``, swing hinge ``theta`` about ``+y``
    (a positive angle moves the payload to ``-x``, the planar convention)."""
    p = params
    attrs, act = drive_xml("x", drive, p.trolley_mass + p.payload_mass, p.servo_time_constant)
    friction = f' damping="{p.trolley_friction:.17g}"' if drive == "force" else ""
    return f"""<mujoco model="crane1d">
  {_option(timestep, p.gravity)}
  <worldbody>
    <body name="trolley">
      <joint name="x" type="slide" axis="1 0 0" {attrs}{friction}/>
      <inertial pos="0 0 0" mass="{p.trolley_mass:.17g}" diaginertia="1 1 1"/>
      <body name="payload">
        <joint name="theta" type="hinge" axis="0 1 0" damping="{p.pivot_damping:.17g}"/>
        {_payload(p.payload_mass, p.rope_length)}
      </body>
    </body>
  </worldbody>
  <actuator>{act}</actuator>
</mujoco>"""


def _two_axis_xml(
    name: str,
    p: Any,
    timestep: float,
    x: tuple[str, str],
    y: tuple[str, str],
    girder_mass: float,
    payload: str,
) -> str:
    """MJCF of a girder slide ``y`` carrying a trolley slide ``x`` with the payload on the
    ``alpha``, ``beta`` hinge pair (:func:`spatial_xml`); ``x`` and ``y`` are each axis's
    joint attributes and actuator (:func:`drive_xml`), ``payload`` the payload body's
    inertial element."""
    (xa, xact), (ya, yact) = x, y
    return f"""<mujoco model="{name}">
  {_option(timestep, p.gravity)}
  <worldbody>
    <body name="girder">
      <joint name="y" type="slide" axis="0 1 0" {ya}/>
      <inertial pos="0 0 0" mass="{girder_mass:.17g}" diaginertia="1 1 1"/>
      <body name="trolley">
        <joint name="x" type="slide" axis="1 0 0" {xa}/>
        <inertial pos="0 0 0" mass="{p.trolley_mass:.17g}" diaginertia="1 1 1"/>
        <body name="payload">
          <joint name="alpha" type="hinge" axis="0 1 0" damping="{p.pivot_damping:.17g}"/>
          <joint name="beta" type="hinge" axis="-1 0 0" damping="{p.pivot_damping:.17g}"/>
          {payload}
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>{xact}{yact}</actuator>
</mujoco>"""


def spatial_xml(params: Any, drive: str, timestep: float) -> str:
    """MJCF of the 2D crane: girder slide ``y`` carrying the trolley slide ``x``, and the
    swing as two hinges in series on the payload body -- ``alpha`` about ``+y``, then
    ``beta`` about the rotated ``-x`` -- which is exactly the projected-angle pair of
    :mod:`crane_gym.models.spatial`."""
    p = params
    ya, yact = drive_xml("y", drive, p.trolley_mass + p.payload_mass, p.servo_time_constant)
    xa, xact = drive_xml("x", drive, p.trolley_mass + p.payload_mass, p.servo_time_constant)
    payload = _payload(p.payload_mass, p.rope_length)
    return _two_axis_xml("crane2d", p, timestep, (xa, xact), (ya, yact), p.trolley_mass, payload)


def gantry_xml(params: Any, drive: str, timestep: float) -> str:
    """MJCF of paper 002's gantry (:mod:`crane_gym.models.gantry`): girder (mass ``m2``) on
    slide ``y``, trolley (``m1``) on slide ``x``, the payload a rigid body of inertia
    ``(I_t, I_t, I_a)`` about its centre at the rope's end, on the ``alpha``, ``beta`` hinge
    pair of :func:`spatial_xml`. The ``"torque"`` drive turns a drum of radius ``r`` and
    inertia ``I`` per axis: the slide's ``armature`` is ``I / r^2`` and the motor's gear
    ``1 / r`` (``ctrl = T``). The stiff drives are :func:`drive_xml`'s. Rope torsion is not
    in the model; :class:`MujocoSpatialCore` applies it as a torque on the payload."""
    p = params
    axes = []
    for name, inertia, radius, moved in (
        ("x", p.drum_inertia_x, p.drum_radius_x, p.mass_x),
        ("y", p.drum_inertia_y, p.drum_radius_y, p.mass_y),
    ):
        if drive == "torque":
            attrs = f'armature="{inertia / radius**2:.17g}"'
            act = f'<motor name="{name}" joint="{name}" gear="{1.0 / radius:.17g}"/>'
        else:
            attrs, act = drive_xml(name, drive, moved, p.servo_time_constant)
        axes.append((attrs, act))
    (xa, xact), (ya, yact) = axes
    it, ia = p.inertia_transverse, p.inertia_axial
    floor = POINT_INERTIA * p.payload_mass * p.rope_length**2  # MuJoCo needs inertia > 0
    diag = f"{max(it, floor):.17g} {max(it, floor):.17g} {max(ia, floor):.17g}"
    payload = f'<inertial pos="0 0 {-p.rope_length:.17g}" mass="{p.payload_mass:.17g}" diaginertia="{diag}"/>'
    return _two_axis_xml("gantry_crane", p, timestep, (xa, xact), (ya, yact), p.girder_mass, payload)


def hoist_xml(params: Any, drive: str, timestep: float) -> str:
    """MJCF of the hoisting crane: trolley slide ``x``, then on the payload body the swing
    hinge ``theta`` about the pivot followed by the hoist slide along the swung rope
    (``+l`` pays out). The slide's zero is at ``params.rope_length``."""
    p = params
    xa, xact = drive_xml("x", drive, p.trolley_mass + p.payload_mass, p.servo_time_constant)
    la, lact = drive_xml("l", drive, p.payload_mass, p.servo_time_constant)
    l0 = p.rope_length
    i = POINT_INERTIA * p.payload_mass * p.min_rope_length**2
    return f"""<mujoco model="hoist_crane">
  {_option(timestep, p.gravity)}
  <worldbody>
    <body name="trolley">
      <joint name="x" type="slide" axis="1 0 0" {xa}/>
      <inertial pos="0 0 0" mass="{p.trolley_mass:.17g}" diaginertia="1 1 1"/>
      <body name="payload" pos="0 0 {-l0:.17g}">
        <joint name="theta" type="hinge" pos="0 0 {l0:.17g}" axis="0 1 0" damping="{p.pivot_damping:.17g}"/>
        <joint name="l" type="slide" axis="0 0 -1" {la}/>
        <inertial pos="0 0 0" mass="{p.payload_mass:.17g}" diaginertia="{i:.6g} {i:.6g} {i:.6g}"/>
      </body>
    </body>
  </worldbody>
  <actuator>{xact}{lact}</actuator>
</mujoco>"""


def spatial_hoist_xml(params: Any, drive: str, timestep: float) -> str:
    """MJCF of the hoisting crane with trolley and girder: girder slide ``y``, trolley
    slide ``x``, then on the payload body the swing hinges ``alpha`` and ``beta`` about the
    pivot (as :func:`spatial_xml`) followed by the hoist slide along the swung rope."""
    p = params
    ya, yact = drive_xml("y", drive, p.trolley_mass + p.payload_mass, p.servo_time_constant)
    xa, xact = drive_xml("x", drive, p.trolley_mass + p.payload_mass, p.servo_time_constant)
    la, lact = drive_xml("l", drive, p.payload_mass, p.servo_time_constant)
    l0 = p.rope_length
    i = POINT_INERTIA * p.payload_mass * p.min_rope_length**2
    return f"""<mujoco model="hoist_crane_2d">
  {_option(timestep, p.gravity)}
  <worldbody>
    <body name="girder">
      <joint name="y" type="slide" axis="0 1 0" {ya}/>
      <inertial pos="0 0 0" mass="{p.trolley_mass:.17g}" diaginertia="1 1 1"/>
      <body name="trolley">
        <joint name="x" type="slide" axis="1 0 0" {xa}/>
        <inertial pos="0 0 0" mass="{p.trolley_mass:.17g}" diaginertia="1 1 1"/>
        <body name="payload" pos="0 0 {-l0:.17g}">
          <joint name="alpha" type="hinge" pos="0 0 {l0:.17g}" axis="0 1 0" damping="{p.pivot_damping:.17g}"/>
          <joint name="beta" type="hinge" pos="0 0 {l0:.17g}" axis="-1 0 0" damping="{p.pivot_damping:.17g}"/>
          <joint name="l" type="slide" axis="0 0 -1" {la}/>
          <inertial pos="0 0 0" mass="{p.payload_mass:.17g}" diaginertia="{i:.6g} {i:.6g} {i:.6g}"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>{xact}{yact}{lact}</actuator>
</mujoco>"""


def path_xml(params: Any, timestep: float) -> str:
    """MJCF of paper 003's rig: the head is the tip of an arm of radius ``R`` turning about
    ``-z`` at ``(R, 0, 0)`` through the path angle ``zeta`` (so the tip runs through
    ``(R (1 - cos zeta), R sin zeta)``), a counter-turning hinge at the tip keeps the
    pendulum's frame fixed in the world, then the ``alpha``, ``beta`` hinges and the
    string's slide as in :func:`spatial_hoist_xml`. ``zeta``, the counter hinge and the
    string slide are stiff drives (:func:`drive_xml`, ``"acceleration"``)."""
    p = params
    r, m = p.radius, p.payload_mass
    za, zact = drive_xml("zeta", "acceleration", m * r**2, 1.0)
    ca, cact = drive_xml("counter", "acceleration", m * r**2, 1.0)
    la, lact = drive_xml("l", "acceleration", m, 1.0)
    l0 = p.base_length
    i = POINT_INERTIA * m * p.min_length**2
    return f"""<mujoco model="path_pendulum">
  {_option(timestep, p.gravity)}
  <worldbody>
    <body name="arm" pos="{r:.17g} 0 0">
      <joint name="zeta" type="hinge" axis="0 0 -1" {za}/>
      <inertial pos="0 0 0" mass="{m:.17g}" diaginertia="1 1 1"/>
      <body name="head" pos="{-r:.17g} 0 0">
        <joint name="counter" type="hinge" axis="0 0 1" {ca}/>
        <inertial pos="0 0 0" mass="{m:.17g}" diaginertia="1 1 1"/>
        <body name="payload" pos="0 0 {-l0:.17g}">
          <joint name="alpha" type="hinge" pos="0 0 {l0:.17g}" axis="0 1 0"/>
          <joint name="beta" type="hinge" pos="0 0 {l0:.17g}" axis="-1 0 0"/>
          <joint name="l" type="slide" axis="0 0 -1" {la}/>
          <inertial pos="0 0 0" mass="{m:.17g}" diaginertia="{i:.6g} {i:.6g} {i:.6g}"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>{zact}{cact}{lact}</actuator>
</mujoco>"""


class MujocoBackend(TransferCore):
    """Mixin that advances a transfer core's state with MuJoCo instead of RK4.

    The shared :meth:`TransferCore.step` advances the state through
    :meth:`TransferCore._integrate`; here that runs MuJoCo over the whole period
    (``substeps`` MuJoCo steps) for every crane, so the actuator mapping, divergence
    checks, settling, reward and info stay the shared core's.

    Subclasses set :meth:`_xml`, :meth:`_write` and :meth:`_read`. The mapping between the
    core's state and MuJoCo's ``qpos``/``qvel`` is complete (no other MuJoCo state
    matters without contacts), so one ``MjData`` serves every crane of the batch.
    """

    backend: ClassVar[str] = "mujoco"

    def _setup_mujoco(self) -> None:
        self.model = mujoco.MjModel.from_xml_string(self._xml(self.dt / self.substeps))
        self.data = mujoco.MjData(self.model)
        self._mujoco_steps = self.substeps

    def _xml(self, timestep: float) -> str:
        raise NotImplementedError

    def _write(self, state: NDArray, data: Any) -> None:
        """Set ``data.qpos``/``data.qvel`` from one crane's state row."""
        raise NotImplementedError

    def _read(self, data: Any) -> NDArray:
        """One crane's state row from ``data``."""
        raise NotImplementedError

    def _ctrl(self, command: NDArray) -> NDArray:
        """MuJoCo ``ctrl`` from one crane's physical command (the drive's units)."""
        return np.atleast_1d(command)

    def simulate(self, state: NDArray, command: NDArray) -> NDArray:
        """States after one control period from ``state`` (n, k) under held ``command``."""
        out = np.empty_like(state)
        m, d = self.model, self.data
        for i in range(state.shape[0]):
            mujoco.mj_resetData(m, d)
            self._write(state[i], d)
            d.ctrl[:] = self._ctrl(command[i])
            self._advance(d)
            out[i] = self._read(d)
        return out

    def _advance(self, data: Any) -> None:
        """Run MuJoCo over one control period from ``data``."""
        mujoco.mj_step(self.model, data, nstep=self._mujoco_steps)

    def _integrate(self, command: Any) -> NDArray:
        return self.simulate(self.state, command)


class MujocoPlanarCore(MujocoBackend, PlanarTransferCore):
    """:class:`~crane_gym.envs.planar_core.PlanarTransferCore` simulated by MuJoCo
    (:func:`planar_xml`); same arguments."""

    def __init__(self, n: int, **kwargs: Any) -> None:
        super().__init__(n, **kwargs)
        self._setup_mujoco()

    def _xml(self, timestep: float) -> str:
        return planar_xml(self.params, self.actuator.name, timestep)

    def _write(self, state: NDArray, data: Any) -> None:
        data.qpos[:] = state[[planar.X, planar.THETA]]
        data.qvel[:] = state[[planar.X_DOT, planar.THETA_DOT]]

    def _read(self, data: Any) -> NDArray:
        return np.array([data.qpos[0], data.qvel[0], data.qpos[1], data.qvel[1]])


class MujocoSpatialCore(MujocoBackend, SpatialTransferCore):
    """:class:`~crane_gym.envs.spatial_core.SpatialTransferCore` simulated by MuJoCo
    (:func:`spatial_xml`, or :func:`gantry_xml` for paper 002's presets); same arguments.
    ``qpos = [y, x, alpha, beta]``.

    Paper 002's rope torsion ``phi`` (the rope twists at the payload's angular velocity
    about the rope, ``phi' = w . e``, and resists with the torque ``-p phi e``) is not a
    MuJoCo joint: here ``phi`` is integrated beside MuJoCo, one MuJoCo step at a time by
    the trapezoidal rule on MuJoCo's own ``w . e``, and applied as a torque on the payload
    held over each step (first order in the step; the preset's ``p = 0.1 N m/rad`` against
    ``m g l = 2e5 N m`` makes its effect on the swing ~1e-6 of it).
    """

    def __init__(self, n: int, **kwargs: Any) -> None:
        super().__init__(n, **kwargs)
        self._setup_mujoco()
        self._payload = self.model.body("payload").id
        self._velocity = np.zeros(6)

    def _xml(self, timestep: float) -> str:
        if self.gantry:
            return gantry_xml(self.params, self.actuator, timestep)
        return spatial_xml(self.params, self.actuator, timestep)

    def _write(self, state: NDArray, data: Any) -> None:
        data.qpos[:] = state[[spatial.Y, spatial.X, spatial.ALPHA, spatial.BETA]]
        data.qvel[:] = state[[spatial.Y_DOT, spatial.X_DOT, spatial.ALPHA_DOT, spatial.BETA_DOT]]
        if self.gantry:
            self._torsion = float(state[8])

    def _read(self, data: Any) -> NDArray:
        (y, x, a, b), (yd, xd, ad, bd) = data.qpos, data.qvel
        if self.gantry:
            return np.array([x, xd, y, yd, a, ad, b, bd, self._torsion])
        return np.array([x, xd, y, yd, a, ad, b, bd])

    def _twist_rate(self, data: Any) -> tuple[float, NDArray]:
        """The payload's angular velocity about the rope, ``w . e`` [rad/s], and ``e``."""
        m = self.model
        mujoco.mj_kinematics(m, data)
        mujoco.mj_comPos(m, data)
        mujoco.mj_comVel(m, data)
        mujoco.mj_objectVelocity(m, data, mujoco.mjtObj.mjOBJ_BODY, self._payload, self._velocity, 0)
        rope = data.xipos[self._payload] - data.xpos[self._payload]
        e = rope / np.linalg.norm(rope)
        return float(self._velocity[:3] @ e), e

    def _advance(self, data: Any) -> None:
        if not self.gantry:
            return super()._advance(data)
        m, h, p = self.model, self.model.opt.timestep, self.params.torsion_stiffness
        rate, e = self._twist_rate(data)
        for _ in range(self._mujoco_steps):
            data.xfrc_applied[self._payload, 3:] = -p * self._torsion * e
            mujoco.mj_step(m, data)
            new_rate, e = self._twist_rate(data)
            self._torsion += 0.5 * h * (rate + new_rate)
            rate = new_rate
        return None


class MujocoHoistCore(MujocoBackend, HoistTransferCore):
    """:class:`~crane_gym.envs.hoist_core.HoistTransferCore` simulated by MuJoCo
    (:func:`hoist_xml`); same arguments. ``qpos = [x, theta, l - l0]``. The hinge's
    damping torque ``-c theta'`` on the payload's inertia ``m l^2`` is the analytic rate
    ``c / (m l^2)`` at every rope length.
    """

    def __init__(self, n: int, **kwargs: Any) -> None:
        super().__init__(n, **kwargs)
        self._setup_mujoco()

    def _xml(self, timestep: float) -> str:
        return hoist_xml(self.params, self.actuator, timestep)

    def _write(self, state: NDArray, data: Any) -> None:
        l0 = self.params.rope_length
        data.qpos[:] = (state[hoisting.X], state[hoisting.THETA], state[hoisting.L] - l0)
        data.qvel[:] = state[[hoisting.X_DOT, hoisting.THETA_DOT, hoisting.L_DOT]]

    def _read(self, data: Any) -> NDArray:
        (x, th, dl), (xd, thd, ld) = data.qpos, data.qvel
        return np.array([x, xd, th, thd, dl + self.params.rope_length, ld])


class MujocoSpatialHoistCore(MujocoBackend, SpatialHoistTransferCore):
    """:class:`~crane_gym.envs.hoist_core.SpatialHoistTransferCore` simulated by MuJoCo
    (:func:`spatial_hoist_xml`); same arguments. ``qpos = [y, x, alpha, beta, l - l0]``."""

    def __init__(self, n: int, **kwargs: Any) -> None:
        super().__init__(n, **kwargs)
        self._setup_mujoco()

    def _xml(self, timestep: float) -> str:
        return spatial_hoist_xml(self.params, self.actuator, timestep)

    def _write(self, state: NDArray, data: Any) -> None:
        l0 = self.params.rope_length
        data.qpos[:] = (
            state[spatial.Y],
            state[spatial.X],
            state[spatial.ALPHA],
            state[spatial.BETA],
            state[hoisting.SPATIAL_L] - l0,
        )
        data.qvel[:] = state[
            [spatial.Y_DOT, spatial.X_DOT, spatial.ALPHA_DOT, spatial.BETA_DOT, hoisting.SPATIAL_L_DOT]
        ]

    def _read(self, data: Any) -> NDArray:
        (y, x, a, b, dl), (yd, xd, ad, bd, ld) = data.qpos, data.qvel
        return np.array([x, xd, y, yd, a, ad, b, bd, dl + self.params.rope_length, ld])


class MujocoPathCore(MujocoBackend, PathTransferCore):
    r""":class:`~crane_gym.envs.path_core.PathTransferCore` simulated by MuJoCo
    (:func:`path_xml`); same arguments. ``qpos = [zeta, zeta, alpha, beta, l - l0]``.

    The path acceleration is held over the period as in the analytic core; the string's
    acceleration follows from the path (paper 003, eqs. 29-30), :math:`\ddot l =
    \sigma R [(\sin\zeta + \cos\zeta)\ddot\zeta + (\cos\zeta - \sin\zeta)\dot\zeta^2]`,
    and is set before each MuJoCo step from MuJoCo's ``zeta``, with a stiff correction
    towards the path's ``l(zeta)``, ``l'(zeta, zeta')`` so that holding it over a step
    does not drift.
    """

    def __init__(self, n: int, **kwargs: Any) -> None:
        super().__init__(n, **kwargs)
        self._setup_mujoco()
        # Critically damped correction at 1/10 of the step rate.
        self._gain = 0.1 / self.model.opt.timestep

    def _xml(self, timestep: float) -> str:
        return path_xml(self.params, timestep)

    def _write(self, state: NDArray, data: Any) -> None:
        z, zd = state[path.ZETA], state[path.ZETA_DOT]
        l, ld, _ = path.string_length(z, zd, 0.0, self.params)
        data.qpos[:] = (z, z, state[path.ALPHA], state[path.BETA], l - self.params.base_length)
        data.qvel[:] = (zd, zd, state[path.ALPHA_DOT], state[path.BETA_DOT], ld)

    def _read(self, data: Any) -> NDArray:
        (z, _, a, b, _), (zd, _, ad, bd, _) = data.qpos, data.qvel
        return np.array([z, zd, a, ad, b, bd])

    def _ctrl(self, command: NDArray) -> NDArray:
        self._zeta_ddot = float(np.atleast_1d(command)[0])
        return np.array([self._zeta_ddot, self._zeta_ddot, 0.0])

    def _advance(self, data: Any) -> None:
        m, p, k = self.model, self.params, self._gain
        h, zdd = m.opt.timestep, self._zeta_ddot
        for _ in range(self._mujoco_steps):
            z, zd = data.qpos[0], data.qvel[0]
            l, ld, _ = path.string_length(z, zd, zdd, p)
            # The string's acceleration at the step's midpoint: second order in the step.
            _, _, ldd = path.string_length(z + 0.5 * h * zd + 0.125 * h * h * zdd, zd + 0.5 * h * zdd, zdd, p)
            error = l - p.base_length - data.qpos[4]
            data.ctrl[2] = ldd + k * k * error + 2.0 * k * (ld - data.qvel[4])
            mujoco.mj_step(m, data)


def make_mujoco_hoist_core(n: int, axes: int = 1, **kwargs: Any) -> TransferCore:
    """:func:`~crane_gym.envs.hoist_core.make_hoist_core` with MuJoCo as the physics."""
    if axes == 1:
        return MujocoHoistCore(n, **kwargs)
    if axes == 2:
        return MujocoSpatialHoistCore(n, **kwargs)
    raise ValueError(f"axes must be 1 (trolley and hoist) or 2 (trolley, girder and hoist), got {axes!r}")


#: The MuJoCo-backed core (class or factory) of each analytic core class or factory.
MUJOCO_CORES: dict[Any, Any] = {
    PlanarTransferCore: MujocoPlanarCore,
    SpatialTransferCore: MujocoSpatialCore,
    HoistTransferCore: MujocoHoistCore,
    SpatialHoistTransferCore: MujocoSpatialHoistCore,
    make_hoist_core: make_mujoco_hoist_core,
    PathTransferCore: MujocoPathCore,
}


def mujoco_core_for(core_cls: Any) -> Any:
    """The MuJoCo-backed version of an analytic core class (or core factory)."""
    if getattr(core_cls, "backend", "analytic") == "mujoco":
        return core_cls
    try:
        return MUJOCO_CORES[core_cls]
    except KeyError:
        raise ValueError(f"no MuJoCo backend for {core_cls.__name__}") from None
