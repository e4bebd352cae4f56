"""SB3 trains from a random initial policy without an exception, on the crane where random
exploration used to crash within 148 timesteps (paper 001's 0.3 m rope). The full run, 20k
steps of PPO and SAC on every id, is ``benchmarks/sb3_smoke.py``."""

from __future__ import annotations

import pytest
import sb3_smoke


@pytest.mark.parametrize("algo, steps", [("ppo", 2048), ("sac", 400)])
def test_sb3_trains_on_paper001_without_an_exception(algo, steps):
    line = sb3_smoke.run("CraneGym/Crane1D-v0", {"preset": "paper001"}, algo, steps)
    assert "swing_limit" in line  # episodes did end at the limit, and training went on
