"""Statistics of RL runs as RL benchmarks now report them (Agarwal et al., 2021, *Deep
reinforcement learning at the edge of the statistical precipice*): the interquartile mean
(IQM) of the scores of every run on every task, with a 95 % stratified bootstrap
confidence interval (runs resampled within each task), computed by ``rliable``.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

#: Bootstrap replications of every interval (rliable's default, 50,000, takes three times
#: as long; on a 3 x 10 matrix of unit spread, 20,000 move the ends by under 1 % of the
#: interval's width).
REPS = 20_000
#: Replications of a probability of improvement's interval (rliable's examples use 2,000).
POI_REPS = 2_000


def iqm(scores: np.ndarray, reps: int = REPS, seed: int = 0) -> tuple[float, float, float]:
    """The IQM of ``scores`` and its 95 % stratified bootstrap confidence interval.

    Examples
    --------
    The mean of the middle half of one run's four tasks:

    >>> import numpy as np
    >>> point, low, high = iqm(np.array([[1.0, 2.0, 3.0, 4.0]]), reps=100)
    >>> round(point, 3), bool(low <= point <= high)
    (2.5, True)

    Parameters
    ----------
    scores : array of shape (runs, tasks)
        One score per run (a training seed) and task; a deterministic policy is one run,
        and its interval is then the point itself.
    reps : int
        Bootstrap replications.
    seed : int
        Seed of the resampling, so that a report is reproducible.

    Returns
    -------
    point, low, high : float

    Raises
    ------
    ValueError
        For scores that are not a non-empty finite (runs, tasks) matrix, or ``reps < 1``.
    """
    scores = _check_scores("scores", scores)
    from rliable import metrics

    return _estimate(scores, lambda x: np.array([metrics.aggregate_iqm(x)]), reps, seed)


def _check_scores(name: str, scores: Any) -> np.ndarray:
    scores = np.asarray(scores, dtype=float)
    if scores.ndim != 2 or scores.size == 0:
        raise ValueError(f"{name} must be a non-empty (runs, tasks) matrix, got shape {scores.shape}")
    if not np.all(np.isfinite(scores)):
        raise ValueError(f"{name} must be finite, got {scores.tolist()}")
    return scores


def _estimate(scores: Any, func: Any, reps: int, seed: int) -> tuple[float, float, float]:
    """``func``'s point estimate on ``scores`` (a matrix, or a list of matrices resampled
    independently) and its 95 % stratified bootstrap interval over ``reps`` replications
    (ValueError below 1), by rliable."""
    if int(reps) < 1:
        raise ValueError(f"reps must be at least 1, got {reps!r}")
    reps = int(reps)
    from rliable import library

    # rliable's stratified resampling draws from numpy's global generator (its
    # ``random_state`` reaches arch but not the draws), so that generator is seeded for
    # the call and given back its state after.
    saved = np.random.get_state()  # noqa: NPY002 (the legacy generator is the one rliable draws from)
    np.random.seed(seed)  # noqa: NPY002
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", category=FutureWarning, module="arch")
            points, intervals = library.get_interval_estimates(
                {"scores": scores}, func, reps=reps, random_state=np.random.RandomState(seed)
            )
    finally:
        np.random.set_state(saved)  # noqa: NPY002
    low, high = np.ravel(intervals["scores"])[:2]
    return float(np.ravel(points["scores"])[0]), float(low), float(high)


def probability_of_improvement(
    x: np.ndarray, y: np.ndarray, reps: int = POI_REPS, seed: int = 0
) -> tuple[float, float, float]:
    """The probability that ``x`` does better than ``y`` on a task drawn at random, with
    its 95 % stratified bootstrap confidence interval (rliable).

    Per task, the Mann-Whitney statistic ``P(X > Y) + P(X = Y) / 2`` over the two
    policies' runs, averaged over the tasks (Agarwal et al., 2021); above 0.5 (with the
    interval's lower end) ``x`` is the better one.

    Parameters
    ----------
    x, y : array of shape (runs, tasks)
        Each policy's scores on the same tasks, in the same order (``y`` may have one
        run: a deterministic controller).
    reps : int
        Bootstrap replications.
    seed : int
        Seed of the resampling.

    Returns
    -------
    point, low, high : float

    Raises
    ------
    ValueError
        For score matrices that are not finite, or whose tasks differ in number.

    Examples
    --------
    >>> import numpy as np
    >>> agent = np.array([[3.0, 1.0], [4.0, 2.0]])
    >>> controller = np.array([[2.0, 2.0]])
    >>> round(probability_of_improvement(agent, controller, reps=50)[0], 3)
    0.625
    """
    x, y = _check_scores("x", x), _check_scores("y", y)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"x and y must score the same tasks, got {x.shape[1]} and {y.shape[1]}")
    return _estimate([x, y], lambda a, b: np.array([improvement(a, b)]), reps, seed)


def improvement(x: np.ndarray, y: np.ndarray) -> float:
    """The point statistic of :func:`probability_of_improvement`: rliable's
    ``metrics.probability_of_improvement`` (a ``scipy.stats.mannwhitneyu`` per task) counted
    over every pair of runs at once, which the bootstrap's thousands of replications need.

    Parameters
    ----------
    x, y : array of shape (runs, tasks)
        Each policy's scores.

    Returns
    -------
    float
        ``P(X > Y) + P(X = Y) / 2`` per task, averaged over the tasks.
    """
    x, y = np.asarray(x, dtype=float)[:, None, :], np.asarray(y, dtype=float)[None, :, :]
    return float(np.mean((x > y) + 0.5 * (x == y)))
