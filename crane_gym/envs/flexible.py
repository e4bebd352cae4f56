r"""``CraneGym/Crane1DFlexible-v0``: the planar crane with a flexible rope, a hook and a sling.

Beyond the papers. A real crane's payload hangs from a hook block on a wire rope, often by
a sling: a double (really a multiple) pendulum. The rope is ``links`` rigid rods in series,
each a uniform rod of ``rope_mass / links``; at its end the hook, a point mass; below the
hook a massless rigid sling carries the point payload. The pivot-to-payload distance at
rest is the rigid crane's ``rope_length``, so a controller designed on the rigid pendulum
of :mod:`crane_gym.models.planar` sees the crane it was designed for when hook and rope are
light, and one it was not designed for when they are not. MuJoCo simulates the chain
(:func:`flexible_xml`); the drives, task, reward and metrics are the 1D crane's.

What the 1D crane's ``theta`` becomes: the angle of the *chord* from the pivot to the
payload, as a sensor measuring the payload's position would report it; ``theta'`` its
rate. The swing amplitude (reward and settling) is the angle ``A`` at which the swing
energy in the trolley's frame -- kinetic energy of all the hanging masses relative to the
trolley plus their potential energy above the hanging rest -- would be all potential for
the chain hanging straight: :math:`E = g S (1 - \cos A)`, :math:`S = \sum m_k d_k` the
first moment of the hanging masses about the pivot at rest. For a point payload on a
rigid rope this is :func:`crane_gym.models.planar.swing_amplitude` exactly; here it counts
the energy of every mode, so a swinging hook keeps the payload from counting as settled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from crane_gym.envs.mujoco_core import MujocoBackend, drive_xml
from crane_gym.envs.planar_core import PlanarTransferCore
from crane_gym.envs.shell import TransferEnv, TransferVectorEnv
from crane_gym.models.parameters import PRESET_ACTUATORS, make_params
from crane_gym.render.gl import select_gl_backend

select_gl_backend()
import mujoco  # noqa: E402

#: Largest RK4 step as a fraction of the fastest swing mode's radian, ``h omega_max``
#: (RK4 is stable to 2.8). Against 0.05 the chord angle differs by under 1e-6 deg over
#: 20 s of random drive on the default rope; the first mode turns ~100 times slower.
MAX_MODE_STEP_PHASE = 0.5
POINT_INERTIA = 1e-12


@dataclass(frozen=True)
class FlexibleRope:
    """The hanging gear below the trolley.

    Attributes
    ----------
    links : int
        Rigid rods the rope is made of (1 to 20).
    hook_mass_ratio : float
        Hook mass over payload mass (>= 0).
    rope_mass_ratio : float
        Mass of the whole rope over payload mass (> 0).
    sling_fraction : float
        Sling length (hook to payload) as a fraction of ``rope_length``, in (0, 1).
    """

    links: int = 4
    hook_mass_ratio: float = 0.1
    rope_mass_ratio: float = 0.02
    sling_fraction: float = 0.2

    def __post_init__(self) -> None:
        if not (isinstance(self.links, (int, np.integer)) and 1 <= self.links <= 20):
            raise ValueError(f"rope links must be an integer in [1, 20], got {self.links!r}")
        checks = (
            ("hook_mass_ratio", lambda v: v >= 0, ">= 0"),
            ("rope_mass_ratio", lambda v: v > 0, "> 0"),
            ("sling_fraction", lambda v: 0 < v < 1, "in (0, 1)"),
        )
        for name, ok, allowed in checks:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and ok(value)):
                raise ValueError(f"rope {name} must be a finite number {allowed}, got {value!r}")


def make_rope(rope: dict[str, Any] | None) -> FlexibleRope:
    """A :class:`FlexibleRope` from a dict of field overrides, with a clear error for bad keys."""
    if rope is None:
        return FlexibleRope()
    if not isinstance(rope, dict):
        raise TypeError(f"rope must be a dict of FlexibleRope fields, got {type(rope).__name__}")
    unknown = set(rope) - {f.name for f in fields(FlexibleRope)}
    if unknown:
        allowed = ", ".join(f.name for f in fields(FlexibleRope))
        raise ValueError(f"unknown rope setting(s) {sorted(unknown)}; allowed: {allowed}")
    return FlexibleRope(**rope)


def flexible_xml(params: Any, rope: FlexibleRope, drive: str, timestep: float) -> str:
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
    attrs, act = drive_xml("x", drive, p.trolley_mass + hanging, p.servo_time_constant)
    friction = f' damping="{p.trolley_friction:.17g}"' if drive == "force" else ""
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
      <joint name="x" type="slide" axis="1 0 0" {attrs}{friction}/>
      <inertial pos="0 0 0" mass="{g(p.trolley_mass)}" diaginertia="1 1 1"/>
      {inner}
    </body>
  </worldbody>
  <actuator>{act}</actuator>
</mujoco>"""


def swing_modes(model: Any) -> NDArray[np.float64]:
    """Angular frequencies [rad/s] of the linearized swing about the hanging rest with the
    trolley held, ascending: the generalized eigenproblem ``K v = omega^2 M v`` with MuJoCo's
    mass matrix ``M`` and the gravity stiffness ``K`` (central differences of MuJoCo's
    gravity forces) on the swing joints."""
    d = mujoco.MjData(model)
    nv = model.nv
    mujoco.mj_forward(model, d)
    full = np.zeros((nv, nv))
    mujoco.mj_fullM(model, d, full)
    stiffness = np.zeros((nv, nv))
    eps = 1e-6
    for j in range(nv):
        bias = []
        for sign in (1.0, -1.0):
            d.qpos[:] = 0.0
            d.qpos[j] = sign * eps
            mujoco.mj_forward(model, d)
            bias.append(d.qfrc_bias.copy())
        stiffness[:, j] = (bias[0] - bias[1]) / (2 * eps)
    swing = slice(1, nv)  # dof 0 is the trolley
    k = 0.5 * (stiffness[swing, swing] + stiffness[swing, swing].T)
    w2 = scipy.linalg.eigh(k, full[swing, swing], eigvals_only=True)
    return np.sqrt(np.maximum(w2, 0.0))


class FlexibleTransferCore(MujocoBackend, PlanarTransferCore):
    """``n`` flexible-rope cranes doing rest-to-rest transfers, simulated by MuJoCo.

    Arguments are :class:`~crane_gym.envs.planar_core.PlanarTransferCore`'s plus ``rope``
    (a dict of :class:`FlexibleRope` fields). ``substeps`` defaults to enough MuJoCo RK4
    steps that the fastest swing mode turns at most ``MAX_MODE_STEP_PHASE`` rad per step.
    The state is ``[x, x', q_1, q_1', ..., q_K, q_K']`` with ``q_k`` the relative joint
    angles (``K = links + 1``).
    """

    model_range = "swing amplitude below 90 deg, the payload below the pivot and the chord over half the rope"

    def __init__(
        self,
        n: int,
        preset: str = "paper000",
        params: dict[str, Any] | None = None,
        actuator: str | None = None,
        dt: float = 0.05,
        substeps: int | None = None,
        task: dict[str, Any] | None = None,
        rope: dict[str, Any] | None = None,
    ) -> None:
        self.rope = make_rope(rope)
        crane = make_params(preset, params)
        drive = PRESET_ACTUATORS[preset] if actuator is None else actuator
        self.joints = self.rope.links + 1
        self.state_names = ("trolley_x", "trolley_x_dot") + tuple(
            name for k in range(1, self.joints + 1) for name in (f"joint_{k}", f"joint_{k}_dot")
        )
        if substeps is None and isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0:
            probe = mujoco.MjModel.from_xml_string(flexible_xml(crane, self.rope, "force", 1e-3))
            self.mode_frequencies = swing_modes(probe)
            substeps = max(1, math.ceil(dt * self.mode_frequencies[-1] / MAX_MODE_STEP_PHASE - 1e-9))
            if substeps > 1000:
                raise ValueError(
                    f"the rope's fastest swing mode ({self.mode_frequencies[-1]:.4g} rad/s) needs {substeps} "
                    f"steps per dt={dt} s, over 1000: use fewer links, a heavier rope or a shorter dt"
                )
        super().__init__(n, preset=preset, params=params, actuator=drive, dt=dt, substeps=substeps, task=task)
        self._setup_mujoco()
        if not hasattr(self, "mode_frequencies"):
            self.mode_frequencies = swing_modes(self.model)
        self._probe = mujoco.MjData(self.model)
        self._site = self.model.site("payload").id
        self._hook = self.model.body("hook").id
        self._links = [self.model.body(f"link_{k}").id for k in range(1, self.rope.links + 1)]
        self._jac = np.zeros((3, self.model.nv))
        self._mv = np.zeros(self.model.nv)
        masses = self.model.body_mass
        mujoco.mj_kinematics(self.model, self._probe)
        self._rest_potential = float(self.params.gravity * masses @ self._probe.xipos[:, 2])
        #: First moment of the hanging masses about the pivot at rest [kg m].
        self.hanging_moment = float(-(masses @ self._probe.xipos[:, 2]))
        self.hanging_mass = float(masses[1:].sum())
        self._cache: tuple[bytes, NDArray] | None = None

    def _xml(self, timestep: float) -> str:
        return flexible_xml(self.params, self.rope, self.actuator.name, timestep)

    def _write(self, state: NDArray, data: Any) -> None:
        data.qpos[:] = state[0::2]
        data.qvel[:] = state[1::2]

    def _read(self, data: Any) -> NDArray:
        out = np.empty(2 * self.model.nv)
        out[0::2], out[1::2] = data.qpos, data.qvel
        return out

    def _start(self, i: int, task: dict[str, Any]) -> None:
        # The chain hangs straight at the initial angle, turning as one rigid rope.
        self.state[i] = 0.0
        self.state[i, 2], self.state[i, 3] = task["initial_swing"], task["initial_swing_rate"]
        self.target[i] = task["distance"]

    def _probe_at(self, state: NDArray) -> Any:
        """The probe data posed at one state row, velocities relative to the trolley."""
        d = self._probe
        d.qpos[:] = state[0::2]
        d.qvel[:] = state[1::2]
        d.qvel[0] = 0.0
        mujoco.mj_fwdPosition(self.model, d)
        return d

    def measure(self, states: NDArray) -> NDArray[np.float64]:
        """Per state row: the payload's position and velocity relative to the pivot
        ``(r_x, r_z, w_x, w_z)`` [m, m/s] and the swing energy in the trolley's frame [J],
        shape (n, 5); all from MuJoCo's kinematics and mass matrix."""
        key = states.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        out = np.empty((states.shape[0], 5))
        m, g = self.model, self.params.gravity
        for i, s in enumerate(states):
            d = self._probe_at(s)
            mujoco.mj_jacSite(m, d, self._jac, None, self._site)
            mujoco.mj_mulM(m, d, self._mv, d.qvel)
            r = d.site_xpos[self._site] - d.xpos[1]
            w = self._jac @ d.qvel
            energy = (
                0.5 * float(d.qvel @ self._mv) + g * float(m.body_mass @ d.xipos[:, 2]) - self._rest_potential
            )
            out[i] = (r[0], r[2], w[0], w[2], energy)
        self._cache = (key, out)
        return out

    @staticmethod
    def _chord(meas: NDArray) -> tuple[NDArray, NDArray]:
        rx, rz, wx, wz = meas[:, 0], meas[:, 1], meas[:, 2], meas[:, 3]
        return np.arctan2(-rx, -rz), (rz * wx - rx * wz) / (rx**2 + rz**2)

    def swing_angle(self) -> NDArray:
        return np.abs(self._chord(self.measure(self.state))[0])

    def _amplitude_of(self, state: NDArray) -> NDArray:
        energy = np.maximum(self.measure(state)[:, 4], 0.0)
        half = energy / (2.0 * self.params.gravity * self.hanging_moment)
        return 2.0 * np.arcsin(np.sqrt(np.minimum(half, 1.0)))

    def _out_of_model(self, state: NDArray) -> NDArray:
        meas = self.measure(state)
        chord = np.hypot(meas[:, 0], meas[:, 1])
        out = super()._out_of_model(state) | (meas[:, 1] >= 0.0) | (chord < 0.5 * self.params.rope_length)
        if self.actuator.name == "force":
            out |= np.abs(state[:, 1]) > self.speed_bound()
        return out

    def speed_bound(self) -> float:
        p = self.params
        if self.actuator.name != "force":
            return p.max_speed
        # A deliberately generous bound (twice the rigid crane's, with all the hanging
        # mass); a faster trolley is declared outside the model.
        accel = (p.max_force + 2.0 * self.hanging_mass * 3.0 * p.gravity) / p.trolley_mass
        return accel * self.task.time_limit

    def observation_bounds(self) -> NDArray:
        p = self.params
        v = self.speed_bound() * (1.0 + 1e-6)
        # Inside the model the payload's relative speed is below sqrt(2 g S / m) (its kinetic
        # energy is below the swing energy g S) and the chord is over l / 2.
        rate = 2.0 * math.sqrt(2.0 * p.gravity * self.hanging_moment / p.payload_mass) / p.rope_length
        return np.array([self.travel_bound(), v, np.pi / 2, rate, p.rope_length])

    def observe(self) -> NDArray[np.float32]:
        """Observations, shape (n, 5), the 1D crane's layout with the chord angle as ``theta``."""
        theta, theta_dot = self._chord(self.measure(self.state))
        s = self.state
        obs = np.column_stack((s[:, 0] - self.target[:, 0], s[:, 1], theta, theta_dot, self.rope_length()))
        return obs.astype(np.float32)

    def state_dict(self, i: int) -> dict[str, float]:
        """Physical state of crane ``i`` by name, SI units, ``z`` up from the pivot: the 1D
        crane's keys (``theta`` the chord angle) plus the joint angles, the hook
        (``hook_x/z``, ``hook_x_dot/z_dot``) and the rope's inner joints
        (``rope_node_<k>_x/z``, ``k = 1 .. links - 1``)."""
        s = self.state[i]
        meas = self.measure(self.state)
        theta, theta_dot = self._chord(meas)
        rx, rz, wx, wz, _ = meas[i]
        out = {
            "time": float(self.steps[i] * self.dt),
            "target_x": float(self.target[i, 0]),
            "trolley_x": float(s[0]),
            "trolley_x_dot": float(s[1]),
            "rope_length": float(self.params.rope_length),
            "rope_length_dot": 0.0,
            "payload_x": float(s[0] + rx),
            "payload_z": float(rz),
            "payload_x_dot": float(s[1] + wx),
            "payload_z_dot": float(wz),
            "theta": float(theta[i]),
            "theta_dot": float(theta_dot[i]),
        }
        out.update({name: float(v) for name, v in zip(self.state_names[2:], s[2:])})
        d = self._probe_at(s)
        mujoco.mj_jacBody(self.model, d, self._jac, None, self._hook)
        hook_v = self._jac @ d.qvel
        hook = d.xpos[self._hook] - d.xpos[1]
        out.update(
            {
                "hook_x": float(s[0] + hook[0]),
                "hook_z": float(hook[2]),
                "hook_x_dot": float(s[1] + hook_v[0]),
                "hook_z_dot": float(hook_v[2]),
            }
        )
        for k, body in enumerate(self._links[1:], start=1):
            node = d.xpos[body] - d.xpos[1]
            out[f"rope_node_{k}_x"] = float(s[0] + node[0])
            out[f"rope_node_{k}_z"] = float(node[2])
        return out


def _check_backend(backend: str) -> None:
    if backend != "mujoco":
        raise ValueError(
            f"the flexible rope is simulated by MuJoCo only: backend must be 'mujoco', got {backend!r}"
        )


class Crane1DFlexibleEnv(TransferEnv):
    """
    ## Description

    The 1D crane's rest-to-rest transfer (``CraneGym/Crane1D-v0``) on a crane whose payload
    hangs from a flexible rope, a hook and a sling -- a multiple pendulum, simulated by
    MuJoCo (:mod:`crane_gym.envs.flexible`). The pivot-to-payload distance at rest is
    ``rope_length``; with a light hook and rope the first swing mode is the rigid
    pendulum's, ``2 pi sqrt(l / g)``, and a heavier hook adds a faster second mode.

    ## Action Space

    As ``CraneGym/Crane1D-v0``: ``Box(-1, 1, (1,), float32)``, ``"acceleration"``,
    ``"velocity"`` or ``"force"`` drive.

    ## Observation Space

    As ``CraneGym/Crane1D-v0``, ``Box(-high, high, (5,), float32)``:
    ``[x - x_t, x', theta, theta', l]`` with ``theta`` the angle of the chord from the pivot
    to the payload (positive when the payload hangs behind, towards ``-x``).

    ## Rewards

    The one reward of :mod:`crane_gym.reward`, the swing amplitude counting the energy of
    every swing mode (module docstring).

    ## Starting State

    As ``CraneGym/Crane1D-v0``; an initial swing turns the straight, hanging chain as one.

    ## Episode End

    As ``CraneGym/Crane1D-v0``. Leaving the model (swing amplitude of 90 deg or more, the
    payload at or above the pivot's height, or the chord shorter than half the rope: a
    real rope would be slack) raises :class:`crane_gym.errors.SimulationDivergedError`.

    ## Arguments

    ```python
    gym.make("CraneGym/Crane1DFlexible-v0", preset="paper000", params=None, actuator=None,
             dt=0.05, substeps=None, task=None,
             rope={"links": 4, "hook_mass_ratio": 0.1, "rope_mass_ratio": 0.02, "sling_fraction": 0.2})
    ```

    The ``Crane1D-v0`` arguments plus ``rope`` (:class:`FlexibleRope`): the rope's rods,
    hook and rope mass over payload mass, sling length over ``rope_length``. ``substeps``
    defaults to enough MuJoCo steps for the fastest swing mode. ``backend`` can only be
    ``"mujoco"``. The unwrapped env exposes ``mode_frequencies`` (the linearized swing
    modes with the trolley held [rad/s]) besides the 1D crane's attributes.

    ## Vectorized environment

    ``gym.make_vec("CraneGym/Crane1DFlexible-v0", num_envs=N, vectorization_mode="vector_entry_point")``.

    ## Version History

    * v0: initial version.
    """

    core_cls = FlexibleTransferCore

    def __init__(self, render_mode: str | None = None, backend: str = "mujoco", **kwargs: Any) -> None:
        _check_backend(backend)
        super().__init__(render_mode=render_mode, backend=backend, **kwargs)

    @property
    def mode_frequencies(self) -> NDArray[np.float64]:
        """Swing mode frequencies with the trolley held, ascending [rad/s]."""
        return self._core.mode_frequencies

    @property
    def rope(self) -> FlexibleRope:
        """The rope, hook and sling."""
        return self._core.rope


class Crane1DFlexibleVectorEnv(TransferVectorEnv):
    """``num_envs`` copies of :class:`Crane1DFlexibleEnv` simulated as one batch."""

    core_cls = FlexibleTransferCore

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, backend: str = "mujoco", **kwargs):
        _check_backend(backend)
        super().__init__(num_envs=num_envs, render_mode=render_mode, backend=backend, **kwargs)
