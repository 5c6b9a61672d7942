# Training-seed replication at the two hardest points of the parameter sweeps: the strictest
# accuracy requirement (σ_req = 0.1 m) and the most users (K = 15), each with Table I's other
# values. Is SAC's lead there a property of the algorithm or of one training run? The 95 %
# intervals of the learned schemes are across the five training runs' means.
name: seeds_hard
description: Five training seeds of SAC, A2C and R-SAC at sigma_req = 0.1 m (K = 6) and at K = 15 (sigma_req = 1 m), beside the baselines.
paired:
  - sigma_req_m: [0.1, 1]
    k_users: [6, 15]
schemes: [sac, a2c, sags, kf-rand, kf-follow, kf-greedy, kf-lookahead, rsac, bound]
seeds: [0, 1, 2, 3, 4]
