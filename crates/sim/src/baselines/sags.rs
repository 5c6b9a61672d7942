//! Single-user AoI-greedy scheduling (SAGS, Section IV-A): serve the user with the largest AoI,
//! fly toward it at v_max, split the power equally between the sensing beam and that user.

use super::{toward, Policy};
use crate::env::{Decision, IsacEnv};

/// SAGS (stateless).
#[derive(Debug, Clone, Default)]
pub struct Sags;

/// Index of the largest AoI, first index on ties.
pub fn oldest_user(aoi: &[u32]) -> usize {
    let mut best = 0;
    for (k, &a) in aoi.iter().enumerate() {
        if a > aoi[best] {
            best = k;
        }
    }
    best
}

impl Policy for Sags {
    fn reset(&mut self, _seed: u64) {}
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        let k = oldest_user(env.aoi());
        out.dp_m = toward(env.uav(), env.users()[k]);
        // τ = +∞ empties U, so the arg-max fallback of Section III-C schedules exactly user k;
        // equal logits for it and the target give ρ_T = ρ_k = 1/2.
        out.logits.iter_mut().for_each(|l| *l = 0.0);
        out.logits[k] = 1.0;
        out.logit_target = 1.0;
        out.tau = f64::INFINITY;
    }
}
