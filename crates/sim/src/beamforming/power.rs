//! Scheduling and power shares (Section III-C.1).

/// Scheduling set, Eq. (U): U = {k : ℓ_k ≥ τ}; when empty, U = {argmax_k ℓ_k} (first index on
/// ties). Writes the membership of each user into `scheduled`; returns |U|.
pub fn schedule(logits: &[f64], tau: f64, scheduled: &mut [bool]) -> usize {
    let mut count = 0;
    for (s, &l) in scheduled.iter_mut().zip(logits) {
        *s = l >= tau;
        count += *s as usize;
    }
    if count == 0 {
        let mut best = 0;
        for (k, &l) in logits.iter().enumerate() {
            if l > logits[best] {
                best = k;
            }
        }
        scheduled[best] = true;
        count = 1;
    }
    count
}

/// Power shares, Eq. (rho_softmax): softmax of the logits over {T} ∪ U, zero elsewhere.
/// Computed with the maximum subtracted so large logits do not overflow. Returns ρ_T and
/// writes ρ_k into `rho_users`; ρ_T + Σ_k ρ_k = 1.
pub fn power_shares(
    logit_target: f64,
    logits: &[f64],
    scheduled: &[bool],
    rho_users: &mut [f64],
) -> f64 {
    let max = logits
        .iter()
        .zip(scheduled)
        .filter(|(_, &s)| s)
        .fold(logit_target, |m, (&l, _)| m.max(l));
    let e_target = (logit_target - max).exp();
    let mut total = e_target;
    for ((r, &l), &s) in rho_users.iter_mut().zip(logits).zip(scheduled) {
        *r = if s { (l - max).exp() } else { 0.0 };
        total += *r;
    }
    rho_users.iter_mut().for_each(|r| *r /= total);
    e_target / total
}
