# The K claim for the paper's own method: the users sweep with SAC exactly as Algorithm 1
# (configs/sac_paper.yaml, named by `hp_file:`: [256, 256], no n-step targets, no reward
# scaling, no validation or best-policy selection), beside the two baselines it must beat.
# Kept out of `make figures` for time (`make users-algorithm1`; at paper-bf16 about 45
# core-minutes per training on a 2-core Xeon with AMX).
name: users_algorithm1
description: Average AoI versus K for SAC as Algorithm 1 ([256, 256], configs/sac_paper.yaml); 4×4 UPA, σ_req = 1 m, Γ_th = 10 dB.
axes:
  k_users: [3, 6, 9, 12, 15]
schemes: [sac, kf-rand, kf-greedy]
sac:
  hp_file: ../configs/sac_paper.yaml
