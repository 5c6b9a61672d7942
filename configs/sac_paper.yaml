# SAC exactly as Algorithm 1 (Section III-D) with Table I's values and Stable-Baselines3's
# where the paper gives none (docs/MODEL.md, "SAC details"): no n-step targets, no reward
# scaling, no validation or best-policy selection, [256, 256] networks.
#   uav-isac train --algo sac --hp-file configs/sac_paper.yaml ...
#   uav-isac bench learn --hp-file configs/sac_paper.yaml
# In a sweep file, `sac: {hp_file: ../configs/sac_paper.yaml}` selects it for every SAC job.
hidden: [256, 256]
gamma: 0.99
lr_actor: 0.0003
lr_critic: 0.0003
lr_temperature: 0.0003
tau: 0.01
batch_size: 256
buffer_size: 1000000
learning_starts: 1000
update_every: 1
gradient_steps: 1
init_temperature: 1.0
target_entropy: null
log_std_min: -20.0
log_std_max: 2.0
actor_uses_min_q: true
n_step: 1
reward_scale: 1.0
validation: {every_episodes: 0, episodes: 20, keep_best: false}
