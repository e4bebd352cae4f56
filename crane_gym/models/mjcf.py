r"""MJCF models of the cranes, built from their parameters: the MuJoCo backend's
independent model of each plant (:meth:`crane_gym.models.plant.Plant.mjcf`).

Each crane is rebuilt from the same parameters -- slide joints for the trolley (``x``), the
girder (``y``) and the hoist (``l``), hinges for the swing -- and stepped by MuJoCo's own RK4
integrator. None of the analytic equations of motion enter the model, so agreement of the
two backends checks them independently.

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
For the 1D cranes that is the analytic model's rate :math:`c / (m l^2)`; for the 2D
crane the ``alpha`` hinge's inertia is :math:`m l^2 \cos^2\beta`, so off the x-z plane
MuJoCo damps ``alpha`` slightly more than the analytic
:mod:`crane_gym.models.crane2d` (a difference of ~1e-3 deg RMS over 20 s at
``pivot_damping = 5``; none without damping).

Nothing here imports MuJoCo: these are strings.
"""

from __future__ import annotations

from typing import Any

#: Drive inertia of a stiff axis over the crane's moving mass.
STIFF_DRIVE_RATIO = 1e9
#: Rotational inertia of the point payload, as a fraction of ``m l^2``.
POINT_INERTIA = 1e-12


def drive_xml(
    joint: str, drive: str, moving_mass: float, servo_time_constant: float, friction: float = 0.0
) -> tuple[str, str]:
    """Joint attributes and the actuator element of one driven slide (see the module table);
    ``friction`` is the force drive's viscous friction ``D`` [N s/m].

    Returns
    -------
    joint_attrs : str
        Extra attributes of the ``<joint>`` element (``armature``, or a force drive's
        ``damping``).
    actuator : str
        The ``<motor>`` or ``<velocity>`` element.
    """
    if drive == "force":
        return f'damping="{friction:.17g}"', f'<motor name="{joint}" joint="{joint}" gear="1"/>'
    inertia = STIFF_DRIVE_RATIO * moving_mass
    attrs = f'armature="{inertia:.17g}"'
    if drive == "acceleration":
        return attrs, f'<motor name="{joint}" joint="{joint}" gear="{inertia:.17g}"/>'
    if drive == "velocity":
        return attrs, f'<velocity name="{joint}" joint="{joint}" kv="{inertia / servo_time_constant:.17g}"/>'
    raise ValueError(f"unknown drive {drive!r}; allowed: acceleration, velocity, force")


def option_xml(timestep: float, gravity: float) -> str:
    """The MJCF ``<option>`` element: the time step [s], gravity [m/s^2] and MuJoCo's RK4."""
    return (
        f'<option timestep="{timestep:.17g}" gravity="0 0 {-gravity:.17g}" integrator="RK4">'
        '<flag contact="disable"/></option>'
    )


def payload_xml(mass: float, depth: float) -> str:
    """The MJCF ``<inertial>`` of a point payload of ``mass`` [kg] at ``depth`` [m] below its body."""
    i = POINT_INERTIA * mass * depth**2
    return f'<inertial pos="0 0 {-depth:.17g}" mass="{mass:.17g}" diaginertia="{i:.6g} {i:.6g} {i:.6g}"/>'


def crane1d_xml(params: Any, drive: str, timestep: float) -> str:
    """MJCF of the 1D crane: trolley slide ``x``, swing hinge ``theta`` about ``+y``
    (a positive angle moves the payload to ``-x``, the 1D crane's convention)."""
    p = params
    attrs, act = drive_xml(
        "x", drive, p.trolley_mass + p.payload_mass, p.servo_time_constant, p.trolley_friction
    )
    return f"""<mujoco model="crane1d">
  {option_xml(timestep, p.gravity)}
  <worldbody>
    <body name="trolley">
      <joint name="x" type="slide" axis="1 0 0" {attrs}/>
      <inertial pos="0 0 0" mass="{p.trolley_mass:.17g}" diaginertia="1 1 1"/>
      <body name="payload">
        <joint name="theta" type="hinge" axis="0 1 0" damping="{p.pivot_damping:.17g}"/>
        {payload_xml(p.payload_mass, p.rope_length)}
      </body>
    </body>
  </worldbody>
  <actuator>{act}</actuator>
</mujoco>"""


def two_axis_xml(
    name: str,
    p: Any,
    timestep: float,
    x: tuple[str, str],
    y: tuple[str, str],
    girder_mass: float,
    payload: str,
) -> str:
    """MJCF of a girder slide ``y`` carrying a trolley slide ``x`` with the payload on the
    ``alpha``, ``beta`` hinge pair (:func:`crane2d_xml`); ``x`` and ``y`` are each axis's
    joint attributes and actuator (:func:`drive_xml`), ``payload`` the payload body's
    inertial element."""
    (xa, xact), (ya, yact) = x, y
    return f"""<mujoco model="{name}">
  {option_xml(timestep, p.gravity)}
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


def axis_drives_xml(p: Any, drives: tuple[str, ...], axes: str) -> list[tuple[str, str]]:
    """:func:`drive_xml` of each driven slide of a point-payload crane (``axes`` among
    ``"x"``, ``"y"``, ``"l"``, one drive name each): the trolley moves trolley and payload,
    the girder the girder too, the hoist the payload."""
    moved = {
        "x": p.trolley_mass + p.payload_mass,
        "y": p.girder_mass + p.trolley_mass + p.payload_mass,
        "l": p.payload_mass,
    }
    return [
        drive_xml(axis, name, moved[axis], p.servo_time_constant, p.trolley_friction)
        for axis, name in zip(axes, drives)
    ]


def crane2d_xml(params: Any, drives: tuple[str, str], timestep: float) -> str:
    """MJCF of the 2D crane: girder slide ``y`` (mass ``girder_mass``) carrying the trolley
    slide ``x``, and the swing as two hinges in series on the payload body -- ``alpha``
    about ``+y``, then ``beta`` about the rotated ``-x`` -- which is exactly the
    projected-angle pair of :mod:`crane_gym.models.crane2d`."""
    p = params
    x, y = axis_drives_xml(p, drives, "xy")
    payload = payload_xml(p.payload_mass, p.rope_length)
    return two_axis_xml("crane2d", p, timestep, x, y, p.girder_mass, payload)


def gantry_xml(params: Any, drive: str, timestep: float) -> str:
    """MJCF of paper 002's gantry (:mod:`crane_gym.models.gantry`): girder (mass ``m2``) on
    slide ``y``, trolley (``m1``) on slide ``x``, the payload a rigid body of inertia
    ``(I_t, I_t, I_a)`` about its centre at the rope's end, on the ``alpha``, ``beta`` hinge
    pair of :func:`crane2d_xml`. The ``"torque"`` drive turns a drum of radius ``r`` and
    inertia ``I`` per axis: the slide's ``armature`` is ``I / r^2`` and the motor's gear
    ``1 / r`` (``ctrl = T``). The stiff drives are :func:`drive_xml`'s. Rope torsion is not
    in the model; :class:`~crane_gym.models.gantry.GantryPlant` applies it as a torque on the payload."""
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
    return two_axis_xml("gantry_crane", p, timestep, (xa, xact), (ya, yact), p.girder_mass, payload)


def hoist_xml(params: Any, drives: tuple[str, str], timestep: float) -> str:
    """MJCF of the hoisting crane: trolley slide ``x``, then on the payload body the swing
    hinge ``theta`` about the pivot followed by the hoist slide along the swung rope
    (``+l`` pays out). The slide's zero is at ``params.rope_length``."""
    p = params
    (xa, xact), (la, lact) = axis_drives_xml(p, drives, "xl")
    l0 = p.rope_length
    i = POINT_INERTIA * p.payload_mass * p.min_rope_length**2
    return f"""<mujoco model="hoist_crane">
  {option_xml(timestep, p.gravity)}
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


def hoist2d_xml(params: Any, drives: tuple[str, str, str], timestep: float) -> str:
    """MJCF of the hoisting crane with trolley and girder: girder slide ``y``, trolley
    slide ``x``, then on the payload body the swing hinges ``alpha`` and ``beta`` about the
    pivot (as :func:`crane2d_xml`) followed by the hoist slide along the swung rope."""
    p = params
    (xa, xact), (ya, yact), (la, lact) = axis_drives_xml(p, drives, "xyl")
    l0 = p.rope_length
    i = POINT_INERTIA * p.payload_mass * p.min_rope_length**2
    return f"""<mujoco model="hoist_crane_2d">
  {option_xml(timestep, p.gravity)}
  <worldbody>
    <body name="girder">
      <joint name="y" type="slide" axis="0 1 0" {ya}/>
      <inertial pos="0 0 0" mass="{p.girder_mass:.17g}" diaginertia="1 1 1"/>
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
    string's slide as in :func:`hoist2d_xml`. ``zeta``, the counter hinge and the
    string slide are stiff drives (:func:`drive_xml`, ``"acceleration"``)."""
    p = params
    r, m = p.radius, p.payload_mass
    za, zact = drive_xml("zeta", "acceleration", m * r**2, 1.0)
    ca, cact = drive_xml("counter", "acceleration", m * r**2, 1.0)
    la, lact = drive_xml("l", "acceleration", m, 1.0)
    l0 = p.base_length
    i = POINT_INERTIA * m * p.min_length**2
    return f"""<mujoco model="path_pendulum">
  {option_xml(timestep, p.gravity)}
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


def flexible_xml(params: Any, rope: Any, drive: str, timestep: float) -> str:
    """MJCF of the flexible crane: trolley slide ``x``; hinges ``joint_1 .. joint_N`` at the
    tops of the rope's rods (relative angles, about ``+y``, so positive swings the payload
    to ``-x``); the hook welded to the last rod's end; hinge ``joint_{N+1}`` at the hook for
    the sling; the payload a point mass with site ``payload``. Pivot damping acts at
    ``joint_1``."""
    p, n = params, rope.links
    m = p.payload_mass
    sling = rope.sling_fraction * p.rope_length
    rod = (p.rope_length - sling) / n
    rod_mass = rope.rope_mass_ratio * m / n
    hook_mass = rope.hook_mass_ratio * m
    hanging = m + hook_mass + rope.rope_mass_ratio * m
    attrs, act = drive_xml("x", drive, p.trolley_mass + hanging, p.servo_time_constant, p.trolley_friction)
    i_rod = rod_mass * rod**2 / 12.0
    i_point = POINT_INERTIA * m * p.rope_length**2
    g = "{:.17g}".format
    point = f'diaginertia="{i_point:.6g} {i_point:.6g} {i_point:.6g}"'
    hook_inertial = f'<inertial pos="0 0 0" mass="{g(hook_mass)}" {point}/>' if hook_mass > 0 else ""
    inner = f"""<body name="hook" pos="0 0 {g(-rod)}">
          {hook_inertial}
          <body name="sling">
            <joint name="joint_{n + 1}" type="hinge" axis="0 1 0"/>
            <inertial pos="0 0 {g(-sling)}" mass="{g(m)}" {point}/>
            <site name="payload" pos="0 0 {g(-sling)}"/>
          </body>
        </body>"""
    for k in range(n, 0, -1):
        damping = f' damping="{g(p.pivot_damping)}"' if k == 1 else ""
        pos = "0 0 0" if k == 1 else f"0 0 {g(-rod)}"
        inner = f"""<body name="link_{k}" pos="{pos}">
        <joint name="joint_{k}" type="hinge" axis="0 1 0"{damping}/>
        <inertial pos="0 0 {g(-rod / 2)}" mass="{g(rod_mass)}"
                  diaginertia="{g(i_rod)} {g(i_rod)} {i_point:.6g}"/>
        {inner}
      </body>"""
    return f"""<mujoco model="crane1d_flexible">
  <option timestep="{g(timestep)}" gravity="0 0 {g(-p.gravity)}" integrator="RK4">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="trolley">
      <joint name="x" type="slide" axis="1 0 0" {attrs}/>
      <inertial pos="0 0 0" mass="{g(p.trolley_mass)}" diaginertia="1 1 1"/>
      {inner}
    </body>
  </worldbody>
  <actuator>{act}</actuator>
</mujoco>"""
