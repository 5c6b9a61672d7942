# Fig. "AoI vs σ_req" (Section IV-B).
name: sigma_req
description: Average AoI versus the position accuracy threshold σ_req; 4×4 UPA, Γ_th = 10 dB, K = 6.
axes:
  sigma_req_m: [0.1, 0.5, 1, 2, 4]
schemes: [sac, a2c, sags, kf-rand, kf-follow, kf-greedy, kf-lookahead, kf-robust, kf-search, rsac, bound]
