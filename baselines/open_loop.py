"""Planned transfers played on any actuator, as policies with SB3's ``predict``."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from baselines.input_shaping import SHAPERS
from baselines.policy import Policy, crane1d_action_for, trolley_index
from baselines.profiles import AccelerationProfile, trapezoid
from crane_gym.models.crane1d import Crane1DPlant


class PlannedTransfer(Policy):
    """Plays a trapezoidal move, optionally input-shaped, planned at each episode start.

    The plan is a trolley acceleration profile from rest to rest over the distance read
    from the first observation. Each control period the policy commands the planned mean
    acceleration and end-of-period speed through the actuator's inverse
    (:func:`baselines.policy.crane1d_action_for`), plus a light trolley tracking term
    ``k_p (x_ref - x) + k_v (v_ref - v)`` (``k_p = w^2``, ``k_v = 2 w``) that absorbs what the
    inverse cannot foresee; on the acceleration drive it is zero.

    Parameters
    ----------
    env : gymnasium.Env
        The env (its unwrapped ``params``, ``dt`` and ``actuator`` are read).
    shaper : str, optional
        ``None`` (unshaped) or a name in :data:`baselines.input_shaping.SHAPERS`, designed
        for the nominal rope length.
    cruise_speed : float, optional
        Cruise speed [m/s]; default ``max_speed``.
    nominal : dict, optional
        Parameter overrides for the design model (model-mismatch studies).
    tracking_bandwidth : float
        ``w`` of the tracking term [rad/s]; default ``min(4, 0.25 / dt)``, slow enough for the
        sampled loop to stay well damped.
    """

    def __init__(
        self,
        env: Any,
        shaper: str | None = None,
        cruise_speed: float | None = None,
        nominal: dict[str, Any] | None = None,
        tracking_bandwidth: float | None = None,
    ) -> None:
        base = env.unwrapped
        self.design = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.plant = Crane1DPlant(self.design)
        self.drive = self.plant.make_drives(base.actuator)[0]
        self.dt = base.dt
        self._obs = trolley_index(env)[0]
        self.cruise_speed = self.design.max_speed if cruise_speed is None else float(cruise_speed)
        if not (0 < self.cruise_speed <= self.design.max_speed):
            raise ValueError(
                f"cruise_speed must be in (0, max_speed={self.design.max_speed}], got {cruise_speed!r}"
            )
        if shaper is not None and shaper not in SHAPERS:
            raise ValueError(f"unknown shaper {shaper!r}; allowed: None, {', '.join(SHAPERS)}")
        self.shaper = shaper
        w = min(4.0, 0.25 / self.dt) if tracking_bandwidth is None else float(tracking_bandwidth)
        self.kp, self.kv = w**2, 2.0 * w
        self._plan: AccelerationProfile | None = None
        self._start_x = 0.0
        self._k = 0

    def plan(self, distance: float) -> AccelerationProfile:
        """The acceleration profile for a transfer of ``distance`` [m]."""
        profile = trapezoid(distance, self.cruise_speed, self.design.max_accel)
        if self.shaper is not None:
            profile = profile.shaped(*SHAPERS[self.shaper](self.design.omega))
        return profile

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        if starting or self._plan is None:
            distance = -obs[self._obs[0]]
            self._plan = self.plan(distance)
            self._start_x = -distance  # positions relative to the target
            self._k = 0
        t0, t1 = self._k * self.dt, (self._k + 1) * self.dt
        self._k += 1
        v_ref, x_ref = self._plan.integral(t0)
        v_next = self._plan.velocity(t1)
        accel = self._plan.mean_accel(t0, t1)
        physical_state = obs[self._obs]
        x, v = physical_state[0], physical_state[1]
        correction = self.kp * (self._start_x + x_ref - x) + self.kv * (v_ref - v)
        accel += correction
        v_next += correction * self.dt
        u = crane1d_action_for(self.drive, self.plant, physical_state, accel, v_next, self.dt)
        return np.clip(np.asarray(u, dtype=np.float32).reshape(1), -1.0, 1.0)
