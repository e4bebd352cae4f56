"""The trainer's knobs: one object per config key the trainer reads itself, in one ordered
registry (:data:`KNOBS`). Each part of a :class:`Knob` is optional: ``check(value, config,
algo)`` checks the value and what it conflicts with (ValueError naming it); ``training_env``
wraps the training env, in the registry's order; ``observe(value)`` is a transform of the
observation that training (the knob's wrapper) and inference
(:class:`agents.train.NormalizedPolicy`) apply with the same function; ``model`` adds to the
algorithm's constructor (returning the policy class where it sets one); ``callback`` is a
callback of the run, before the evaluation's; ``policy`` wraps the trained policy at inference.
:func:`agents.config.resolve_config` loops over the checks and :func:`agents.train.train` over
the rest: a new knob is one :class:`Knob` (its parts in the module that implements it) and its
line in :data:`KNOBS`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from crane_gym.checks import in_range


@dataclass
class Context:
    """What a knob reads while a run is wired: the agent, env id, seed, resolved config, the
    evaluation env (raw observations) and the training env as wrapped so far."""

    algo: str
    env_id: str
    seed: int
    config: dict[str, Any]
    eval_env: Any = None
    venv: Any = None


@dataclass(frozen=True)
class Knob:
    """One config key the trainer reads itself (module docstring)."""

    key: str
    check: Callable[[Any, dict[str, Any], str], Any] | None = None
    training_env: Callable[[Any, Any, Context], Any] | None = None
    observe: Callable[[Any], Callable[[np.ndarray], np.ndarray]] | None = None
    model: Callable[[Any, Context, dict[str, Any]], Any] | None = None
    callback: Callable[[Any, Context], Any] | None = None
    policy: Callable[[Any, Any, Any], Any] | None = None


def _fn(path: str) -> Callable[..., Any]:
    """``module:name``, imported when first called (the knobs' modules import SB3 and torch)."""
    module, name = path.split(":")
    return lambda *args: getattr(importlib.import_module(module), name)(*args)


def _validates(path: str) -> Callable[[Any, dict, str], Any]:
    """A check that validates the value with ``path`` and keeps it as written (the resolved
    config is saved as yml)."""
    return lambda value, config, algo: (_fn(path)(value), value)[1]


def _positive_int(key: str) -> Callable[[Any, dict, str], int]:
    return lambda value, config, algo: in_range(key, value, 1, integer=True)


def _check_residual(value: Any, config: dict, algo: str) -> dict[str, Any]:
    from agents.config import RESIDUAL, is_residual

    if not is_residual(algo):
        raise ValueError(f"{algo} learns from scratch; a residual config goes to {algo}{RESIDUAL}")
    if "obs_zoom" in config:
        raise ValueError(
            "a residual agent sees the current observation and its controller's action: no obs_zoom"
        )
    return _fn("agents.residual:check_residual")(value)


def _check_mirror(value: Any, config: dict, algo: str) -> Any:
    _fn("agents.mirror:check_mirror")(value)
    if algo != "ppo" or config.get("policy") != "MlpPolicy":
        raise ValueError(f"mirror needs ppo with MlpPolicy, got {algo} with {config.get('policy')!r}")
    return value


def _check_demonstrations(value: Any, config: dict, algo: str) -> Any:
    _fn("agents.demonstrations:check_demonstrations")(value, algo)
    return value  # as written; the callback fills in the defaults


def _check_normalize(value: Any, config: dict, algo: str) -> Any:
    if not isinstance(value, (bool, dict)):
        raise ValueError(f"normalize must be true, false or a dict of VecNormalize arguments, got {value!r}")
    return value


def _normalize(venv: Any, value: Any, ctx: Context) -> Any:
    from stable_baselines3.common.vec_env import VecNormalize

    kwargs = dict(value) if isinstance(value, dict) else {}
    kwargs.setdefault("gamma", ctx.config.get("gamma", 0.99))
    return VecNormalize(venv, **kwargs)


#: The trainer's keys, in the order their parts apply: the budget and the batched core's
#: settings, then the knobs that wrap the training env (the residual's controller, the
#: observation's zoom, the normalization on top), then the model's and the callbacks' (the
#: demonstrations before the curriculum, both before the evaluation's).
KNOBS: tuple[Knob, ...] = (
    Knob("n_timesteps", _positive_int("n_timesteps")),
    Knob("n_envs", _positive_int("n_envs")),
    Knob("env_kwargs"),
    Knob("param_pool"),
    Knob("train_task"),
    Knob("eval_freq", _positive_int("eval_freq")),
    Knob("eval_options", _validates("agents.train:check_options")),
    Knob(
        "residual",
        _check_residual,
        training_env=_fn("agents.residual:residual_env"),
        policy=_fn("agents.residual:ResidualPolicy"),
    ),
    Knob(
        "obs_zoom",
        _validates("agents.obs_zoom:check_zoom"),
        training_env=_fn("agents.obs_zoom:zoom_env"),
        observe=_fn("agents.obs_zoom:zoom_transform"),
    ),
    Knob("normalize", _check_normalize, training_env=_normalize),
    Knob("mirror", _check_mirror, model=_fn("agents.mirror:mirror_model")),
    Knob("action_noise", model=_fn("agents.train:action_noise")),
    Knob(
        "demonstrations",
        _check_demonstrations,
        callback=_fn("agents.demonstrations:demonstration_callback"),
    ),
    Knob(
        "curriculum",
        lambda value, config, algo: _fn("agents.curriculum:check_curriculum")(value),
        callback=_fn("agents.curriculum:curriculum_callback"),
    ),  # fmt: skip
)

#: Keys the trainer reads itself; the rest go to the algorithm's constructor.
TRAINER_KEYS = tuple(knob.key for knob in KNOBS)
