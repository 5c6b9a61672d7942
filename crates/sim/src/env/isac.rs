//! The UAV-ISAC environment: one slot of Section II per step, driven either by the agent's
//! action in [−1, 1]^{K+4} (Section III-B) or directly by a [`Decision`] (the baselines).
//!
//! Slot i (0-based; the paper's n = i + 1) runs: UAV move (C2) → KF predict → scheduling and
//! power shares (III-C.1) → channels → sensing beam toward the prediction and RZF user beams
//! (III-C.2) → SINR → radar SNR → measurement and gated KF update → AoI. Buffers are
//! allocated once in [`IsacEnv::new`]; a step allocates nothing.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::links::UserLinks;
use super::observation::{
    obs_dim, observation_features, scale_aoi, scale_coord, scale_db_margin, scale_variance,
    Quantity,
};
use super::{Env, StepOutcome};
use crate::beamforming::power::{power_shares, schedule};
use crate::env::scenario::{episode_rng, Scenario, STREAM_FADING, STREAM_MEASUREMENT, STREAM_RCS};
use crate::error::{Error, Result};
use crate::params::{lin_to_db, Derived, SystemParams};
use crate::physics::aoi::AoiTracker;
use crate::physics::geometry::{aod_angles, steering_vector};
use crate::physics::kalman::KalmanFilter;
use crate::physics::radar::{array_factor_gain, measurement_variance_m2, received_power_w, snr_p};
use crate::physics::{norm2, Xy, C64};

/// A slot's control in physical units: the output of Section III-B's action after mapping.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// Δp_u, requested UAV displacement (clipped to ‖Δp‖ ≤ v_max δt).
    pub dp_m: Xy,
    /// ℓ_T, the sensing beam's logit.
    pub logit_target: f64,
    /// ℓ_k, the users' logits.
    pub logits: Vec<f64>,
    /// τ, the scheduling threshold.
    pub tau: f64,
}

impl Decision {
    /// The zero decision for `k_users` users.
    pub fn new(k_users: usize) -> Self {
        Decision {
            dp_m: [0.0, 0.0],
            logit_target: 0.0,
            logits: vec![0.0; k_users],
            tau: 0.0,
        }
    }
}

/// Everything observable about the last slot (Gymnasium's `info`).
#[derive(Debug, Clone, PartialEq)]
pub struct SlotInfo {
    /// 0-based index of the slot (the paper's n − 1).
    pub slot: usize,
    /// The UAV's position after the slot's move (m).
    pub uav_m: Xy,
    /// The target's true position in the slot (m).
    pub target_m: Xy,
    /// The position the sensing beam was steered at (KF prediction for the slot).
    pub beam_m: Xy,
    /// ρ_T, the sensing beam's power share.
    pub rho_target: f64,
    /// ρ_k, each user's power share (0 when not served).
    pub rho_users: Vec<f64>,
    /// Whether each user was scheduled.
    pub scheduled: Vec<bool>,
    /// Γ_k, linear.
    pub sinr: Vec<f64>,
    /// G_AF toward the true target.
    pub g_af: f64,
    /// P_r, watts.
    pub p_r_w: f64,
    /// SNR_p, linear.
    pub snr_p: f64,
    /// SNR_p ≥ SNR_th: the measurement was used and a state generated.
    pub sensed: bool,
    /// Δ_k[n].
    pub aoi: Vec<u32>,
    /// Δ̄[n].
    pub mean_aoi: f64,
    /// KF posterior [x, y, v_x, v_y] after the slot.
    pub kf_state: [f64; 4],
    /// The radar measurement z drawn in the slot.
    pub meas_m: Xy,
}

impl SlotInfo {
    fn new(k: usize) -> Self {
        SlotInfo {
            slot: 0,
            uav_m: [0.0; 2],
            target_m: [0.0; 2],
            beam_m: [0.0; 2],
            rho_target: 0.0,
            rho_users: vec![0.0; k],
            scheduled: vec![false; k],
            sinr: vec![0.0; k],
            g_af: 0.0,
            p_r_w: 0.0,
            snr_p: 0.0,
            sensed: false,
            aoi: vec![0; k],
            mean_aoi: 0.0,
            kf_state: [0.0; 4],
            meas_m: [0.0; 2],
        }
    }
}

/// The UAV-ISAC MDP. `Send + Clone`, no global state.
#[derive(Debug, Clone)]
pub struct IsacEnv {
    params: SystemParams,
    derived: Derived,
    scenario: Scenario,
    meas_rng: ChaCha8Rng,
    /// Model uncertainty: the users' scattered channel parts and the target's RCS per slot
    /// (drawn only when `rician_k_db` / `rcs_swerling` ask for them).
    fading_rng: ChaCha8Rng,
    rcs_rng: ChaCha8Rng,
    uav: Xy,
    kf: KalmanFilter,
    aoi: AoiTracker,
    /// Slots completed in this episode.
    slot: usize,
    /// Channels, user beams and (distance, ψ, ϑ) per user from the UAV's current position.
    links: UserLinks,
    v_target: Vec<C64>,
    a_target: Vec<C64>,
    scratch: Decision,
    info: SlotInfo,
}

impl IsacEnv {
    /// Validates `params` and allocates every buffer. Call [`IsacEnv::reset_episode`] (or
    /// [`Env::reset`]) before stepping.
    pub fn new(params: SystemParams) -> Result<Self> {
        params.validate()?;
        let derived = params.derived();
        let (k, m) = (params.k_users, derived.m_elems);
        let mut scenario = Scenario::empty(&params);
        scenario.generate(&params, &derived, 0);
        let kf = KalmanFilter::new(
            scenario.kf_state,
            scenario.kf_cov,
            params.slot_s,
            params.q0_sq,
        );
        let zero = C64::new(0.0, 0.0);
        let mut env = IsacEnv {
            meas_rng: episode_rng(0, STREAM_MEASUREMENT),
            fading_rng: episode_rng(0, STREAM_FADING),
            rcs_rng: episode_rng(0, STREAM_RCS),
            uav: scenario.uav_start,
            kf,
            aoi: AoiTracker::new(k),
            slot: 0,
            links: UserLinks::new(k, m),
            v_target: vec![zero; m],
            a_target: vec![zero; m],
            scratch: Decision::new(k),
            info: SlotInfo::new(k),
            scenario,
            derived,
            params,
        };
        env.reset_episode(0);
        Ok(env)
    }

    /// Starts episode `seed`: layout, target path, UAV start and KF prior from the seed.
    pub fn reset_episode(&mut self, seed: u64) {
        self.scenario.generate(&self.params, &self.derived, seed);
        self.meas_rng = episode_rng(seed, STREAM_MEASUREMENT);
        self.fading_rng = episode_rng(seed, STREAM_FADING);
        self.rcs_rng = episode_rng(seed, STREAM_RCS);
        self.uav = self.scenario.uav_start;
        self.kf = KalmanFilter::new(
            self.scenario.kf_state,
            self.scenario.kf_cov,
            self.params.slot_s,
            self.params.q0_sq,
        );
        if self.params.kf_matched_process_noise && self.params.target_accel_std_mps2 > 0.0 {
            self.kf
                .add_white_acceleration(self.params.target_accel_std_mps2, self.params.slot_s);
        }
        self.aoi.reset();
        self.slot = 0;
        self.info = SlotInfo::new(self.params.k_users);
        self.info.uav_m = self.uav;
        self.info.target_m = self.scenario.target[0];
        self.info.kf_state = self.kf.state.into();
        self.update_geometry();
    }

    /// The system parameters of the environment.
    pub fn params(&self) -> &SystemParams {
        &self.params
    }
    /// The quantities derived from the parameters.
    pub fn derived(&self) -> &Derived {
        &self.derived
    }
    /// The last slot's info (after reset: the initial positions, nothing else set).
    pub fn info(&self) -> &SlotInfo {
        &self.info
    }
    /// The UAV's current position (m).
    pub fn uav(&self) -> Xy {
        self.uav
    }
    /// The users' positions (m).
    pub fn users(&self) -> &[Xy] {
        &self.scenario.users
    }
    /// The target's true position in every slot of the episode (m).
    pub fn target_path(&self) -> &[Xy] {
        &self.scenario.target
    }
    /// Each user's current AoI Δ_k (slots).
    pub fn aoi(&self) -> &[u32] {
        &self.aoi.aoi
    }
    /// g, the slot (1-based) of the last reliable measurement: what a user decoding in the
    /// next slot receives is that old (Eq. aoi_update).
    pub fn generation(&self) -> usize {
        self.aoi.generation
    }
    /// Time-averaged AoI Δ̄ of the slots so far.
    pub fn time_average_aoi(&self) -> f64 {
        self.aoi.time_average()
    }
    /// The Kalman filter tracking the target.
    pub fn kf(&self) -> &KalmanFilter {
        &self.kf
    }
    /// Slots completed in this episode.
    pub fn slots_done(&self) -> usize {
        self.slot
    }
    /// Whether the episode's N slots are done.
    pub fn done(&self) -> bool {
        self.slot >= self.params.n_slots
    }
    /// Where the KF will predict the target in the next slot (the sensing beam's aim).
    pub fn next_beam_position(&self) -> Xy {
        if self.slot == 0 {
            self.kf.position()
        } else {
            self.kf.predicted_position()
        }
    }

    /// Maps an action in [−1, 1]^{K+4} to a [`Decision`] (docs/MODEL.md, "Action"):
    /// [Δp_x, Δp_y] · v_max δt, ℓ_T, ℓ_1..ℓ_K and τ times `logit_scale`.
    pub fn action_to_decision(&self, action: &[f32], out: &mut Decision) -> Result<()> {
        let k = self.params.k_users;
        if action.len() != k + 4 {
            return Err(Error::Shape {
                what: "ISAC action",
                expected: k + 4,
                got: action.len(),
            });
        }
        if let Some(i) = action.iter().position(|a| !a.is_finite()) {
            return Err(Error::NonFinite {
                quantity: format!("action component {i}"),
                location: format!("slot {}", self.slot),
            });
        }
        let a = |i: usize| (action[i] as f64).clamp(-1.0, 1.0);
        let (step, scale) = (self.derived.uav_step_max_m, self.params.logit_scale);
        out.dp_m = [a(0) * step, a(1) * step];
        out.logit_target = a(2) * scale;
        for (i, l) in out.logits.iter_mut().enumerate() {
            *l = a(3 + i) * scale;
        }
        out.tau = a(k + 3) * scale;
        Ok(())
    }

    /// The action of the agents' box [−1, 1]^(K+4) nearest to decision `d`: the move in units
    /// of v_max δt, and ℓ_T, ℓ_k, τ shifted by one constant so that the largest finite logit is
    /// +`logit_scale` (a common shift changes neither the softmax shares nor the scheduling
    /// set), then in units of `logit_scale`, clamped. What the box cannot hold is lost: shares
    /// below e^(−2·logit_scale) of the largest, and the line between served and unserved users
    /// when the smallest served logit falls below the box. `action_to_decision` of the result is
    /// the decision the agents' parametrisation gives.
    pub fn decision_to_action(&self, d: &Decision, action: &mut [f32]) -> Result<()> {
        let k = self.params.k_users;
        if action.len() != k + 4 || d.logits.len() != k {
            return Err(Error::Shape {
                what: "ISAC action",
                expected: k + 4,
                got: action.len(),
            });
        }
        let (step, scale) = (self.derived.uav_step_max_m, self.params.logit_scale);
        let logits = d.logits.iter().chain([&d.logit_target]).copied();
        let max = logits
            .filter(|l| l.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        let shift = if max.is_finite() { scale - max } else { 0.0 };
        let unit = |x: f64, u: f64| {
            let v = x / u;
            // −∞ (a user left out) sits at the box's lower edge; NaN cannot come from a policy.
            (if v.is_nan() { 0.0 } else { v.clamp(-1.0, 1.0) }) as f32
        };
        action[0] = unit(d.dp_m[0], step);
        action[1] = unit(d.dp_m[1], step);
        action[2] = unit(d.logit_target + shift, scale);
        for (a, l) in action[3..3 + k].iter_mut().zip(&d.logits) {
            *a = unit(l + shift, scale);
        }
        action[k + 3] = unit(d.tau + shift, scale);
        Ok(())
    }

    /// Where a requested displacement `dp_m` takes the UAV: clipped to ‖Δp‖ ≤ v_max δt
    /// (constraint C2), then to the area.
    pub fn moved_uav(&self, dp_m: Xy) -> Xy {
        let (p, dv) = (&self.params, &self.derived);
        let mut dp = dp_m;
        let len = norm2(dp);
        if len > dv.uav_step_max_m {
            dp = [
                dp[0] * dv.uav_step_max_m / len,
                dp[1] * dv.uav_step_max_m / len,
            ];
        }
        [
            (self.uav[0] + dp[0]).clamp(0.0, p.area_m),
            (self.uav[1] + dp[1]).clamp(0.0, p.area_m),
        ]
    }

    /// Slot `i`'s radar toward the true target (Eqs. received power, SNRp, meas_z and the SNR
    /// gate), the filter updated when it senses; the true target and the measurement.
    fn sense(&mut self, i: usize) -> (Xy, Xy) {
        let (p, dv, info) = (&self.params, &self.derived, &mut self.info);
        let target = self.scenario.target[i];
        let (psi, theta, dist) = aod_angles(self.uav, p.altitude_m, target);
        steering_vector(psi, theta, p.mx, p.my, &mut self.a_target);
        info.g_af = array_factor_gain(&self.a_target, &self.v_target);
        // Swerling I: the slot's RCS is exponential with mean σ_T (planners keep σ_T).
        let rcs_m2 = if p.rcs_swerling == 1 {
            p.rcs_m2 * self.rcs_rng.sample::<f64, _>(rand_distr::Exp1)
        } else {
            p.rcs_m2
        };
        info.p_r_w = received_power_w(
            info.rho_target * dv.p_max_w,
            dv.g_elem,
            info.g_af,
            dv.wavelength_m,
            rcs_m2,
            dist,
        );
        info.snr_p = snr_p(info.p_r_w, p.n_pulses, dv.radar_noise_w);

        // Eq. (meas_z) and the SNR gate. Both normals are drawn every slot so the noise of
        // slot i is the same whatever the policy did.
        let r = measurement_variance_m2(dv.sigma0_m, info.snr_p, p.snr_eps);
        let (e0, e1): (f64, f64) = (
            self.meas_rng.sample(StandardNormal),
            self.meas_rng.sample(StandardNormal),
        );
        let z = [target[0] + r.sqrt() * e0, target[1] + r.sqrt() * e1];
        info.sensed = info.snr_p >= dv.snr_th;
        if info.sensed {
            self.kf.update(z, r);
        }

        (target, z)
    }

    /// Runs one slot under `d` (see the module doc for the order). Returns r[n] = −Δ̄[n].
    pub fn step_decision(&mut self, d: &Decision) -> Result<StepOutcome> {
        let p = &self.params;
        let dv = &self.derived;
        let (k_users, m) = (p.k_users, dv.m_elems);
        if self.slot >= p.n_slots {
            return Err(Error::param(
                "step",
                self.slot,
                "episode has ended: call reset first",
            ));
        }
        if d.logits.len() != k_users {
            return Err(Error::Shape {
                what: "decision logits",
                expected: k_users,
                got: d.logits.len(),
            });
        }
        let i = self.slot;

        self.uav = self.moved_uav(d.dp_m);

        if i > 0 {
            self.kf.predict();
        }
        let beam = self.kf.position();

        let info = &mut self.info;
        let n_sched = schedule(&d.logits, d.tau, &mut info.scheduled);
        info.rho_target = power_shares(
            d.logit_target,
            &d.logits,
            &info.scheduled,
            &mut info.rho_users,
        );

        // Channels at the new position (also the observation's user geometry).
        self.links.channels(p, dv, &self.scenario.users, self.uav);

        // Eq. (v_target): unit-norm steering toward the KF prediction.
        let (psi, theta, _) = aod_angles(self.uav, p.altitude_m, beam);
        steering_vector(psi, theta, p.mx, p.my, &mut self.v_target);
        let inv_sqrt_m = 1.0 / (m as f64).sqrt();
        self.v_target.iter_mut().for_each(|x| *x *= inv_sqrt_m);

        // RZF directions and Eq. (beam_decompose).
        self.links
            .directions(p, dv, &info.scheduled, n_sched, &info.rho_users);
        self.links
            .beams_and_sinr(dv, &info.rho_users, &mut info.sinr);
        // Rician channels: the beams were formed on the channels' means; the SINR is realised
        // on the faded channels.
        self.links
            .faded_sinr(dv, &mut self.fading_rng, &mut info.sinr);

        let (target, z) = self.sense(i);
        let info = &mut self.info;
        let gamma_th = self.derived.gamma_th;
        let sinr_now = &info.sinr;
        info.mean_aoi = self
            .aoi
            .step(i + 1, info.sensed, |k| sinr_now[k] >= gamma_th);
        info.aoi.copy_from_slice(&self.aoi.aoi);
        info.slot = i;
        info.uav_m = self.uav;
        info.target_m = target;
        info.beam_m = beam;
        info.kf_state = self.kf.state.into();
        info.meas_m = z;
        self.slot += 1;
        Ok(StepOutcome {
            reward: -info.mean_aoi,
            terminated: self.slot == self.params.n_slots,
            truncated: false,
        })
    }

    /// EIRP toward ground point `p` from the last slot's beams (docs/MODEL.md, "EIRP"):
    /// G_elem Σ_i |aᴴ(ψ_p, ϑ_p) w_i|² over the sensing beam and the user beams, in watts —
    /// the waveforms are mutually orthogonal, so their powers add.
    pub fn eirp_w(&self, p: Xy) -> f64 {
        let (m, prm) = (self.derived.m_elems, &self.params);
        let (psi, theta, _) = aod_angles(self.uav, prm.altitude_m, p);
        let mut a = vec![C64::new(0.0, 0.0); m];
        steering_vector(psi, theta, prm.mx, prm.my, &mut a);
        let target = crate::physics::geometry::inner(&a, &self.v_target).norm_sqr()
            * self.info.rho_target
            * self.derived.p_max_w;
        let users: f64 = (0..prm.k_users)
            .map(|k| {
                crate::physics::geometry::inner(&a, &self.links.w[k * m..(k + 1) * m]).norm_sqr()
            })
            .sum();
        self.derived.g_elem * (target + users)
    }

    fn update_geometry(&mut self) {
        for (k, user) in self.scenario.users.iter().enumerate() {
            let (psi, theta, dist) = aod_angles(self.uav, self.params.altitude_m, *user);
            self.links.geometry[k] = [dist, psi, theta];
        }
    }

    /// Writes s[n], Eq. (state_vec), with the scalings of docs/MODEL.md.
    pub fn observe(&self, obs: &mut [f32]) {
        let diag = self.kf.cov_diag();
        for (part, f) in observation_features(self.params.k_users) {
            for i in 0..part.count {
                obs[part.start + i * part.stride] = self.feature_value(f.quantity, i, &diag) as f32;
            }
        }
    }

    /// Entry `i` of a feature (user `i` for a per-user one); `diag` is the KF covariance's
    /// diagonal.
    fn feature_value(&self, q: Quantity, i: usize, diag: &[f64; 4]) -> f64 {
        let p = &self.params;
        let (area, pi) = (p.area_m, std::f64::consts::PI);
        let s = &self.kf.state;
        match q {
            Quantity::UavXy => scale_coord(self.uav[i], area),
            Quantity::UserDistance => self.links.geometry[i][0] / area,
            Quantity::UserAzimuth => self.links.geometry[i][1] / pi,
            Quantity::UserElevation => self.links.geometry[i][2] / (pi / 2.0),
            Quantity::UserSinrMargin => scale_db_margin(self.info.sinr[i], p.gamma_th_db),
            Quantity::UserAoi => scale_aoi(self.aoi.aoi[i] as f64),
            Quantity::KfXy => scale_coord(s[i], area),
            Quantity::KfVelocity => s[2 + i] / p.target_speed_max_mps,
            Quantity::SnrPMargin => {
                scale_db_margin(self.info.snr_p, lin_to_db(self.derived.snr_th))
            }
            Quantity::KfVariance => scale_variance(diag[i]),
            Quantity::KfVarianceTotal => scale_variance(diag.iter().sum()),
            Quantity::MeanAoi => scale_aoi(crate::physics::aoi::mean_aoi(&self.aoi.aoi)),
            Quantity::SlotFraction => self.slot as f64 / p.n_slots as f64,
        }
    }

    /// The bounds of each observation feature, in [`IsacEnv::observe`]'s order
    /// ([`super::observation::FEATURES`]).
    pub fn observation_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        super::observation::observation_bounds(&self.params)
    }

    /// Gymnasium-style `reset(seed) -> obs`.
    pub fn reset_vec(&mut self, seed: u64) -> Vec<f32> {
        let mut obs = vec![0.0; self.obs_dim()];
        Env::reset(self, seed, &mut obs);
        obs
    }

    /// Gymnasium-style `step(action) -> (obs, reward, terminated, truncated, info)`.
    pub fn step_vec(&mut self, action: &[f32]) -> Result<(Vec<f32>, f64, bool, bool, &SlotInfo)> {
        let mut obs = vec![0.0; self.obs_dim()];
        let out = Env::step(self, action, &mut obs)?;
        Ok((obs, out.reward, out.terminated, out.truncated, &self.info))
    }
}

impl Env for IsacEnv {
    fn obs_dim(&self) -> usize {
        obs_dim(self.params.k_users)
    }
    fn act_dim(&self) -> usize {
        self.params.k_users + 4
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        self.reset_episode(seed);
        self.observe(obs);
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome> {
        let mut d = std::mem::replace(&mut self.scratch, Decision::new(0));
        let out = self
            .action_to_decision(action, &mut d)
            .and_then(|_| self.step_decision(&d));
        self.scratch = d;
        let out = out?;
        self.observe(obs);
        Ok(out)
    }
}
