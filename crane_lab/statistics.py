"""Statistics of RL runs as RL benchmarks now report them (Agarwal et al., 2021, *Deep
reinforcement learning at the edge of the statistical precipice*): the interquartile mean
(IQM) of the scores of every run on every task, with a 95 % stratified bootstrap
confidence interval (runs resampled within each task), computed by ``rliable``.
"""

from __future__ import annotations

import warnings

import numpy as np

#: Bootstrap replications of every interval (rliable's default, 50,000, takes three times
#: as long; on a 3 x 10 matrix of unit spread, 20,000 move the ends by under 1 % of the
#: interval's width).
REPS = 20_000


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
    scores = np.asarray(scores, dtype=float)
    if scores.ndim != 2 or scores.size == 0:
        raise ValueError(f"scores must be a non-empty (runs, tasks) matrix, got shape {scores.shape}")
    if not np.all(np.isfinite(scores)):
        raise ValueError(f"scores must be finite, got {scores.tolist()}")
    if int(reps) < 1:
        raise ValueError(f"reps must be at least 1, got {reps!r}")
    from rliable import library, metrics

    # rliable's stratified resampling draws from numpy's global generator (its
    # ``random_state`` reaches arch but not the draws), so that generator is seeded for
    # the call and given back its state after.
    saved = np.random.get_state()  # noqa: NPY002 (the legacy generator is the one rliable draws from)
    np.random.seed(seed)  # noqa: NPY002
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", category=FutureWarning, module="arch")
            points, intervals = library.get_interval_estimates(
                {"scores": scores},
                lambda x: np.array([metrics.aggregate_iqm(x)]),
                reps=int(reps),
                random_state=np.random.RandomState(seed),
            )
    finally:
        np.random.set_state(saved)  # noqa: NPY002
    low, high = intervals["scores"][:, 0]
    return float(points["scores"][0]), float(low), float(high)
