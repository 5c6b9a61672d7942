//! Post-processing of Section III-C: the agent's logits and threshold become power shares
//! (power allocation) and the beam directions become unit vectors (sensing beam toward the
//! KF prediction, RZF for the scheduled users).

pub mod feasibility;
pub mod power;
pub mod rzf;
