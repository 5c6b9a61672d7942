//! Episode scenario of Section IV-A: user layout, the target's perturbed drift trajectory, the
//! UAV's start and the Kalman filter's initial state, all drawn from one episode seed.
//!
//! Each random quantity has its own ChaCha stream of the episode seed, so the layout and the
//! target path of seed s are the same for every scheme and whatever the policy does.

use nalgebra::{Matrix4, Vector4};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::params::{Derived, KfInit, SystemParams};
use crate::physics::{norm2, Xy};

/// Stream ids of the episode seed (see module doc).
pub const STREAM_LAYOUT: u64 = 0;
/// The target's path.
pub const STREAM_TARGET: u64 = 1;
/// The UAV's start.
pub const STREAM_START: u64 = 2;
/// The radar's measurement noise.
pub const STREAM_MEASUREMENT: u64 = 3;
/// Model uncertainty (docs/MODEL.md, "Model uncertainty"): the target's acceleration, the
/// users' scattered channel parts and the target's RCS, each drawn only when its parameter
/// departs from the paper, on a stream of its own so the paper's quantities stay the same.
pub const STREAM_TARGET_ACCEL: u64 = 4;
/// The users' scattered channel parts (Rician fading).
pub const STREAM_FADING: u64 = 5;
/// The target's RCS (Swerling I).
pub const STREAM_RCS: u64 = 6;

/// The RNG of stream `stream` of episode `seed`.
pub fn episode_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// K user positions uniform on [0, area]² (Section IV-A).
pub fn uniform_layout(k_users: usize, area_m: f64, rng: &mut impl Rng, out: &mut Vec<Xy>) {
    out.clear();
    out.extend((0..k_users).map(|_| [rng.random::<f64>() * area_m, rng.random::<f64>() * area_m]));
}

/// Target trajectory of Section IV-A: N positions, p[0] = p_0, and for the move from slot i
/// (S = N−1−i moves left) p[i+1] = p[i] + d + ω with the drift d = (p_N − p[i]) / S.
///
/// The perturbation ω is uniform on the disc of radius V_max^T δt − ‖d‖ while S ≥ 2 and zero on
/// the last move, which keeps the speed ≤ V_max^T for every direction of ω, keeps the end point
/// reachable, and reaches it exactly. When the end point is out of reach (‖d‖ > V_max^T δt, as
/// for the default p_0 → p_N in 59 s at 15 m/s), the target moves straight toward p_N at
/// V_max^T: the speed cap is kept and the terminal point is not reached. docs/MODEL.md explains
/// both departures from the paper's formulas.
///
/// With `accel_step_std_m` > 0 (σ_a δt², model uncertainty) the target also carries a velocity
/// deviation that integrates white-noise acceleration, u ← u + σ_a δt² ξ with ξ ~ N(0, I₂)
/// from `accel_rng`; the move is d + ω + u, shortened to V_max^T δt when longer and kept in
/// [0, `area_m`]². At 0 the path is the paper's, bit for bit.
#[allow(clippy::too_many_arguments)]
pub fn target_trajectory(
    start: Xy,
    end: Xy,
    n_slots: usize,
    step_max_m: f64,
    rng: &mut impl Rng,
    accel_step_std_m: f64,
    accel_rng: &mut impl Rng,
    area_m: f64,
    out: &mut Vec<Xy>,
) {
    out.clear();
    out.push(start);
    let mut p = start;
    let devs = velocity_deviations(n_slots - 1, accel_step_std_m, accel_rng);
    for i in 0..n_slots - 1 {
        let moves_left = (n_slots - 1 - i) as f64;
        let mut d = [(end[0] - p[0]) / moves_left, (end[1] - p[1]) / moves_left];
        let dn = norm2(d);
        // Drawn on every move, used or not, so one seed gives one path prefix.
        let (u, phi): (f64, f64) = (rng.random(), rng.random::<f64>() * std::f64::consts::TAU);
        let mut omega = [0.0, 0.0];
        if dn > step_max_m {
            d = [d[0] * step_max_m / dn, d[1] * step_max_m / dn];
        } else if moves_left >= 2.0 {
            let r = (step_max_m - dn) * u.sqrt();
            omega = [r * phi.cos(), r * phi.sin()];
        }
        if let Some(dev) = devs.get(i) {
            let mut step = [d[0] + omega[0] + dev[0], d[1] + omega[1] + dev[1]];
            let len = norm2(step);
            if len > step_max_m {
                step = [step[0] * step_max_m / len, step[1] * step_max_m / len];
            }
            p = [
                (p[0] + step[0]).clamp(0.0, area_m),
                (p[1] + step[1]).clamp(0.0, area_m),
            ];
        } else {
            p = [p[0] + d[0] + omega[0], p[1] + d[1] + omega[1]];
        }
        out.push(p);
    }
}

/// The target's velocity deviation u (metres per slot) on each of `moves` moves: a random walk
/// u ← u + `accel_step_std_m` ξ, ξ ~ N(0, I₂), from `rng` (white-noise acceleration; model
/// uncertainty). Empty when `accel_step_std_m` is 0: the paper's path.
pub fn velocity_deviations(moves: usize, accel_step_std_m: f64, rng: &mut impl Rng) -> Vec<Xy> {
    if accel_step_std_m <= 0.0 {
        return Vec::new();
    }
    let mut u = [0.0, 0.0];
    (0..moves)
        .map(|_| {
            for v in &mut u {
                *v += accel_step_std_m * rng.sample::<f64, _>(StandardNormal);
            }
            u
        })
        .collect()
}

/// Whether the end point is reachable from the start within N−1 moves at V_max^T.
pub fn target_path_feasible(params: &SystemParams) -> bool {
    let d = [
        params.target_end_m[0] - params.target_start_m[0],
        params.target_end_m[1] - params.target_start_m[1],
    ];
    norm2(d) <= (params.n_slots - 1) as f64 * params.target_speed_max_mps * params.slot_s + 1e-9
}

/// The UAV's start, p_u[0] = p_0 + N(0, σ² I₂) (Section IV-A), kept inside the area.
pub fn uav_start(params: &SystemParams, rng: &mut impl Rng) -> Xy {
    let s = params.uav_start_std_m;
    let dx: f64 = rng.sample(StandardNormal);
    let dy: f64 = rng.sample(StandardNormal);
    [
        (params.target_start_m[0] + s * dx).clamp(0.0, params.area_m),
        (params.target_start_m[1] + s * dy).clamp(0.0, params.area_m),
    ]
}

/// The Kalman filter's prior for the first slot (docs/MODEL.md, "KF initial state").
/// Locked: truth plus an error drawn from the stated covariance diag(σ_p², σ_p², σ_v², σ_v²),
/// velocity = the target's first displacement / δt. Cold: position known to σ_p, velocity
/// zero with variance (V_max^T)².
pub fn kf_prior(
    params: &SystemParams,
    target: &[Xy],
    rng: &mut impl Rng,
) -> (Vector4<f64>, Matrix4<f64>) {
    let p0 = target[0];
    let sp = params.kf_init_pos_std_m;
    match params.kf_init {
        KfInit::Locked => {
            let sv = params.kf_init_vel_std_mps;
            let v = [
                (target[1][0] - p0[0]) / params.slot_s,
                (target[1][1] - p0[1]) / params.slot_s,
            ];
            let e: [f64; 4] = std::array::from_fn(|_| rng.sample(StandardNormal));
            let state = Vector4::new(
                p0[0] + sp * e[0],
                p0[1] + sp * e[1],
                v[0] + sv * e[2],
                v[1] + sv * e[3],
            );
            (
                state,
                Matrix4::from_diagonal(&Vector4::new(sp * sp, sp * sp, sv * sv, sv * sv)),
            )
        }
        KfInit::Cold => {
            let vv = params.target_speed_max_mps.powi(2);
            let state = Vector4::new(p0[0], p0[1], 0.0, 0.0);
            (
                state,
                Matrix4::from_diagonal(&Vector4::new(sp * sp, sp * sp, vv, vv)),
            )
        }
    }
}

/// Everything an episode needs that does not depend on the policy.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The users' positions (m).
    pub users: Vec<Xy>,
    /// The target's true position in every slot (m).
    pub target: Vec<Xy>,
    /// The UAV's start (m).
    pub uav_start: Xy,
    /// The Kalman filter's initial state (x, y, v_x, v_y).
    pub kf_state: Vector4<f64>,
    /// The Kalman filter's initial covariance.
    pub kf_cov: Matrix4<f64>,
}

impl Scenario {
    /// An empty scenario whose buffers [`Scenario::generate`] fills.
    pub fn empty(params: &SystemParams) -> Self {
        Scenario {
            users: Vec::with_capacity(params.k_users),
            target: Vec::with_capacity(params.n_slots),
            uav_start: [0.0, 0.0],
            kf_state: Vector4::zeros(),
            kf_cov: Matrix4::identity(),
        }
    }

    /// Draws the scenario of episode `seed` into `self`, reusing its buffers.
    pub fn generate(&mut self, params: &SystemParams, derived: &Derived, seed: u64) {
        match &params.users_m {
            Some(fixed) => {
                self.users.clear();
                self.users.extend_from_slice(fixed);
            }
            None => uniform_layout(
                params.k_users,
                params.area_m,
                &mut episode_rng(seed, STREAM_LAYOUT),
                &mut self.users,
            ),
        }
        target_trajectory(
            params.target_start_m,
            params.target_end_m,
            params.n_slots,
            derived.target_step_max_m,
            &mut episode_rng(seed, STREAM_TARGET),
            params.target_accel_std_mps2 * params.slot_s * params.slot_s,
            &mut episode_rng(seed, STREAM_TARGET_ACCEL),
            params.area_m,
            &mut self.target,
        );
        let mut rng = episode_rng(seed, STREAM_START);
        self.uav_start = uav_start(params, &mut rng);
        let (s, c) = kf_prior(params, &self.target, &mut rng);
        self.kf_state = s;
        self.kf_cov = c;
    }
}
