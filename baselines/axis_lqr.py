"""LQR state feedback per axis for the 2D crane and the hoisting crane.

About the hanging payload the two-axis crane decouples into two 1D cranes
(:meth:`crane_gym.models.crane2d.Crane2DPlant.linearize`), and while hoisting the trolley's swing
model is the 1D one at the present rope length
(:meth:`crane_gym.models.hoisting.HoistPlant.linearize`, at zero hoist speed). So each axis gets the
1D crane's saturated discrete LQR (:mod:`baselines.lqr`: Bryson weights, exact
discretization, the cruise-speed governor), and on the hoisting crane its gain is
scheduled on the rope length: designed on a grid of lengths over the rope range and
interpolated. The hoist itself runs to the target length at a speed proportional to the
length error, ``l'_c = clip(-k e_l, +-hoist_max_speed)`` with ``k = 1.5 /s``, braking well
within ``hoist_max_accel``.

On the force drive each axis commands an acceleration (the acceleration drive's LQR, within
``max_accel``) and the design model's inverse dynamics in the observed state turn the
accelerations into forces (:meth:`~crane_gym.models.forced.PointPayloadForces.force_for`):
the computed-force inner loop of a drive, which keeps the loop's gain where a payload of
unknown mass leaves it (a direct force LQR, tuned to the full force, saturates into a limit
cycle through the robust set's drive lag on a heavy load and a short rope).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from baselines.lqr import cruise_error_limit, lqr_gain
from baselines.policy import ComputedForce, Policy, axis_layout, hoist_index, trolley_index
from crane_gym.models.drives import AccelerationDrive

#: Gain of the hoist's length loop [1/s].
HOIST_GAIN = 1.5


class AxisLQR(Policy):
    """Saturated discrete LQR on each trolley axis, gain-scheduled on the rope length, as a
    policy with SB3's ``predict``; for ``CraneGym/Crane2D-v0`` and ``CraneGym/HoistCrane-v0``
    (one or two axes).

    Parameters
    ----------
    env : gymnasium.Env
        The env (its unwrapped ``params``, ``dt``, ``actuator`` and core layout are read).
    nominal : dict, optional
        Parameter overrides for the design model (model-mismatch studies).
    lengths : int
        Rope lengths in the gain schedule (hoisting crane only).
    """

    def __init__(self, env: Any, nominal: dict[str, Any] | None = None, lengths: int = 12) -> None:
        base = env.unwrapped
        name, self.hoisting, self.axes = axis_layout(env, "AxisLQR", "Crane2D or HoistCrane")
        self.design = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.dt = base.dt
        self._trolley = trolley_index(env)
        self._hoist = hoist_index(env, self.hoisting)
        p = self.design
        drives = type(base.plant)(p).make_drives(name)
        self.hoist = drives[-1] if self.hoisting else None
        # A force drive is commanded through the design model's inverse dynamics (the drive's
        # computed-force loop): the LQR is the acceleration drive's, at max_accel.
        self.computed_force = ComputedForce(env, p) if name == "force" else None
        self.drive = AccelerationDrive(p.max_accel, p.max_speed) if name == "force" else drives[0]
        grid = (
            np.linspace(p.min_rope_length, p.max_rope_length, lengths) if self.hoisting else [p.rope_length]
        )
        self.lengths = np.asarray(grid, dtype=float)
        designs = [p.replace(rope_length=float(l)) for l in self.lengths]
        gains = [lqr_gain(self.drive, d, self.dt) for d in designs]
        self.gains = np.array([k[0][0] for k in gains])  # (lengths, 4)
        self._speed_rows = np.array([np.append(k[1][1], k[2][1, 0]) for k in gains])  # Phi[1], Gamma[1]
        self.error_limits = np.array(
            [cruise_error_limit(k[0], self.drive, d) for k, d in zip(gains, designs)]
        )
        self.scale = self.drive.scale

    def _interp(self, table: NDArray, length: float) -> NDArray:
        if len(self.lengths) == 1:
            return table[0]
        cols = np.atleast_2d(table.T) if table.ndim > 1 else table[None, :]
        return np.array([np.interp(length, self.lengths, c) for c in cols]).squeeze()

    def _axis_command(self, e: NDArray, length: float) -> float:
        """Physical command of one axis for its error state ``[x - x_t, x', th, th']``."""
        K = self._interp(self.gains, length)
        limit = float(self._interp(self.error_limits, length))
        e = e.copy()
        e[0] = np.clip(e[0], -limit, limit)
        u = -float(K @ e)
        row = self._interp(self._speed_rows, length)
        free, g = float(row[:4] @ e), float(row[4])
        lo, hi = sorted(((self.design.max_speed - free) / g, (-self.design.max_speed - free) / g))
        return float(np.clip(u, lo, hi)) / self.scale

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        length = obs[self._hoist[0]]
        u = [self._axis_command(obs[axis], length) for axis in self._trolley]
        if self.hoisting:
            p = self.design
            speed, error = obs[self._hoist[1]], obs[self._hoist[2]]
            wanted = np.clip(-HOIST_GAIN * error, -p.hoist_max_speed, p.hoist_max_speed)
            if self.hoist.mode == "acceleration":
                u.append((wanted - speed) / (p.hoist_max_accel * self.dt))
            else:
                u.append(wanted / p.hoist_max_speed)
        u = np.clip(np.array(u), -1.0, 1.0)
        if self.computed_force is not None:
            accel = u * self.drive.max_accel
            if self.hoisting:
                accel[-1] = u[-1] * self.design.hoist_max_accel
            u[: self.axes] = self.computed_force(obs, accel)
        return np.clip(u.astype(np.float32), -1.0, 1.0)
