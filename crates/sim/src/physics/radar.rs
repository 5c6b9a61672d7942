//! Radar sensing: array gain, radar equation, SNR, measurement covariance and the reliability
//! test (Section II-C).

use super::constants::{BOLTZMANN_J_PER_K, SPEED_OF_LIGHT_MPS};
use super::geometry::inner;
use super::C64;

/// One-way array-factor gain toward the target, Eq. (G_AF): G_AF = |aᴴ(ψ_T, ϑ_T) v_T|².
pub fn array_factor_gain(a_target: &[C64], v_target: &[C64]) -> f64 {
    inner(a_target, v_target).norm_sqr()
}

/// Received echo power, Eq. (RadarEq):
/// P_r = P_T (G_elem G_AF)² λ² σ_T / ((4π)³ ‖p_u − p_T‖⁴).
pub fn received_power_w(
    p_target_w: f64,
    g_elem: f64,
    g_af: f64,
    wavelength_m: f64,
    rcs_m2: f64,
    dist_m: f64,
) -> f64 {
    let g = g_elem * g_af;
    let four_pi = 4.0 * std::f64::consts::PI;
    p_target_w * g * g * wavelength_m * wavelength_m * rcs_m2
        / (four_pi * four_pi * four_pi * dist_m.powi(4))
}

/// Radar thermal noise power k_B T_0 B F (Section II-C, before Eq. SNRp).
pub fn thermal_noise_w(temperature_k: f64, bandwidth_hz: f64, noise_figure: f64) -> f64 {
    BOLTZMANN_J_PER_K * temperature_k * bandwidth_hz * noise_figure
}

/// Post-integration SNR with N_p coherent pulses, Eq. (SNRp): SNR_p = P_r N_p / (k_B T_0 B F).
pub fn snr_p(p_r_w: f64, n_pulses: usize, thermal_noise_w: f64) -> f64 {
    p_r_w * n_pulses as f64 / thermal_noise_w
}

/// High-SNR range accuracy bound, Eq. (Rcov): σ0 = c / (√8 π B). 0.338 m at B = 100 MHz.
pub fn sigma0_m(bandwidth_hz: f64) -> f64 {
    SPEED_OF_LIGHT_MPS / (8f64.sqrt() * std::f64::consts::PI * bandwidth_hz)
}

/// Per-coordinate measurement variance, Eq. (Rcov): R = σ0² / (SNR_p + ε) · I₂.
pub fn measurement_variance_m2(sigma0_m: f64, snr_p: f64, eps: f64) -> f64 {
    sigma0_m * sigma0_m / (snr_p + eps)
}

/// Reliability threshold, Eq. (SNR_threshold): SNR_th = (σ0 / σ_req)².
pub fn snr_threshold(sigma0_m: f64, sigma_req_m: f64) -> f64 {
    (sigma0_m / sigma_req_m).powi(2)
}
