r"""The conditions of one batched core at run time (:class:`ConditionsLayer`): what they
draw at each reset and each step, and where they plug into the step::

    action --drive lag (delay, rate limit)--> core's drives --plant + wind + pushes (external force)-->
    true state --> reward, settling      true observation --sensor (noise, dead band, quantization,
    delay, saturation) + observe=[names]--> observation

Every draw comes from the crane's own generator (the single env's ``np_random``; a
vector env's sub-env generator): one call per crane at each reset, and the steps' noise in
blocks of :data:`BLOCK` periods per call (a new block at the first step of each episode),
so a vector env and single envs seeded alike stay identical.

The draws and the resets are Python; each step's arithmetic (the drive's queue and rate
limit, the gust, the drag at the payload's velocity, the pushes, the sensor's pipeline) is
compiled (:mod:`crane_gym.fast.conditions`), two calls around the plant's kernel, with the
same operations in the same order on the same draws as the numpy layer it replaced (the
golden trajectories of the robust ids replay bit for bit).
"""

from __future__ import annotations

import copy
import itertools
import math
from types import SimpleNamespace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from crane_gym.conditions.spec import AIR_DENSITY, Conditions
from crane_gym.fast import conditions as compiled

#: The sensor kinds (:data:`crane_gym.models.plant.SENSOR_KINDS`, declared per observation
#: entry by each plant's ``observation_sensors``) each part of the sensor acts on.
ANGLES = ("angle",)
RATES = ("rate",)
POSITIONS = ("position", "length_error")
SPEEDS = ("speed",)
#: Kinds that carry the rope length's measurement, and so its error.
LENGTH_READINGS = ("rope_length", "length_error")


#: Periods of noise a crane draws from its generator in one call.
BLOCK = 64
#: Standard deviations of a sensor's noise the observation space leaves room for.
MARGIN_SIGMAS = 5.0


def aliases(plant: Any) -> dict[str, tuple[str, ...]]:
    """Plain names ``observe`` accepts besides the observation's own, each standing for the
    entries of every trolley axis: ``error``, ``trolley_speed``, ``swing_angle`` and
    ``swing_rate``."""
    axes = plant.trolley_observations
    return {
        alias: tuple(axis[k] for axis in axes)
        for k, alias in enumerate(("error", "trolley_speed", "swing_angle", "swing_rate"))
        if axes
    }


def _columns(sensors: tuple[str, ...], kinds: tuple[str, ...]) -> NDArray[np.intp]:
    """The observation's columns whose sensor kind is one of ``kinds``."""
    return np.array([k for k, kind in enumerate(sensors) if kind in kinds], dtype=np.intp)


class ConditionsLayer:
    """The conditions of ``core`` (a :class:`~crane_gym.envs.transfer_core.TransferCore`):
    per-crane truth parameters, wind gusts, pushes, the drive's action queue and the
    sensor's state. Built by :meth:`TransferCore.set_conditions`.

    Attributes
    ----------
    spec : Conditions
    plants : list of Plant or None
        Each crane's true plant (randomized per episode), ``None`` without ``randomize``.
    corners : list of Plant
        The plant at every corner of the randomized ranges (the nominal plant alone
        without ``randomize``): what the core's substeps, checks and bounds must cover.
    draws : dict of str to ndarray
        Each randomized parameter's value per crane (the truth of the present episode).
    """

    def __init__(self, spec: Conditions, core: Any) -> None:
        self.spec = spec
        n = core.n
        self.n = n
        self.nominal = core.plant
        self.rngs: list[np.random.Generator | None] = [None] * n
        self.plants: list[Any] | None = [core.plant] * n if spec.randomize else None
        names = list(spec.randomize)
        params = core.plant.params
        for name in names:
            if not hasattr(params, name):
                raise ValueError(
                    f"conditions randomize names {name!r}, which {type(params).__name__} does not have"
                )
        self.draws = {name: np.full(n, float(getattr(params, name))) for name in names}
        corners = []
        for combo in itertools.product(*(spec.randomize[k] for k in names)):
            try:
                corners.append(core.plant.with_params(params.replace(**dict(zip(names, combo)))))
            except ValueError as exc:
                raise ValueError(f"conditions randomize range {spec.randomize}: {exc}") from None
        self.corners = corners or [core.plant]
        wind = spec.wind
        if (wind is not None or spec.push is not None) and core.plant.kind not in ("1d", "2d", "hoist"):
            raise ValueError(
                f"wind and pushes are modelled on the trolley cranes (1D, 2D, hoisting), not on "
                f"{type(core.plant).__name__}: leave out conditions 'wind' and 'push'"
            )
        if wind is not None or spec.push is not None:
            try:
                core.plant.payload_velocity(core.state[:1])
            except NotImplementedError:
                raise ValueError(
                    f"wind and pushes need the payload's velocity, which {type(core.plant).__name__} "
                    f"does not give"
                ) from None
        self.planar = "y" not in core.plant.axes
        self.gust = np.zeros(n)
        self.gust_decay = math.exp(-core.dt / wind.gust_time) if wind is not None else 0.0
        # Normals drawn per crane per step: the gust, two for a push, one per noisy entry.
        self._step_draws = (1 if wind is not None and wind.gust > 0 else 0) + (2 if spec.push else 0)
        self.action_dim = core.action_dim
        drive = spec.drive
        depth = (drive.delay if drive else 0) + 1
        self.actions = np.zeros((depth, n, core.action_dim))
        self.applied = np.zeros((n, core.action_dim))
        self._active = np.ones(n, dtype=bool)
        self._idle = np.zeros(0, dtype=np.intp)
        self._setup_sensor(core)
        self._setup_compiled(core)

    @property
    def idle(self) -> NDArray[np.intp]:
        """Cranes whose step is thrown away (a vector env's rows that reset this step):
        their conditions do not advance and draw nothing."""
        return self._idle

    @idle.setter
    def idle(self, rows: NDArray[np.intp]) -> None:
        self._idle = np.asarray(rows, dtype=np.intp)
        self._active[:] = True
        self._active[self._idle] = False

    # -- the compiled step's settings (crane_gym.fast.conditions) ---------------------------------
    def _setup_compiled(self, core: Any) -> None:
        spec, n = self.spec, self.n
        wind, push, drive = spec.wind, spec.push, spec.drive
        pushes = push is not None and push.rate > 0 and push.impulse > 0
        self._pushing = pushes
        values = dict.fromkeys(compiled.SETTINGS, 0.0)
        if drive is not None:
            values.update(has_drive=1.0, delay=float(drive.delay), rate_step=drive.rate_limit * core.dt)
        if wind is not None:
            a = self.gust_decay
            values.update(
                wind=1.0,
                gust_on=float(wind.gust > 0),
                gust_decay=a,
                gust_scale=wind.gust * math.sqrt(1.0 - a * a),
                wind_speed=wind.speed,
                wind_cos=math.cos(wind.direction),
                wind_sin=0.0 if self.planar else math.sin(wind.direction),
                drag=0.5 * AIR_DENSITY * wind.drag_area,
            )
        if pushes:
            values.update(
                push=1.0, push_chance=1.0 - math.exp(-push.rate * core.dt), push_force=push.impulse / core.dt
            )
        kind = self.nominal.velocity_layout
        if self.plants is not None and not self.nominal.velocity_by_rope_length:
            kind = "given"
        self._velocity_kind = kind
        self._given_velocity = kind == "given" and wind is not None
        values.update(
            planar=float(self.planar),
            velocity=float(compiled.VELOCITY_KINDS.index(kind)),
            forces=float(wind is not None or spec.push is not None),
        )
        self._settings = np.array([values[k] for k in compiled.SETTINGS])
        length = getattr(self.nominal.params, "rope_length", math.nan)
        self._lengths = self.draws.get("rope_length", np.full(n, float(length)))
        self._velocity = np.zeros((n, 3))
        self._z = np.zeros((n, self._step_draws + self.sensor_draws))
        self._pushes = np.zeros((n, BLOCK, 3))
        self._u = np.zeros((n, self.action_dim))
        self._select = np.arange(len(self.full_names)) if self.select is None else self.select
        self._reading = np.zeros(len(self.full_names))
        self._half_jump, self._half_band = 0.5 * self.jump, 0.5 * self.band

    # -- the sensor's layout ---------------------------------------------------------------------
    def _setup_sensor(self, core: Any) -> None:
        full = core.observation_names
        self.full_names = full
        # Which sensor measures each entry, as the plant declares it (an undeclared entry is
        # an error, not an entry without noise).
        kinds = tuple(core.plant.sensor_kind(name) for name in full)
        sensor = self.spec.sensor
        noise = []
        if sensor is not None:
            for group, sigma in (
                (ANGLES, math.radians(sensor.angle_noise)),
                (RATES, math.radians(sensor.rate_noise)),
                (POSITIONS, sensor.position_noise),
                (SPEEDS, sensor.speed_noise),
            ):
                if sigma > 0:
                    noise += [(c, sigma) for c in _columns(kinds, group).tolist()]
        self.noise_cols = np.array([c for c, _ in noise], dtype=np.intp)
        #: How far beyond the true state's bounds a reading may lie (five standard
        #: deviations of its noise and error, a quantization step, half the jump); the observation
        #: space is widened by it and readings saturate at its edge.
        self.margin = np.zeros(len(full))
        self.noise_sigma = np.array([s for _, s in noise])
        self.angle_cols = _columns(kinds, ANGLES)
        self.length_cols = _columns(kinds, LENGTH_READINGS)
        self.band = math.radians(sensor.angle_deadband) if sensor else 0.0
        self.quantum = math.radians(sensor.angle_quantization) if sensor else 0.0
        self.jump = math.radians(sensor.angle_jump) if sensor else 0.0
        self.length_sigma = sensor.rope_length_error if sensor else 0.0
        for c, sigma in noise:
            self.margin[c] += MARGIN_SIGMAS * sigma
        self.margin[self.length_cols] += MARGIN_SIGMAS * self.length_sigma
        self.margin[self.angle_cols] += self.quantum + 0.5 * self.jump
        self.bias = np.zeros(self.n)
        self.held = np.zeros((self.n, len(self.angle_cols)))
        depth = (sensor.delay if sensor else 0) + 1
        self.readings = np.zeros((depth, self.n, len(full)))
        self.sensor_draws = len(noise)
        count = self._step_draws + self.sensor_draws
        self._block = np.zeros((self.n, BLOCK, count))
        self._used = np.full(self.n, BLOCK)
        self.high = core.observation_bounds(full=True)
        observe = self.spec.observe
        if observe is None:
            self.select = None
            self.names = full
        else:
            table = aliases(core.plant)
            picked: list[str] = []
            for name in observe:
                if name in full:
                    picked.append(name)
                elif name in table:
                    picked.extend(table[name])
                else:
                    allowed = ", ".join((*full, *table))
                    raise ValueError(
                        f"conditions observe names {name!r}, which this env does not observe; "
                        f"allowed: {allowed}"
                    )
            if len(set(picked)) != len(picked):
                raise ValueError(f"conditions observe names a quantity twice: {observe} -> {picked}")
            self.names = tuple(picked)
            self.select = np.array([full.index(n) for n in picked], dtype=np.intp)
        self.measured = np.zeros((self.n, len(self.names)), dtype=np.float32)

    # -- resets ------------------------------------------------------------------------------------
    def reset_rows(self, core: Any, rows: NDArray, rngs: list[np.random.Generator]) -> dict[str, NDArray]:
        """Draw the new episodes' conditions for ``rows`` (after their tasks, from the same
        generators): the randomized parameters, the gust's start and the rope length's
        error. Returns the draws, in columns, for the reset info."""
        spec = self.spec
        names = list(spec.randomize)
        k = len(rows)
        lows = np.array([spec.randomize[n][0] for n in names])
        highs = np.array([spec.randomize[n][1] for n in names])
        gust = spec.wind is not None and spec.wind.gust > 0
        extra = int(gust) + int(self.length_sigma > 0)
        u = np.zeros((k, len(names)))
        z = np.zeros((k, extra))
        for j, (row, rng) in enumerate(zip(rows.tolist(), rngs)):
            self.rngs[row] = rng
            if names:
                u[j] = rng.random(len(names))
            if extra:
                z[j] = rng.standard_normal(extra)
        out: dict[str, NDArray] = {}
        if names:
            values = lows + (highs - lows) * u
            for c, name in enumerate(names):
                self.draws[name][rows] = values[:, c]
                out[name] = values[:, c].copy()
            plants = [self.nominal.with_params(self._params_at(dict(zip(names, v)))) for v in values.tolist()]
            for row, plant in zip(rows.tolist(), plants):
                self.plants[row] = plant
            if core.fast is not None:
                views = [
                    SimpleNamespace(
                        params=p.params, plant=p, drives=core.drives, dt=core.dt, substeps=core.substeps
                    )
                    for p in plants
                ]
                core.fast.vary(core, rows, views)
        col = 0
        if gust:
            self.gust[rows] = spec.wind.gust * z[:, col]
            col += 1
        else:
            self.gust[rows] = 0.0
        if self.length_sigma > 0:
            self.bias[rows] = self.length_sigma * z[:, col]
            out["rope_length_error"] = self.bias[rows].copy()
        self.actions[:, rows] = 0.0
        self.applied[rows] = 0.0
        self._used[rows] = BLOCK  # the new episode's first step draws a fresh block
        core.external_force[rows] = 0.0
        return out

    def _params_at(self, values: dict[str, float]) -> Any:
        """The nominal parameters with the drawn ``values``, which lie in the box whose
        corners were validated when the conditions were built (:attr:`corners`). Every check
        of a real-valued parameter is linear in the parameters (a bound on one, an order
        between two, the path's shortest string), so it holds inside the box where it holds
        at the corners: the copy skips the checks, which cost more than the rest of a reset.
        An integer field drawn goes through them."""
        nominal = self.nominal.params
        if not all(isinstance(getattr(nominal, name), float) for name in values):
            return nominal.replace(**values)  # an integer field (a sign, a count): checked
        params = copy.copy(nominal)
        for name, value in values.items():
            object.__setattr__(params, name, value)
        return params

    def start_rows(self, rows: NDArray, true_obs: NDArray) -> None:
        """The sensor's state for cranes just reset, from their true observations (the
        first reading: no noise, the dead band centred, every delayed slot filled)."""
        reading = np.asarray(true_obs, dtype=np.float64).copy()
        if self.length_cols.size:
            reading[:, self.length_cols] += self.bias[rows, None]
        self._jump(reading)
        self.held[rows] = reading[:, self.angle_cols]
        reading = self._finish(reading)
        self.readings[:, rows] = reading
        self._publish(rows)

    # -- the step ----------------------------------------------------------------------------------
    def before_step(self, core: Any, u: NDArray) -> NDArray:
        """The actions the drives get (delayed, rate limited), and the external force of
        this period (wind, pushes) set on the core; takes this step's noise
        (:func:`crane_gym.fast.conditions.before`)."""
        if self._given_velocity:
            self._velocity[:] = self.truth_payload_velocity(core)
        while True:
            code = compiled.before(
                u,
                self._active,
                self._used,
                self._block,
                self._pushes,
                self._z,
                self._settings,
                self.actions,
                self.applied,
                self._u,
                self.gust,
                core.state,
                self._lengths,
                self._velocity,
                core.external_force,
            )
            if code != compiled.NEED_BLOCK:
                break
            self._refill(np.flatnonzero(self._active & (self._used >= BLOCK)))
        if code == compiled.BAD_ACTION:
            raise ValueError(f"action must be finite, got {np.asarray(u).tolist()}")
        return self._u

    def _refill(self, rows: NDArray[np.intp]) -> None:
        """A new block of normals for each crane of ``rows``, from its generator, with the
        pushes' probabilities and directions computed from them."""
        count = self._step_draws + self.sensor_draws
        for row in rows.tolist():
            self._block[row] = self.rngs[row].standard_normal((BLOCK, count))
        self._used[rows] = 0
        if self._pushing:
            col = int(self.spec.wind is not None and self.spec.wind.gust > 0)
            pushes = np.zeros((len(rows), BLOCK, 3))
            pushes[:, :, 0] = ndtr(self._block[rows, :, col])
            if self.planar:
                pushes[:, :, 1] = np.where(ndtr(self._block[rows, :, col + 1]) < 0.5, -1.0, 1.0)
            else:
                angle = 2.0 * math.pi * ndtr(self._block[rows, :, col + 1])
                pushes[:, :, 1] = np.cos(angle)
                pushes[:, :, 2] = np.sin(angle)
            self._pushes[rows] = pushes

    def truth_payload_velocity(self, core: Any) -> NDArray:
        """Each payload's velocity on its true plant, (n, 3) [m/s]: as one array with the
        rope lengths drawn per crane where that is all a draw changes in it
        (:attr:`~crane_gym.models.plant.Plant.velocity_by_rope_length`), else crane by crane."""
        if self.plants is None or self.nominal.velocity_by_rope_length:
            return self.nominal.payload_velocity(core.state, self.draws.get("rope_length"))
        return self.truth_plant().payload_velocity(core.state)

    def after_step(self, true_obs: NDArray) -> None:
        """The sensor reads this period's true observations (n, full layout)
        (:func:`crane_gym.fast.conditions.after`)."""
        compiled.after(
            np.asarray(true_obs, dtype=np.float32),
            self._active,
            self._z,
            self._step_draws,
            self.noise_cols,
            self.noise_sigma,
            self.length_cols,
            self.bias,
            self.angle_cols,
            self._half_jump,
            self._half_band,
            self.held,
            self.quantum,
            self.high,
            self.readings,
            self._select,
            self.measured,
            self._reading,
        )

    def _jump(self, reading: NDArray) -> None:
        if self.jump > 0 and self.angle_cols.size:
            angles = reading[:, self.angle_cols]
            reading[:, self.angle_cols] = angles + 0.5 * self.jump * np.sign(angles)

    def _finish(self, reading: NDArray) -> NDArray:
        if self.quantum > 0 and self.angle_cols.size:
            reading[:, self.angle_cols] = np.round(reading[:, self.angle_cols] / self.quantum) * self.quantum
        return np.clip(reading, -self.high, self.high)

    def _publish(self, rows: NDArray) -> None:
        shown = self.readings[-1, rows]
        if self.select is not None:
            shown = shown[:, self.select]
        self.measured[rows] = shown

    # -- what faces read ---------------------------------------------------------------------------
    def observation(self) -> NDArray[np.float32]:
        """The observations, (n, len(names)), float32."""
        return self.measured.copy()

    def truth_plant(self, rows: Any = None) -> Any:
        """The true plant of the cranes ``rows`` (all by default): the nominal one without
        ``randomize``, else :class:`~crane_gym.models.plant.RowPlants` of theirs."""
        if self.plants is None:
            return self.nominal
        from crane_gym.models.plant import RowPlants

        chosen = self.plants if rows is None else [self.plants[i] for i in np.atleast_1d(rows).tolist()]
        return chosen[0] if len(chosen) == 1 else RowPlants(chosen)
