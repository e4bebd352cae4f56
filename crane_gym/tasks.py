"""The rest-to-rest transfer task: what is sampled at reset and when the payload counts as
settled."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.checks import as_real, coerce_numbers, finite_real, real_pair

#: Reset options of the 1D transfer, with their units.
TRANSFER_OPTIONS = {
    "distance": "signed transfer distance of the trolley [m]",
    "initial_swing": "initial rope angle theta [rad]",
    "initial_swing_rate": "initial rope angle rate [rad/s]",
}


#: The default swing limit [rad]; its 30 deg below the model's 90 deg are what a drive may
#: change the swing by within one control period (an env whose drive can do more is refused).
DEFAULT_SWING_LIMIT = math.radians(60.0)


def _finite_float(name: str, value: Any) -> float:
    out = as_real(value)
    if out is None:
        raise ValueError(f"reset option {name!r} must be a number (a real, not a bool), got {value!r}")
    if not math.isfinite(out):
        raise ValueError(f"reset option {name!r} must be finite, got {value!r}")
    return out


def uniform_draws(rngs: list[np.random.Generator], count: int) -> NDArray[np.float64]:
    """``count`` doubles in [0, 1) from each generator, (len(rngs), count): what ``count``
    calls of ``rng.uniform`` or ``rng.random`` consume (``rng.uniform(lo, hi)`` is
    ``lo + (hi - lo) * rng.random()`` bit for bit), so a batch draw continues every
    generator exactly as one draw at a time does. The one step per generator: each sub-env
    has its own."""
    return np.array([rng.random(count) for rng in rngs]).reshape(len(rngs), count)


def _uniform(bounds: tuple[float, float], u: NDArray) -> NDArray:
    lo, hi = bounds
    return lo + (hi - lo) * u


def _distance(spec: TransferTask, u: NDArray | float) -> NDArray | float:
    """The distance magnitude [m] the task draws for the doubles ``u`` in [0, 1): uniform over
    ``distance_range``, ``lo + (hi - lo) u`` (bit for bit ``rng.uniform(lo, hi)``)."""
    return _uniform(spec.distance_range, u)


def check_options(options: Any, allowed: dict[str, str]) -> dict[str, Any]:
    """Reset options as a dict, refusing unknown keys with the allowed ones and their units."""
    options = {} if options is None else options
    if not isinstance(options, dict):
        raise TypeError(f"reset options must be a dict, got {type(options).__name__}")
    unknown = set(options) - set(allowed)
    if unknown:
        listed = ", ".join(f"{k} ({v})" for k, v in allowed.items())
        raise ValueError(f"unknown reset option(s) {sorted(unknown)}; allowed: {listed}")
    return options


@dataclass(frozen=True)
class TransferTask:
    """A rest-to-rest transfer of the payload over a distance.

    Parameters
    ----------
    distance_range : tuple of float
        Range of the transfer distance's magnitude [m] drawn at reset; the direction is
        drawn with equal probability.
    max_distance : float
        Largest distance a reset option may ask for [m] (the rail's usable length); a
        trolley that runs farther than this from the target ends the episode like a swing
        past ``swing_limit`` (``info["termination"] == "travel_limit"``).
    position_tolerance : float
        Settled: ``|trolley x - target| <=`` this [m].
    speed_tolerance : float
        Settled: ``|trolley speed| <=`` this [m/s].
    swing_tolerance : float
        Settled: swing amplitude ``<=`` this [rad] (0.5 deg).
    hold_time : float
        The settled conditions must hold this long before the episode terminates [s].
    time_limit : float
        The episode truncates at this time [s].
    swing_limit : float
        Safety limit on the swing amplitude [rad] (60 deg): a swing that reaches it ends the
        episode, terminated with ``info["termination"] == "swing_limit"`` and the terminal
        cost of :mod:`crane_gym.reward` (a start at or past it is refused). A drive that can
        change the swing by more than 90 deg minus the lower of this and 60 deg within one
        control period is refused when the env is made; a limit lifted above 60 deg keeps
        its guarantee only where the drive is gentler than that.
    """

    distance_range: tuple[float, float] = (0.5, 2.5)
    max_distance: float = 10.0
    position_tolerance: float = 0.01
    speed_tolerance: float = 0.01
    swing_tolerance: float = math.radians(0.5)
    hold_time: float = 1.0
    time_limit: float = 40.0
    swing_limit: float = DEFAULT_SWING_LIMIT

    def __post_init__(self) -> None:
        # Every setting is a finite real number, or a (low, high) pair of them for a range.
        coerce_numbers(self)
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name.endswith("_range"):
                object.__setattr__(self, f.name, real_pair(f.name, value, "task "))
            else:
                object.__setattr__(self, f.name, finite_real(f.name, value, "task "))
        lo, hi = self.distance_range
        if not (0.0 <= lo <= hi <= self.max_distance):
            raise ValueError(
                f"distance_range must satisfy 0 <= low <= high <= max_distance={self.max_distance}, "
                f"got {self.distance_range}"
            )
        for name in ("position_tolerance", "speed_tolerance", "swing_tolerance", "time_limit"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if not (math.isfinite(self.hold_time) and 0 <= self.hold_time < self.time_limit):
            raise ValueError(f"hold_time must be in [0, time_limit), got {self.hold_time!r}")
        if not (self.swing_tolerance < self.swing_limit < math.pi / 2):
            raise ValueError(
                f"swing_limit must lie between swing_tolerance={self.swing_tolerance!r} and pi/2 rad "
                f"(the rigid rope's range), got {self.swing_limit!r}"
            )

    def sample(self, rng: np.random.Generator, options: dict[str, Any] | None) -> dict[str, float]:
        """Draw a task; entries given in ``options`` replace the drawn ones.

        The draw always consumes the same random numbers, so an option never shifts the
        random stream of later resets.

        Parameters
        ----------
        rng : numpy.random.Generator
            The env's generator.
        options : dict or None
            ``reset``'s options: ``distance`` [m], ``initial_swing`` [rad],
            ``initial_swing_rate`` [rad/s].

        Returns
        -------
        dict of str to float
            ``distance``, ``initial_swing`` and ``initial_swing_rate``.

        Raises
        ------
        ValueError
            For an unknown option or a value outside the task's range.
        """
        options = check_options(options, TRANSFER_OPTIONS)
        magnitude = float(_distance(self, rng.random()))
        sign = 1.0 if rng.random() < 0.5 else -1.0
        task = {"distance": sign * magnitude, "initial_swing": 0.0, "initial_swing_rate": 0.0}
        for key, value in options.items():
            task[key] = _finite_float(key, value)
        if abs(task["distance"]) > self.max_distance:
            raise ValueError(
                f"reset option 'distance' must be within +-{self.max_distance} m, got {task['distance']}"
            )
        if abs(task["initial_swing"]) >= math.pi / 2:
            raise ValueError(
                f"reset option 'initial_swing' must be within (-pi/2, pi/2) rad, got {task['initial_swing']}"
            )
        return task

    def sample_rows(self, rngs: list[np.random.Generator]) -> dict[str, NDArray]:
        """Draw a task for each generator, without options, as columns (one array per
        entry, a row per generator): exactly what :meth:`sample` draws from each."""
        u = uniform_draws(rngs, 2)
        sign = np.where(u[:, 1] < 0.5, 1.0, -1.0)
        zeros = np.zeros(len(rngs))
        return {
            "distance": sign * _distance(self, u[:, 0]),
            "initial_swing": zeros,
            "initial_swing_rate": zeros.copy(),
        }

    def in_settled_set(
        self, position_error: ArrayLike, speed: ArrayLike, swing_amplitude: ArrayLike
    ) -> NDArray[np.bool_]:
        """Whether the payload is at rest at the target, elementwise."""
        return (
            (np.abs(position_error) <= self.position_tolerance)
            & (np.abs(speed) <= self.speed_tolerance)
            & (np.asarray(swing_amplitude) <= self.swing_tolerance)
        )


#: Reset options of the transfer in the plane, with their units.
PLANE_TRANSFER_OPTIONS = {
    "target": "(dx, dy) displacement of the trolley to the target [m]",
    "initial_swing": "(alpha, beta) initial swing angles [rad]",
    "initial_swing_rate": "(alpha_dot, beta_dot) initial swing rates [rad/s]",
}


def _finite_pair(name: str, value: Any) -> tuple[float, float]:
    raw = np.asarray(value) if not isinstance(value, str) else None
    if raw is None or raw.dtype.kind not in "iuf":
        raise ValueError(f"reset option {name!r} must be a pair of numbers, got {value!r}")
    pair = raw.astype(float)
    if pair.shape != (2,) or not np.all(np.isfinite(pair)):
        raise ValueError(f"reset option {name!r} must be a pair of finite numbers, got {value!r}")
    return float(pair[0]), float(pair[1])


@dataclass(frozen=True)
class PlaneTransferTask(TransferTask):
    """A rest-to-rest transfer in the horizontal plane (trolley and girder together).

    Same fields as :class:`TransferTask`; ``distance_range`` bounds the distance to the
    target, drawn in a uniformly random direction, and the tolerances apply to the
    distance, the speed and the swing amplitude over both axes.
    """

    def sample(self, rng: np.random.Generator, options: dict[str, Any] | None) -> dict[str, Any]:
        """Draw a task; entries given in ``options`` replace the drawn ones."""
        options = check_options(options, PLANE_TRANSFER_OPTIONS)
        radius = float(_distance(self, rng.random()))
        heading = rng.uniform(-math.pi, math.pi)
        task = {
            "target": (radius * math.cos(heading), radius * math.sin(heading)),
            "initial_swing": (0.0, 0.0),
            "initial_swing_rate": (0.0, 0.0),
        }
        for key, value in options.items():
            task[key] = _finite_pair(key, value)
        if math.hypot(*task["target"]) > self.max_distance:
            raise ValueError(
                f"reset option 'target' must be within {self.max_distance} m, got {task['target']}"
            )
        if max(abs(a) for a in task["initial_swing"]) >= math.pi / 2:
            raise ValueError(
                f"reset option 'initial_swing' angles must be within (-pi/2, pi/2) rad, "
                f"got {task['initial_swing']}"
            )
        return task

    def sample_rows(self, rngs: list[np.random.Generator]) -> dict[str, NDArray]:
        """Draw a task for each generator, without options, as columns (:meth:`sample`'s)."""
        return _plane_rows(self, uniform_draws(rngs, 2))


def _plane_rows(spec: TransferTask, u: NDArray) -> dict[str, NDArray]:
    """:class:`PlaneTransferTask`'s draws from the doubles ``u[:, :2]``."""
    radius = _distance(spec, u[:, 0])
    heading = _uniform((-math.pi, math.pi), u[:, 1])
    zeros = np.zeros((len(u), 2))
    return {
        "target": np.column_stack((radius * np.cos(heading), radius * np.sin(heading))),
        "initial_swing": zeros,
        "initial_swing_rate": zeros.copy(),
    }


def _length_rows(spec: HoistTransferTask, task: dict[str, NDArray], u: NDArray) -> dict[str, NDArray]:
    """Add :func:`_sample_lengths`' draws from the doubles ``u[:, -2:]``."""
    task["initial_length"] = _uniform(spec.initial_length_range, u[:, -2])
    task["target_length"] = _uniform(spec.target_length_range, u[:, -1])
    return task


#: Reset options of the transfer with hoisting, with their units.
HOIST_TRANSFER_OPTIONS = {
    **TRANSFER_OPTIONS,
    "initial_length": "rope length at the start [m]",
    "target_length": "rope length at the target, i.e. the payload's target depth below the pivot [m]",
}


@dataclass(frozen=True)
class HoistTransferTask(TransferTask):
    """Carry the payload to a target position and height: lift, traverse, lower.

    The fields of :class:`TransferTask`, plus the ranges the rope lengths at the start and
    at the target are drawn from. The target is the trolley position ``x_t = d`` and the
    rope length ``l_t`` (the payload ``l_t`` below the pivot); ``position_tolerance``
    applies to the distance ``hypot(x - x_t, l - l_t)`` and ``speed_tolerance`` to
    ``hypot(x', l')``.

    Parameters
    ----------
    initial_length_range, target_length_range : tuple of float
        Ranges of the starting and the target rope length [m]; both must lie within the
        crane's ``[min_rope_length, max_rope_length]`` (checked by the env).
    """

    initial_length_range: tuple[float, float] = (1.5, 2.5)
    target_length_range: tuple[float, float] = (1.0, 2.5)

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("initial_length_range", "target_length_range"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
                raise ValueError(f"{name} must satisfy 0 < low <= high, got {getattr(self, name)}")

    def sample(self, rng: np.random.Generator, options: dict[str, Any] | None) -> dict[str, float]:
        """Draw a task; entries given in ``options`` replace the drawn ones (the same random
        numbers are consumed either way)."""
        options = check_options(options, HOIST_TRANSFER_OPTIONS)
        base = {k: v for k, v in options.items() if k in TRANSFER_OPTIONS}
        return _sample_lengths(super().sample(rng, base), self, rng, options)

    def sample_rows(self, rngs: list[np.random.Generator]) -> dict[str, NDArray]:
        """Draw a task for each generator, without options, as columns (:meth:`sample`'s)."""
        u = uniform_draws(rngs, 4)
        sign = np.where(u[:, 1] < 0.5, 1.0, -1.0)
        zeros = np.zeros(len(rngs))
        task = {
            "distance": sign * _distance(self, u[:, 0]),
            "initial_swing": zeros,
            "initial_swing_rate": zeros.copy(),
        }
        return _length_rows(self, task, u)


#: Reset options of the transfer in the plane with hoisting, with their units.
HOIST_PLANE_TRANSFER_OPTIONS = {
    **PLANE_TRANSFER_OPTIONS,
    "initial_length": HOIST_TRANSFER_OPTIONS["initial_length"],
    "target_length": HOIST_TRANSFER_OPTIONS["target_length"],
}


def _sample_lengths(
    task: dict[str, Any], spec: HoistTransferTask, rng: np.random.Generator, options: dict[str, Any]
) -> dict[str, Any]:
    """Add the drawn (or given) starting and target rope lengths to ``task``."""
    task["initial_length"] = rng.uniform(*spec.initial_length_range)
    task["target_length"] = rng.uniform(*spec.target_length_range)
    for key in ("initial_length", "target_length"):
        if key in options:
            task[key] = _finite_float(key, options[key])
        if task[key] <= 0:
            raise ValueError(f"reset option {key!r} must be > 0 m, got {task[key]}")
    return task


@dataclass(frozen=True)
class HoistPlaneTransferTask(HoistTransferTask):
    """:class:`HoistTransferTask` in the horizontal plane: the target is ``(dx, dy)`` and a
    rope length, drawn as :class:`PlaneTransferTask` draws its target."""

    def sample(self, rng: np.random.Generator, options: dict[str, Any] | None) -> dict[str, Any]:
        """Draw a task; entries given in ``options`` replace the drawn ones."""
        options = check_options(options, HOIST_PLANE_TRANSFER_OPTIONS)
        base = {k: v for k, v in options.items() if k in PLANE_TRANSFER_OPTIONS}
        return _sample_lengths(PlaneTransferTask.sample(self, rng, base), self, rng, options)

    def sample_rows(self, rngs: list[np.random.Generator]) -> dict[str, NDArray]:
        """Draw a task for each generator, without options, as columns (:meth:`sample`'s)."""
        u = uniform_draws(rngs, 4)
        return _length_rows(self, _plane_rows(self, u), u)
