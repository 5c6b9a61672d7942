# Figs. "AoI vs UPA size" and "training curves under different UPA configurations".
name: upa
description: Average AoI versus the UPA size Mx = My; σ_req = 1 m, Γ_th = 10 dB, K = 6.
paired:
  - mx: [2, 3, 4, 5, 6]
    my: [2, 3, 4, 5, 6]
schemes: [sac, a2c, sags, kf-rand, kf-follow, kf-greedy, kf-lookahead, kf-robust, kf-search, rsac, bound]
