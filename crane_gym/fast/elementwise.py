"""A compiled scalar function and its numpy ufuncs as one callable for the models.

A numpy ufunc pays its type resolution on every call, and numba's dispatcher its typing of
every argument: with a dozen plain numbers either costs 10-20 us, ten times the numpy
expressions they replaced. So plain numbers go to the scalar function's Python source
(``py_func``: the same expression in the same order, on the same IEEE doubles, so the same
values as compiled), arrays to the ufuncs."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def elementwise(scalar: Callable[..., Any], *ufuncs: Callable[..., Any]) -> Callable[..., Any]:
    """``scalar`` (a compiled function of floats, returning one value or a tuple of
    ``len(ufuncs)``; its Python source runs) on plain numbers, the ``ufuncs`` (one per
    returned value) otherwise."""
    source = getattr(scalar, "py_func", scalar)

    def call(*args: Any) -> Any:
        if all(isinstance(a, float) for a in args):
            return source(*args)
        if len(ufuncs) == 1:
            return ufuncs[0](*args)
        return tuple(u(*args) for u in ufuncs)

    return call
