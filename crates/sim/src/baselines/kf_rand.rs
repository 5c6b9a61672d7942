//! Kalman-forecast random (KF-RAND, Section IV-A): a random waypoint in the disc of radius
//! v_max δt around the KF-predicted target plus Gaussian jitter; random user logits
//! ℓ_k ~ N(0, σ_logit²) with beams of negative logit off; softmax power over the rest and the
//! target, whose logit is drawn the same way (`kf_rand_sensing: drawn`) or fixed at the
//! threshold 0 (`threshold`). σ_logit and the jitter are parameters (`kf_rand_sigma_logit`,
//! `kf_rand_jitter_m`; docs/MODEL.md).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::{toward, Policy};
use crate::env::{Decision, IsacEnv};
use crate::params::KfRandSensing;

/// Stream of the episode seed reserved for KF-RAND's own draws.
const STREAM_POLICY: u64 = 16;

/// KF-RAND: its own random stream, seeded by the episode.
#[derive(Debug, Clone)]
pub struct KfRand {
    rng: ChaCha8Rng,
}

impl Default for KfRand {
    fn default() -> Self {
        KfRand {
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }
}

impl Policy for KfRand {
    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.rng.set_stream(STREAM_POLICY);
    }
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        let p = env.params();
        let radius = env.derived().uav_step_max_m;
        let centre = env.next_beam_position();
        let r = radius * self.rng.random::<f64>().sqrt();
        let phi = self.rng.random::<f64>() * std::f64::consts::TAU;
        let jx: f64 = self.rng.sample(StandardNormal);
        let jy: f64 = self.rng.sample(StandardNormal);
        let waypoint = [
            centre[0] + r * phi.cos() + p.kf_rand_jitter_m * jx,
            centre[1] + r * phi.sin() + p.kf_rand_jitter_m * jy,
        ];
        out.dp_m = toward(env.uav(), waypoint);
        for l in out.logits.iter_mut() {
            *l = p.kf_rand_sigma_logit * self.rng.sample::<f64, _>(StandardNormal);
        }
        // Drawn after the users' logits, so the threshold reading's draws are unchanged.
        out.logit_target = match p.kf_rand_sensing {
            KfRandSensing::Drawn => {
                p.kf_rand_sigma_logit * self.rng.sample::<f64, _>(StandardNormal)
            }
            KfRandSensing::Threshold => 0.0,
        };
        out.tau = 0.0;
    }
}
