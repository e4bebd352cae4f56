r"""``CraneGym/Crane1DFlexible-v0``: the 1D crane with a flexible rope, a hook and a sling.

Beyond the papers. A real crane's payload hangs from a hook block on a wire rope, often by
a sling: a double (really a multiple) pendulum. The rope is ``links`` rigid rods in series,
each a uniform rod of ``rope_mass / links``; at its end the hook, a point mass; below the
hook a massless rigid sling carries the point payload. The pivot-to-payload distance at
rest is the rigid crane's ``rope_length``, so a controller designed on the rigid pendulum
of :mod:`crane_gym.models.crane1d` sees the crane it was designed for when hook and rope are
light, and one it was not designed for when they are not. MuJoCo simulates the chain
(:func:`crane_gym.models.mjcf.flexible_xml`); the drives, task, reward and metrics are the
1D crane's. :class:`FlexiblePlant` is the plant, measured on MuJoCo's kinematics.

What the 1D crane's ``theta`` becomes: the angle of the *chord* from the pivot to the
payload, as a sensor measuring the payload's position would report it; ``theta'`` its
rate. The swing amplitude (reward and settling) is the angle ``A`` at which the swing
energy in the trolley's frame -- kinetic energy of all the hanging masses relative to the
trolley plus their potential energy above the hanging rest -- would be all potential for
the chain hanging straight: :math:`E = g S (1 - \cos A)`, :math:`S = \sum m_k d_k` the
first moment of the hanging masses about the pivot at rest. For a point payload on a
rigid rope this is :func:`crane_gym.models.crane1d.swing_amplitude` exactly; here it counts
the energy of every mode, so a swinging hook keeps the payload from counting as settled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from crane_gym.checks import as_integer, as_real, coerce_numbers
from crane_gym.models import mjcf
from crane_gym.models.crane1d import Crane1DPlant
from crane_gym.models.drives import Drive
from crane_gym.models.parameters import with_overrides
from crane_gym.render.gl import select_gl_backend

select_gl_backend()
import mujoco  # noqa: E402

#: Largest RK4 step as a fraction of the fastest swing mode's radian, ``h omega_max``
#: (RK4 is stable to 2.8). Against 0.05 the chord angle differs by under 1e-6 deg over
#: 20 s of random drive on the default rope; the first mode turns ~100 times slower.
MAX_MODE_STEP_PHASE = 0.5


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
        coerce_numbers(self)
        if not (as_integer(self.links) is not None and 1 <= self.links <= 20):
            raise ValueError(f"rope links must be an integer in [1, 20], got {self.links!r}")
        checks = (
            ("hook_mass_ratio", lambda v: v >= 0, ">= 0"),
            ("rope_mass_ratio", lambda v: v > 0, "> 0"),
            ("sling_fraction", lambda v: 0 < v < 1, "in (0, 1)"),
        )
        for name, ok, allowed in checks:
            value = getattr(self, name)
            if not (as_real(value) is not None and math.isfinite(value) and ok(value)):
                raise ValueError(f"rope {name} must be a finite number {allowed}, got {value!r}")


def make_rope(rope: dict[str, Any] | None) -> FlexibleRope:
    """A :class:`FlexibleRope` from a dict of field overrides, with a clear error for bad keys."""
    return with_overrides(FlexibleRope(), rope, "rope", "rope setting")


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


class FlexiblePlant(Crane1DPlant):
    """The 1D crane on a flexible rope with hook and sling (``CraneGym/Crane1DFlexible-v0``),
    simulated by MuJoCo only.

    The state is ``[x, x', q_1, q_1', ..., q_K, q_K']`` with ``q_k`` the relative joint
    angles (``K = links + 1``). The swing angle, amplitude and payload state are measured on
    a probe of the MuJoCo model (module docstring).
    """

    model_range = "swing amplitude below 90 deg, the payload below the pivot and the chord over half the rope"
    payload_body = "sling"
    # Its payload's velocity comes from its own MuJoCo model, built from the parameters.
    velocity_by_rope_length = False
    velocity_layout = "given"

    def __init__(self, params: Any, rope: FlexibleRope) -> None:
        super().__init__(params)
        self.rope = rope
        self.joints = rope.links + 1
        self.state_names = ("trolley_x", "trolley_x_dot") + tuple(
            name for k in range(1, self.joints + 1) for name in (f"joint_{k}", f"joint_{k}_dot")
        )
        # The force drive's model has no drive inertia: the swing and the hanging masses
        # are the same for every drive.
        self.model = mujoco.MjModel.from_xml_string(mjcf.flexible_xml(params, rope, "force", 1e-3))
        #: Linearized swing modes with the trolley held, ascending [rad/s].
        self.mode_frequencies = swing_modes(self.model)
        self._probe = mujoco.MjData(self.model)
        self._site = self.model.site("payload").id
        self._hook = self.model.body("hook").id
        self._links = [self.model.body(f"link_{k}").id for k in range(1, rope.links + 1)]
        self._jac = np.zeros((3, self.model.nv))
        self._mv = np.zeros(self.model.nv)
        masses = self.model.body_mass
        mujoco.mj_kinematics(self.model, self._probe)
        self._rest_potential = float(params.gravity * masses @ self._probe.xipos[:, 2])
        #: First moment of the hanging masses about the pivot at rest [kg m].
        self.hanging_moment = float(-(masses @ self._probe.xipos[:, 2]))
        self.hanging_mass = float(masses[1:].sum())
        self._cache: tuple[bytes, NDArray] | None = None

    def __repr__(self) -> str:
        return f"FlexiblePlant({self.params!r}, {self.rope!r})"

    def with_params(self, params: Any) -> FlexiblePlant:
        # Its MuJoCo model (what it measures the payload with) is built from the parameters.
        return FlexiblePlant(params, self.rope)

    def derivative(self, state: NDArray, accel: NDArray, external_force: NDArray | None = None) -> NDArray:
        raise NotImplementedError("the flexible rope is simulated by MuJoCo only")

    def derivative_forced(self, state, command, drives, external_force=None) -> NDArray:
        raise NotImplementedError("the flexible rope is simulated by MuJoCo only")

    def default_substeps(self, dt: float) -> int:
        """Enough MuJoCo RK4 steps that the fastest swing mode turns at most
        ``MAX_MODE_STEP_PHASE`` rad per step."""
        substeps = max(1, math.ceil(dt * self.mode_frequencies[-1] / MAX_MODE_STEP_PHASE - 1e-9))
        if substeps > 1000:
            raise ValueError(
                f"the rope's fastest swing mode ({self.mode_frequencies[-1]:.4g} rad/s) needs {substeps} "
                f"steps per dt={dt} s, over 1000: use fewer links, a heavier rope or a shorter dt"
            )
        return substeps

    def start_rows(self, tasks: dict[str, NDArray]) -> tuple[NDArray, NDArray]:
        # The chain hangs straight at the initial angle, turning as one rigid rope.
        state = np.zeros((len(tasks["distance"]), len(self.state_names)))
        state[:, 2], state[:, 3] = tasks["initial_swing"], tasks["initial_swing_rate"]
        return state, np.asarray(tasks["distance"], dtype=float)[:, None].copy()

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
    def chord(meas: NDArray) -> tuple[NDArray, NDArray]:
        """The chord's angle from the vertical and its rate, from :meth:`measure`'s rows."""
        rx, rz, wx, wz = meas[:, 0], meas[:, 1], meas[:, 2], meas[:, 3]
        return np.arctan2(-rx, -rz), (rz * wx - rx * wz) / (rx**2 + rz**2)

    def swing_angle(self, state: NDArray) -> NDArray:
        return np.abs(self.chord(self.measure(state))[0])

    def payload_velocity(self, state: NDArray, rope_length: NDArray | None = None) -> NDArray:
        meas = self.measure(state)
        return np.column_stack((state[:, 1] + meas[:, 2], np.zeros(state.shape[0]), meas[:, 3]))

    def swing_amplitude(self, state: NDArray) -> NDArray:
        energy = np.maximum(self.measure(state)[:, 4], 0.0)
        half = energy / (2.0 * self.params.gravity * self.hanging_moment)
        return 2.0 * np.arcsin(np.sqrt(np.minimum(half, 1.0)))

    def out_of_model(
        self, state: NDArray, dt: float, speed_bound: float = math.inf, amplitude: NDArray | None = None
    ) -> NDArray:
        meas = self.measure(state)
        chord = np.hypot(meas[:, 0], meas[:, 1])
        out = super().out_of_model(state, dt, amplitude=amplitude)
        out |= (meas[:, 1] >= 0.0) | (chord < 0.5 * self.params.rope_length)
        # A force-driven trolley faster than the (generous) speed bound is outside the model.
        return out | (np.abs(state[:, 1]) > speed_bound)

    def period_swing_change(self, drives: tuple[Drive, ...], dt: float) -> float:
        # The force drive's acceleration as the rigid crane's (all the hanging mass at the
        # hook), not the deliberately generous speed bound below.
        if drives[0].kind != "force":
            return super().period_swing_change(drives, dt)
        p = self.params
        accel = (p.max_force + self.hanging_mass * 3.0 * p.gravity) / p.trolley_mass
        return accel * dt / math.sqrt(p.gravity * self.shortest_swing_length())

    def speed_bound(self, drives: tuple[Drive, ...], time_limit: float) -> float:
        p = self.params
        if drives[0].kind != "force":
            return p.max_speed
        # A deliberately generous bound (twice the rigid crane's, with all the hanging
        # mass); a faster trolley is declared outside the model.
        accel = (p.max_force + 2.0 * self.hanging_mass * 3.0 * p.gravity) / p.trolley_mass
        return accel * time_limit

    def observation_bounds(self, drives: tuple[Drive, ...], task: Any, dt: float) -> NDArray:
        p = self.params
        speed = self.speed_bound(drives, task.time_limit)
        v = speed * (1.0 + 1e-6)
        # Inside the model the payload's relative speed is below sqrt(2 g S / m) (its kinetic
        # energy is below the swing energy g S) and the chord is over l / 2.
        rate = 2.0 * math.sqrt(2.0 * p.gravity * self.hanging_moment / p.payload_mass) / p.rope_length
        return np.array([self.travel_bound(task, speed), v, np.pi / 2, rate, p.rope_length])

    def observe(self, state: NDArray, error: NDArray, time_left: NDArray) -> NDArray:
        theta, theta_dot = self.chord(self.measure(state))
        return np.column_stack((error[:, 0], state[:, 1], theta, theta_dot, self.rope_length(state)))

    def state_dict(self, state: NDArray, target: NDArray) -> dict[str, float]:
        """The 1D crane's keys (``theta`` the chord angle) plus the joint angles, the hook
        (``hook_x/z``, ``hook_x_dot/z_dot``) and the rope's inner joints
        (``rope_node_<k>_x/z``, ``k = 1 .. links - 1``)."""
        s = state
        meas = self.measure(s[None, :])
        theta, theta_dot = self.chord(meas)
        rx, rz, wx, wz, _ = meas[0]
        out = {
            "target_x": float(target[0]),
            "trolley_x": float(s[0]),
            "trolley_x_dot": float(s[1]),
            "rope_length": float(self.params.rope_length),
            "rope_length_dot": 0.0,
            "payload_x": float(s[0] + rx),
            "payload_z": float(rz),
            "payload_x_dot": float(s[1] + wx),
            "payload_z_dot": float(wz),
            "theta": float(theta[0]),
            "theta_dot": float(theta_dot[0]),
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

    def mjcf(self, drives: tuple[Drive, ...], timestep: float) -> str:
        return mjcf.flexible_xml(self.params, self.rope, drives[0].name, timestep)

    def to_mujoco(self, state: NDArray, data: Any, sim: Any = None) -> None:
        data.qpos[:] = state[0::2]
        data.qvel[:] = state[1::2]

    def from_mujoco(self, data: Any, sim: Any = None) -> NDArray:
        out = np.empty(2 * self.model.nv)
        out[0::2], out[1::2] = data.qpos, data.qvel
        return out
