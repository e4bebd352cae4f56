"""The hoisting crane's part of the shared transfer core: trolley plus hoist (planar, the
default), or trolley, girder and hoist together (two axes)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from crane_gym.envs import spatial_core
from crane_gym.envs.transfer_core import TransferCore, default_substeps, make_task
from crane_gym.models import hoisting, spatial
from crane_gym.models.actuators import axis_accel, axis_command
from crane_gym.models.parameters import make_params
from crane_gym.tasks import HoistPlaneTransferTask, HoistTransferTask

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
SPATIAL_OBSERVATION_NAMES = (*spatial_core.OBSERVATION_NAMES[:8], *OBSERVATION_NAMES[4:])
#: Largest |beta| of the two-axis model, Crane2D's: near 90 deg the two-angle
#: representation approaches its singularity.
BETA_LIMIT = spatial_core.BETA_LIMIT


class _HoistCore(TransferCore):
    """What the one- and two-axis hoisting cranes share: the hoist drive, its rope range,
    the length part of the target and of the observation bounds.

    Subclasses set the layout: ``L``, ``L_DOT`` (state columns of the rope length and its
    rate), ``POSITION``, ``SPEED`` (trolley columns) and ``task_cls``.
    """

    L: ClassVar[int]
    L_DOT: ClassVar[int]
    POSITION: ClassVar[list[int]]
    SPEED: ClassVar[list[int]]
    task_cls: ClassVar[type[HoistTransferTask]]
    model_range = "swing amplitude below 90 deg and the rope length within its range"
    kind = "hoist"

    def __init__(
        self,
        n: int,
        preset: str = "paper000",
        params: dict[str, Any] | None = None,
        actuator: str = "acceleration",
        dt: float = 0.05,
        substeps: int | None = None,
        task: dict[str, Any] | None = None,
    ) -> None:
        if actuator not in hoisting.HOIST_DRIVES:
            raise ValueError(f"unknown actuator {actuator!r}; allowed: {', '.join(hoisting.HOIST_DRIVES)}")
        self.actuator = actuator
        crane = make_params(preset, params)
        spec = make_task(self.task_cls, task)
        lo, hi = crane.min_rope_length, crane.max_rope_length
        for name in ("initial_length_range", "target_length_range"):
            a, b = getattr(spec, name)
            if not (lo <= a and b <= hi):
                raise ValueError(
                    f"task {name} {getattr(spec, name)} must lie within the rope range "
                    f"[min_rope_length={lo}, max_rope_length={hi}] m"
                )
        if substeps is None and isinstance(dt, (int, float)) and math.isfinite(dt):
            substeps = default_substeps(dt, math.sqrt(crane.gravity / lo))
        super().__init__(n, crane, dt, substeps, spec)
        self.state[:, self.L] = crane.rope_length  # cranes not yet reset hang at rest
        # A hoist braking at the end of its range may overrun it by at most one period's
        # travel; beyond that margin the state is outside the model.
        self._margin = crane.hoist_max_speed * self.dt

    def _check_lengths(self, task: dict[str, Any]) -> None:
        p = self.params
        for key in ("initial_length", "target_length"):
            if not (p.min_rope_length <= task[key] <= p.max_rope_length):
                raise ValueError(
                    f"reset option {key!r} must be within [{p.min_rope_length}, {p.max_rope_length}] m "
                    f"(min_rope_length, max_rope_length), got {task[key]}"
                )

    def _command(self, u: NDArray) -> NDArray:
        s, p, k = self.state, self.params, len(self.SPEED)
        trolley = axis_command(self.actuator, u[:, :k], s[:, self.SPEED], p, self.dt)
        hoist = hoisting.hoist_command(self.actuator, u[:, k], s[:, self.L], s[:, self.L_DOT], p, self.dt)
        return np.column_stack((trolley, hoist))

    def accelerations(self, y: NDArray, command: NDArray) -> tuple[NDArray, NDArray]:
        """Trolley accelerations (n, axes) and hoist acceleration (n,) [m/s^2] in states
        ``y`` under the held command."""
        p, k = self.params, len(self.SPEED)
        trolley = axis_accel(self.actuator, y[:, self.SPEED], command[:, :k], p)
        return trolley, hoisting.hoist_accel(self.actuator, y[:, self.L_DOT], command[:, k], p)

    def error_vector(self) -> NDArray:
        return self.state[:, [*self.POSITION, self.L]] - self.target

    def trolley_velocity(self) -> NDArray:
        return self.state[:, [*self.SPEED, self.L_DOT]]

    def _out_of_model(self, state: NDArray) -> NDArray:
        p, l = self.params, state[:, self.L]
        outside = (l < p.min_rope_length - self._margin) | (l > p.max_rope_length + self._margin)
        return super()._out_of_model(state) | outside

    def _length_bounds(self) -> tuple[float, float, float, float]:
        """Bounds of the rope length, hoist speed and length error, and of the swing rate
        ``sqrt(2 g / l)`` that a swing amplitude below 90 deg allows at the shortest rope."""
        p = self.params
        l_hi = p.max_rope_length + self._margin
        l_lo = p.min_rope_length - self._margin
        rate = SQRT2 * math.sqrt(p.gravity / l_lo)
        return l_hi, p.hoist_max_speed * (1.0 + 1e-6), l_hi - l_lo, rate

    def rope_length(self) -> NDArray:
        return self.state[:, self.L].copy()

    def _observe_with(self, cols: list[int]) -> NDArray[np.float32]:
        e = self.error_vector()
        k = len(self.POSITION)
        return np.column_stack((e[:, :k], self.state[:, cols], e[:, k])).astype(np.float32)

    def _target_dict(self, i: int) -> dict[str, float]:
        out = {"time": float(self.steps[i] * self.dt)}
        for k, axis in enumerate("xy"[: len(self.POSITION)]):
            out[f"target_{axis}"] = float(self.target[i, k])
        out["target_rope_length"] = float(self.target[i, -1])
        out["target_z"] = float(-self.target[i, -1])
        out.update({name: float(v) for name, v in zip(self.state_names, self.state[i])})
        return out


class HoistTransferCore(_HoistCore):
    """``n`` planar cranes with a hoist, carrying the payload to a target position and height.

    Parameters
    ----------
    n : int
        Number of cranes.
    preset : str
        Parameter preset (:data:`crane_gym.models.parameters.PRESETS`); the hoist limits
        are the ``hoist_*`` and ``*_rope_length`` fields.
    params : dict, optional
        Overrides of the preset's fields.
    actuator : str
        ``"acceleration"`` (default) or ``"velocity"``, for trolley and hoist alike.
    dt : float
        Control period [s].
    substeps : int, optional
        RK4 steps per period; default: enough for ``h sqrt(g / min_rope_length) <= 0.025``,
        the fastest swing the hoist can reach.
    task : dict, optional
        Overrides of :class:`crane_gym.tasks.HoistTransferTask`'s fields.
    """

    state_names = hoisting.STATE_NAMES
    observation_names = OBSERVATION_NAMES
    action_dim = 2
    target_dim = 2
    L, L_DOT = hoisting.L, hoisting.L_DOT
    POSITION, SPEED = [hoisting.X], [hoisting.X_DOT]
    task_cls = HoistTransferTask

    def _start(self, i: int, task: dict[str, Any]) -> None:
        self._check_lengths(task)
        swing = (task["initial_swing"], task["initial_swing_rate"])
        self.state[i] = (0.0, 0.0, *swing, task["initial_length"], 0.0)
        self.target[i] = (task["distance"], task["target_length"])

    def _derivative(self, y: NDArray, command: Any) -> NDArray:
        trolley, hoist = self.accelerations(y, command)
        return hoisting.state_derivative(y, trolley[:, 0], hoist, self.params)

    def swing_angle(self) -> NDArray:
        return np.abs(self.state[:, hoisting.THETA])

    def _amplitude_of(self, state: NDArray) -> NDArray:
        return hoisting.swing_amplitude(state, self.params)

    def observation_bounds(self) -> NDArray:
        l_hi, vh, span, rate = self._length_bounds()
        v = self.speed_bound() * (1.0 + 1e-6)
        return np.array([self.travel_bound(), v, np.pi / 2, rate, l_hi, vh, span])

    def observe(self) -> NDArray[np.float32]:
        """Observations, shape (n, 7), layout :data:`OBSERVATION_NAMES`."""
        return self._observe_with([hoisting.X_DOT, hoisting.THETA, hoisting.THETA_DOT, self.L, self.L_DOT])

    def state_dict(self, i: int) -> dict[str, float]:
        """Physical state of crane ``i`` by name, SI units, ``z`` up from the pivot."""
        out = self._target_dict(i)
        px, pz, pvx, pvz = hoisting.payload_kinematics(self.state[i])
        out.update({"payload_x": float(px), "payload_z": float(pz)})
        out.update({"payload_x_dot": float(pvx), "payload_z_dot": float(pvz)})
        return out


class SpatialHoistTransferCore(_HoistCore):
    """``n`` cranes moving trolley (x), girder (y) and hoist at once: the spherical pendulum
    of :mod:`crane_gym.models.spatial` on a rope of changing length. Parameters as
    :class:`HoistTransferCore`; the task is :class:`crane_gym.tasks.HoistPlaneTransferTask`."""

    state_names = hoisting.SPATIAL_STATE_NAMES
    observation_names = SPATIAL_OBSERVATION_NAMES
    action_dim = 3
    target_dim = 3
    L, L_DOT = hoisting.SPATIAL_L, hoisting.SPATIAL_L_DOT
    POSITION, SPEED = [spatial.X, spatial.Y], [spatial.X_DOT, spatial.Y_DOT]
    task_cls = HoistPlaneTransferTask
    model_range = "swing amplitude below 90 deg, |beta| below 80 deg and the rope length within its range"

    def _start(self, i: int, task: dict[str, Any]) -> None:
        self._check_lengths(task)
        (a, b), (ad, bd) = task["initial_swing"], task["initial_swing_rate"]
        self.state[i] = (0.0, 0.0, 0.0, 0.0, a, ad, b, bd, task["initial_length"], 0.0)
        self.target[i] = (*task["target"], task["target_length"])

    def _derivative(self, y: NDArray, command: Any) -> NDArray:
        trolley, hoist = self.accelerations(y, command)
        return hoisting.spatial_state_derivative(y, trolley[:, 0], trolley[:, 1], hoist, self.params)

    def swing_angle(self) -> NDArray:
        return spatial.swing_angle(self.state[:, spatial.ALPHA], self.state[:, spatial.BETA])

    def _amplitude_of(self, state: NDArray) -> NDArray:
        return hoisting.spatial_swing_amplitude(state, self.params)

    def _out_of_model(self, state: NDArray) -> NDArray:
        return super()._out_of_model(state) | (np.abs(state[:, spatial.BETA]) >= BETA_LIMIT)

    def observation_bounds(self) -> NDArray:
        l_hi, vh, span, rate = self._length_bounds()
        e, v = self.travel_bound(), self.speed_bound() * (1.0 + 1e-6)
        # cos(beta)^2 alpha'^2 + beta'^2 < 2 g / l while the amplitude is below 90 deg.
        alpha_rate = rate / math.cos(BETA_LIMIT)
        return np.array([e, e, v, v, np.pi / 2, alpha_rate, BETA_LIMIT, rate, l_hi, vh, span])

    def observe(self) -> NDArray[np.float32]:
        """Observations, shape (n, 11), layout :data:`SPATIAL_OBSERVATION_NAMES`."""
        return self._observe_with([*spatial_core.OBSERVED_STATES, self.L, self.L_DOT])

    def state_dict(self, i: int) -> dict[str, float]:
        """Physical state of crane ``i`` by name, SI units, ``z`` up from the pivot."""
        out = self._target_dict(i)
        pos, vel = hoisting.spatial_payload_kinematics(self.state[i])
        for k, axis in enumerate("xyz"):
            out[f"payload_{axis}"] = float(pos[k])
            out[f"payload_{axis}_dot"] = float(vel[k])
        return out


def make_hoist_core(n: int, axes: int = 1, **kwargs: Any) -> _HoistCore:
    """The hoisting crane's core: planar (``axes=1``, default) or trolley and girder together
    (``axes=2``); ``kwargs`` as :class:`HoistTransferCore`."""
    if axes == 1:
        return HoistTransferCore(n, **kwargs)
    if axes == 2:
        return SpatialHoistTransferCore(n, **kwargs)
    raise ValueError(f"axes must be 1 (trolley and hoist) or 2 (trolley, girder and hoist), got {axes!r}")


def linearize(
    params: Any, actuator: str = "acceleration", rope_length_dot: float = 0.0
) -> tuple[NDArray, NDArray]:
    """Analytic ``A`` (6x6) and ``B`` (6x2) of the hoisting crane about the hanging payload
    (``theta = theta' = 0``) at rope length ``params.rope_length`` and hoist speed
    ``rope_length_dot``, with trolley and hoist unaccelerated; inputs in the drives'
    physical units.

    Hoisting enters through the swing's damping-like term ``-(2 l' / l + beta) theta'``:
    paying out damps the linearized swing, reeling in excites it.
    """
    if actuator not in hoisting.HOIST_DRIVES:
        raise ValueError(f"unknown actuator {actuator!r}; allowed: {', '.join(hoisting.HOIST_DRIVES)}")
    g, l = params.gravity, params.rope_length
    X, XD, TH, THD, L, LD = range(6)
    A, B = np.zeros((6, 6)), np.zeros((6, 2))
    A[X, XD] = A[TH, THD] = A[L, LD] = 1.0
    A[THD, TH] = -g / l
    A[THD, THD] = -2.0 * rope_length_dot / l - float(hoisting.damping_rate(l, params))
    if actuator == "acceleration":
        B[XD, 0], B[THD, 0], B[LD, 1] = 1.0, 1.0 / l, 1.0
    else:
        tau = params.servo_time_constant
        A[XD, XD], A[THD, XD], A[LD, LD] = -1.0 / tau, -1.0 / (tau * l), -1.0 / tau
        B[XD, 0], B[THD, 0], B[LD, 1] = 1.0 / tau, 1.0 / (tau * l), 1.0 / tau
    return A, B
