"""A curriculum on the settling tolerance: training cranes first count as settled within
looser tolerances, tightened to the task's own over the first part of the run.

A from-scratch policy explores with noise that rarely holds the payload within 1 cm, 1 cm/s
and 0.5 deg at once; until an exploring crane settles, an episode's only end is the time
limit and the shaped reward (:mod:`crane_gym.reward`) says nothing about stopping. With
the settled set ``factor`` times larger, settling is found early, and the factor shrinks
geometrically to 1 by the fraction ``until`` of the budget, after which training, like
every evaluation, uses the env's own task. The reward's terms are not changed: only when
an episode counts as settled.

An optional ``final`` factor below 1 ends the curriculum on a settled set *smaller* than the
task's: the cranes then train to arrive with less residual swing and error than an
evaluation asks for, rather than at the edge of its tolerances, where the arrival that just
settles on one rope length leaves a residual to be worked off on its neighbour. Every
evaluation (and the best-model selection) still uses the task's own tolerances.

The config key is ``curriculum: {tolerance: <start factor >= 1>, until: <fraction in (0, 1]>,
final: <end factor in (0, 1], default 1>}`` (batched core only,
:class:`agents.core_vec_env.CoreVecEnv`).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv

from agents.core_vec_env import CoreVecEnv
from crane_gym.checks import in_range


def scale_settled_set(core: Any, task: Any, factor: float) -> None:
    """Settle ``core``'s cranes within ``factor`` times ``task``'s tolerances (position,
    speed, swing amplitude) from the next step on: the core steps a copy of ``task`` with
    them scaled (the task's checks apply; its other fields, the reward and the hold are
    kept), read into the compiled step as at construction."""
    core.task = dataclasses.replace(
        task,
        position_tolerance=factor * task.position_tolerance,
        speed_tolerance=factor * task.speed_tolerance,
        swing_tolerance=factor * task.swing_tolerance,
    )
    if core.fast is not None:
        core.fast.read_task(core)


#: The keys of a ``curriculum`` entry (``final`` optional).
CURRICULUM_KEYS = ("tolerance", "until", "final")
REQUIRED_KEYS = ("tolerance", "until")


def check_curriculum(spec: Any) -> dict[str, float]:
    """``spec`` as ``{"tolerance": factor >= 1, "until": fraction in (0, 1]}`` (with
    ``"final": factor in (0, 1]`` where given), or ValueError naming what is wrong."""
    if (
        not isinstance(spec, dict)
        or not set(REQUIRED_KEYS) <= set(spec)
        or not set(spec) <= set(CURRICULUM_KEYS)
    ):
        raise ValueError(
            f"curriculum must be a dict with the keys {', '.join(REQUIRED_KEYS)} (and optionally "
            f"final), got {spec!r}"
        )
    for name, value in spec.items():
        in_range(f"curriculum {name}", value)
    factor, until = spec["tolerance"], spec["until"]
    if factor < 1:
        raise ValueError(f"curriculum tolerance is a factor on the task's tolerances, >= 1; got {factor!r}")
    if not 0 < until <= 1:
        raise ValueError(f"curriculum until is a fraction of the budget in (0, 1], got {until!r}")
    checked = {"tolerance": float(factor), "until": float(until)}
    if "final" in spec:
        if not 0 < spec["final"] <= 1:
            raise ValueError(
                f"curriculum final is the factor the training ends on, in (0, 1]; got {spec['final']!r}"
            )
        checked["final"] = float(spec["final"])
    return checked


def tolerance_factor(spec: dict[str, float], timesteps: int, budget: int) -> float:
    """The factor at ``timesteps`` of ``budget``: ``tolerance`` at the start, falling
    geometrically to ``final`` (default 1) at ``until * budget``, then ``final``."""
    done = min(1.0, timesteps / (spec["until"] * budget))
    return spec["tolerance"] ** (1.0 - done) * spec.get("final", 1.0) ** done


def core_env(venv: VecEnv, what: str = "a tolerance curriculum") -> CoreVecEnv:
    """The batched core under ``venv``'s wrappers (normalization, zoom, residual); the
    ValueError where there is none names ``what`` needs it."""
    env: Any = venv
    while not isinstance(env, CoreVecEnv):
        if not hasattr(env, "venv"):
            raise ValueError(f"{what} needs the batched core (CoreVecEnv), got {type(env).__name__}")
        env = env.venv
    return env


class ToleranceCurriculum(BaseCallback):
    """Scale the training cranes' tolerances before each rollout (logged as
    ``train/tolerance_factor``) and restore the task's own when training ends.

    Parameters
    ----------
    spec : dict
        The config's ``curriculum`` entry (:func:`check_curriculum`).
    budget : int
        The run's ``n_timesteps``.
    """

    def __init__(self, spec: dict[str, Any], budget: int) -> None:
        super().__init__(verbose=0)
        self.spec = check_curriculum(spec)
        self.budget = int(budget)
        self.factor = self.spec["tolerance"]

    def _on_rollout_start(self) -> None:
        self.factor = tolerance_factor(self.spec, self.num_timesteps, self.budget)
        core_env(self.training_env).scale_tolerances(self.factor)
        self.logger.record("train/tolerance_factor", self.factor)

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        self.factor = 1.0
        core_env(self.training_env).scale_tolerances(1.0)


def curriculum_callback(spec: dict[str, float], ctx: Any) -> ToleranceCurriculum:
    """The knob's callback (:data:`agents.knobs.KNOBS`) over the run's budget."""
    return ToleranceCurriculum(spec, int(ctx.config["n_timesteps"]))
