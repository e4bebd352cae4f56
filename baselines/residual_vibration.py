r"""Paper 003's input design to reduce residual vibration of a nonlinear time-varying system.

The method (Pang & Park, sections 2-3 and 5.3), for a system :math:`\dot z = f(t, z, w)`
whose input :math:`w = \ddot q` is the acceleration of a coordinate ``q`` that must go from
rest to rest in the move time :math:`t_f` (the head's path angle :math:`\zeta` on the
paper's rig, the trolley position on a hoisting crane):

1. simulate the nonlinear system under the nominal input :math:`w_n` (the quintic
   rest-to-rest move, eq. 38) -- the nominal response :math:`z_n(t)`;
2. linearize about it, :math:`\Delta\dot z = A(t)\Delta z + B(t)\Delta w` (eqs. 13-14,
   48-50, 58), analytically or by finite differences, and integrate the state transition
   matrix :math:`\dot\Phi = A\Phi`, :math:`\Phi(0) = I` (eq. 3);
3. take the additional input as a polynomial, :math:`\Delta w = a_1 + a_2 t + \dots`
   (eqs. 7, 59), and solve the linear equations (eqs. 8-9)

   .. math:: \Delta z(t_f) = \Phi(t_f, 0)\Big[\int_0^{t_f} \Phi^{-1}(\tau, 0) B(\tau)
             \Psi(\tau)\,d\tau\Big] C

   for the coefficients :math:`C` that cancel the terminal error: zero residual swing,
   :math:`\Delta y(t_f) = -y_n(t_f)`, with the coordinate still ending at rest where it
   should, :math:`\Delta q(t_f) = \Delta\dot q(t_f) = 0` (eqs. 19-20, 60-64);
4. iterate (Fig. 2): simulate nominal plus additional input on the nonlinear system and
   use its terminal error as the new boundary condition. By default the linearization
   stays the one about the nominal response, as in the paper (a chord iteration);
   ``relinearize=True`` linearizes about the latest response instead (Newton's method).

The input is either the continuous polynomial (the paper's design) or, for playing on an
env, held over each control period at its period mean -- the same zero-order hold the env
applies, so the design's simulation is the env's.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from baselines.policy import ComputedForce, Policy, observation_index
from crane_gym.envs.transfer_core import crane_kind
from crane_gym.models import crane1d, hoisting, path
from crane_gym.models.plant import Plant

_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(6)
RTOL, ATOL = 1e-10, 1e-12


@dataclass(frozen=True)
class TerminalPlant:
    r"""A system :math:`\dot z = f(t, z, w)` to be brought to a terminal state at :math:`t_f`.

    Attributes
    ----------
    derivative : callable
        ``f(t, z, w) -> z'`` for one state ``z`` (n,) and a scalar input ``w``.
    jacobian : callable or None
        ``(t, z, w) -> (A (n, n), B (n,))``, the analytic linearization; ``None`` for
        finite differences only.
    initial_state : ndarray, shape (n,)
        :math:`z(0)`.
    final_state : ndarray, shape (n,)
        The wanted :math:`z(t_f)` (entries outside ``conditions`` are ignored).
    conditions : tuple of int
        State indices with a terminal condition; as many polynomial coefficients are used
        (eq. 9 is square).
    move_time : float
        :math:`t_f` [s].
    nominal : callable
        Nominal input :math:`w_n(t)`.
    amplitude : callable
        Residual swing amplitude [rad] of a terminal state.
    swing : tuple of int
        Indices of the swing states (for reports).
    prescribed : callable or None
        A second input the design does not change (the hoist acceleration), ``t -> value``.
    """

    derivative: Callable[[float, NDArray, float], NDArray]
    jacobian: Callable[[float, NDArray, float], tuple[NDArray, NDArray]] | None
    initial_state: NDArray
    final_state: NDArray
    conditions: tuple[int, ...]
    move_time: float
    nominal: Callable[[float], float]
    amplitude: Callable[[NDArray], float]
    swing: tuple[int, ...]
    prescribed: Callable[[float], float] | None = None


def path_plant(params: path.PathPendulumParams, move_time: float = 2.0) -> TerminalPlant:
    r"""Paper 003's rig: state ``[zeta, zeta', alpha, alpha', beta, beta']``, input
    :math:`\ddot\zeta`, nominal input the quintic of eq. 38, all six terminal conditions
    (eqs. 60-64)."""
    _check_time(move_time)
    final = np.array([params.path_angle, 0.0, 0.0, 0.0, 0.0, 0.0])
    return TerminalPlant(
        derivative=lambda t, z, w: path.state_derivative(z, w, params),
        jacobian=lambda t, z, w: path.jacobian(z, w, params),
        initial_state=np.zeros(6),
        final_state=final,
        conditions=tuple(range(6)),
        move_time=float(move_time),
        nominal=lambda t: float(path.quintic_path(t, move_time, params.path_angle)[2]),
        amplitude=lambda z: float(path.swing_amplitude(z, params)),
        swing=(path.ALPHA, path.ALPHA_DOT, path.BETA, path.BETA_DOT),
    )


def hoist_plant(
    params: Any, distance: float, initial_length: float, final_length: float, move_time: float
) -> TerminalPlant:
    """A trolley move over ``distance`` with hoisting from ``initial_length`` to
    ``final_length``, both quintic over ``move_time``; the trolley acceleration is the
    corrected input, the hoist profile prescribed. State
    ``[x, x', theta, theta', l, l']`` (:mod:`crane_gym.models.hoisting`); conditions on
    ``x, x', theta, theta'`` (the input cannot change ``l``), so the additional input is a
    cubic."""
    _check_time(move_time)
    dl = final_length - initial_length

    def hoist(t: float) -> float:
        return float(path.quintic_path(t, move_time, dl)[2])

    def derivative(t: float, z: NDArray, w: float) -> NDArray:
        return hoisting.state_derivative(z, w, hoist(t), params)

    def jac(t: float, z: NDArray, w: float) -> tuple[NDArray, NDArray]:
        th, thd, l, ld = z[hoisting.THETA], z[hoisting.THETA_DOT], z[hoisting.L], z[hoisting.L_DOT]
        g, c = params.gravity, params.pivot_damping / params.payload_mass
        num = w * math.cos(th) - g * math.sin(th) - 2.0 * ld * thd
        A = np.zeros((6, 6))
        A[hoisting.X, hoisting.X_DOT] = A[hoisting.THETA, hoisting.THETA_DOT] = 1.0
        A[hoisting.L, hoisting.L_DOT] = 1.0
        r = hoisting.THETA_DOT
        A[r, hoisting.THETA] = (-w * math.sin(th) - g * math.cos(th)) / l
        A[r, hoisting.THETA_DOT] = -2.0 * ld / l - c / l**2
        A[r, hoisting.L] = -num / l**2 + 2.0 * c * thd / l**3
        A[r, hoisting.L_DOT] = -2.0 * thd / l
        B = np.zeros(6)
        B[hoisting.X_DOT], B[r] = 1.0, math.cos(th) / l
        return A, B

    return TerminalPlant(
        derivative=derivative,
        jacobian=jac,
        initial_state=np.array([0.0, 0.0, 0.0, 0.0, initial_length, 0.0]),
        final_state=np.array([distance, 0.0, 0.0, 0.0, final_length, 0.0]),
        conditions=(hoisting.X, hoisting.X_DOT, hoisting.THETA, hoisting.THETA_DOT),
        move_time=float(move_time),
        nominal=lambda t: float(path.quintic_path(t, move_time, distance)[2]),
        amplitude=lambda z: float(
            crane1d.swing_amplitude(z[hoisting.THETA], z[hoisting.THETA_DOT], z[hoisting.L], params.gravity)
        ),
        swing=(hoisting.THETA, hoisting.THETA_DOT),
        prescribed=hoist,
    )


def _check_time(move_time: float) -> None:
    if not (isinstance(move_time, (int, float)) and math.isfinite(move_time) and move_time > 0):
        raise ValueError(f"move_time must be a finite number > 0 s, got {move_time!r}")


def finite_difference_jacobian(plant: TerminalPlant, t: float, z: NDArray, w: float, h: float = 1e-6):
    """Central-difference ``A`` (n, n) and ``B`` (n,) of ``plant.derivative``."""
    f = plant.derivative
    A = np.column_stack([(f(t, z + h * e, w) - f(t, z - h * e, w)) / (2.0 * h) for e in np.eye(len(z))])
    return A, (f(t, z, w + h) - f(t, z, w - h)) / (2.0 * h)


@dataclass
class Response:
    """A simulated move: segment boundaries, the state at each and a dense solution per
    segment."""

    times: NDArray
    states: NDArray
    segments: list[Any] = field(repr=False)

    def __call__(self, t: float) -> NDArray:
        k = min(int(np.searchsorted(self.times, t, side="right")) - 1, len(self.segments) - 1)
        return self.segments[max(k, 0)](t)

    @property
    def final(self) -> NDArray:
        return self.states[-1]


@dataclass
class Iteration:
    """One improved input: the additional input's coefficients on ``1, t, t^2, ...``
    (eq. 59) and the nonlinear response's terminal state and residual amplitude."""

    coefficients: NDArray
    terminal_state: NDArray
    residual: float
    response: Response = field(repr=False)


@dataclass
class Design:
    """Result of :func:`design`: the nominal move and each iteration's improved input;
    ``map_condition`` is the condition number of eq. 9's matrix (the terminal map of the
    polynomial coefficients), finite where the controllability Gramian (eq. 4) is not
    singular."""

    plant: TerminalPlant = field(repr=False)
    hold: float | None
    nominal: Iteration
    iterations: list[Iteration]
    map_condition: float

    def pick(self, iteration: int = -1) -> Iteration:
        """Iteration ``iteration``: 0 the nominal input, 1.. the improved ones, -1 the last."""
        every = [self.nominal, *self.iterations]
        if not -len(every) <= iteration < len(every):
            raise ValueError(f"iteration must be in [0, {len(self.iterations)}] or -1, got {iteration!r}")
        return every[iteration]

    def input(self, t: float, iteration: int = -1) -> float:
        r"""The continuous input :math:`w_n(t) + \Delta w(t)` of an iteration (0 = nominal)."""
        it = self.pick(iteration)
        return float(self.plant.nominal(t) + np.polyval(it.coefficients[::-1], t))

    def held_inputs(self, iteration: int = -1) -> NDArray:
        """The input held over each control period (the period means), shape (periods,)."""
        if self.hold is None:
            raise ValueError("the design is continuous (hold=None); it has no held inputs")
        it = self.pick(iteration)
        return InputSchedule(self.plant, self.hold).held(it.coefficients)

    @property
    def residuals(self) -> list[float]:
        """Residual swing amplitude [rad]: nominal, then after each iteration."""
        return [self.nominal.residual] + [it.residual for it in self.iterations]


class InputSchedule:
    """Segments of ``[0, t_f]`` and the input on each: the continuous polynomial (``hold=None``)
    or its mean over each control period of length ``hold``."""

    def __init__(self, plant: TerminalPlant, hold: float | None, pieces: int = 8) -> None:
        tf = plant.move_time
        if hold is None:
            self.edges = np.linspace(0.0, tf, pieces + 1)
        else:
            n = int(math.ceil(tf / hold - 1e-9))
            self.edges = np.minimum(np.arange(n + 1) * hold, tf)
        self.plant, self.hold, self.order = plant, hold, len(plant.conditions)
        self.scale = tf

    def basis(self, t: float) -> NDArray:
        """``(t / t_f)^j``, j = 0..order-1 (scaled for conditioning)."""
        return (t / self.scale) ** np.arange(self.order)

    def period_mean(self, f: Callable[[float], Any], k: int) -> Any:
        """Mean of ``f`` over segment ``k`` (6-point Gauss-Legendre: exact for the
        polynomials used here, degree <= 11)."""
        a, b = self.edges[k], self.edges[k + 1]
        nodes = 0.5 * (a + b) + 0.5 * (b - a) * _GAUSS_NODES
        return sum(0.5 * wt * np.asarray(f(x)) for wt, x in zip(_GAUSS_WEIGHTS, nodes))

    def input_fn(self, coeffs: NDArray, k: int) -> Callable[[float], float]:
        """Input on segment ``k`` for scaled coefficients ``coeffs``."""

        def w(t: float) -> float:
            return float(self.plant.nominal(t) + self.basis(t) @ coeffs)

        if self.hold is None:
            return w
        value = float(self.period_mean(w, k))
        return lambda t: value

    def basis_fn(self, k: int) -> Callable[[float], NDArray]:
        if self.hold is None:
            return self.basis
        value = self.period_mean(self.basis, k)
        return lambda t: value

    def means(self, f: Callable[[float], float]) -> NDArray:
        """Means of ``f`` over every segment, shape (segments,)."""
        return np.array([float(self.period_mean(f, k)) for k in range(len(self.edges) - 1)])

    def held(self, coeffs_t: NDArray) -> NDArray:
        scaled = coeffs_t * self.scale ** np.arange(self.order)
        return np.array([self.input_fn(scaled, k)(0.0) for k in range(len(self.edges) - 1)])


def simulate(plant: TerminalPlant, schedule: InputSchedule, coeffs: NDArray) -> Response:
    """Nonlinear response to the nominal plus additional input (scaled coefficients)."""
    z = np.asarray(plant.initial_state, dtype=float)
    states, segments = [z], []
    for k in range(len(schedule.edges) - 1):
        w = schedule.input_fn(coeffs, k)
        a, b = schedule.edges[k], schedule.edges[k + 1]
        sol = solve_ivp(
            lambda t, y, w=w: plant.derivative(t, y, w(t)), (a, b), z, method="DOP853",
            rtol=RTOL, atol=ATOL, dense_output=True,
        )  # fmt: skip
        if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
            raise RuntimeError(f"nonlinear simulation failed on [{a}, {b}] s: {sol.message}")
        z = sol.y[:, -1]
        states.append(z)
        segments.append(sol.sol)
    return Response(schedule.edges.copy(), np.array(states), segments)


def sensitivity(
    plant: TerminalPlant,
    schedule: InputSchedule,
    response: Response,
    coeffs: NDArray,
    jacobian: str = "analytic",
) -> tuple[NDArray, NDArray]:
    r"""State transition matrix :math:`\Phi(t_f, 0)` (eq. 3) and the map
    :math:`M = \Phi(t_f,0)\int_0^{t_f}\Phi^{-1}(\tau,0)B(\tau)\Psi(\tau)d\tau` from the
    (scaled) coefficients to :math:`\Delta z(t_f)` (eq. 8), about ``response``."""
    if jacobian == "analytic":
        if plant.jacobian is None:
            raise ValueError("this plant has no analytic jacobian; use jacobian='finite_difference'")
        jac = plant.jacobian
    elif jacobian == "finite_difference":

        def jac(t, z, w):
            return finite_difference_jacobian(plant, t, z, w)
    else:
        raise ValueError(f"unknown jacobian {jacobian!r}; allowed: analytic, finite_difference")
    n, m = len(plant.initial_state), schedule.order
    y = np.concatenate((np.eye(n).ravel(), np.zeros(n * m)))
    for k in range(len(schedule.edges) - 1):
        w, psi = schedule.input_fn(coeffs, k), schedule.basis_fn(k)

        def rhs(t: float, y: NDArray, w=w, psi=psi) -> NDArray:
            phi = y[: n * n].reshape(n, n)
            A, B = jac(t, response(t), w(t))
            return np.concatenate(((A @ phi).ravel(), np.outer(np.linalg.solve(phi, B), psi(t)).ravel()))

        a, b = schedule.edges[k], schedule.edges[k + 1]
        y = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
    phi = y[: n * n].reshape(n, n)
    return phi, phi @ y[n * n :].reshape(n, m)


def design(
    plant: TerminalPlant,
    iterations: int = 3,
    hold: float | None = None,
    relinearize: bool = False,
    jacobian: str = "analytic",
) -> Design:
    """Nominal input, then ``iterations`` improved additional inputs (module docstring).

    Parameters
    ----------
    plant : TerminalPlant
        The move to design: model, start and terminal conditions, duration.
    iterations : int
        Number of improved inputs (the paper uses the 3rd).
    hold : float, optional
        Control period [s] over which the input is held at its period mean; ``None``: the
        continuous polynomial input.
    relinearize : bool
        Linearize about the latest response each iteration (Newton) instead of the nominal
        response (the paper's Fig. 2).
    jacobian : str
        ``"analytic"`` or ``"finite_difference"``.

    Raises
    ------
    ValueError
        For a bad option, or a singular terminal map (no polynomial input of this order
        reaches the conditions: the controllability Gramian, eq. 4, is singular).

    Returns
    -------
    Design
        The nominal move and each iteration's input, with the terminal map's condition.
    """
    if not (isinstance(iterations, (int, np.integer)) and 0 <= iterations <= 20):
        raise ValueError(f"iterations must be an integer in [0, 20], got {iterations!r}")
    if hold is not None and not (isinstance(hold, (int, float)) and math.isfinite(hold) and hold > 0):
        raise ValueError(f"hold must be None or a control period > 0 s, got {hold!r}")
    schedule = InputSchedule(plant, hold)
    idx = list(plant.conditions)
    order = np.arange(schedule.order)

    def iteration(coeffs: NDArray, response: Response) -> Iteration:
        return Iteration(
            coeffs / schedule.scale**order, response.final, plant.amplitude(response.final), response
        )

    coeffs = np.zeros(schedule.order)
    response = simulate(plant, schedule, coeffs)
    nominal = iteration(coeffs, response)
    _, M = sensitivity(plant, schedule, response, coeffs, jacobian)
    cond = float(np.linalg.cond(M[idx]))
    if not np.isfinite(cond) or cond > 1e14:
        raise ValueError(
            f"the terminal map is singular (condition number {cond:.3g}): no input of this form exists"
        )
    done = []
    for _ in range(int(iterations)):
        error = plant.final_state[idx] - response.final[idx]
        coeffs = coeffs + np.linalg.solve(M[idx], error)
        response = simulate(plant, schedule, coeffs)
        done.append(iteration(coeffs, response))
        if relinearize:
            _, M = sensitivity(plant, schedule, response, coeffs, jacobian)
    return Design(plant, hold, nominal, done, cond)


class ResidualVibrationInput(Policy):
    """Paper 003's improved input played open loop, as a policy with SB3's ``predict``.

    On ``CraneGym/PathPendulum-v0`` the corrected input is the path acceleration; on
    ``CraneGym/HoistCrane-v0`` (acceleration drives; or the force-driven trolley, commanded
    through the design model's inverse dynamics in the observed state,
    :meth:`~crane_gym.models.forced.PointPayloadForces.force_for`) it is the trolley acceleration, with
    the hoist following a prescribed quintic from the start to the target rope length in
    the same move time. The design (:func:`design`, input held at the env's control
    period) is made at each episode start from the first observation and cached.

    Parameters
    ----------
    env : gymnasium.Env
    iterations : int
        Improved inputs to compute (the last is played; 0 plays the nominal input).
    nominal : dict, optional
        Parameter overrides for the design model (model-mismatch studies).
    move_time : float, optional
        HoistCrane: the move time [s]; default: 1.25 times the shortest quintic move
        within the trolley's and hoist's speed and acceleration limits, lengthened by 15 %
        steps (at most 7) while the improved input would exceed them. (On the path rig it
        is read from the observation.)
    relinearize, jacobian :
        As for :func:`design`.
    """

    def __init__(
        self,
        env: Any,
        iterations: int = 3,
        nominal: dict[str, Any] | None = None,
        move_time: float | None = None,
        relinearize: bool = False,
        jacobian: str = "analytic",
    ) -> None:
        base = env.unwrapped
        kind = crane_kind(env) if isinstance(getattr(base, "plant", None), Plant) else None
        # The one-axis hoisting crane only: trolley and hoist.
        if kind not in ("path", "hoist") or (kind == "hoist" and base.plant.axes != ("x", "l")):
            raise ValueError(
                f"residual_vibration_input needs CraneGym/PathPendulum-v0 or CraneGym/HoistCrane-v0, "
                f"got {base}"
            )
        if kind == "hoist" and base.actuator not in ("acceleration", "force"):
            raise ValueError(
                f"residual_vibration_input needs the 'acceleration' or 'force' drives, got {base.actuator!r}"
            )
        if move_time is not None:
            _check_time(move_time)
        self.kind = kind
        names = ("time_left",) if kind == "path" else ("position_error", "rope_length", "length_error")
        self._obs = observation_index(env, *names)
        self.params = base.nominal_params.replace(**nominal) if nominal else base.nominal_params
        self.dt = base.dt
        self.iterations, self.relinearize, self.jacobian = iterations, relinearize, jacobian
        self.move_time = move_time
        self._designs: dict[tuple, tuple[Design, NDArray]] = {}
        self._plan: NDArray | None = None
        self._k = 0
        self.design: Design | None = None
        # A force-driven trolley plays the designed acceleration through the design model's
        # inverse dynamics in the observed state (then holds it at zero acceleration).
        forced = kind == "hoist" and base.actuator == "force"
        self.computed_force = ComputedForce(env, self.params) if forced else None

    def _whole_periods(self, t: float) -> float:
        return round(math.ceil(t / self.dt - 1e-6) * self.dt, 9)

    def _hoist_time(self, distance: float, dl: float) -> float:
        p = self.params
        t = max(
            1.875 * abs(distance) / p.max_speed, math.sqrt(5.7735 * abs(distance) / p.max_accel),
            1.875 * abs(dl) / p.hoist_max_speed, math.sqrt(5.7735 * abs(dl) / p.hoist_max_accel),
        )  # fmt: skip
        return 1.25 * max(t, self.dt)

    def plan(self, observation: NDArray) -> NDArray:
        """Normalized actions per control period, shape (periods, action_dim), for the move
        that starts at ``observation``."""
        obs = np.asarray(observation, dtype=float).reshape(-1)
        if self.kind == "path":
            # The drive obeys whole control periods until t_f: the move spans all of them.
            key = (self._whole_periods(float(obs[self._obs[0]])),)
            plant = path_plant(self.params, key[0])
        else:
            error, length, length_error = (float(obs[i]) for i in self._obs)
            distance, l0 = -error, length
            lf = l0 - length_error
            if self.move_time is not None:
                return self._cached((distance, l0, lf, self._whole_periods(self.move_time)))
            # Automatic move time: lengthen it until the designed input fits the drives.
            tf = self._hoist_time(distance, lf - l0)
            for attempt in range(8):
                try:
                    return self._cached((distance, l0, lf, self._whole_periods(tf)))
                except ValueError:
                    if attempt == 7:
                        raise
                    tf *= 1.15
        return self._cached(key, plant)

    def _cached(self, key: tuple, plant: TerminalPlant | None = None) -> NDArray:
        """The actions of the design for ``key``, computed once; ``ValueError`` where the
        design does not fit the drives' limits."""
        key = tuple(round(k, 9) for k in key)
        if plant is None:
            distance, l0, lf, tf = key
            plant = hoist_plant(self.params, distance, l0, lf, tf)
        if key not in self._designs:
            d = design(plant, self.iterations, self.dt, self.relinearize, self.jacobian)
            w = d.held_inputs()
            p = self.params
            if self.kind == "path":
                actions = (w * p.radius / p.max_accel)[:, None]
            else:
                h = InputSchedule(plant, self.dt).means(plant.prescribed)
                actions = np.column_stack((w / p.max_accel, h / p.hoist_max_accel))
            if np.max(np.abs(actions)) > 1.0 + 1e-9:
                raise ValueError(
                    f"the designed input needs {np.max(np.abs(actions)):.3g} times the drive's "
                    f"acceleration limit; give a longer move time"
                )
            speed = np.cumsum(w) * self.dt * (p.radius if self.kind == "path" else 1.0)
            if np.max(np.abs(speed)) > p.max_speed * (1.0 + 1e-9):
                raise ValueError(
                    f"the designed input reaches {np.max(np.abs(speed)):.3g} m/s, beyond "
                    f"max_speed={p.max_speed} m/s; give a longer move time"
                )
            if self.kind == "hoist":
                hoist_speed = np.max(np.abs(np.cumsum(actions[:, 1]) * self.dt * p.hoist_max_accel))
                if hoist_speed > p.hoist_max_speed * (1.0 + 1e-9):
                    raise ValueError(
                        f"the hoist profile reaches {hoist_speed:.3g} m/s, beyond "
                        f"hoist_max_speed={p.hoist_max_speed} m/s; give a longer move time"
                    )
            self._designs[key] = (d, actions)
        self.design, actions = self._designs[key]
        return actions

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        if starting or self._plan is None:
            self._plan = self.plan(obs)
            self._k = 0
        dim = self._plan.shape[1]
        action = self._plan[self._k] if self._k < len(self._plan) else np.zeros(dim)
        self._k += 1
        if self.computed_force is not None:
            p = self.params
            force = self.computed_force(obs, (action[0] * p.max_accel, action[1] * p.hoist_max_accel))[0]
            action = np.array([np.clip(force, -1.0, 1.0), action[1]])
        return np.asarray(action, dtype=np.float32)
