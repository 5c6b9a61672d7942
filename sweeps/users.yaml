# Fig. "AoI vs number of users K".
name: users
description: Average AoI versus the number of users K; 4×4 UPA, σ_req = 1 m, Γ_th = 10 dB.
axes:
  k_users: [3, 6, 9, 12, 15]
schemes: [sac, a2c, sags, kf-rand, kf-follow, kf-greedy, kf-lookahead, kf-robust, kf-search, rsac, bound]
