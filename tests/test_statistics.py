"""The IQM and its stratified bootstrap interval (rliable), against the definitions
computed independently with numpy and scipy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from crane_lab.statistics import iqm

SCORES = np.random.default_rng(3).normal(-5.0, 1.0, size=(3, 10))


def numpy_stratified_bootstrap(scores: np.ndarray, reps: int, seed: int) -> tuple[float, float]:
    """Percentile interval of the IQM, resampling the runs within each task."""
    rng = np.random.default_rng(seed)
    runs, tasks = scores.shape
    draws = rng.integers(0, runs, size=(reps, runs, tasks))
    resampled = scores[draws, np.arange(tasks)]
    values = stats.trim_mean(resampled.reshape(reps, -1), 0.25, axis=1)
    low, high = np.percentile(values, [2.5, 97.5])
    return float(low), float(high)


def test_point_is_the_interquartile_mean_and_the_interval_the_stratified_bootstrap():
    point, low, high = iqm(SCORES, reps=4000)
    assert point == pytest.approx(stats.trim_mean(SCORES.ravel(), 0.25), abs=1e-12)
    assert low < point < high
    ref_low, ref_high = numpy_stratified_bootstrap(SCORES, 20_000, 1)
    width = ref_high - ref_low
    assert low == pytest.approx(ref_low, abs=0.05 * width)
    assert high == pytest.approx(ref_high, abs=0.05 * width)
    # Seeded: the same report twice, and numpy's global generator left as it was.
    state = np.random.get_state()[1].copy()  # noqa: NPY002
    assert iqm(SCORES, reps=4000) == (point, low, high)
    assert np.array_equal(np.random.get_state()[1], state)  # noqa: NPY002
    assert iqm(SCORES, reps=4000, seed=1) != (point, low, high)


def test_one_run_or_identical_runs_have_no_spread():
    point, low, high = iqm(SCORES[:1], reps=500)
    assert low == point == high
    # Every resample of identical runs is the same matrix.
    point, low, high = iqm(np.repeat(SCORES[:1], 3, axis=0), reps=500)
    assert (low, high) == pytest.approx((point, point), abs=1e-12)


@pytest.mark.parametrize(
    ("scores", "message"),
    [
        (np.zeros(4), r"\(runs, tasks\) matrix, got shape \(4,\)"),
        (np.zeros((0, 3)), r"non-empty"),
        (np.array([[1.0, np.nan]]), r"finite, got \[\[1.0, nan\]\]"),
    ],
)
def test_bad_scores_are_named(scores, message):
    with pytest.raises(ValueError, match=message):
        iqm(scores)


def test_bad_reps_are_named():
    with pytest.raises(ValueError, match="reps must be at least 1, got 0"):
        iqm(SCORES, reps=0)


def test_probability_of_improvement_is_rliables_statistic_with_an_independent_bootstrap():
    from rliable import metrics

    from crane_lab.statistics import improvement, probability_of_improvement

    rng = np.random.default_rng(5)
    agent = rng.normal(-4.0, 1.0, size=(3, 12))
    controller = rng.normal(-4.5, 1.0, size=(1, 12))
    ties = rng.integers(0, 3, size=(3, 6)).astype(float), rng.integers(0, 3, size=(2, 6)).astype(float)
    for x, y in ((agent, controller), ties):
        assert improvement(x, y) == pytest.approx(metrics.probability_of_improvement(x, y), abs=1e-12)
    point, low, high = probability_of_improvement(agent, controller, reps=1000)
    assert point == pytest.approx(improvement(agent, controller))
    assert low < point < high
    # Resampling each policy's runs within each task, independently of the other's.
    draws = np.random.default_rng(2).integers(0, 3, size=(4000, 3, 12))
    values = np.mean(agent[draws, np.arange(12)][:, :, None, :] > controller[None, None], axis=(1, 2, 3))
    ref_low, ref_high = np.percentile(values, [2.5, 97.5])
    assert low == pytest.approx(ref_low, abs=0.05 * (ref_high - ref_low))
    assert high == pytest.approx(ref_high, abs=0.05 * (ref_high - ref_low))
    assert probability_of_improvement(agent + 100.0, controller, reps=50) == (1.0, 1.0, 1.0)


@pytest.mark.parametrize(
    ("x", "y", "message"),
    [
        (np.ones((2, 3)), np.ones((1, 4)), "same tasks"),
        (np.full((2, 3), np.nan), np.ones((1, 3)), "x must be finite"),
        (np.ones((2, 3)), np.ones(3), r"y must be a non-empty \(runs, tasks\) matrix"),
    ],
)
def test_probability_of_improvement_refuses_bad_scores(x, y, message):
    from crane_lab.statistics import probability_of_improvement

    with pytest.raises(ValueError, match=message):
        probability_of_improvement(x, y, reps=10)
