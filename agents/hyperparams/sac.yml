# Soft Actor-Critic, keyed by env id. Data only: nothing here is evaluated.
# Trainer keys are described in agents/config.py; the rest go to SAC().
# Notes on this file's probes: docs/experiments.md, "sac.yml".

CraneGym/Crane1D-v0:
  # The probes behind this entry: docs/experiments.md, "sac.yml: CraneGym/Crane1D-v0".
  n_timesteps: 100000
  policy: MlpPolicy
  n_envs: 10
  normalize: {norm_obs: true, norm_reward: false}
  param_pool: {rope_length: [1.2, 1.3, 1.4, 1.5, 1.628, 1.7, 1.8, 1.9, 2.0, 2.1]}
  train_task: {time_limit: 20.0}
  learning_rate: 0.0003
  buffer_size: 300000
  learning_starts: 0
  batch_size: 1024
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto_0.01
  policy_kwargs: {net_arch: [64, 64], n_critics: 5}
  eval_freq: 10000
  eval_options:
    - {distance: 0.5}
    - {distance: 1.0}
    - {distance: 1.8}
    - {distance: 2.2}
    - {distance: -1.5}
    - {distance: 2.5}
  demonstrations:
    controller: time_optimal
    episodes: 200
    noise: 0.3
    bc_steps: 5000
    std: 0.05
    critic_steps: 5000
    keep_cloning: true

CraneGym/Crane2D-v0:
  # The probes behind this entry: docs/experiments.md, "sac.yml: CraneGym/Crane2D-v0".
  n_timesteps: 100000
  policy: MlpPolicy
  n_envs: 10
  normalize: {norm_obs: true, norm_reward: false}
  param_pool: {rope_length: [1.2, 1.45, 1.628, 1.8, 2.0]}
  train_task: {time_limit: 20.0}
  learning_rate: 0.0003
  buffer_size: 300000
  learning_starts: 0
  batch_size: 1024
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto_0.01
  policy_kwargs: {net_arch: [64, 64], n_critics: 5}
  eval_freq: 10000
  eval_options:
    - {target: [1.8, 0.0]}
    - {target: [0.0, 1.5]}
    - {target: [1.2, 1.2]}
    - {target: [-1.0, 0.6]}
    - {target: [0.5, -2.0]}
  demonstrations:
    controller: lqr
    episodes: 200
    noise: 0.3
    bc_steps: 5000
    std: 0.05
    critic_steps: 5000
    keep_cloning: true

CraneGym/HoistCrane-v0:
  # As Crane2D: seeded with the gain-scheduled LQR's transfers, five critics.
  n_timesteps: 100000
  policy: MlpPolicy
  n_envs: 10
  normalize: {norm_obs: true, norm_reward: false}
  train_task: {time_limit: 20.0}
  learning_rate: 0.0003
  buffer_size: 300000
  learning_starts: 0
  batch_size: 1024
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto_0.01
  policy_kwargs: {net_arch: [64, 64], n_critics: 5}
  eval_freq: 10000
  eval_options:
    - {distance: 1.8, initial_length: 2.0, target_length: 1.2}
    - {distance: 2.2, initial_length: 1.5, target_length: 2.2}
    - {distance: 1.0, initial_length: 2.5, target_length: 1.5}
    - {distance: -1.5, initial_length: 1.8, target_length: 1.0}
  demonstrations:
    controller: lqr
    episodes: 200
    noise: 0.3
    bc_steps: 5000
    std: 0.05
    critic_steps: 5000
    keep_cloning: true
