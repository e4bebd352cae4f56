r"""Force drives on the trolley axes of a crane whose payload is a point mass on a rigid,
massless rope (the 2D crane, the hoisting cranes): the plant's dynamics, not the drive,
decide how the trolley and girder move, so the payload's mass changes the motion.

Each force-driven axis ``k`` moves the masses :math:`M_k` (the trolley along ``x``; girder
and trolley along ``y``) in the horizontal direction :math:`e_k`. Newton's law for those
masses, with the rope's pull on the trolley :math:`R = -(m \ddot p - m g - F_e)` (the
massless rope passes on the payload's inertia, weight and external force :math:`F_e`;
a pivot damping torque changes :math:`\ddot p`, not this balance), reads

.. math:: M_k \ddot q_k + D \dot q_k + m\, e_k \cdot \ddot p = F_k + e_k \cdot F_e .

The payload's acceleration :math:`\ddot p` is affine in the driven accelerations
:math:`\ddot q` (the swing equations are), :math:`\ddot p = \ddot p_0 + J \ddot q`, so the
force-driven accelerations solve the small linear system

.. math:: (\mathrm{diag}(M) + m E^T J)\, \ddot q = F - D \dot q + E^T F_e - m E^T \ddot p_0 ,

one per crane, with :math:`\ddot p_0` and :math:`J` read off the plant's own kinematic
equations (:meth:`~crane_gym.models.plant.Plant.derivative` at zero and at unit driven
accelerations). A kinematic axis (the hoist's winch) keeps its drive's acceleration and
enters :math:`\ddot p_0`. On the 1D crane this is paper 001's eqs. 32-33
(:func:`crane_gym.models.crane1d.trolley_acceleration_under_force`), which
``tests/test_force_drives.py`` checks it against, along with the momentum and energy a
force-free crane conserves.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from crane_gym.models.drives import Drive

SQRT2 = math.sqrt(2.0)


class PointPayloadForces:
    """Mixin of a :class:`~crane_gym.models.plant.Plant` with a point payload: force drives
    on its trolley axes (the module's equations).

    The plant provides :meth:`payload_acceleration` and, per axis, :attr:`axes` (``"x"``,
    ``"y"`` horizontal, ``"l"`` the hoist, never force-driven).
    """

    axes: tuple[str, ...]
    params: object

    def payload_acceleration(self, state: NDArray, derivative: NDArray) -> NDArray:
        """The payload's acceleration, world frame, (n, 3) [m/s^2], in ``state`` moving
        as ``derivative`` (the state's time derivative)."""
        raise NotImplementedError

    def axis_mass(self, axis: str) -> float:
        """Mass moved by a force-driven horizontal axis, besides the payload [kg]: the
        trolley along ``x``, girder and trolley along ``y``."""
        p = self.params
        if axis == "x":
            return p.trolley_mass
        if axis == "y":
            return p.trolley_mass + p.girder_mass
        raise ValueError(f"axis {axis!r} has no force drive")

    def _forced_layout(self, drives: tuple[Drive, ...]) -> tuple[list[int], list[int], NDArray]:
        """Force-driven axis indices, their horizontal directions (0 x, 1 y) and masses."""
        force = [k for k, d in enumerate(drives) if d.kind == "force"]
        for k in force:
            if self.axes[k] not in ("x", "y"):
                raise ValueError(f"axis {self.axes[k]!r} of {type(self).__name__} has no force drive")
        return (
            force,
            ["xy".index(self.axes[k]) for k in force],
            np.array([self.axis_mass(self.axes[k]) for k in force]),
        )

    def _payload_response(
        self, state: NDArray, accel: NDArray, force_axes: list[int], external_force: NDArray | None
    ) -> tuple[NDArray, NDArray]:
        """``(p0, J)``: the payload's acceleration (n, 3) at the given driven accelerations
        with the force axes' set to zero, and its change per unit acceleration of each
        force axis (n, 3, f)."""
        base = accel.copy()
        base[:, force_axes] = 0.0
        p0 = self.payload_acceleration(state, self.derivative(state, base, external_force))
        J = np.empty((state.shape[0], 3, len(force_axes)))
        for j, k in enumerate(force_axes):
            unit = base.copy()
            unit[:, k] = 1.0
            J[:, :, j] = self.payload_acceleration(state, self.derivative(state, unit, external_force)) - p0
        return p0, J

    def forced_accelerations(
        self,
        state: NDArray,
        command: NDArray,
        drives: tuple[Drive, ...],
        external_force: NDArray | None = None,
    ) -> NDArray:
        """Every driven coordinate's acceleration (n, axes) [m/s^2] under the drives' held
        commands: the kinematic ones' from their drives, the force-driven ones' from the
        module's linear system."""
        force, rows, masses = self._forced_layout(drives)
        rates = self.driven(state)[1]
        accel = np.zeros_like(rates)
        for k, drive in enumerate(drives):
            if drive.kind != "force":
                accel[:, k] = drive.acceleration(rates[:, k], command[:, k])
        p0, J = self._payload_response(state, accel, force, external_force)
        m = self.params.payload_mass
        system = m * J[:, rows, :]
        system[:, range(len(force)), range(len(force))] += masses
        rhs = command[:, force] - self.params.trolley_friction * rates[:, force] - m * p0[:, rows]
        if external_force is not None:
            rhs = rhs + external_force[:, rows]
        accel[:, force] = np.linalg.solve(system, rhs[..., None])[..., 0]
        return accel

    def derivative_forced(
        self,
        state: NDArray,
        command: NDArray,
        drives: tuple[Drive, ...],
        external_force: NDArray | None = None,
    ) -> NDArray:
        accel = self.forced_accelerations(state, command, drives, external_force)
        return self.derivative(state, accel, external_force)

    def force_for(self, state: NDArray, accel: NDArray, drives: tuple[Drive, ...]) -> NDArray:
        """Drive forces (n, f) [N] of the force-driven axes that give every driven
        coordinate the accelerations ``accel`` (n, axes) in ``state``, without external
        force: the module's equation solved for ``F`` (the drives' inverse)."""
        force, rows, masses = self._forced_layout(drives)
        accel = np.asarray(accel, dtype=float)
        rates = self.driven(state)[1]
        p = self.payload_acceleration(state, self.derivative(state, accel))
        return (
            masses * accel[:, force]
            + self.params.trolley_friction * rates[:, force]
            + self.params.payload_mass * p[:, rows]
        )

    def forced_accel_bound(
        self, drives: tuple[Drive, ...], rope_length: float, hoist_accel: float = 0.0
    ) -> float:
        r"""Largest acceleration a force-driven axis can reach [m/s^2], while the swing
        amplitude stays below 90 deg on a rope of at least ``rope_length``: the drive force
        (up to :math:`\sqrt 2 F_{max}` along an axis under the cross-coupling) and the
        rope's pull, at most :math:`m (3 g + \ddot l_{max})` plus the pivot damping's share,
        over the lightest moved mass."""
        p = self.params
        force, _, masses = self._forced_layout(drives)
        omega = math.sqrt(p.gravity / rope_length)
        damping = p.pivot_damping / (p.payload_mass * rope_length**2)
        pull = p.payload_mass * (3.0 * p.gravity + hoist_accel + rope_length * damping * SQRT2 * omega)
        top = max(drives[k].scale for k in force)
        return (SQRT2 * top + pull) / float(np.min(masses))
