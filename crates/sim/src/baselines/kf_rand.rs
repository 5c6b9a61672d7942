//! Kalman-forecast random (KF-RAND, Section IV-A): a random waypoint in the disc of radius
//! v_max δt around the KF-predicted target plus Gaussian jitter; random user logits
//! ℓ_k ~ N(0, σ_logit²) with beams of negative logit off; softmax power over the rest and the
//! target, whose logit is drawn the same way (`kf_rand_sensing: drawn`) or fixed at the
//! threshold 0 (`threshold`). σ_logit and the jitter are its settings ([`KfRandConfig`];
//! docs/MODEL.md).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::{toward, Policy};
use crate::env::{Decision, IsacEnv};
use crate::error::{Error, Result};

/// KF-RAND's sensing-beam logit ℓ_T (docs/MODEL.md, "KF-RAND"): the paper says the power
/// split is random and leaves the sensing beam's part open.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KfRandSensing {
    /// ℓ_T ~ N(0, σ_logit²), drawn like the users' logits: the sensing share is as random as
    /// theirs. The default.
    Drawn,
    /// ℓ_T = 0, at the scheduling threshold: a steadier sensing share (the earlier reading;
    /// CHANGELOG.md).
    Threshold,
}

/// KF-RAND's settings (its scheme's configuration; the keys keep the names they had as
/// system parameters, so sweep files and `--set` read as before).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KfRandConfig {
    /// Standard deviation σ_logit of the random user logits (>= 0).
    pub kf_rand_sigma_logit: f64,
    /// Per-axis standard deviation of the Gaussian jitter added to the waypoint, m (>= 0).
    pub kf_rand_jitter_m: f64,
    /// How the sensing beam's logit is set, `drawn` (default) or `threshold`.
    pub kf_rand_sensing: KfRandSensing,
}

impl Default for KfRandConfig {
    fn default() -> Self {
        KfRandConfig {
            kf_rand_sigma_logit: 1.0,
            kf_rand_jitter_m: 5.0,
            kf_rand_sensing: KfRandSensing::Drawn,
        }
    }
}

impl KfRandConfig {
    /// Name, unit and meaning of every setting.
    pub const DOCS: &'static [(&'static str, &'static str, &'static str)] = &[
        (
            "kf_rand_sigma_logit",
            "-",
            "KF-RAND σ_logit of the random logits (>= 0)",
        ),
        (
            "kf_rand_jitter_m",
            "m",
            "KF-RAND per-axis σ of the waypoint jitter (>= 0)",
        ),
        (
            "kf_rand_sensing",
            "-",
            "KF-RAND sensing logit: drawn (like the users') or threshold (fixed at τ = 0)",
        ),
    ];

    /// Checks every value; an error names the key and the valid range.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("kf_rand_sigma_logit", self.kf_rand_sigma_logit),
            ("kf_rand_jitter_m", self.kf_rand_jitter_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::param(name, v, "must be finite and >= 0"));
            }
        }
        Ok(())
    }
}

/// Stream of the episode seed reserved for KF-RAND's own draws.
const STREAM_POLICY: u64 = 16;

/// KF-RAND: its settings and its own random stream, seeded by the episode.
#[derive(Debug, Clone)]
pub struct KfRand {
    config: KfRandConfig,
    rng: ChaCha8Rng,
}

impl Default for KfRand {
    fn default() -> Self {
        KfRand::new(KfRandConfig::default())
    }
}

impl KfRand {
    /// KF-RAND with `config`.
    pub fn new(config: KfRandConfig) -> Self {
        KfRand {
            config,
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
        let p = &self.config;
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
