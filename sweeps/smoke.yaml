# Every code path of a sweep in seconds: a 2-point axis, a paired group, every scheme, a trace.
name: smoke
description: Smoke test of the orchestrator (CI).
base:
  n_slots: 10
axes:
  gamma_th_db: [5, 10]
paired:
  - mx: [2, 3]
    my: [2, 3]
schemes: [sac, a2c, sags, kf-rand, kf-follow]
trace_seeds: [100]
sac:
  learning_starts: 20
  batch_size: 16
snapshot_slot: 5
