"""Input-shaped transfer while hoisting: the shaper's impulses placed on the accumulated swing
phase of the changing rope length (``CraneGym/HoistCrane-v0``, planar).

With a changing rope length the swing frequency ``sqrt(g / l(t))`` changes during the move,
so a shaper convolved at fixed delays no longer cancels. Here each step of the rigid
trolley acceleration profile (at time ``s_j``, size ``da_j``) is replaced by the shaper's
steps ``A_i da_j`` at the times where the accumulated phase has advanced by the shaper's
phases, ``phi(t_ij) - phi(s_j) = phi_i`` (:func:`baselines.input_shaping.swing_phase` of
the planned hoist profile). The shaped copies of a ramp's two edges are then spaced
differently, so a ramp no longer gains exactly ``a t``: the deceleration ramp's length is
solved so that the move ends at rest, the ramp is shortened if the shaped cruise would
pass the speed limit, and the cruise is lengthened or shortened until the move covers the
distance exactly. The impulse amplitudes are the constant-length ones; the
swing's amplitude also scales with the length, so the cancellation is approximate.

The hoist runs the fastest trapezoid from the initial to the target length, starting with
the trolley; both axes are played through the drive's inverse (the acceleration drive takes
the period's mean acceleration, the velocity servo the command that reaches the planned
end-of-period speed).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import brentq

from baselines.input_shaping import SHAPER_DESIGNS, Shaper, swing_phase
from baselines.profiles import AccelerationProfile, trapezoid


def shape_on_phase(
    profile: AccelerationProfile, shaper: Shaper, phase: Any, horizon: float
) -> AccelerationProfile:
    """Per-step phase shaping of ``profile`` (module docstring); ``phase`` is ``phi(t)``,
    increasing, searched up to ``horizon`` [s]."""
    steps = np.diff(np.concatenate(([0.0], profile.values, [0.0])))
    times, jumps = [], []
    for s, da in zip(profile.breaks, steps):
        if da == 0.0:
            continue
        base = phase(s)
        for amp, ph in zip(shaper.amplitudes, shaper.phases):
            if ph == 0.0:
                t = float(s)
            else:
                if not phase(horizon) > base + ph:
                    raise ValueError(f"the swing phase does not advance {ph:.3f} rad within {horizon} s")
                t = brentq(lambda x, base=base, ph=ph: phase(x) - base - ph, s, horizon, xtol=1e-12)
            times.append(t)
            jumps.append(amp * da)
    order = np.argsort(times, kind="stable")
    t_sorted, j_sorted = np.asarray(times)[order], np.asarray(jumps)[order]
    breaks = np.unique(t_sorted)
    values = np.array([j_sorted[t_sorted <= b].sum() for b in breaks[:-1]])
    values[np.abs(values) < 1e-12] = 0.0
    return AccelerationProfile(breaks, values)


class HoistShapedTransfer:
    """A shaped trolley move with a simultaneous hoist move, as a policy with SB3's ``predict``.

    Parameters
    ----------
    env : gymnasium.Env
        A planar ``CraneGym/HoistCrane-v0`` env (``"acceleration"`` or ``"velocity"`` drive).
    shaper : str
        ``"zv"``, ``"zvd"`` or ``"ei"``.
    nominal : dict, optional
        Parameter overrides for the design model.
    """

    def __init__(self, env: Any, shaper: str = "zvd", nominal: dict[str, Any] | None = None) -> None:
        base = env.unwrapped
        if base.action_space.shape != (2,):
            raise ValueError(
                "HoistShapedTransfer needs the planar hoisting crane (2 actions), "
                f"got {base.action_space.shape}"
            )
        if shaper not in SHAPER_DESIGNS:
            raise ValueError(f"unknown shaper {shaper!r}; allowed: {', '.join(SHAPER_DESIGNS)}")
        self.design = base.params.replace(**nominal) if nominal else base.params
        self.drive = base.actuator if isinstance(base.actuator, str) else base.actuator.name
        self.dt = base.dt
        self.shaper = SHAPER_DESIGNS[shaper]()
        self._trolley: AccelerationProfile | None = None
        self._hoist: AccelerationProfile | None = None
        self._k = 0

    def plan(
        self, distance: float, initial_length: float, target_length: float
    ) -> tuple[AccelerationProfile, AccelerationProfile]:
        """``(trolley, hoist)`` acceleration profiles for the move."""
        p = self.design
        hoist = trapezoid(target_length - initial_length, p.hoist_max_speed, p.hoist_max_accel)
        if distance == 0.0:
            return AccelerationProfile(np.array([0.0, 0.0]), np.array([0.0])), hoist
        sign = 1.0 if distance > 0 else -1.0
        horizon = hoist.duration + abs(distance) / p.max_speed + 20.0 * p.period
        phase = swing_phase(lambda t: initial_length + hoist.position(t), p.gravity, horizon)

        def shaped(t_acc: float, cruise: float, t_dec: float) -> AccelerationProfile:
            rigid = AccelerationProfile(
                np.array([0.0, t_acc, t_acc + cruise, t_acc + cruise + t_dec]),
                sign * p.max_accel * np.array([1.0, 0.0, -1.0]),
            )
            return shape_on_phase(rigid, self.shaper, phase, horizon)

        def stopping(t_acc: float, cruise: float) -> AccelerationProfile:
            # The shaped ramps need not gain and lose the same speed when the frequency
            # changes between their edges: choose the deceleration ramp that ends at rest.
            def end_speed(t_dec: float) -> float:
                prof = shaped(t_acc, cruise, t_dec)
                return sign * prof.velocity(prof.duration)

            t_dec = brentq(end_speed, 0.5 * t_acc, 2.0 * t_acc, xtol=1e-12)
            return shaped(t_acc, cruise, t_dec)

        def peak_speed(prof: AccelerationProfile) -> float:
            return max(abs(prof.velocity(b)) for b in prof.breaks)

        def full(t_acc: float) -> AccelerationProfile:
            def miss(cruise: float) -> float:
                prof = stopping(t_acc, cruise)
                return sign * prof.position(prof.duration) - abs(distance)

            if miss(0.0) > 0:
                raise ValueError(f"distance {distance!r} m is too short for a shaped move while hoisting")
            hi = abs(distance) / p.max_speed + 1.0
            while miss(hi) < 0:
                hi *= 2.0
            return stopping(t_acc, brentq(miss, 0.0, hi, xtol=1e-10))

        t_acc = min(p.max_speed / p.max_accel, math.sqrt(abs(distance) / p.max_accel))
        prof = full(t_acc)
        for _ in range(6):  # the shaped cruise may pass the rigid one's speed: shorten the ramp
            peak = peak_speed(prof)
            if peak <= p.max_speed * (1 + 1e-6):
                break
            t_acc *= p.max_speed / peak * (1 - 1e-7)
            prof = full(t_acc)
        return prof, hoist

    def _action(
        self, profile: AccelerationProfile, t0: float, speed: float, vmax: float, amax: float
    ) -> float:
        if self.drive == "acceleration":
            return profile.mean_accel(t0, t0 + self.dt) / amax
        decay = math.exp(-self.dt / self.design.servo_time_constant)
        return (profile.velocity(t0 + self.dt) - speed * decay) / (1.0 - decay) / vmax

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=float).reshape(-1)
        starting = episode_start is not None and bool(np.asarray(episode_start).ravel()[0])
        if starting or self._trolley is None:
            self._trolley, self._hoist = self.plan(-obs[0], obs[4], obs[4] - obs[6])
            self._k = 0
        t0 = self._k * self.dt
        self._k += 1
        p = self.design
        u = [
            self._action(self._trolley, t0, obs[1], p.max_speed, p.max_accel),
            self._action(self._hoist, t0, obs[5], p.hoist_max_speed, p.hoist_max_accel),
        ]
        return np.clip(np.asarray(u, dtype=np.float32), -1.0, 1.0), state


__all__ = ["HoistShapedTransfer", "shape_on_phase"]
