"""Classical crane controllers as policies with Stable-Baselines3's ``predict()``.

``baselines.make(name, env, **options)`` builds one from the env's nominal parameters
(``env.unwrapped.nominal_params``; or from ``nominal=`` overrides, for model-mismatch
studies), never from the true ones an env's ``conditions`` draw, and it reads only the
observation. Where the conditions draw the rope length of a 1D or 2D crane, or measure it
with an error, the controller is redesigned at each episode's start on the rope length
the observation shows (:class:`baselines.measured.MeasuredRopeLength`), as a crane's
drive knows the hook's height from its hoist encoder. Names that fit several cranes build
the version for the env given: on ``CraneGym/Crane1D-v0`` (and its flexible-rope
variant) the 1D controller, on ``CraneGym/Crane2D-v0`` and ``CraneGym/HoistCrane-v0`` the
multi-axis one. A controller whose method does not cover the env raises ``ValueError``
saying so.

============================  ==================================================================
name                          controller
============================  ==================================================================
``uncontrolled``              paper 000, Fig. 7: a plain trapezoid to 2/3 of the top speed, then
                              stop -- the payload swings freely (all cranes)
``zv``, ``zvd``, ``ei``       the top-speed trapezoid shaped by a ZV, ZVD or EI (V = 1 %) shaper;
                              while hoisting the impulses sit on the accumulated swing phase
                              (:mod:`baselines.shaped_transfer`) (all cranes)
``time_optimal``              the minimum-time swing-free move of the sampled linear model, an LP;
                              per axis on the 2D crane, along the hoist's fastest profile on the
                              linear time-varying model while hoisting (all cranes)
``lqr``                       saturated discrete LQR state feedback to the target; per axis and
                              gain-scheduled on the rope length beyond 1D (all cranes)
``mpc``                       minimum-time model predictive control from the (estimated) state: a
                              shrinking-horizon QP per axis, OSQP (all cranes)
``anti_swing``                paper 000: speed step, velocity-form anti-swing law, pre-programmed
                              deceleration, stop-position control (1D, ``"velocity"`` actuator)
``lqr_digital_redesign``      paper 001: continuous LQR, bilinear digital redesign (or the optimal
                              discrete LQR) and a minimal-order observer from position and angle
                              (1D)
``partial_state_feedback``    paper 002: 5/10/5 s move on the torque-driven gantry with swing-only
                              feedback through a torque ratio (Bass-Gura), a separate gain at
                              constant speed (Crane2D, ``preset="paper002"``)
``residual_vibration_input``  paper 003: nominal quintic plus polynomial additional inputs from the
                              linearization about the nominal response, iterated (PathPendulum,
                              HoistCrane)
============================  ==================================================================
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym

from baselines.anti_swing import AntiSwingController
from baselines.axis_lqr import AxisLQR
from baselines.axis_time_optimal import AxisTimeOptimal
from baselines.estimation import KalmanPredictor, covers
from baselines.lqr import LQRController
from baselines.lqr_redesign import LQRDigitalRedesign
from baselines.measured import MeasuredRopeLength
from baselines.mpc import MPCController
from baselines.open_loop import PlannedTransfer
from baselines.partial_state_feedback import PartialStateFeedback
from baselines.residual_vibration import ResidualVibrationInput
from baselines.shaped_transfer import ShapedTransfer
from baselines.time_optimal import TimeOptimalTransfer
from crane_gym.envs.transfer_core import crane_kind

#: Names of the crane families (:func:`crane_gym.envs.transfer_core.crane_kind`).
CRANES = {"1d": "Crane1D", "2d": "Crane2D", "hoist": "HoistCrane", "path": "PathPendulum"}


def _is_1d(env: Any) -> bool:
    return crane_kind(env) == "1d"


def _only(name: str, kinds: tuple[str, ...], factory: Callable[..., Any]) -> Callable[..., Any]:
    """``factory`` for the crane families ``kinds``; a clear error for the others."""

    def build(env: Any, **options: Any) -> Any:
        kind = crane_kind(env)
        if kind not in kinds:
            covered = ", ".join(CRANES[k] for k in kinds)
            raise ValueError(f"controller {name!r} covers {covered} only, not {CRANES[kind]}")
        return factory(env, **options)

    return build


def _shaped(shaper: str | None, cruise_fraction: float = 1.0) -> Callable[..., Any]:
    """A trapezoid at ``cruise_fraction`` of the top speed shaped by ``shaper``, on any crane."""

    def build(env: Any, **options: Any) -> Any:
        if cruise_fraction != 1.0:
            options.setdefault("cruise_speed", cruise_fraction * env.unwrapped.nominal_params.max_speed)
        cls = PlannedTransfer if _is_1d(env) else ShapedTransfer
        return cls(env, shaper=shaper, **options)

    return build


def _time_optimal(env: Any, **options: Any) -> Any:
    return TimeOptimalTransfer(env, **options) if _is_1d(env) else AxisTimeOptimal(env, **options)


def _lqr(env: Any, **options: Any) -> Any:
    return LQRController(env, **options) if _is_1d(env) else AxisLQR(env, **options)


#: The cranes that carry a payload from A to B on trolley axes: every mover fits them.
MOVERS = ("1d", "2d", "hoist")

_FACTORIES: dict[str, tuple[tuple[str, ...], Callable[..., Any]]] = {
    "uncontrolled": (MOVERS, _shaped(None, cruise_fraction=2.0 / 3.0)),
    "zv": (MOVERS, _shaped("zv")),
    "zvd": (MOVERS, _shaped("zvd")),
    "ei": (MOVERS, _shaped("ei")),
    "time_optimal": (MOVERS, _time_optimal),
    "lqr": (MOVERS, _lqr),
    "mpc": (MOVERS, MPCController),
    "anti_swing": (("1d",), AntiSwingController),
    "lqr_digital_redesign": (("1d",), LQRDigitalRedesign),
    "partial_state_feedback": (("2d",), PartialStateFeedback),
    "residual_vibration_input": (("hoist", "path"), ResidualVibrationInput),
}
#: Controller name -> ``factory(env, **options)``.
REGISTRY: dict[str, Callable[..., Any]] = {n: _only(n, k, f) for n, (k, f) in _FACTORIES.items()}
#: Controller name -> the crane families it covers (keys of :data:`CRANES`).
COVERS: dict[str, tuple[str, ...]] = {n: k for n, (k, _) in _FACTORIES.items()}


def check_unchanged_spaces(env: Any, who: str) -> None:
    """Refuse an env whose wrappers change the observations or the actions.

    A classical controller reads physical observations by name and sends normalized
    actions in ``[-1, 1]`` (the unwrapped env's spaces); behind ``NormalizeObservation``,
    ``RescaleAction`` or any observation or action wrapper it would silently act on the
    wrong numbers.

    Raises
    ------
    ValueError
        Naming the first wrapper that changes them.
    """
    layer = env
    while isinstance(layer, gym.Wrapper):
        changes = []
        if (
            isinstance(layer, gym.ObservationWrapper)
            or layer.observation_space != layer.env.observation_space
        ):
            changes.append("observations")
        if isinstance(layer, gym.ActionWrapper) or layer.action_space != layer.env.action_space:
            changes.append("actions")
        if changes:
            raise ValueError(
                f"{who} reads the env's own observations and sends its own actions, but the wrapper "
                f"{type(layer).__name__} changes its {' and '.join(changes)}; build the controller on "
                f"the env inside that wrapper (e.g. env.unwrapped) and step the unwrapped env"
            )
        layer = layer.env


def make(name: str, env: Any, estimator: bool = True, **options: Any) -> Any:
    """Build the controller ``name`` for ``env``. On a point-mass crane (1D, 2D, hoisting)
    whose ``conditions`` have a sensor or a drive lag, it sees the observation through the
    Kalman filter and delay predictor a control engineer would add
    (:class:`baselines.estimation.KalmanPredictor`; ``estimator=False``: the raw observation).

    Parameters
    ----------
    name : str
        A key of :data:`REGISTRY` (``"time_optimal"``, ``"mpc"``, ``"zv"``, ...).
    env : gymnasium.Env
        The env the controller will drive (its unwrapped crane is read for the design
        model, the drive and the task).
    estimator : bool
        Put the Kalman filter and delay predictor in front where the conditions have a
        sensor or a drive lag.
    **options
        The controller's own options (its page lists them).

    Returns
    -------
    Policy
        The controller, with SB3's ``predict(observation, state, episode_start,
        deterministic)``.

    Raises
    ------
    ValueError
        For an unknown name (the message lists the known ones), a bad option, or an env the
        controller's method does not cover.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import crane_gym
    >>> env = gym.make("CraneGym/Crane1D-v0")
    >>> controller = make("time_optimal", env)
    >>> obs, _ = env.reset(seed=0, options={"distance": 1.0})
    >>> action, _ = controller.predict(obs)
    >>> action.shape, bool(-1.0 <= action[0] <= 1.0)
    ((1,), True)
    """
    if name not in REGISTRY:
        raise ValueError(f"unknown controller {name!r}; allowed: {', '.join(REGISTRY)}")
    check_unchanged_spaces(env, f"controller {name!r}")
    try:
        if _rope_length_unknown(env, options):
            controller = MeasuredRopeLength(REGISTRY[name], env, **options)
        else:
            controller = REGISTRY[name](env, **options)
    except TypeError as exc:
        raise ValueError(f"bad options for controller {name!r}: {exc}") from None
    return KalmanPredictor(controller, env) if estimator and covers(env) else controller


def _rope_length_unknown(env: Any, options: dict[str, Any]) -> bool:
    """Whether the rope length of the env's crane is a parameter the conditions draw or
    measure with an error (so the controller must take it from the observation at each
    start, :class:`baselines.measured.MeasuredRopeLength`), and the user did not fix the
    design's own."""
    base = env.unwrapped
    spec = getattr(base, "conditions", None)
    if spec is None or crane_kind(env) not in ("1d", "2d") or "rope_length" in (options.get("nominal") or {}):
        return False
    measured_badly = spec.sensor is not None and spec.sensor.rope_length_error > 0
    return ("rope_length" in spec.randomize or measured_badly) and "rope_length" in base.observation_names


__all__ = ["COVERS", "CRANES", "REGISTRY", "PlannedTransfer", "ShapedTransfer", "make"]
