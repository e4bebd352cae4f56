"""Registration of the crane environments with Gymnasium (idempotent).

:data:`ENVS` is the one table of the crane envs: the env and vector-env classes Gymnasium
builds, and the factory of the batched core behind them
(:func:`crane_gym.envs.factories.make_core`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import gymnasium as gym


class EnvEntry(NamedTuple):
    """Where a crane env lives: its module under :mod:`crane_gym.envs`, its class name stem
    (``<stem>Env``, ``<stem>VectorEnv``), its core factory (``module:function``) and the
    arguments the id fixes (``None``: none)."""

    module: str
    stem: str
    factory: str
    kwargs: dict[str, Any] | None = None


ENVS: dict[str, EnvEntry] = {
    "CraneGym/Crane1D-v0": EnvEntry("crane1d", "Crane1D", "crane_gym.envs.factories:crane1d"),
    "CraneGym/Crane2D-v0": EnvEntry("crane2d", "Crane2D", "crane_gym.envs.factories:crane2d"),
    "CraneGym/HoistCrane-v0": EnvEntry("hoist_crane", "HoistCrane", "crane_gym.envs.factories:hoist_crane"),
    "CraneGym/PathPendulum-v0": EnvEntry(
        "path_pendulum", "PathPendulum", "crane_gym.envs.factories:path_pendulum"
    ),
    "CraneGym/Crane1DFlexible-v0": EnvEntry(
        "flexible", "Crane1DFlexible", "crane_gym.envs.factories:crane1d_flexible"
    ),
    # The robust suite (crane_gym.conditions.robust): the same cranes under real operating
    # conditions, each trolley (and girder) on its force drive, where the payload's mass
    # changes the motion; the hoist stays a stiff winch.
    "CraneGym/Crane1DRobust-v0": EnvEntry(
        "crane1d",
        "Crane1D",
        "crane_gym.envs.factories:crane1d",
        {"actuator": "force", "conditions": "robust"},
    ),
    "CraneGym/Crane2DRobust-v0": EnvEntry(
        "crane2d",
        "Crane2D",
        "crane_gym.envs.factories:crane2d",
        {"actuator": "force", "conditions": "robust"},
    ),
    "CraneGym/HoistCraneRobust-v0": EnvEntry(
        "hoist_crane",
        "HoistCrane",
        "crane_gym.envs.factories:hoist_crane",
        {"actuator": "force", "conditions": "robust"},
    ),
}
#: The robust suite's ids, each beside its nominal id.
ROBUST_IDS = {
    "CraneGym/Crane1D-v0": "CraneGym/Crane1DRobust-v0",
    "CraneGym/Crane2D-v0": "CraneGym/Crane2DRobust-v0",
    "CraneGym/HoistCrane-v0": "CraneGym/HoistCraneRobust-v0",
}
ENV_IDS = tuple(ENVS)


def make_limited(env_class: type, **kwargs: Any) -> gym.Env:
    """``env_class`` built with ``kwargs`` and wrapped in Gymnasium's
    :class:`~gymnasium.wrappers.TimeLimit` at its own time limit (``task.time_limit / dt``
    steps, which depends on the arguments), so that ``env.spec.max_episode_steps`` is set and
    wrappers such as :class:`~gymnasium.wrappers.TimeAwareObservation` work. Both truncate at
    the same step."""
    env = env_class(**kwargs)
    return gym.wrappers.TimeLimit(env, env.unwrapped.core.max_steps)


def limited(env_class: type) -> Callable[..., gym.Env]:
    """The ``make_env`` of an env module, ``gym.make``'s entry point of its ids
    (``"crane_gym.envs.<module>:make_env"``, a string, so that ``EnvSpec.to_json`` works)."""

    def make_env(**kwargs: Any) -> gym.Env:
        return make_limited(env_class, **kwargs)

    make_env.__doc__ = f"A :class:`{env_class.__name__}` in its time limit (:func:`make_limited`)."
    return make_env


def register_envs() -> None:
    """Register every crane env id; calling it again changes nothing."""
    for env_id, entry in ENVS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=f"crane_gym.envs.{entry.module}:make_env",
                vector_entry_point=f"crane_gym.envs.{entry.module}:{entry.stem}VectorEnv",
                kwargs=dict(entry.kwargs or {}),
            )
