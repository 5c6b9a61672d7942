# The K claim for the paper's own method: the users sweep with SAC exactly as Algorithm 1
# (configs/sac_paper.yaml: [256, 256], no n-step targets, no reward scaling, no validation or
# best-policy selection), beside the two baselines it must beat. Kept out of `make figures`
# for time (`make users-algorithm1`; at paper-bf16 about 50 core-minutes per training).
name: users_algorithm1
description: Average AoI versus K for SAC as Algorithm 1 ([256, 256], configs/sac_paper.yaml); 4×4 UPA, σ_req = 1 m, Γ_th = 10 dB.
axes:
  k_users: [3, 6, 9, 12, 15]
schemes: [sac, kf-rand, kf-greedy]
sac:
  hidden: [256, 256]
  gamma: 0.99
  lr_actor: 0.0003
  lr_critic: 0.0003
  lr_temperature: 0.0003
  tau: 0.01
  batch_size: 256
  buffer_size: 1000000
  learning_starts: 1000
  update_every: 1
  gradient_steps: 1
  init_temperature: 1.0
  target_entropy: null
  log_std_min: -20.0
  log_std_max: 2.0
  actor_uses_min_q: true
  n_step: 1
  reward_scale: 1.0
  validation: {every_episodes: 0, episodes: 20, keep_best: false}
