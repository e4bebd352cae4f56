r"""The drives: how a normalized action ``u`` in [-1, 1] moves one driven coordinate.

Every crane's trolley, girder, hoist and path head is moved by one :class:`Drive`; the env,
the MuJoCo model and every controller use the same objects, so a drive's command scale,
its inverse and its linearization are written here once (the commands' clips and the
kinematic responses are :mod:`crane_gym.fast.drive`'s functions, which the compiled steps
inline).

=========================  ============================================================  =========
drive                      held command and the coordinate's motion                      paper
=========================  ============================================================  =========
:class:`AccelerationDrive`  ``a = clip(u a_max, (-v_max - v)/dt, (v_max - v)/dt)`` held    stiff
                           over the period, ``q'' = a``; the clip keeps ``|q'| <= v_max``
                           exactly at the period's end
:class:`ServoDrive`        ``v_c = u v_max``, first-order servo ``q'' = (v_c - q')/tau``   000
:class:`HoistDrive`        either of the two on the rope length, with the speed window     003
                           :func:`hoist_speed_window` (the hoist brakes before the ends
                           of its range)
:class:`ForceDrive`        ``F = u F_max`` on the trolley; the plant's dynamics (trolley   001,
                           mass, friction, the payload's reaction) give the motion        eqs. 32-33
:class:`TorqueDrive`       ``T = u T_max`` on a drum of radius ``r``; the plant's          002
                           dynamics give the motion
=========================  ============================================================  =========

A *kinematic* drive (acceleration, servo, hoist) prescribes the coordinate's acceleration
whatever the payload does: ``acceleration(q_dot, command)``. A *force* drive (force,
torque) hands its command to the plant, which integrates the coupled dynamics
(:meth:`crane_gym.models.plant.Plant.derivative_forced`).

Coordinates are in SI units: ``q`` [m], ``q'`` [m/s] (a path head's arc length along its
path).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.fast import drive

#: The compiled drives' codes (:mod:`crane_gym.fast.drive`, whose scalar functions are the
#: commands' and responses' equations, here as ufuncs).
ACC, VEL = drive.ACCELERATION, drive.VELOCITY


@dataclass(frozen=True)
class Drive:
    """One axis's drive; the subclasses below are the drives there are.

    Attributes
    ----------
    name : str
        The actuator name users pass (``"acceleration"``, ``"velocity"``, ``"force"``,
        ``"torque"``).
    kind : str
        ``"kinematic"``: the drive prescribes the coordinate's acceleration;
        ``"force"``: the plant's dynamics turn the command into motion.
    """

    name: ClassVar[str]
    kind: ClassVar[str] = "kinematic"

    @property
    def rate(self) -> float:
        """The drive's own decay rate [1/s] (a servo's ``1 / time_constant``; 0 for a drive
        with no lag), which an explicit integrator's step must resolve."""
        return 0.0

    @property
    def scale(self) -> float:
        """Physical command at action 1, in the command's units."""
        raise NotImplementedError

    def speed_change(self, dt: float) -> float:
        """Largest change of the coordinate's speed within one control period [m/s] (a
        kinematic drive's; a force drive's depends on its plant,
        :meth:`crane_gym.models.plant.Plant.period_swing_change`)."""
        raise NotImplementedError(f"the {self.name!r} drive's speed change depends on its plant")

    def command(self, u: NDArray, q: NDArray, q_dot: NDArray, dt: float) -> NDArray:
        """Physical command held over the next control period, for actions ``u`` and the
        coordinate's present position ``q`` and rate ``q_dot`` (arrays of one shape)."""
        raise NotImplementedError

    def acceleration(self, q_dot: NDArray, command: NDArray) -> NDArray:
        """The coordinate's acceleration [m/s^2] under the held command (kinematic drives)."""
        raise NotImplementedError(f"the {self.name!r} drive's motion is the plant's dynamics")

    def linearization(self) -> tuple[float, float]:
        """``(a, b)`` of the linearized ``q'' = a q' + b c`` (``c`` the command), kinematic
        drives only."""
        raise NotImplementedError(f"the {self.name!r} drive is linearized with its plant")

    def action_for(self, q_dot: ArrayLike, accel: ArrayLike, speed_next: ArrayLike, dt: float) -> NDArray:
        """Normalized action (not clipped) that realizes a planned motion over one period.

        ``accel`` is the planned mean acceleration over the period and ``speed_next`` the
        planned rate at its end; the drive's inverse.
        """
        raise NotImplementedError(f"the {self.name!r} drive's inverse needs its plant")

    def brake(self, q_dot: NDArray, dt: float) -> NDArray:
        """Command that brings the coordinate to a stop as fast as the drive allows."""
        raise NotImplementedError(f"the {self.name!r} drive cannot hold a coordinate by itself")


@dataclass(frozen=True)
class AccelerationDrive(Drive):
    """Stiff drive: the commanded acceleration, clipped so that the speed limit holds at the
    end of the period."""

    max_accel: float
    max_speed: float
    name: ClassVar[str] = "acceleration"

    @property
    def scale(self) -> float:
        return self.max_accel

    def command(self, u: NDArray, q: NDArray, q_dot: NDArray, dt: float) -> NDArray:
        return drive.trolley_command_any(ACC, u, q_dot, 0.0, dt, self.max_accel, self.max_speed, 0.0)

    def acceleration(self, q_dot: NDArray, command: NDArray) -> NDArray:
        return command

    def linearization(self) -> tuple[float, float]:
        return 0.0, 1.0

    def action_for(self, q_dot: ArrayLike, accel: ArrayLike, speed_next: ArrayLike, dt: float) -> NDArray:
        return np.asarray(accel) / self.max_accel

    def brake(self, q_dot: NDArray, dt: float) -> NDArray:
        return drive.trolley_command_any(ACC, 0.0, q_dot, 1.0, dt, self.max_accel, self.max_speed, 0.0)

    def speed_change(self, dt: float) -> float:
        return min(self.max_accel * dt, 2.0 * self.max_speed)


@dataclass(frozen=True)
class ServoDrive(Drive):
    """Velocity servo: a first-order lag of time constant ``time_constant`` to the commanded
    speed ``u max_speed`` (paper 000's drive)."""

    max_speed: float
    time_constant: float
    name: ClassVar[str] = "velocity"

    @property
    def scale(self) -> float:
        return self.max_speed

    @property
    def rate(self) -> float:
        return 1.0 / self.time_constant

    def command(self, u: NDArray, q: NDArray, q_dot: NDArray, dt: float) -> NDArray:
        return u * self.max_speed

    def acceleration(self, q_dot: NDArray, command: NDArray) -> NDArray:
        return drive.drive_acceleration_any(VEL, command, q_dot, self.time_constant)

    def linearization(self) -> tuple[float, float]:
        return -1.0 / self.time_constant, 1.0 / self.time_constant

    def reference_for(self, q_dot: ArrayLike, speed_next: ArrayLike, dt: float) -> NDArray:
        """Speed reference [m/s] that brings ``q'`` exactly to ``speed_next`` at the end of
        a period of ``dt`` through the servo's exponential response."""
        decay = math.exp(-dt / self.time_constant)
        return (np.asarray(speed_next) - np.asarray(q_dot) * decay) / (1.0 - decay)

    def action_for(self, q_dot: ArrayLike, accel: ArrayLike, speed_next: ArrayLike, dt: float) -> NDArray:
        return self.reference_for(q_dot, speed_next, dt) / self.max_speed

    def brake(self, q_dot: NDArray, dt: float) -> NDArray:
        return np.zeros_like(q_dot)

    def speed_change(self, dt: float) -> float:
        # From -v_max towards a +v_max reference: 2 v_max (1 - exp(-dt / tau)).
        return 2.0 * self.max_speed * -math.expm1(-dt / self.time_constant)


def hoist_speed_window(
    length: ArrayLike, max_speed: float, max_accel: float, min_length: float, max_length: float
) -> tuple[NDArray, NDArray]:
    r"""Lowest and highest hoist speed allowed at rope length ``length`` [m/s].

    Besides the speed limit, the hoist may approach the ends of its range no faster than it
    can brake to a stop at ``max_accel``: :math:`|\dot l| \le \sqrt{2 a_{max} d}` with ``d``
    the distance to the end.
    """
    return drive.hoist_window_any(
        np.asarray(length, dtype=float)[()], max_speed, max_accel, min_length, max_length
    )


@dataclass(frozen=True)
class HoistDrive(Drive):
    """The hoist: an acceleration drive (``mode="acceleration"``) or a velocity servo
    (``mode="velocity"``) on the rope length, whose speed is clipped to
    :func:`hoist_speed_window` so that the rope length stays in its range (near an end the
    hoist brakes as hard as that takes)."""

    mode: str
    max_speed: float
    max_accel: float
    time_constant: float
    min_length: float
    max_length: float

    def __post_init__(self) -> None:
        if self.mode not in ("acceleration", "velocity"):
            raise ValueError(f"hoist drive mode must be 'acceleration' or 'velocity', got {self.mode!r}")

    @property
    def rate(self) -> float:
        return 1.0 / self.time_constant if self.mode == "velocity" else 0.0

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.mode

    @property
    def scale(self) -> float:
        return self.max_accel if self.mode == "acceleration" else self.max_speed

    def window(self, length: ArrayLike) -> tuple[NDArray, NDArray]:
        """:func:`hoist_speed_window` at rope length ``length``."""
        return hoist_speed_window(length, self.max_speed, self.max_accel, self.min_length, self.max_length)

    def command(self, u: NDArray, q: NDArray, q_dot: NDArray, dt: float) -> NDArray:
        limits = (self.max_accel, self.max_speed, self.min_length, self.max_length)
        return drive.hoist_command_any(drive.CODES[self.mode], u, q, q_dot, dt, *limits)

    def acceleration(self, q_dot: NDArray, command: NDArray) -> NDArray:
        return drive.drive_acceleration_any(drive.CODES[self.mode], command, q_dot, self.time_constant)

    def linearization(self) -> tuple[float, float]:
        if self.mode == "acceleration":
            return 0.0, 1.0
        return -1.0 / self.time_constant, 1.0 / self.time_constant

    def action_for(self, q_dot: ArrayLike, accel: ArrayLike, speed_next: ArrayLike, dt: float) -> NDArray:
        if self.mode == "acceleration":
            return np.asarray(accel) / self.max_accel
        servo = ServoDrive(self.max_speed, self.time_constant)
        return servo.action_for(q_dot, accel, speed_next, dt)


@dataclass(frozen=True)
class ForceDrive(Drive):
    """A drive force ``F = u max_force`` [N] on the trolley (paper 001's DC servo through a
    pulley); the plant's dynamics give the motion."""

    max_force: float
    name: ClassVar[str] = "force"
    kind: ClassVar[str] = "force"

    @property
    def scale(self) -> float:
        return self.max_force

    def command(self, u: NDArray, q: NDArray, q_dot: NDArray, dt: float) -> NDArray:
        return u * self.max_force


@dataclass(frozen=True)
class TorqueDrive(Drive):
    """A motor torque ``T = u max_torque`` [N m] on a drum of radius ``drum_radius`` (paper
    002's gantry): the force ``T / r`` on the cart, the plant's dynamics give the motion."""

    max_torque: float
    drum_radius: float
    name: ClassVar[str] = "torque"
    kind: ClassVar[str] = "force"

    @property
    def scale(self) -> float:
        return self.max_torque

    def command(self, u: NDArray, q: NDArray, q_dot: NDArray, dt: float) -> NDArray:
        return u * self.max_torque


def trolley_drive(name: str, params: object) -> Drive:
    """The trolley (or girder) drive ``name`` from a crane's parameters (``max_accel``,
    ``max_speed``, ``servo_time_constant``, ``max_force``).

    Raises
    ------
    ValueError
        For an unknown name (the message lists the allowed ones).
    """
    p = params
    if name == "acceleration":
        return AccelerationDrive(p.max_accel, p.max_speed)
    if name == "velocity":
        return ServoDrive(p.max_speed, p.servo_time_constant)
    if name == "force":
        return ForceDrive(p.max_force)
    raise ValueError(f"unknown actuator {name!r}; allowed: acceleration, velocity, force")


def hoist_drive(mode: str, params: object) -> HoistDrive:
    """The hoist drive of a crane's parameters (``hoist_max_speed``, ``hoist_max_accel``,
    ``servo_time_constant``, ``min_rope_length``, ``max_rope_length``)."""
    p = params
    return HoistDrive(
        mode,
        p.hoist_max_speed,
        p.hoist_max_accel,
        p.servo_time_constant,
        p.min_rope_length,
        p.max_rope_length,
    )


def same_drive(drives: tuple[Drive, ...]) -> Drive | None:
    """The one drive every axis has, or ``None`` when they differ (used to step identical
    axes as one array)."""
    first = drives[0]
    return first if all(d == first for d in drives[1:]) else None
