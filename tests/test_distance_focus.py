"""Training draws concentrated on chosen distances: the task's ``distance_focus`` and
``focus_fraction`` (the mixture checked against its distribution with a Kolmogorov-Smirnov
test, one double a draw either way, bad settings refused by name; the batched core drawing
what single envs draw is checked in ``test_distance_sampling.py``), and the trainer's
``period_focus`` (:mod:`agents.focus`), whose ranges are checked against the swing period
computed here from the pendulum's own formula."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy import stats
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv

import crane_gym  # noqa: F401
from agents.config import resolve_config
from agents.curriculum import ToleranceCurriculum, core_env
from agents.focus import PeriodFocusStart, apply_period_focus, check_period_focus, focus_ranges
from agents.train import make_training_env
from crane_gym.tasks import HoistTransferTask, PlaneTransferTask, TransferTask
from tests.test_distance_sampling import FOCUS, _magnitudes


def _mixture_cdf(d):
    """The focused draw's distribution: 0.3 uniform over the two ranges (2 : 1 by length),
    0.7 uniform over 0.5-3.0 m."""
    focus = (2 / 3) * np.clip((d - 0.6) / 0.1, 0, 1) + (1 / 3) * np.clip((d - 1.2) / 0.05, 0, 1)
    return 0.3 * focus + 0.7 * np.clip((d - 0.5) / 2.5, 0, 1)


@pytest.mark.parametrize("cls", [TransferTask, PlaneTransferTask, HoistTransferTask])
def test_focused_draws_follow_the_mixture(cls):
    d = _magnitudes(cls(**FOCUS), 4000)
    assert stats.kstest(d, _mixture_cdf).pvalue > 1e-3
    # ... and not the plain uniform draw: the ranges get 30 % more than their share.
    assert stats.kstest(d, stats.uniform(0.5, 2.5).cdf).pvalue < 1e-6
    inside = ((d >= 0.6) & (d <= 0.7)) | ((d >= 1.2) & (d <= 1.25))
    assert np.mean(inside) == pytest.approx(0.3 + 0.7 * 0.15 / 2.5, abs=0.03)


def test_a_focus_takes_one_double_so_the_stream_goes_on_as_without():
    plain, focused = TransferTask(distance_range=(0.5, 3.0)), TransferTask(**FOCUS)
    a, b = np.random.default_rng(11), np.random.default_rng(11)
    signs = []
    for _ in range(200):
        da, db = plain.sample(a, None), focused.sample(b, None)
        signs.append(np.sign(da["distance"]) == np.sign(db["distance"]))
    assert all(signs)
    assert a.random() == b.random()


def test_the_focused_part_is_the_plain_draw_rescaled():
    # A double past the fraction f maps to the plain draw of (u - f) / (1 - f).
    task = TransferTask(**FOCUS)
    for u in (0.3, 0.45, 0.9, 0.999):
        drawn = task.sample(_FixedRng([u, 0.1]), None)["distance"]
        assert drawn == pytest.approx(0.5 + 2.5 * (u - 0.3) / 0.7)
    assert task.sample(_FixedRng([0.0, 0.1]), None)["distance"] == pytest.approx(0.6)
    assert task.sample(_FixedRng([0.1, 0.1]), None)["distance"] == pytest.approx(0.65)  # 1/3 of 0.15 m
    assert task.sample(_FixedRng([0.25, 0.1]), None)["distance"] == pytest.approx(1.225)


class _FixedRng:
    def __init__(self, values):
        self.values = list(values)

    def random(self):
        return self.values.pop(0)


@pytest.mark.parametrize(
    ("task", "message"),
    [
        ({"focus_fraction": 0.2}, r"focus_fraction=0.2 draws from distance_focus, whose ranges must"),
        ({"distance_focus": [(1.0, 1.2)]}, r"distance_focus \(\(1.0, 1.2\),\) is drawn from only with"),
        ({"distance_focus": [(1.0, 1.2)], "focus_fraction": 1.0}, r"focus_fraction must be in \[0, 1\)"),
        ({"distance_focus": [(1.2, 1.0)], "focus_fraction": 0.1}, r"distance_focus\[0\] must satisfy 0 <="),
        ({"distance_focus": [(1.0, 11.0)], "focus_fraction": 0.1}, r"max_distance=10.0, got \(1.0, 11.0\)"),
        ({"distance_focus": [(1.0, "a")], "focus_fraction": 0.1}, r"distance_focus\[0\] must be a pair"),
        ({"distance_focus": 5, "focus_fraction": 0.1}, "distance_focus must be a sequence of"),
        ({"distance_focus": [(1.0, 1.0)], "focus_fraction": 0.1}, "must have a length > 0"),
        ({"focus_fraction": float("nan")}, "focus_fraction"),
    ],
)
def test_bad_focus_settings_are_refused_by_name(task, message):
    with pytest.raises(ValueError, match=message):
        gym.make("CraneGym/Crane1D-v0", task=task)


# -- the trainer's period_focus ------------------------------------------------------------
SPEC = {"fraction": 0.25, "periods": [1, 2], "around": [-0.02, 0.1]}


def test_period_focus_sets_each_ropes_ranges_past_whole_periods_travel():
    config = resolve_config(
        "ppo",
        "CraneGym/Crane1D-v0",
        n_timesteps=65536,
        hyperparams={"period_focus": SPEC, "param_pool": {"rope_length": [1.0, 1.6, 2.5]}, "n_envs": 6},
    )
    cores = core_env(make_training_env(config, "CraneGym/Crane1D-v0", 0)).cores
    for core, length in zip(cores, (1.0, 1.6, 2.5)):
        v_max, g = core.params.max_speed, core.params.gravity
        travel = v_max * 2 * math.pi * math.sqrt(length / g)  # one small-angle period's travel
        expected = tuple((n * travel - 0.02, n * travel + 0.1) for n in (1, 2) if n * travel - 0.02 < 3.0)
        np.testing.assert_allclose(core.task.distance_focus, expected, rtol=1e-12)
        assert core.task.focus_fraction == 0.25
    # The draws the cranes reset with come from the ranges a quarter of the time and more.
    core = cores[1]
    drawn = core.reset_rows(np.arange(2), [np.random.default_rng(i) for i in range(2)], None)
    assert np.all(np.abs(drawn["distance"]) <= 3.0)
    rngs = [np.random.default_rng(i) for i in range(3000)]
    d = np.abs(core.task.sample_rows(rngs)["distance"])
    inside = np.zeros(d.shape, bool)
    for lo, hi in core.task.distance_focus:
        inside |= (d >= lo) & (d <= hi)
    assert np.mean(inside) == pytest.approx(0.25 + 0.75 * 0.24 / 2.5, abs=0.03)


def test_ranges_are_clipped_to_the_training_distances_and_empty_ones_dropped():
    class P:
        period_travel = 1.2  # 0.3 m/s over a 4 s period

    spec = check_period_focus({"fraction": 0.5, "periods": [1, 2, 3], "around": [-0.1, 0.1]})
    np.testing.assert_allclose(focus_ranges(P, (0.5, 2.45), spec), ((1.1, 1.3), (2.3, 2.45)), rtol=1e-12)


@pytest.mark.parametrize("start", [0.0, 0.5])
def test_a_pool_member_with_nothing_in_range_is_refused_before_the_first_step(start):
    config = resolve_config(
        "ppo",
        "CraneGym/Crane1D-v0",
        n_timesteps=65536,
        hyperparams={
            "train_task": {"distance_range": [0.1, 0.3]},
            "n_envs": 16,
            "period_focus": {**SPEC, "start": start},
        },
    )
    with pytest.raises(ValueError, match=r"period_focus: no range of \[1, 2\] periods' travel"):
        make_training_env(config, "CraneGym/Crane1D-v0", 0)


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"fraction": 0.2, "periods": [1]}, "period_focus must be a dict with the keys fraction, periods"),
        ({**SPEC, "fraction": 1.0}, r"fraction is the share of draws in \(0, 1\), got 1.0"),
        ({**SPEC, "fraction": True}, "fraction is the share"),
        ({**SPEC, "periods": [0]}, r"periods must be a non-empty list of integers >= 1, got \[0\]"),
        ({**SPEC, "periods": []}, "periods must be a non-empty list"),
        ({**SPEC, "around": [0.1, -0.1]}, r"around must be \[a, b\], finite metres with a < b"),
        ({**SPEC, "around": [0.0, float("inf")]}, "around must be"),
        ({**SPEC, "start": 1.0}, r"start is the share of the run.s budget .* in \[0, 1\), got 1.0"),
        ({**SPEC, "start": -0.1}, "start is the share"),
        ({**SPEC, "start": "late"}, "start is the share"),
        ({**SPEC, "at": 0.5}, r"and optionally start\), got"),
    ],
)
def test_bad_period_focus_is_refused_by_name(spec, message):
    with pytest.raises(ValueError, match=message):
        check_period_focus(spec)


def test_period_focus_needs_the_batched_core():
    with pytest.raises(ValueError, match="period_focus draws the batched core's tasks: vec_env must be core"):
        resolve_config("sac", "CraneGym/Crane1D-v0", hyperparams={"period_focus": SPEC, "vec_env": "dummy"})
    with pytest.raises(ValueError, match="period_focus draws the batched core's tasks"):
        apply_period_focus(object(), SPEC)
    # The late focus's callback, on a training env with no batched core, names itself (at
    # the second rollout, its start: half of a budget of 2 steps).
    model = PPO("MlpPolicy", DummyVecEnv([lambda: gym.make("CraneGym/Crane1D-v0")]), n_steps=8, batch_size=8)
    message = r"a late period_focus needs the batched core \(vec_env: core\), got DummyVecEnv"
    with pytest.raises(ValueError, match=message):
        model.learn(16, callback=PeriodFocusStart({**SPEC, "start": 0.5}, 2))


def test_a_late_focus_begins_at_its_share_of_the_budget_and_keeps_the_curriculums_tolerances():
    # 16 cranes, rollouts of 8 steps: a budget of 6 rollouts, the focus from the 4th (start
    # 0.5 of 768 steps), the curriculum at 3x the tolerances to the last rollout.
    budget, n_envs = 6 * 8 * 16, 16
    config = resolve_config(
        "ppo",
        "CraneGym/Crane1D-v0",
        n_timesteps=budget,
        hyperparams={
            "period_focus": {**SPEC, "start": 0.5},
            "curriculum": {"tolerance": 3.0, "until": 1.0},
            "n_envs": n_envs,
        },
    )
    venv = make_training_env(config, "CraneGym/Crane1D-v0", 0)
    core = core_env(venv)
    own = core.tasks[0].position_tolerance
    assert core.cores[0].task.focus_fraction == 0.0  # nothing focused before the start

    seen = []

    class Look(BaseCallback):
        def _on_rollout_start(self) -> None:
            task, base = core.cores[0].task, core.tasks[0]
            seen.append((self.num_timesteps, task.focus_fraction, task.position_tolerance / own, base))

        def _on_step(self) -> bool:
            return True

    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=64, n_epochs=1, seed=0, device="cpu")
    curriculum = ToleranceCurriculum(config["curriculum"], budget)
    model.learn(budget, callback=[curriculum, PeriodFocusStart(config["period_focus"], budget), Look()])
    assert [f for _, f, _, _ in seen] == [0.0, 0.0, 0.0, 0.25, 0.25, 0.25]
    assert seen[3][0] == budget // 2
    for _, _, factor, base in seen:
        assert factor > 1.0  # the curriculum's tolerances, still loose, survive the focus
        assert base.position_tolerance == own  # and the task's own are what it scales from
    assert seen[-1][3].focus_fraction == 0.25
    np.testing.assert_allclose(core.cores[0].task.distance_focus, seen[-1][3].distance_focus)
