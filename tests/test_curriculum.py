"""The tolerance curriculum: a looser settled set for the training cranes, on both the
compiled and the reference step, tightened to the task's own (or, with ``final``, below it)
and restored by the end."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from agents.core_vec_env import CoreVecEnv
from agents.curriculum import check_curriculum, scale_settled_set, tolerance_factor
from agents.train import train
from crane_gym.envs.factories import make_core


def _rest_near_the_target(
    fast: bool, factor: float, distances: tuple[float, float] = (0.02, 0.2)
) -> tuple[np.ndarray, list[str], list[int]]:
    """Two cranes at rest, by default 2 cm and 20 cm short of the target, held still for 3 s."""
    core = make_core("CraneGym/Crane1D-v0", 2, fast=fast)
    rng = np.random.default_rng(0)
    core.reset_rows(np.arange(2), [rng, rng], None)
    for i, distance in enumerate(distances):
        core.reset_one(i, rng, {"distance": distance})
    scale_settled_set(core, core.task, factor)
    rewards, ended, at = [], ["", ""], [-1, -1]
    for k in range(60):
        r, term, _, info = core.step(np.zeros((2, 1)))
        rewards.append(r)
        for i in np.flatnonzero(term):
            if not ended[i]:
                ended[i], at[i] = str(info["termination"][i]), k
    return np.array(rewards), ended, at


def test_a_looser_settled_set_settles_a_crane_the_task_does_not_on_both_steps():
    tight, tight_end, _ = _rest_near_the_target(True, 1.0)
    assert tight_end == ["", ""]  # 2 cm is outside the 1 cm tolerance
    loose, loose_end, at = _rest_near_the_target(True, 3.0)
    assert loose_end == ["settled", ""]  # inside 3 cm; 20 cm is not
    reference, reference_end, reference_at = _rest_near_the_target(False, 3.0)
    assert (reference_end, reference_at) == (loose_end, at)
    np.testing.assert_allclose(reference[: at[0] + 1], loose[: at[0] + 1], rtol=0, atol=1e-12)
    # Up to its settling the crane's rewards are the task's own: only the end moved.
    assert at[0] > 5
    np.testing.assert_array_equal(loose[: at[0] + 1, 0], tight[: at[0] + 1, 0])


@pytest.mark.parametrize("fast", [True, False])
def test_a_tighter_settled_set_holds_back_a_crane_the_task_settles(fast):
    _, own_end, _ = _rest_near_the_target(fast, 1.0, (0.007, 0.003))
    assert own_end == ["settled", "settled"]  # both inside the task's 1 cm
    _, tight_end, _ = _rest_near_the_target(fast, 0.5, (0.007, 0.003))
    assert tight_end == ["", "settled"]  # 7 mm is outside half of it, 3 mm is not


def test_scaling_by_one_restores_each_cores_own_task():
    venv = CoreVecEnv("CraneGym/Crane1D-v0", 4, {}, {"rope_length": [1.3, 1.95]})
    own = [core.task for core in venv.cores]
    venv.scale_tolerances(2.5)
    assert venv.cores[1].task.swing_tolerance == pytest.approx(2.5 * own[1].swing_tolerance)
    assert venv.cores[0].fast.task[1] == pytest.approx(2.5 * own[0].position_tolerance)
    venv.scale_tolerances(1.0)
    assert [core.task for core in venv.cores] == own
    assert dataclasses.replace(own[0]) == venv.cores[0].task


def test_the_factor_falls_geometrically_to_one_and_stays():
    spec = {"tolerance": 4.0, "until": 0.5}
    assert tolerance_factor(spec, 0, 1000) == 4.0
    assert tolerance_factor(spec, 250, 1000) == pytest.approx(2.0)
    assert tolerance_factor(spec, 500, 1000) == 1.0
    assert tolerance_factor(spec, 900, 1000) == 1.0


def test_a_final_factor_ends_the_curriculum_below_the_tasks_tolerances():
    spec = check_curriculum({"tolerance": 4.0, "until": 0.5, "final": 0.25})
    assert tolerance_factor(spec, 0, 1000) == 4.0
    assert tolerance_factor(spec, 250, 1000) == pytest.approx(1.0)
    assert tolerance_factor(spec, 500, 1000) == pytest.approx(0.25)
    assert tolerance_factor(spec, 900, 1000) == pytest.approx(0.25)
    # Left out, the curriculum ends on the task's own, and the checked entry has no final.
    assert check_curriculum({"tolerance": 4.0, "until": 0.5}) == {"tolerance": 4.0, "until": 0.5}


@pytest.mark.parametrize(
    "spec, message",
    [
        ({"tolerance": 0.5, "until": 0.5}, "tolerance is a factor on the task's tolerances, >= 1; got 0.5"),
        ({"tolerance": 2.0, "until": 0.0}, r"until is a fraction of the budget in \(0, 1\], got 0.0"),
        ({"tolerance": float("nan"), "until": 0.5}, "tolerance must be a finite number, got nan"),
        ({"tolerance": 2.0}, "curriculum must be a dict with the keys tolerance, until"),
        ({"tolerance": 2.0, "until": 0.5, "end": 0.5}, "curriculum must be a dict with the keys"),
        (
            {"tolerance": 2.0, "until": 0.5, "final": 0.0},
            r"final is the factor the training ends on, .*got 0.0",
        ),
        (
            {"tolerance": 2.0, "until": 0.5, "final": 1.5},
            r"final is the factor the training ends on, in \(0, 1\]; got 1.5",
        ),
        ({"tolerance": 2.0, "until": 0.5, "final": float("inf")}, "final must be a finite number, got inf"),
    ],
)
def test_bad_curricula_are_named(spec, message):
    with pytest.raises(ValueError, match=message):
        check_curriculum(spec)


@pytest.mark.parametrize("final", [None, 0.5])
def test_a_run_with_a_curriculum_logs_the_factor_falling_to_its_end(tmp_path, final):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    curriculum = {"tolerance": 4.0, "until": 0.5} | ({} if final is None else {"final": final})
    hp = {
        "curriculum": curriculum,
        "n_envs": 8,
        "n_steps": 16,
        "batch_size": 64,
        "n_epochs": 1,
        "eval_freq": 10_000,
        "eval_options": [{"distance": 0.5}],
        "param_pool": None,
        "policy_kwargs": {"net_arch": [8], "activation_fn": "tanh"},
    }
    run = train(
        "ppo",
        "CraneGym/Crane1D-v0",
        n_timesteps=512,
        env_kwargs={"task": {"time_limit": 4.0}},
        log_folder=tmp_path,
        progress=False,
        hyperparams=hp,
    )
    assert json.loads((run / "training.json").read_text())["timesteps"] == 512
    events = next((run / "tb").rglob("events.out.tfevents.*"))
    acc = EventAccumulator(str(events.parent))
    acc.Reload()
    factors = [e.value for e in acc.Scalars("train/tolerance_factor")]
    assert factors[0] == pytest.approx(4.0) and factors[-1] == pytest.approx(final or 1.0)
    assert all(a >= b for a, b in zip(factors, factors[1:]))
