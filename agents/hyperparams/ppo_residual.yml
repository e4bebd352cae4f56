# Residual PPO: a learned correction on a classical controller (agents/residual.py), keyed
# by env id. Data only. Trainer keys are described in agents/config.py.
# Notes on this file's probes: docs/experiments.md, "ppo_residual.yml".

CraneGym/Crane1D-v0:
  # On zv's shaped transfer, the same training tasks as the from-scratch agent; fewer
  # cranes than from scratch, as each crane's controller steps in Python.
  residual: {base: zv, scale: 0.5}
  n_timesteps: 6000000
  policy: MlpPolicy
  n_envs: 256
  normalize: {norm_obs: true, norm_reward: true}
  param_pool: {rope_length: [1.2, 1.3, 1.45, 1.628, 1.8, 1.95, 2.1, 2.3]}
  train_task: {time_limit: 20.0, distance_range: [0.5, 3.0]}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_1.0e-4
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -1.5}
  eval_freq: 1000000
  eval_options:
    - {distance: 0.5}
    - {distance: 1.0}
    - {distance: 1.8}
    - {distance: 2.2}
    - {distance: -1.5}
    - {distance: 2.5}

CraneGym/Crane1DRobust-v0:
  # The probes behind this entry: docs/experiments.md, "ppo_residual.yml: CraneGym/Crane1DRobust-v0".
  residual: {base: lqr_digital_redesign, scale: 0.5}
  n_timesteps: 3000000
  policy: MlpPolicy
  n_envs: 256
  normalize: {norm_obs: true, norm_reward: true}
  train_task: {time_limit: 25.0}
  curriculum: {tolerance: 3.0, until: 0.5}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_1.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -2.5}
  eval_freq: 500000
  eval_options: [{}, {}, {}, {}, {}, {}, {}, {}]

CraneGym/Crane2DRobust-v0:
  # The probes behind this entry: docs/experiments.md, "ppo_residual.yml: CraneGym/Crane2DRobust-v0".
  residual: {base: lqr, scale: 0.5}
  n_timesteps: 2000000
  policy: MlpPolicy
  n_envs: 256
  normalize: {norm_obs: true, norm_reward: true}
  train_task: {time_limit: 25.0}
  curriculum: {tolerance: 3.0, until: 1.0}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_1.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -2.5}
  eval_freq: 500000
  eval_options: [{}, {}, {}, {}, {}, {}, {}, {}]

CraneGym/HoistCraneRobust-v0:
  # The probes behind this entry: docs/experiments.md, "ppo_residual.yml: CraneGym/HoistCraneRobust-v0".
  residual: {base: lqr, scale: 0.5}
  n_timesteps: 2000000
  policy: MlpPolicy
  n_envs: 256
  normalize: {norm_obs: true, norm_reward: true}
  train_task: {time_limit: 25.0}
  curriculum: {tolerance: 3.0, until: 0.5}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_1.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -2.5}
  eval_freq: 500000
  eval_options: [{}, {}, {}, {}, {}, {}, {}, {}]
