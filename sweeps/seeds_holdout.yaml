# SAC and A2C judged on held-out episodes in the paper's model (issue "How far from optimal":
# every learned scheme's final policy beside the one keep-best returns, on 100 held-out
# validation episodes). The seeds sweep's trainings predate final policies; five new training
# seeds (5–9) at the same default point keep both. rsac_holdout does the same for R-SAC at
# seeds_hard's points. Beside the planners and the bound on the same episodes.
name: seeds_holdout
description: SAC's and A2C's returned and final policy on held-out episodes, training seeds 5-9 at the default point, beside the planners and the bound.
axes:
  sigma_req_m: [1]
schemes: [sac, a2c, kf-greedy, kf-lookahead, bound]
seeds: [5, 6, 7, 8, 9]
holdout_episodes: 100
