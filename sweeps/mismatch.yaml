# Where learning matters: the paper's model (the first point of the group) and each kind of model
# uncertainty from mild to severe, one at a time, at K = 6 and K = 12 (docs/MODEL.md, "Model
# uncertainty"). rician_k_db null is the paper's line of sight; rcs_swerling has two cases.
name: mismatch
description: Average AoI under model uncertainty (target acceleration, Rician channels, Swerling I RCS); 4×4 UPA, σ_req = 1 m, Γ_th = 10 dB.
axes:
  k_users: [6, 12]
paired:
  - target_accel_std_mps2: [0, 0.5, 1, 2, 4, 0, 0, 0, 0]
    rician_k_db: [null, null, null, null, null, 10, 3, 0, null]
    rcs_swerling: [0, 0, 0, 0, 0, 0, 0, 0, 1]
schemes: [sac, a2c, kf-rand, kf-greedy, kf-lookahead, rsac, bound]
