"""The branch-free sine and cosine of the compiled steps (``crane_gym.fast.trig``) against
the C library's, and the loop over cranes that calls it compiled to packed vector
instructions (what it is for), checked in the generated code, not by timing."""

from __future__ import annotations

import math
import platform
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from crane_gym.fast.trig import sincos


@njit(error_model="numpy")
def _sincos_all(x, s, c):
    for i in range(x.size):
        s[i], c[i] = sincos(x[i])


def _ulps(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    return np.abs(got - want) / np.spacing(np.abs(want))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-10.0, 10.0, allow_nan=False), min_size=1, max_size=64))
def test_within_one_ulp_of_the_c_library(values):
    x = np.array(values)
    s, c = np.empty_like(x), np.empty_like(x)
    _sincos_all(x, s, c)
    assert np.all(_ulps(s, np.sin(x)) <= 1.0)
    assert np.all(_ulps(c, np.cos(x)) <= 1.0)


def test_dense_grid_and_the_quadrant_edges():
    edges = np.array([k * math.pi / 4 for k in range(-12, 13)])
    grid = np.linspace(-10.0, 10.0, 400_001)
    x = np.concatenate([grid, edges, np.nextafter(edges, 20), np.nextafter(edges, -20)])
    s, c = np.empty_like(x), np.empty_like(x)
    _sincos_all(x, s, c)
    assert _ulps(s, np.sin(x)).max() <= 1.0
    assert _ulps(c, np.cos(x)).max() <= 1.0
    # An identity the polynomial does not know: sin^2 + cos^2 = 1.
    assert np.abs(s * s + c * c - 1.0).max() <= 4e-16


def test_non_finite_gives_nan():
    x = np.array([np.nan, np.inf, -np.inf])
    s, c = np.empty_like(x), np.empty_like(x)
    _sincos_all(x, s, c)
    assert np.all(np.isnan(s)) and np.all(np.isnan(c))


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="reads x86-64 assembly")
def test_the_loop_over_cranes_vectorizes():
    """No call to a sine, cosine or floor routine is left in the loop, and its arithmetic is
    on packed doubles (``...pd`` on ``xmm``/``ymm``/``zmm`` registers)."""
    x = np.linspace(-1.0, 1.0, 64)
    _sincos_all(x, np.empty_like(x), np.empty_like(x))
    asm = "\n".join(_sincos_all.inspect_asm().values())
    assert not re.search(r"call\w*\s+.*(sin|cos|floor)", asm)
    assert re.search(r"\b\w*(mul|add|fmadd\w*)pd\s", asm)
