# Training-seed replication at the default point (Table I): is a learned scheme's level at a
# given budget a property of the algorithm, or of one training run? The 95 % intervals of the
# learned schemes are across the five training runs' means.
name: seeds
description: Five training seeds of SAC and A2C at the default point, beside the baselines.
axes:
  sigma_req_m: [1]
schemes: [sac, a2c, sags, kf-rand, kf-follow]
seeds: [0, 1, 2, 3, 4]
profiles:
  # The budget at which one SAC run beat KF-RAND clearly (README, "Learning results"), now
  # over five training seeds. About an hour on 2 cores.
  long: {sac_episodes: 3000, a2c_episodes: 100000, eval_episodes: 100}
