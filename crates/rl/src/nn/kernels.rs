//! Element-wise loops of the training hot path (optimiser steps, ReLU and its derivative, bias
//! broadcasts and sums, Polyak averaging), compiled three times — AVX-512, AVX2 and the
//! baseline x86-64 — and chosen at run time, so the binary runs on any x86-64 CPU and uses the
//! widest vectors the machine has.
//!
//! Every loop is element-wise (or sums rows in a fixed order) and Rust never fuses a multiply
//! and an add on its own, so all three versions give bit-identical results: the choice changes
//! speed, never numbers.

use std::sync::atomic::{AtomicU8, Ordering};

/// 0: detect; 1: baseline; 2: AVX2; 3: AVX-512 (capped by what the CPU has). Tests set it to
/// run each version.
static LEVEL_CAP: AtomicU8 = AtomicU8::new(0);

#[cfg(test)]
fn cap_level(level: u8) {
    LEVEL_CAP.store(level, Ordering::Relaxed);
}

#[cfg(target_arch = "x86_64")]
#[inline]
fn use_level(level: u8) -> bool {
    let cap = LEVEL_CAP.load(Ordering::Relaxed);
    cap == 0 || level <= cap
}

/// Defines `pub fn $name(args)` whose body is compiled for AVX-512, for AVX2 and for the
/// baseline, dispatched on the CPU's features.
macro_rules! multiversion {
    ($(#[$m:meta])* pub fn $name:ident($($arg:ident : $ty:ty),* $(,)?) $body:block) => {
        $(#[$m])*
        pub fn $name($($arg: $ty),*) {
            #[inline(always)]
            fn imp($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                unsafe fn v4($($arg: $ty),*) {
                    imp($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                unsafe fn v3($($arg: $ty),*) {
                    imp($($arg),*)
                }
                if use_level(3) && std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU has the features v4 was compiled for.
                    return unsafe { v4($($arg),*) };
                }
                if use_level(2) && std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: as above, for v3.
                    return unsafe { v3($($arg),*) };
                }
            }
            imp($($arg),*)
        }
    };
}

multiversion! {
    /// Adam's moment updates and step over flat buffers (see [`super::Adam::step`]):
    /// m ← β₁m + (1−β₁)g, v ← β₂v + (1−β₂)g², θ ← θ − step·m / (√v / bc2_sqrt + ε).
    pub fn adam_update(
        params: &mut [f32],
        grads: &[f32],
        m: &mut [f32],
        v: &mut [f32],
        coef: [f32; 5],
    ) {
        let [b1, b2, eps, step, bc2_sqrt] = coef;
        let n = params.len();
        let (grads, m, v) = (&grads[..n], &mut m[..n], &mut v[..n]);
        for i in 0..n {
            let g = grads[i];
            m[i] = b1 * m[i] + (1.0 - b1) * g;
            v[i] = b2 * v[i] + (1.0 - b2) * g * g;
            params[i] -= step * m[i] / (v[i].sqrt() / bc2_sqrt + eps);
        }
    }
}

multiversion! {
    /// RMSprop over flat buffers (see [`super::RmsProp::step`]): v ← αv + (1−α)g²,
    /// θ ← θ − lr·g / (√v + ε).
    pub fn rmsprop_update(params: &mut [f32], grads: &[f32], v: &mut [f32], coef: [f32; 3]) {
        let [a, lr, eps] = coef;
        let n = params.len();
        let (grads, v) = (&grads[..n], &mut v[..n]);
        for i in 0..n {
            let g = grads[i];
            v[i] = a * v[i] + (1.0 - a) * g * g;
            params[i] -= lr * g / (v[i].sqrt() + eps);
        }
    }
}

multiversion! {
    /// y ← max(y, 0).
    pub fn relu(y: &mut [f32]) {
        for x in y.iter_mut() {
            *x = x.max(0.0);
        }
    }
}

multiversion! {
    /// ReLU′: d ← 0 where the activation a ≤ 0.
    pub fn relu_mask(d: &mut [f32], a: &[f32]) {
        let n = d.len();
        let a = &a[..n];
        for i in 0..n {
            if a[i] <= 0.0 {
                d[i] = 0.0;
            }
        }
    }
}

multiversion! {
    /// Every row (width `bias.len()`) of `y` ← `bias`.
    pub fn fill_rows(y: &mut [f32], bias: &[f32]) {
        for row in y.chunks_exact_mut(bias.len()) {
            row.copy_from_slice(bias);
        }
    }
}

multiversion! {
    /// `sum` += Σ over the rows (width `sum.len()`) of `x`, row after row.
    pub fn add_row_sums(sum: &mut [f32], x: &[f32]) {
        let o = sum.len();
        for row in x.chunks_exact(o) {
            let row = &row[..o];
            for j in 0..o {
                sum[j] += row[j];
            }
        }
    }
}

multiversion! {
    /// Polyak averaging t ← η s + (1 − η) t.
    pub fn polyak(t: &mut [f32], s: &[f32], eta: f32) {
        let n = t.len();
        let s = &s[..n];
        for i in 0..n {
            t[i] = eta * s[i] + (1.0 - eta) * t[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every version equals the plain scalar formula bit for bit.
    #[test]
    fn adam_matches_scalar_reference_at_every_level() {
        for level in [3, 2, 1] {
            cap_level(level);
            adam_once();
        }
        cap_level(0);
    }

    fn adam_once() {
        let n = 1037;
        let f = |i: usize, s: f32| (i as f32 * s).sin() * 0.3;
        let (mut p, g): (Vec<f32>, Vec<f32>) = (
            (0..n).map(|i| f(i, 0.7)).collect(),
            (0..n).map(|i| f(i, 1.3)).collect(),
        );
        let (mut m, mut v) = (vec![0.01f32; n], vec![0.02f32; n]);
        let (mut p2, mut m2, mut v2) = (p.clone(), m.clone(), v.clone());
        let coef = [0.9f32, 0.999, 1e-8, 3e-4, 0.0316];
        adam_update(&mut p, &g, &mut m, &mut v, coef);
        let [b1, b2, eps, step, bc] = coef;
        for i in 0..n {
            m2[i] = b1 * m2[i] + (1.0 - b1) * g[i];
            v2[i] = b2 * v2[i] + (1.0 - b2) * g[i] * g[i];
            p2[i] -= step * m2[i] / (v2[i].sqrt() / bc + eps);
        }
        assert_eq!(p, p2);
        assert_eq!(m, m2);
        assert_eq!(v, v2);
    }

    #[test]
    fn row_kernels() {
        let mut s = vec![1.0f32, 2.0];
        add_row_sums(&mut s, &[1.0, 10.0, 2.0, 20.0, 3.0, 30.0]);
        assert_eq!(s, [7.0, 62.0]);
        let mut y = vec![0.0f32; 6];
        fill_rows(&mut y, &[4.0, 5.0, 6.0]);
        assert_eq!(y, [4.0, 5.0, 6.0, 4.0, 5.0, 6.0]);
        let mut d = vec![1.0f32, 1.0, 1.0];
        relu_mask(&mut d, &[0.5, 0.0, -1.0]);
        assert_eq!(d, [1.0, 0.0, 0.0]);
        relu(&mut y[..2]);
        let mut t = vec![1.0f32; 3];
        polyak(&mut t, &[3.0, 3.0, 3.0], 0.5);
        assert_eq!(t, [2.0, 2.0, 2.0]);
    }
}
