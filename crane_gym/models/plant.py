r"""What every crane model provides: the :class:`Plant` interface.

A plant is one crane's set of equations, written once and used by the single env, the
vector env, the SB3 adapter, the MuJoCo cross-check, the controllers' design models and
the checks. It owns its state and observation names, the equations of motion
(:meth:`Plant.derivative`), the driven coordinates the drives act on, the swing amplitude,
the payload's state, the linearization and its MJCF. It holds no state of its own: every
method takes batched state arrays with a leading crane axis.

The external force (the seam for wind and pushes) is a force on the payload, world frame,
``(F_x, F_y, F_z)`` [N] per crane, held over the control period; ``None`` is no force. A
payload position ``p(q)`` gives the generalized forces :math:`Q_j = F \cdot \partial p /
\partial q_j`, added to each Lagrange equation; MuJoCo receives the same force through
``xfrc_applied`` on the payload body.
"""

from __future__ import annotations

import copy
import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from crane_gym.models.drives import Drive

#: Largest RK4 step, as a fraction of a swing radian (``h * omega``), chosen by default:
#: it keeps the energy drift below 1e-6 over 60 s and the angle within 1e-4 rad of a
#: tight reference over 30 s on every preset.
MAX_STEP_PHASE = 0.025


#: Largest step times decay rate (damping, a servo's lag) given to RK4, whose stability
#: limit on the real axis is 2.79: a margin of more than five.
MAX_DAMPING_STEP = 0.5


def substeps_for(dt: float, omega: float, rate: float = 0.0) -> int:
    """RK4 steps per control period so that ``(dt / substeps) * omega <= MAX_STEP_PHASE``
    (the swing resolved) and ``(dt / substeps) * rate <= MAX_DAMPING_STEP`` (the fastest
    decay, ``rate`` [1/s], stable)."""
    return max(
        1, math.ceil(dt * omega / MAX_STEP_PHASE - 1e-9), math.ceil(dt * rate / MAX_DAMPING_STEP - 1e-9)
    )


#: The kinds of sensor an observation entry can come from (:attr:`Plant.observation_sensors`):
#: a swing angle (noise, jump, dead band, quantization), a swing rate, a position (or its
#: error), a speed, the rope length's reading (its calibration error), the hoist's position
#: error (both), and an exact value (no sensor error).
SENSOR_KINDS = ("angle", "rate", "position", "speed", "rope_length", "length_error", "exact")


class Plant:
    """One crane's equations and geometry; subclasses are the cranes.

    Class attributes
    ----------------
    kind : str
        The crane family: ``"1d"``, ``"2d"``, ``"hoist"`` or ``"path"``.
    state_names, observation_names : tuple of str
        The state vector's and the observation's layout.
    axes : tuple of str
        The driven coordinates, one drive each (e.g. ``("x", "l")`` for trolley and hoist).
    drive_names : tuple of str
        The actuator names this crane accepts; the first is the default.
    model_range : str
        The states the model describes, as the divergence error says it.
    trolley_observations : tuple of tuple of str
        For each trolley axis, the names of its observed position error, speed, swing angle
        and swing rate (what an axis-by-axis controller reads); empty for a crane without a
        trolley.
    observation_sensors : dict of str to str
        The kind of sensor (one of :data:`SENSOR_KINDS`) that measures each entry of the
        observation: what the conditions' sensor model and the Kalman filter's noise act on.
    kernel : str or None
        The module of :mod:`crane_gym.fast` holding its compiled step (``None``: the core
        steps the numpy reference). Read from the class itself: a subclass with other
        equations does not inherit its parent's.
    takes_payload_forces : bool
        Whether wind and pushes may act on it: its payload is a point the external force
        acts on, at the velocity :meth:`payload_velocity` gives.
    row_methods : tuple of str
        Methods whose arithmetic is elementwise in the parameters: called on a plant whose
        parameter fields are arrays with a row per crane, they give each crane's own result
        (:class:`RowPlants` then calls them once for all its cranes).
    """

    kind: ClassVar[str]
    state_names: tuple[str, ...]
    observation_names: ClassVar[tuple[str, ...]]
    axes: ClassVar[tuple[str, ...]]
    drive_names: ClassVar[tuple[str, ...]]
    model_range: ClassVar[str] = "swing amplitude below 90 deg"
    trolley_observations: ClassVar[tuple[tuple[str, str, str, str], ...]] = ()
    observation_sensors: ClassVar[dict[str, str]] = {}
    kernel: ClassVar[str | None] = None
    takes_payload_forces: ClassVar[bool] = False
    row_methods: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def sensor_kind(cls, name: str) -> str:
        """The kind of sensor that measures the observation entry ``name``
        (:attr:`observation_sensors`; the time left of a task is ``"exact"``)."""
        if name == "time_left":
            return "exact"
        kind = cls.observation_sensors.get(name)
        if kind is None:
            raise ValueError(
                f"{cls.__name__}.observation_sensors does not say which sensor measures its observation "
                f"{name!r}; declare one of {', '.join(SENSOR_KINDS)}"
            )
        return kind

    def __init__(self, params: Any) -> None:
        self.params = params

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.params!r})"

    @property
    def target_dim(self) -> int:
        """Number of driven coordinates (the target's length)."""
        return len(self.axes)

    # -- drives ------------------------------------------------------------------------------
    def make_drives(self, actuator: str | None) -> tuple[Drive, ...]:
        """The drives of every axis for the actuator name (default: the plant's first)."""
        raise NotImplementedError

    def check_actuator(self, actuator: str | None, preset: str | None = None) -> str:
        """The actuator name, defaulted and validated against :attr:`drive_names`."""
        name = self.drive_names[0] if actuator is None else actuator
        if name not in self.drive_names:
            where = f" for preset {preset!r}" if preset is not None else ""
            raise ValueError(f"unknown actuator {name!r}{where}; allowed: {', '.join(self.drive_names)}")
        return name

    # -- equations ---------------------------------------------------------------------------
    def derivative(self, state: NDArray, accel: NDArray, external_force: NDArray | None = None) -> NDArray:
        """State derivative, shape (n, states), for the driven coordinates' accelerations
        ``accel`` (n, axes) [m/s^2] and the external force on the payload (n, 3) [N]."""
        raise NotImplementedError

    def derivative_forced(
        self,
        state: NDArray,
        command: NDArray,
        drives: tuple[Drive, ...],
        external_force: NDArray | None = None,
    ) -> NDArray:
        """State derivative under force drives' held commands (n, axes): the plant's own
        dynamics decide the driven coordinates' motion."""
        raise NotImplementedError(f"{type(self).__name__} has no force drive")

    def derivative_driven(
        self,
        state: NDArray,
        command: NDArray,
        drives: tuple[Drive, ...],
        external_force: NDArray | None = None,
    ) -> NDArray:
        """State derivative under the drives' held commands (n, axes): kinematic drives'
        accelerations into :meth:`derivative`, force drives' commands into
        :meth:`derivative_forced` (where any axis has one). What every integrator of the
        plant steps."""
        if any(d.kind == "force" for d in drives):
            return self.derivative_forced(state, command, drives, external_force)
        qd = self.driven(state)[1]
        accel = np.empty_like(qd)
        k = 0
        while k < len(drives):  # runs of one drive (a crane's trolley axes) in one call
            j = k + 1
            while j < len(drives) and drives[j] is drives[k]:
                j += 1
            accel[:, k:j] = drives[k].acceleration(qd[:, k:j], command[:, k:j])
            k = j
        return self.derivative(state, accel, external_force)

    def driven(self, state: NDArray) -> tuple[NDArray, NDArray]:
        """Positions [m] and rates [m/s] of the driven coordinates, each (n, axes)."""
        raise NotImplementedError

    # -- the transfer's geometry -------------------------------------------------------------
    def start(self, sample: dict[str, Any]) -> tuple[NDArray, NDArray]:
        """The state a transfer starts from and its target, for a drawn task
        (:meth:`start_rows` of one row)."""
        state, target = self.start_rows({k: np.array([v]) for k, v in sample.items()})
        return state[0], target[0]

    def start_rows(self, tasks: dict[str, NDArray]) -> tuple[NDArray, NDArray]:
        """The states transfers start from, (n, states), and their targets, (n, target_dim),
        for drawn tasks in columns (one array per entry, a row per crane)."""
        raise NotImplementedError

    def rest_state(self) -> NDArray:
        """The state of a crane that has not been reset: hanging at rest at the origin."""
        return np.zeros(len(self.state_names))

    def position(self, state: NDArray) -> NDArray:
        """Positions that the target is for, (n, target_dim) [m]."""
        return self.driven(state)[0]

    def error(self, state: NDArray, target: NDArray) -> NDArray:
        """Position minus target, (n, target_dim) [m]."""
        return self.position(state) - target

    def velocity(self, state: NDArray) -> NDArray:
        """Their rates, (n, target_dim) [m/s]."""
        return self.driven(state)[1]

    def swing_angle(self, state: NDArray) -> NDArray:
        """Rope angle from the vertical, (n,) [rad]."""
        raise NotImplementedError

    def swing_amplitude(self, state: NDArray) -> NDArray:
        """Swing amplitude, (n,) [rad]: the angle the payload would keep swinging to if the
        pivot stopped now."""
        raise NotImplementedError

    def rope_length(self, state: NDArray) -> NDArray:
        """Rope length, (n,) [m]."""
        return np.full(state.shape[0], self.params.rope_length)

    def payload_velocity(self, state: NDArray, rope_length: NDArray | None = None) -> NDArray:
        """Velocity of the point the external force acts on, world frame, (n, 3) [m/s]
        (what wind drag depends on); ``rope_length`` (n,) [m] replaces the parameter's for
        a crane whose rope length is a parameter."""
        raise NotImplementedError(f"{type(self).__name__} has no payload velocity")

    def with_params(self, params: Any) -> Plant:
        """The same plant with other parameters (a plant holds nothing else)."""
        clone = copy.copy(self)
        clone.params = params
        return clone

    def out_of_model(
        self, state: NDArray, dt: float, speed_bound: float = math.inf, amplitude: NDArray | None = None
    ) -> NDArray:
        """Which states have left the model's range. A swing amplitude of 90 deg or more
        would lift the payload above the pivot's level, where a real rope goes slack and a
        rigid-rope model no longer describes a crane; in practice it is also the mark of a
        blown-up step. The bound keeps every observation inside the observation space.
        ``amplitude``: the states' swing amplitudes where the caller has them."""
        amplitude = self.swing_amplitude(state) if amplitude is None else amplitude
        return amplitude >= np.pi / 2

    def shortest_swing_length(self) -> float:
        """Length of the shortest pendulum the payload swings on [m] (the fastest swing)."""
        return self.params.rope_length

    def period_swing_change(self, drives: tuple[Drive, ...], dt: float) -> float:
        r"""Largest change of the swing amplitude the drives can cause within one control
        period [rad]: a change :math:`\Delta v` of the pivot's speed changes the swing rate
        by :math:`\Delta v / l` and the amplitude by :math:`\Delta v / \sqrt{g l}`, on the
        shortest pendulum. A force drive's :math:`\Delta v` is its largest acceleration
        (:meth:`speed_bound` per second) times ``dt``; the hoist does not swing the payload
        sideways."""
        change = 0.0
        for drive, axis in zip(drives, self.axes):
            if axis == "l":
                continue
            if drive.kind == "force":
                dv = (self.speed_bound(drives, 1.0) - self.speed_bound(drives, 0.0)) * dt
            else:
                dv = drive.speed_change(dt)
            change = max(change, dv)
        return change / math.sqrt(self.params.gravity * self.shortest_swing_length())

    def speed_bound(self, drives: tuple[Drive, ...], time_limit: float) -> float:
        """Largest speed of a driven coordinate reachable within the time limit [m/s]."""
        return self.params.max_speed

    def travel_bound(self, task: Any, speed: float) -> float:
        """Largest position error reachable within the time limit [m]."""
        return task.max_distance + speed * task.time_limit

    def observe(self, state: NDArray, error: NDArray, time_left: NDArray) -> NDArray:
        """Observations, (n, len(observation_names)), float64 (the env casts them)."""
        raise NotImplementedError

    def observation_bounds(self, drives: tuple[Drive, ...], task: Any, dt: float) -> NDArray:
        """``high`` (``low = -high``) that no observation can exceed, (observations,)."""
        raise NotImplementedError

    def state_dict(self, state: NDArray, target: NDArray) -> dict[str, float]:
        """One crane's physical state by name, SI units, ``z`` up from the pivot."""
        raise NotImplementedError

    # -- design models -----------------------------------------------------------------------
    def linearize(self, drives: tuple[Drive, ...], **point: Any) -> tuple[NDArray, NDArray]:
        """Analytic ``A``, ``B`` about the hanging rest state, the inputs in the drives'
        physical command units."""
        raise NotImplementedError

    def default_substeps(self, dt: float) -> int:
        """RK4 steps per period that resolve the fastest swing (``h omega <= 0.025``) and
        keep the fastest decay stable (:meth:`damping_rate`)."""
        return substeps_for(dt, self.params.omega, self.damping_rate())

    def damping_rate(self) -> float:
        """Upper bound of the plant's decay rates [1/s]: the pivot damping ``c / (m l^2)``
        plus the trolley friction ``D / M``."""
        return self._damping_rate(self.params.rope_length)

    def _damping_rate(self, length: float) -> float:
        p = self.params
        rate = getattr(p, "pivot_damping", 0.0) / (p.payload_mass * length**2)
        return rate + getattr(p, "trolley_friction", 0.0) / getattr(p, "trolley_mass", math.inf)

    # -- MuJoCo ------------------------------------------------------------------------------
    def mjcf(self, drives: tuple[Drive, ...], timestep: float) -> str:
        """MJCF of this crane, built from the parameters (:mod:`crane_gym.models.mjcf`)."""
        raise NotImplementedError(f"{type(self).__name__} has no MuJoCo model")

    def to_mujoco(self, state: NDArray, data: Any, sim: Any = None) -> None:
        """Set ``data.qpos`` and ``data.qvel`` from one crane's state row; ``sim`` is the
        :class:`~crane_gym.envs.mujoco_integrator.MujocoIntegrator` (its ``scratch`` dict
        holds any state MuJoCo has no joint for)."""
        raise NotImplementedError

    def from_mujoco(self, data: Any, sim: Any = None) -> NDArray:
        """One crane's state row from MuJoCo's ``data``."""
        raise NotImplementedError

    def mujoco_advance(self, sim: Any, data: Any, command: NDArray) -> None:
        """Run MuJoCo over one control period from ``data`` (``sim.steps`` steps)."""
        sim.mujoco.mj_step(sim.model, data, nstep=sim.steps)

    def mujoco_ctrl(self, command: NDArray) -> NDArray:
        """MuJoCo's ``ctrl`` from one crane's held command (the drives' units)."""
        return np.atleast_1d(command)

    #: Whether :meth:`payload_velocity` depends on the parameters through the rope length
    #: alone (so cranes with drawn parameters take it as one array of their lengths).
    velocity_by_rope_length: ClassVar[bool] = True

    #: How the compiled conditions (:mod:`crane_gym.fast.conditions`) take the payload's
    #: velocity from a state row: one of its ``VELOCITY_KINDS`` (a pendulum on a trolley, the
    #: same hoisting, the two-angle pendulum, the same hoisting), or ``"given"``: through
    #: :meth:`payload_velocity` in numpy.
    velocity_layout: ClassVar[str] = "given"

    #: Name of the MuJoCo body the external force acts on.
    payload_body: ClassVar[str] = "payload"


class RowPlants:
    """Cranes of one plant type whose parameters differ: the ``k``-th row of every batched
    argument goes to ``plants[k]`` and the results are stacked again, so that code written
    for one plant steps cranes with parameters drawn per crane (randomized per episode).
    The rows are independent, so this equals stepping each crane on its own."""

    def __init__(self, plants: list[Plant], stacked: Plant | None = None) -> None:
        self.plants = list(plants)
        self.params = self.plants[0].params
        #: The plants as one, their drawn parameters arrays with a row per plant (for the
        #: methods its class lists in ``row_methods``), or ``None``.
        self.stacked = stacked

    def __getattr__(self, name: str) -> Any:
        stacked = self.__dict__.get("stacked")
        if stacked is not None and name in type(stacked).row_methods:
            return getattr(stacked, name)
        methods = [getattr(p, name) for p in self.plants]
        if not callable(methods[0]):
            return getattr(self.plants[0], name)
        n = len(self.plants)

        def rows(*args: Any, **kwargs: Any) -> Any:
            def part(value: Any, k: int) -> Any:
                if isinstance(value, np.ndarray) and value.ndim and value.shape[0] == n:
                    return value[k : k + 1]
                if isinstance(value, dict):
                    return {key: part(v, k) for key, v in value.items()}
                return value

            out = [
                m(*(part(a, k) for a in args), **{key: part(v, k) for key, v in kwargs.items()})
                for k, m in enumerate(methods)
            ]
            if isinstance(out[0], tuple):
                return tuple(np.concatenate(col) for col in zip(*out))
            return np.concatenate(out)

        return rows
