"""crane-gym: Gymnasium environments of overhead cranes with classical anti-sway baselines.

Importing the package registers the ids (:data:`ENV_IDS`) with Gymnasium:

>>> import gymnasium as gym
>>> import crane_gym
>>> env = gym.make("CraneGym/Crane1D-v0")
>>> obs, info = env.reset(seed=0, options={"distance": 1.5})
>>> [round(float(v), 3) for v in obs]
[-1.5, 0.0, 0.0, 0.0, 1.628]

What a user configures is here too: :class:`CraneParams`, :class:`TransferTask`,
:class:`Conditions`, :class:`SimulationDivergedError`, :func:`make_core` (the batched core)
and every env class (``Crane1DEnv``, ``Crane1DVectorEnv``, ...), the last two imported when
first used.
"""

from __future__ import annotations

import importlib
from typing import Any

from crane_gym.registration import ENV_IDS, ENVS, register_envs

register_envs()

from crane_gym.conditions.spec import Conditions  # noqa: E402
from crane_gym.errors import SimulationDivergedError  # noqa: E402
from crane_gym.evaluation import Evaluation, evaluate  # noqa: E402
from crane_gym.models.parameters import CraneParams  # noqa: E402
from crane_gym.tasks import TransferTask  # noqa: E402

__version__ = "0.1.0"

#: Names imported when first used (the env classes compile their steps).
_LAZY = {
    "make_core": "crane_gym.envs.factories",
    **{
        f"{e.stem}{kind}": f"crane_gym.envs.{e.module}"
        for e in ENVS.values()
        for kind in ("Env", "VectorEnv")
    },
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'crane_gym' has no attribute {name!r}")


__all__ = [
    "ENV_IDS",
    "Conditions",
    "CraneParams",
    "Evaluation",
    "SimulationDivergedError",
    "TransferTask",
    "evaluate",
    "register_envs",
    "__version__",
    *sorted(_LAZY),
]
