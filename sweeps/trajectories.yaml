# Figs. "UAV trajectories under different σ_req" and "radar SNR and user SINR vs σ_req":
# the fixed layout of Section IV-B (users far from the target's upward path).
name: trajectories
description: SAC on the fixed layout for five σ_req; traces of one evaluation episode.
base:
  users_m: [[600, 100], [900, 100], [1200, 200], [1400, 400], [1500, 700], [1500, 1000]]
  target_start_m: [300, 900]
  target_end_m: [900, 1300]
axes:
  sigma_req_m: [0.1, 0.5, 1, 2, 4]
schemes: [sac, kf-follow, kf-greedy]
trace_seeds: [100]
