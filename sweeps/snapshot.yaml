# Fig. "topology snapshots and EIRP footprints at slot 40" for 3×3 and 6×6 UPAs, one fixed seed.
name: snapshot
description: SAC with 3×3 and 6×6 UPAs; trace and slot-40 snapshot (topology, EIRP) of evaluation episode 100.
paired:
  - mx: [3, 6]
    my: [3, 6]
schemes: [sac]
trace_seeds: [100]
snapshot_slot: 39   # the paper's slot n = 40 (0-based here)
