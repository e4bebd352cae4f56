# Proximal Policy Optimization, keyed by env id. Data only: nothing here is evaluated.
# Trainer keys are described in agents/config.py; the rest go to PPO().

CraneGym/Crane1D-v0:
  # The probes behind this entry: docs/experiments.md, "ppo.yml: CraneGym/Crane1D-v0".
  n_timesteps: 32000000
  policy: MlpPolicy
  n_envs: 512
  normalize: {norm_obs: true, norm_reward: true}
  param_pool:
    rope_length: [1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.3, 2.4, 2.5]
  train_task: {time_limit: 20.0, distance_range: [0.5, 3.0]}
  curriculum: {tolerance: 3.0, until: 0.5, final: 0.5}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_1.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -3.0}
  obs_zoom: [[0, 0.2], [1, 0.2], [2, 0.015], [3, 0.04]]
  mirror: [{obs: [0, 1, 2, 3], action: [0]}]
  eval_freq: 2000000
  eval_options:
    - {distance: 0.5}
    - {distance: 1.0}
    - {distance: 1.8}
    - {distance: 2.2}
    - {distance: -1.5}
    - {distance: 2.5}

CraneGym/Crane2D-v0:
  # The probes behind this entry: docs/experiments.md, "ppo.yml: CraneGym/Crane2D-v0".
  n_timesteps: 48000000
  policy: MlpPolicy
  n_envs: 512
  normalize: {norm_obs: true, norm_reward: true}
  param_pool: {rope_length: [1.2, 1.3, 1.45, 1.628, 1.8, 1.95, 2.1, 2.3]}
  train_task: {time_limit: 20.0}
  curriculum: {tolerance: 3.0, until: 0.5}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_1.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -2.0}
  obs_zoom: [[0, 0.2], [1, 0.2], [2, 0.2], [3, 0.2], [4, 0.015], [5, 0.04], [6, 0.015], [7, 0.04]]
  eval_freq: 2000000
  eval_options:
    - {target: [1.8, 0.0]}
    - {target: [0.0, 1.5]}
    - {target: [1.2, 1.2]}
    - {target: [-1.0, 0.6]}
    - {target: [0.5, -2.0]}

CraneGym/HoistCrane-v0:
  # The probes behind this entry: docs/experiments.md, "ppo.yml: CraneGym/HoistCrane-v0".
  n_timesteps: 48000000
  policy: MlpPolicy
  n_envs: 512
  normalize: {norm_obs: true, norm_reward: true}
  train_task: {time_limit: 20.0}
  curriculum: {tolerance: 3.0, until: 0.5}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_1.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -3.0}
  obs_zoom: [[0, 0.2], [1, 0.2], [5, 0.1], [6, 0.1]]
  eval_freq: 2000000
  eval_options:
    - {distance: 1.8, initial_length: 2.0, target_length: 1.2}
    - {distance: 2.2, initial_length: 1.5, target_length: 2.2}
    - {distance: 1.0, initial_length: 2.5, target_length: 1.5}
    - {distance: -1.5, initial_length: 1.8, target_length: 1.0}

CraneGym/Crane1DRobust-v0:
  # The probes behind this entry: docs/experiments.md, "ppo.yml: CraneGym/Crane1DRobust-v0".
  n_timesteps: 36000000
  policy: MlpPolicy
  n_envs: 512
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
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -3.0}
  eval_freq: 2000000
  eval_options: [{}, {}, {}, {}, {}, {}, {}, {}]

CraneGym/HoistCraneRobust-v0:
  # The probes behind this entry: docs/experiments.md, "ppo.yml: CraneGym/HoistCraneRobust-v0".
  n_timesteps: 36000000
  policy: MlpPolicy
  n_envs: 512
  normalize: {norm_obs: true, norm_reward: true}
  train_task: {time_limit: 25.0}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_1.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -3.0}
  eval_freq: 2000000
  eval_options: [{}, {}, {}, {}, {}, {}, {}, {}]

CraneGym/Crane2DRobust-v0:
  # The probes behind this entry: docs/experiments.md, "ppo.yml: CraneGym/Crane2DRobust-v0".
  n_timesteps: 32000000
  policy: MlpPolicy
  n_envs: 512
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
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: {net_arch: [64, 64], activation_fn: tanh, log_std_init: -3.0}
  eval_freq: 2000000
  eval_options: [{}, {}, {}, {}, {}, {}, {}, {}]
