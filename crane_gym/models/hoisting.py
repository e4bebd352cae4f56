r"""The 1D crane with a hoist: trolley motion plus a rope length that changes in time.

The swing obeys the 1D crane's equation with a moving, hoisting pivot
(:func:`crane_gym.models.crane1d.swing_acceleration`, paper 000, eq. 1),

.. math:: l \ddot\theta + 2 \dot l \dot\theta + g \sin\theta = \ddot x \cos\theta
          - l \beta(l) \dot\theta , \qquad \beta(l) = c / (m l^2) ,

where the Coriolis term :math:`2 \dot l \dot\theta` is what hoisting brings: reeling in
(:math:`\dot l < 0`) pumps the swing up, paying out damps it. Trolley and hoist are stiff
drives: their accelerations are the inputs. The rope tension that holds the payload on
the rope,

.. math:: T = m (g \cos\theta + \ddot x \sin\theta + l \dot\theta^2 - \ddot l) ,

is, without pivot damping, the only force besides gravity on the payload, so the
payload's energy changes by the tension's work,
:math:`\dot E = T (\dot x \sin\theta - \dot l)` (the payload's velocity along the rope
towards the pivot); ``tests/test_hoist_crane.py`` checks it.

State vector ``[x, x_dot, theta, theta_dot, l, l_dot]`` with a leading batch axis, the sign
conventions those of :mod:`crane_gym.models.crane1d`.

The two-axis variant (trolley and girder together) is the spherical pendulum of
:mod:`crane_gym.models.crane2d`, whose equations already carry the hoisting terms, with
``[l, l_dot]`` appended to its state (the ``hoist2d_*`` functions below).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.models import crane1d, crane2d, mjcf
from crane_gym.models.drives import Drive, hoist_drive, trolley_drive
from crane_gym.models.forced import PointPayloadForces
from crane_gym.models.parameters import CraneParams
from crane_gym.models.plant import Plant, substeps_for

X, X_DOT, THETA, THETA_DOT, L, L_DOT = range(6)
STATE_NAMES = ("trolley_x", "trolley_x_dot", "theta", "theta_dot", "rope_length", "rope_length_dot")


def damping_rate(length: ArrayLike, params: CraneParams) -> NDArray:
    """Pivot damping rate ``c / (m l^2)`` at rope length ``length`` [1/s]."""
    return params.pivot_damping / (params.payload_mass * np.asarray(length, dtype=float) ** 2)


def state_derivative(
    state: ArrayLike, trolley_accel: ArrayLike, hoist_accel: ArrayLike, params: CraneParams
) -> NDArray[np.float64]:
    """Time derivative of ``[x, x', theta, theta', l, l']`` for given trolley and hoist
    accelerations."""
    s = np.asarray(state, dtype=float)
    l, ld = s[..., L], s[..., L_DOT]
    out = np.empty(s.shape)
    out[..., X] = s[..., X_DOT]
    out[..., X_DOT] = trolley_accel
    out[..., THETA] = s[..., THETA_DOT]
    out[..., THETA_DOT] = crane1d.swing_acceleration(
        s[..., THETA], s[..., THETA_DOT], trolley_accel, l, ld, params.gravity, damping_rate(l, params)
    )
    out[..., L] = ld
    out[..., L_DOT] = hoist_accel
    return out


def rope_tension(
    state: ArrayLike, trolley_accel: ArrayLike, hoist_accel: ArrayLike, params: CraneParams
) -> NDArray[np.float64]:
    """Rope tension ``T = m (g cos(theta) + x'' sin(theta) + l theta'^2 - l'')`` [N]."""
    s = np.asarray(state, dtype=float)
    th, thd, l = s[..., THETA], s[..., THETA_DOT], s[..., L]
    return params.payload_mass * (
        params.gravity * np.cos(th) + np.asarray(trolley_accel) * np.sin(th) + l * thd**2 - hoist_accel
    )


def payload_kinematics(state: ArrayLike) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Payload ``(x, z, x_dot, z_dot)`` [m, m/s], ``z`` up from the pivot."""
    s = np.asarray(state, dtype=float)
    crane1d_state = s[..., :4]
    x, z = crane1d.payload_position(crane1d_state, s[..., L])
    vx, vz = crane1d.payload_velocity(crane1d_state, s[..., L], s[..., L_DOT])
    return x, z, vx, vz


def payload_energy(state: ArrayLike, params: CraneParams) -> NDArray[np.float64]:
    """Kinetic plus potential energy of the payload [J], ``z = 0`` at the pivot."""
    _, z, vx, vz = payload_kinematics(state)
    m = params.payload_mass
    return 0.5 * m * (vx**2 + vz**2) + m * params.gravity * z


def swing_amplitude(state: ArrayLike, params: CraneParams) -> NDArray[np.float64]:
    """Swing amplitude at the present rope length [rad]
    (:func:`crane_gym.models.crane1d.swing_amplitude`)."""
    s = np.asarray(state, dtype=float)
    return crane1d.swing_amplitude(s[..., THETA], s[..., THETA_DOT], s[..., L], params.gravity)


# -- Two axes: trolley and girder together, with the hoist ------------------------------------
#: State of the two-axis hoisting crane: :data:`crane_gym.models.crane2d.STATE_NAMES`, then
#: rope length and its rate.
HOIST2D_STATE_NAMES = (*crane2d.STATE_NAMES, "rope_length", "rope_length_dot")
HOIST2D_L, HOIST2D_L_DOT = 8, 9


def hoist2d_state_derivative(
    state: ArrayLike,
    accel_x: ArrayLike,
    accel_y: ArrayLike,
    hoist_accel: ArrayLike,
    params: CraneParams,
) -> NDArray[np.float64]:
    """Time derivative of the two-axis hoisting crane's state: the spherical pendulum of
    :func:`crane_gym.models.crane2d.swing_accelerations` (which carries the ``2 l'`` terms)
    on a hoisting rope."""
    s = np.asarray(state, dtype=float)
    l, ld = s[..., HOIST2D_L], s[..., HOIST2D_L_DOT]
    add, bdd = crane2d.swing_accelerations(
        s[..., crane2d.ALPHA],
        s[..., crane2d.ALPHA_DOT],
        s[..., crane2d.BETA],
        s[..., crane2d.BETA_DOT],
        accel_x,
        accel_y,
        l,
        ld,
        params.gravity,
        damping_rate(l, params),
    )
    out = np.empty(s.shape)
    out[..., crane2d.X] = s[..., crane2d.X_DOT]
    out[..., crane2d.X_DOT] = accel_x
    out[..., crane2d.Y] = s[..., crane2d.Y_DOT]
    out[..., crane2d.Y_DOT] = accel_y
    out[..., crane2d.ALPHA] = s[..., crane2d.ALPHA_DOT]
    out[..., crane2d.ALPHA_DOT] = add
    out[..., crane2d.BETA] = s[..., crane2d.BETA_DOT]
    out[..., crane2d.BETA_DOT] = bdd
    out[..., HOIST2D_L] = ld
    out[..., HOIST2D_L_DOT] = hoist_accel
    return out


def hoist2d_rope_tension(
    state: ArrayLike,
    accel_x: ArrayLike,
    accel_y: ArrayLike,
    hoist_accel: ArrayLike,
    params: CraneParams,
) -> NDArray[np.float64]:
    r"""Rope tension of the two-axis crane [N]:
    :math:`T = m (g \cos\alpha \cos\beta + \ddot x \sin\alpha \cos\beta + \ddot y \sin\beta
    + l (\cos^2\beta\, \dot\alpha^2 + \dot\beta^2) - \ddot l)`; with ``beta = 0`` the
    1D :func:`rope_tension`."""
    s = np.asarray(state, dtype=float)
    a, ad, b, bd = (
        s[..., crane2d.ALPHA],
        s[..., crane2d.ALPHA_DOT],
        s[..., crane2d.BETA],
        s[..., crane2d.BETA_DOT],
    )
    l = s[..., HOIST2D_L]
    ca, cb = np.cos(a), np.cos(b)
    return params.payload_mass * (
        params.gravity * ca * cb
        + np.asarray(accel_x) * np.sin(a) * cb
        + np.asarray(accel_y) * np.sin(b)
        + l * (cb**2 * ad**2 + bd**2)
        - hoist_accel
    )


def hoist2d_payload_kinematics(state: ArrayLike) -> tuple[NDArray, NDArray]:
    """Payload position and velocity of the two-axis crane, each shape (..., 3)."""
    s = np.asarray(state, dtype=float)
    return crane2d.payload_kinematics(s[..., :8], s[..., HOIST2D_L], s[..., HOIST2D_L_DOT])


def hoist2d_payload_energy(state: ArrayLike, params: CraneParams) -> NDArray[np.float64]:
    """Kinetic plus potential energy of the two-axis crane's payload [J]."""
    pos, vel = hoist2d_payload_kinematics(state)
    m = params.payload_mass
    return 0.5 * m * np.sum(vel**2, axis=-1) + m * params.gravity * pos[..., 2]


def hoist2d_swing_amplitude(state: ArrayLike, params: CraneParams) -> NDArray[np.float64]:
    """Swing amplitude over both axes at the present rope length [rad]."""
    s = np.asarray(state, dtype=float)
    return crane2d.swing_amplitude(
        s[..., crane2d.ALPHA],
        s[..., crane2d.ALPHA_DOT],
        s[..., crane2d.BETA],
        s[..., crane2d.BETA_DOT],
        s[..., HOIST2D_L],
        params.gravity,
    )


SQRT2 = math.sqrt(2.0)
OBSERVATION_NAMES = (
    "position_error",
    "trolley_x_dot",
    "theta",
    "theta_dot",
    "rope_length",
    "rope_length_dot",
    "length_error",
)
HOIST2D_OBSERVATION_NAMES = (*crane2d.OBSERVATION_NAMES[:8], *OBSERVATION_NAMES[4:])


class HoistPlant(PointPayloadForces, Plant):
    """The crane with a hoist (``CraneGym/HoistCrane-v0``): trolley ``x`` and rope length
    ``l``, each driven by the ``"acceleration"`` or ``"velocity"`` drive (the hoist's within
    its speed window, :class:`~crane_gym.models.drives.HoistDrive`); the target is a
    position and a rope length. With the ``"force"`` actuator the trolley is pushed by a
    force (its motion the plant's dynamics, :mod:`crane_gym.models.forced`) and the hoist
    is a stiff winch, the acceleration drive.

    Subclass :class:`Hoist2DPlant` adds the girder.
    """

    kernel = "hoist"

    kind = "hoist"
    takes_payload_forces = True
    row_methods = ("start_rows", "error", "velocity", "swing_angle", "swing_amplitude", "rope_length")
    velocity_layout = "hoist"
    state_names = STATE_NAMES
    observation_names = OBSERVATION_NAMES
    trolley_observations = (("position_error", "trolley_x_dot", "theta", "theta_dot"),)
    observation_sensors = {
        **crane1d.Crane1DPlant.observation_sensors,
        "rope_length_dot": "speed",
        "length_error": "length_error",
    }
    axes = ("x", "l")
    drive_names = ("acceleration", "velocity", "force")
    model_range = "swing amplitude below 90 deg and the rope length within its range"
    L, L_DOT = L, L_DOT

    def make_drives(self, actuator: str | None) -> tuple[Drive, ...]:
        name = self.check_actuator(actuator)
        trolley = trolley_drive(name, self.params)
        winch = hoist_drive("acceleration" if name == "force" else name, self.params)
        return (*(trolley,) * (len(self.axes) - 1), winch)

    def derivative(self, state: NDArray, accel: NDArray, external_force: NDArray | None = None) -> NDArray:
        out = state_derivative(state, accel[:, 0], accel[:, 1], self.params)
        if external_force is not None:
            out[:, THETA_DOT] += crane1d.external_swing_acceleration(
                state[:, THETA], external_force, self.params.payload_mass, state[:, L]
            )
        return out

    def driven(self, state: NDArray) -> tuple[NDArray, NDArray]:
        return state[:, X : L + 1 : L - X], state[:, X_DOT : L_DOT + 1 : L_DOT - X_DOT]

    def derivative_forced(
        self,
        state: NDArray,
        command: NDArray,
        drives: tuple[Drive, ...],
        external_force: NDArray | None = None,
    ) -> NDArray:
        """The force-driven trolley beside the stiff winch: the 1D crane's closed form
        (:func:`crane_gym.models.crane1d.trolley_acceleration_under_force`) at the present
        rope length, its acceleration and damping rate; :mod:`crane_gym.models.forced`'s
        general solution is its check."""
        p = self.params
        l = state[:, L]
        hoist = drives[1].acceleration(state[:, L_DOT], command[:, 1])
        trolley = crane1d.trolley_acceleration_under_force(
            state[:, :4], command[:, 0], p, l, hoist, external_force, damping_rate(l, p)
        )
        return self.derivative(state, np.column_stack((trolley, hoist)), external_force)

    def payload_acceleration(self, state: NDArray, derivative: NDArray) -> NDArray:
        ax, az = crane1d.payload_acceleration(
            state, derivative, state[:, L], state[:, L_DOT], derivative[:, L_DOT]
        )
        return np.stack((ax, np.zeros_like(ax), az), axis=-1)

    def speed_bound(self, drives: tuple[Drive, ...], time_limit: float) -> float:
        if drives[0].kind != "force":
            return self.params.max_speed
        p = self.params
        return self.forced_accel_bound(drives, p.min_rope_length, p.hoist_max_accel) * time_limit

    def rest_state(self) -> NDArray:
        state = np.zeros(len(self.state_names))
        state[self.L] = self.params.rope_length  # cranes not yet reset hang at rest
        return state

    def check_lengths(self, sample: dict[str, Any]) -> None:
        """``ValueError`` unless the drawn rope lengths lie in the hoist's range."""
        p = self.params
        for key in ("initial_length", "target_length"):
            if not (p.min_rope_length <= sample[key] <= p.max_rope_length):
                raise ValueError(
                    f"reset option {key!r} must be within [{p.min_rope_length}, {p.max_rope_length}] m "
                    f"(min_rope_length, max_rope_length), got {sample[key]}"
                )

    def check_length_rows(self, tasks: dict[str, NDArray]) -> None:
        """:meth:`check_lengths` of tasks in columns (naming the first bad value)."""
        p = self.params
        for key in ("initial_length", "target_length"):
            values = np.asarray(tasks[key])
            bad = np.flatnonzero(~((p.min_rope_length <= values) & (values <= p.max_rope_length)))
            if bad.size:
                self.check_lengths({k: tasks[k][bad[0]] for k in ("initial_length", "target_length")})

    def start_rows(self, tasks: dict[str, NDArray]) -> tuple[NDArray, NDArray]:
        self.check_length_rows(tasks)
        n = len(tasks["distance"])
        state = np.zeros((n, 6))
        state[:, THETA], state[:, THETA_DOT] = tasks["initial_swing"], tasks["initial_swing_rate"]
        state[:, self.L] = tasks["initial_length"]
        return state, np.column_stack((tasks["distance"], tasks["target_length"])).astype(float)

    def payload_velocity(self, state: NDArray, rope_length: NDArray | None = None) -> NDArray:
        _, _, vx, vz = payload_kinematics(state)
        return np.stack((vx, np.zeros_like(vx), vz), axis=-1)

    def swing_angle(self, state: NDArray) -> NDArray:
        return np.abs(state[:, THETA])

    def swing_amplitude(self, state: NDArray) -> NDArray:
        return swing_amplitude(state, self.params)

    def rope_length(self, state: NDArray) -> NDArray:
        return state[:, self.L].copy()

    def shortest_swing_length(self) -> float:
        return self.params.min_rope_length

    def margin(self, dt: float) -> float:
        """How far a hoist braking at the end of its range may overrun it [m]: one period's
        travel at full speed (the speed window is applied once per period), plus what a
        velocity servo travels while its lag decays (``v_max tau``); beyond that margin
        the state is outside the model."""
        p = self.params
        return p.hoist_max_speed * (dt + p.servo_time_constant)

    def out_of_model(
        self, state: NDArray, dt: float, speed_bound: float = math.inf, amplitude: NDArray | None = None
    ) -> NDArray:
        p, l, margin = self.params, state[:, self.L], self.margin(dt)
        outside = (l < p.min_rope_length - margin) | (l > p.max_rope_length + margin)
        return super().out_of_model(state, dt, speed_bound, amplitude) | outside

    def default_substeps(self, dt: float) -> int:
        """Enough for ``h sqrt(g / min_rope_length) <= 0.025``, the fastest swing the hoist
        can reach."""
        return substeps_for(
            dt, math.sqrt(self.params.gravity / self.params.min_rope_length), self.damping_rate()
        )

    def damping_rate(self) -> float:
        """As the plant's, on the shortest rope the hoist reaches."""
        return self._damping_rate(self.params.min_rope_length)

    def length_bounds(self, dt: float) -> tuple[float, float, float, float]:
        """Bounds of the rope length, hoist speed and length error, and of the swing rate
        ``sqrt(2 g / l)`` that a swing amplitude below 90 deg allows at the shortest rope."""
        p, margin = self.params, self.margin(dt)
        l_hi = p.max_rope_length + margin
        l_lo = p.min_rope_length - margin
        rate = SQRT2 * math.sqrt(p.gravity / l_lo)
        return l_hi, p.hoist_max_speed * (1.0 + 1e-6), l_hi - l_lo, rate

    def observation_bounds(self, drives: tuple[Drive, ...], task: Any, dt: float) -> NDArray:
        l_hi, vh, span, rate = self.length_bounds(dt)
        speed = self.speed_bound(drives, task.time_limit)
        v = speed * (1.0 + 1e-6)
        return np.array([self.travel_bound(task, speed), v, np.pi / 2, rate, l_hi, vh, span])

    def _observe_with(self, state: NDArray, error: NDArray, cols: list[int]) -> NDArray:
        k = len(self.axes) - 1
        return np.column_stack((error[:, :k], state[:, cols], error[:, k]))

    def observe(self, state: NDArray, error: NDArray, time_left: NDArray) -> NDArray:
        return self._observe_with(state, error, [X_DOT, THETA, THETA_DOT, L, L_DOT])

    def _target_dict(self, state: NDArray, target: NDArray) -> dict[str, float]:
        out = {f"target_{axis}": float(target[k]) for k, axis in enumerate("xy"[: len(self.axes) - 1])}
        out["target_rope_length"] = float(target[-1])
        out["target_z"] = float(-target[-1])
        out.update({name: float(v) for name, v in zip(self.state_names, state)})
        return out

    def state_dict(self, state: NDArray, target: NDArray) -> dict[str, float]:
        out = self._target_dict(state, target)
        px, pz, pvx, pvz = payload_kinematics(state)
        out.update({"payload_x": float(px), "payload_z": float(pz)})
        out.update({"payload_x_dot": float(pvx), "payload_z_dot": float(pvz)})
        return out

    def linearize(
        self, drives: tuple[Drive, ...], rope_length_dot: float = 0.0, **point: Any
    ) -> tuple[NDArray, NDArray]:
        """Analytic ``A`` (6x6) and ``B`` (6x2) about the hanging payload (``theta = theta' =
        0``) at rope length ``params.rope_length`` and hoist speed ``rope_length_dot``, with
        trolley and hoist unaccelerated; inputs in the drives' physical units.

        Hoisting enters through the swing's damping-like term ``-(2 l' / l + beta) theta'``:
        paying out damps the linearized swing, reeling in excites it.
        """
        p = self.params
        g, l = p.gravity, p.rope_length
        XD, TH, THD, LD = X_DOT, THETA, THETA_DOT, L_DOT
        A, B = np.zeros((6, 6)), np.zeros((6, 2))
        A[X, XD] = A[TH, THD] = A[L, LD] = 1.0
        A[THD, TH] = -g / l
        A[THD, THD] = -2.0 * rope_length_dot / l - float(damping_rate(l, p))
        if drives[0].name == "force":
            # The 1D crane's force rows (the l' terms cancel from x''), the winch stiff.
            M, m, D, b = p.trolley_mass, p.payload_mass, p.trolley_friction, float(damping_rate(l, p))
            row = np.array([0.0, -D / M, -m * g / M, -m * l * b / M])
            A[XD, [X, XD, TH, THD]] = row
            A[THD, [X, XD, TH, THD]] += row / l
            B[XD, 0], B[THD, 0], B[LD, 1] = 1.0 / M, 1.0 / (M * l), 1.0
        elif drives[0].name == "acceleration":
            B[XD, 0], B[THD, 0], B[LD, 1] = 1.0, 1.0 / l, 1.0
        else:
            tau = p.servo_time_constant
            A[XD, XD], A[THD, XD], A[LD, LD] = -1.0 / tau, -1.0 / (tau * l), -1.0 / tau
            B[XD, 0], B[THD, 0], B[LD, 1] = 1.0 / tau, 1.0 / (tau * l), 1.0 / tau
        return A, B

    def mjcf(self, drives: tuple[Drive, ...], timestep: float) -> str:
        return mjcf.hoist_xml(self.params, tuple(d.name for d in drives), timestep)

    def to_mujoco(self, state: NDArray, data: Any, sim: Any = None) -> None:
        # qpos = [x, theta, l - l0]: the hoist slide's zero is at params.rope_length.
        l0 = self.params.rope_length
        data.qpos[:] = (state[X], state[THETA], state[L] - l0)
        data.qvel[:] = state[[X_DOT, THETA_DOT, L_DOT]]

    def from_mujoco(self, data: Any, sim: Any = None) -> NDArray:
        (x, th, dl), (xd, thd, ld) = data.qpos, data.qvel
        return np.array([x, xd, th, thd, dl + self.params.rope_length, ld])


class Hoist2DPlant(HoistPlant):
    """The hoisting crane with trolley, girder and hoist (``CraneGym/HoistCrane-v0`` with
    ``axes=2``): the spherical pendulum of :mod:`crane_gym.models.crane2d` on a rope of
    changing length (:func:`hoist2d_state_derivative`)."""

    kernel = "hoist2d"

    velocity_layout = "hoist2d"
    observation_sensors = {
        **crane2d.Crane2DPlant.observation_sensors,
        "rope_length_dot": "speed",
        "length_error": "length_error",
    }

    state_names = HOIST2D_STATE_NAMES
    observation_names = HOIST2D_OBSERVATION_NAMES
    trolley_observations = (
        ("error_x", "trolley_x_dot", "alpha", "alpha_dot"),
        ("error_y", "trolley_y_dot", "beta", "beta_dot"),
    )
    axes = ("x", "y", "l")
    model_range = "swing amplitude below 90 deg, |beta| below 80 deg and the rope length within its range"
    L, L_DOT = HOIST2D_L, HOIST2D_L_DOT

    def derivative(self, state: NDArray, accel: NDArray, external_force: NDArray | None = None) -> NDArray:
        out = hoist2d_state_derivative(state, accel[:, 0], accel[:, 1], accel[:, 2], self.params)
        if external_force is not None:
            add, bdd = crane2d.external_swing_accelerations(
                state[:, crane2d.ALPHA], state[:, crane2d.BETA], external_force, self.params.payload_mass,
                state[:, HOIST2D_L],
            )  # fmt: skip
            out[:, crane2d.ALPHA_DOT] += add
            out[:, crane2d.BETA_DOT] += bdd
        return out

    _DRIVEN = np.array([crane2d.X, crane2d.Y, HOIST2D_L])
    _DRIVEN_RATES = np.array([crane2d.X_DOT, crane2d.Y_DOT, HOIST2D_L_DOT])

    def driven(self, state: NDArray) -> tuple[NDArray, NDArray]:
        return state.take(self._DRIVEN, axis=1), state.take(self._DRIVEN_RATES, axis=1)

    #: Both trolley axes force-driven beside the winch: the general solution.
    derivative_forced = PointPayloadForces.derivative_forced

    def payload_acceleration(self, state: NDArray, derivative: NDArray) -> NDArray:
        l, ld, ldd = state[:, HOIST2D_L], state[:, HOIST2D_L_DOT], derivative[:, HOIST2D_L_DOT]
        return crane2d.payload_acceleration(state[:, :8], derivative[:, :8], l, ld, ldd)

    def start_rows(self, tasks: dict[str, NDArray]) -> tuple[NDArray, NDArray]:
        self.check_length_rows(tasks)
        swing, rate = np.asarray(tasks["initial_swing"]), np.asarray(tasks["initial_swing_rate"])
        state = np.zeros((len(swing), 10))
        state[:, 4], state[:, 5], state[:, 6], state[:, 7] = swing[:, 0], rate[:, 0], swing[:, 1], rate[:, 1]
        state[:, 8] = tasks["initial_length"]
        target = np.column_stack((np.asarray(tasks["target"], dtype=float), tasks["target_length"]))
        return state, target

    def payload_velocity(self, state: NDArray, rope_length: NDArray | None = None) -> NDArray:
        return hoist2d_payload_kinematics(state)[1]

    def swing_angle(self, state: NDArray) -> NDArray:
        return crane2d.swing_angle(state[:, crane2d.ALPHA], state[:, crane2d.BETA])

    def swing_amplitude(self, state: NDArray) -> NDArray:
        return hoist2d_swing_amplitude(state, self.params)

    def out_of_model(
        self, state: NDArray, dt: float, speed_bound: float = math.inf, amplitude: NDArray | None = None
    ) -> NDArray:
        return super().out_of_model(state, dt, speed_bound, amplitude) | (
            np.abs(state[:, crane2d.BETA]) >= crane2d.BETA_LIMIT
        )

    def observation_bounds(self, drives: tuple[Drive, ...], task: Any, dt: float) -> NDArray:
        l_hi, vh, span, rate = self.length_bounds(dt)
        speed = self.speed_bound(drives, task.time_limit)
        e, v = self.travel_bound(task, speed), speed * (1.0 + 1e-6)
        # cos(beta)^2 alpha'^2 + beta'^2 < 2 g / l while the amplitude is below 90 deg.
        alpha_rate = rate / math.cos(crane2d.BETA_LIMIT)
        return np.array([e, e, v, v, np.pi / 2, alpha_rate, crane2d.BETA_LIMIT, rate, l_hi, vh, span])

    def observe(self, state: NDArray, error: NDArray, time_left: NDArray) -> NDArray:
        return self._observe_with(state, error, [*crane2d.OBSERVED_STATES, self.L, self.L_DOT])

    def state_dict(self, state: NDArray, target: NDArray) -> dict[str, float]:
        out = self._target_dict(state, target)
        pos, vel = hoist2d_payload_kinematics(state)
        for k, axis in enumerate("xyz"):
            out[f"payload_{axis}"] = float(pos[k])
            out[f"payload_{axis}_dot"] = float(vel[k])
        return out

    #: Each trolley axis's ``[q, q', swing, swing', l, l']`` in the state.
    AXIS_STATES = ((0, 1, 4, 5, 8, 9), (2, 3, 6, 7, 8, 9))

    def linearize(self, drives: tuple[Drive, ...], **point: Any) -> tuple[NDArray, NDArray]:
        """``A`` (10x10) and ``B`` (10x3) about the hanging payload at rope length
        ``params.rope_length``, assembled from each trolley axis's
        :meth:`HoistPlant.linearize` (the axes decouple about the hanging payload, as the
        2D crane's do, and share the hoist); a force-driven axis with the mass it moves."""
        A, B = np.zeros((10, 10)), np.zeros((10, 3))
        for k, rows in enumerate(self.AXIS_STATES):
            p = self.params
            if drives[k].kind == "force":
                p = p.replace(trolley_mass=self.axis_mass(self.axes[k]))
            a, b = HoistPlant(p).linearize((drives[k], drives[2]), **point)
            idx = np.array(rows)
            A[np.ix_(idx, idx)] = a
            B[idx, k], B[idx, 2] = b[:, 0], b[:, 1]
        return A, B

    def mjcf(self, drives: tuple[Drive, ...], timestep: float) -> str:
        return mjcf.hoist2d_xml(self.params, tuple(d.name for d in drives), timestep)

    def to_mujoco(self, state: NDArray, data: Any, sim: Any = None) -> None:
        # qpos = [y, x, alpha, beta, l - l0].
        l0 = self.params.rope_length
        s = state
        data.qpos[:] = (s[crane2d.Y], s[crane2d.X], s[crane2d.ALPHA], s[crane2d.BETA], s[HOIST2D_L] - l0)
        data.qvel[:] = s[[crane2d.Y_DOT, crane2d.X_DOT, crane2d.ALPHA_DOT, crane2d.BETA_DOT, HOIST2D_L_DOT]]

    def from_mujoco(self, data: Any, sim: Any = None) -> NDArray:
        (y, x, a, b, dl), (yd, xd, ad, bd, ld) = data.qpos, data.qvel
        return np.array([x, xd, y, yd, a, ad, b, bd, dl + self.params.rope_length, ld])
