//! Policies that need no training: the paper's SAGS and KF-RAND (Section IV-A) and our
//! KF-FOLLOW, KF-GREEDY, KF-LOOKAHEAD, KF-ROBUST and KF-SEARCH. Each maps the environment's state to a [`Decision`] for the next
//! slot; their names and labels are registered in `uav_isac_lab::schemes`, their figure styles
//! in `uav_isac_lab::figures::style`.

pub mod action_box;
pub mod kf_follow;
pub mod kf_greedy;
pub mod kf_lookahead;
pub mod kf_rand;
pub mod kf_robust;
pub mod kf_search;
pub mod sags;

use crate::env::{Decision, IsacEnv};

/// Stream of the episode seed reserved for a planner's own draws (KF-ROBUST's Monte Carlo,
/// KF-SEARCH's tie orders; KF-RAND has 16): each planner has its own generator, so sharing
/// the stream couples nothing.
pub(crate) const STREAM_PLANNER: u64 = 17;

/// A policy acting on the ISAC environment through physical-unit decisions.
pub trait Policy: Send {
    /// Called at the start of episode `seed` (seeds the policy's own randomness).
    fn reset(&mut self, seed: u64);
    /// The decision for the environment's next slot.
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision);
}

/// Displacement from `from` toward `to`; the environment clips it to v_max δt.
pub(crate) fn toward(from: [f64; 2], to: [f64; 2]) -> [f64; 2] {
    [to[0] - from[0], to[1] - from[1]]
}

/// What the planners' tests share.
#[cfg(test)]
pub(crate) mod test_support {
    use super::Policy;
    use crate::env::IsacEnv;
    use crate::episode::{run_episode, EpisodeStats};

    /// Runs episode `seed` of `policy`, asserting that every user it serves with a share above
    /// 10⁻⁶ reaches Γ_th in the slot and that it serves someone; returns the episode.
    pub fn served_users_meet_the_threshold(
        env: &mut IsacEnv,
        policy: &mut dyn Policy,
        seed: u64,
    ) -> EpisodeStats {
        let gamma_th = env.derived().gamma_th;
        let mut served = 0;
        let stats = run_episode(env, policy, seed, |e| {
            let info = e.info();
            for k in 0..info.scheduled.len() {
                if info.scheduled[k] && info.rho_users[k] > 1e-6 {
                    served += 1;
                    assert!(info.sinr[k] >= gamma_th, "slot {} user {k}", info.slot);
                }
            }
        })
        .unwrap();
        assert!(served > 0);
        stats
    }
}
