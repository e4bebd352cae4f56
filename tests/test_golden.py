"""Behaviour kept: every crane x drive x backend x condition replays its golden trajectories
(``benchmarks/golden.py``, recorded on fixed seeds and stored actions): observations, actions
and every ending bit for bit. A case whose compiled step has
since taken the branch-free sine and cosine (its kernel module's ``SINCOS``, within 1 ulp
of the C library's the recording used) replays with its states, rewards and info within
1e-10 and its observations, actions and every ending exactly. The payload's velocity among the
``state_dict()`` entries comes from the same polynomial on every crane
(:mod:`crane_gym.fast.kinematics`) and replays within 1e-10. The swing amplitude and angle are
the C library's ``asin`` and ``acos`` on every path now (the kernels' functions, which the
models call as ufuncs: :mod:`crane_gym.fast.pendulum`, :mod:`crane_gym.fast.spherical`), within
an ulp of numpy's that the MuJoCo and numpy-reference recordings used: there the rewards, the
info and the ``state_dict()`` entries derived from them replay within 1e-12, everything else
bit for bit."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import gymnasium as gym
import pytest

import crane_gym  # noqa: F401

ROOT = Path(__file__).resolve().parents[1]
ARCHIVE = ROOT / "tests" / "golden" / "trajectories.npz"
_spec = importlib.util.spec_from_file_location("golden", ROOT / "benchmarks" / "golden.py")
golden = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(golden)
CASES, ARRAYS = golden.load(ARCHIVE)


def test_the_archive_holds_every_case_the_recorder_knows():
    assert [c[0] for c in CASES] == [c[0] for c in golden.CASES]


@pytest.mark.parametrize("name, env_id, kwargs", CASES, ids=[c[0] for c in CASES])
def test_replay_is_bit_identical(name, env_id, kwargs):
    worst = golden.compare(name, env_id, kwargs, ARRAYS)
    assert set(worst) >= {"obs", "reward", "terminated", "truncated", "info", "state", "actions"}
    env = gym.make(env_id, **kwargs)
    fast = env.unwrapped.core.fast
    env.close()
    # The payload's velocity in state_dict() takes the branch-free sine and cosine everywhere.
    assert worst.get("payload_velocity", 0.0) <= 1e-10, worst
    worst.pop("payload_velocity", None)
    if fast is not None and getattr(fast.module, "SINCOS", "libm") == "polynomial":
        assert all(worst[k] <= 1e-10 for k in ("state", "reward", "info")), worst
        assert all(worst[k] == 0.0 for k in worst if k not in ("state", "reward", "info")), worst
    else:
        assert all(worst[k] <= 1e-12 for k in ("state", "reward", "info")), worst
        assert all(worst[k] == 0.0 for k in worst if k not in ("state", "reward", "info")), worst
