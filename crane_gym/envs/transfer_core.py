r"""The batched rest-to-rest transfer, shared by every crane's single env, vector env and the
SB3 adapter: :class:`TransferCore`, composed of a plant, its drives, a task and an
integrator.

How a step flows::

    action --Drive.command--> command --Plant.derivative(state, accel, external_force)--> integrator
                                                                   (RK4 | MuJoCo)
    observation <--Plant.observe-- true state --> reward, settling, metrics

Everything an env step does -- the drives' commands, integration, settling, reward,
observation -- lives here once, for ``n`` cranes at a time; the Gymnasium classes are thin
faces of it (the single env is ``n = 1``). A crane is a :class:`~crane_gym.models.plant.Plant`
plus its registration (:mod:`crane_gym.envs.factories`); nothing here is specific to one.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.checks import as_integer, as_real
from crane_gym.errors import SimulationDivergedError
from crane_gym.fast import BAD_ACTION, OK, FastStep, kernel_module
from crane_gym.fast.transfer import FLAG_FIELDS, INFO_FIELDS, OUT_FIELDS
from crane_gym.models.drives import Drive, same_drive
from crane_gym.models.integrators import rk4
from crane_gym.models.plant import Plant, substeps_for
from crane_gym.reward import potential, potential_floor
from crane_gym.tasks import DEFAULT_SWING_LIMIT, TransferTask

#: What ``info["termination"]`` says when an episode terminates (empty while it runs).
TERMINATIONS = ("swing_limit", "travel_limit", "settled")
TERMINATION_DTYPE = f"<U{max(map(len, TERMINATIONS))}"
_TERMINATION_NAMES = ("", *TERMINATIONS)
#: Each info field with its row of the compiled step's output.
_INFO_ROWS = tuple((name, OUT_FIELDS.index(name)) for name in INFO_FIELDS)
_TERMINATION_ARRAY = np.array(_TERMINATION_NAMES, dtype=TERMINATION_DTYPE)


def _one_crane_info() -> Any:
    """The function that turns one crane's column of the compiled output (a list) into the
    single env's info dict of plain values: a dict display written out from
    :data:`~crane_gym.fast.transfer.INFO_FIELDS` once, at import (a comprehension over the
    fields costs the single env's step twice as much time)."""
    items = []
    for name, row in _INFO_ROWS:
        if name == "termination":
            value = f"names[int(v[{row}])]"
        elif name in FLAG_FIELDS:
            value = f"v[{row}] != 0.0"
        else:
            value = f"v[{row}]"
        items.append(f"{name!r}: {value}")
    scope: dict[str, Any] = {"names": _TERMINATION_NAMES}
    exec("def one_crane_info(v):\n    return {" + ", ".join(items) + "}\n", scope)  # noqa: S102
    return scope["one_crane_info"]


_info_of_one = _one_crane_info()


def check_period(dt: Any, substeps: Any) -> tuple[float, int]:
    """The control period [s] and the physics sub-steps per period, validated."""
    real = as_real(dt)
    if not (real is not None and math.isfinite(real) and 0 < real <= 1.0):
        raise ValueError(f"dt (control period) must be a real number in (0, 1] s, got {dt!r}")
    count = as_integer(substeps)
    if not (count is not None and 1 <= count <= 1000):
        raise ValueError(f"substeps must be an integer in [1, 1000], got {substeps!r}")
    return real, count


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
    raw = np.asarray(actions)
    if raw.dtype.kind not in "iuf":
        raise ValueError(f"action must be real numbers, got {raw.dtype} values: {actions!r}")
    a = raw.astype(np.float64)
    if a.shape != shape:
        raise ValueError(f"action must have shape {shape}, got shape {a.shape}: {actions!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action must be finite, got {actions!r}")
    return np.clip(a, -1.0, 1.0)


def check_swing_change(
    plant: Plant, drives: tuple[Drive, ...], task: TransferTask, dt: float, push: float = 0.0
) -> None:
    """Refuse drives (and pushes of impulse ``push`` [N s] on the payload) that could carry
    a swing from below the swing limit past the model's 90 deg within one period (a limit
    lifted above the default is the user's own margin to keep). A push changes the swing
    rate by ``J / (m l)``, the amplitude by ``J / (m sqrt(g l))``."""
    jump = plant.period_swing_change(drives, dt)
    p = plant.params
    if push > 0:
        jump += push / (p.payload_mass * math.sqrt(p.gravity * plant.shortest_swing_length()))
    if not jump < math.pi / 2 - min(task.swing_limit, DEFAULT_SWING_LIMIT):
        pushed = f" and pushes of {push:g} N s" if push > 0 else ""
        raise ValueError(
            f"{type(plant).__name__} with the {drives[0].name} drive{pushed} can change the swing amplitude "
            f"by up to {math.degrees(jump):.3g} deg within one control period of dt={dt} s, so a swing "
            f"below the swing limit ({math.degrees(min(task.swing_limit, DEFAULT_SWING_LIMIT)):.3g} "
            f"deg) could pass the model's 90 deg before the limit ends the episode: lower the drive's "
            f"limits (max_accel, "
            f"max_force or max_speed, or a slower servo_time_constant), shorten dt, or lower the "
            f"task's swing_limit"
        )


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
    plant = getattr(getattr(env, "unwrapped", None), "plant", None)
    if not isinstance(plant, Plant):
        raise ValueError(f"expected a crane-gym env, got {env!r}")
    return plant.kind


class RK4Integrator:
    """The analytic backend: ``substeps`` classical Runge-Kutta steps of the plant's
    equations per control period (:func:`crane_gym.models.integrators.rk4`)."""

    name = "analytic"

    def attach(self, core: TransferCore) -> None:
        """Nothing to build: RK4 reads the core's plant, drives and period."""

    def advance(self, core: TransferCore, state: NDArray, command: NDArray, force: NDArray | None) -> NDArray:
        """States after one control period under the held command and external force."""
        return rk4(lambda y: core.derivative(y, command, force), state, core.dt, core.substeps)


def make_integrator(backend: str) -> Any:
    """The integrator of a backend name: ``"analytic"`` (RK4) or ``"mujoco"``."""
    if backend == "analytic":
        return RK4Integrator()
    if backend == "mujoco":
        from crane_gym.envs.mujoco_integrator import MujocoIntegrator

        return MujocoIntegrator()
    raise ValueError(f"unknown backend {backend!r}; allowed: analytic, mujoco")


class TransferCore:
    """``n`` cranes doing rest-to-rest transfers: a plant, its drives, a task and an
    integrator, composed.

    Parameters
    ----------
    n : int
        Number of cranes.
    plant : Plant
        The crane's equations (:mod:`crane_gym.models`).
    drives : tuple of Drive
        One drive per driven coordinate of the plant (:attr:`Plant.axes`).
    task : TransferTask
        The task settings.
    dt : float
        Control period [s].
    substeps : int, optional
        Integrator steps per control period; default the plant's
        (:meth:`Plant.default_substeps`).
    integrator : str or object
        ``"analytic"`` (RK4), ``"mujoco"``, or an object with ``attach(core)`` and
        ``advance(core, state, command, force)``.
    fast : bool
        Step with the plant's compiled kernels (:mod:`crane_gym.fast`) where it has them
        and the backend is analytic (default); ``False`` steps the numpy reference, which
        defines the results (the two are held identical by the tests).

    Attributes
    ----------
    external_force : ndarray, shape (n, 3)
        Force on each payload [N], world frame, held over every period until changed (the
        seam for wind and pushes); zero by default.
    """

    def __init__(
        self,
        n: int,
        plant: Plant,
        drives: tuple[Drive, ...],
        task: TransferTask,
        dt: float,
        substeps: int | None = None,
        integrator: Any = "analytic",
        fast: bool = True,
    ) -> None:
        drives = tuple(drives)
        if len(drives) != plant.target_dim:
            raise ValueError(f"{type(plant).__name__} needs {plant.target_dim} drives, got {len(drives)}")
        #: Whether the caller chose ``substeps`` (an integrator may add steps to a default).
        self.substeps_given = substeps is not None
        if substeps is None:
            dt, _ = check_period(dt, 1)
            rate = max(d.rate for d in drives)  # a stiff servo needs steps of its own
            substeps = max(plant.default_substeps(dt), substeps_for(dt, 0.0, rate))
            if substeps > 1000:
                raise ValueError(
                    f"{type(plant).__name__} with these parameters needs {substeps} RK4 substeps per "
                    f"dt={dt} s (over 1000) to resolve its swing and damping: check rope_length, "
                    f"pivot_damping and servo_time_constant, or shorten dt"
                )
        dt, substeps = check_period(dt, substeps)
        check_swing_change(plant, drives, task, dt)
        self.plant = plant
        self.drives = drives
        self.params = plant.params
        self.kind = plant.kind
        self.state_names = plant.state_names
        self.observation_names = plant.observation_names
        self.observes_time = False
        self.action_dim = len(drives)
        self.dt = float(dt)
        self.substeps = int(substeps)
        self.task = task
        self.max_steps = int(round(task.time_limit / self.dt))
        self.hold_steps = int(math.ceil(task.hold_time / self.dt - 1e-9))
        self.n = n
        self.state = np.tile(plant.rest_state(), (n, 1))
        self.target = np.zeros((n, plant.target_dim))
        #: Per crane: steps taken, and consecutive settled steps (-1: not settled); the
        #: rows of one array so that a compiled step takes them at once.
        self.counts = np.zeros((2, n), dtype=np.int64)
        self.counts[1] = -1
        #: Per crane: the potential, and the time from which its drives brake and hold,
        #: ignoring the action [s] (a task's ``move_time``; infinite otherwise).
        self.episode = np.zeros((2, n))
        self.episode[1] = np.inf
        self.external_force = np.zeros((n, 3))
        #: Whether a drive is a force drive (the plant's dynamics move that axis; a hoist's
        #: winch beside it may stay kinematic).
        self._force_driven = any(d.kind == "force" for d in drives)
        self._uniform = same_drive(drives)
        #: The operating conditions (:class:`crane_gym.conditions.ConditionsLayer`), or
        #: ``None``: the nominal plant, no disturbance, the true state observed.
        self.conditions: Any = None
        self.integrator = make_integrator(integrator) if isinstance(integrator, str) else integrator
        self.backend = getattr(self.integrator, "name", type(self.integrator).__name__)
        self.integrator.attach(self)
        self._set_floor()
        #: The compiled step (:class:`crane_gym.fast.FastStep`), or ``None`` where the
        #: core steps the numpy reference.
        self.fast: FastStep | None = None
        module = kernel_module(self) if fast and self.backend == "analytic" else None
        if module is not None:
            self.fast = FastStep(self, module)

    def _set_floor(self) -> None:
        bounds = dict(zip(self.observation_names, self.observation_bounds(full=True).tolist()))
        #: The potential's floor (:func:`crane_gym.reward.potential_floor`): where an
        #: episode ended by the swing or the travel limit leaves it.
        self.potential_floor = potential_floor(
            self.task.max_distance, bounds["rope_length"], self.params.max_speed
        )

    def set_conditions(self, spec: Any) -> None:
        """Apply operating conditions (a ``conditions`` argument,
        :func:`crane_gym.conditions.parse_conditions`) to a core that has not been reset:
        the substeps, the drive check and the observation bounds then cover every randomized
        parameter's range, and the observation is what the sensor shows."""
        from crane_gym.conditions import ConditionsLayer, parse_conditions

        spec = parse_conditions(spec, self.plant)
        if spec is None or spec.empty:
            self.conditions = None
            return
        layer = ConditionsLayer(spec, self)
        push = spec.push.impulse if spec.push is not None and spec.push.rate > 0 else 0.0
        for corner in layer.corners:
            check_swing_change(corner, self.drives, self.task, self.dt, push)
        if spec.randomize and not self.substeps_given:
            rate = max(d.rate for d in self.drives)
            shortest = max(c.default_substeps(self.dt) for c in layer.corners)
            needed = max(shortest, substeps_for(self.dt, 0.0, rate))
            if needed > self.substeps:
                self.substeps = needed
                self.integrator.attach(self)
        self.conditions = layer
        self._set_floor()
        layer.high = self.observation_bounds(full=True)
        if self.fast is not None:  # the period's substeps and the floor may have changed
            self.fast = FastStep(self, self.fast.module)

    @property
    def _drawn(self) -> list[Plant] | None:
        """Each crane's true plant where the conditions draw parameters, else ``None``."""
        return None if self.conditions is None else self.conditions.plants

    def truth(self, rows: Any = None) -> Any:
        """The true plant of the cranes ``rows`` (all by default): :attr:`plant` itself unless
        the conditions randomize its parameters (:class:`~crane_gym.models.plant.RowPlants`)."""
        return self.plant if self._drawn is None else self.conditions.truth_plant(rows)

    def row_plant(self, i: int) -> Plant:
        """Crane ``i``'s true plant."""
        return self.plant if self._drawn is None else self._drawn[i]

    @property
    def observed_names(self) -> tuple[str, ...]:
        """Names of what :meth:`observe` returns (the conditions' ``observe`` choice, else
        :attr:`observation_names`)."""
        return self.observation_names if self.conditions is None else self.conditions.names

    @property
    def true_params(self) -> Any:
        """The true parameters: of the one crane (a one-crane core), else a tuple with each
        crane's; :attr:`params` (the nominal ones) where nothing is randomized."""
        if self._drawn is None:
            return self.params
        values = tuple(p.params for p in self._drawn)
        return values[0] if self.n == 1 else values

    # Views of the rows of ``counts`` and ``episode`` (properties, so that a pickled and
    # restored core keeps them the rows of one array).
    @property
    def steps(self) -> NDArray[np.int64]:
        """Steps taken by each crane in its episode."""
        return self.counts[0]

    @steps.setter
    def steps(self, value: NDArray) -> None:
        self.counts[0] = value

    @property
    def settled_steps(self) -> NDArray[np.int64]:
        """Consecutive steps each crane has been settled (-1: not settled)."""
        return self.counts[1]

    @settled_steps.setter
    def settled_steps(self, value: NDArray) -> None:
        self.counts[1] = value

    @property
    def phi(self) -> NDArray[np.float64]:
        """Each crane's potential (:func:`crane_gym.reward.potential`) [s]."""
        return self.episode[0]

    @phi.setter
    def phi(self, value: NDArray) -> None:
        self.episode[0] = value

    @property
    def hold_time(self) -> NDArray[np.float64]:
        """Time from which each crane's drives brake and hold [s] (``inf``: never)."""
        return self.episode[1]

    @hold_time.setter
    def hold_time(self, value: NDArray) -> None:
        self.episode[1] = value

    @property
    def actuator(self) -> str:
        """The actuator name of the drives (the trolley's)."""
        return self.drives[0].name

    # -- the step's parts --------------------------------------------------------------------
    def command(self, u: NDArray) -> NDArray:
        """Physical commands held over the period, (n, axes), for actions ``u`` (n, axes)."""
        q, qd = self.plant.driven(self.state)
        drive = self._uniform
        if drive is not None:
            cmd = drive.command(u, q, qd, self.dt)
        else:
            cmd = np.column_stack(
                [d.command(u[:, k], q[:, k], qd[:, k], self.dt) for k, d in enumerate(self.drives)]
            )
        if np.isfinite(self.hold_time).any():
            hold = self.steps * self.dt >= self.hold_time - 1e-9
            if hold.any():
                brake = np.column_stack([d.brake(qd[:, k], self.dt) for k, d in enumerate(self.drives)])
                cmd = np.where(hold[:, None], brake, cmd)
        return cmd

    def derivative(self, y: NDArray, command: NDArray, force: NDArray | None = None) -> NDArray:
        """State derivative in states ``y`` under the held ``command`` and external force."""
        drive = self._uniform
        plant = self.truth()
        if drive is None or self._force_driven:
            return plant.derivative_driven(y, command, self.drives, force)
        # Identical axes step as one array.
        return plant.derivative(y, drive.acceleration(self.plant.driven(y)[1], command), force)

    def _force(self) -> NDArray | None:
        return self.external_force if self.external_force.any() else None

    # -- what the metrics read ---------------------------------------------------------------
    def error_vector(self) -> NDArray:
        """Position minus target, shape (n, target_dim) [m]."""
        return self.plant.error(self.state, self.target)

    def trolley_velocity(self) -> NDArray:
        """Velocity of the driven coordinates, shape (n, target_dim) [m/s]."""
        return self.plant.velocity(self.state)

    def swing_angle(self) -> NDArray:
        """Rope angle from the vertical, shape (n,) [rad]."""
        return self.plant.swing_angle(self.state)

    def swing_amplitude(self) -> NDArray:
        """Swing amplitude, shape (n,) [rad]."""
        return self.truth().swing_amplitude(self.state)

    def rope_length(self) -> NDArray:
        """Rope length, shape (n,) [m]."""
        return self.truth().rope_length(self.state)

    def position_error(self) -> NDArray[np.float64]:
        """Distance to the target [m]."""
        return np.linalg.norm(self.error_vector(), axis=1)

    def speed_bound(self) -> float:
        """Largest speed of a driven coordinate reachable within the time limit [m/s]."""
        return self.plant.speed_bound(self.drives, self.task.time_limit)

    def observation_bounds(self, full: bool = False) -> NDArray:
        """Bounds ``high`` (``low = -high``) that no observation can exceed, shape (obs,):
        of every randomized plant (the corners of the ranges); of what :meth:`observe`
        returns, or (``full``) of the whole layout :attr:`observation_names`; widened by
        the sensor's margin (:attr:`crane_gym.conditions.ConditionsLayer.margin`)."""
        plants = [self.plant] if self.conditions is None else self.conditions.corners
        high = np.max([p.observation_bounds(self.drives, self.task, self.dt) for p in plants], axis=0)
        if self.observes_time:
            high = np.append(high, 1.0)
        if self.conditions is not None:
            high = high + self.conditions.margin  # what a sensor's error may add
        select = None if self.conditions is None or full else self.conditions.select
        return high if select is None else high[select]

    def observe_time(self) -> None:
        """Append ``time_left``, the fraction of the time limit still left (1 at reset, 0 at
        truncation), to the observation (``gym.make(..., observe_time=True)``): what a
        policy needs to act on the deadline that truncates the episode."""
        if not self.observes_time:
            self.observes_time = True
            self.observation_names = (*self.observation_names, "time_left")
            if self.fast is not None:
                self.fast.resize_obs(self)

    def observe(self) -> NDArray[np.float32]:
        """Observations, shape (n, obs), layout :attr:`observed_names`: the true state's
        (:meth:`true_observation`), or what the conditions' sensor shows."""
        if self.conditions is not None:
            return self.conditions.observation()
        return self.true_observation()

    def true_observation(self, rows: Any = None) -> NDArray[np.float32]:
        """Observations of the true state, layout :attr:`observation_names`, of the cranes
        ``rows`` (all by default)."""
        if self.fast is not None:
            obs = self.fast.observe(self)
            return obs.copy() if rows is None else obs[rows]
        rows = slice(None) if rows is None else rows
        state = self.state[rows]
        time_left = np.maximum(self.hold_time[rows] - self.steps[rows] * self.dt, 0.0)
        obs = self.truth(None if isinstance(rows, slice) else rows).observe(
            state, self.plant.error(state, self.target[rows]), time_left
        )
        if self.observes_time:
            obs = np.column_stack([obs, 1.0 - self.steps[rows] / self.max_steps])
        return obs.astype(np.float32)

    def state_dict(self, i: int) -> dict[str, float]:
        """Physical state of crane ``i`` by name, SI units, ``z`` up from the pivot."""
        out = {"time": float(self.steps[i] * self.dt)}
        out.update(self.row_plant(i).state_dict(self.state[i], self.target[i]))
        if math.isfinite(self.hold_time[i]):
            out["move_time"] = float(self.hold_time[i])
        return out

    def signals(self, amplitude: NDArray | None = None) -> dict[str, NDArray]:
        """What the metrics read, per crane: ``time`` [s], ``position_error`` [m],
        ``trolley_speed`` [m/s], ``swing_angle`` and ``swing_amplitude`` [rad]
        (``amplitude``, where the caller has it)."""
        return self.signals_of(self.state, self.target, self.steps, amplitude)

    def signals_of(
        self,
        state: NDArray,
        target: NDArray,
        steps: NDArray,
        amplitude: NDArray | None = None,
        rows: Any = None,
    ) -> dict[str, NDArray]:
        """:meth:`signals` of the given states, targets and step counts of the cranes
        ``rows`` (all by default)."""
        plant = self.truth(rows)
        return {
            "time": steps * self.dt,
            "position_error": np.linalg.norm(plant.error(state, target), axis=1),
            "trolley_speed": np.linalg.norm(plant.velocity(state), axis=1),
            "swing_angle": plant.swing_angle(state),
            "swing_amplitude": plant.swing_amplitude(state) if amplitude is None else amplitude,
        }

    def _potential(self, sig: dict[str, NDArray], rope_length: NDArray | None = None) -> NDArray[np.float64]:
        rope_length = self.rope_length() if rope_length is None else rope_length
        return potential(sig["position_error"], sig["swing_amplitude"], rope_length, self.params.max_speed)

    # -- episodes ----------------------------------------------------------------------------
    def reset_one(self, i: int, rng: np.random.Generator, options: dict[str, Any] | None) -> dict[str, Any]:
        """Start a new transfer for crane ``i``; returns the task drawn."""
        task = self.task.sample(rng, options)
        rows = np.array([i])
        drawn = self.conditions.reset_rows(self, rows, [rng]) if self.conditions is not None else {}
        self._start(rows, {k: np.array([v]) for k, v in task.items()}, [task])
        return {**task, **{k: v[0].item() for k, v in drawn.items()}}

    def reset_rows(
        self, rows: NDArray, rngs: list[np.random.Generator], options: dict[str, Any] | None
    ) -> dict[str, NDArray]:
        """Start new transfers for the cranes ``rows``, each drawn from its own generator
        (``rngs``, one per row, so that a sub-env draws what a single env seeded alike
        draws); returns the tasks drawn, in columns (one array per entry, a row per crane).
        Only those rows change, and everything is computed for them as arrays: the draws
        (:meth:`~crane_gym.tasks.TransferTask.sample_rows`; with ``options``, one draw per
        row), the start states (:meth:`~crane_gym.models.plant.Plant.start_rows`), the
        signals, the settling counters and the potential.

        Raises
        ------
        ValueError
            When a start's swing amplitude is at or past the task's ``swing_limit`` (nothing
            is changed then).
        """
        rows = np.asarray(rows, dtype=np.intp)
        if not rows.size:
            return {}
        if options:
            tasks = [self.task.sample(rng, options) for rng in rngs]
            columns = {k: np.array([t[k] for t in tasks]) for k in tasks[0]}
        else:
            columns = self.task.sample_rows(rngs)
        drawn = self.conditions.reset_rows(self, rows, rngs) if self.conditions is not None else {}
        self._start(rows, columns)
        return {**columns, **drawn}

    def _start(self, rows: NDArray, columns: dict[str, NDArray], tasks: list | None = None) -> None:
        plant = self.truth(rows)
        state, target = plant.start_rows(columns)
        amplitude = plant.swing_amplitude(state)
        bad = np.flatnonzero(~(amplitude < self.task.swing_limit))
        if bad.size:
            k, amp = int(bad[0]), float(amplitude[bad[0]])
            task = tasks[k] if tasks else {key: v[k] for key, v in columns.items()}
            raise ValueError(
                f"the start {', '.join(f'{key}={v!r}' for key, v in task.items() if 'swing' in key)} has a "
                f"swing amplitude of {math.degrees(amp):.4g} deg; it must be below the task's swing_limit "
                f"({math.degrees(self.task.swing_limit):.4g} deg)"
            )
        self.state[rows], self.target[rows] = state, target
        self.hold_time[rows] = columns.get("move_time", np.inf)
        self.steps[rows] = 0
        sig = self.signals_of(state, target, self.steps[rows], amplitude, rows)
        settled = self.task.in_settled_set(
            sig["position_error"], sig["trolley_speed"], sig["swing_amplitude"]
        )
        self.settled_steps[rows] = np.where(settled, 0, -1)
        self.phi[rows] = self._potential(sig, plant.rope_length(state))
        if self.conditions is not None:
            self.conditions.start_rows(rows, self.true_observation(rows))

    def _update_settling(self, idx: NDArray[np.int64], sig: dict[str, NDArray]) -> None:
        settled = self.task.in_settled_set(
            sig["position_error"][idx], sig["trolley_speed"][idx], sig["swing_amplitude"][idx]
        )
        self.settled_steps[idx] = np.where(settled, self.settled_steps[idx] + 1, -1)

    def step(self, u: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray, dict[str, NDArray]]:
        """Advance all cranes by one control period under normalized actions ``u``
        (n, action_dim). Returns reward, terminated, truncated and per-crane info arrays.

        A crane whose swing reaches the task's ``swing_limit``, or whose trolley runs
        farther than the rail's ``max_distance`` from the target, terminates with the
        terminal cost of :mod:`crane_gym.reward` (``info["termination"]`` says why an
        episode ended: ``"settled"``, ``"swing_limit"`` or ``"travel_limit"``; empty while
        it runs).

        Raises
        ------
        SimulationDivergedError
            Only when the integration failed: a state that is not finite, that jumped past
            the model's range in one step (the swing limit lies well inside it), or that
            MuJoCo found unstable.
        """
        cond = self.conditions
        if cond is not None:
            u = cond.before_step(self, u)
        if self.fast is None:
            result = self.step_reference(u)
            if cond is not None:
                cond.after_step(self.true_observation())
            return result
        fast = self.fast
        code = fast(self, u)
        if code != OK:
            self._fast_failed(code, u)
        if cond is not None:
            cond.after_step(fast.obs)
        out = fast.out
        info = {}
        for name, row in _INFO_ROWS:
            if name == "termination":
                info[name] = _TERMINATION_ARRAY[out[row].astype(np.intp)]
            elif name in FLAG_FIELDS:
                info[name] = out[row] != 0.0
            else:
                info[name] = out[row].copy()
        return out[0].copy(), out[1] != 0.0, out[2] != 0.0, info

    def step_one(self, u: NDArray[np.float64]) -> tuple[NDArray, float, bool, bool, dict[str, Any]]:
        """:meth:`step` of a one-crane core (``u`` of shape (1, axes)) as the single env
        returns it: observation, reward, terminated, truncated and info of plain Python
        values."""
        fast = self.fast
        if fast is None:
            reward, terminated, truncated, info = self.step(u)
            info = {k: (v[0].item() if isinstance(v[0], np.generic) else v[0]) for k, v in info.items()}
            return self.observe()[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info
        cond = self.conditions
        if cond is not None:
            u = cond.before_step(self, u)
        code = fast(self, u)
        if code != OK:
            self._fast_failed(code, u)
        if cond is not None:
            cond.after_step(fast.obs)
        v = fast.out[:, 0].tolist()
        info = _info_of_one(v)
        obs = fast.obs[0] if cond is None else cond.measured[0]
        return obs.copy(), v[0], v[1] != 0.0, v[2] != 0.0, info

    def _fast_failed(self, code: int, u: NDArray) -> None:
        if code == BAD_ACTION:
            raise ValueError(f"action must be finite, got {u.tolist()}")
        self._diverged(code, self.fast.bad.copy(), u)

    def _diverged(self, i: int, new: NDArray, u: NDArray) -> None:
        unstable = (
            "; MuJoCo reported the step unstable" if getattr(self.integrator, "unstable", False) else ""
        )
        raise SimulationDivergedError(
            f"simulation diverged at step {int(self.steps[i]) + 1} of crane {i}: state "
            f"{dict(zip(self.state_names, self.state[i].tolist()))} became "
            f"{new.tolist()} under action {u[i].tolist()} (finite with {self.plant.model_range} "
            f"allowed{unstable}"
            f"); try a shorter dt or more substeps (now {self.substeps})"
        )

    def step_reference(self, u: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray, dict[str, NDArray]]:
        """:meth:`step` by the numpy reference: the definition the compiled step is held to."""
        new = self.integrator.advance(self, self.state, self.command(u), self._force())
        bad = ~np.all(np.isfinite(new), axis=1)
        plant = self.truth()
        amplitude = plant.swing_amplitude(np.where(bad[:, None], 0.0, new) if bad.any() else new)
        # A step cannot carry a resolved swing from below the swing limit to beyond the
        # model's range: a state out there is a blown-up step.
        bad |= plant.out_of_model(new, self.dt, amplitude=amplitude)
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            self._diverged(i, new[i], u)
        self.state = new
        self.steps += 1
        # One evaluation of the signals serves the limits, settling, reward and info.
        sig = self.signals(amplitude)
        self._update_settling(np.arange(self.n), sig)
        phi = self._potential(sig)
        progress = phi - self.phi
        self.phi[:] = phi
        settled = self.settled_steps >= self.hold_steps
        swing = sig["swing_amplitude"] >= self.task.swing_limit
        travel = sig["position_error"] > self.task.max_distance
        limit = swing | travel
        terminal = np.zeros(self.n)
        if limit.any():
            # The potential falls to the floor and the rest of the time limit is charged.
            rest = (self.max_steps - self.steps) * self.dt
            terminal = np.where(limit, self.potential_floor - phi - rest, 0.0)
        reward = progress - self.dt + terminal
        terminated = settled | limit
        truncated = (self.steps >= self.max_steps) & ~terminated
        termination = np.full(self.n, "", dtype=TERMINATION_DTYPE)
        if terminated.any():
            termination = np.select([swing, travel, settled], TERMINATIONS, termination)
        values = {
            **sig,
            "settled": self.settled_steps >= 0,
            "reward_time": np.full(self.n, -self.dt),
            "reward_progress": progress,
            "reward_terminal": terminal,
            "termination": termination,
            "is_success": settled & ~limit,
        }
        return reward, terminated, truncated, {name: values[name] for name in INFO_FIELDS}
