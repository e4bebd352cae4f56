# PPO with a recurrent policy (sb3-contrib's RecurrentPPO), keyed by env id. Data only:
# nothing here is evaluated. Trainer keys are described in agents/config.py.
# Notes on this file's probes: docs/experiments.md, "ppo_lstm.yml".

CraneGym/Crane1D-v0:
  # The Crane1D recipe (ppo.yml) with the recurrent policy.
  n_timesteps: 6000000
  policy: MlpLstmPolicy
  n_envs: 512
  normalize: {norm_obs: true, norm_reward: true}
  param_pool: {rope_length: [1.2, 1.3, 1.45, 1.628, 1.8, 1.95, 2.1, 2.3]}
  train_task: {time_limit: 20.0, distance_range: [0.5, 3.0]}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], lstm_hidden_size: 64, activation_fn: tanh, log_std_init: -1.0}
  eval_freq: 2000000
  eval_options:  # held out: no benchmark task (crane_lab.benchmark.task_set) among them
    - {distance: 0.6}
    - {distance: 1.2}
    - {distance: 1.6}
    - {distance: 2.0}
    - {distance: -1.3}
    - {distance: 2.4}

CraneGym/Crane2D-v0:
  # The Crane2D recipe (ppo.yml) with the recurrent policy.
  n_timesteps: 6000000
  policy: MlpLstmPolicy
  n_envs: 512
  normalize: {norm_obs: true, norm_reward: true}
  param_pool: {rope_length: [1.2, 1.3, 1.45, 1.628, 1.8, 1.95, 2.1, 2.3]}
  train_task: {time_limit: 20.0}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], lstm_hidden_size: 64, activation_fn: tanh, log_std_init: -1.0}
  eval_freq: 2000000
  eval_options:  # held out: no benchmark task (crane_lab.benchmark.task_set) among them
    - {target: [1.6, 0.0]}
    - {target: [0.0, 1.8]}
    - {target: [1.4, 1.0]}
    - {target: [-1.2, 0.8]}
    - {target: [0.6, -1.7]}

CraneGym/Crane1DRobust-v0:
  # The probes behind this entry: docs/experiments.md, "ppo_lstm.yml: CraneGym/Crane1DRobust-v0".
  n_timesteps: 6000000
  policy: MlpLstmPolicy
  n_envs: 512
  normalize: {norm_obs: true, norm_reward: true}
  train_task: {time_limit: 25.0}
  curriculum: {tolerance: 3.0, until: 0.5}
  n_steps: 128
  batch_size: 8192
  n_epochs: 10
  learning_rate: lin_3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], lstm_hidden_size: 64, activation_fn: tanh, log_std_init: -1.0}
  eval_freq: 2000000
  eval_options: [{}, {}, {}, {}, {}, {}, {}, {}]
