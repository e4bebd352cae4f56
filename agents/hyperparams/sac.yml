# Soft Actor-Critic, keyed by env id. Data only: nothing here is evaluated.
# Trainer keys (n_timesteps, n_envs, vec_env, normalize, env_kwargs, param_pool, train_task,
# eval_freq, eval_options, action_noise, demonstrations) are described in agents/config.py;
# the rest go to SAC().
#
# Ten cranes stepped as one batch (vec_env: core), two gradient steps of 1024 samples per
# ten env steps, torch on one thread: 18-20 minutes each on 2 CPU cores, two runs at a time.
# Training episodes are cut at 20 s (train_task) so the replay buffer sees more starts; the
# rope length is drawn per episode from param_pool (the observation carries it). Every entry
# starts from a classical controller's demonstrations (agents/demonstrations.py).

CraneGym/Crane1D-v0:
  # Seeded with the time-optimal planner's transfers (agents/demonstrations.py), as Crane2D
  # below. Its best evaluation is the clone itself, at 0 online steps: SAC's online updates
  # made it slower (the seeding with the LQR instead gave a clone of -4.8 that online
  # training matched once, at 70k steps, and did not beat). From scratch (lr 3e-4, gamma
  # 0.995, 150k steps, two critics) SAC settled every task at 10.4 s on average.
  # Ten rope lengths, one per batched crane: with five (1.2 ... 2.0 m) the agent trained from
  # scratch failed at lengths between them.
  n_timesteps: 100000
  policy: MlpPolicy
  vec_env: core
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
  # Seeded with the per-axis LQR's transfers (agents/demonstrations.py): 200 of them with
  # noise of 0.3 in the executed actions, behaviour cloning, a critic warm-up, then SAC with
  # Q-filtered cloning. Five critics (the minimum of five is the target): with two, SAC's
  # online updates unlearned the clone within 10k steps on every crane we tried.
  n_timesteps: 100000
  policy: MlpPolicy
  vec_env: core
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
  vec_env: core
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
