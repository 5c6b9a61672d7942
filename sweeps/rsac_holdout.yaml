# R-SAC (on KF-GREEDY, as in every other sweep) judged on held-out episodes in the paper's model
# (issue "How far from optimal": the final policy beside the kept one, on 100 held-out
# validation episodes, and how many runs kept the untrained planner). The record's older R-SAC
# trainings predate final policies; these five new training seeds (5–9) at seeds_hard's two
# points keep both. Beside the planners and the bound.
name: rsac_holdout
description: R-SAC's returned and final policy on held-out episodes, training seeds 5-9 at sigma_req = 0.1 m (K = 6) and at K = 15 (sigma_req = 1 m), beside the planners and the bound.
paired:
  - sigma_req_m: [0.1, 1]
    k_users: [6, 15]
schemes: [kf-greedy, kf-lookahead, rsac, bound]
seeds: [5, 6, 7, 8, 9]
holdout_episodes: 100
