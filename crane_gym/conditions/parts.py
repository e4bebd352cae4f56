r"""One object per operating condition at run time: its draws at each reset, its share of
each period's normals, its settings of the compiled step (:mod:`crane_gym.fast.conditions`)
and its state, in :data:`PARTS`, the registry :class:`~crane_gym.conditions.layer.ConditionsLayer`
loops over.

The registry's order is the order of the draws: at each reset a crane's generator gives the
parts' uniforms in one call and then their normals in one call, each part taking its
columns in turn; each block of :data:`BLOCK` periods holds the
parts' normals per period in the same order. So a vector env and single envs seeded alike
stay identical, and the robust ids' golden trajectories replay bit for bit.

A new disturbance is its spec (a dataclass of :mod:`crane_gym.conditions.spec`), a
:class:`Part` here with its line in :data:`PARTS`, and its arithmetic in the compiled
:func:`~crane_gym.fast.conditions.before` or :func:`~crane_gym.fast.conditions.after`.
"""

from __future__ import annotations

import copy
import itertools
import math
from types import SimpleNamespace
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from crane_gym.conditions.spec import AIR_DENSITY, Conditions

#: The sensor kinds (:data:`crane_gym.models.plant.SENSOR_KINDS`, declared per observation
#: entry by each plant's ``observation_sensors``) each part of the sensor acts on.
ANGLES = ("angle",)
RATES = ("rate",)
POSITIONS = ("position", "length_error")
SPEEDS = ("speed",)
#: Kinds that carry the rope length's measurement, and so its error.
LENGTH_READINGS = ("rope_length", "length_error")
#: Standard deviations of a sensor's noise the observation space leaves room for.
MARGIN_SIGMAS = 5.0
#: Periods of noise a crane draws from its generator in one call.
BLOCK = 64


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


class Part:
    """One condition of a :class:`~crane_gym.conditions.layer.ConditionsLayer`; its spec
    may be absent, and then it draws nothing and sets nothing.

    Attributes
    ----------
    reset_uniforms, reset_normals : int
        Uniform and normal draws per crane at each reset.
    step_normals : int
        Normals per crane per period (its columns of the noise block).
    first : int
        Its first column among the period's normals (set by the layer).
    """

    reset_uniforms: int = 0
    reset_normals: int = 0
    step_normals: int = 0
    first: int = 0
    #: Whether it acts through the external force on the payload.
    forces: ClassVar[bool] = False

    def __init__(self, spec: Conditions, core: Any) -> None:
        self.n = core.n

    def settings(self, core: Any) -> dict[str, float]:
        """Its entries of :data:`crane_gym.fast.conditions.SETTINGS`."""
        return {}

    def reset(self, core: Any, rows: NDArray, uniforms: NDArray, normals: NDArray, info: dict) -> None:
        """New episodes of the cranes ``rows``: their ``uniforms`` and ``normals`` (its
        columns, one row per crane), what the reset info shows added to ``info``."""

    def refill(self, rows: NDArray, block: NDArray) -> None:
        """A new block of normals ``block`` (rows, BLOCK, all parts' columns) for ``rows``."""


class Randomized(Part):
    """``randomize``: physical parameters drawn uniformly per episode, each crane's true
    plant built from them (its parameter row in the compiled step).

    Attributes
    ----------
    plants : list of Plant or None
        Each crane's true plant, ``None`` without ``randomize``.
    corners : list of Plant
        The plant at every corner of the ranges (the nominal plant alone without
        ``randomize``): what the core's substeps, checks and bounds must cover.
    draws : dict of str to ndarray
        Each randomized parameter's value per crane (the present episode's truth).
    """

    def __init__(self, spec: Conditions, core: Any) -> None:
        super().__init__(spec, core)
        self.ranges = spec.randomize
        self.nominal = core.plant
        names = list(spec.randomize)
        params = core.plant.params
        for name in names:
            if not hasattr(params, name):
                raise ValueError(
                    f"conditions randomize names {name!r}, which {type(params).__name__} does not have"
                )
        self.names = names
        self.reset_uniforms = len(names)
        self.plants: list[Any] | None = [core.plant] * self.n if names else None
        self.draws = {name: np.full(self.n, float(getattr(params, name))) for name in names}
        corners = []
        for combo in itertools.product(*(spec.randomize[k] for k in names)):
            try:
                corners.append(core.plant.with_params(params.replace(**dict(zip(names, combo)))))
            except ValueError as exc:
                raise ValueError(f"conditions randomize range {spec.randomize}: {exc}") from None
        self.corners = corners or [core.plant]

    def reset(self, core: Any, rows: NDArray, uniforms: NDArray, normals: NDArray, info: dict) -> None:
        if not self.names:
            return
        lows = np.array([self.ranges[n][0] for n in self.names])
        highs = np.array([self.ranges[n][1] for n in self.names])
        values = lows + (highs - lows) * uniforms
        for c, name in enumerate(self.names):
            self.draws[name][rows] = values[:, c]
            info[name] = values[:, c].copy()
        plants = [
            self.nominal.with_params(self._params_at(dict(zip(self.names, v)))) for v in values.tolist()
        ]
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

    def stacked(self, rows: Any) -> Any:
        """The nominal plant with each drawn parameter an array of the cranes ``rows``' draws
        (:attr:`~crane_gym.models.plant.Plant.row_methods` take it for all of them at once),
        or ``None`` where its class lists no such method."""
        if not type(self.nominal).row_methods:
            return None
        params = copy.copy(self.nominal.params)
        for name in self.names:
            object.__setattr__(params, name, self.draws[name][rows])
        return self.nominal.with_params(params)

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


class Lag(Part):
    """``drive``: the action delayed by whole periods through a queue and rate limited
    (:attr:`applied`, the actions the drives got last)."""

    def __init__(self, spec: Conditions, core: Any) -> None:
        super().__init__(spec, core)
        self.spec = spec.drive
        depth = (self.spec.delay if self.spec else 0) + 1
        self.actions = np.zeros((depth, self.n, core.action_dim))
        self.applied = np.zeros((self.n, core.action_dim))

    def settings(self, core: Any) -> dict[str, float]:
        d = self.spec
        if d is None:
            return {}
        return {"has_drive": 1.0, "delay": float(d.delay), "rate_step": d.rate_limit * core.dt}

    def reset(self, core: Any, rows: NDArray, uniforms: NDArray, normals: NDArray, info: dict) -> None:
        self.actions[:, rows] = 0.0
        self.applied[rows] = 0.0


class Gusty(Part):
    """``wind``: the drag of a steady wind plus an Ornstein-Uhlenbeck gust (its state
    :attr:`gust` per crane, stationary from the episode's start) at the payload's velocity."""

    forces = True

    def __init__(self, spec: Conditions, core: Any) -> None:
        super().__init__(spec, core)
        self.spec = wind = spec.wind
        self.gust = np.zeros(self.n)
        self.decay = math.exp(-core.dt / wind.gust_time) if wind is not None else 0.0
        gusts = wind is not None and wind.gust > 0
        self.reset_normals = self.step_normals = int(gusts)

    def settings(self, core: Any) -> dict[str, float]:
        wind = self.spec
        if wind is None:
            return {}
        a = self.decay
        planar = "y" not in core.plant.axes
        return {
            "wind": 1.0,
            "gust_on": float(wind.gust > 0),
            "gust_decay": a,
            "gust_scale": wind.gust * math.sqrt(1.0 - a * a),
            "wind_speed": wind.speed,
            "wind_cos": math.cos(wind.direction),
            "wind_sin": 0.0 if planar else math.sin(wind.direction),
            "drag": 0.5 * AIR_DENSITY * wind.drag_area,
        }

    def reset(self, core: Any, rows: NDArray, uniforms: NDArray, normals: NDArray, info: dict) -> None:
        self.gust[rows] = self.spec.gust * normals[:, 0] if self.reset_normals else 0.0


class Pushes(Part):
    """``push``: impulses on the payload at Poisson times, in a random horizontal direction;
    each block's probabilities and directions (:attr:`table`, (n, BLOCK, 3)) computed from
    its two normals per period when the block is drawn."""

    forces = True

    def __init__(self, spec: Conditions, core: Any) -> None:
        super().__init__(spec, core)
        self.spec = push = spec.push
        self.on = push is not None and push.rate > 0 and push.impulse > 0
        self.step_normals = 2 if push is not None else 0
        self.planar = "y" not in core.plant.axes
        self.table = np.zeros((self.n, BLOCK, 3))

    def settings(self, core: Any) -> dict[str, float]:
        if not self.on:
            return {}
        p = self.spec
        return {
            "push": 1.0,
            "push_chance": 1.0 - math.exp(-p.rate * core.dt),
            "push_force": p.impulse / core.dt,
        }

    def refill(self, rows: NDArray, block: NDArray) -> None:
        if not self.on:
            return
        col = self.first
        pushes = np.zeros((len(rows), block.shape[1], 3))
        pushes[:, :, 0] = ndtr(block[:, :, col])
        if self.planar:
            pushes[:, :, 1] = np.where(ndtr(block[:, :, col + 1]) < 0.5, -1.0, 1.0)
        else:
            angle = 2.0 * math.pi * ndtr(block[:, :, col + 1])
            pushes[:, :, 1] = np.cos(angle)
            pushes[:, :, 2] = np.sin(angle)
        self.table[rows] = pushes


class Reading(Part):
    """``sensor`` and ``observe``: what the observation shows. The true observation (the
    full layout) read with noise per entry by its sensor kind, the rope length's error
    (drawn per episode), the angles' jump, dead band with hysteresis and quantization, the
    bounds, the delay (:attr:`readings`, a queue); then the observed entries (:attr:`select`).

    Attributes
    ----------
    names : tuple of str
        The observation's entries.
    margin : ndarray
        How far beyond the true state's bounds a reading may lie (five standard deviations
        of its noise and error, a quantization step, half the jump), per entry of the full
        layout; the observation space is widened by it and readings saturate at its edge.
    """

    def __init__(self, spec: Conditions, core: Any) -> None:
        super().__init__(spec, core)
        full = core.observation_names
        self.full_names = full
        # Which sensor measures each entry, as the plant declares it (an undeclared entry is
        # an error, not an entry without noise).
        kinds = tuple(core.plant.sensor_kind(name) for name in full)
        sensor = spec.sensor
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
        self.noise_sigma = np.array([s for _, s in noise])
        self.step_normals = len(noise)
        self.angle_cols = _columns(kinds, ANGLES)
        self.length_cols = _columns(kinds, LENGTH_READINGS)
        self.band = math.radians(sensor.angle_deadband) if sensor else 0.0
        self.quantum = math.radians(sensor.angle_quantization) if sensor else 0.0
        self.jump = math.radians(sensor.angle_jump) if sensor else 0.0
        self.length_sigma = sensor.rope_length_error if sensor else 0.0
        self.reset_normals = int(self.length_sigma > 0)
        self.margin = np.zeros(len(full))
        for c, sigma in noise:
            self.margin[c] += MARGIN_SIGMAS * sigma
        self.margin[self.length_cols] += MARGIN_SIGMAS * self.length_sigma
        self.margin[self.angle_cols] += self.quantum + 0.5 * self.jump
        self.bias = np.zeros(self.n)
        self.held = np.zeros((self.n, len(self.angle_cols)))
        depth = (sensor.delay if sensor else 0) + 1
        self.readings = np.zeros((depth, self.n, len(full)))
        self.high = core.observation_bounds(full=True)
        self._select(spec.observe, core)
        self.measured = np.zeros((self.n, len(self.names)), dtype=np.float32)
        self.picked = np.arange(len(full)) if self.select is None else self.select
        self.work = np.zeros(len(full))

    def _select(self, observe: tuple[str, ...] | None, core: Any) -> None:
        full = self.full_names
        if observe is None:
            self.select, self.names = None, full
            return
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
                    f"conditions observe names {name!r}, which this env does not observe; allowed: {allowed}"
                )
        if len(set(picked)) != len(picked):
            raise ValueError(f"conditions observe names a quantity twice: {observe} -> {picked}")
        self.names = tuple(picked)
        self.select = np.array([full.index(n) for n in picked], dtype=np.intp)

    def reset(self, core: Any, rows: NDArray, uniforms: NDArray, normals: NDArray, info: dict) -> None:
        if self.reset_normals:
            self.bias[rows] = self.length_sigma * normals[:, 0]
            info["rope_length_error"] = self.bias[rows].copy()

    def start(self, rows: NDArray, true_obs: NDArray) -> None:
        """The sensor's state for cranes just reset, from their true observations (the
        first reading: no noise, the dead band centred, every delayed slot filled)."""
        reading = np.asarray(true_obs, dtype=np.float64).copy()
        if self.length_cols.size:
            reading[:, self.length_cols] += self.bias[rows, None]
        angles = self.angle_cols
        if self.jump > 0 and angles.size:
            reading[:, angles] = reading[:, angles] + 0.5 * self.jump * np.sign(reading[:, angles])
        self.held[rows] = reading[:, angles]
        if self.quantum > 0 and angles.size:
            reading[:, angles] = np.round(reading[:, angles] / self.quantum) * self.quantum
        self.readings[:, rows] = np.clip(reading, -self.high, self.high)
        shown = self.readings[-1, rows]
        self.measured[rows] = shown if self.select is None else shown[:, self.select]


#: The conditions, in the order of their draws.
PARTS: tuple[type[Part], ...] = (Randomized, Lag, Gusty, Pushes, Reading)
