"""Paper 000's anti-swing crane controller: velocity-form swing damping, a pre-programmed
deceleration and stop-position control, on the velocity-servo drive.

The paper's model (eq. 2) is ``l theta'' + g theta = x''``, with ``theta > 0`` when the
payload lags, as in this package. Feeding the swing rate back to the trolley acceleration,
``x'' = -K theta'`` (eq. 3), gives ``theta'' + (K/l) theta' + (g/l) theta = 0`` (eq. 4; the
damping ratio is ``zeta = K / (2 sqrt(g l))``, the OCR'd eq. 4 drops the 2). The drive takes
a speed, so the law is applied in velocity form, integrated once and sampled (eqs. 5-6):

    ``v(k) = sat(v(k-1) - K [theta(k) - theta(k-1)])``,  ``|v| <= v_max``.

The transfer (Fig. 3, eqs. 7-11) has three phases, all in the direction of the move:

1. **Step and anti-swing** (eq. 7): the speed command steps to ``2/3 v_max`` at ``t = 0``;
   from the first sample at or after ``T1 = T/4`` (the swing's first maximum, ``T`` the
   design model's period) the anti-swing law runs from that speed.
2. **Pre-programmed deceleration** (eqs. 8-10): from ``T2`` the command falls from the
   speed ``v(T2)`` along a line and then a parabola that joins it with the same slope
   (velocity and acceleration continuous) and reaches zero at ``T4'``. With
   ``D = T4' - T2`` and the paper's switch at ``T3 = T2 + D/5`` (eq. 9), ``T3' = (T3 + T4')/2``
   (eq. 10), so the command is ``v(T2) (c - tau)/c`` for ``tau < 1/5`` and
   ``v(T2) (1 - tau)^2 / (4 c (1 - c))`` after, ``tau = (t - T2)/D``, ``c = (1 + 1/5)/2 = 0.6``;
   the deceleration covers ``dx = (31/90) D v(T2)``.
3. **Stop-position control** (eq. 11): from ``T4``, the first sample where the profile's
   command is below ``1 cm/s``, ``v(k) = K_p (x_d - x(k))``, never above the profile.

Choices where the paper leaves details open (written down here, used throughout):

* ``D`` is not printed: the paper tuned ``T3'``, ``T4'`` by experiment. Fig. 8 (1.8 m) has
  the deceleration from 4.9 s to 9.75 s, so the default is ``D0 = 4.85 s`` (1.9 periods).
* The switch to the deceleration (eq. 8, ``|x - (x_d - dx)| < 1 cm``) cannot be hit within
  1 cm at 30 cm/s sampled every 150 ms (4.5 cm a sample). Instead ``T2`` is the first sample
  where the deceleration of length ``D0`` would no longer fit, to within half a sample, and
  ``D`` is then stretched (by at most ``+-dt 45/31``) so that the sampled, held commands plus
  the servo's lag (``tau v``, design model) cover the remaining distance exactly.
* After ``T4'`` the profile is zero; eq. 11's cap is then kept at the ``1 cm/s`` threshold
  so that the position loop can still finish: ``v = sign(e) min(K_p |e|, max(v_pre, 1 cm/s))``.
* ``K_p = 0.5 /s`` (the value the paper gives for Fig. 8).
* The paper switches the anti-swing law on at 0.9 s in Fig. 8; ``T/4`` on its rig is 0.64 s,
  the first 150 ms sample after it 0.75 s. We switch at the first sample at or after ``T/4``
  (through the servo's lag the swing peaks later than ``T/4``, about 0.8 s here, which may
  be what the paper's 0.9 s reflects).

What the simulation shows (``crane_lab.reproduce.paper000``): eq. 10's line starts with a
step in the acceleration, ``-v(T2)/(0.6 D)``, which no choice of ``D`` cancels; it leaves
about ``a/g`` of swing, 0.5-0.6 deg on the paper's rig, above the env's 0.5 deg settling
tolerance. The paper reports none; its sensor, with its hysteresis near zero, may not have
shown such small angles.

Gain units: the paper quotes ``K`` in cm/s per degree; ``gain`` takes that unit and
``gain_si = gain * 0.01 * 180/pi`` [m/s per rad] is used inside.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from baselines.policy import Policy, trolley_index

#: The paper's gain unit, cm/s per degree, in m/s per radian.
CM_S_PER_DEG = 0.01 * 180.0 / math.pi

MODES = ("transfer", "damp")


def deceleration_shape(tau: float, linear_fraction: float = 0.2) -> float:
    """Normalized deceleration command ``v / v(T2)`` at ``tau = (t - T2)/D`` (paper 000, eq. 10).

    A line for ``tau < linear_fraction``, then a parabola tangent to it that reaches zero
    with zero slope at ``tau = 1``; 1 before, 0 after.
    """
    if tau <= 0.0:
        return 1.0
    if tau >= 1.0:
        return 0.0
    c = 0.5 * (1.0 + linear_fraction)
    if tau < linear_fraction:
        return (c - tau) / c
    return (1.0 - tau) ** 2 / (4.0 * c * (1.0 - c))


def deceleration_area(linear_fraction: float = 0.2) -> float:
    """``integral_0^1 deceleration_shape``: the distance of the deceleration over ``D v(T2)``
    (31/90 for the paper's 1/5)."""
    phi = linear_fraction
    c = 0.5 * (1.0 + phi)
    return phi - phi**2 / (2.0 * c) + (1.0 - phi) ** 3 / (12.0 * c * (1.0 - c))


class AntiSwingController(Policy):
    """Paper 000's controller as a policy with SB3's ``predict`` (module docstring).

    Parameters
    ----------
    env : gymnasium.Env
        A ``CraneGym/Crane1D-v0`` env with the ``"velocity"`` actuator; the paper samples
        at ``dt = 0.15`` s.
    gain : float
        Anti-swing gain ``K`` [cm/s per deg] (paper: 0, 2.5, 5, 10; 5 best).
    position_gain : float
        Stop-position gain ``K_p`` [1/s].
    step_fraction : float
        Initial speed step as a fraction of ``max_speed`` (paper: 2/3).
    deceleration_time : float
        Nominal deceleration length ``D0 = T4' - T2`` [s].
    linear_fraction : float
        Fraction of the deceleration spent on the line (paper: 1/5, eq. 9).
    stop_threshold : float
        Profile speed below which the stop-position control takes over [m/s] (paper: 1 cm/s).
    mode : str
        ``"transfer"`` (the full move) or ``"damp"`` (the anti-swing law alone from ``t = 0``
        and rest, as in the gain experiment of Fig. 6).
    damp_to_rest : bool
        Not in the paper: keep adding the anti-swing law's increments on top of the
        deceleration and stop-position commands. It removes the swing the deceleration
        leaves (module docstring) but the increments shift the stop, and the 1 cm/s creep of
        eq. 11 then takes seconds to make it up.
    nominal : dict, optional
        Parameter overrides for the design model (period, servo lag, speed limit).

    Raises
    ------
    ValueError
        If the env's actuator is not ``"velocity"`` (the law commands a speed; it is not
        translated to other drives), if ``dt`` exceeds ``T/8`` of the design model (the
        switch at ``T/4`` could not be resolved) or for a bad option.
    """

    def __init__(
        self,
        env: Any,
        gain: float = 5.0,
        position_gain: float = 0.5,
        step_fraction: float = 2.0 / 3.0,
        deceleration_time: float = 4.85,
        linear_fraction: float = 0.2,
        stop_threshold: float = 0.01,
        mode: str = "transfer",
        damp_to_rest: bool = False,
        nominal: dict[str, Any] | None = None,
    ) -> None:
        base = env.unwrapped
        if base.actuator != "velocity":
            raise ValueError(
                f"anti_swing commands the trolley speed and needs actuator='velocity', got {base.actuator!r}"
            )
        self.design = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.dt = float(base.dt)
        self._obs = trolley_index(env)[0]
        if self.dt > self.design.period / 8:
            raise ValueError(
                f"anti_swing needs dt <= T/8 = {self.design.period / 8:.3f} s of the design model, "
                f"got {self.dt}"
            )
        checks = {
            "gain": (gain, 0.0 <= gain < math.inf),
            "position_gain": (position_gain, 0.0 < position_gain < math.inf),
            "step_fraction": (step_fraction, 0.0 < step_fraction <= 1.0),
            "deceleration_time": (deceleration_time, 0.0 < deceleration_time < math.inf),
            "linear_fraction": (linear_fraction, 0.0 < linear_fraction < 1.0),
            "stop_threshold": (stop_threshold, 0.0 < stop_threshold < self.design.max_speed),
        }
        for name, (value, ok) in checks.items():
            if not ok:
                raise ValueError(f"anti_swing option {name} out of range: {value!r}")
        if mode not in MODES:
            raise ValueError(f"anti_swing mode must be one of {MODES}, got {mode!r}")
        self.gain = float(gain)
        self.gain_si = self.gain * CM_S_PER_DEG
        self.position_gain = float(position_gain)
        self.step_fraction = float(step_fraction)
        self.deceleration_time = float(deceleration_time)
        self.linear_fraction = float(linear_fraction)
        self.stop_threshold = float(stop_threshold)
        self.mode = mode
        self.damp_to_rest = bool(damp_to_rest)
        self.switch_on_time = self.design.period / 4.0
        self._area = deceleration_area(self.linear_fraction)
        self._reset()

    def _reset(self) -> None:
        self._k = 0
        self._phase = "damp" if self.mode == "damp" else "step"
        self._sign = 1.0
        self._v = 0.0  # last speed command, in the move's direction [m/s]
        self._theta = 0.0  # last measured angle, in the move's direction [rad]
        self._t2 = self._d = self._v2 = math.nan
        self._extra = 0.0  # anti-swing increment carried on through the deceleration [m/s]
        #: Phase switch times of the last episode [s]: T1, T2, T4, and the stretched D.
        self.events: dict[str, float] = {}
        #: Per step of the last episode: time [s], phase and speed command [m/s].
        self.log: list[dict[str, Any]] = []

    def _phase_speed(self, t: float) -> float:
        return self._v2 * deceleration_shape((t - self._t2) / self._d, self.linear_fraction)

    def _fits(self, remaining: float, speed: float, v2: float) -> float:
        """Deceleration length that covers ``remaining`` from command ``v2`` and actual speed
        ``speed`` (held samples: the left sum adds ``v2 dt / 2``; servo lag ``tau speed``)."""
        if v2 <= 0.0:
            return -math.inf
        lag = self.design.servo_time_constant * speed
        return (remaining - lag - 0.5 * v2 * self.dt) / (self._area * v2)

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        error, speed, theta, _ = obs[self._obs]
        if starting or self._k == 0:
            self._reset()
            self._sign = 1.0 if -error >= 0 else -1.0
            # The law's memory starts from the hanging rest, theta(-1) = 0 (paper 000, the
            # analysis of Fig. 6: with an initial swing the first sample saturates).
            self._theta = 0.0
        s = self._sign
        remaining, speed, theta = -s * error, s * speed, s * theta
        t = self._k * self.dt
        vmax = self.design.max_speed
        if self._phase == "step" and t >= self.switch_on_time - 1e-9:
            self._phase = "anti_swing"
            self.events["T1"] = t
        if self._phase == "step":
            v = self.step_fraction * vmax
        elif self._phase in ("anti_swing", "damp"):
            v = float(np.clip(self._v - self.gain_si * (theta - self._theta), -vmax, vmax))
        else:
            v = self._v
        if self.mode == "transfer" and self._phase in ("step", "anti_swing"):
            d = self._fits(remaining, speed, self._v if self._k > 0 else v)
            if d <= self.deceleration_time + 0.5 * self.dt / self._area:
                self._phase, self._t2, self._v2 = "decelerate", t, self._v if self._k > 0 else v
                self._d = max(d, self.dt)
                self.events.update(T2=t, D=self._d)
        if self._phase == "decelerate":
            v = self._phase_speed(t)
            if v < self.stop_threshold:
                self._phase = "stop"
                self.events["T4"] = t
        if self._phase == "stop":
            cap = max(self._phase_speed(t), self.stop_threshold)
            v = math.copysign(min(self.position_gain * abs(remaining), cap), remaining)
        if self.damp_to_rest and self._phase in ("decelerate", "stop"):
            self._extra -= self.gain_si * (theta - self._theta)
            v = float(np.clip(v + self._extra, -vmax, vmax))
        self._v, self._theta = v, theta
        self._k += 1
        self.log.append({"time": t, "phase": self._phase, "command": s * v})
        return np.array([s * v / vmax], dtype=np.float32)
