algo: rsac
seed: 0
episodes: 1000
obs_dim: 79
act_dim: 9
params:
  k_users: 6
  n_slots: 60
  slot_s: 1.0
  uav_speed_max_mps: 20.0
  altitude_m: 50.0
  mx: 4
  my: 4
  carrier_hz: 2000000000.0
  p_max_dbm: 20.0
  g_elem_dbi: 3.0
  g_user_dbi: 0.0
  noise_dbm: -90.0
  gamma_th_db: 20.0
  rcs_m2: 1.0
  temperature_k: 290.0
  bandwidth_hz: 100000000.0
  noise_figure_db: 20.0
  n_pulses: 32
  sigma_req_m: 1.0
  q0_sq: 0.25
  target_speed_max_mps: 15.0
  area_m: 1600.0
  target_start_m:
  - 350.0
  - 350.0
  target_end_m:
  - 1150.0
  - 1150.0
  uav_start_std_m: 10.0
  users_m: null
  kf_init: locked
  kf_init_pos_std_m: 1.0
  kf_init_vel_std_mps: 1.0
  snr_eps: 1e-12
  rzf_alpha_floor: 1e-9
  logit_scale: 4.0
rsac:
  hidden:
  - 64
  embed: 32
  k_users_train: null
  gamma: 0.95
  lr_actor: 0.0003
  lr_critic: 0.001
  lr_temperature: 0.001
  tau: 0.01
  batch_size: 128
  buffer_size: 1000000
  update_every: 2
  gradient_steps: 1
  init_temperature: 0.05
  target_entropy: null
  init_log_std: -1.5
  actor_burn_in: 1000
  action_l2: 0.1
  validation:
    every_episodes: 10
    episodes: 20
    keep_best: true
  precision: bf16
version: 0.2.0
