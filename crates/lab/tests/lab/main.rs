//! The lab layer's tests, one binary (linked once): golden trainings of every learner, every
//! figure rendered from synthetic tables
//! (its panels, styles, corner notes and what a missing table does), and the generated tables'
//! statistics. `cargo test -p uav-isac-lab` runs them alone.

mod figures;
mod golden;
