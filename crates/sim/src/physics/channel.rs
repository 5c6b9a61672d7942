//! Downlink channel and user SINR (Section II-B).

use super::geometry::inner;
use super::C64;

/// Friis free-space gain, Eq. (pathloss): β = G_elem G_user λ² / (4π d)².
pub fn friis_gain(g_elem: f64, g_user: f64, wavelength_m: f64, dist_m: f64) -> f64 {
    let x = 4.0 * std::f64::consts::PI * dist_m;
    g_elem * g_user * wavelength_m * wavelength_m / (x * x)
}

/// Channel vector h_k from its Hermitian form, Eq. (channel):
/// h_kᴴ = √β e^{−j2πd/λ} aᴴ, so h_k = √β e^{+j2πd/λ} a. Writes into `out`.
pub fn channel_vector(
    beta: f64,
    dist_m: f64,
    wavelength_m: f64,
    steering: &[C64],
    out: &mut [C64],
) {
    let phase = C64::from_polar(
        beta.sqrt(),
        2.0 * std::f64::consts::PI * dist_m / wavelength_m,
    );
    for (o, a) in out.iter_mut().zip(steering) {
        *o = phase * a;
    }
}

/// SINR of every user, Eq. (SINR): Γ_k = |h_kᴴ w_k|² / (Σ_{k'≠k} |h_kᴴ w_{k'}|² + ξ²).
/// The sensing beam adds no interference (its waveform is orthogonal to the users' codes).
/// `h` and `w` hold K rows of M entries (h_k and w_k); writes K values into `out`.
pub fn sinr(h: &[C64], w: &[C64], m: usize, noise_w: f64, out: &mut [f64]) {
    let k_users = out.len();
    for k in 0..k_users {
        let hk = &h[k * m..(k + 1) * m];
        let mut signal = 0.0;
        let mut interference = 0.0;
        for j in 0..k_users {
            let g = inner(hk, &w[j * m..(j + 1) * m]).norm_sqr();
            if j == k {
                signal = g;
            } else {
                interference += g;
            }
        }
        out[k] = signal / (interference + noise_w);
    }
}
