# Fig. "AoI vs Γ_th" and "training curves under different Γ_th" (Section IV-B).
name: gamma_th
description: Average AoI versus the SINR threshold Γ_th; 4×4 UPA, σ_req = 1 m, K = 6.
axes:
  gamma_th_db: [0, 5, 10, 15, 20]
schemes: [sac, a2c, sags, kf-rand, kf-follow, kf-greedy, kf-lookahead, kf-robust, kf-search, rsac, bound]
