"""Classical crane controllers as policies with Stable-Baselines3's ``predict()``.

``baselines.make(name, env, **options)`` builds one from the env's parameters (or from
``nominal=`` overrides, for model-mismatch studies).

=================  ==================================================================
name               controller
=================  ==================================================================
``uncontrolled``   paper 000, Fig. 7: a plain trapezoid to 2/3 of the top speed, then
                   stop -- the payload swings freely
``zv``             the same move at top speed, shaped by a zero-vibration shaper
``lqr_digital_redesign``
                   paper 001: continuous LQR, bilinear digital redesign (or the optimal
                   discrete LQR) and a minimal-order observer from position and angle
``zvd``, ``ei``    the top-speed trapezoid shaped by a ZVD or an EI (5 %) shaper
``anti_swing``     paper 000: speed step, velocity-form anti-swing law, pre-programmed
                   deceleration, stop-position control (``"velocity"`` actuator)
``time_optimal``   the minimum-time swing-free move of the sampled linear model (an LP)
``lqr``            saturated discrete LQR state feedback to the target, any 1D actuator
``zv_hoisting``,   HoistCrane: the shaper's impulses on the accumulated swing phase of
``zvd_hoisting``,  the changing rope length, with a simultaneous hoist trapezoid
``ei_hoisting``
``residual_vibration_input``
                   paper 003: nominal quintic plus polynomial additional inputs from the
                   linearization about the nominal response, iterated (PathPendulum,
                   HoistCrane)
``partial_state_feedback``
                   paper 002: 5/10/5 s move on the torque-driven gantry (Crane2D,
                   ``preset="paper002"``) with swing-only feedback through a torque
                   ratio (Bass-Gura), a separate gain at constant speed
=================  ==================================================================
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from baselines.anti_swing import AntiSwingController
from baselines.hoist_shaping import HoistShapedTransfer
from baselines.lqr import LQRController
from baselines.lqr_redesign import LQRDigitalRedesign
from baselines.open_loop import PlannedTransfer
from baselines.partial_state_feedback import PartialStateFeedback
from baselines.residual_vibration import ResidualVibrationInput
from baselines.time_optimal import TimeOptimalTransfer


def _uncontrolled(env: Any, cruise_fraction: float = 2.0 / 3.0, **options: Any) -> PlannedTransfer:
    speed = cruise_fraction * (env.unwrapped.params.max_speed)
    return PlannedTransfer(env, shaper=None, cruise_speed=speed, **options)


def _zv(env: Any, **options: Any) -> PlannedTransfer:
    return PlannedTransfer(env, shaper="zv", **options)


REGISTRY: dict[str, Callable[..., Any]] = {"uncontrolled": _uncontrolled, "zv": _zv}
REGISTRY["lqr_digital_redesign"] = LQRDigitalRedesign


def _zvd(env: Any, **options: Any) -> PlannedTransfer:
    return PlannedTransfer(env, shaper="zvd", **options)


def _ei(env: Any, **options: Any) -> PlannedTransfer:
    return PlannedTransfer(env, shaper="ei", **options)


REGISTRY["zvd"] = _zvd
REGISTRY["ei"] = _ei
REGISTRY["anti_swing"] = AntiSwingController
REGISTRY["time_optimal"] = TimeOptimalTransfer
REGISTRY["lqr"] = LQRController


def _hoisting(shaper: str) -> Callable[..., Any]:
    def build(env: Any, **options: Any) -> HoistShapedTransfer:
        return HoistShapedTransfer(env, shaper=shaper, **options)

    return build


for _name in ("zv", "zvd", "ei"):
    REGISTRY[f"{_name}_hoisting"] = _hoisting(_name)
REGISTRY["residual_vibration_input"] = ResidualVibrationInput
REGISTRY["partial_state_feedback"] = PartialStateFeedback


def make(name: str, env: Any, **options: Any) -> Any:
    """Build the controller ``name`` for ``env``.

    Raises
    ------
    ValueError
        For an unknown name (the message lists the known ones) or a bad option.
    """
    if name not in REGISTRY:
        raise ValueError(f"unknown controller {name!r}; allowed: {', '.join(REGISTRY)}")
    try:
        return REGISTRY[name](env, **options)
    except TypeError as exc:
        raise ValueError(f"bad options for controller {name!r}: {exc}") from None


__all__ = ["REGISTRY", "PlannedTransfer", "make"]
