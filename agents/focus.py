"""Training draws concentrated where the fastest move changes its form: just past a whole
number of swing periods' travel at the speed limit.

A rest-to-rest move that coasts ``n`` whole swing periods at the speed limit ends
swing-free in the rigid crane's time, ``d = n v_max T(l)`` with ``T = 2 pi sqrt(l / g)``
(paper 000, eq. 4); just past such a distance it cannot, and the time-optimal move takes
another form. On a uniform draw those few centimetres are a few percent of a rope's
training episodes, and the dense sweep (``docs/sweep_dense``) finds every cell an agent
misses on them. This training knob draws a fraction of each crane's distances from them
instead: for every member of the parameter pool (each rope length its own core), the ranges
``[n v_max T(l) + a, n v_max T(l) + b]`` for each ``n`` of ``periods`` (those inside the
training task's distance range) become that core's task's ``distance_focus``, with
``focus_fraction`` the ``fraction`` (:class:`crane_gym.tasks.TransferTask`). The reward,
the tolerances and every evaluation are the task's own.

The config key is ``period_focus: {fraction: <in (0, 1)>, periods: [<integers >= 1>],
around: [a, b], start: <in [0, 1), optional>}`` (``a < b`` in metres; batched core only,
:class:`agents.core_vec_env.CoreVecEnv`). With ``start: u`` the draws change at the first
rollout from ``u`` times the run's budget on (:class:`PeriodFocusStart`), so the policy has
settled on the uniform draws before it is asked for the band; without it (or 0) they are
focused from the first step.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from agents.core_vec_env import CoreVecEnv
from agents.curriculum import core_env

#: The keys a ``period_focus`` entry must have.
FOCUS_KEYS = ("fraction", "periods", "around")
#: The key it may have, with its default.
FOCUS_OPTIONAL = {"start": 0.0}


def check_period_focus(spec: Any) -> dict[str, Any]:
    """``spec`` as ``{"fraction": f in (0, 1), "periods": [n >= 1, ...], "around": [a, b],
    "start": u in [0, 1)}`` (``a < b``, finite, metres; ``start`` 0 where not given), or
    ValueError naming what is wrong."""
    if (
        not isinstance(spec, dict)
        or not set(FOCUS_KEYS) <= set(spec)
        or not set(spec) <= set(FOCUS_KEYS) | set(FOCUS_OPTIONAL)
    ):
        raise ValueError(
            f"period_focus must be a dict with the keys {', '.join(FOCUS_KEYS)} (and optionally "
            f"{', '.join(FOCUS_OPTIONAL)}), got {spec!r}"
        )
    f = spec["fraction"]
    if isinstance(f, bool) or not isinstance(f, int | float) or not 0 < f < 1:
        raise ValueError(f"period_focus fraction is the share of draws in (0, 1), got {f!r}")
    periods = spec["periods"]
    if (
        not isinstance(periods, list | tuple)
        or not periods
        or any(isinstance(n, bool) or not isinstance(n, int) or n < 1 for n in periods)
    ):
        raise ValueError(f"period_focus periods must be a non-empty list of integers >= 1, got {periods!r}")
    around = spec["around"]
    if (
        not isinstance(around, list | tuple)
        or len(around) != 2
        or any(isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) for v in around)
        or not around[0] < around[1]
    ):
        raise ValueError(
            f"period_focus around must be [a, b], finite metres with a < b (the range about each "
            f"period's travel), got {around!r}"
        )
    start = spec.get("start", FOCUS_OPTIONAL["start"])
    if isinstance(start, bool) or not isinstance(start, int | float) or not 0 <= start < 1:
        raise ValueError(
            f"period_focus start is the share of the run's budget before the focus begins, in [0, 1), "
            f"got {start!r}"
        )
    return {
        "fraction": float(f),
        "periods": [int(n) for n in periods],
        "around": [float(v) for v in around],
        "start": float(start),
    }


def focus_ranges(params: Any, distance_range: tuple[float, float], spec: dict[str, Any]) -> tuple:
    """The ranges ``[n v_max T + a, n v_max T + b]`` of a crane with ``params`` (its
    ``period_travel``, ``v_max T`` [m]) for each ``n`` of ``spec["periods"]``, clipped to
    ``distance_range`` and dropped where nothing of them lies inside it."""
    travel = params.period_travel
    a, b = spec["around"]
    lo, hi = distance_range
    out = []
    for n in spec["periods"]:
        start, end = max(lo, n * travel + a), min(hi, n * travel + b)
        if start < end:
            out.append((start, end))
    return tuple(out)


def period_focus_ranges(venv: CoreVecEnv, spec: dict[str, Any]) -> list[tuple]:
    """Each core's ranges of ``spec`` (:func:`check_period_focus`) for its crane's parameters
    and its task's training distances, changing nothing (what :func:`apply_period_focus`
    sets; the trainer checks a late focus with it before the first step).

    Raises
    ------
    ValueError
        When ``venv`` is not the batched core, when a crane has no swing period or speed
        limit, or when no range of a core lies inside its training distances.
    """
    spec = check_period_focus(spec)
    if not isinstance(venv, CoreVecEnv):
        raise ValueError(
            f"period_focus draws the batched core's tasks (vec_env: core), got {type(venv).__name__}"
        )
    out = []
    for k, core in enumerate(venv.cores):
        params = core.params
        if not hasattr(params, "period_travel"):
            raise ValueError(
                f"period_focus needs a crane with a swing period and a speed limit; {type(params).__name__} "
                f"has no period_travel"
            )
        ranges = focus_ranges(params, core.task.distance_range, spec)
        if not ranges:
            raise ValueError(
                f"period_focus: no range of {spec['periods']} periods' travel ({params.period_travel:.4g} m "
                f"each, around {spec['around']}) lies inside the training distances "
                f"{core.task.distance_range} of the pool's member {venv.member_kwargs[k].get('params', {})}"
            )
        out.append(ranges)
    return out


def apply_period_focus(venv: CoreVecEnv, spec: dict[str, Any]) -> list[tuple]:
    """Set each core's task's ``distance_focus`` and ``focus_fraction`` from ``spec``
    (:func:`check_period_focus`) and its crane's parameters; returns each core's ranges
    (:func:`period_focus_ranges`, whose errors it raises)."""
    spec = check_period_focus(spec)
    out = period_focus_ranges(venv, spec)
    for k, (core, ranges) in enumerate(zip(venv.cores, out)):
        focus = {"distance_focus": ranges, "focus_fraction": spec["fraction"]}
        # The core's task carries the curriculum's tolerances of the moment, the pool's the
        # task's own (what the curriculum scales): each keeps its tolerances.
        core.task = dataclasses.replace(core.task, **focus)
        venv.tasks[k] = dataclasses.replace(venv.tasks[k], **focus)
    return out


class PeriodFocusStart(BaseCallback):
    """Turn a ``period_focus`` with ``start: u > 0`` on at the first rollout from ``u`` times
    the run's ``budget`` on (:func:`apply_period_focus` on the batched core under the training
    env's wrappers); logged as ``train/period_focus`` (0 before, 1 from then on)."""

    def __init__(self, spec: dict[str, Any], budget: int) -> None:
        super().__init__(verbose=0)
        self.spec = check_period_focus(spec)
        self.at = self.spec["start"] * int(budget)
        self.on = False

    def _on_rollout_start(self) -> None:
        if not self.on and self.num_timesteps >= self.at:
            apply_period_focus(core_env(self.training_env, "a late period_focus"), self.spec)
            self.on = True
        self.logger.record("train/period_focus", float(self.on))

    def _on_step(self) -> bool:
        return True
