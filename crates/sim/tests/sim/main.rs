//! The simulator's tests, one binary (linked once): the physics of Section II and the
//! post-processing of III-C against hand-worked values, the parameters, the AoI lower bound,
//! R-SAC's residual plans, model uncertainty and the committed tuning of KF-ROBUST. `cargo test -p uav-isac-sim` runs them alone.

mod beamforming;
mod bound;
mod dof;
mod golden;
mod params;
mod physics;
mod residual;
mod tuning;
mod uncertainty;
