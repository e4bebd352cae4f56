"""The minimum-time swing-free move on the 2D crane and while hoisting, tracked per axis.

About the hanging payload the two-axis crane decouples into two 1D cranes, each with its own
drive limits and, on the force drive, the mass it moves
(:meth:`crane_gym.models.crane2d.Crane2DPlant.linearize`). So each axis plays its own
minimum-time move (:func:`baselines.time_optimal.time_optimal_commands`), independently: the
faster axis arrives first and holds at rest, which no joint plan can beat, since neither
axis can arrive sooner than its own least time. The move's time is the slower axis's,
the per-axis bound of :func:`baselines.time_optimal.time_optimal_bound`.

While hoisting the rope length follows the hoist's own fastest profile
(:func:`baselines.time_optimal.hoist_profile`) and each trolley axis plays the minimum-time
move of the linear time-varying model along it (:func:`baselines.time_optimal.hoisting_plan`).

Each axis tracks its planned samples with the discrete LQR of that axis's drive
(:func:`baselines.lqr.lqr_gain`), ``u = u_k - K(l) (s - s_k)``, the gain scheduled on the
observed rope length while hoisting; the hoist tracks its profile with the discrete LQR of
its own two-state model. A force drive is planned and tracked as the acceleration drive at
``max_accel``, the accelerations turned into forces by the design model's inverse dynamics
(:class:`baselines.policy.ComputedForce`, the drive's computed-force loop, as
:class:`baselines.axis_lqr.AxisLQR` does), which keeps the loop's gain where a payload of
unknown mass leaves it. After the move every loop holds the target. What the nonlinear
plant does with the linear plan (the coupling of the two swing planes, the large-angle
terms) is what the tracking corrects and the benchmark's residual swing reports.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solve_discrete_are
from scipy.signal import cont2discrete

from baselines.lqr import lqr_gain
from baselines.policy import ComputedForce, Policy, axis_layout, hoist_index, trolley_index
from baselines.time_optimal import hoisting_plan, time_optimal_commands
from crane_gym.models.drives import AccelerationDrive

#: Rope lengths in the tracking gain's schedule while hoisting.
SCHEDULE = 12


def hoist_gain(hoist: Any, dt: float) -> NDArray:
    """Discrete LQR gain (2,) of the hoist's sampled two-state model ``[l, l']`` with the
    input in its physical units, Bryson weights (1 cm, the hoist's top speed, its full
    command)."""
    rate, gain = hoist.linearization()
    A, B = np.array([[0.0, 1.0], [0.0, rate]]), np.array([[0.0], [gain]])
    Phi, Gamma, *_ = cont2discrete((A, B, np.eye(2), np.zeros((2, 1))), dt, method="zoh")
    Q = np.diag([1.0 / 0.01**2, 1.0 / hoist.max_speed**2])
    R = np.array([[1.0 / hoist.scale**2]])
    P = solve_discrete_are(Phi, Gamma, Q, R)
    return np.linalg.solve(R + Gamma.T @ P @ Gamma, Gamma.T @ P @ Phi)[0]


class AxisTimeOptimal(Policy):
    """Plays the minimum-time move of each trolley axis (and the hoist's fastest profile
    while hoisting), planned on the nominal model at the env's control period, each tracked
    by its discrete LQR; for ``CraneGym/Crane2D-v0`` and ``CraneGym/HoistCrane-v0`` (one or
    two axes) on the acceleration, velocity and force drives.

    Parameters
    ----------
    env : gymnasium.Env
    nominal : dict, optional
        Parameter overrides for the design model.
    """

    def __init__(self, env: Any, nominal: dict[str, Any] | None = None) -> None:
        base = env.unwrapped
        name, self.hoisting, self.axes = axis_layout(env, "AxisTimeOptimal", "Crane2D or HoistCrane")
        self.design = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.dt = base.dt
        self.plant = type(base.plant)(self.design)
        self.drives = self.plant.make_drives(name)
        # A force drive is commanded through the design model's inverse dynamics (the drive's
        # computed-force loop, as AxisLQR's): planned and tracked as the acceleration drive.
        self.computed_force = ComputedForce(env, self.design) if name == "force" else None
        if name == "force":
            trolley = AccelerationDrive(self.design.max_accel, self.design.max_speed)
            self.drives = (*(trolley,) * self.axes, *self.drives[self.axes :])
        self._trolley = trolley_index(env)
        self._hoist = hoist_index(env, self.hoisting)
        p = self.design
        lengths = np.linspace(p.min_rope_length, p.max_rope_length, SCHEDULE) if self.hoisting else None
        self.lengths = lengths
        self.gains = [self._schedule(k) for k in range(self.axes)]
        self.hoist_gain = hoist_gain(self.drives[-1], self.dt) if self.hoisting else None
        self._plans: dict[tuple, tuple] = {}
        self._plan: tuple = ()
        self._k = 0
        self._started = False

    def _schedule(self, axis: int) -> NDArray:
        """The axis's LQR gain (1, 4), or on the hoisting crane one per scheduled length."""
        drive, p = self.drives[axis], self.design
        if self.lengths is None:
            return lqr_gain(drive, p, self.dt)[0][0]
        return np.array(
            [lqr_gain(drive, p.replace(rope_length=float(l)), self.dt)[0][0] for l in self.lengths]
        )

    def _gain(self, axis: int, length: float) -> NDArray:
        K = self.gains[axis]
        if self.lengths is None:
            return K
        return np.array([np.interp(length, self.lengths, K[:, j]) for j in range(4)])

    def plan(self, distances: tuple[float, ...], lengths: tuple[float, float] | None = None) -> tuple:
        """Per axis ``(commands, states)``, and the hoist's ``(commands, states)`` (or None)
        of the move over ``distances`` [m] (and the rope lengths ``(initial, target)``)
        (cached)."""
        key = (tuple(float(d) for d in distances), lengths)
        if key not in self._plans:
            if self.hoisting:
                plan = hoisting_plan(self.plant, self.drives, key[0], *lengths, self.dt)
                axes = list(zip(plan.commands, plan.states))
                self._plans[key] = (axes, (plan.hoist_commands, plan.hoist_states))
            else:
                axes = [
                    time_optimal_commands(self.drives[k], self.design, d, self.dt)
                    for k, d in enumerate(key[0])
                ]
                self._plans[key] = (axes, None)
        return self._plans[key]

    @property
    def duration(self) -> float:
        """Length of the present episode's move [s]."""
        if not self._plan:
            return 0.0
        axes, hoist = self._plan
        steps = [len(u) for u, _ in axes] + ([len(hoist[0])] if hoist is not None else [])
        return max(steps) * self.dt

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        if starting or not self._started:
            distances = tuple(-float(obs[axis[0]]) for axis in self._trolley)
            lengths = None
            if self.hoisting:
                length, error = float(obs[self._hoist[0]]), float(obs[self._hoist[2]])
                lengths = (length, length - error)
            axes, hoist = self.plan(distances, lengths)
            # Planned states relative to the target, like the observation.
            self._plan = (
                [(u, s - np.array([d, 0.0, 0.0, 0.0])) for (u, s), d in zip(axes, distances)],
                hoist,
            )
            self._k = 0
            self._started = True
        k = self._k
        self._k += 1
        axes, hoist = self._plan
        length = float(obs[self._hoist[0]])
        action = []
        for axis, (commands, states) in enumerate(axes):
            u_ff, ref = (commands[k], states[k]) if k < len(commands) else (0.0, np.zeros(4))
            u = u_ff - float(self._gain(axis, length) @ (obs[self._trolley[axis]] - ref))
            action.append(u / self.drives[axis].scale)
        if hoist is not None:
            commands, states = hoist
            u_ff, ref = (commands[k], states[k]) if k < len(commands) else (0.0, states[-1])
            z = np.array([length, float(obs[self._hoist[1]])])
            action.append((u_ff - float(self.hoist_gain @ (z - ref))) / self.drives[-1].scale)
        u = np.clip(np.array(action), -1.0, 1.0)
        if self.computed_force is not None:
            accel = u * np.array([d.scale for d in self.drives])
            u[: self.axes] = self.computed_force(obs, accel)
        return np.clip(u.astype(np.float32), -1.0, 1.0)
