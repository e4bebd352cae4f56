"""Learning from demonstrations: a classical controller's transfers seed a SAC agent.

With a ``demonstrations`` entry in its config, a SAC run starts from a controller's
behaviour instead of from scratch, in three steps taken when training starts (inside
:meth:`~stable_baselines3.common.base_class.BaseAlgorithm.learn`, so the measured training
time includes them):

1. the controller (any :mod:`baselines` name) carries out ``episodes`` training tasks on
   the training cranes (the parameter pool's members in turn), and every transition goes
   into the replay buffer, where it stays for the whole run (as in DDPG from
   demonstrations, Vecerik et al., 2017). With ``noise`` > 0 the crane executes the
   controller's action plus Gaussian noise of that standard deviation while the controller's
   own action is what is recorded for cloning (DART, Laskey et al., 2017): the demonstrations
   then show how a feedback controller recovers from the small errors a clone makes;
2. the actor's deterministic action is fitted to the demonstrated actions (behaviour
   cloning) for ``bc_steps`` minibatches, and its exploration set to a constant
   pre-squash standard deviation ``std`` (observation normalization, where the config has
   it, takes the demonstrations' statistics and keeps them for the run);
3. the critics (and the entropy coefficient) are trained with the cloned actor held fixed
   for ``critic_steps`` SAC updates, so that the first online updates of the actor follow a
   critic that already values the demonstrated behaviour, not a random one.

SAC then trains online, on the demonstrations and its own experience alike. With
``keep_cloning``, every SAC update is followed by a behaviour-cloning step on a minibatch of
demonstrations, applied only where the critic rates the demonstrated action above the
actor's own (the Q-filter of Nair et al., 2018): the agent keeps what the controller does
well and is free to improve on it elsewhere (``q_filter: false`` clones everywhere, a plain
behaviour-cloning regularizer). The periodic crane-metric evaluation keeps the best model,
the starting clone included. The reward is the env's own throughout.

On the cranes (``docs/experiments.md``): with SAC's two critics the online
updates unlearned every clone within 10k steps, Q-filter or not; with five critics and
demonstrations executed with noise of 0.3 (changed together, not separated) they improve
on it (the shipped Crane2D and HoistCrane agents).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

from crane_gym.checks import in_range

#: Keys of a config's ``demonstrations`` entry, with their defaults (``controller`` has none).
DEMONSTRATION_KEYS = {
    "controller": None,
    "episodes": 100,
    "noise": 0.0,
    "bc_steps": 2000,
    "std": 0.1,
    "critic_steps": 2000,
    "keep_cloning": False,
    "q_filter": True,
}


def check_demonstrations(spec: Any, algo: str) -> dict[str, Any]:
    """A config's ``demonstrations`` entry with its defaults filled in; ``ValueError`` naming
    the bad key or value."""
    import baselines

    if algo != "sac":
        raise ValueError(f"demonstrations are supported for sac only, got algo {algo!r}")
    if not isinstance(spec, dict):
        raise ValueError(f"demonstrations must be a dict with keys {list(DEMONSTRATION_KEYS)}, got {spec!r}")
    unknown = set(spec) - set(DEMONSTRATION_KEYS)
    if unknown:
        allowed = list(DEMONSTRATION_KEYS)
        raise ValueError(f"unknown demonstrations key(s) {sorted(unknown)}; allowed: {allowed}")
    out = {**DEMONSTRATION_KEYS, **spec}
    if out["controller"] not in baselines.REGISTRY:
        known = ", ".join(baselines.REGISTRY)
        raise ValueError(f"demonstrations.controller {out['controller']!r} unknown; allowed: {known}")
    for key, low, high in (("noise", 0.0, 1.0), ("std", 1e-3, 1.0)):
        in_range(f"demonstrations.{key}", out[key], low, high)
    for key in ("keep_cloning", "q_filter"):
        if not isinstance(out[key], bool):
            raise ValueError(f"demonstrations.{key} must be true or false, got {out[key]!r}")
    for key in ("episodes", "bc_steps", "critic_steps"):
        in_range(f"demonstrations.{key}", out[key], 1 if key == "episodes" else 0, integer=True)
    return out


@dataclass
class Demonstrations:
    """Transitions of a controller's episodes, flat over episodes.

    Attributes
    ----------
    observations, next_observations : ndarray, shape (n, obs_dim)
        Raw (unnormalized) observations before and after each step.
    actions : ndarray, shape (n, act_dim)
        The controller's actions, clipped to the action bounds.
    executed : ndarray, shape (n, act_dim)
        The actions the crane executed (``actions`` plus the noise, clipped).
    rewards : ndarray, shape (n,)
    terminated, truncated : ndarray of bool, shape (n,)
    returns : list of float
        Return of each episode.
    successes : int
        Episodes that ended settled.
    """

    observations: NDArray[np.float32]
    next_observations: NDArray[np.float32]
    actions: NDArray[np.float32]
    executed: NDArray[np.float32]
    rewards: NDArray[np.float32]
    terminated: NDArray[np.bool_]
    truncated: NDArray[np.bool_]
    returns: list[float]
    successes: int

    def __len__(self) -> int:
        return len(self.rewards)


def collect(
    controller: str,
    env_id: str,
    env_kwargs: dict[str, Any],
    pool_members: list[dict[str, Any]],
    episodes: int,
    seed: int,
    noise: float = 0.0,
) -> Demonstrations:
    """Run ``controller`` on ``episodes`` randomly drawn tasks.

    Parameters
    ----------
    controller : str
        A :mod:`baselines` name.
    env_id : str
    env_kwargs : dict
        ``gym.make`` arguments of the training env (its task included).
    pool_members : list of dict
        Parameter overrides of each training crane (``[{}]`` without a pool); episode ``i``
        runs on member ``i % len(pool_members)``, the controller built for that member's
        parameters.
    episodes : int
    seed : int
        Episode ``i`` resets with seed ``seed + i``; the noise is drawn from ``seed`` too.
    noise : float
        Standard deviation of the Gaussian noise added to the executed actions.
    """
    import baselines

    base = dict(env_kwargs.get("params") or {})
    envs = [gym.make(env_id, **{**env_kwargs, "params": {**base, **m}}) for m in pool_members]
    policies = [baselines.make(controller, env) for env in envs]
    rows: dict[str, list] = {k: [] for k in ("obs", "next", "act", "exe", "rew", "term", "trunc")}
    rng = np.random.default_rng(seed)
    returns, successes = [], 0
    low, high = envs[0].action_space.low, envs[0].action_space.high
    for i in range(episodes):
        env, policy = envs[i % len(envs)], policies[i % len(envs)]
        obs, _ = env.reset(seed=seed + i)
        start, total = True, 0.0
        while True:
            action, _ = policy.predict(obs, episode_start=np.array([start]), deterministic=True)
            action = np.clip(np.asarray(action, dtype=np.float32).reshape(low.shape), low, high)
            start = False
            executed = action
            if noise > 0.0:
                jitter = rng.normal(0.0, noise, action.shape)
                executed = np.clip(action + jitter, low, high).astype(np.float32)
            next_obs, reward, terminated, truncated, _ = env.step(executed)
            for key, value in zip(rows, (obs, next_obs, action, executed, reward, terminated, truncated)):
                rows[key].append(value)
            total += float(reward)
            obs = next_obs
            if terminated or truncated:
                returns.append(total)
                successes += bool(terminated)
                break
    for env in envs:
        env.close()
    return Demonstrations(
        observations=np.asarray(rows["obs"], dtype=np.float32),
        next_observations=np.asarray(rows["next"], dtype=np.float32),
        actions=np.asarray(rows["act"], dtype=np.float32),
        executed=np.asarray(rows["exe"], dtype=np.float32),
        rewards=np.asarray(rows["rew"], dtype=np.float32),
        terminated=np.asarray(rows["term"], dtype=bool),
        truncated=np.asarray(rows["trunc"], dtype=bool),
        returns=returns,
        successes=successes,
    )


def fill_replay_buffer(model: Any, demos: Demonstrations) -> int:
    """Add the transitions, with the actions the crane executed, to ``model.replay_buffer``,
    ``model.n_envs`` at a time (a last, incomplete group is left out); returns the number
    added."""
    n_envs = model.n_envs
    added = (len(demos) // n_envs) * n_envs
    for start in range(0, added, n_envs):
        part = slice(start, start + n_envs)
        done = demos.terminated[part] | demos.truncated[part]
        timeouts = demos.truncated[part] & ~demos.terminated[part]
        model.replay_buffer.add(
            demos.observations[part],
            demos.next_observations[part],
            demos.executed[part],
            demos.rewards[part],
            done.astype(np.float32),
            [{"TimeLimit.truncated": bool(t)} for t in timeouts],
        )
    return added


def clone_behaviour(
    model: Any, observations: NDArray, actions: NDArray, steps: int, seed: int, std: float = 0.1
) -> float:
    """Fit the SAC actor's deterministic action ``tanh(mean)`` to ``actions`` (least squares),
    ``observations`` as the actor sees them (normalized), then set its exploration to a
    constant pre-squash standard deviation ``std``. Returns the last minibatch's mean squared
    error.

    The demonstrated actions are a deterministic function of the state, so a fitted
    likelihood would shrink the actor's spread towards zero; SAC's entropy tuning would
    then raise the entropy coefficient until the bonus swamps the reward and unlearn the
    clone. A fixed ``std`` near SAC's target entropy avoids that.
    """
    import torch

    actor = model.actor
    if getattr(actor, "use_sde", False):
        raise ValueError("demonstrations need SAC without use_sde (the actor's spread is set directly)")
    obs_t = torch.as_tensor(observations, dtype=torch.float32, device=model.device)
    act_t = torch.as_tensor(actions, dtype=torch.float32, device=model.device)
    optimizer = torch.optim.Adam(actor.parameters(), lr=model.lr_schedule(1.0))
    rng = np.random.default_rng(seed)
    loss = torch.zeros(())
    actor.set_training_mode(True)
    for _ in range(steps):
        idx = torch.as_tensor(rng.integers(len(obs_t), size=model.batch_size), device=model.device)
        loss = torch.mean((actor(obs_t[idx], deterministic=True) - act_t[idx]) ** 2)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    actor.set_training_mode(False)
    with torch.no_grad():
        actor.log_std.weight.zero_()
        actor.log_std.bias.fill_(float(np.log(std)))
    return float(loss.detach())


def filtered_cloning_step(
    model: Any, observations: NDArray, actions: NDArray, q_filter: bool = True
) -> float:
    """One behaviour-cloning step of the actor on ``(observations, actions)`` (normalized as
    the actor sees them); with ``q_filter``, restricted to the samples where the critic's
    lesser Q-value of the demonstrated action exceeds that of the actor's deterministic
    action. Returns the fraction of samples kept."""
    import torch

    obs_t = torch.as_tensor(observations, dtype=torch.float32, device=model.device)
    act_t = torch.as_tensor(actions, dtype=torch.float32, device=model.device)
    actor = model.actor
    pi = actor(obs_t, deterministic=True)
    keep = torch.ones(len(obs_t), device=model.device)
    if q_filter:
        with torch.no_grad():
            q_demo = torch.min(torch.cat(model.critic(obs_t, act_t), dim=1), dim=1).values
            q_pi = torch.min(torch.cat(model.critic(obs_t, pi.detach()), dim=1), dim=1).values
            keep = (q_demo > q_pi).float()
    loss = torch.mean(keep * torch.sum((pi - act_t) ** 2, dim=1))
    actor.optimizer.zero_grad()
    loss.backward()
    actor.optimizer.step()
    return float(keep.mean())


def warm_up_critic(model: Any, steps: int) -> None:
    """``steps`` SAC updates with the actor's weights frozen: critics, target critics and the
    entropy coefficient learn the cloned actor's values."""
    if steps == 0:
        return
    params = list(model.actor.parameters())
    for p in params:
        p.requires_grad_(False)
    try:
        model.train(gradient_steps=steps, batch_size=model.batch_size)
    finally:
        for p in params:
            p.requires_grad_(True)


class DemonstrationCallback(BaseCallback):
    """Seed a SAC run with a controller's demonstrations when training starts (module
    docstring); what it did is kept in :attr:`record`.

    Parameters
    ----------
    spec : dict
        The checked ``demonstrations`` entry (:func:`check_demonstrations`).
    env_id : str
    env_kwargs : dict
        ``gym.make`` arguments of the training env.
    pool_members : list of dict
        The training cranes' parameter overrides.
    seed : int
    """

    def __init__(
        self,
        spec: dict[str, Any],
        env_id: str,
        env_kwargs: dict[str, Any],
        pool_members: list[dict[str, Any]],
        seed: int,
    ) -> None:
        super().__init__(verbose=0)
        self.spec = spec
        self.env_id = env_id
        self.env_kwargs = env_kwargs
        self.pool_members = pool_members
        self.seed = seed
        self.record: dict[str, Any] = {}
        self._demos: Demonstrations | None = None
        self._observations: NDArray | None = None  # the demonstrations as the actor sees them
        self._rng = np.random.default_rng(seed)
        self._kept: list[float] = []

    def _on_training_start(self) -> None:
        demos = collect(
            self.spec["controller"],
            self.env_id,
            self.env_kwargs,
            self.pool_members,
            self.spec["episodes"],
            seed=1_000_000 + self.seed,
            noise=float(self.spec["noise"]),
        )
        env = self.model.get_env()
        observations = demos.observations
        if isinstance(env, VecNormalize) and env.norm_obs:
            # The statistics of the demonstrations, then held: the cloned actor's inputs
            # would otherwise drift as online data arrives, and the clone with them.
            env.obs_rms.update(np.concatenate([demos.observations, demos.next_observations]))
            env.training = False
            observations = env.normalize_obs(demos.observations)
        added = fill_replay_buffer(self.model, demos)
        bc_loss = None
        if self.spec["bc_steps"] > 0:
            steps, std = self.spec["bc_steps"], float(self.spec["std"])
            bc_loss = clone_behaviour(self.model, observations, demos.actions, steps, self.seed, std)
        warm_up_critic(self.model, self.spec["critic_steps"])
        self.record = {
            **self.spec,
            "transitions": added,
            "demo_success": demos.successes / len(demos.returns),
            "demo_mean_return": float(np.mean(demos.returns)),
            "bc_final_mse": bc_loss,
        }
        self._demos, self._observations = demos, observations
        self.logger.record("demonstrations/transitions", added)
        if bc_loss is not None:
            self.logger.record("demonstrations/bc_mse", bc_loss)

    def _on_rollout_end(self) -> None:
        if not self.spec["keep_cloning"] or self._demos is None:
            return
        if self.model.num_timesteps <= self.model.learning_starts:
            return
        steps = self.model.gradient_steps if self.model.gradient_steps > 0 else 1
        for _ in range(steps):
            idx = self._rng.integers(len(self._demos), size=self.model.batch_size)
            obs, actions = self._observations[idx], self._demos.actions[idx]
            kept = filtered_cloning_step(self.model, obs, actions, self.spec["q_filter"])
            self._kept.append(kept)
        if len(self._kept) >= 1000:
            self.logger.record("demonstrations/q_filter_kept", float(np.mean(self._kept)))
            self._kept.clear()

    def _on_step(self) -> bool:
        return True


def demonstration_callback(spec: dict[str, Any], ctx: Any) -> DemonstrationCallback:
    """The knob's callback (:data:`agents.knobs.KNOBS`): the demonstrations on the training
    cranes (the parameter pool's members, the training task)."""
    from agents.core_vec_env import pool_combinations
    from agents.train import training_env_kwargs

    members = pool_combinations(ctx.config.get("param_pool"))
    spec = check_demonstrations(spec, ctx.algo)
    return DemonstrationCallback(spec, ctx.env_id, training_env_kwargs(ctx.config), members, ctx.seed)
