"""What counts as a number in the crane settings, one definition for every check.

A real number is a Python or numpy integer or float; a bool is not (``True`` is no rope
length), nor is a complex number or a string. Numpy scalars (``np.float32(1.5)``,
``np.int64(2)``) are accepted and become Python numbers.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

import numpy as np


def as_real(value: Any) -> float | None:
    """``value`` as a Python float if it is a real number, else ``None``."""
    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, (int, float, np.integer, np.floating)):
        return float(value)
    return None


def as_integer(value: Any) -> int | None:
    """``value`` as a Python int if it is an integer (Python or numpy, not bool), else ``None``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        return None
    return int(value)


def finite_real(name: str, value: Any, what: str = "") -> float:
    """``value`` as a finite float; ``ValueError`` naming ``name`` otherwise."""
    out = as_real(value)
    if out is None or not math.isfinite(out):
        raise ValueError(f"{what}{name} must be a finite real number, got {value!r}")
    return out


def in_range(
    name: str,
    value: Any,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    integer: bool = False,
    low_open: bool = False,
    where: str = "",
) -> Any:
    """``value`` as a finite real in ``[low, high]``, or a clear error.

    Parameters
    ----------
    name : str
        The setting's name, for the message.
    value : object
        What was given.
    low, high : float
        The allowed range (infinite: unbounded on that side).
    integer : bool
        Allow integers only (Python or numpy, not bool).
    low_open : bool
        Exclude ``low`` (the range is ``(low, high]``).
    where : str
        Said after the value: the entry it sits in (``" in ppo.yml"``).

    Returns
    -------
    float or int
        ``value`` as a Python float (int with ``integer``).

    Raises
    ------
    ValueError
        Naming ``name``, the range and the value given.

    Examples
    --------
    >>> in_range("n_envs", 8, 1, integer=True)
    8
    >>> in_range("gamma", 1.5, 0, 1, low_open=True)
    Traceback (most recent call last):
    ...
    ValueError: gamma must be a number in (0, 1], got 1.5
    """
    out = as_integer(value) if integer else as_real(value)
    if out is None or not math.isfinite(out) or not (low < out if low_open else low <= out) or out > high:
        kind = "an integer" if integer else "a number" if math.isfinite(low + high) else "a finite number"
        if math.isfinite(low + high):
            kind += f" in {'(' if low_open else '['}{low:g}, {high:g}]"
        elif math.isfinite(low):
            kind += f" {'>' if low_open else '>='} {low:g}"
        raise ValueError(f"{name} must be {kind}, got {value!r}{where}")
    return out


def coerce_numbers(obj: Any) -> None:
    """Turn the numpy scalars among a frozen dataclass's fields into Python numbers (so the
    checks and ``repr`` see plain values); other values are left for the checks to judge."""
    for f in fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, np.integer):
            object.__setattr__(obj, f.name, int(value))
        elif isinstance(value, np.floating):
            object.__setattr__(obj, f.name, float(value))


def real_pair(name: str, value: Any, what: str = "") -> tuple[float, float]:
    """``value`` as a pair of finite reals (a range's low and high); ``ValueError`` naming
    ``name`` otherwise."""
    try:
        items = list(value)
    except TypeError:
        items = None
    reals = None if items is None or len(items) != 2 else [as_real(v) for v in items]
    if reals is None or any(r is None or not math.isfinite(r) for r in reals):
        raise ValueError(f"{what}{name} must be a pair (low, high) of finite real numbers, got {value!r}")
    return reals[0], reals[1]
