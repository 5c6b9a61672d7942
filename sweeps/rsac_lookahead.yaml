# R-SAC correcting KF-LOOKAHEAD instead of KF-GREEDY (issue "How far from optimal"): the residual
# on the stronger planner, at seeds_hard's two points (σ_req = 0.1 m with K = 6, and K = 15),
# five training seeds, measured as seeds_hard measures R-SAC on KF-GREEDY. Its `rsac` rows are
# R-SAC on KF-LOOKAHEAD; the paired tables compare them with both planners on the same
# evaluation episodes. Each training's returned and final policy are also judged on 100
# held-out validation episodes.
name: rsac_lookahead
description: R-SAC correcting KF-LOOKAHEAD, five training seeds at sigma_req = 0.1 m (K = 6) and at K = 15 (sigma_req = 1 m), beside the planners and the bound.
paired:
  - sigma_req_m: [0.1, 1]
    k_users: [6, 15]
schemes: [kf-greedy, kf-lookahead, rsac, bound]
seeds: [0, 1, 2, 3, 4]
holdout_episodes: 100
rsac:
  planner: kf-lookahead
