//! Periodic evaluation during training on validation episodes (Stable-Baselines3's
//! `EvalCallback`): the deterministic policy is scored on episodes whose seeds are disjoint
//! from the evaluation seeds 100…199 and from the training layouts, so that selecting the best
//! policy, or tuning anything on these scores, never looks at the reported test episodes.
//! Also the per-thread CPU clock that training curves record as core-seconds.

use serde::{Deserialize, Serialize};

use super::hyper_err;
use crate::error::Result;

/// Validation episode `i` uses seed `VALIDATION_SEED_BASE + i`: far from the evaluation seeds
/// (100…) and below the training seeds (2⁴⁰ + …).
pub const VALIDATION_SEED_BASE: u64 = 1 << 32;

/// The seeds of the first `episodes` validation episodes (for tuning a scheme on them).
pub fn validation_seeds(episodes: usize) -> Vec<u64> {
    (0..episodes as u64)
        .map(|i| VALIDATION_SEED_BASE + i)
        .collect()
}

/// Held-out validation episode `i` uses seed `HOLDOUT_SEED_BASE + i`: disjoint from the
/// evaluation seeds and from the validation episodes a run selects its kept policy on (at
/// most 100 000 of them), so that the kept policy and the final one are judged on episodes
/// neither was chosen on.
pub const HOLDOUT_SEED_BASE: u64 = VALIDATION_SEED_BASE + (1 << 20);

/// The seeds of the first `episodes` held-out validation episodes.
pub fn holdout_seeds(episodes: usize) -> Vec<u64> {
    (0..episodes as u64)
        .map(|i| HOLDOUT_SEED_BASE + i)
        .collect()
}

/// How often and how long to validate, and whether the run returns its best-validated policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Validation {
    /// Validate after every this many finished training episodes, and after the last one
    /// (0: never).
    pub every_episodes: usize,
    /// Validation episodes per evaluation (seeds `VALIDATION_SEED_BASE`, `+ 1`, …).
    pub episodes: usize,
    /// Return the policy with the highest validation return rather than the last one
    /// (needs `every_episodes` > 0).
    pub keep_best: bool,
}

impl Default for Validation {
    fn default() -> Self {
        Validation::OFF
    }
}

impl Validation {
    /// No validation: Algorithm 1 as written.
    pub const OFF: Validation = Validation {
        every_episodes: 0,
        episodes: 20,
        keep_best: false,
    };

    /// Whether the run validates at all.
    pub fn enabled(&self) -> bool {
        self.every_episodes > 0
    }

    /// True when nothing is validated (left out of a serialised config, so job ids of runs
    /// without validation do not change).
    pub fn is_off(&self) -> bool {
        *self == Validation::OFF
    }

    /// Whether to validate after `finished` episodes when the run ends at `last`.
    pub fn due(&self, finished: usize, is_last: bool) -> bool {
        self.enabled() && (finished.is_multiple_of(self.every_episodes) || is_last)
    }

    /// Checks the values; errors name `<algo>.validation.<field>`.
    pub fn validate(&self, algo: &str) -> Result<()> {
        if self.episodes == 0 || self.episodes > 100_000 {
            return Err(hyper_err(
                algo,
                "validation.episodes",
                self.episodes,
                "valid range 1..=100000",
            ));
        }
        if self.keep_best && !self.enabled() {
            return Err(hyper_err(
                algo,
                "validation.keep_best",
                true,
                "needs validation.every_episodes >= 1",
            ));
        }
        Ok(())
    }
}

/// CPU time consumed by the calling thread, in seconds (a run is single-threaded, so this is
/// the core-seconds it has spent, unaffected by other load on the machine).
pub fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_THREAD_CPUTIME_ID is supported on
    // every Linux and macOS version Rust targets. On failure the value stays zero.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return 0.0;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// A clock of core-seconds that continues from the `cpu_s` a resumed run had reached.
#[derive(Debug, Clone, Copy)]
pub struct CpuClock {
    origin: f64,
    /// Seconds to leave out (work done for an observer, not for training).
    excluded: f64,
}

impl CpuClock {
    /// A clock that reads `done_s` now.
    pub fn resumed_at(done_s: f64) -> Self {
        CpuClock {
            origin: thread_cpu_s() - done_s.max(0.0),
            excluded: 0.0,
        }
    }
    /// Core-seconds counted so far.
    pub fn elapsed_s(&self) -> f64 {
        thread_cpu_s() - self.origin - self.excluded
    }
    /// Runs `f` without counting its CPU time.
    pub fn exclude<T>(&mut self, f: impl FnOnce() -> T) -> T {
        let t0 = thread_cpu_s();
        let out = f();
        self.excluded += thread_cpu_s() - t0;
        out
    }
}
