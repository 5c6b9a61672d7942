//! Regularised zero-forcing beam directions for the scheduled users (Section III-C.2,
//! Eqs. rzf_matrix and v_user), with the adaptive regulariser α.
//!
//! Ṽ = H_Sᴴ (H_S H_Sᴴ + αI)⁻¹ is computed as the solution X of G X = H_S with G = H_S H_Sᴴ + αI
//! (Hermitian positive definite, factorised by Cholesky): since G is Hermitian, Ṽᴴ = X, so the
//! k-th column of Ṽ is the conjugate of X's k-th row. The workspace is preallocated for K
//! users and M antennas, so a call does not allocate.

use crate::physics::C64;

/// Adaptive regulariser, Section III-C.2: α = max(floor, |U| ξ² / Σ_{k∈U} P_k).
pub fn rzf_alpha(n_scheduled: usize, noise_w: f64, p_scheduled_w: f64, floor: f64) -> f64 {
    if p_scheduled_w <= 0.0 {
        // No power on the user beams: their directions do not matter.
        return floor;
    }
    floor.max(n_scheduled as f64 * noise_w / p_scheduled_w)
}

/// Buffers for RZF with up to K users and M antennas.
#[derive(Debug, Clone)]
pub struct RzfWorkspace {
    m: usize,
    gram: Vec<C64>,
    rhs: Vec<C64>,
    index: Vec<usize>,
}

impl RzfWorkspace {
    /// A workspace for `k_users` users and `m` antennas.
    pub fn new(k_users: usize, m: usize) -> Self {
        RzfWorkspace {
            m,
            gram: vec![C64::new(0.0, 0.0); k_users * k_users],
            rhs: vec![C64::new(0.0, 0.0); k_users * m],
            index: Vec::with_capacity(k_users),
        }
    }

    /// Unit-norm RZF directions, Eqs. (rzf_matrix) and (v_user). `h` holds K rows h_k of M
    /// entries (h_kᴴ is the row of H_S); rows of `v` for scheduled users receive v_k, the
    /// others zero.
    pub fn directions(&mut self, h: &[C64], scheduled: &[bool], alpha: f64, v: &mut [C64]) {
        let m = self.m;
        self.index.clear();
        self.index.extend(
            scheduled
                .iter()
                .enumerate()
                .filter(|(_, &s)| s)
                .map(|(k, _)| k),
        );
        let u = self.index.len();
        v.iter_mut().for_each(|x| *x = C64::new(0.0, 0.0));
        if u == 0 {
            return;
        }
        // G = H_S H_Sᴴ + αI, with (H_S)_{i,:} = h_iᴴ, so G_ij = h_iᴴ h_j.
        let g = &mut self.gram[..u * u];
        for i in 0..u {
            let hi = &h[self.index[i] * m..(self.index[i] + 1) * m];
            for j in 0..=i {
                let hj = &h[self.index[j] * m..(self.index[j] + 1) * m];
                let gij = crate::physics::geometry::inner(hi, hj);
                g[i * u + j] = gij;
                g[j * u + i] = gij.conj();
            }
            g[i * u + i] += alpha;
        }
        // Right-hand side H_S: row i is h_iᴴ (conjugated h_i).
        let b = &mut self.rhs[..u * m];
        for i in 0..u {
            let hi = &h[self.index[i] * m..(self.index[i] + 1) * m];
            for (dst, src) in b[i * m..(i + 1) * m].iter_mut().zip(hi) {
                *dst = src.conj();
            }
        }
        cholesky_in_place(g, u);
        cholesky_solve(g, u, b, m);
        for i in 0..u {
            let row = &b[i * m..(i + 1) * m];
            let norm = row.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
            let k = self.index[i];
            let out = &mut v[k * m..(k + 1) * m];
            if norm > 0.0 && norm.is_finite() {
                for (o, x) in out.iter_mut().zip(row) {
                    *o = x.conj() / norm;
                }
            }
        }
    }
}

/// In-place Cholesky G = L Lᴴ of an n×n Hermitian positive-definite matrix (row-major);
/// L is left in the lower triangle.
pub fn cholesky_in_place(g: &mut [C64], n: usize) {
    for j in 0..n {
        let mut d = g[j * n + j].re;
        for k in 0..j {
            d -= g[j * n + k].norm_sqr();
        }
        // α > 0 keeps G positive definite; the floor guards against round-off only.
        let d = d.max(f64::MIN_POSITIVE).sqrt();
        g[j * n + j] = C64::new(d, 0.0);
        for i in j + 1..n {
            let mut s = g[i * n + j];
            for k in 0..j {
                s -= g[i * n + k] * g[j * n + k].conj();
            }
            g[i * n + j] = s / d;
        }
    }
}

/// Solves L Lᴴ X = B in place for B with n rows of `cols` entries, L from
/// [`cholesky_in_place`].
pub fn cholesky_solve(l: &[C64], n: usize, b: &mut [C64], cols: usize) {
    // Forward: L Y = B.
    for i in 0..n {
        for k in 0..i {
            let lik = l[i * n + k];
            for c in 0..cols {
                let y = b[k * cols + c];
                b[i * cols + c] -= lik * y;
            }
        }
        let d = l[i * n + i].re;
        for c in 0..cols {
            b[i * cols + c] /= d;
        }
    }
    // Backward: Lᴴ X = Y.
    for i in (0..n).rev() {
        for k in i + 1..n {
            let lki = l[k * n + i].conj();
            for c in 0..cols {
                let x = b[k * cols + c];
                b[i * cols + c] -= lki * x;
            }
        }
        let d = l[i * n + i].re;
        for c in 0..cols {
            b[i * cols + c] /= d;
        }
    }
}
