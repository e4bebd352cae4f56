r"""What the ``conditions`` keyword of every crane env holds, validated: randomized
parameters, wind, pushes, the sensor, the drive's lag and the observed quantities.

A spec is a dict (or the name of a documented set, :mod:`crane_gym.conditions.robust`)::

    {
        "randomize": {"payload_mass": (30.0, 120.0), "rope_length": (1.2, 2.2)},
        "wind": {"speed": 4.0, "gust": 1.5, "gust_time": 3.0, "direction": 0.0, "drag_area": 0.1},
        "push": {"rate": 0.05, "impulse": 20.0},
        "sensor": {"angle_noise": 0.1, "angle_deadband": 0.5, "angle_quantization": 0.05,
                   "position_noise": 0.002, "delay": 1},
        "drive": {"delay": 1, "rate_limit": 2.0},
        "observe": ["position_error", "trolley_x_dot", "theta", "rope_length"],
    }

Units are SI except the sensor's angles, which are given in degrees as sensor data
sheets quote them (converted here, once).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from crane_gym.checks import as_integer, as_real

#: Density of air at 15 degC and sea level [kg/m^3] (ISO 2533 standard atmosphere).
AIR_DENSITY = 1.225

#: Parameters a ``randomize`` entry may draw: the plant's physics, not its drives' limits
#: (a drive's limits are what its controller is set to, known to whoever designs it).
RANDOMIZABLE = (
    "payload_mass",
    "rope_length",
    "trolley_mass",
    "trolley_friction",
    "pivot_damping",
    "girder_mass",
)


def _number(group: str, name: str, value: Any, low: float = 0.0, strict: bool = False) -> float:
    real = as_real(value)
    ok = real is not None and math.isfinite(real) and (real > low if strict else real >= low)
    if not ok:
        bound = f"> {low:g}" if strict else f">= {low:g}"
        raise ValueError(f"conditions {group}.{name} must be a finite real number {bound}, got {value!r}")
    return real


def _periods(group: str, name: str, value: Any) -> int:
    count = as_integer(value)
    if count is None or not 0 <= count <= 100:
        raise ValueError(
            f"conditions {group}.{name} must be a whole number of control periods in [0, 100], got {value!r}"
        )
    return count


@dataclass(frozen=True)
class Wind:
    r"""Wind on the payload: a steady speed plus a gust, the drag
    :math:`F = \tfrac12 \rho\, C_d A\, |v_w - v_p| (v_w - v_p)` with :math:`v_p` the
    payload's velocity.

    Parameters
    ----------
    speed : float
        Steady wind speed [m/s], along ``direction``.
    gust : float
        Standard deviation of the gust [m/s]: an Ornstein-Uhlenbeck process added to the
        speed along ``direction``, stationary from the episode's start.
    gust_time : float
        The gust's correlation time [s].
    direction : float
        Direction the wind blows towards, from ``+x`` towards ``+y`` [rad]; a 1D crane
        feels its ``x`` part.
    drag_area : float
        The payload's drag area :math:`C_d A` [m^2].
    """

    speed: float = 0.0
    gust: float = 0.0
    gust_time: float = 3.0
    direction: float = 0.0
    drag_area: float = 0.1

    def __post_init__(self) -> None:
        for name in ("speed", "gust", "drag_area"):
            object.__setattr__(self, name, _number("wind", name, getattr(self, name)))
        object.__setattr__(self, "gust_time", _number("wind", "gust_time", self.gust_time, strict=True))
        direction = as_real(self.direction)
        if direction is None or not math.isfinite(direction):
            raise ValueError(
                f"conditions wind.direction must be a finite angle [rad], got {self.direction!r}"
            )
        object.__setattr__(self, "direction", direction)


@dataclass(frozen=True)
class Push:
    """Random pushes on the payload: impulses at Poisson times.

    Parameters
    ----------
    rate : float
        Mean pushes per second [1/s]; a control period holds one with probability
        ``1 - exp(-rate dt)``.
    impulse : float
        Each push's impulse [N s], applied as the force ``impulse / dt`` over one control
        period, horizontal, in a uniformly random direction (``+x`` or ``-x`` on a 1D crane).
    """

    rate: float = 0.0
    impulse: float = 0.0

    def __post_init__(self) -> None:
        for name in ("rate", "impulse"):
            object.__setattr__(self, name, _number("push", name, getattr(self, name)))


@dataclass(frozen=True)
class Sensor:
    """What the observation shows: the true state measured with noise, a dead band with
    hysteresis and quantization on the angles, a bias on the rope length, and a delay.

    The measurement of each quantity is the truth plus Gaussian noise; an angle's reading
    then jumps by ``angle_jump`` where the angle crosses zero (it reads
    ``angle + angle_jump / 2 sign(angle)``: paper 000's joystick sensor, whose reading
    the paper says shows hysteresis near zero), passes a dead band of width
    ``angle_deadband`` with hysteresis (the reading holds until the
    angle leaves the band centred on it, and then follows it at the band's edge: a
    mechanical play) and is quantized to steps of ``angle_quantization``. The observation
    shows the measurement ``delay`` control periods old, saturated at the observation
    space's bounds. The state, the reward and the settling test use the truth.

    Parameters
    ----------
    angle_noise : float
        Standard deviation of the swing angles' noise [deg].
    angle_deadband : float
        Width of the angles' dead band [deg].
    angle_quantization : float
        The angles' resolution [deg].
    angle_jump : float
        Jump of the angles' reading at zero [deg].
    rate_noise : float
        Standard deviation of the swing rates' noise [deg/s].
    position_noise : float
        Standard deviation of the position errors' noise [m].
    speed_noise : float
        Standard deviation of the trolley (and hoist) speeds' noise [m/s].
    rope_length_error : float
        Standard deviation of the rope length's measurement error [m], drawn once per
        episode (a calibration offset, as a drum encoder's).
    delay : int
        Age of the observation [control periods].
    """

    angle_noise: float = 0.0
    angle_deadband: float = 0.0
    angle_quantization: float = 0.0
    angle_jump: float = 0.0
    rate_noise: float = 0.0
    position_noise: float = 0.0
    speed_noise: float = 0.0
    rope_length_error: float = 0.0
    delay: int = 0

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name == "delay":
                object.__setattr__(self, "delay", _periods("sensor", "delay", self.delay))
            else:
                object.__setattr__(self, f.name, _number("sensor", f.name, getattr(self, f.name)))


@dataclass(frozen=True)
class DriveLag:
    """The drive's lag on the (normalized) action.

    Parameters
    ----------
    delay : int
        Control periods before an action reaches the drive (zero actions before the first).
    rate_limit : float
        Largest change of the normalized action per second [1/s]: the applied action moves
        towards the delayed one by at most ``rate_limit dt`` per period (``inf``: no limit).
    """

    delay: int = 0
    rate_limit: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "delay", _periods("drive", "delay", self.delay))
        rate = as_real(self.rate_limit)
        if rate is None or math.isnan(rate) or rate <= 0:
            raise ValueError(
                f"conditions drive.rate_limit must be a real number > 0 [1/s] (inf: none), got "
                f"{self.rate_limit!r}"
            )
        object.__setattr__(self, "rate_limit", rate)


@dataclass(frozen=True)
class Conditions:
    """A validated ``conditions`` spec (:func:`parse_conditions`); every part is optional.

    Parameters
    ----------
    randomize : dict of str to (float, float)
        Physical parameters (:data:`RANDOMIZABLE`) drawn uniformly from ``[low, high]`` per
        episode.
    wind, push, sensor, drive : Wind, Push, Sensor, DriveLag or None
        The wind, the pushes, the sensor and the drive's lag (``None``: none).
    observe : tuple of str or None
        The observed quantities by name, in order (``None``: the env's full observation).
    name : str or None
        The documented set it came from, if any.
    """

    randomize: dict[str, tuple[float, float]] = field(default_factory=dict)
    wind: Wind | None = None
    push: Push | None = None
    sensor: Sensor | None = None
    drive: DriveLag | None = None
    observe: tuple[str, ...] | None = None
    name: str | None = None

    @property
    def empty(self) -> bool:
        """Whether the spec changes nothing."""
        return not (self.randomize or self.wind or self.push or self.sensor or self.drive or self.observe)


_GROUPS = {"wind": Wind, "push": Push, "sensor": Sensor, "drive": DriveLag}
KEYS = ("randomize", *_GROUPS, "observe")


def _group(key: str, value: Any) -> Any:
    cls = _GROUPS[key]
    if value is None:
        return None
    if not isinstance(value, dict):
        raise TypeError(
            f"conditions {key} must be a dict of {cls.__name__} fields, got {type(value).__name__}"
        )
    allowed = [f.name for f in fields(cls)]
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        raise ValueError(f"unknown conditions {key} field(s) {unknown}; allowed: {', '.join(allowed)}")
    return cls(**value)


def _ranges(value: Any) -> dict[str, tuple[float, float]]:
    if not isinstance(value, dict):
        raise TypeError(
            f"conditions randomize must be a dict of name: (low, high), got {type(value).__name__}"
        )
    out = {}
    for name, bounds in value.items():
        if name not in RANDOMIZABLE:
            raise ValueError(f"conditions randomize cannot draw {name!r}; allowed: {', '.join(RANDOMIZABLE)}")
        pair = tuple(bounds) if isinstance(bounds, (tuple, list)) else None
        lo, hi = (as_real(v) for v in pair) if pair is not None and len(pair) == 2 else (None, None)
        if lo is None or hi is None or not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError(
                f"conditions randomize {name!r} must be a pair (low, high) of finite numbers with "
                f"low <= high, got {bounds!r}"
            )
        out[name] = (lo, hi)
    return out


def parse_conditions(spec: Any, named: dict[str, Any] | None = None) -> Conditions | None:
    """The :class:`Conditions` of a ``conditions`` argument: ``None`` (none), a dict with
    the keys :data:`KEYS`, or the name of a set in ``named`` (a dict of name to spec).

    Raises
    ------
    ValueError, TypeError
        Naming the bad key or value and what is allowed.
    """
    if spec is None or isinstance(spec, Conditions):
        return spec
    name = None
    if isinstance(spec, str):
        named = named or {}
        if spec not in named:
            raise ValueError(f"unknown conditions set {spec!r}; allowed: {', '.join(named) or 'none'}")
        name, spec = spec, named[spec]
    if not isinstance(spec, dict):
        raise TypeError(f"conditions must be a dict or the name of a set, got {type(spec).__name__}")
    unknown = sorted(set(spec) - set(KEYS))
    if unknown:
        raise ValueError(f"unknown conditions key(s) {unknown}; allowed: {', '.join(KEYS)}")
    observe = spec.get("observe")
    if observe is not None:
        if isinstance(observe, str) or not all(isinstance(n, str) for n in observe) or not observe:
            raise ValueError(f"conditions observe must be a non-empty list of names, got {observe!r}")
        observe = tuple(observe)
        if len(set(observe)) != len(observe):
            raise ValueError(f"conditions observe names a quantity twice: {list(observe)}")
    return Conditions(
        randomize=_ranges(spec.get("randomize") or {}),
        **{key: _group(key, spec.get(key)) for key in _GROUPS},
        observe=observe,
        name=name,
    )
