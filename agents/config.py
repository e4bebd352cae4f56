"""Zoo-style hyperparameters: ``hyperparams/<algo>.yml``, keyed by env id, data only.

Each entry holds the algorithm's constructor arguments plus the keys the trainer reads itself,
the knobs of :data:`agents.knobs.KNOBS`, each checked there and documented where it is
implemented:

================================  ====================================================================
key                               what it is
================================  ====================================================================
``n_timesteps``, ``n_envs``       the budget [env steps]; the training cranes, one batch
                                  (:class:`agents.core_vec_env.CoreVecEnv`, same-step autoreset)
``env_kwargs``, ``train_task``    ``gym.make`` arguments of the training and evaluation env; task
                                  overrides of the training env only
``param_pool``                    ``{field: [values]}``: the training cranes split evenly over every
                                  combination (:class:`agents.core_vec_env.CoreVecEnv`)
``eval_freq``, ``eval_options``   the crane-metric evaluation's period [env steps] and its reset
                                  options, one episode each (:class:`agents.train.CraneEvalCallback`);
                                  benchmark tasks among them: :func:`crane_lab.benchmark.selection_overlap`
``normalize``                     ``false``, ``true`` or ``VecNormalize``'s arguments
``residual``                      ``{base, scale}`` of a residual agent (:mod:`agents.residual`)
``obs_zoom``                      ``[[index, scale], ...]``: magnified features (:mod:`agents.obs_zoom`)
``mirror``                        the crane's reflections, PPO only (:mod:`agents.mirror`)
``action_noise``                  ``{type: normal | ornstein_uhlenbeck, sigma}``, off-policy
``demonstrations``                SAC only: a controller's transfers seed it (:mod:`agents.demonstrations`)
``curriculum``                    ``{tolerance, until, final}`` (:mod:`agents.curriculum`)
================================  ====================================================================

``policy_kwargs.activation_fn`` is given by name (``relu``, ``tanh``, ``elu``); nothing in a
config file is evaluated. ``learning_rate`` and ``clip_range`` may be ``lin_<value>``
(the RL Zoo's notation): decayed linearly from ``value`` to 0 over the run
(:func:`schedules`).
"""

from __future__ import annotations

import copy
import math
from importlib import resources
from typing import Any

import yaml

#: Algorithms with a hyperparameter file; ``ppo_lstm`` is PPO with a recurrent (LSTM) policy,
#: ``sb3-contrib``'s RecurrentPPO, for the robust suite's delayed and noisy sensor.
ALGOS = ("ppo", "sac", "td3", "ppo_lstm")

#: Ending of a residual agent's name: ``ppo_residual`` is PPO learning a correction on a
#: classical controller (:mod:`agents.residual`), configured in ``hyperparams/ppo_residual.yml``.
RESIDUAL = "_residual"

#: Every agent name: the algorithms from scratch, and the residual agents of the
#: feed-forward ones.
AGENTS = ALGOS + tuple(a + RESIDUAL for a in ("ppo", "sac", "td3"))

#: The on-policy algorithms, which collect whole rollouts of ``n_steps`` x ``n_envs``.
ON_POLICY = ("ppo", "ppo_lstm")

#: Keys of earlier configs this trainer no longer reads (their experiments are in
#: docs/experiments.md): a config that sets one is refused by name.
RETIRED_KEYS = ("vec_env", "frame_stack", "obs_estimator", "period_focus")

ACTIVATIONS = ("relu", "tanh", "elu", "leaky_relu")
#: Seed of a run's first evaluation episode past its training seed: the episodes that choose
#: the checkpoint never share a seed with the benchmark's seeded tasks (0, 1, ...).
EVAL_SEED = 10_000
#: Evaluation episodes of a config without ``eval_options`` (each on the env's own task).
EVAL_EPISODES = 5

#: The keys the trainer reads itself, :data:`agents.knobs.KNOBS` (``TRAINER_KEYS``); the rest go
#: to the algorithm's constructor.
from agents.knobs import KNOBS, TRAINER_KEYS  # noqa: E402, F401  (re-exported)


def check_algo(algo: str) -> str:
    """Return the agent name ``algo`` (an algorithm, or its residual agent) lower-cased, or
    raise ValueError listing the known ones.

    Examples
    --------
    >>> check_algo("PPO")
    'ppo'
    >>> check_algo("a2c")
    Traceback (most recent call last):
    ...
    ValueError: unknown algorithm 'a2c'; allowed: ppo, sac, td3, ppo_lstm, ..., td3_residual
    """
    if not isinstance(algo, str) or algo.lower() not in AGENTS:
        raise ValueError(f"unknown algorithm {algo!r}; allowed: {', '.join(AGENTS)}")
    return algo.lower()


def base_algo(algo: str) -> str:
    """The SB3 algorithm of an agent name.

    Examples
    --------
    >>> base_algo("ppo_residual"), base_algo("sac")
    ('ppo', 'sac')
    """
    return check_algo(algo).removesuffix(RESIDUAL)


def is_residual(algo: str) -> bool:
    """Whether the agent name is a residual agent's."""
    return check_algo(algo).endswith(RESIDUAL)


def evaluation_episodes(config: dict[str, Any]) -> list[tuple[dict[str, Any], int]]:
    """The reset options and seed of each evaluation episode of a run of ``config`` (its
    ``eval_options``, episode ``k`` seeded ``EVAL_SEED + seed + k``), the episodes that
    choose its checkpoint (:class:`agents.train.CraneEvalCallback`)."""
    options = config.get("eval_options") or [{}] * EVAL_EPISODES
    base = EVAL_SEED + int(config.get("seed", 0))
    return [(dict(option), base + k) for k, option in enumerate(options)]


def load_hyperparams(algo: str) -> dict[str, dict[str, Any]]:
    """All entries of ``hyperparams/<algo>.yml``, by env id."""
    algo = check_algo(algo)
    path = resources.files("agents").joinpath("hyperparams", f"{algo}.yml")
    if not path.is_file():
        return {}
    text = path.read_text()
    data = yaml.safe_load(text) or {}
    if not isinstance(data, dict):
        raise ValueError(f"hyperparams/{algo}.yml must map env ids to settings")
    return data


def resolve_config(
    algo: str,
    env_id: str,
    n_timesteps: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    hyperparams: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The settings of ``(algo, env_id)`` with the command line's overrides applied:
    ``hyperparams`` entries replace the file's, then ``n_timesteps`` and ``env_kwargs``.

    Raises
    ------
    ValueError
        When the file has no entry for ``env_id`` (the message lists those it has), or on a
        bad ``n_timesteps``.
    """
    table = load_hyperparams(algo)
    if env_id not in table:
        raise ValueError(
            f"hyperparams/{algo}.yml has no entry for {env_id!r}; it has: {', '.join(table) or 'none'}"
        )
    config = copy.deepcopy(table[env_id])
    if hyperparams:
        if not isinstance(hyperparams, dict):
            raise ValueError(f"hyperparams must be a dict, got {hyperparams!r}")
        config.update(copy.deepcopy(hyperparams))
    retired = [key for key in RETIRED_KEYS if key in config]
    if retired:
        raise ValueError(
            f"{', '.join(retired)}: no longer a trainer key (the trainer always steps the batched core; "
            "the experiments that used the others are in docs/experiments.md)"
        )
    config.setdefault("n_envs", 1)
    config.setdefault("normalize", False)
    config.setdefault("env_kwargs", {})
    config.setdefault("policy", "MlpPolicy")
    if n_timesteps is not None:  # checked with the file's keys below
        config["n_timesteps"] = n_timesteps
    if "n_timesteps" not in config:
        raise ValueError(f"hyperparams/{algo}.yml entry {env_id!r} lacks n_timesteps")
    if env_kwargs:
        merged = dict(config["env_kwargs"])
        merged.update(env_kwargs)
        config["env_kwargs"] = merged
    if is_residual(algo) and "residual" not in config:
        raise ValueError(f"hyperparams/{algo}.yml entry {env_id!r} lacks residual (its base and scale)")
    for knob in KNOBS:  # each knob checks its value and what it conflicts with
        if knob.check is not None and knob.key in config:
            config[knob.key] = knob.check(config[knob.key], config, algo)
    act = config.get("policy_kwargs", {}).get("activation_fn")
    if act is not None and act not in ACTIVATIONS:
        raise ValueError(f"policy_kwargs.activation_fn {act!r} unknown; allowed: {', '.join(ACTIVATIONS)}")
    return config


#: Constructor arguments that may be a linear schedule, ``lin_<value>``.
SCHEDULED = ("learning_rate", "clip_range")


def schedules(kwargs: dict[str, Any]) -> dict[str, Any]:
    """``kwargs`` with each ``lin_<value>`` entry of :data:`SCHEDULED` replaced by SB3's
    linear schedule from ``value`` to 0 (a function of the progress remaining).

    Raises
    ------
    ValueError
        For a string that is not ``lin_`` and a positive number.
    """
    from stable_baselines3.common.utils import LinearSchedule

    out = dict(kwargs)
    for name in SCHEDULED:
        value = out.get(name)
        if not isinstance(value, str):
            continue
        try:
            start = float(value.removeprefix("lin_")) if value.startswith("lin_") else math.nan
        except ValueError:
            start = math.nan
        if not (math.isfinite(start) and start > 0):
            raise ValueError(f"{name} must be a number or 'lin_<value>' with a value > 0, got {value!r}")
        out[name] = LinearSchedule(start, 0.0, 1.0)
    return out


def policy_kwargs_objects(policy_kwargs: dict[str, Any] | None) -> dict[str, Any]:
    """``policy_kwargs`` with the activation's name replaced by the torch class."""
    import torch.nn as nn

    out = dict(policy_kwargs or {})
    classes = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU, "leaky_relu": nn.LeakyReLU}
    if "activation_fn" in out:
        out["activation_fn"] = classes[out["activation_fn"]]
    return out
