"""Zoo-style hyperparameters: ``hyperparams/<algo>.yml``, keyed by env id, data only.

Each entry holds the algorithm's constructor arguments plus these keys, which the trainer
consumes itself:

``n_timesteps``
    Training budget [env steps].
``n_envs``
    Number of training envs.
``vec_env``
    ``dummy`` (default: SB3's ``DummyVecEnv`` of Gymnasium envs) or ``core``
    (:class:`agents.core_vec_env.CoreVecEnv`: the batched crane core, same-step autoreset).
``normalize``
    ``false``, ``true`` or a dict of :class:`~stable_baselines3.common.vec_env.VecNormalize`
    arguments (``norm_obs``, ``norm_reward``, ``clip_obs``, ``gamma``).
``env_kwargs``
    ``gym.make`` arguments of the training and evaluation env.
``param_pool``
    Optional: ``{field: [values]}`` of crane parameters; each training episode draws one
    value per field (:class:`agents.wrappers.ParameterPool`).
``train_task``
    Optional task overrides of the training envs only (e.g. a shorter ``time_limit``, so
    that training sees more starts, or ``distance_sampling: log_uniform``, so that it sees
    more short moves); evaluation uses ``env_kwargs`` alone.
``eval_freq`` / ``eval_options``
    Period of the crane-metric evaluation [env steps] and its fixed task set (one reset
    options dict per episode; an entry's ``params``, crane-parameter overrides, score that
    episode on another crane: :mod:`agents.eval_tasks`).
``action_noise``
    Off-policy exploration noise: ``{"type": "normal" | "ornstein_uhlenbeck", "sigma": s}``.
``demonstrations``
    SAC only: a classical controller's transfers that seed the run; its keys and defaults
    are :data:`agents.demonstrations.DEMONSTRATION_KEYS` (:mod:`agents.demonstrations`).
``frame_stack``
    Optional: the policy sees the last ``frame_stack`` observations side by side (SB3's
    :class:`~stable_baselines3.common.vec_env.VecFrameStack`, under the normalization), a
    history for the robust suite's delayed, noisy sensor and lagging drive. Default 1.
``obs_zoom``
    Optional: ``[[index, scale], ...]``, the policy also sees ``tanh(o_index / scale)`` for
    each listed observation, a magnified view of the error near the target; an entry
    ``[index, scale, period_index]`` divides by ``scale`` times the pendulum period of the
    length at ``period_index`` instead (:mod:`agents.zoom`).
``mirror``
    Optional, PPO only: the crane's reflections, each the observation and action entries
    whose sign it changes (``[{obs: [0, 1, 2, 3], action: [0]}]`` on Crane1D); the policy
    is then exactly symmetric under them and its value invariant (:mod:`agents.mirror`).
``obs_estimator``
    Optional, ``true``: the policy sees the robust suite's delayed, noisy sensor through the
    Kalman filter and delay predictor every classical controller there gets
    (:mod:`agents.estimated`; batched core only). Default ``false``.
``curriculum``
    Optional: ``{tolerance: f, until: u}``, training cranes count as settled within ``f``
    times the task's tolerances at first, tightened geometrically to the task's own by the
    fraction ``u`` of the budget (:mod:`agents.curriculum`; batched core only). With
    ``final: g`` (in (0, 1]) it tightens to ``g`` times the task's tolerances instead, so
    training ends on a smaller settled set than an evaluation's.
``period_focus``
    Optional: ``{fraction: f, periods: [n, ...], around: [a, b], start: u}``, a fraction ``f``
    of the training distances drawn from ``[n v_max T(l) + a, n v_max T(l) + b]``, just past
    whole swing periods' travel at the speed limit, where the fastest move changes its form,
    from ``u`` (optional, default 0) times the budget on (:mod:`agents.focus`; batched core
    only).
``residual``
    Residual agents only (``<algo>_residual``, their own ``hyperparams/<algo>_residual.yml``):
    the classical controller the agent corrects and the correction's scale,
    ``{"base": name, "scale": s}`` (:mod:`agents.residual`).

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

#: Keys the trainer reads itself; the rest go to the algorithm's constructor.
TRAINER_KEYS = (
    "n_timesteps",
    "n_envs",
    "normalize",
    "env_kwargs",
    "param_pool",
    "train_task",
    "vec_env",
    "eval_freq",
    "eval_options",
    "action_noise",
    "demonstrations",
    "residual",
    "frame_stack",
    "obs_zoom",
    "mirror",
    "obs_estimator",
    "curriculum",
    "period_focus",
)

ACTIVATIONS = ("relu", "tanh", "elu", "leaky_relu")


def check_algo(algo: str) -> str:
    """Return the agent name ``algo`` (an algorithm, or its residual agent) lower-cased, or
    raise ValueError listing the known ones."""
    if not isinstance(algo, str) or algo.lower() not in AGENTS:
        raise ValueError(f"unknown algorithm {algo!r}; allowed: {', '.join(AGENTS)}")
    return algo.lower()


def check_frame_stack(n: Any) -> int:
    """``n`` as a number of stacked observations (an integer >= 1), or ValueError naming it."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"frame_stack must be an integer >= 1, got {n!r}")
    return n


def base_algo(algo: str) -> str:
    """The SB3 algorithm of an agent name (``ppo_residual`` -> ``ppo``)."""
    return check_algo(algo).removesuffix(RESIDUAL)


def is_residual(algo: str) -> bool:
    """Whether the agent name is a residual agent's."""
    return check_algo(algo).endswith(RESIDUAL)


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
    config.setdefault("n_envs", 1)
    config.setdefault("normalize", False)
    config.setdefault("env_kwargs", {})
    config.setdefault("policy", "MlpPolicy")
    if n_timesteps is not None:
        if not isinstance(n_timesteps, int) or n_timesteps < 1:
            raise ValueError(f"n_timesteps must be an integer >= 1, got {n_timesteps!r}")
        config["n_timesteps"] = n_timesteps
    if "n_timesteps" not in config:
        raise ValueError(f"hyperparams/{algo}.yml entry {env_id!r} lacks n_timesteps")
    if env_kwargs:
        merged = dict(config["env_kwargs"])
        merged.update(env_kwargs)
        config["env_kwargs"] = merged
    if is_residual(algo):
        from agents.residual import check_residual

        if "residual" not in config:
            raise ValueError(f"hyperparams/{algo}.yml entry {env_id!r} lacks residual (its base and scale)")
        config["residual"] = check_residual(config["residual"])
        if config.get("vec_env") != "core":
            raise ValueError(
                f"a residual agent trains on the batched core: vec_env must be core, got "
                f"{config.get('vec_env', 'dummy')!r}"
            )
        if config.get("frame_stack", 1) != 1:
            raise ValueError(
                "a residual agent sees the current observation and its controller's action: "
                "frame_stack must be 1"
            )
        if "obs_zoom" in config:
            raise ValueError(
                "a residual agent sees the current observation and its controller's action: no obs_zoom"
            )
        if config.get("obs_estimator"):
            raise ValueError(
                "a residual agent's controller already sees through the estimator: no obs_estimator"
            )
    elif "residual" in config:
        raise ValueError(f"{algo} learns from scratch; a residual config goes to {algo}{RESIDUAL}")
    if "obs_estimator" in config:
        if not isinstance(config["obs_estimator"], bool):
            raise ValueError(f"obs_estimator must be true or false, got {config['obs_estimator']!r}")
        if config["obs_estimator"] and config.get("vec_env") != "core":
            raise ValueError(
                f"obs_estimator runs one estimator per crane of the batched core: vec_env must be core, "
                f"got {config.get('vec_env', 'dummy')!r}"
            )
    check_frame_stack(config.get("frame_stack", 1))
    if "obs_zoom" in config:
        from agents.zoom import check_zoom

        check_zoom(config["obs_zoom"])
    if "mirror" in config:
        from agents.mirror import check_mirror

        check_mirror(config["mirror"])
        if algo != "ppo" or config.get("policy") != "MlpPolicy":
            raise ValueError(f"mirror needs ppo with MlpPolicy, got {algo} with {config.get('policy')!r}")
        clashes = ["obs_estimator"] if config.get("obs_estimator") else []
        if config.get("frame_stack", 1) > 1:
            clashes.append("frame_stack")
        if clashes:
            raise ValueError(
                f"mirror reflects the observation itself; it cannot be combined with {', '.join(clashes)}"
            )
    from agents.curriculum import check_curriculum
    from agents.focus import check_period_focus

    # The training knobs that change the batched core's tasks: (key, check, what it does).
    for key, check, what in (
        ("curriculum", check_curriculum, "a tolerance curriculum scales"),
        ("period_focus", check_period_focus, "period_focus draws"),
    ):
        if key not in config:
            continue
        config[key] = check(config[key])
        if config.get("vec_env") != "core":
            got = config.get("vec_env", "dummy")
            raise ValueError(f"{what} the batched core's tasks: vec_env must be core, got {got!r}")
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
