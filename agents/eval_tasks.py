"""Evaluation task sets whose entries may change the crane: the config's ``eval_options``.

Each entry is one evaluation episode's reset options (``{distance: 1.8}``). An entry may
also carry ``params``, crane-parameter overrides merged over the config's
``env_kwargs["params"]`` for that episode alone (``{distance: 0.5, params: {rope_length:
2.2}}``), so that the checkpoint a run keeps is chosen on rope lengths or payloads other
than the evaluation env's own. Episode ``k`` is seeded ``seed + k`` either way, as
:func:`crane_gym.evaluate` seeds a task set, so a set without ``params`` scores exactly as
it did before the key existed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym

import crane_gym
from crane_gym.evaluation import Evaluation
from crane_gym.metrics import summarize


def check_entries(entries: Any) -> list[dict[str, Any]]:
    """``entries`` as a list of dicts; ValueError naming a bad entry or ``params``."""
    if not isinstance(entries, (list, tuple)) or not entries:
        raise ValueError(f"eval_options must be a non-empty list of reset-option dicts, got {entries!r}")
    for entry in entries:
        if not isinstance(entry, dict):
            raise ValueError(f"eval_options entries are dicts of reset options, got {entry!r}")
        if "params" not in entry:
            continue
        params = entry["params"]
        if not isinstance(params, dict) or not params:
            raise ValueError(
                f"eval_options params must be a non-empty dict of crane parameters, got {params!r}"
            )
        for name, value in params.items():
            number = isinstance(value, (int, float)) and not isinstance(value, bool)
            if not isinstance(name, str) or not number or not math.isfinite(value):
                raise ValueError(
                    f"eval_options params must map names to finite numbers, got {name!r}: {value!r}"
                )
    return [dict(entry) for entry in entries]


def has_params(entries: list[dict[str, Any]]) -> bool:
    """Whether any entry changes the crane."""
    return any("params" in entry for entry in entries)


def entry_env(env_id: str, env_kwargs: dict[str, Any], params: dict[str, float]) -> gym.Env:
    """The env of an entry with ``params``: ``env_kwargs`` with those merged over its own."""
    kwargs = dict(env_kwargs)
    kwargs["params"] = {**(kwargs.get("params") or {}), **params}
    return gym.make(env_id, **kwargs)


def evaluate_entries(
    policy_for: Callable[[gym.Env], Any],
    env: gym.Env,
    env_kwargs: dict[str, Any],
    entries: list[dict[str, Any]],
    seed: int,
) -> Evaluation:
    """Score a policy on ``entries`` (:func:`check_entries`): one episode each, episode ``k``
    seeded ``seed + k``, in ``env`` or, for an entry with ``params``, in an env made like it
    with those parameters.

    Parameters
    ----------
    policy_for : callable
        The policy for an env (a residual agent's controller is designed for its crane).
    env : gymnasium.Env
        The evaluation env, made from ``env.spec.id`` and ``env_kwargs``.
    env_kwargs : dict
        Its ``gym.make`` arguments.
    entries : list of dict
        Reset options, with optional ``params``.
    seed : int
        Base seed.
    """
    entries = check_entries(entries)
    if not has_params(entries):
        return crane_gym.evaluate(policy_for(env), env, n_episodes=len(entries), seed=seed, options=entries)
    if env.spec is None:
        raise ValueError(
            "an evaluation entry with params needs an env made by gym.make (its spec names the id)"
        )
    base = policy_for(env)
    episodes, trajectories = [], []
    for k, entry in enumerate(entries):
        options = {key: value for key, value in entry.items() if key != "params"}
        if "params" in entry:
            other = entry_env(env.spec.id, env_kwargs, entry["params"])
            try:
                result = crane_gym.evaluate(
                    policy_for(other), other, n_episodes=1, seed=seed + k, options=[options]
                )
            finally:
                other.close()
        else:
            result = crane_gym.evaluate(base, env, n_episodes=1, seed=seed + k, options=[options])
        episodes.append(result.episodes[0])
        trajectories.append(result.trajectories[0])
    return Evaluation(episodes, summarize(episodes), trajectories)
