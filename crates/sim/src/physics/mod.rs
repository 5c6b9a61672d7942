//! The physical system of Section II: geometry and steering (II-A), channel and SINR (II-B),
//! radar sensing and its measurement model (II-C), the Kalman filter (II-C.2), the Age of
//! Information (II-D). The target and user placement of Section IV-A is the environment's
//! (`env::scenario`), since it reads the system parameters.
//!
//! Every function names the equation it implements. Buffers are caller-owned so the
//! environment's hot path does not allocate.

pub mod aoi;
pub mod channel;
pub mod constants;
pub mod geometry;
pub mod kalman;
pub mod radar;

/// Complex baseband sample.
pub type C64 = nalgebra::Complex<f64>;

/// A horizontal position or displacement [x, y] in metres.
pub type Xy = [f64; 2];

/// Euclidean norm of a horizontal vector.
pub fn norm2(v: Xy) -> f64 {
    v[0].hypot(v[1])
}
