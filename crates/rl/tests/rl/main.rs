//! The learning layer's tests, one binary (linked once): the hand-written gradients against
//! candle's autograd, the network written with candle-nn against the fast path, and the
//! learning options of SAC and A2C on the ISAC environment.
//! `cargo test -p uav-isac-rl` runs them alone.

mod candle_net;
mod gradients;
mod learning_options;

/// ‖a − b‖ / ‖b‖ (b's norm floored at 1e-12).
fn rel_err(a: &[f32], b: &[f32]) -> f32 {
    let num: f32 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f32>()
        .sqrt();
    let den: f32 = b.iter().map(|y| y * y).sum::<f32>().sqrt().max(1e-12);
    num / den
}
