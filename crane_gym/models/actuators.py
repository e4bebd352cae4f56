"""Actuator models of the planar crane: how a normalized action ``u`` in [-1, 1] drives the
trolley.

======================  ==========================================================  ==============
name                    physical command and trolley dynamics                       paper
======================  ==========================================================  ==============
``"acceleration"``      ``a = clip(u a_max, (-v_max - v)/dt, (v_max - v)/dt)``,       stiff drive
                        held over the control period, ``x'' = a``; the clip keeps
                        ``|x'| <= v_max`` exactly at the period's end
``"velocity"``          ``v_c = u v_max``, first-order servo ``x'' = (v_c - x')/tau``  000 (servo)
``"force"``             ``F = u F_max`` on trolley mass ``M`` with friction ``D``,      001, eqs.
                        payload reaction included                                    32-33
======================  ==========================================================  ==============
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from crane_gym.models import planar
from crane_gym.models.parameters import PlanarCraneParams

ACTUATORS = ("acceleration", "velocity", "force")


def axis_command(name: str, u: NDArray, speed: NDArray, params: PlanarCraneParams, dt: float) -> NDArray:
    """Held command of a stiff drive on one axis (``"acceleration"`` or ``"velocity"``) for
    actions ``u`` and present axis speeds ``speed`` (see the module table)."""
    if name == "acceleration":
        lo = (-params.max_speed - speed) / dt
        hi = (params.max_speed - speed) / dt
        return np.clip(u * params.max_accel, np.minimum(lo, 0.0), np.maximum(hi, 0.0))
    return u * params.max_speed


def axis_accel(name: str, speed: NDArray, command: NDArray, params: PlanarCraneParams) -> NDArray:
    """Axis acceleration [m/s^2] of a stiff drive under its held command."""
    if name == "acceleration":
        return command
    return (command - speed) / params.servo_time_constant


@dataclass(frozen=True)
class Actuator:
    """One actuator model; use :func:`make_actuator` to build one by name."""

    name: str

    def command(self, u: NDArray, state: NDArray, params: PlanarCraneParams, dt: float) -> NDArray:
        """Physical command held over the next control period, for actions ``u`` of shape (n,)
        and states of shape (n, 4): acceleration [m/s^2], speed [m/s] or force [N]."""
        if self.name == "force":
            return u * params.max_force
        return axis_command(self.name, u, state[..., planar.X_DOT], params, dt)

    def trolley_accel(self, state: NDArray, command: NDArray, params: PlanarCraneParams) -> NDArray:
        """Trolley acceleration [m/s^2] in ``state`` under the held physical ``command``."""
        if self.name == "force":
            return planar.trolley_acceleration_under_force(state, command, params)
        return axis_accel(self.name, state[..., planar.X_DOT], command, params)

    def derivative(self, state: NDArray, command: NDArray, params: PlanarCraneParams) -> NDArray:
        """State derivative under the held command."""
        return planar.state_derivative(state, self.trolley_accel(state, command, params), params)

    def action_for(
        self,
        state: NDArray,
        accel: NDArray | float,
        speed_next: NDArray | float,
        params: PlanarCraneParams,
        dt: float,
    ) -> NDArray:
        """Normalized action (not clipped) that realizes a planned motion over one period.

        ``accel`` is the planned mean trolley acceleration over the period and
        ``speed_next`` the planned speed at its end. The acceleration drive takes ``accel``
        directly; the velocity servo gets the command that brings ``x'`` exactly to
        ``speed_next`` through its exponential response; the force drive gets the force
        that gives ``accel`` in the present state (inverse dynamics).
        """
        if self.name == "acceleration":
            return np.asarray(accel) / params.max_accel
        if self.name == "velocity":
            decay = math.exp(-dt / params.servo_time_constant)
            v = state[..., planar.X_DOT]
            return (np.asarray(speed_next) - v * decay) / (1.0 - decay) / params.max_speed
        return planar.force_for_trolley_acceleration(state, accel, params) / params.max_force

    def linearize(self, params: PlanarCraneParams) -> tuple[NDArray, NDArray]:
        """Analytic ``A`` (4x4) and ``B`` (4x1) about the hanging rest state, the input in the
        physical command's units. With the acceleration drive this is paper 001's eq. 34
        (states reordered to ``[x, x', theta, theta']``)."""
        g, l, b = params.gravity, params.rope_length, params.damping_rate
        A = np.zeros((4, 4))
        B = np.zeros((4, 1))
        A[0, 1] = A[2, 3] = 1.0
        A[3, 2], A[3, 3] = -g / l, -b
        if self.name == "acceleration":
            B[1, 0], B[3, 0] = 1.0, 1.0 / l
        elif self.name == "velocity":
            tau = params.servo_time_constant
            A[1, 1], A[3, 1] = -1.0 / tau, -1.0 / (tau * l)
            B[1, 0], B[3, 0] = 1.0 / tau, 1.0 / (tau * l)
        else:
            M, m, D = params.trolley_mass, params.payload_mass, params.trolley_friction
            row = np.array([0.0, -D / M, -m * g / M, -m * l * b / M])
            A[1] = row
            A[3] = row / l + np.array([0.0, 0.0, -g / l, -b])
            B[1, 0], B[3, 0] = 1.0 / M, 1.0 / (M * l)
        return A, B


def make_actuator(name: str) -> Actuator:
    """Actuator by name; raises ``ValueError`` naming the allowed ones."""
    if name not in ACTUATORS:
        raise ValueError(f"unknown actuator {name!r}; allowed: {', '.join(ACTUATORS)}")
    return Actuator(name)
