//! UAV–ground geometry and the UPA steering vector (Section II-A).

use super::{Xy, C64};

/// Angle of departure from the UAV at `uav` (altitude `altitude_m`) to a ground point `p`,
/// Eq. (angle): azimuth ψ = atan2(y − y_u, x − x_u) ∈ [−π, π] and elevation
/// ϑ = arccos(H / ‖p_u − p‖) ∈ [0, π/2] (measured from nadir). Returns (ψ, ϑ, distance_m).
pub fn aod_angles(uav: Xy, altitude_m: f64, p: Xy) -> (f64, f64, f64) {
    let (dx, dy) = (p[0] - uav[0], p[1] - uav[1]);
    let dist_m = (dx * dx + dy * dy + altitude_m * altitude_m).sqrt();
    let psi = dy.atan2(dx);
    let theta = (altitude_m / dist_m).clamp(-1.0, 1.0).acos();
    (psi, theta, dist_m)
}

/// UPA steering vector a(ψ, ϑ) = a_y ⊗ a_x with half-wavelength spacing, Eq. (steer_total):
/// element (m_y, m_x) sits at index m_y·M_x + m_x and equals
/// exp(−jπ (m_x sinϑ cosψ + m_y sinϑ sinψ)). Writes M_x·M_y entries into `out`; ‖a‖ = √M.
pub fn steering_vector(psi: f64, theta: f64, mx: usize, my: usize, out: &mut [C64]) {
    let s = theta.sin();
    let (ux, uy) = (s * psi.cos(), s * psi.sin());
    steering_from_direction_cosines(ux, uy, mx, my, out);
}

/// Eq. (steer_total) from the direction cosines u_x = sinϑ cosψ and u_y = sinϑ sinψ.
pub fn steering_from_direction_cosines(ux: f64, uy: f64, mx: usize, my: usize, out: &mut [C64]) {
    debug_assert_eq!(out.len(), mx * my);
    let pi = std::f64::consts::PI;
    for iy in 0..my {
        let ay = C64::from_polar(1.0, -pi * iy as f64 * uy);
        for ix in 0..mx {
            out[iy * mx + ix] = ay * C64::from_polar(1.0, -pi * ix as f64 * ux);
        }
    }
}

/// Inner product xᴴy = Σ conj(x_m) y_m.
pub fn inner(x: &[C64], y: &[C64]) -> C64 {
    x.iter()
        .zip(y)
        .fold(C64::new(0.0, 0.0), |acc, (a, b)| acc + a.conj() * b)
}

/// Squared Euclidean norm ‖x‖².
pub fn norm_sqr(x: &[C64]) -> f64 {
    x.iter().map(|c| c.norm_sqr()).sum()
}
