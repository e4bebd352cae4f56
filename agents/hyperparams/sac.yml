# Soft Actor-Critic, keyed by env id. Data only: nothing here is evaluated.
# Trainer keys (n_timesteps, n_envs, normalize, env_kwargs, param_pool, eval_freq,
# eval_options, action_noise) are described in agents/config.py; the rest go to SAC().

CraneGym/Crane1D-v0:
  n_timesteps: 150000
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: false}
  param_pool: {rope_length: [1.2, 1.45, 1.628, 1.8, 2.0]}
  train_task: {time_limit: 20.0}
  learning_rate: 0.00073
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  train_freq: 2
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: {net_arch: [64, 64]}
  eval_freq: 10000
  eval_options:
    - {distance: 0.5}
    - {distance: 1.0}
    - {distance: 1.8}
    - {distance: 2.2}
    - {distance: -1.5}
    - {distance: 2.5}

CraneGym/Crane2D-v0:
  train_task: {time_limit: 20.0}
  n_timesteps: 150000
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.00073
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  train_freq: 2
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: {net_arch: [64, 64]}
  eval_freq: 10000
  eval_options:
    - {target: [1.8, 0.0]}
    - {target: [0.0, 1.5]}
    - {target: [1.2, 1.2]}
    - {target: [-1.0, 0.6]}
    - {target: [0.5, -2.0]}
