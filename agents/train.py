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
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecFrameStack, VecNormalize

from agents.config import (
    ON_POLICY,
    TRAINER_KEYS,
    base_algo,
    check_algo,
    check_frame_stack,
    policy_kwargs_objects,
    resolve_config,
    schedules,
)
from agents.core_vec_env import CoreVecEnv
from agents.demonstrations import DemonstrationCallback, check_demonstrations
from agents.eval_tasks import check_entries, evaluate_entries
from agents.wrappers import ParameterPool, pool_combinations
from agents.zoom import VecZoom, check_zoom
from agents.zoom import zoom as zoom_features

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


def stack_frames(history: np.ndarray | None, observation: np.ndarray, n: int, start: bool) -> np.ndarray:
    """The last ``n`` observations side by side, oldest first, zeros before the episode's
    first: what SB3's :class:`~stable_baselines3.common.vec_env.VecFrameStack` feeds a policy
    trained on it, for one env. ``history`` is the previous call's result (``None``, or
    ``start``, begins an episode)."""
    obs = np.asarray(observation, dtype=np.float32)
    if history is None or start:
        history = np.zeros(obs.shape[:-1] + (obs.shape[-1] * n,), dtype=np.float32)
    return np.concatenate([history[..., obs.shape[-1] :], obs], axis=-1)


class NormalizedPolicy:
    """A model and (optionally) observation-normalization statistics as one policy whose
    ``predict`` takes raw observations.

    With ``frame_stack`` > 1 the model was trained on the last ``frame_stack`` observations
    (``frame_stack`` in the config): ``predict`` keeps them as its ``state``, the way a
    recurrent SB3 policy keeps its hidden state, and starts afresh where ``episode_start``
    is true (or no state is given). With ``zoom`` (the config's ``obs_zoom``) the model was
    trained on the observation with its magnified features (:func:`agents.zoom.zoom`),
    added here first, as in training.
    """

    def __init__(
        self,
        model: Any,
        normalizer: VecNormalize | None = None,
        frame_stack: int = 1,
        zoom: list | None = None,
    ) -> None:
        self.model = model
        self.normalizer = normalizer
        self.frame_stack = check_frame_stack(frame_stack)
        self.zoom = check_zoom(zoom) if zoom else None

    @classmethod
    def for_config(
        cls, model: Any, normalizer: VecNormalize | None, config: dict[str, Any]
    ) -> NormalizedPolicy:
        """The policy of a model trained with ``config`` (its ``frame_stack`` and ``obs_zoom``)."""
        return cls(model, normalizer, config.get("frame_stack", 1), config.get("obs_zoom"))

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float32)
        if self.zoom is not None:
            obs = zoom_features(obs, self.zoom)
        if self.frame_stack > 1:
            start = episode_start is not None and bool(np.asarray(episode_start).any())
            state = obs = stack_frames(state, obs, self.frame_stack, start)
        if self.normalizer is not None and self.normalizer.norm_obs:
            obs = self.normalizer.normalize_obs(obs).astype(np.float32)
        if self.frame_stack > 1:
            action, _ = self.model.predict(obs, deterministic=deterministic)
            return action, state
        return self.model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)


def trained_agent(
    model: Any, normalizer: VecNormalize | None, config: dict[str, Any], env: gym.Env | None = None
) -> Any:
    """The agent of a model trained with ``config``, taking raw observations: its
    :meth:`NormalizedPolicy.for_config`; for a residual agent's config the
    :class:`agents.residual.ResidualPolicy` on its controller designed for ``env``, for an
    ``obs_estimator`` config the :class:`agents.estimated.EstimatedPolicy` on the estimator
    designed for ``env`` (default: an env made from the config's ``env_id`` and
    ``env_kwargs``)."""
    policy = NormalizedPolicy.for_config(model, normalizer, config)
    if config.get("obs_estimator"):
        from agents.estimated import EstimatedPolicy

        wrapper: Any = EstimatedPolicy
    elif config.get("residual"):
        from agents.residual import ResidualPolicy

        def wrapper(agent: Any, design: gym.Env) -> Any:
            return ResidualPolicy(agent, config["residual"], design)
    else:
        return policy
    if env is not None:
        return wrapper(policy, env)
    design = gym.make(config["env_id"], **config.get("env_kwargs", {}))
    agent = wrapper(policy, design)
    design.close()
    return agent


class CraneEvalCallback(BaseCallback):
    """Every ``eval_freq`` env steps, score the current policy with :func:`crane_gym.evaluate`
    on a fixed, seeded task set, log the crane metrics, and keep the best model.

    Parameters
    ----------
    eval_env : gymnasium.Env
        The evaluation env (raw observations).
    options : list of dict
        Reset options, one per evaluation episode, each with optional crane ``params``
        (:mod:`agents.eval_tasks`; the env kwargs they merge over are ``config``'s).
    eval_freq : int
        Period [env steps, summed over the training envs].
    run_dir : Path
        Where ``best_model.zip`` (and ``best_vecnormalize.pkl``) go.
    seed : int
        Seed of the evaluation episodes.
    evaluate_at_start : bool
        Also evaluate when training starts (after the other callbacks' starts, e.g. a policy
        seeded from demonstrations), so that the starting policy can be the best one.
    config : dict, optional
        The resolved training config: the model is scored as :func:`trained_agent` builds it
        (its ``frame_stack`` and ``obs_zoom``; a residual agent on its controller, an
        ``obs_estimator`` agent on its estimator, designed for ``eval_env``). Default: a plain
        policy.
    """

    def __init__(
        self,
        eval_env: gym.Env,
        options: list[dict],
        eval_freq: int,
        run_dir: Path,
        seed: int = 0,
        evaluate_at_start: bool = False,
        config: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(verbose=0)
        if not isinstance(eval_freq, int) or eval_freq < 1:
            raise ValueError(f"eval_freq must be an integer >= 1, got {eval_freq!r}")
        self.eval_env = eval_env
        self.options = check_entries(list(options))
        self.eval_freq = eval_freq
        self.run_dir = run_dir
        self.seed = seed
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
        result = evaluate_entries(
            lambda env: trained_agent(self.model, norm, self.config, env),
            self.eval_env,
            self.config.get("env_kwargs", {}),
            self.options,
            self.seed,
        )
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


def _make_env(env_id: str, env_kwargs: dict[str, Any], pool: dict[str, list] | None):
    def factory() -> gym.Env:
        env = ParameterPool(env_id, env_kwargs, pool) if pool else gym.make(env_id, **env_kwargs)
        return Monitor(env)

    return factory


def _action_noise(spec: dict[str, Any] | None, n_actions: int):
    if not spec:
        return None
    kind, sigma = spec.get("type", "normal"), float(spec.get("sigma", 0.1))
    cls = {"normal": NormalActionNoise, "ornstein_uhlenbeck": OrnsteinUhlenbeckActionNoise}.get(kind)
    if cls is None:
        raise ValueError(f"action_noise type {kind!r} unknown; allowed: normal, ornstein_uhlenbeck")
    return cls(mean=np.zeros(n_actions), sigma=sigma * np.ones(n_actions))


def training_env_kwargs(config: dict[str, Any]) -> dict[str, Any]:
    """``gym.make`` arguments of the training envs: ``env_kwargs`` with ``train_task`` merged in."""
    env_kwargs = dict(config["env_kwargs"])
    if config.get("train_task"):
        env_kwargs["task"] = {**(env_kwargs.get("task") or {}), **config["train_task"]}
    return env_kwargs


def make_training_env(config: dict[str, Any], env_id: str, seed: int) -> VecEnv:
    """The (normalized) vector env of a resolved config."""
    env_kwargs = training_env_kwargs(config)
    kind = config.get("vec_env", "dummy")
    if kind == "core":
        venv: VecEnv = CoreVecEnv(env_id, config["n_envs"], env_kwargs, config.get("param_pool"))
        focus = config.get("period_focus")
        if focus:
            from agents.focus import apply_period_focus, period_focus_ranges

            # A late focus (PeriodFocusStart) is checked now, not a run's share in.
            (period_focus_ranges if focus.get("start") else apply_period_focus)(venv, focus)
    elif kind == "dummy":
        pool = config.get("param_pool")
        venv = DummyVecEnv([_make_env(env_id, env_kwargs, pool) for _ in range(config["n_envs"])])
    else:
        raise ValueError(f"vec_env {kind!r} unknown; allowed: dummy, core")
    venv.seed(seed)
    if config.get("residual"):
        from agents.residual import ResidualVecEnv, training_bases

        spec = config["residual"]
        venv = ResidualVecEnv(venv, training_bases(venv, env_id, spec), spec["scale"])
    if config.get("obs_estimator"):
        from agents.core_vec_env import per_crane
        from agents.estimated import VecEstimate, estimator

        venv = VecEstimate(venv, per_crane(venv, env_id, estimator, "obs_estimator"))
    if config.get("obs_zoom"):
        venv = VecZoom(venv, config["obs_zoom"])
    if config.get("frame_stack", 1) > 1:
        venv = VecFrameStack(venv, config["frame_stack"])
    norm = config["normalize"]
    if norm:
        kwargs = dict(norm) if isinstance(norm, dict) else {}
        kwargs.setdefault("gamma", config.get("gamma", 0.99))
        venv = VecNormalize(venv, **kwargs)
    return venv


def mirror_policy(
    config: dict[str, Any], env_id: str, conditions: Any, venv: VecEnv, policy_kwargs: dict[str, Any]
) -> type:
    """The config's ``mirror`` (:mod:`agents.mirror`, checked by
    :func:`agents.config.resolve_config`): :class:`agents.mirror.MirrorPolicy`, with its
    reflections of the training env's observation (and its ``obs_zoom`` features) added to
    ``policy_kwargs`` and its normalization's statistics kept symmetric
    (:func:`agents.mirror.mirror_normalizer`). ValueError where the crane's ``conditions``
    (the env's, or ``None``) blow wind, whose fixed direction no reflection of the rail
    preserves."""
    from agents.mirror import MirrorPolicy, mirror_normalizer, mirror_signs

    wind = None if conditions is None else conditions.wind
    if wind is not None and (wind.speed or wind.gust):
        raise ValueError(
            f"mirror: {env_id}'s conditions blow wind ({wind.speed} m/s, gusts {wind.gust} m/s) along a "
            "fixed direction, so the crane is not symmetric under a reflection of its rail"
        )
    zoom = check_zoom(config["obs_zoom"]) if config.get("obs_zoom") else []
    raw = int(venv.observation_space.shape[0]) - len(zoom)
    signs = mirror_signs(config["mirror"], raw, int(venv.action_space.shape[0]), zoom)
    mirror_normalizer(venv, signs)
    policy_kwargs["mirror_signs"] = signs
    return MirrorPolicy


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
    demo_spec = config.get("demonstrations")
    if demo_spec is not None:
        demo_spec = check_demonstrations(demo_spec, algo)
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
    venv = make_training_env(config, env_id, seed)
    kwargs = schedules({k: v for k, v in config.items() if k not in TRAINER_KEYS and k != "policy"})
    kwargs["policy_kwargs"] = policy_kwargs_objects(config.get("policy_kwargs"))
    noise = _action_noise(config.get("action_noise"), venv.action_space.shape[0])
    if noise is not None:
        kwargs["action_noise"] = noise
    eval_env = gym.make(env_id, **config["env_kwargs"])
    policy: Any = config["policy"]
    if config.get("mirror"):
        policy = mirror_policy(config, env_id, eval_env.unwrapped.conditions, venv, kwargs["policy_kwargs"])
    model = algo_class(algo)(
        policy,
        venv,
        seed=seed,
        device="cpu",
        tensorboard_log=str(run_dir / "tb"),
        verbose=0,
        **kwargs,
    )
    options = config.get("eval_options") or [{}] * 5
    callback = CraneEvalCallback(
        eval_env,
        options,
        int(config.get("eval_freq", 10_000)),
        run_dir,
        seed=10_000 + seed,
        evaluate_at_start=demo_spec is not None or "residual" in config,
        config=config,
    )
    callbacks: list[BaseCallback] = [callback]
    if config.get("curriculum"):
        from agents.curriculum import ToleranceCurriculum

        callbacks.insert(0, ToleranceCurriculum(config["curriculum"], int(config["n_timesteps"])))
    if (config.get("period_focus") or {}).get("start"):
        from agents.focus import PeriodFocusStart

        callbacks.insert(0, PeriodFocusStart(config["period_focus"], int(config["n_timesteps"])))
    demo_callback = None
    if demo_spec is not None:
        members = pool_combinations(config.get("param_pool"))
        demo_callback = DemonstrationCallback(demo_spec, env_id, training_env_kwargs(config), members, seed)
        callbacks.insert(0, demo_callback)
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
