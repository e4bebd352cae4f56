r"""Input-shaped transfers on the 2D and the hoisting crane, the impulses placed on the
accumulated swing phase.

With the rope length changing, a shaper timed for one frequency no longer cancels the
swing. In the payload's horizontal offset from the trolley, :math:`q = l \theta`, the
linearized swing of :mod:`crane_gym.models.hoisting` is exactly

.. math:: \ddot q + \Omega^2(t)\, q = \ddot x , \qquad \Omega^2 = \frac{g - \ddot l}{l} ,

an oscillator of slowly varying frequency driven by the trolley acceleration. Its response
to an impulse at :math:`s` is, to WKB accuracy, :math:`\sin(\varphi(t) - \varphi(s)) /
\sqrt{\Omega(s) \Omega(t)}` with the accumulated phase :math:`\varphi(t) = \int_0^t \Omega`.
So a shaper's impulses cancel when they sit at *phase* offsets ``psi_k`` (``[0, pi]`` for ZV)
rather than time offsets, with amplitudes ``A_k`` re-weighted by :math:`\sqrt{\Omega}` at
their times (the ZV pair then satisfies :math:`A_0/\sqrt{\Omega_0} = A_1/\sqrt{\Omega_1}`).
Shaping a whole acceleration profile ``u(s)`` replaces each of its instants by such an
impulse sequence:

.. math:: \ddot x(t) = \sum_k w_k(s_k)\, u(s_k)\, \frac{\Omega(t)}{\Omega(s_k)}, \qquad
          \varphi(s_k) = \varphi(t) - \psi_k ,

with :math:`w_k(s) \propto A_k \sqrt{\Omega(t_k(s))}` normalized to sum to one, so the
shaped move still ends at rest. The move is then scaled to cover the distance exactly and
kept within the speed and acceleration limits.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from baselines.input_shaping import SHAPER_DESIGNS, Shaper
from baselines.policy import ComputedForce, Policy, axis_layout, hoist_index, trolley_index
from baselines.profiles import AccelerationProfile, trapezoid


def swing_frequency(
    hoist: AccelerationProfile, initial_length: float, gravity: float, grid: NDArray
) -> NDArray:
    """``Omega = sqrt((g - l'') / l)`` [rad/s] on ``grid``'s cells for the rope length
    ``initial_length + hoist``."""
    mids = 0.5 * (grid[:-1] + grid[1:])
    return np.sqrt((gravity - hoist.at(mids)) / (initial_length + hoist.positions(mids)))


def swing_response(omega: NDArray, grid: NDArray) -> tuple[NDArray, NDArray]:
    r"""Phase [rad] and gain of the swing's response to a trolley velocity kick, per kick time
    on ``grid``'s edges, for the oscillator :math:`\ddot q + \Omega^2 q = \ddot x` with
    ``omega`` constant on each cell.

    A kick at ``s`` leaves the swing at the grid's end with the complex amplitude
    :math:`c(s) = q(T) + i \dot q(T)/\Omega(T)`, computed exactly through the cells'
    transition matrices (:math:`\Phi(T, s)` applied to ``(0, 1)``). Its argument, unwrapped,
    is the accumulated phase (:math:`\varphi(s) = \int_0^s \Omega` to WKB accuracy) and
    its modulus the gain (:math:`1 / \sqrt{\Omega(s) \Omega(T)}` to WKB accuracy); using
    the exact ones removes the WKB error when the rope length changes quickly.
    """
    h = np.diff(grid)
    c, sn = np.cos(omega * h), np.sin(omega * h)
    # Row vectors psi(s) = e_i^T Phi(T, s), propagated backwards: psi(s_j) = psi(s_j+1) M_j.
    rows = np.empty((len(grid), 2, 2))
    rows[-1] = np.eye(2)
    for j in range(len(h) - 1, -1, -1):
        m = np.array([[c[j], sn[j] / omega[j]], [-omega[j] * sn[j], c[j]]])
        rows[j] = rows[j + 1] @ m
    response = rows[:, :, 1]  # Phi(T, s) (0, 1): (q(T), q'(T)) for a unit kick at s
    amplitude = response[:, 0] + 1j * response[:, 1] / omega[-1]
    phase = np.unwrap(np.angle(amplitude))
    return phase - phase[0], np.abs(amplitude)


def phase_shaped(
    base: AccelerationProfile, shaper: Shaper, phase: NDArray, gain: NDArray, grid: NDArray
) -> AccelerationProfile:
    """``base`` shaped on the swing phase (module formula), tabulated on ``grid``'s cells;
    ``phase`` and ``gain`` on the grid's edges as :func:`swing_response` gives them."""
    mids = 0.5 * (grid[:-1] + grid[1:])
    rate = np.diff(phase) / np.diff(grid)  # the phase's rate on the cells

    def time_at(ph: NDArray) -> NDArray:
        return np.interp(ph, phase, grid)

    def rate_at(t: NDArray) -> NDArray:
        return np.interp(t, mids, rate)

    def weights(s: NDArray) -> NDArray:
        ph = np.interp(s, grid, phase)
        times = [time_at(ph + psi) for psi in shaper.phases]
        raw = np.array([a / np.interp(t, grid, gain) for a, t in zip(shaper.amplitudes, times)])
        return raw / raw.sum(axis=0)

    values = np.zeros_like(mids)
    phase_mid = np.interp(mids, grid, phase)
    for k, psi in enumerate(shaper.phases):
        ph = phase_mid - psi
        ok = ph >= 0.0
        s = time_at(ph[ok])
        values[ok] += weights(s)[k] * base.at(s) * rate_at(mids[ok]) / rate_at(s)
    return AccelerationProfile(grid, values)


class ShapedTransfer(Policy):
    """A trolley move input-shaped on the swing phase while the hoist runs its own move, for
    ``CraneGym/HoistCrane-v0`` (one or two axes) and ``CraneGym/Crane2D-v0`` (no hoist), as
    a policy with SB3's ``predict``.

    At each episode start it reads the distance and the rope lengths from the first
    observation, plans the hoist as the fastest trapezoid from the starting to the target
    rope length (starting at once, concurrent with the trolley), and the trolley as a
    trapezoid along the line to the target, shaped on the accumulated swing phase of that
    rope-length history (module docstring; on a constant rope, the textbook convolution).
    Each period it commands the plan's mean accelerations through the drive's inverse, plus
    a light trolley tracking term as :class:`baselines.open_loop.PlannedTransfer` does; a
    force drive's inverse is the design model's inverse dynamics in the observed state
    (:meth:`~crane_gym.models.forced.PointPayloadForces.force_for`, the computed-force
    loop a drive engineer would close).

    Parameters
    ----------
    env : gymnasium.Env
        A ``CraneGym/HoistCrane-v0`` or ``CraneGym/Crane2D-v0`` env (acceleration, velocity
        or force drive).
    shaper : str, optional
        ``"zv"`` (default), ``"zvd"``, ``"ei"`` or ``None`` (unshaped).
    phase_aware : bool
        ``True`` (default): impulses on the swing phase of the changing rope. ``False``: the
        textbook shaper timed for the starting rope length, which hoisting detunes (for
        comparison).
    cruise_speed : float, optional
        Trolley cruise speed [m/s]; default ``max_speed``.
    nominal : dict, optional
        Parameter overrides for the design model (model-mismatch studies).
    tracking_bandwidth : float, optional
        As :class:`~baselines.open_loop.PlannedTransfer`.
    """

    def __init__(
        self,
        env: Any,
        shaper: str | None = "zv",
        phase_aware: bool = True,
        cruise_speed: float | None = None,
        nominal: dict[str, Any] | None = None,
        tracking_bandwidth: float | None = None,
    ) -> None:
        base = env.unwrapped
        cranes = "CraneGym/HoistCrane-v0 or Crane2D-v0"
        drive, self.hoisting, self.axes = axis_layout(env, "ShapedTransfer", cranes)
        if shaper is not None and shaper not in SHAPER_DESIGNS:
            raise ValueError(f"unknown shaper {shaper!r}; allowed: None, {', '.join(SHAPER_DESIGNS)}")
        self.design = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.drive = drive
        # The design model's drives: every axis's inverse comes from them.
        self.drives = type(base.plant)(self.design).make_drives(drive)
        self.dt = base.dt
        self.computed_force = ComputedForce(env, self.design) if drive == "force" else None
        trolley = trolley_index(env)
        self._errors, self._speeds = trolley[:, 0], trolley[:, 1]
        self._hoist = hoist_index(env, self.hoisting)
        self.shaper = shaper
        self.phase_aware = bool(phase_aware)
        self.cruise_speed = self.design.max_speed if cruise_speed is None else float(cruise_speed)
        if not (0 < self.cruise_speed <= self.design.max_speed):
            raise ValueError(
                f"cruise_speed must be in (0, max_speed={self.design.max_speed}], got {cruise_speed!r}"
            )
        w = min(4.0, 0.25 / self.dt) if tracking_bandwidth is None else float(tracking_bandwidth)
        self.kp, self.kv = w**2, 2.0 * w
        self._plan: tuple[AccelerationProfile, AccelerationProfile, NDArray] | None = None
        self._k = 0

    def plan(
        self, distance: float, initial_length: float, target_length: float
    ) -> tuple[AccelerationProfile, AccelerationProfile]:
        """Trolley acceleration along the move and hoist acceleration, for a transfer over
        ``distance`` [m] from rope length ``initial_length`` to ``target_length`` [m]."""
        p = self.design
        hoist = trapezoid(target_length - initial_length, p.hoist_max_speed, p.hoist_max_accel)
        if self.shaper is None or distance == 0.0:
            return trapezoid(distance, self.cruise_speed, p.max_accel), hoist
        shaper = SHAPER_DESIGNS[self.shaper]()
        speed, accel = self.cruise_speed, p.max_accel
        for _ in range(6):  # shrink the limits until the shaped move respects them
            move = trapezoid(distance, speed, accel)
            horizon = move.duration + 3.0 * shaper.phases[-1] / math.sqrt(p.gravity / p.max_rope_length)
            grid = np.linspace(0.0, horizon, int(horizon / (self.dt / 20.0)) + 2)
            if self.phase_aware:
                omega = swing_frequency(hoist, initial_length, p.gravity, grid)
                phase, gain = swing_response(omega, grid)
            else:
                phase = math.sqrt(p.gravity / initial_length) * grid
                gain = np.ones_like(grid)
            shaped = phase_shaped(move, shaper, phase, gain, grid)
            shaped = _rest_to_rest(_trim(shaped), distance)
            v_peak = float(np.max(np.abs(np.cumsum(shaped.values * np.diff(shaped.breaks)))))
            a_peak = float(np.max(np.abs(shaped.values)))
            if v_peak <= p.max_speed * (1 + 1e-9) and a_peak <= p.max_accel * (1 + 1e-9):
                break
            speed *= min(1.0, p.max_speed / v_peak) * 0.999
            accel *= min(1.0, p.max_accel / a_peak) * 0.999
        return shaped, hoist

    def _start(self, obs: NDArray) -> None:
        k = self.axes
        error = obs[self._errors]
        length = obs[self._hoist[0]]
        length_error = obs[self._hoist[2]] if self.hoisting else 0.0
        distance = float(np.linalg.norm(error))
        self._direction = -error / distance if distance > 0 else np.zeros(k)
        move, hoist = self.plan(distance, float(length), float(length - length_error))
        self._plan = (move, hoist, error.copy())
        self._k = 0

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        if starting or self._plan is None:
            self._start(obs)
        move, hoist, start_error = self._plan
        t0, t1 = self._k * self.dt, (self._k + 1) * self.dt
        self._k += 1
        v_ref, x_ref = move.integral(t0)
        position = start_error + self._direction * x_ref  # relative to the target
        velocity_ref = self._direction * v_ref
        error, velocity = obs[self._errors], obs[self._speeds]
        correction = self.kp * (position - error) + self.kv * (velocity_ref - velocity)
        accel = self._direction * move.mean_accel(t0, t1) + correction
        speed_next = self._direction * move.velocity(t1) + correction * self.dt
        hoist_accel = hoist.mean_accel(t0, t1)
        if self.computed_force is not None:
            # The force that gives the planned accelerations in the observed state.
            u = self.computed_force(obs, np.append(accel, hoist_accel) if self.hoisting else accel)
        else:
            u = self.drives[0].action_for(velocity, accel, speed_next, self.dt)
        if self.hoisting:
            hoist_drive = self.drives[-1]
            speed = obs[self._hoist[1]]
            u = np.append(u, hoist_drive.action_for(speed, hoist_accel, hoist.velocity(t1), self.dt))
        return np.clip(np.asarray(u, dtype=np.float32), -1.0, 1.0)


def _rest_to_rest(profile: AccelerationProfile, distance: float) -> AccelerationProfile:
    """Scale the profile's accelerating and braking parts (by factors near one) so that it
    ends exactly at rest after exactly ``distance``: the shaping formula guarantees both
    only up to its tabulation error."""
    h = np.diff(profile.breaks)
    end = profile.duration
    mids = 0.5 * (profile.breaks[:-1] + profile.breaks[1:])
    parts = [
        np.where(profile.values > 0, profile.values, 0.0),
        np.where(profile.values < 0, profile.values, 0.0),
    ]
    # Final speed and final position are linear in each part: sum a h and sum a h (T - t).
    system = np.array([[np.sum(a * h) for a in parts], [np.sum(a * h * (end - mids)) for a in parts]])
    factors = np.linalg.solve(system, [0.0, distance])
    return AccelerationProfile(profile.breaks, factors[0] * parts[0] + factors[1] * parts[1])


def _trim(profile: AccelerationProfile) -> AccelerationProfile:
    """Drop the tabulated profile's trailing zero cells."""
    nonzero = np.flatnonzero(np.abs(profile.values) > 0.0)
    end = int(nonzero[-1]) + 1 if len(nonzero) else 1
    return AccelerationProfile(profile.breaks[: end + 1], profile.values[:end])
