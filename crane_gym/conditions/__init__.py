"""Operating conditions of the cranes: the ``conditions`` keyword of every crane env.

Real cranes carry loads of unknown mass on ropes whose length is measured, in wind, with
angle sensors that have noise, dead band and delay, and drives that lag. ``conditions``
adds them at the seams of the step (:mod:`crane_gym.envs.transfer_core`), never in a
plant's equations: parameters drawn per episode for the plant, wind and pushes through
the external-force seam (so MuJoCo gets the same forces), the sensor on what the
observation shows, the lag on the action. The state, the reward and the settling test
use the truth.

- :mod:`crane_gym.conditions.spec`: what a spec holds, validated (:func:`parse_conditions`).
- :mod:`crane_gym.conditions.parts`: one run-time object per condition, in the registry
  :data:`~crane_gym.conditions.parts.PARTS`.
- :mod:`crane_gym.conditions.layer`: what they do at each reset and step.
- :mod:`crane_gym.conditions.robust`: the documented sets (``conditions="robust"``).
"""

from typing import Any

from crane_gym.conditions.layer import ConditionsLayer
from crane_gym.conditions.robust import NAMED, named_conditions
from crane_gym.conditions.spec import (
    AIR_DENSITY,
    RANDOMIZABLE,
    Conditions,
    DriveLag,
    Push,
    Sensor,
    Wind,
)
from crane_gym.conditions.spec import parse_conditions as _parse


def parse_conditions(spec: Any, plant: Any = None) -> Conditions | None:
    """A ``conditions`` argument as :class:`Conditions`.

    Parameters
    ----------
    spec : None, dict, str or Conditions
        ``None``, a dict of the parts (``randomize``, ``wind``, ``push``, ``sensor``,
        ``drive``, ``observe``), or the name of a documented set (:data:`NAMED`).
    plant : object, optional
        The crane whose nominal parameters a named set is built for.

    Returns
    -------
    Conditions or None
        The validated spec; ``None`` where ``spec`` is ``None`` or changes nothing.

    Raises
    ------
    ValueError
        For an unknown part, key or name, or a value the part does not allow.
    """
    if isinstance(spec, str):
        return _parse(spec, named_conditions(plant))
    return _parse(spec)


__all__ = [
    "AIR_DENSITY",
    "NAMED",
    "RANDOMIZABLE",
    "Conditions",
    "ConditionsLayer",
    "DriveLag",
    "Push",
    "Sensor",
    "Wind",
    "named_conditions",
    "parse_conditions",
]
