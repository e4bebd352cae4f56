"""A MuJoCo scene of a crane, built from its parameters and posed from its ``state_dict()``.

The scene is drawing only (the physics lives elsewhere): the runway and girder, the
trolley with its hoist drum, the rope, an optional hook, the payload and a marker of the
target. Moving parts are mocap bodies placed from the state by name, so every crane whose
``state_dict()`` holds the usual keys is drawn by the same code:

* ``trolley_x``, ``trolley_y`` (absent: 0) -- the rope's pivot [m];
* ``payload_x``, ``payload_y`` (absent: 0), ``payload_z`` -- ``z`` up from the pivot [m];
* ``target_x``, ``target_y`` (absent: 0), ``target_z`` (absent: the rest depth
  ``-rope_length``) -- where the payload should come to rest;
* optional ``hook_x/y/z`` and ``rope_node_<k>_x/y/z`` (``k = 1, 2, ...``), the joints of a
  flexible rope, drawn as a polyline pivot -> nodes -> hook -> payload.

The rope length may change from frame to frame (a hoisting crane): the rope is drawn as
connector capsules between the points, not as a geom of fixed length. In the world frame
the floor is at ``z = 0`` and the pivot at the rail height ``H``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.render.gl import backend_error, select_gl_backend

select_gl_backend()
import mujoco  # noqa: E402

PAYLOAD_RGBA = (0.95, 0.42, 0.05, 1.0)
TROLLEY_RGBA = (0.95, 0.8, 0.1, 1.0)
STEEL_RGBA = (0.35, 0.38, 0.45, 1.0)
ROPE_RGBA = np.array((0.1, 0.1, 0.1, 1.0), dtype=np.float32)
SLING_RGBA = np.array((0.3, 0.25, 0.2, 1.0), dtype=np.float32)
TARGET_RGBA = (0.1, 0.8, 0.3, 0.35)
#: Assumed payload density for its drawn size [kg/m^3] (concrete-like).
PAYLOAD_DENSITY = 2500.0


@dataclass(frozen=True)
class SceneSpec:
    """What the scene is built from.

    Attributes
    ----------
    rope_length : float
        Longest pivot-to-payload distance to leave room for [m]; sets the rail height.
    payload_mass : float
        Payload mass [kg]; sets the payload's drawn size.
    extent : float
        The rail (and, for two axes, the runway) is drawn out to ``+-extent`` [m]
        (:meth:`from_env`: the task's longest sampled distance plus one rope length).
    two_axis : bool
        The girder moves in ``y`` (2D crane) or stands still as the rail (1D crane).
    hook : bool
        Draw a hook block between rope and payload.
    """

    rope_length: float
    payload_mass: float
    extent: float
    two_axis: bool = False
    hook: bool = False

    def __post_init__(self) -> None:
        for name in ("rope_length", "payload_mass", "extent"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")

    @classmethod
    def from_env(cls, env: Any) -> SceneSpec:
        """The spec of a crane env (unwrapped or not) from its parameters, task and state keys."""
        env = env.unwrapped
        p = env.params
        state = env.state_dict()
        length = max(p.rope_length, state["rope_length"])
        if "target_rope_length" in state:  # a hoist: leave room for the longest rope
            length = max(length, float(p.max_rope_length))
        return cls(
            rope_length=float(length),
            payload_mass=float(p.payload_mass),
            extent=float(getattr(env.task, "distance_range", (0.0, env.task.max_distance))[1]) + length,
            two_axis="trolley_y" in state,
            hook="hook_x" in state,
        )

    @property
    def unit(self) -> float:
        """Size scale of the structure [m]."""
        return 0.1 * self.rope_length

    @property
    def payload_half(self) -> float:
        """Half the payload cube's edge [m]."""
        edge = (self.payload_mass / PAYLOAD_DENSITY) ** (1.0 / 3.0)
        return float(np.clip(0.5 * edge, 0.01, 0.1 * self.rope_length))

    @property
    def rail_height(self) -> float:
        """World height of the pivot [m]: room for the longest rope, the payload and a gap."""
        return self.rope_length + 2.0 * self.payload_half + 0.25 * self.rope_length


def _v(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def scene_xml(spec: SceneSpec) -> str:
    """MJCF of the scene; mocap bodies ``girder``, ``trolley``, ``payload``, ``target`` and
    (with ``spec.hook``) ``hook``."""
    u, h, e, s = spec.unit, spec.rail_height, spec.extent, spec.payload_half
    tiles = 2 * e / max(5 * u, 0.05)  # floor tiles of half a rope length
    beam = f"{_v(e, 0.25 * u, 0.2 * u)}"
    columns = []
    if spec.two_axis:
        # Runway rails along y at both ends of the girder, on columns at the corners.
        runway = []
        for x in (-e, e):
            runway.append(
                f'<geom type="box" pos="{_v(x, 0, h + 0.6 * u)}" size="{_v(0.25 * u, e, 0.2 * u)}" '
                f'material="steel"/>'
            )
            for y in (-e, e):
                columns.append(
                    f'<geom type="box" pos="{_v(x, y, 0.5 * (h + 0.4 * u))}" '
                    f'size="{_v(0.2 * u, 0.2 * u, 0.5 * (h + 0.4 * u))}" material="steel"/>'
                )
        structure = "\n    ".join(runway + columns)
        girder_z = h + 0.6 * u
    else:
        for x in (-e, e):
            columns.append(
                f'<geom type="box" pos="{_v(x, 0, 0.5 * h)}" size="{_v(0.2 * u, 0.2 * u, 0.5 * h)}" '
                f'material="steel"/>'
            )
        structure = "\n    ".join(columns)
        girder_z = h + 0.6 * u
    hook = (
        f"""<body name="hook" mocap="true">
      <geom type="cylinder" size="{_v(0.45 * u, 0.25 * u)}" quat="0.7071 0.7071 0 0" rgba="0.25 0.25 0.3 1"/>
    </body>"""
        if spec.hook
        else ""
    )
    return f"""<mujoco model="crane_scene">
  <visual>
    <global offwidth="1920" offheight="1080"/>
    <quality shadowsize="2048"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.85 0.95" rgb2="0.95 0.97 1"
             width="64" height="64"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.9 0.9 0.88" rgb2="0.8 0.8 0.78"
             width="64" height="64"/>
    <material name="floor" texture="grid" texrepeat="{_v(tiles, tiles)}"/>
    <material name="steel" rgba="{_v(*STEEL_RGBA)}" specular="0.3"/>
  </asset>
  <worldbody>
    <light pos="{_v(0, -e, 3 * h)}" dir="0 0.3 -1" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <geom name="floor" type="plane" size="{_v(3 * e, 3 * e, 0.1)}" material="floor"/>
    {structure}
    <body name="girder" mocap="true" pos="{_v(0, 0, girder_z)}">
      <geom name="girder" type="box" size="{beam}" material="steel"/>
    </body>
    <body name="trolley" mocap="true" pos="{_v(0, 0, h)}">
      <geom name="trolley" type="box" pos="{_v(0, 0, 1.25 * u)}" size="{_v(0.8 * u, 0.6 * u, 0.35 * u)}"
            rgba="{_v(*TROLLEY_RGBA)}"/>
      <geom name="hoist" type="cylinder" pos="{_v(0, 0, 0.55 * u)}" size="{_v(0.3 * u, 0.45 * u)}"
            quat="0.7071 0.7071 0 0" material="steel"/>
    </body>
    {hook}
    <body name="payload" mocap="true" pos="{_v(0, 0, h - spec.rope_length)}">
      <geom name="payload" type="box" size="{_v(s, s, s)}" rgba="{_v(*PAYLOAD_RGBA)}"/>
    </body>
    <body name="target" mocap="true" pos="{_v(0, 0, h - spec.rope_length)}">
      <geom name="target" type="box" size="{_v(1.05 * s, 1.05 * s, 1.05 * s)}" rgba="{_v(*TARGET_RGBA)}"
            contype="0" conaffinity="0"/>
    </body>
    <body name="target_mark" mocap="true" pos="0 0 0.002">
      <geom type="cylinder" size="{_v(1.6 * s, 0.001)}" rgba="0.1 0.7 0.3 1" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
"""


def _point(state: Mapping[str, float], prefix: str) -> NDArray[np.float64]:
    return np.array(
        [state.get(f"{prefix}_x", 0.0), state.get(f"{prefix}_y", 0.0), state.get(f"{prefix}_z", 0.0)]
    )


def rope_points(state: Mapping[str, float]) -> tuple[list[NDArray[np.float64]], NDArray[np.float64] | None]:
    """The rope's polyline from the pivot (pivot frame, ``z`` up) and the hook's position
    (``None`` without a hook); the sling runs from the hook to the payload."""
    pivot = np.array([state["trolley_x"], state.get("trolley_y", 0.0), 0.0])
    points = [pivot]
    k = 1
    while f"rope_node_{k}_x" in state:
        points.append(_point(state, f"rope_node_{k}"))
        k += 1
    if "hook_x" in state:
        hook = _point(state, "hook")
        points.append(hook)
        return points, hook
    points.append(_point(state, "payload"))
    return points, None


class CraneScene:
    """The scene's model and data, posed from a state dict."""

    def __init__(self, spec: SceneSpec) -> None:
        self.spec = spec
        self.model = mujoco.MjModel.from_xml_string(scene_xml(spec))
        self.data = mujoco.MjData(self.model)
        self._mocap = {
            name: int(self.model.body(name).mocapid[0])
            for name in ("girder", "trolley", "payload", "target", "target_mark")
            + (("hook",) if spec.hook else ())
        }

    def _world(self, p: NDArray[np.float64]) -> NDArray[np.float64]:
        return p + np.array([0.0, 0.0, self.spec.rail_height])

    def pose(self, state: Mapping[str, float]) -> None:
        """Place the moving bodies for ``state`` (see the module docstring for the keys)."""
        h = self.spec.rail_height
        pos = self.data.mocap_pos
        x, y = state["trolley_x"], state.get("trolley_y", 0.0)
        pos[self._mocap["girder"]] = (0.0, y, h + 0.6 * self.spec.unit)
        pos[self._mocap["trolley"]] = (x, y, h)
        pos[self._mocap["payload"]] = self._world(_point(state, "payload"))
        target = np.array(
            [state["target_x"], state.get("target_y", 0.0), state.get("target_z", -state["rope_length"])]
        )
        pos[self._mocap["target"]] = self._world(target)
        pos[self._mocap["target_mark"]] = (target[0], target[1], 0.002)
        if self.spec.hook:
            pos[self._mocap["hook"]] = self._world(_point(state, "hook"))
        mujoco.mj_kinematics(self.model, self.data)

    def add_rope(self, scene: mujoco.MjvScene, state: Mapping[str, float]) -> None:
        """Append the rope (and sling) as capsules to an updated ``scene``."""
        points, hook = rope_points(state)
        segments = [(a, b, ROPE_RGBA, 0.06) for a, b in zip(points[:-1], points[1:])]
        if hook is not None:
            segments.append((hook, _point(state, "payload"), SLING_RGBA, 0.04))
        for a, b, rgba, width in segments:
            if scene.ngeom >= scene.maxgeom:
                raise RuntimeError(f"scene holds at most {scene.maxgeom} geoms")
            geom = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(
                geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).ravel(), rgba
            )
            mujoco.mjv_connector(
                geom, mujoco.mjtGeom.mjGEOM_CAPSULE, width * self.spec.unit, self._world(a), self._world(b)
            )
            scene.ngeom += 1

    def camera(self, state: Mapping[str, float]) -> mujoco.MjvCamera:
        """A fixed camera framing the start (the origin), the target and the rope's height:
        from the side for a 1D crane, from above at an angle for a 2D one."""
        tx, ty = state["target_x"], state.get("target_y", 0.0)
        margin = 0.6 * self.spec.rope_length + 4.0 * self.spec.payload_half
        lo = np.array([min(0.0, tx), min(0.0, ty)]) - margin
        hi = np.array([max(0.0, tx), max(0.0, ty)]) + margin
        h = self.spec.rail_height + 2.0 * self.spec.unit
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        if self.spec.two_axis:
            cam.lookat[:] = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.45 * h)
            size = max(float(np.max(hi - lo)), h)
            cam.azimuth, cam.elevation = 120.0, -25.0
            cam.distance = 0.8 * size / math.tan(math.radians(22.5))
        else:
            cam.lookat[:] = (0.5 * (lo[0] + hi[0]), 0.0, 0.5 * h)
            size = max(float(hi[0] - lo[0]) * 0.62, h)  # the frame is wider than high
            cam.azimuth, cam.elevation = 90.0, -8.0
            cam.distance = 0.62 * size / math.tan(math.radians(22.5))
        return cam


class CraneRenderer:
    """Off-screen RGB frames of a crane.

    Parameters
    ----------
    spec : SceneSpec
        The scene to build.
    width, height : int
        Frame size [pixels], at most 1920 x 1080.

    Raises
    ------
    RenderBackendError
        When no OpenGL context can be created (the message says which ``MUJOCO_GL`` to try).
    """

    def __init__(self, spec: SceneSpec, width: int = 640, height: int = 400) -> None:
        for name, value, top in (("width", width, 1920), ("height", height, 1080)):
            if not (isinstance(value, (int, np.integer)) and 16 <= value <= top):
                raise ValueError(f"{name} must be an integer in [16, {top}] pixels, got {value!r}")
        self.scene = CraneScene(spec)
        try:
            self._renderer = mujoco.Renderer(self.scene.model, int(height), int(width), max_geom=200)
        except Exception as exc:  # MuJoCo raises several types for a missing GL backend.
            raise backend_error(exc) from exc

    def render(self, state: Mapping[str, float]) -> NDArray[np.uint8]:
        """The frame for ``state``, shape (height, width, 3), uint8."""
        self.scene.pose(state)
        self._renderer.update_scene(self.scene.data, camera=self.scene.camera(state))
        self.scene.add_rope(self._renderer.scene, state)
        return self._renderer.render().copy()

    def close(self) -> None:
        """Free the GL context."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
