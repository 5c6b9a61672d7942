//! Position-aware degrees of freedom (docs/MODEL.md, "The AoI lower bound", capacity (c)):
//! a proven upper bound on
//!
//! F*(q) = max over λ ≥ 0, Σ λ_k ≤ 1 of f(S_λ) = tr S_λ (S_λ + I)⁻¹,
//! S_λ = Σ_k λ_k s_k a_k a_kᴴ,   s_k = P_max β_k / ξ²,
//!
//! at one UAV position q and over every position of a square cell. Any set D that decodes
//! at q has |D| Γ_th/(1+Γ_th) ≤ F*(q) (uplink–downlink duality with MMSE receivers), so
//! ⌊F̄ (1+Γ_th)/Γ_th⌋ caps the users that can decode together there.
//!
//! f is concave in S, with gradient W = (S + I)⁻². For any PSD S₀ (here S_λ̂ at the cell's
//! centre for a λ̂ found by multiplicative updates) and any S′ at any position of the cell,
//! f(S′) ≤ f(S₀) − tr(W S₀) + Σ_k λ′_k s′_k a′_kᴴ W a′_k, and the last sum is at most
//! max_k s̄_k φ̄_k, where s̄_k is user k's s at its least distance to the cell and φ̄_k bounds
//! a(u)ᴴ W a(u) over every direction u the user can have from the cell (a Taylor bound with
//! a proven remainder, [`Cell`]). At a point (a cell of size 0) this is the Frank–Wolfe
//! duality-gap certificate.
//!
//! Steering vectors are taken with the phase reference at the array's centre: that only
//! multiplies each a_k by a unit scalar, which S does not see, and it keeps the Taylor
//! remainder small.

use crate::beamforming::rzf::cholesky_in_place;
use crate::params::Derived;
use crate::physics::channel::friis_gain;
use crate::physics::{Xy, C64};

/// Absolute margin added to every certificate against floating-point error in f and W
/// (their relative error is about 10⁻¹² at the model's SNRs; the margin only loosens).
pub const CERT_MARGIN: f64 = 1e-6;

/// The share of equal power mixed into a warm start (see [`DofSolver::point`]).
const WARM_MIX: f64 = 0.05;

/// The array and the users seen by the bound: M_x × M_y, altitude, the users' positions and
/// the constants of s_k.
#[derive(Debug, Clone)]
pub struct DofModel {
    mx: usize,
    my: usize,
    altitude_m: f64,
    users: Vec<Xy>,
    /// P_max G_elem G_user λ²/((4π)² ξ²): s = this / d².
    snr_at_1m: f64,
    /// Γ_th / (1 + Γ_th): the share of F each decoding user needs.
    per_user: f64,
}

/// Reused buffers and the current power split λ (warm start for the next position).
#[derive(Debug, Clone)]
pub struct DofSolver {
    model: DofModel,
    m: usize,
    /// Steering vectors a_k, centred: K rows of M.
    a: Vec<C64>,
    /// s_k at the current position.
    s: Vec<f64>,
    /// λ, Σ λ = 1.
    lam: Vec<f64>,
    r: Vec<C64>,
    /// Right-hand sides and solutions R⁻¹[a_k, D_x a_k, D_y a_k]: M rows of 3K.
    y: Vec<C64>,
    grad: Vec<f64>,
    /// The position `a` and `s` were computed for.
    at: Option<Xy>,
    /// Scratch of [`triangular_solves`].
    y_re: Vec<f64>,
    y_im: Vec<f64>,
}

/// A point's result: f at the λ reached (a value the relaxation attains, so F* ≥ lower) and
/// the certificate (F* ≤ upper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointDof {
    /// f(S_λ) at the λ reached: F* ≥ this.
    pub lower: f64,
    /// The duality-gap certificate: F* ≤ this.
    pub upper: f64,
}

impl DofModel {
    /// The bound's view of a line-of-sight episode.
    pub fn new(dv: &Derived, mx: usize, my: usize, altitude_m: f64, users: &[Xy]) -> Self {
        DofModel {
            mx,
            my,
            altitude_m,
            users: users.to_vec(),
            snr_at_1m: dv.p_max_w * friis_gain(dv.g_elem, dv.g_user, dv.wavelength_m, 1.0)
                / dv.noise_w,
            per_user: dv.gamma_th / (1.0 + dv.gamma_th),
        }
    }

    /// Users' positions.
    pub fn users(&self) -> &[Xy] {
        &self.users
    }

    /// Γ_th / (1 + Γ_th): the share of F* each decoding user needs.
    pub fn per_user(&self) -> f64 {
        self.per_user
    }

    /// The most users that can decode together where F* ≤ `upper` (at most K).
    pub fn capacity(&self, upper: f64) -> usize {
        ((upper / self.per_user).floor().max(0.0) as usize).min(self.users.len())
    }

    /// Element offsets from the array's centre, (m_x − (M_x−1)/2, m_y − (M_y−1)/2), in the
    /// order of Eq. (steer_total) (index m_y·M_x + m_x).
    fn offsets(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let (cx, cy) = ((self.mx as f64 - 1.0) / 2.0, (self.my as f64 - 1.0) / 2.0);
        (0..self.my)
            .flat_map(move |iy| (0..self.mx).map(move |ix| (ix as f64 - cx, iy as f64 - cy)))
    }

    /// C₂ = (π²/2) √(Σ_m ‖m′‖⁴): the remainder of e^{−jx} = 1 − jx + r, |r| ≤ x²/2, summed
    /// over the elements, per unit ρ² (‖m′·δ‖ ≤ ‖m′‖ρ).
    fn taylor_c2(&self) -> f64 {
        let s4: f64 = self.offsets().map(|(x, y)| (x * x + y * y).powi(2)).sum();
        std::f64::consts::PI.powi(2) / 2.0 * s4.sqrt()
    }
}

impl DofSolver {
    /// A solver for `model`, starting from equal power.
    pub fn new(model: DofModel) -> Self {
        let (k, m) = (model.users.len(), model.mx * model.my);
        DofSolver {
            m,
            a: vec![C64::new(0.0, 0.0); k * m],
            s: vec![0.0; k],
            lam: vec![1.0 / k.max(1) as f64; k],
            r: vec![C64::new(0.0, 0.0); m * m],
            y: vec![C64::new(0.0, 0.0); m * 3 * k],
            grad: vec![0.0; k],
            at: None,
            y_re: Vec::with_capacity(m * 3 * k),
            y_im: Vec::with_capacity(m * 3 * k),
            model,
        }
    }

    /// The model it solves.
    pub fn model(&self) -> &DofModel {
        &self.model
    }

    /// The current λ (to restart from elsewhere).
    pub fn lambda(&self) -> &[f64] {
        &self.lam
    }

    /// Restarts from `lam` (Σ = 1).
    pub fn set_lambda(&mut self, lam: &[f64]) {
        self.lam.copy_from_slice(lam);
    }

    /// Sets a_k and s_k for the UAV at `q`.
    fn channels_at(&mut self, q: Xy) {
        // A cell is bounded right after its centre's point: same channels.
        if self.at == Some(q) {
            return;
        }
        self.at = Some(q);
        let (m, h) = (self.m, self.model.altitude_m);
        let pi = std::f64::consts::PI;
        for (k, u) in self.model.users.iter().enumerate() {
            let (dx, dy) = (u[0] - q[0], u[1] - q[1]);
            let d2 = dx * dx + dy * dy + h * h;
            let d = d2.sqrt();
            let (ux, uy) = (dx / d, dy / d);
            self.s[k] = self.model.snr_at_1m / d2;
            for (e, (ox, oy)) in self.a[k * m..(k + 1) * m]
                .iter_mut()
                .zip(self.model.offsets())
            {
                *e = C64::from_polar(1.0, -pi * (ox * ux + oy * uy));
            }
        }
    }

    /// Factors R = I + S_λ and solves R y = rhs for the first `cols` of [a_k | D_x a_k |
    /// D_y a_k] (cols = K or 3K). Returns f(S_λ) = Σ λ_k s_k a_kᴴ R⁻¹ a_k and writes the
    /// gradient s_k ‖R⁻¹ a_k‖² (the entries of ∇f = W's quadratic forms).
    fn solve(&mut self, with_derivatives: bool) -> f64 {
        let (m, k) = (self.m, self.model.users.len());
        let cols = if with_derivatives { 3 * k } else { k };
        self.r.iter_mut().for_each(|x| *x = C64::new(0.0, 0.0));
        for i in 0..m {
            self.r[i * m + i] = C64::new(1.0, 0.0);
        }
        for kk in 0..k {
            let w = self.lam[kk] * self.s[kk];
            if w == 0.0 {
                continue;
            }
            let a = &self.a[kk * m..(kk + 1) * m];
            for i in 0..m {
                let ai = a[i] * w;
                for (j, aj) in a.iter().enumerate().take(i + 1) {
                    self.r[i * m + j] += ai * aj.conj();
                }
            }
        }
        cholesky_in_place(&mut self.r, m);
        for (i, (ox, oy)) in self.model.offsets().enumerate() {
            for kk in 0..k {
                let a = self.a[kk * m + i];
                self.y[i * cols + kk] = a;
                if with_derivatives {
                    // ∂a/∂u_x = −jπ m′_x a (and y): the first-order term's directions.
                    let j = C64::new(0.0, -std::f64::consts::PI);
                    self.y[i * cols + k + kk] = j * ox * a;
                    self.y[i * cols + 2 * k + kk] = j * oy * a;
                }
            }
        }
        triangular_solves(
            &self.r,
            m,
            &mut self.y[..m * cols],
            cols,
            &mut self.y_re,
            &mut self.y_im,
        );
        let mut f = 0.0;
        for kk in 0..k {
            let (mut quad, mut norm2) = (0.0, 0.0);
            for i in 0..m {
                let yi = self.y[i * cols + kk];
                quad += (self.a[kk * m + i].conj() * yi).re;
                norm2 += yi.norm_sqr();
            }
            f += self.lam[kk] * self.s[kk] * quad;
            self.grad[kk] = self.s[kk] * norm2;
        }
        f
    }

    /// Σ_k λ_k g_k = tr W S_λ at the current λ and gradient.
    fn lambda_dot_grad(&self) -> f64 {
        self.lam.iter().zip(&self.grad).map(|(l, g)| l * g).sum()
    }

    /// f at the current λ and the point certificate f − Σ λ_k g_k + max_k g_k.
    fn point_bounds(&self, f: f64) -> PointDof {
        let lin = self.lambda_dot_grad();
        let gmax = self.grad.iter().cloned().fold(0.0, f64::max);
        PointDof {
            lower: f,
            upper: f - lin + gmax + CERT_MARGIN,
        }
    }

    /// `iters` multiplicative updates λ_k ← λ_k g_k / Σ_j λ_j g_j at `q` (their fixed points
    /// equalise the gradient on the support, the optimality condition), keeping the best
    /// certificate seen. Any λ gives valid bounds; the updates only tighten them.
    pub fn point(&mut self, q: Xy, iters: usize) -> PointDof {
        self.channels_at(q);
        // A λ brought from elsewhere may starve a user that matters here, and multiplicative
        // updates revive a starved user only slowly: mix in a little equal power first.
        let k = self.lam.len() as f64;
        self.lam
            .iter_mut()
            .for_each(|l| *l = (1.0 - WARM_MIX) * *l + WARM_MIX / k);
        self.improve(iters, None)
    }

    /// [`DofSolver::point`] at the current channels, with user `skip` (if any) held at λ = 0.
    fn improve(&mut self, iters: usize, skip: Option<usize>) -> PointDof {
        let mut best = PointDof {
            lower: 0.0,
            upper: f64::INFINITY,
        };
        let mut best_lam = self.lam.clone();
        for it in 0..=iters {
            let f = self.solve(false);
            let b = self.point_bounds(f);
            best.lower = best.lower.max(b.lower);
            if b.upper < best.upper {
                best.upper = b.upper;
                best_lam.copy_from_slice(&self.lam);
            }
            let lin = self.lambda_dot_grad();
            if it == iters || !(lin > 0.0) {
                break;
            }
            for (l, g) in self.lam.iter_mut().zip(&self.grad) {
                // A floor keeps every user in play, so a user can regain power later.
                *l = (*l * g / lin).max(1e-12);
            }
            if let Some(k) = skip {
                self.lam[k] = 0.0;
            }
            let total: f64 = self.lam.iter().sum();
            self.lam.iter_mut().for_each(|l| *l /= total);
        }
        self.lam.copy_from_slice(&best_lam);
        best
    }

    /// A proven upper bound on F* at every UAV position of the square of half side `half_m`
    /// centred at `centre`, from the tangent of f at S_λ for the current λ (call [`point`]
    /// at the centre first to choose λ).
    ///
    /// [`point`]: DofSolver::point
    pub fn cell_upper(&mut self, centre: Xy, half_m: f64) -> f64 {
        self.cell_upper_unless(centre, half_m, f64::NEG_INFINITY)
    }

    /// [`DofSolver::cell_upper`], but a first bound at most `enough` is returned as it is
    /// (the second, dearer one could only lower it).
    pub fn cell_upper_unless(&mut self, centre: Xy, half_m: f64, enough: f64) -> f64 {
        self.channels_at(centre);
        let (all, fastest) = self.tangent(centre, half_m, None);
        if all <= enough {
            return all;
        }
        // The user whose term is largest (its direction turns fastest) set apart before the
        // tangent is taken: F* ≤ F*₋ₖ + 1 over the cell (Rotfel'd, as for the terms below),
        // with F*₋ₖ bounded by the tangent at a λ that gives user k nothing.
        let saved = self.lam.clone();
        self.lam[fastest] = 0.0;
        let total: f64 = self.lam.iter().sum();
        if !(total > 0.0) {
            self.lam.copy_from_slice(&saved);
            return all;
        }
        self.lam.iter_mut().for_each(|l| *l /= total);
        self.improve(3, Some(fastest));
        let (without, _) = self.tangent(centre, half_m, Some(fastest));
        self.lam.copy_from_slice(&saved);
        all.min(without)
    }

    /// The tangent bound of [`DofSolver::cell_upper`] at the current λ and channels, with
    /// user `skip` (λ = 0) counted as a flat 1; and the user of the largest term.
    fn tangent(&mut self, centre: Xy, half_m: f64, skip: Option<usize>) -> (f64, usize) {
        let f0 = self.solve(true);
        let (m, k) = (self.m, self.model.users.len());
        let cols = 3 * k;
        let r_m = half_m * std::f64::consts::SQRT_2;
        let h = self.model.altitude_m;
        let c2 = self.model.taylor_c2();
        let lin = self.lambda_dot_grad();
        let mut terms = Vec::with_capacity(k);
        for (kk, u) in self.model.users.iter().enumerate() {
            if skip == Some(kk) {
                continue;
            }
            let horizontal = ((u[0] - centre[0]).hypot(u[1] - centre[1]) - r_m).max(0.0);
            let d2_min = horizontal * horizontal + h * h;
            let s_bar = self.model.snr_at_1m / d2_min;
            let rho = r_m / d2_min.sqrt();
            let (mut y0, mut g, mut gram) = (0.0, [0.0; 2], [[0.0; 2]; 2]);
            for i in 0..m {
                let row = &self.y[i * cols..(i + 1) * cols];
                let (v0, vx, vy) = (row[kk], row[k + kk], row[2 * k + kk]);
                y0 += v0.norm_sqr();
                g[0] += (v0.conj() * vx).re;
                g[1] += (v0.conj() * vy).re;
                gram[0][0] += vx.norm_sqr();
                gram[1][1] += vy.norm_sqr();
                gram[0][1] += (vx.conj() * vy).re;
            }
            // δ = u(q) − u(q₀) = J₀ Δq + e: J₀ = −(I − u₀u₀ᵀ)/d₀ and, the second derivative
            // of w/‖w‖ being at most (2/√3)‖Δq‖²/d² (docs/MODEL.md), ‖e‖ ≤ ε = r²/(√3 d_min²).
            let (dx, dy) = (u[0] - centre[0], u[1] - centre[1]);
            let d0 = (dx * dx + dy * dy + h * h).sqrt();
            let (ux, uy) = (dx / d0, dy / d0);
            let jac = [
                [-(1.0 - ux * ux) / d0, ux * uy / d0],
                [ux * uy / d0, -(1.0 - uy * uy) / d0],
            ];
            let eps = r_m * r_m / (3f64.sqrt() * d2_min);
            let lmax = {
                let (p, q, o) = (gram[0][0], gram[1][1], gram[0][1]);
                (p + q) / 2.0 + (((p - q) / 2.0).powi(2) + o * o).sqrt()
            };
            // φ₀ + 2gᵀδ + δᵀ Re(YᴴY) δ at δ = J₀Δq is a convex quadratic in Δq: its largest
            // value on the square is at a corner.
            let (mut lin_quad, mut quad) = (f64::NEG_INFINITY, 0.0f64);
            for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                let (qx, qy) = (sx * half_m, sy * half_m);
                let (ex, ey) = (
                    jac[0][0] * qx + jac[0][1] * qy,
                    jac[1][0] * qx + jac[1][1] * qy,
                );
                let qf = gram[0][0] * ex * ex + 2.0 * gram[0][1] * ex * ey + gram[1][1] * ey * ey;
                quad = quad.max(qf);
                lin_quad = lin_quad.max(2.0 * (g[0] * ex + g[1] * ey) + qf);
            }
            let gn = g[0].hypot(g[1]);
            let phi1 = y0
                + lin_quad
                + 2.0 * gn * eps
                + 2.0 * (lmax * quad).sqrt() * eps
                + lmax * eps * eps;
            // ‖R⁻¹a(u)‖ ≤ √φ₁ + C₂ρ², ‖δ‖ ≤ ρ = r/d_min (‖J‖ ≤ 1/d; ‖R⁻¹‖ ≤ 1 for the remainder).
            let phi_bar = (phi1.max(0.0).sqrt() + c2 * rho * rho).powi(2);
            terms.push((s_bar * phi_bar, kk));
        }
        // Users set apart (T) add at most 1 each: f(A + B) ≤ f(A) + f(B) (Rotfel'd: x/(1+x)
        // is concave with value 0 at 0) and f(B) < rank B ≤ |T|; the tangent bounds the rest.
        terms.sort_by(|a, b| b.0.total_cmp(&a.0));
        let base = f0 - lin + CERT_MARGIN + if skip.is_some() { 1.0 } else { 0.0 };
        let bound = (0..=terms.len())
            .map(|t| base + t as f64 + terms.get(t).map_or(0.0, |x| x.0.max(0.0)))
            .fold(f64::INFINITY, f64::min);
        (bound, terms.first().map_or(0, |x| x.1))
    }
}

/// Solves L Lᴴ X = B in place for B of n rows of `cols` entries, L lower triangular from
/// [`cholesky_in_place`]: the bound's hot loop (most of its time at K = 15). B is solved in
/// split real and imaginary rows (`re`, `im`: scratch), whose whole-row updates the compiler
/// vectorises, and divided through the diagonal's reciprocal. Its rounding differs from
/// `rzf::cholesky_solve`'s by a few ulps, which the certificates' margin ([`CERT_MARGIN`])
/// covers.
fn triangular_solves(
    l: &[C64],
    n: usize,
    b: &mut [C64],
    cols: usize,
    re: &mut Vec<f64>,
    im: &mut Vec<f64>,
) {
    re.clear();
    im.clear();
    re.extend(b.iter().map(|x| x.re));
    im.extend(b.iter().map(|x| x.im));
    // x ← (x − l·y) for whole rows, l = (lr, li).
    let update = |xr: &mut [f64], xi: &mut [f64], yr: &[f64], yi: &[f64], lr: f64, li: f64| {
        for (((xr, xi), yr), yi) in xr.iter_mut().zip(xi.iter_mut()).zip(yr).zip(yi) {
            *xr -= lr * yr - li * yi;
            *xi -= lr * yi + li * yr;
        }
    };
    let scale = |xr: &mut [f64], xi: &mut [f64], inv: f64| {
        xr.iter_mut().chain(xi.iter_mut()).for_each(|x| *x *= inv);
    };
    // Forward: L Y = B.
    for i in 0..n {
        let (done_r, rest_r) = re.split_at_mut(i * cols);
        let (done_i, rest_i) = im.split_at_mut(i * cols);
        let (row_r, row_i) = (&mut rest_r[..cols], &mut rest_i[..cols]);
        for (k, (pr, pi)) in done_r
            .chunks_exact(cols)
            .zip(done_i.chunks_exact(cols))
            .enumerate()
        {
            let lik = l[i * n + k];
            update(row_r, row_i, pr, pi, lik.re, lik.im);
        }
        scale(row_r, row_i, 1.0 / l[i * n + i].re);
    }
    // Backward: Lᴴ X = Y.
    for i in (0..n).rev() {
        let (head_r, later_r) = re.split_at_mut((i + 1) * cols);
        let (head_i, later_i) = im.split_at_mut((i + 1) * cols);
        let (row_r, row_i) = (&mut head_r[i * cols..], &mut head_i[i * cols..]);
        for (k, (nr, ni)) in later_r
            .chunks_exact(cols)
            .zip(later_i.chunks_exact(cols))
            .enumerate()
        {
            let lki = l[(i + 1 + k) * n + i];
            update(row_r, row_i, nr, ni, lki.re, -lki.im);
        }
        scale(row_r, row_i, 1.0 / l[i * n + i].re);
    }
    for ((x, r), i) in b.iter_mut().zip(re.iter()).zip(im.iter()) {
        *x = C64::new(*r, *i);
    }
}

/// How far the geometric capacity's branch and bound may go.
#[derive(Debug, Clone, Copy)]
pub struct Search {
    /// Cells per side of the base grid over the area.
    pub base_cells: usize,
    /// The smallest half side a cell is split to.
    pub min_half_m: f64,
    /// Cell evaluations beyond the base grid.
    pub budget: usize,
}

/// How far the UAV reaches from `start` by each slot.
#[derive(Clone, Copy)]
struct Reach {
    start: Xy,
    step_m: f64,
}

impl Reach {
    /// The first slot (1-based) whose reach meets a point or square at `dist` from the start.
    fn slot_of(&self, dist: f64) -> usize {
        ((dist / (self.step_m * (1.0 + 1e-9))).ceil() as usize).max(1)
    }

    /// The distance from the start to the square of centre `c` and half side `half`.
    fn square_dist(&self, c: Xy, half: f64) -> f64 {
        let dx = ((c[0] - self.start[0]).abs() - half).max(0.0);
        let dy = ((c[1] - self.start[1]).abs() - half).max(0.0);
        dx.hypot(dy)
    }
}

/// A base cell: its centre, half side, the centre's warm start and its certificate.
type BaseCell = (Xy, f64, Vec<f64>, PointDof);

/// Pass 1 of [`geometric_capacities`]: every base cell's centre, warm-started along the rows;
/// what the relaxation attains there (lower) gives, per slot, a level that no cell needs to be
/// proven below (non-decreasing in the slot).
fn base_cells_pass(
    solver: &mut DofSolver,
    area_m: f64,
    base_cells: usize,
    reach: Reach,
    n_slots: usize,
) -> (Vec<BaseCell>, Vec<usize>) {
    let (side, start) = (area_m / base_cells as f64, reach.start);
    let mut cells = Vec::with_capacity(base_cells * base_cells);
    let mut attained = vec![0usize; n_slots + 1];
    for i in 0..base_cells {
        for j in 0..base_cells {
            let jj = if i % 2 == 0 { j } else { base_cells - 1 - j };
            let c = [(i as f64 + 0.5) * side, (jj as f64 + 0.5) * side];
            let iters = if cells.is_empty() { 200 } else { 12 };
            let p = solver.point(c, iters);
            let centre_slot = reach.slot_of((c[0] - start[0]).hypot(c[1] - start[1]));
            if centre_slot <= n_slots {
                let low = solver.model.capacity(p.lower);
                attained[centre_slot] = attained[centre_slot].max(low);
            }
            cells.push((c, side / 2.0, solver.lambda().to_vec(), p));
        }
    }
    for n in 1..=n_slots {
        attained[n] = attained[n].max(attained[n - 1]);
    }
    (cells, attained)
}

/// The geometric capacity of every slot: for n = 1..N, an upper bound on how many users can
/// decode together at any UAV position within n·`step_m` of `start` and inside [0, area]².
/// Branch and bound over square cells (docs/MODEL.md): a cell's proven bound is kept when it
/// cannot raise the maximum (it is at most what some reachable point already attains by the
/// slot the cell becomes reachable) or when it equals its centre's own certificate; otherwise
/// the cell is split in four, down to `min_half_m`, worst first, for at most `budget` cell
/// evaluations.
pub fn geometric_capacities(
    model: DofModel,
    area_m: f64,
    start: Xy,
    step_m: f64,
    n_slots: usize,
    search: Search,
) -> Vec<usize> {
    let Search {
        base_cells,
        min_half_m,
        budget,
    } = search;
    let mut solver = DofSolver::new(model);
    let k = solver.model.users.len();
    // Where the start itself lets every user decode, every slot's capacity is K.
    let at_start = solver.point(start, 200);
    if solver.model.capacity(at_start.lower) >= k {
        return vec![k; n_slots];
    }
    let reach = Reach { start, step_m };
    let (slot_of, square_dist) = (|d| reach.slot_of(d), |c, h| reach.square_dist(c, h));
    let (cells, mut attained) = base_cells_pass(&mut solver, area_m, base_cells, reach, n_slots);
    // Pass 2: every cell's proven capacity; then, within `budget` evaluations, the cell of
    // highest capacity that could still be proven lower is split in four, and so on. A cell
    // is kept as it is when its capacity is at most what is already certain by its slot:
    // what some reachable centre attains, or a kept cell's capacity. Every cell keeps a
    // proven capacity at every moment, so stopping anywhere gives a valid bound.
    let mut kept = vec![0usize; n_slots + 1];
    let mut heap = std::collections::BinaryHeap::new();
    let mut budget = budget;
    for (c, half, lam, p) in cells {
        let slot = slot_of(square_dist(c, half));
        if slot <= n_slots {
            let target = attained[slot];
            heap.push(cell_node(&mut solver, c, half, lam, p, slot, target));
        }
    }
    while let Some(node) = heap.pop() {
        let certain = node
            .floor
            .max(attained[node.slot])
            .max(kept[..=node.slot].iter().copied().max().unwrap_or(0));
        if node.cap <= certain || budget < 4 || node.half / 2.0 < min_half_m {
            kept[node.slot] = kept[node.slot].max(node.cap);
            continue;
        }
        let h = node.half / 2.0;
        for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            let cc = [node.c[0] + sx * h, node.c[1] + sy * h];
            solver.set_lambda(&node.lam);
            let pc = solver.point(cc, 2);
            budget -= 1;
            let centre_slot = slot_of((cc[0] - start[0]).hypot(cc[1] - start[1]));
            let low = solver.model.capacity(pc.lower);
            for a in attained.iter_mut().skip(centre_slot) {
                *a = (*a).max(low);
            }
            let lam = solver.lambda().to_vec();
            let slot = slot_of(square_dist(cc, h));
            if slot <= n_slots {
                let target = attained[slot];
                heap.push(cell_node(&mut solver, cc, h, lam, pc, slot, target));
            }
        }
    }
    let mut out = Vec::with_capacity(n_slots);
    let mut best = 0;
    for &c in &kept[1..] {
        best = best.max(c);
        out.push(best);
    }
    out
}

/// A cell's node: its proven capacity, and the floor its own centre sets (the centre attains
/// `p.lower`, so no split can prove the cell below that); `target` is what is already certain
/// by its slot (which is within the episode).
fn cell_node(
    solver: &mut DofSolver,
    c: Xy,
    half: f64,
    lam: Vec<f64>,
    p: PointDof,
    slot: usize,
    target: usize,
) -> Node {
    solver.set_lambda(&lam);
    let floor = solver.model.capacity(p.lower);
    // Below the next threshold the capacity is already at what is certain.
    let enough = (target.max(floor) + 1) as f64 * solver.model.per_user * (1.0 - 1e-12);
    let upper = solver.cell_upper_unless(c, half, enough);
    let cap = solver.model.capacity(upper);
    Node {
        open: cap > floor,
        cap,
        floor,
        slot,
        c,
        half,
        lam,
    }
}

/// A cell of the branch and bound, ordered by how far its proven capacity exceeds what it
/// could be brought down to.
#[derive(Debug)]
struct Node {
    open: bool,
    cap: usize,
    floor: usize,
    slot: usize,
    c: Xy,
    half: f64,
    lam: Vec<f64>,
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Node {
    /// Cells that could still be proven lower first (`open`), the highest capacity
    /// among them first (it sets c[n] for every later slot), then the largest cell, then the
    /// earliest slot, then position: a total order, so the search is the same on every run.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.open
            .cmp(&other.open)
            .then(self.cap.cmp(&other.cap))
            .then(self.half.total_cmp(&other.half))
            .then(other.slot.cmp(&self.slot))
            .then(self.c[0].total_cmp(&other.c[0]))
            .then(self.c[1].total_cmp(&other.c[1]))
    }
}
