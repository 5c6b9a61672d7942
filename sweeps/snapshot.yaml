# Fig. "topology snapshots and EIRP footprints at slot 40" for 3×3 and 6×6 UPAs, one fixed seed.
name: snapshot
description: SAC with 3×3 and 6×6 UPAs; the trace of evaluation episode 100 (slot 40 is plotted).
paired:
  - mx: [3, 6]
    my: [3, 6]
schemes: [sac]
trace_seeds: [100]
