# Residual PPO: a learned correction on a classical controller (agents/residual.py), keyed
# by env id. Data only: nothing here is evaluated. Trainer keys are described in
# agents/config.py (``residual`` names the controller and the correction's scale); the rest
# go to PPO(). The policy's mean starts near zero, so training starts from the controller.

CraneGym/Crane1D-v0:
  # On zv's shaped transfer, the same training tasks as the from-scratch agent; fewer
  # cranes than from scratch, as each crane's controller steps in Python.
  residual: {base: zv, scale: 0.5}
  n_timesteps: 6000000
  policy: MlpPolicy
  vec_env: core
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
  # On lqr_digital_redesign, the robust suite's best controller, which sees the sensor
  # through the Kalman filter and delay predictor (baselines.make); the agent sees the raw
  # delayed, noisy sensor and the controller's action. The robust suite's discount, training
  # episodes and settling curriculum, evaluated on eight draws of its own seeds. Less noise
  # than on Crane1D: with log_std_init -1.5 and no curriculum no training episode settled
  # (the noise kept the load off the 1 cm / 0.5 deg box; returns about -20 throughout) and
  # the evaluation fell from -1.6 at the start to -24.4 at 1.5M steps.
  residual: {base: lqr_digital_redesign, scale: 0.5}
  n_timesteps: 3000000
  policy: MlpPolicy
  vec_env: core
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
  # The Crane1DRobust residual recipe on lqr, the best controller of the 2D robust crane,
  # with the settling curriculum spread over the whole run (until 1.0: the tolerance factor
  # falls from 3 to 1.3 at 1.5M steps and to 1 at the end). With the curriculum ending at
  # half the run, seed 0's evaluation went -4.56 (lqr itself), -4.45 at 1M, -4.43 at 1.5M
  # and -27.0 at 2M, the training episodes settling less and less once the tolerance was
  # the task's own (96 % at 1M, 9 % at 2M); its best got -4.731 on the benchmark against
  # lqr's -4.755. With that schedule and log_std_init -3.5 (std 0.03) no seed collapsed,
  # but the three seeds got -4.755, -4.748 and -4.654: 0-2 % on lqr. With until 1.0 and
  # log_std_init -3.0 (std 0.05) the evaluation went -4.62, -4.49, -4.47 at 0.5, 1 and
  # 1.5M (stopped there).
  residual: {base: lqr, scale: 0.5}
  n_timesteps: 2000000
  policy: MlpPolicy
  vec_env: core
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
  # The Crane1DRobust residual recipe on lqr, the best controller of the hoisting robust
  # crane. As on the 2D crane with that schedule, the training episodes settle less once the
  # curriculum ends (seed 0: 98 % at 0.9M, 22 % at 1.9M) and the last evaluation collapses
  # (-34.2 at 2M); the best evaluation (1.5M on seed 0) is what ships. With the curriculum
  # over the whole run (the 2D crane's until 1.0) seed 0 got -4.495 on the benchmark
  # against -4.115 (best evaluation -4.39 at 2M, from -4.67).
  residual: {base: lqr, scale: 0.5}
  n_timesteps: 2000000
  policy: MlpPolicy
  vec_env: core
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
