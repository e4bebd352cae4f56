# Proximal Policy Optimization, keyed by env id. Data only: nothing here is evaluated.
# Trainer keys are described in agents/config.py; the rest go to PPO().

CraneGym/Crane1D-v0:
  # From scratch on the batched core: 512 cranes, rollouts of 65,536 steps, a linearly
  # decaying learning rate; ropes over the benchmark's lengths, distances past its range;
  # gamma 0.99 (with 0.995 the three seeds got -4.18, -4.05 and -5.77 on the benchmark,
  # with 0.99 -3.30, -4.88 and -3.63). State-dependent exploration (gSDE: the noise is a
  # random matrix, drawn anew every 8 steps, times the policy's last features): with white
  # noise (log_std_init -1.0) the seeds' worst tasks took 1.31x, 1.85x and 1.80x the
  # time-optimal bound, with gSDE -2.78, -3.13 and -3.63 and 1.25x, 1.29x and 1.67x, in
  # 16M steps from a learning rate of 3e-4. The robust cranes' schedule (a
  # learning rate from 1e-4, the settling curriculum 3x to half the run, 32M steps):
  # -2.64, -2.68 and -6.08, worst tasks 1.20x, 1.18x and (seed 2, whose best evaluation
  # was at 8M) one task not settled; 19.2-20.2 min a seed, two side by side. With the
  # position error and the trolley speed seen magnified near zero (obs_zoom: tanh of each
  # over 0.2 m and 0.2 m/s; agents/zoom.py): -2.41, -2.39 and -2.57, every task settled,
  # worst tasks 1.25x, 1.09x and 1.19x, and 41, 52 and 32 of the 108 cells of
  # `crane-gym sweep` within 1.10x. With the rope angle and its rate magnified too (over
  # 0.015 rad and 0.04 rad/s: the last residual swing, 0.5 deg being the tolerance, was
  # what held the short moves on long ropes): -2.24, -2.42 and -2.33, every benchmark task
  # within 1.09x on every seed, 70, 72 and 54 sweep cells; with 48M steps (the curriculum
  # to 24M) -2.24, -2.32 and -2.46, 86, 69 and 56 sweep cells. The 32M config with the
  # policy mirror-symmetric (mirror: odd under the rail's reflection, its value even, so
  # every sample trains both directions; agents/mirror.py): -2.18, -2.23 and -2.24, every
  # benchmark task within 1.06x on every seed, 100, 101 and 103 sweep cells; 21.3-23.1 min
  # a seed, two side by side (the network runs twice per input). With the 16 rope lengths
  # 1.0-2.5 m besides: -2.20 and -2.34, 101 and 96 cells. With the curriculum ending on
  # half the task's tolerances instead (final: 0.5; agents/curriculum.py: the cranes learn
  # to arrive with the swing gone, not at the edge of the 0.5 deg, which on a neighbouring
  # rope left a residual to be worked off): -2.17 and -2.20, 105 and 106 cells. This
  # entry: both, the 16 lengths and the final 0.5: -2.19, -2.20 and -2.19, every benchmark
  # task within 1.05x on every seed, 108, 106 and 108 sweep cells; 19.3-21.6 min a seed,
  # two side by side. With final 0.33 (seed 1): -2.21, 108 cells, 25.1 min. With gSDE from
  # log_std_init -2.5 (seeds 0 and 2): -2.18 and -2.18, 108 and 108 cells (seed 1 fell back after 18M).
  # With 32 rope lengths every 0.05 m (seeds 0 and 1): 108 and 108 cells, 27-28 min; with
  # the training distances drawn log-uniform besides (task distance_sampling, seed 0), or
  # the position error also seen in swing periods at the speed limit (obs_zoom entry
  # [0, 0.6, 4], seeds 0 and 1): 108 cells each, the band of misses just past one period's
  # travel (the README's dense grid) unchanged. With a quarter of the training distances
  # drawn on that band (period_focus, agents/focus.py; 3 seeds): 1258 of the dense grid's
  # 1271 cells for seed 0 (the shipped seeds 1243-1246), but seeds 1 and 2 fell back after
  # 22-24M (1181 and 1167 cells); with a tenth (seeds 1, 2) 1199 and 1250.
  # The quarter from 24M on only (start: 0.75, seed 2): 1249. With a 128-128 network
  # (seeds 0, 1): 1260 and 1253 cells, but 53 and 64 min a run, past the budget.
  n_timesteps: 32000000
  policy: MlpPolicy
  vec_env: core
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
  # From scratch on the batched core: the Crane1D recipe on both axes (512 cranes, eight
  # rope lengths over the benchmark's, the env's own targets, 20 s training episodes),
  # gamma 0.99 (with 0.995 one seed got -7.07 on the benchmark; with 0.99 the three seeds
  # -4.56, -4.76 and -4.09). With the robust cranes' gSDE (use_sde, sde_sample_freq 8,
  # log_std_init -3.0) the three seeds got -6.18, -31.16 (nothing learned: every
  # evaluation -34.6 from 4M) and -3.07: the best seed better, the other two worse. With
  # gSDE from log_std_init -2.0 and 16M steps -4.70, -3.80 and -3.43, every task settled.
  # The robust cranes' schedule (this entry: a learning rate from 1e-4, the settling
  # curriculum 3x to half the run, 32M steps): -3.67, -3.98 and -2.78, every task settled,
  # the best seed above zv's -2.859; 23.6-24.2 min a seed, two side by side. With the
  # trolley's errors and the two swing angles seen magnified near zero too (obs_zoom: tanh
  # of the position errors and velocities over 0.2 m and 0.2 m/s, of the angles over
  # 0.015 rad and of their rates over 0.04 rad/s; agents/zoom.py): -2.92, -2.91 and -2.64,
  # every task settled; 11.3-13.0 min a seed, two side by side. This entry gives that 48M
  # steps (the curriculum to 24M): -2.21, -2.82 and -2.60, every task settled, every seed
  # above zv; 16.8-17.4 min a seed, two side by side.
  n_timesteps: 48000000
  policy: MlpPolicy
  vec_env: core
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
  # From scratch on the batched core: the HoistCraneRobust recipe (gamma 0.99, gSDE) on
  # the nominal crane, 512 cranes over the env's own distances and rope lengths, 20 s
  # training episodes. With white noise (log_std_init -1.0, no gSDE) the three seeds got
  # -7.24, -5.53 and -5.29 on the benchmark; with gSDE -3.98, -6.03 and -3.80 (zv -2.33),
  # in 12M steps from a learning rate of 3e-4. The robust cranes' schedule (a learning
  # rate from 1e-4, the settling curriculum 3x to half the run, 24M steps): -3.20, -2.99
  # and -3.24, every task settled; 16.2-17.0 min a seed, two side by side. This entry adds
  # to that schedule the position error, the trolley speed, the hoist speed and the
  # rope-length error seen magnified near zero (obs_zoom: tanh of each over 0.2 m,
  # 0.2 m/s, 0.1 m/s and 0.1 m; agents/zoom.py), and the hoist no longer creeps into its
  # target length: -2.77, -2.47 and -2.58 in 24M steps, every task settled (zv -2.33);
  # 14.7-16.6 min a seed. With 32M steps (the curriculum to 16M): -2.54, -2.35 and -2.33.
  # This entry gives it 48M steps (the curriculum to 24M): -2.52, -2.25 and -2.17, every
  # task settled; 17.2-18.3 min a seed, two side by side. The rope angle zoomed too
  # (as on Crane1D) did worse on two seeds; the policy mirror-symmetric (mirror, as on
  # Crane1D, the hoist not reflected) at 32M steps got -2.32, -2.39 and -2.39.
  n_timesteps: 48000000
  policy: MlpPolicy
  vec_env: core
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
  # From scratch on the batched core under the robust conditions (the env's own draws of
  # load, rope length, wind, pushes, sensor and drive): the Crane1D recipe with a curriculum
  # on the settling tolerance (3x the task's at first, the task's own from half the run),
  # the robust suite's discount (gamma 0.99), a learning rate from 1e-4; 25 s training
  # episodes, evaluated on eight draws of its own seeds. With gamma 0.995 and 16M steps:
  # best -12.2 at 4M, benchmark -11.52; with the rate from 3e-4 the three seeds peaked at
  # 4M and slowed after it, benchmark -10.06, -10.89 and -12.79. The HoistCraneRobust
  # exploration (gSDE, log_std_init -3.0): with white noise of std 0.37 no training episode
  # settled in 12M steps and the seeds got -8.87, -10.91 and -12.68 (two settling 11 of 12
  # draws); with gSDE 30-80 % of them settle from 2.5M and the seeds get -6.30, -6.16 and
  # -6.77, every draw settled, in 12M steps. Twice the budget (24M, the curriculum to 12M):
  # -2.18, -2.95 and -4.42, every draw settled. 32M (the curriculum to 16M): -0.92, -1.30
  # and -2.43, two above lqr_digital_redesign's -1.823. 36M (this entry, the curriculum to
  # 18M): -0.74, -0.86 and -1.63, every draw settled, each above lqr_digital_redesign;
  # 23.1-24.6 min a seed, two side by side.
  n_timesteps: 36000000
  policy: MlpPolicy
  vec_env: core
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
  # From scratch on the batched core under the robust conditions: the Crane1D recipe on the
  # env's own draws with a shorter discount (gamma 0.99), 25 s training episodes, evaluated
  # on eight draws of its own seeds. With gamma 0.995 no episode settled in 14M steps, the
  # hoist cycling about its target length (with curriculum: {tolerance: 5.0, until: 0.6}
  # nothing settled in 6M steps either): the shorter discount prices each step's distance
  # left twice as high, the one term that tells holding the target from passing through it.
  # A learning rate from 1e-4 (the Crane1DRobust one): with 3e-4 the three seeds peaked at
  # 4-10M and fell after, benchmark -9.92, -11.23 and -10.10. State-dependent exploration
  # (gSDE: the noise is a random matrix, drawn anew every 8 steps, times the policy's last
  # features, so it varies smoothly with the state): with white noise of std 0.37 no
  # training episode settled in 12M steps and the three seeds got -9.44, -7.47 and -9.32;
  # with gSDE 20-70 % of them settle from 4M and the seeds get -4.95, -5.01 and -4.67
  # (lqr -5.60).
  n_timesteps: 12000000
  policy: MlpPolicy
  vec_env: core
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
  # From scratch on the batched core under the robust conditions: the Crane1DRobust recipe
  # with the HoistCraneRobust discount (gamma 0.99). With gamma 0.995 every evaluation
  # episode ran off the rail (the travel limit) in the runs' first 4-9M steps, with white
  # noise of std 0.37 or 0.22 (the force drives have no speed limit); with 0.99 the girder
  # still overshot in a slow cycle at 6M steps and settled 6-7 of 8 evaluation draws from
  # 10M. A learning rate from 1e-4 (the Crane1DRobust one): with 3e-4 the three seeds'
  # benchmark was -18.04, -10.01 and -11.17. The HoistCraneRobust exploration (gSDE,
  # log_std_init -3.0): with white noise of std 0.22 no training episode settled in 12M
  # steps and the seeds got -10.24, -8.56 and -8.46; with gSDE 15-60 % of them settle from
  # 4M and the seeds get -10.01, -7.83 and -7.56 in 12M steps. Twice the budget (24M, the
  # curriculum to 12M): the seeds get -7.86, -6.08 and -6.25, every draw settled. A third
  # more (32M, the curriculum to 16M): -4.31, -4.03 and -3.40, every draw settled, each
  # above lqr's -4.755; 26.8-28.2 min a seed, two side by side.
  n_timesteps: 32000000
  policy: MlpPolicy
  vec_env: core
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
