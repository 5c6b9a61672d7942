//! The environment of R-SAC (ours, not in the paper; docs/MODEL.md, "R-SAC"): the agent corrects
//! a planner's decision instead of making one — KF-GREEDY's, or KF-LOOKAHEAD's
//! ([`ResidualBase`]). Each slot the planner plans; the observation is
//! the state seen by the planner — global features, then one row per user, padded to a fixed
//! number of rows with absent users marked — and the planner's plan; the action in
//! [−1, 1]^(3 + rows) is a [`Residual`]: a displacement of the planned UAV position (units of
//! v_max δt), a change of the sensing margin (units of [`MARGIN_RESIDUAL_DB`]), then one
//! scheduling priority per user row (units of [`PRIORITY_RESIDUAL_SLOTS`]; padding rows' are
//! ignored). The zero action is the planner.
//!
//! The number of users may change from episode to episode ([`KMix`]), so one policy trains on
//! a mix of K; the rows are a set, and a permutation-invariant network reads them at any K.

use super::isac::{Decision, IsacEnv};
use super::observation::{scale_aoi, scale_coord, scale_db_margin, scale_variance};
use super::{Env, StepOutcome};
use crate::baselines::kf_greedy::{KfGreedy, Plan, PlannerMargins, Residual};
use crate::baselines::kf_lookahead::KfLookahead;
use crate::error::{Error, Result};
use crate::params::{lin_to_db, SystemParams};
use crate::physics::geometry::aod_angles;

/// Global features at the start of an observation.
pub const GLOBAL_FEATURES: usize = 19;
/// Features of one user row; the first is 1 for a present user, 0 for padding.
pub const USER_FEATURES: usize = 10;
/// Actions before the per-user ones: the move residual (x, y) and the margin residual.
pub const GLOBAL_ACTIONS: usize = 3;
/// The margin residual at ±1, dB (the margin lies in the planner's sensing margin,
/// `planner_sensing_margin_db`, ± this).
pub const MARGIN_RESIDUAL_DB: f64 = 3.0;
/// A user's priority residual at ±1, in slots of AoI reduction.
pub const PRIORITY_RESIDUAL_SLOTS: f64 = 3.0;

/// Action length with room for `user_rows` users.
pub fn act_dim(user_rows: usize) -> usize {
    GLOBAL_ACTIONS + user_rows
}
/// Scale of the user count feature (K / this).
const K_SCALE: f64 = 10.0;

/// Observation length with room for `user_rows` users.
pub fn obs_dim(user_rows: usize) -> usize {
    GLOBAL_FEATURES + USER_FEATURES * user_rows
}

/// The residual an action stands for on a plan made with `margins` (components clamped to
/// the box); the action has room for at least K users.
pub fn residual_of_action(
    env: &IsacEnv,
    margins: &PlannerMargins,
    action: &[f32],
) -> Result<Residual> {
    let k = env.params().k_users;
    if action.len() < act_dim(k) {
        return Err(Error::Shape {
            what: "R-SAC action",
            expected: act_dim(k),
            got: action.len(),
        });
    }
    if let Some(i) = action.iter().position(|a| !a.is_finite()) {
        return Err(Error::NonFinite {
            quantity: format!("action component {i}"),
            location: format!("slot {}", env.slots_done()),
        });
    }
    let a = |i: usize| (action[i] as f64).clamp(-1.0, 1.0);
    let step = env.derived().uav_step_max_m;
    Ok(Residual {
        move_m: [a(0) * step, a(1) * step],
        margin_db: margins.planner_sensing_margin_db + a(2) * MARGIN_RESIDUAL_DB,
        priority: (0..k)
            .map(|i| a(GLOBAL_ACTIONS + i) * PRIORITY_RESIDUAL_SLOTS)
            .collect(),
    })
}

/// Writes the observation of `env` with the planner's `plan` into `obs` (length
/// `obs_dim(user_rows)`, `user_rows ≥ K`); rows past K are zero.
pub fn observe(env: &IsacEnv, plan: &Plan, reduction: &[u64], user_rows: usize, obs: &mut [f32]) {
    let (p, dv) = (env.params(), env.derived());
    assert!(user_rows >= p.k_users && obs.len() == obs_dim(user_rows));
    let area = p.area_m;
    let uav = env.uav();
    let kf = env.kf();
    let s = &kf.state;
    let diag = kf.cov_diag();
    let n = env.slots_done() + 1;
    let step = dv.uav_step_max_m;
    let global = [
        scale_coord(uav[0], area),
        scale_coord(uav[1], area),
        scale_coord(s[0], area),
        scale_coord(s[1], area),
        s[2] / p.target_speed_max_mps,
        s[3] / p.target_speed_max_mps,
        scale_db_margin(env.info().snr_p, lin_to_db(dv.snr_th)),
        scale_variance(diag[0]),
        scale_variance(diag[1]),
        scale_variance(diag[2]),
        scale_variance(diag[3]),
        scale_variance(diag.iter().sum()),
        scale_aoi(crate::physics::aoi::mean_aoi(env.aoi())),
        env.slots_done() as f64 / p.n_slots as f64,
        scale_aoi(n.saturating_sub(env.generation()) as f64),
        (plan.uav[0] - uav[0]) / step,
        (plan.uav[1] - uav[1]) / step,
        if plan.senses { 1.0 } else { -1.0 },
        p.k_users as f64 / K_SCALE,
    ];
    debug_assert_eq!(global.len(), GLOBAL_FEATURES);
    obs.iter_mut().for_each(|o| *o = 0.0);
    for (o, g) in obs.iter_mut().zip(global) {
        *o = g as f32;
    }
    let pi = std::f64::consts::PI;
    for (k, user) in env.users().iter().enumerate() {
        let (psi, theta, dist) = aod_angles(uav, p.altitude_m, *user);
        let row = [
            1.0,
            (user[0] - uav[0]) / area,
            (user[1] - uav[1]) / area,
            dist / area,
            psi / pi,
            theta / (pi / 2.0),
            scale_db_margin(env.info().sinr[k], p.gamma_th_db),
            scale_aoi(env.aoi()[k] as f64),
            scale_aoi(reduction[k] as f64),
            if plan.rho_users[k] > 0.0 { 1.0 } else { 0.0 },
        ];
        let at = GLOBAL_FEATURES + k * USER_FEATURES;
        for (o, x) in obs[at..at + USER_FEATURES].iter_mut().zip(row) {
            *o = x as f32;
        }
    }
}

/// The planner whose plan the residual corrects. A correction is planned again with
/// KF-GREEDY's one-slot plan at the displaced position (`KfGreedy::corrected`) whatever the
/// base; the zero residual is the base's own plan.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ResidualBase {
    /// KF-GREEDY's plan (R-SAC as first built).
    #[default]
    KfGreedy,
    /// KF-LOOKAHEAD's plan, with its default settings (the `kf-lookahead` scheme's).
    KfLookahead,
}

impl ResidualBase {
    /// Whether this is the default base, KF-GREEDY (a file leaves the key out then).
    pub fn is_default(&self) -> bool {
        *self == ResidualBase::KfGreedy
    }
}

/// The planner, its plan of the current slot, and the decision buffer: what both the training
/// environment and a trained policy need to act through residuals.
#[derive(Debug, Clone)]
pub struct Corrector {
    planner: KfGreedy,
    /// KF-LOOKAHEAD when it is the base.
    lookahead: Option<KfLookahead>,
    plan: Option<Plan>,
    reduction: Vec<u64>,
    decision: Decision,
}

impl Default for Corrector {
    fn default() -> Self {
        Corrector::new(ResidualBase::KfGreedy, PlannerMargins::default())
    }
}

impl Corrector {
    /// The corrector of `base`'s plans made with `margins`.
    pub fn new(base: ResidualBase, margins: PlannerMargins) -> Self {
        Corrector {
            planner: KfGreedy::new(margins),
            lookahead: (base == ResidualBase::KfLookahead).then(|| {
                KfLookahead::new(crate::baselines::kf_lookahead::LookaheadConfig {
                    margins,
                    ..Default::default()
                })
            }),
            plan: None,
            reduction: Vec::new(),
            decision: Decision::new(0),
        }
    }

    /// The planner whose plans this corrects.
    pub fn base(&self) -> ResidualBase {
        match self.lookahead {
            Some(_) => ResidualBase::KfLookahead,
            None => ResidualBase::KfGreedy,
        }
    }

    /// The margins of its plans.
    pub fn margins(&self) -> &PlannerMargins {
        self.planner.margins()
    }

    /// Plans the next slot of `env` and writes its observation.
    pub fn observe(&mut self, env: &IsacEnv, user_rows: usize, obs: &mut [f32]) {
        let plan = match &mut self.lookahead {
            Some(l) => l.plan(env),
            None => self.planner.plan(env),
        };
        self.reduction = KfGreedy::reductions(env);
        observe(env, &plan, &self.reduction, user_rows, obs);
        self.plan = Some(plan);
    }

    /// The decision of the last observed plan corrected by `action`.
    pub fn decision(&mut self, env: &IsacEnv, action: &[f32]) -> Result<&Decision> {
        let residual = residual_of_action(env, self.planner.margins(), action)?;
        let plan = self.plan.as_ref().ok_or_else(|| {
            Error::param(
                "step",
                env.slots_done(),
                "observe the slot before acting on it",
            )
        })?;
        let corrected = self.planner.corrected(env, plan, &residual);
        if self.decision.logits.len() != env.params().k_users {
            self.decision = Decision::new(env.params().k_users);
        }
        KfGreedy::write_decision(env, &corrected, &mut self.decision);
        Ok(&self.decision)
    }
}

/// How many users each episode has: K drawn uniformly from `lo..=hi` by the episode seed
/// (`lo == hi`: always that K).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KMix {
    /// The fewest users of an episode.
    pub lo: usize,
    /// The most users of an episode.
    pub hi: usize,
}

impl KMix {
    /// K of episode `seed` (a SplitMix64 hash of the seed, so neighbouring seeds differ).
    pub fn k_of(&self, seed: u64) -> usize {
        if self.lo == self.hi {
            return self.lo;
        }
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        self.lo + (z % (self.hi - self.lo + 1) as u64) as usize
    }
}

/// The residual MDP on top of [`IsacEnv`]: observation of [`observe`] with `mix.hi` rows,
/// action of [`residual_of_action`] on the base planner's plan, the ISAC reward.
#[derive(Debug, Clone)]
pub struct ResidualEnv {
    params: SystemParams,
    mix: KMix,
    env: IsacEnv,
    corrector: Corrector,
}

impl ResidualEnv {
    /// The environment of `params`, its K drawn per episode from `mix` (None: `params.k_users`).
    /// Every K of the mix is validated here.
    pub fn new(params: SystemParams, mix: Option<KMix>) -> Result<Self> {
        let mix = mix.unwrap_or(KMix {
            lo: params.k_users,
            hi: params.k_users,
        });
        if mix.lo == 0 || mix.lo > mix.hi {
            return Err(Error::param(
                "k_users_train",
                format!("[{}, {}]", mix.lo, mix.hi),
                "must be [lo, hi] with 1 <= lo <= hi",
            ));
        }
        if mix.lo != mix.hi && params.users_m.is_some() {
            return Err(Error::param(
                "k_users_train",
                format!("[{}, {}]", mix.lo, mix.hi),
                "a mix of K needs drawn user positions (users_m is set)",
            ));
        }
        for k in mix.lo..=mix.hi {
            IsacEnv::new(SystemParams {
                k_users: k,
                ..params.clone()
            })?;
        }
        let env = IsacEnv::new(SystemParams {
            k_users: mix.hi,
            ..params.clone()
        })?;
        Ok(ResidualEnv {
            params,
            mix,
            env,
            corrector: Corrector::default(),
        })
    }

    /// This environment with the residual correcting `base`'s plans made with `margins`.
    pub fn correcting(mut self, base: ResidualBase, margins: PlannerMargins) -> Self {
        self.corrector = Corrector::new(base, margins);
        self
    }

    /// The ISAC environment of the current episode.
    pub fn isac(&self) -> &IsacEnv {
        &self.env
    }
}

impl Env for ResidualEnv {
    fn obs_dim(&self) -> usize {
        obs_dim(self.mix.hi)
    }
    fn act_dim(&self) -> usize {
        act_dim(self.mix.hi)
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        let k = self.mix.k_of(seed);
        if self.env.params().k_users != k {
            self.env = IsacEnv::new(SystemParams {
                k_users: k,
                ..self.params.clone()
            })
            .expect("every K of the mix was validated in new");
        }
        self.env.reset_episode(seed);
        self.corrector.observe(&self.env, self.mix.hi, obs);
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome> {
        let d = self.corrector.decision(&self.env, action)?;
        let out = self.env.step_decision(d)?;
        // Also after the last slot: a time limit bootstraps from this observation.
        self.corrector.observe(&self.env, self.mix.hi, obs);
        Ok(out)
    }
}
