# The paper's baseline claims under readings of KF-RAND (docs/REPRODUCTION.md, "Readings of the
# baselines"): the sensing logit drawn like the users' (the default) or fixed at the threshold,
# and σ_logit = 1 or 2, at every grid point of the σ_req, K and UPA sweeps. Evaluation only.
name: kf_rand_readings
description: KF-RAND under its readings (kf_rand_sensing, kf_rand_sigma_logit) at the points of the sigma_req, users and upa sweeps.
axes:
  kf_rand_sensing: [drawn, threshold]
  kf_rand_sigma_logit: [1, 2]
paired:
  - sigma_req_m: [0.1, 0.5, 1, 2, 4, 1, 1, 1, 1, 1, 1, 1, 1]
    k_users:     [6,   6,   6, 6, 6, 3, 9, 12, 15, 6, 6, 6, 6]
    mx:          [4,   4,   4, 4, 4, 4, 4, 4,  4,  2, 3, 5, 6]
    my:          [4,   4,   4, 4, 4, 4, 4, 4,  4,  2, 3, 5, 6]
schemes: [kf-rand]
