"""Property test of the Gymnasium contract: over parameters drawn across their documented
ranges, every drive and backend, and action sequences with extremes, no exception, no NaN or
out-of-space observation, no state jump, a finite reward. The example budget keeps it inside
CI; ``benchmarks/fuzz_contract.py`` runs the same cases for 10^6 steps and more."""

from __future__ import annotations

import numpy as np
from env_fuzz import draw_case, run_case
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(st.integers(min_value=0, max_value=2**32 - 1))
def test_no_exception_nan_jump_or_out_of_space_observation(seed):
    case = draw_case(np.random.default_rng(seed))
    result = run_case(case)
    assert result["refused"] or result["steps"] == len(case["actions"])


@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(st.integers(min_value=0, max_value=2**32 - 1))
def test_the_flexible_rope_too(seed):
    rng = np.random.default_rng(seed)
    case = draw_case(rng, flexible=True)
    while case["env_id"] != "CraneGym/Crane1DFlexible-v0":
        case = draw_case(rng, flexible=True)
    case["actions"] = case["actions"][:120]
    run_case(case)
