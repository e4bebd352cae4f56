"""Physical parameters of the 1D overhead crane, validated, in SI units.

Papers quote cm, cm/s and degrees; this module is the one place where their numbers
enter, already converted to SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any, TypeVar

from crane_gym.checks import as_real, coerce_numbers

T = TypeVar("T")


def replace_fields(obj: T, changes: dict[str, Any], noun: str = "parameter") -> T:
    """A copy of the frozen dataclass ``obj`` with ``changes`` applied, validated like a new
    instance; an unknown field raises ``ValueError`` naming it (``noun``) and listing the
    allowed ones."""
    unknown = set(changes) - {f.name for f in fields(obj)}
    if unknown:
        allowed = ", ".join(f.name for f in fields(obj))
        raise ValueError(f"unknown {noun}(s) {sorted(unknown)}; allowed: {allowed}")
    return replace(obj, **changes)


def with_overrides(
    base: T, overrides: dict[str, Any] | None, what: str = "params", noun: str = "parameter"
) -> T:
    """The one way a crane's settings are built from user overrides: ``base`` (a frozen,
    validated dataclass) with the fields in the dict ``overrides`` replaced.

    Raises
    ------
    TypeError
        When ``overrides`` is not a dict (the message names ``what`` it is).
    ValueError
        For an unknown field or a non-physical value.
    """
    if not overrides:
        if overrides is not None and not isinstance(overrides, dict):
            raise TypeError(f"{what} must be a dict of field overrides, got {type(overrides).__name__}")
        return base
    if not isinstance(overrides, dict):
        raise TypeError(f"{what} must be a dict of field overrides, got {type(overrides).__name__}")
    return replace_fields(base, overrides, noun)


def _check_positive(name: str, value: float) -> None:
    real = as_real(value)
    if not (real is not None and math.isfinite(real) and real > 0):
        raise ValueError(f"{name} must be a finite real number > 0, got {value!r}")


def _check_non_negative(name: str, value: float) -> None:
    real = as_real(value)
    if not (real is not None and math.isfinite(real) and real >= 0):
        raise ValueError(f"{name} must be a finite real number >= 0, got {value!r}")


@dataclass(frozen=True)
class CraneParams:
    """Parameters of a trolley on a rail carrying a point payload on a rigid rope.

    Parameters
    ----------
    rope_length : float
        Rope length ``l`` from the trolley pivot to the payload [m].
    payload_mass : float
        Payload mass ``m`` [kg].
    trolley_mass : float
        Equivalent trolley mass ``M`` seen by the drive force [kg] (``"force"`` actuator).
    gravity : float
        Gravitational acceleration ``g`` [m/s^2].
    max_speed : float
        Trolley speed limit [m/s]; also the speed scale of the reward.
    max_accel : float
        Trolley acceleration limit of the ``"acceleration"`` actuator [m/s^2].
    max_force : float
        Drive force at action +-1 of the ``"force"`` actuator [N].
    servo_time_constant : float
        Time constant ``tau`` of the ``"velocity"`` actuator's first-order servo [s].
    trolley_friction : float
        Viscous friction ``D`` [N s/m] of each driven axis (``"force"`` actuator).
    girder_mass : float
        Mass of the girder (bridge) that carries the trolley along ``y`` [kg]: the ``y``
        force drive moves girder, trolley and payload (``"force"`` actuator of the 2D
        cranes).
    pivot_damping : float
        Viscous damping torque coefficient ``c`` at the rope pivot [N m s/rad].
    hoist_max_speed : float
        Hoist (rope length) speed limit [m/s] (hoisting crane).
    hoist_max_accel : float
        Hoist acceleration limit [m/s^2] (hoisting crane).
    min_rope_length, max_rope_length : float
        Range of rope lengths the hoist can reach [m] (hoisting crane).
    """

    rope_length: float = 1.628
    payload_mass: float = 60.0
    trolley_mass: float = 200.0
    gravity: float = 9.81
    max_speed: float = 0.30
    max_accel: float = 0.5
    max_force: float = 400.0
    servo_time_constant: float = 0.1
    trolley_friction: float = 0.0
    pivot_damping: float = 0.0
    girder_mass: float = 400.0
    hoist_max_speed: float = 0.2
    hoist_max_accel: float = 0.5
    min_rope_length: float = 0.5
    max_rope_length: float = 3.0

    def __post_init__(self) -> None:
        coerce_numbers(self)
        for name in (
            "rope_length",
            "payload_mass",
            "trolley_mass",
            "gravity",
            "max_speed",
            "max_accel",
            "max_force",
            "servo_time_constant",
            "hoist_max_speed",
            "hoist_max_accel",
            "min_rope_length",
            "max_rope_length",
            "girder_mass",
        ):
            _check_positive(name, getattr(self, name))
        for name in ("trolley_friction", "pivot_damping"):
            _check_non_negative(name, getattr(self, name))
        if not self.min_rope_length < self.max_rope_length:
            raise ValueError(
                f"min_rope_length must be below max_rope_length, got {self.min_rope_length!r} "
                f">= {self.max_rope_length!r}"
            )

    @property
    def omega(self) -> float:
        """Small-angle natural frequency ``sqrt(g / l)`` [rad/s]."""
        return math.sqrt(self.gravity / self.rope_length)

    @property
    def period(self) -> float:
        """Small-angle swing period ``2 pi sqrt(l / g)`` [s] (paper 000, eq. 4)."""
        return 2.0 * math.pi / self.omega

    @property
    def damping_rate(self) -> float:
        """Pivot damping as an angular deceleration per unit swing rate, ``c / (m l^2)`` [1/s]."""
        return self.pivot_damping / (self.payload_mass * self.rope_length**2)

    def replace(self, **changes: Any) -> CraneParams:
        """Return a copy with ``changes`` applied (validated like a new instance).

        Parameters
        ----------
        **changes : float
            New values of fields, by name.

        Returns
        -------
        CraneParams
            The copy.

        Raises
        ------
        ValueError
            For an unknown field or a value the field does not allow.
        """
        return replace_fields(self, changes)


#: Named parameter sets. Values the papers do not give are marked "assumed" below.
PRESETS: dict[str, CraneParams] = {
    # Paper 000: chain 1.628 m, payloads 16/32/60/100 kg (60 kg here), v_max = 30 cm/s.
    # Assumed (not in the paper): max_accel 0.5 m/s^2, servo tau 0.1 s, trolley 200 kg,
    # girder 400 kg, drive force 400 N per axis (1.5 m/s^2 on trolley and payload, 0.6 m/s^2
    # on girder, trolley and payload); hoist 0.2 m/s, 0.5 m/s^2, rope lengths 0.5-3.0 m
    # (the paper does not hoist).
    "paper000": CraneParams(),
    # Paper 001: bench-top cart pulled by a 12 V, 20 W DC servo through a pulley; rope
    # 0.3 m. The paper names M, D and m but prints no values, so these are assumed, typical
    # of such rigs: cart equivalent mass 1.0 kg, payload 0.2 kg, viscous friction
    # 2.0 N s/m, 10 N peak force, 0.5 m/s top speed; a 2 kg girder for the 2D rig.
    "paper001": CraneParams(
        rope_length=0.3,
        payload_mass=0.2,
        trolley_mass=1.0,
        max_speed=0.5,
        max_accel=5.0,
        max_force=10.0,
        servo_time_constant=0.02,
        trolley_friction=2.0,
        girder_mass=2.0,
    ),
}

#: Default actuator of each preset.
PRESET_ACTUATORS: dict[str, str] = {"paper000": "acceleration", "paper001": "force"}


def make_params(preset: str = "paper000", overrides: dict[str, Any] | None = None) -> CraneParams:
    """Build parameters from a preset name and optional field overrides.

    Raises
    ------
    ValueError
        For an unknown preset, an unknown field or a non-physical value.
    """
    if preset not in PRESETS:
        raise ValueError(f"unknown preset {preset!r}; allowed: {sorted(PRESETS)}")
    return with_overrides(PRESETS[preset], overrides)
