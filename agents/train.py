"""Train a Stable-Baselines3 agent on a crane task from the shipped hyperparameters.

A run writes into ``<log_folder>/<algo>/<env>_<seed>/``:

``model.zip`` / ``best_model.zip``
    The final model and the one with the best mean return at an evaluation.
``vecnormalize.pkl`` / ``best_vecnormalize.pkl``
    The observation-normalization statistics that go with them (when ``normalize`` is set).
``config.yml``
    The resolved config (hyperparameters after overrides, algorithm, env, seed).
``training.json``
    Measured wall-clock time, timesteps, torch threads, and every evaluation's summary.
``evaluations.json``
    Per-evaluation crane metrics; ``tb/``: TensorBoard logs.
"""

from __future__ import annotations

import json
import platform
import time
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

import crane_gym
from agents.config import (
    ON_POLICY,
    TRAINER_KEYS,
    base_algo,
    check_algo,
    evaluation_episodes,
    policy_kwargs_objects,
    resolve_config,
    schedules,
)
from agents.core_vec_env import CoreVecEnv
from agents.demonstrations import DemonstrationCallback
from agents.knobs import KNOBS, Context
from crane_gym.checks import in_range

#: The crane metrics logged at every evaluation.
LOGGED_METRICS = ("transport_time", "residual_swing", "max_swing", "position_error", "success", "return")


def algo_class(algo: str):
    """The SB3 (or ``sb3-contrib``) class of ``algo``."""
    from stable_baselines3 import PPO, SAC, TD3

    if base_algo(algo) == "ppo_lstm":
        from sb3_contrib import RecurrentPPO

        return RecurrentPPO
    return {"ppo": PPO, "sac": SAC, "td3": TD3}[base_algo(algo)]


def fresh_run_dir(root: Path, name: str) -> Path:
    """A new, empty run folder ``root/name``, or ``root/name_2``, ``name_3``... where an
    earlier run's folder is there (a run never overwrites another)."""
    candidate, k = root / name, 1
    while candidate.exists() and any(candidate.iterdir()):
        k += 1
        candidate = root / f"{name}_{k}"
    candidate.mkdir(parents=True, exist_ok=True)
    return candidate


def run_name(env_id: str, seed: int) -> str:
    """Folder name of a run: the env id without its namespace, and the seed."""
    return f"{env_id.split('/')[-1]}_{seed}"


class NormalizedPolicy:
    """A model and (optionally) observation-normalization statistics as one policy whose
    ``predict`` takes raw observations, first put through :attr:`observe`, the transforms
    the training env applied (:meth:`for_config`)."""

    def __init__(self, model: Any, normalizer: VecNormalize | None = None) -> None:
        self.model = model
        self.normalizer = normalizer
        self.observe: list[Any] = []

    @classmethod
    def for_config(
        cls, model: Any, normalizer: VecNormalize | None, config: dict[str, Any]
    ) -> NormalizedPolicy:
        """The policy of a model trained with ``config``: the observation transforms of its
        knobs (:attr:`agents.knobs.Knob.observe`, the training env's own), in order."""
        policy = cls(model, normalizer)
        policy.observe = [
            knob.observe(config[knob.key]) for knob in KNOBS if knob.observe and config.get(knob.key)
        ]
        return policy

    def features(self, observation: Any) -> np.ndarray:
        """The model's input before the normalization: the observation through the knobs'
        transforms."""
        obs = np.asarray(observation, dtype=np.float32)
        for transform in self.observe:
            obs = transform(obs)
        return obs

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = self.features(observation)
        if self.normalizer is not None and self.normalizer.norm_obs:
            obs = self.normalizer.normalize_obs(obs).astype(np.float32)
        return self.model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)


def trained_agent(
    model: Any, normalizer: VecNormalize | None, config: dict[str, Any], env: gym.Env | None = None
) -> Any:
    """The agent of a model trained with ``config``, taking raw observations: its
    :meth:`NormalizedPolicy.for_config`; for a residual agent's config the
    :class:`agents.residual.ResidualPolicy` on its controller designed for ``env`` (default:
    an env made from the config's ``env_id`` and ``env_kwargs``)."""
    policy: Any = NormalizedPolicy.for_config(model, normalizer, config)
    wrappers = [knob for knob in KNOBS if knob.policy is not None and config.get(knob.key)]
    if not wrappers:
        return policy
    design = env if env is not None else gym.make(config["env_id"], **config.get("env_kwargs", {}))
    for knob in wrappers:
        policy = knob.policy(policy, config[knob.key], design)
    if env is None:
        design.close()
    return policy


class CraneEvalCallback(BaseCallback):
    """Every ``eval_freq`` env steps, score the current policy with :func:`crane_gym.evaluate`
    on a fixed, seeded task set, log the crane metrics, and keep the best model.

    Parameters
    ----------
    eval_env : gymnasium.Env
        The evaluation env (raw observations).
    episodes : list of (dict, int)
        The reset options and seed of each evaluation episode
        (:func:`agents.config.evaluation_episodes`).
    eval_freq : int
        Period [env steps, summed over the training envs].
    run_dir : Path
        Where ``best_model.zip`` (and ``best_vecnormalize.pkl``) go.
    evaluate_at_start : bool
        Also evaluate when training starts (after the other callbacks' starts, e.g. a policy
        seeded from demonstrations), so that the starting policy can be the best one.
    config : dict, optional
        The resolved training config: the model is scored as :func:`trained_agent` builds it
        (its ``obs_zoom``; a residual agent on its controller, designed for ``eval_env``).
        Default: a plain policy.
    """

    def __init__(
        self,
        eval_env: gym.Env,
        episodes: list[tuple[dict[str, Any], int]],
        eval_freq: int,
        run_dir: Path,
        evaluate_at_start: bool = False,
        config: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(verbose=0)
        self.eval_env = eval_env
        self.options = check_options([option for option, _ in episodes])
        self.seeds = [int(seed) for _, seed in episodes]
        self.eval_freq = in_range("eval_freq", eval_freq, 1, integer=True)
        self.run_dir = run_dir
        self.evaluate_at_start = evaluate_at_start
        self.config = dict(config or {})
        self.best_return = -np.inf
        self.best_timesteps: int | None = None
        self.history: list[dict[str, float]] = []
        self._next = eval_freq

    def _normalizer(self) -> VecNormalize | None:
        env = self.model.get_env()
        return env if isinstance(env, VecNormalize) else None

    def evaluate_now(self) -> dict[str, float]:
        """Evaluate, log, and save the model if it is the best so far; returns the summary."""
        norm = self._normalizer()
        result = evaluate_options(
            trained_agent(self.model, norm, self.config, self.eval_env),
            self.eval_env,
            self.options,
            self.seeds[0],
        )
        played = [int(episode["seed"]) for episode in result.episodes]
        if played != self.seeds:  # crane_gym.evaluate seeds episode k with seed + k
            raise RuntimeError(f"the evaluation played seeds {played}, its episodes are seeded {self.seeds}")
        summary = {k: float(result.summary[k]) for k in LOGGED_METRICS}
        summary["timesteps"] = int(self.num_timesteps)
        for key in LOGGED_METRICS:
            self.logger.record(f"eval/{key}", summary[key])
        self.logger.dump(self.num_timesteps)
        if summary["return"] > self.best_return:
            self.best_return = summary["return"]
            self.best_timesteps = int(self.num_timesteps)
            self.model.save(self.run_dir / "best_model.zip")
            norm = self._normalizer()
            if norm is not None:
                norm.save(str(self.run_dir / "best_vecnormalize.pkl"))
            summary["best"] = True
        self.history.append(summary)
        return summary

    def _on_training_start(self) -> None:
        if self.evaluate_at_start:
            self.evaluate_now()

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self._next += self.eval_freq
            self.evaluate_now()
        return True


def check_options(options: Any) -> list[dict[str, Any]]:
    """``eval_options`` as a list of reset-option dicts; ValueError naming a bad one."""
    if not isinstance(options, (list, tuple)) or not options:
        raise ValueError(f"eval_options must be a non-empty list of reset-option dicts, got {options!r}")
    for entry in options:
        if not isinstance(entry, dict):
            raise ValueError(f"eval_options entries are dicts of reset options, got {entry!r}")
    return [dict(entry) for entry in options]


def evaluate_options(policy: Any, env: gym.Env, options: list[dict[str, Any]], seed: int) -> Any:
    """:func:`crane_gym.evaluate` of ``policy`` on one episode per entry of ``options``,
    episode ``k`` seeded ``seed + k``."""
    return crane_gym.evaluate(policy, env, n_episodes=len(options), seed=seed, options=options)


def training_env_kwargs(config: dict[str, Any]) -> dict[str, Any]:
    """``gym.make`` arguments of the training envs: ``env_kwargs`` with ``train_task`` merged in."""
    env_kwargs = dict(config["env_kwargs"])
    if config.get("train_task"):
        env_kwargs["task"] = {**(env_kwargs.get("task") or {}), **config["train_task"]}
    return env_kwargs


def make_training_env(config: dict[str, Any], env_id: str, seed: int, algo: str = "ppo") -> VecEnv:
    """The training env of a resolved config: the batched core (its ``n_envs`` cranes, the
    ``train_task``, the ``param_pool``), wrapped by each knob of :data:`agents.knobs.KNOBS`
    that changes it, in the registry's order."""
    venv: VecEnv = CoreVecEnv(env_id, config["n_envs"], training_env_kwargs(config), config.get("param_pool"))
    venv.seed(seed)
    ctx = Context(algo, env_id, seed, config)
    for knob in KNOBS:
        if knob.training_env is not None and config.get(knob.key):
            venv = knob.training_env(venv, config[knob.key], ctx)
    return venv


def action_noise(spec: dict[str, Any], ctx: Context, kwargs: dict[str, Any]) -> None:
    """The ``action_noise`` knob: off-policy exploration noise in the constructor's ``kwargs``."""
    kind, sigma = spec.get("type", "normal"), float(spec.get("sigma", 0.1))
    cls = {"normal": NormalActionNoise, "ornstein_uhlenbeck": OrnsteinUhlenbeckActionNoise}.get(kind)
    if cls is None:
        raise ValueError(f"action_noise type {kind!r} unknown; allowed: normal, ornstein_uhlenbeck")
    n = ctx.venv.action_space.shape[0]
    kwargs["action_noise"] = cls(mean=np.zeros(n), sigma=sigma * np.ones(n))


def train(
    algo: str,
    env_id: str,
    seed: int = 0,
    n_timesteps: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    log_folder: str | Path = "logs",
    progress: bool = True,
    hyperparams: dict[str, Any] | None = None,
) -> Path:
    """Train ``algo`` on ``env_id`` with ``hyperparams/<algo>.yml``.

    Parameters
    ----------
    algo : {"ppo", "sac", "td3", "ppo_lstm"}
        Or a residual agent (``"ppo_residual"``...).
    env_id : str
        An env id with an entry in the hyperparameter file.
    seed : int
        Seed of the model, the training envs and the action noise.
    n_timesteps : int, optional
        Overrides the config's budget.
    env_kwargs : dict, optional
        Merged over the config's ``env_kwargs``.
    log_folder : str or Path
        Root of the run folders.
    progress : bool
        Show SB3's progress bar.
    hyperparams : dict, optional
        Entries replacing the config's (e.g. ``{"learning_starts": 100}``); saved in the
        resolved config like the rest.

    Returns
    -------
    Path
        The run folder.
    """
    import torch

    algo = check_algo(algo)
    config = resolve_config(algo, env_id, n_timesteps, env_kwargs, hyperparams)
    run_dir = fresh_run_dir(Path(log_folder) / algo, run_name(env_id, seed))
    budget = int(config["n_timesteps"])
    if base_algo(algo) in ON_POLICY:
        rollout = int(config.get("n_steps", 2048)) * int(config["n_envs"])
        trained = -(-budget // rollout) * rollout
        if trained != budget:
            warnings.warn(
                f"PPO collects whole rollouts of n_steps x n_envs = {rollout:,} steps: a budget of "
                f"{budget:,} timesteps trains {trained:,}",
                stacklevel=2,
            )
    resolved = {"algo": algo, "env_id": env_id, "seed": seed, **config}
    (run_dir / "config.yml").write_text(yaml.safe_dump(resolved, sort_keys=False))

    torch.set_num_threads(1)
    venv = make_training_env(config, env_id, seed, algo)
    kwargs = schedules({k: v for k, v in config.items() if k not in TRAINER_KEYS and k != "policy"})
    kwargs["policy_kwargs"] = policy_kwargs_objects(config.get("policy_kwargs"))
    eval_env = gym.make(env_id, **config["env_kwargs"])
    ctx = Context(algo, env_id, seed, config, eval_env, venv)
    policy: Any = config["policy"]
    active = [knob for knob in KNOBS if config.get(knob.key)]
    for knob in active:  # what each knob adds to the algorithm's constructor
        if knob.model is not None:
            policy = knob.model(config[knob.key], ctx, kwargs) or policy
    model = algo_class(algo)(
        policy,
        venv,
        seed=seed,
        device="cpu",
        tensorboard_log=str(run_dir / "tb"),
        verbose=0,
        **kwargs,
    )
    episodes = evaluation_episodes({**config, "seed": seed})
    callback = CraneEvalCallback(
        eval_env,
        episodes,
        int(config.get("eval_freq", 10_000)),
        run_dir,
        evaluate_at_start=config.get("demonstrations") is not None or "residual" in config,
        config=config,
    )
    # The knobs' callbacks in the registry's order, then the evaluation's.
    callbacks: list[BaseCallback] = [knob.callback(config[knob.key], ctx) for knob in active if knob.callback]
    callbacks.append(callback)
    demo_callback = next((c for c in callbacks if isinstance(c, DemonstrationCallback)), None)
    start = time.perf_counter()
    model.learn(
        total_timesteps=int(config["n_timesteps"]),
        callback=CallbackList(callbacks),
        progress_bar=progress,
        tb_log_name=algo,
    )
    train_seconds = time.perf_counter() - start
    final = callback.evaluate_now()
    model.save(run_dir / "model.zip")
    if isinstance(venv, VecNormalize):
        venv.save(str(run_dir / "vecnormalize.pkl"))
    info = {
        "algo": algo,
        "env_id": env_id,
        "seed": seed,
        "timesteps": int(model.num_timesteps),
        "train_seconds": round(train_seconds, 1),
        "torch_threads": torch.get_num_threads(),
        "machine": platform.processor() or platform.machine(),
        "best_return": float(callback.best_return),
        "best_timesteps": callback.best_timesteps,
        "final": final,
        **({"demonstrations": demo_callback.record} if demo_callback is not None else {}),
        "evaluations": callback.history,
    }
    (run_dir / "training.json").write_text(json.dumps(info, indent=2))
    eval_env.close()
    venv.close()
    return run_dir
