//! KF-FOLLOW (ours, not in the paper): fly toward the KF-predicted target, schedule every user
//! with RZF, equal power over the target and the users. A strong policy with no learning and
//! no randomness, to show how much learning buys.

use super::{toward, Policy};
use crate::env::{Decision, IsacEnv};

/// KF-FOLLOW (stateless).
#[derive(Debug, Clone, Default)]
pub struct KfFollow;

impl Policy for KfFollow {
    fn reset(&mut self, _seed: u64) {}
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        out.dp_m = toward(env.uav(), env.next_beam_position());
        out.logits.iter_mut().for_each(|l| *l = 0.0);
        out.logit_target = 0.0;
        out.tau = f64::NEG_INFINITY;
    }
}
