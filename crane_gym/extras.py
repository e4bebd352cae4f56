"""The optional extras of the package and the one-line error for a missing one.

``pip install crane-gym`` brings the environments and the classical controllers; the learning
stack, the lab tools and Ray are extras (``pip install 'crane-gym[agents]'``...).

>>> from crane_gym.extras import EXTRAS
>>> sorted(EXTRAS)
['agents', 'distributed', 'lab', 'video']
"""

from __future__ import annotations

import importlib.util

#: Each extra and the modules whose presence stands for it.
EXTRAS: dict[str, tuple[str, ...]] = {
    "agents": ("stable_baselines3", "sb3_contrib", "torch", "yaml"),
    "lab": ("matplotlib", "rliable", "pandas"),
    "video": ("moviepy",),
    "distributed": ("ray", "optuna"),
}


class MissingExtra(ImportError):
    """An optional extra that a feature needs is not installed; the message says how."""


def require(extra: str, who: str) -> None:
    """Raise :class:`MissingExtra` naming ``extra`` unless its modules are installed.

    Parameters
    ----------
    extra : str
        The extra's name, a key of :data:`EXTRAS` (``"agents"``, ``"lab"``, ...).
    who : str
        What needs it, for the message (``"the agents package"``).

    Raises
    ------
    MissingExtra
        ``"<who> needs the '<extra>' extra: pip install 'crane-gym[<extra>]' (<module> is
        missing)"``, one line.
    """
    for module in EXTRAS[extra]:
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):  # a broken or blocked install counts as missing
            found = False
        if not found:
            raise MissingExtra(
                f"{who} needs the '{extra}' extra: pip install 'crane-gym[{extra}]' ({module} is missing)"
            )
