//! Learning agents (Section III-D, Algorithm 1; A2C of Section IV-A), generic over [`Env`].
//!
//! Each algorithm is separate from its run loop: `agent.update(batch) -> Result<Metrics>` does
//! one update; [`driver`] owns the run loop (budgets, curve, validation, checkpoints, NaN
//! context) and each algorithm brings its collection in its own module (`sac::learner`,
//! `a2c::learner`); [`registry`] lists the algorithms.
//!
//! [`Env`]: uav_isac_sim::env::Env

pub mod a2c;
pub mod algo;
pub mod checkpoint;
pub mod curve;
pub mod driver;
pub mod policy;
pub mod registry;
pub mod replay;
pub mod rsac;
pub mod run;
pub mod run_config;
pub mod sac;
pub mod squashed_gaussian;
pub mod train;
pub mod validation;

use crate::error::{Error, Result};

/// An `Error::InvalidParam` naming the algorithm and the hyperparameter.
pub(crate) fn hyper_err(
    algo: &str,
    name: &str,
    value: impl std::fmt::Display,
    reason: &str,
) -> Error {
    Error::param(&format!("{algo}.{name}"), value, reason)
}

/// Fails, naming `<algo>.precision` and what the CPU lacks, when this machine cannot train at
/// `precision`.
pub(crate) fn check_precision(algo: &str, precision: crate::nn::Precision) -> Result<()> {
    precision.check().map_err(|missing| {
        hyper_err(
            algo,
            "precision",
            precision,
            &format!("this machine cannot train at it: {missing}"),
        )
    })
}

/// Fails with the step and the quantity when `x` is not finite.
pub(crate) fn check_finite(x: f64, quantity: &str, update: u64) -> Result<()> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(Error::non_finite(quantity, format!("update {update}")))
    }
}

/// Fails when any element of a buffer is not finite (parameters after a step).
pub(crate) fn check_all_finite(xs: &[f32], quantity: &str, update: u64) -> Result<()> {
    // A sum is NaN/inf if any element is; it costs one pass, far less than the update.
    check_finite(xs.iter().map(|&x| x as f64).sum::<f64>(), quantity, update)
}

/// Sum of squares of a gradient buffer (its norm², also a finiteness check).
pub(crate) fn norm_sq(xs: &[f32]) -> f64 {
    xs.iter().map(|&x| (x as f64) * (x as f64)).sum()
}

pub use algo::{Algo, AlgoConfig, Algorithm, Hyperparams, TrainedAgent};
pub use registry::{register, BUILTIN};
