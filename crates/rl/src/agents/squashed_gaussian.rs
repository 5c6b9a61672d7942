//! The tanh-squashed diagonal Gaussian policy head of SAC: the actor outputs [μ, log σ] per
//! action dimension; u = μ + σ ε, a = tanh(u), and
//! log π(a|s) = Σ_j [−ε_j²/2 − log σ_j − ½ log 2π − log(1 − a_j² + 1e-6)]
//! (the change-of-variables correction, with SB3's 1e-6). log σ is clamped to [min, max].

const HALF_LN_2PI: f32 = 0.918_938_5;
const SQUASH_EPS: f32 = 1e-6;

/// Samples actions and their log-probabilities for `batch` rows of `head` (batch × 2·act_dim),
/// given standard-normal `noise` (batch × act_dim). Zero noise gives the deterministic
/// action tanh(μ).
pub fn sample(
    head: &[f32],
    act_dim: usize,
    log_std_bounds: (f32, f32),
    noise: &[f32],
    action: &mut [f32],
    log_pi: &mut [f32],
) {
    for (b, lp) in log_pi.iter_mut().enumerate() {
        let row = &head[b * 2 * act_dim..(b + 1) * 2 * act_dim];
        let mut acc = 0.0;
        for j in 0..act_dim {
            let ls = row[act_dim + j].clamp(log_std_bounds.0, log_std_bounds.1);
            let e = noise[b * act_dim + j];
            let a = (row[j] + ls.exp() * e).tanh();
            action[b * act_dim + j] = a;
            acc += -0.5 * e * e - ls - HALF_LN_2PI - (1.0 - a * a + SQUASH_EPS).ln();
        }
        *lp = acc;
    }
}

/// Backward of [`sample`]: from ∂L/∂a (`d_action`, batch × act_dim) and ∂L/∂log π (`d_log_pi`,
/// per row) to ∂L/∂head (batch × 2·act_dim), with ε held fixed (reparameterisation).
// Every input of the forward pass it differentiates, and the two upstream gradients.
#[allow(clippy::too_many_arguments)]
pub fn backward(
    head: &[f32],
    act_dim: usize,
    log_std_bounds: (f32, f32),
    noise: &[f32],
    action: &[f32],
    d_action: &[f32],
    d_log_pi: &[f32],
    d_head: &mut [f32],
) {
    for (b, &g_lp) in d_log_pi.iter().enumerate() {
        let row = &head[b * 2 * act_dim..(b + 1) * 2 * act_dim];
        let d_row = &mut d_head[b * 2 * act_dim..(b + 1) * 2 * act_dim];
        for j in 0..act_dim {
            let raw = row[act_dim + j];
            let ls = raw.clamp(log_std_bounds.0, log_std_bounds.1);
            let a = action[b * act_dim + j];
            let one_m_a2 = 1.0 - a * a;
            // ∂/∂u of tanh is 1 − a²; of −log(1 − a² + δ) it is 2a(1 − a²)/(1 − a² + δ).
            let d_u = d_action[b * act_dim + j] * one_m_a2
                + g_lp * 2.0 * a * one_m_a2 / (one_m_a2 + SQUASH_EPS);
            d_row[j] = d_u;
            let inside = raw > log_std_bounds.0 && raw < log_std_bounds.1;
            d_row[act_dim + j] = if inside {
                d_u * ls.exp() * noise[b * act_dim + j] - g_lp
            } else {
                0.0
            };
        }
    }
}
