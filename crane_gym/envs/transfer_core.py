"""Batched rest-to-rest transfer, shared by every crane's single and vector env.

Everything an env step does -- actuator mapping, integration, settling, reward,
observation -- lives here once, for ``n`` cranes at a time; the Gymnasium classes are thin
shells around it (the single env is ``n = 1``). A crane subclasses :class:`TransferCore`
and supplies its equations through the hooks marked below.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from crane_gym.errors import SimulationDivergedError
from crane_gym.models.integrators import rk4
from crane_gym.reward import potential
from crane_gym.tasks import TransferTask

#: Largest RK4 step, as a fraction of a swing radian (``h * omega``), chosen by default:
#: it keeps the energy drift below 1e-6 over 60 s and the angle within 1e-4 rad of a
#: tight reference over 30 s on every preset.
MAX_STEP_PHASE = 0.025


def default_substeps(dt: float, omega: float) -> int:
    """RK4 steps per control period so that ``(dt / substeps) * omega <= MAX_STEP_PHASE``."""
    return max(1, math.ceil(dt * omega / MAX_STEP_PHASE - 1e-9))


def check_period(dt: float, substeps: int) -> None:
    """Validate the control period [s] and the physics sub-steps per period."""
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= 1.0):
        raise ValueError(f"dt (control period) must be a number in (0, 1] s, got {dt!r}")
    if not (isinstance(substeps, (int, np.integer)) and 1 <= substeps <= 1000):
        raise ValueError(f"substeps must be an integer in [1, 1000], got {substeps!r}")


def make_task(task_cls: type[TransferTask], task: dict[str, Any] | None) -> TransferTask:
    """Task settings from a dict of field overrides, with a clear error for bad ones."""
    if task is not None and not isinstance(task, dict):
        raise TypeError(f"task must be a dict of {task_cls.__name__} fields, got {type(task).__name__}")
    try:
        return task_cls(**(task or {}))
    except TypeError as exc:
        raise ValueError(f"bad task settings {task!r}: {exc}") from None


def check_actions(actions: Any, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """Validate actions: the given shape, finite; values beyond [-1, 1] saturate."""
    a = np.asarray(actions, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"action must have shape {shape}, got shape {a.shape}: {actions!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action must be finite, got {actions!r}")
    return np.clip(a, -1.0, 1.0)


def crane_kind(env: Any) -> str:
    """Crane family of a crane-gym env (or wrapper of one): ``"1d"`` (Crane1D and its
    flexible-rope variant), ``"2d"`` (Crane2D), ``"hoist"`` (HoistCrane, one or two axes) or
    ``"path"`` (PathPendulum). Controllers use it to refuse cranes their method does not
    cover.

    Raises
    ------
    ValueError
        When ``env`` is not a crane-gym env.
    """
    core = getattr(getattr(env, "unwrapped", None), "_core", None)
    if not isinstance(core, TransferCore):
        raise ValueError(f"expected a crane-gym env, got {env!r}")
    return core.kind


class TransferCore:
    """``n`` cranes doing rest-to-rest transfers; subclasses define the crane.

    Subclass hooks: ``state_names``, ``observation_names``, ``action_dim`` and the methods
    ``_start``, ``_command``, ``_derivative``, ``error_vector``, ``trolley_velocity``,
    ``swing_angle``, ``_amplitude_of``, ``rope_length``, ``observation_bounds``,
    ``observe`` and ``state_dict``.
    """

    state_names: ClassVar[tuple[str, ...]]
    observation_names: ClassVar[tuple[str, ...]]
    action_dim: ClassVar[int]
    #: Which crane family this is, as :func:`crane_kind` reports it: ``"1d"``, ``"2d"``,
    #: ``"hoist"`` or ``"path"``.
    kind: ClassVar[str]

    def __init__(self, n: int, params: Any, dt: float, substeps: int | None, task: TransferTask) -> None:
        if substeps is None and isinstance(dt, (int, float)) and math.isfinite(dt):
            substeps = default_substeps(dt, params.omega)
        check_period(dt, substeps)
        self.params = params
        self.dt = float(dt)
        self.substeps = int(substeps)
        self.task = task
        self.max_steps = int(round(task.time_limit / self.dt))
        self.hold_steps = int(math.ceil(task.hold_time / self.dt - 1e-9))
        self.n = n
        self.state = np.zeros((n, len(self.state_names)))
        self.target = np.zeros((n, self.target_dim))
        self.steps = np.zeros(n, dtype=np.int64)
        self.settled_steps = np.full(n, -1, dtype=np.int64)
        self.phi = np.zeros(n)

    # -- hooks ---------------------------------------------------------------------------
    target_dim: ClassVar[int] = 1

    def _start(self, i: int, task: dict[str, Any]) -> None:
        """Set ``state[i]`` and ``target[i]`` for a sampled task."""
        raise NotImplementedError

    def _command(self, u: NDArray) -> Any:
        """Physical command held over the period, for actions ``u`` of shape (n, action_dim)."""
        raise NotImplementedError

    def _derivative(self, y: NDArray, command: Any) -> NDArray:
        """State derivative under the held command."""
        raise NotImplementedError

    def _integrate(self, command: Any) -> NDArray:
        """States after one control period under the held command: ``substeps`` RK4 steps
        of :meth:`_derivative` (another simulator may replace this)."""
        return rk4(lambda y: self._derivative(y, command), self.state, self.dt, self.substeps)

    def error_vector(self) -> NDArray:
        """Position minus target, shape (n, target_dim) [m]."""
        raise NotImplementedError

    def trolley_velocity(self) -> NDArray:
        """Trolley velocity, shape (n, target_dim) [m/s]."""
        raise NotImplementedError

    def swing_angle(self) -> NDArray:
        """Rope angle from the vertical, shape (n,) [rad]."""
        raise NotImplementedError

    def swing_amplitude(self) -> NDArray:
        """Swing amplitude, shape (n,) [rad]."""
        return self._amplitude_of(self.state)

    def _amplitude_of(self, state: NDArray) -> NDArray:
        """Swing amplitude of the given states, shape (n,) [rad]."""
        raise NotImplementedError

    def observation_bounds(self) -> NDArray:
        """Bounds ``high`` (``low = -high``) that no observation can exceed, shape (obs,)."""
        raise NotImplementedError

    def speed_bound(self) -> float:
        """Largest trolley speed reachable within the time limit [m/s] (per axis)."""
        return self.params.max_speed

    def travel_bound(self) -> float:
        """Largest position error reachable within the time limit [m] (per axis)."""
        return self.task.max_distance + self.speed_bound() * self.task.time_limit

    def rope_length(self) -> NDArray:
        """Rope length, shape (n,) [m]."""
        raise NotImplementedError

    #: The states the rigid-rope model describes, as said in the divergence error.
    model_range: ClassVar[str] = "swing amplitude below 90 deg"

    def _out_of_model(self, state: NDArray) -> NDArray:
        """Which states have left the model's range. A swing amplitude of 90 deg or more
        would lift the payload above the pivot's level, where a real rope goes slack and a
        rigid-rope model no longer describes a crane; in practice it is also the mark of a
        blown-up step. The bound keeps every observation inside the observation space."""
        return self._amplitude_of(state) >= np.pi / 2

    # -- shared ----------------------------------------------------------------------------
    def position_error(self) -> NDArray[np.float64]:
        """Distance to the target [m]."""
        return np.linalg.norm(self.error_vector(), axis=1)

    def signals(self) -> dict[str, NDArray]:
        """What the metrics read, per crane: ``time`` [s], ``position_error`` [m],
        ``trolley_speed`` [m/s], ``swing_angle`` and ``swing_amplitude`` [rad]."""
        return {
            "time": self.steps * self.dt,
            "position_error": self.position_error(),
            "trolley_speed": np.linalg.norm(self.trolley_velocity(), axis=1),
            "swing_angle": self.swing_angle(),
            "swing_amplitude": self.swing_amplitude(),
        }

    def _potential(self, sig: dict[str, NDArray]) -> NDArray[np.float64]:
        return potential(
            sig["position_error"], sig["swing_amplitude"], self.rope_length(), self.params.max_speed
        )

    def reset_one(self, i: int, rng: np.random.Generator, options: dict[str, Any] | None) -> dict[str, Any]:
        """Start a new transfer for crane ``i``; returns the task drawn."""
        task = self.task.sample(rng, options)
        self._start(i, task)
        self.steps[i] = 0
        self.settled_steps[i] = -1
        sig = self.signals()
        self._update_settling(np.array([i]), sig)
        self.phi[i] = self._potential(sig)[i]
        return task

    def _update_settling(self, idx: NDArray[np.int64], sig: dict[str, NDArray]) -> None:
        settled = self.task.in_settled_set(
            sig["position_error"][idx], sig["trolley_speed"][idx], sig["swing_amplitude"][idx]
        )
        self.settled_steps[idx] = np.where(settled, self.settled_steps[idx] + 1, -1)

    def step(self, u: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray, dict[str, NDArray]]:
        """Advance all cranes by one control period under normalized actions ``u``
        (n, action_dim). Returns reward, terminated, truncated and per-crane info arrays."""
        new = self._integrate(self._command(u))
        bad = ~np.all(np.isfinite(new), axis=1)
        bad[~bad] = self._out_of_model(new[~bad])
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise SimulationDivergedError(
                f"simulation diverged at step {int(self.steps[i]) + 1} of crane {i}: state "
                f"{dict(zip(self.state_names, self.state[i].tolist()))} became "
                f"{new[i].tolist()} under action {u[i].tolist()} (finite with "
                f"{self.model_range} allowed); try a shorter dt or more substeps (now {self.substeps})"
            )
        self.state = new
        self.steps += 1
        # One evaluation of the signals serves settling, reward and info.
        sig = self.signals()
        self._update_settling(np.arange(self.n), sig)
        phi = self._potential(sig)
        progress = phi - self.phi
        self.phi = phi
        reward = progress - self.dt
        terminated = self.settled_steps >= self.hold_steps
        truncated = (self.steps >= self.max_steps) & ~terminated
        info = {
            **sig,
            "settled": self.settled_steps >= 0,
            "reward_time": np.full(self.n, -self.dt),
            "reward_progress": progress,
            "is_success": terminated.copy(),
        }
        return reward, terminated, truncated, info
