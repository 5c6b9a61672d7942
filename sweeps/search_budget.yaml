# KF-SEARCH's budget ladder on the evaluation episodes at the users sweep's K = 6, 12 and 15 and
# at one Rician point (K = 6, κ = 3 dB). Its default budget (2) was chosen on validation
# episodes at K = 7 and 14 (docs/MODEL.md, "KF-SEARCH"); this shows whether more budget still
# lowers the AoI where the figures are (docs/REPRODUCTION.md, "How far from optimal").
# Evaluation only; budget 2 is the parameter sweeps' KF-SEARCH (the same jobs).
name: search_budget
description: KF-SEARCH at budgets 1, 2 and 3 at K = 6, 12 and 15 and at K = 6 under Rician fading (κ = 3 dB); 4×4 UPA, σ_req = 1 m, Γ_th = 10 dB.
paired:
  - k_users: [6, 12, 15, 6]
    rician_k_db: [null, null, null, 3]
axes:
  kf-search.budget: [1, 2, 3]
schemes: [kf-search]
