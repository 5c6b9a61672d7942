# Training-seed replication at the default point (Table I): is a learned scheme's level at a
# given budget a property of the algorithm, or of one training run? The 95 % intervals of the
# learned schemes are across the five training runs' means.
name: seeds
description: Five training seeds of SAC, A2C and R-SAC at the default point, beside the baselines.
axes:
  sigma_req_m: [1]
schemes: [sac, a2c, sags, kf-rand, kf-follow, kf-greedy, kf-lookahead, rsac, bound]
seeds: [0, 1, 2, 3, 4]
profiles:
  # The budget at which one SAC run of Algorithm 1 beat KF-RAND clearly (README, "Learning
  # results"), over five training seeds; results/long holds it for commit 806cb97's defaults
  # (Algorithm 1, [256, 256]: about an hour on 2 cores). With the current defaults this is
  # less than the quick profile's 5,000 episodes.
  long: {sac_episodes: 3000, a2c_episodes: 100000, eval_episodes: 100}
