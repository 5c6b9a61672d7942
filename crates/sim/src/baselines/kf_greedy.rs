//! KF-GREEDY (ours, not in the paper): a deterministic one-slot planner on the agent's
//! observation plus one quantity the observation lacks, g, the slot of the last reliable
//! measurement (`IsacEnv::generation`), which sets the AoI reduction of a delivery; never the
//! true target. Its decisions use the full decision space: shares as exact log-shares
//! (ln 10⁻⁹ for a radar it does not need, −∞ for users it does not serve), which the agents'
//! clamped action (|ℓ|, |τ| ≤ `logit_scale`) cannot express (docs/MODEL.md, "Baselines").
//!
//! Each slot it tries a small set of UAV moves within v_max δt (docs/MODEL.md, "KF-GREEDY").
//! For each it gives the sensing beam the share that meets SNR_th at the predicted target with
//! a margin (the beam is steered there; the true target is off by the KF's error), then adds
//! users in order of the AoI reduction that serving them brings, keeping a user only while the
//! minimum RZF powers that give every served user Γ_k ≥ Γ_th fit into the rest. The users'
//! SINR is computed exactly as the slot will compute it (`UserLinks`): line-of-sight channels
//! are functions of observed positions. It picks the move that senses, then the largest AoI
//! reduction, then the least power; the users then share all the power the radar leaves.

use serde::{Deserialize, Serialize};

use super::Policy;
use crate::env::links::UserLinks;
use crate::env::{Decision, IsacEnv};
use crate::error::{Error, Result};
use crate::params::{db_to_lin, Derived, SystemParams};
use crate::physics::radar::{received_power_w, snr_p};
use crate::physics::Xy;

/// Margin on SNR_th at the predicted target, dB, by default (`planner_sensing_margin_db`):
/// covers the array-gain and range loss toward the true target, which is off the prediction
/// by the KF's error.
pub const SENSING_MARGIN_DB: f64 = 3.0;

/// The planners' margins: KF-GREEDY's, and so those of KF-LOOKAHEAD, KF-SEARCH and R-SAC,
/// which plan with it. Settings of those schemes; the keys keep the names they had as system
/// parameters, so sweep files and `--set` read as before.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerMargins {
    /// Margin on Γ_th for the users it serves, dB (0, the default: exactly Γ_th, which the
    /// paper's exact channels allow; under model uncertainty a margin pays).
    pub planner_sinr_margin_db: f64,
    /// Margin on SNR_th at the predicted target, dB (default [`SENSING_MARGIN_DB`]).
    pub planner_sensing_margin_db: f64,
}

impl Default for PlannerMargins {
    fn default() -> Self {
        PlannerMargins {
            planner_sinr_margin_db: 0.0,
            planner_sensing_margin_db: SENSING_MARGIN_DB,
        }
    }
}

impl PlannerMargins {
    /// Name, unit and meaning of every setting.
    pub const DOCS: &'static [(&'static str, &'static str, &'static str)] = &[
        (
            "planner_sinr_margin_db",
            "dB",
            "the planners' margin on Γ_th for served users (0..=20)",
        ),
        (
            "planner_sensing_margin_db",
            "dB",
            "the planners' margin on SNR_th at the predicted target (0..=20)",
        ),
    ];

    /// Checks both margins (0..=20 dB); an error names the key.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("planner_sinr_margin_db", self.planner_sinr_margin_db),
            ("planner_sensing_margin_db", self.planner_sensing_margin_db),
        ] {
            if !(0.0..=20.0).contains(&v) {
                return Err(Error::param(name, v, "valid range 0..=20 dB"));
            }
        }
        Ok(())
    }

    /// The margin on Γ_th, linear.
    pub fn sinr_margin(&self) -> f64 {
        db_to_lin(self.planner_sinr_margin_db)
    }
}
/// Relative margin on Γ_th for the served users against rounding (the SINR itself is exact in
/// the paper's model; `planner_sinr_margin_db` adds a margin for model uncertainty).
pub(crate) const SINR_MARGIN: f64 = 1.0 + 1e-6;
/// Fixed-point iterations of the minimum-power computation before a set counts as infeasible.
const POWER_ITERS: usize = 200;
/// Ring radii of the candidate moves, as fractions of v_max δt, and directions per ring.
const RINGS: [f64; 2] = [1.0, 0.5];
const DIRECTIONS: usize = 8;

/// What a candidate move achieves.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The UAV's position after the move.
    pub uav: Xy,
    /// The radar's share meets SNR_th (with the margin) at the predicted target.
    pub senses: bool,
    /// The AoI reduction (slots, summed over the served users) the plan delivers.
    pub aoi_reduction: u64,
    /// ρ_T needed (radar) plus the users' minimum shares; less is an easier slot.
    pub power_needed: f64,
    /// ρ_T, the radar's power share: what sensing with the margin needs, 10⁻⁹ when the plan
    /// does not sense.
    pub rho_target: f64,
    /// Minimum shares of the served users (0 for the others).
    pub rho_users: Vec<f64>,
}

/// A correction to the planner's decision, in the decision space (docs/MODEL.md, "R-SAC"):
/// the UAV goes to the planned position displaced by `move_m` (then clipped as every move),
/// the sensing margin is `margin_db` instead of [`SENSING_MARGIN_DB`], and users are tried in
/// order of their AoI reduction plus `priority` (slots) instead of the reduction alone; the
/// shares are then planned again. [`Residual::zero`] is the planner itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    /// Displacement of the planned UAV position (m).
    pub move_m: Xy,
    /// The sensing margin (dB) in place of [`SENSING_MARGIN_DB`].
    pub margin_db: f64,
    /// One value per user.
    pub priority: Vec<f64>,
}

impl Residual {
    /// The planner's own decision for `k_users` users.
    pub fn zero(k_users: usize) -> Self {
        Residual {
            move_m: [0.0, 0.0],
            margin_db: SENSING_MARGIN_DB,
            priority: vec![0.0; k_users],
        }
    }

    /// Whether this is the planner's own decision ([`Residual::zero`]).
    pub fn is_zero(&self) -> bool {
        self.move_m == [0.0, 0.0]
            && self.margin_db == SENSING_MARGIN_DB
            && self.priority.iter().all(|&p| p == 0.0)
    }
}

/// KF-GREEDY: its margins and its RZF workspace, sized at the first slot.
#[derive(Debug, Clone, Default)]
pub struct KfGreedy {
    margins: PlannerMargins,
    links: Option<UserLinks>,
    /// Scratch: the scheduled set, shares, gains and SINR of the set being tried.
    scheduled: Vec<bool>,
    trial: Vec<f64>,
    gain: Vec<f64>,
}

impl KfGreedy {
    /// KF-GREEDY with `margins`.
    pub fn new(margins: PlannerMargins) -> Self {
        KfGreedy {
            margins,
            ..KfGreedy::default()
        }
    }

    /// Its margins.
    pub fn margins(&self) -> &PlannerMargins {
        &self.margins
    }

    /// The candidate UAV positions: stay, the move toward the predicted target, and two rings
    /// of eight directions; clipped to the area as the environment clips them.
    pub fn candidates(uav: Xy, target: Xy, step_m: f64, area_m: f64) -> Vec<Xy> {
        let clip = |p: Xy| [p[0].clamp(0.0, area_m), p[1].clamp(0.0, area_m)];
        let mut out = vec![uav];
        let (dx, dy) = (target[0] - uav[0], target[1] - uav[1]);
        let d = (dx * dx + dy * dy).sqrt();
        let s = if d > step_m { step_m / d } else { 1.0 };
        out.push(clip([uav[0] + dx * s, uav[1] + dy * s]));
        for r in RINGS {
            for i in 0..DIRECTIONS {
                let phi = std::f64::consts::TAU * i as f64 / DIRECTIONS as f64;
                out.push(clip([
                    uav[0] + r * step_m * phi.cos(),
                    uav[1] + r * step_m * phi.sin(),
                ]));
            }
        }
        out
    }

    /// Minimum shares ρ_k (k scheduled) that give every scheduled user Γ_k ≥ Γ_th with the RZF
    /// directions of this set at total share `budget`; None if they do not fit in `budget`.
    fn min_shares(&mut self, p: &SystemParams, dv: &Derived, budget: f64) -> Option<Vec<f64>> {
        let links = self.links.as_mut().expect("links are allocated in decide");
        let target = dv.gamma_th * self.margins.sinr_margin() * SINR_MARGIN;
        min_rzf_shares(
            links,
            p,
            dv,
            &self.scheduled,
            budget,
            target,
            (&mut self.trial, &mut self.gain),
        )
    }

    /// The best set of users to serve from the channels in `links`, and its plan.
    fn plan_at(
        &mut self,
        env: &IsacEnv,
        uav: Xy,
        reduction: &[u64],
        margin_db: f64,
        priority: Option<&[f64]>,
    ) -> Plan {
        let at = PlanInputs {
            params: env.params(),
            derived: env.derived(),
            users: env.users(),
            beam: env.next_beam_position(),
        };
        self.plan_from(&at, uav, reduction, margin_db, priority)
    }

    /// [`KfGreedy::plan_at`] for a slot described by `at` (a later slot of a look-ahead: the
    /// beam at the KF's prediction for it): the radar share that meets SNR_th at `at.beam`
    /// with `margin_db`, then users added in order of `reduction` (plus `priority`) while the
    /// minimum RZF shares fit.
    pub fn plan_from(
        &mut self,
        at: &PlanInputs,
        uav: Xy,
        reduction: &[u64],
        margin_db: f64,
        priority: Option<&[f64]>,
    ) -> Plan {
        let (p, dv) = (at.params, at.derived);
        if self.scheduled.len() != p.k_users || self.links.is_none() {
            self.links = Some(UserLinks::new(p.k_users, dv.m_elems));
            self.scheduled = vec![false; p.k_users];
            self.trial = vec![0.0; p.k_users];
        }
        let snr_full = full_power_snr_at(p, dv, uav, at.beam);
        let rho_needed = dv.snr_th * db_to_lin(margin_db) / snr_full;
        let senses = rho_needed < 1.0;
        // Without sensing the radar gets a vanishing share: all power to the users.
        let rho_target = if senses { rho_needed } else { 1e-9 };
        let budget = 1.0 - rho_target;
        self.links
            .as_mut()
            .expect("links are allocated above")
            .channels(p, dv, at.users, uav);
        self.scheduled.iter_mut().for_each(|s| *s = false);
        let mut best: Vec<f64> = vec![0.0; reduction.len()];
        let mut gained = 0;
        for k in Self::order(at.users, uav, reduction, priority) {
            self.scheduled[k] = true;
            match self.min_shares(p, dv, budget) {
                Some(rho) => {
                    best = rho;
                    gained += reduction[k];
                }
                None => self.scheduled[k] = false,
            }
        }
        Plan {
            uav,
            senses,
            aoi_reduction: gained,
            power_needed: rho_needed + best.iter().sum::<f64>(),
            rho_target,
            rho_users: best,
        }
    }
}

/// Minimum shares ρ_k (k `scheduled`) that give every scheduled user an SINR of at least
/// `target` on the channels in `links`, with the RZF directions of this set at total share
/// `budget` (left in `links.v`); None if they do not fit in `budget`. A standard interference
/// function's fixed point from 0 (Yates, 1995): an iterate whose sum exceeds `budget` proves
/// that none fits. `scratch` is the trial shares and the K × K gain matrix.
pub(crate) fn min_rzf_shares(
    links: &mut UserLinks,
    p: &SystemParams,
    dv: &Derived,
    scheduled: &[bool],
    budget: f64,
    target: f64,
    scratch: (&mut Vec<f64>, &mut Vec<f64>),
) -> Option<Vec<f64>> {
    let (trial, gain) = scratch;
    let k_users = scheduled.len();
    let n = scheduled.iter().filter(|&&s| s).count();
    trial.resize(k_users, 0.0);
    // The directions depend on the total user power through α: the final shares sum to
    // `budget`, so the regulariser is the one the slot will use.
    for (t, &s) in trial.iter_mut().zip(scheduled) {
        *t = if s { budget / n as f64 } else { 0.0 };
    }
    links.directions(p, dv, scheduled, n, trial);
    // gain[k][j] = |h_kᴴ v_j|² P_max: user k's power from beam j at share 1.
    let m = dv.m_elems;
    gain.resize(k_users * k_users, 0.0);
    for k in 0..k_users {
        for j in 0..k_users {
            gain[k * k_users + j] = if scheduled[k] && scheduled[j] {
                crate::physics::geometry::inner(
                    &links.h[k * m..(k + 1) * m],
                    &links.v[j * m..(j + 1) * m],
                )
                .norm_sqr()
                    * dv.p_max_w
            } else {
                0.0
            };
        }
    }
    let mut rho = vec![0.0; k_users];
    let mut next = vec![0.0; k_users];
    for _ in 0..POWER_ITERS {
        let mut change = 0.0f64;
        for k in (0..k_users).filter(|&k| scheduled[k]) {
            let g = &gain[k * k_users..(k + 1) * k_users];
            let interference: f64 = (0..k_users)
                .filter(|&j| j != k)
                .map(|j| rho[j] * g[j])
                .sum();
            next[k] = target * (interference + dv.noise_w) / g[k];
            change = change.max((next[k] - rho[k]).abs() / next[k]);
        }
        std::mem::swap(&mut rho, &mut next);
        if rho.iter().sum::<f64>() > budget || !rho.iter().all(|r| r.is_finite()) {
            return None;
        }
        if change < 1e-9 {
            return Some(rho);
        }
    }
    None
}

/// SNR_p at full power of a target at the beam's aim `beam` seen from `uav`, at the mean RCS
/// σ_T: the beam v_T = a/√M is steered there, so G_AF = |aᴴa|²/M = M toward it (Eq. SNRp).
pub fn full_power_snr_at(p: &SystemParams, dv: &Derived, uav: Xy, beam: Xy) -> f64 {
    let (dx, dy) = (beam[0] - uav[0], beam[1] - uav[1]);
    let dist = (dx * dx + dy * dy + p.altitude_m * p.altitude_m).sqrt();
    let g_af = dv.m_elems as f64;
    snr_p(
        received_power_w(dv.p_max_w, dv.g_elem, g_af, dv.wavelength_m, p.rcs_m2, dist),
        p.n_pulses,
        dv.radar_noise_w,
    )
}

/// What a plan for one slot depends on besides the UAV position and the AoI reductions.
#[derive(Debug, Clone, Copy)]
pub struct PlanInputs<'a> {
    /// The system parameters.
    pub params: &'a SystemParams,
    /// The quantities derived from them.
    pub derived: &'a Derived,
    /// The users' positions.
    pub users: &'a [Xy],
    /// Where the sensing beam points in that slot (the KF's prediction).
    pub beam: Xy,
}

/// Does `a` beat `b`: sensing first, then AoI reduction, then less power (earlier wins ties).
fn better(a: &Plan, b: &Plan) -> bool {
    (a.senses, a.aoi_reduction) > (b.senses, b.aoi_reduction)
        || ((a.senses, a.aoi_reduction) == (b.senses, b.aoi_reduction)
            && a.power_needed < b.power_needed)
}

impl KfGreedy {
    /// Users who gain from a delivery, by reduction (plus `priority`, when given), then
    /// nearest to `uav` first (cheaper to serve); index breaks ties.
    fn order(users: &[Xy], uav: Xy, reduction: &[u64], priority: Option<&[f64]>) -> Vec<usize> {
        let d2 = |k: usize| (users[k][0] - uav[0]).powi(2) + (users[k][1] - uav[1]).powi(2);
        let key = |k: usize| reduction[k] as f64 + priority.map_or(0.0, |p| p[k]);
        let mut order: Vec<usize> = (0..reduction.len()).filter(|&k| reduction[k] > 0).collect();
        order.sort_by(|&a, &b| {
            key(b)
                .total_cmp(&key(a))
                .then(d2(a).total_cmp(&d2(b)))
                .then(a.cmp(&b))
        });
        order
    }

    /// AoI reduction of serving each user in the next slot: Δ_k = n − g[n−1] instead of
    /// Δ_k + 1 (Eq. aoi_update); in slot 1 every AoI is 1 whatever happens.
    pub fn reductions(env: &IsacEnv) -> Vec<u64> {
        Self::reductions_at(env.slots_done() + 1, env.generation(), env.aoi())
    }

    /// [`KfGreedy::reductions`] for slot `n` (1-based) with the last reliable measurement in
    /// slot `generation` and the AoI `aoi` before the slot.
    pub fn reductions_at(n: usize, generation: usize, aoi: &[u32]) -> Vec<u64> {
        let fresh = n.saturating_sub(generation) as u64;
        aoi.iter()
            .map(|&a| {
                if n == 1 {
                    0
                } else {
                    (a as u64 + 1).saturating_sub(fresh)
                }
            })
            .collect()
    }

    fn ensure_buffers(&mut self, env: &IsacEnv) {
        let k_users = env.params().k_users;
        if self.scheduled.len() != k_users || self.links.is_none() {
            self.links = Some(UserLinks::new(k_users, env.derived().m_elems));
            self.scheduled = vec![false; k_users];
            self.trial = vec![0.0; k_users];
        }
    }

    /// The planner's choice for the next slot: the best of its candidate moves.
    pub fn plan(&mut self, env: &IsacEnv) -> Plan {
        self.ensure_buffers(env);
        let (p, dv) = (env.params(), env.derived());
        let reduction = Self::reductions(env);
        let candidates = Self::candidates(
            env.uav(),
            env.next_beam_position(),
            dv.uav_step_max_m,
            p.area_m,
        );
        let mut chosen: Option<Plan> = None;
        for q in candidates {
            let margin_db = self.margins.planner_sensing_margin_db;
            let plan = self.plan_at(env, q, &reduction, margin_db, None);
            if chosen.as_ref().is_none_or(|c| better(&plan, c)) {
                chosen = Some(plan);
            }
        }
        chosen.expect("at least one candidate")
    }

    /// `plan` corrected by `residual`: planned again at the displaced position with the
    /// residual's margin (the plan itself when the residual is zero).
    pub fn corrected(&mut self, env: &IsacEnv, plan: &Plan, residual: &Residual) -> Plan {
        if residual.is_zero() {
            return plan.clone();
        }
        self.ensure_buffers(env);
        let uav = env.uav();
        let dp = [
            plan.uav[0] - uav[0] + residual.move_m[0],
            plan.uav[1] - uav[1] + residual.move_m[1],
        ];
        let q = env.moved_uav(dp);
        let priority = Some(&residual.priority[..]);
        self.plan_at(env, q, &Self::reductions(env), residual.margin_db, priority)
    }

    /// Writes `plan` as a decision. Shares as logits (softmax of ln ρ is ρ): the users take
    /// all the power the radar leaves, in the proportions of their minimum shares, so every
    /// served user keeps Γ_k ≥ Γ_th.
    pub fn write_decision(env: &IsacEnv, plan: &Plan, out: &mut Decision) {
        let uav = env.uav();
        out.dp_m = [plan.uav[0] - uav[0], plan.uav[1] - uav[1]];
        let served: f64 = plan.rho_users.iter().sum();
        out.logit_target = plan.rho_target.ln();
        if served > 0.0 {
            let scale = (1.0 - plan.rho_target) / served;
            for (l, r) in out.logits.iter_mut().zip(&plan.rho_users) {
                *l = if *r > 0.0 {
                    (r * scale).ln()
                } else {
                    f64::NEG_INFINITY
                };
            }
            out.tau = out
                .logits
                .iter()
                .copied()
                .filter(|l| l.is_finite())
                .fold(f64::INFINITY, f64::min);
        } else {
            // Nobody gains from a delivery: the arg-max fallback schedules user 0 with a
            // vanishing share, and the radar keeps the power.
            out.logit_target = 0.0;
            out.logits.iter_mut().for_each(|l| *l = -40.0);
            out.tau = 0.0;
        }
    }
}

impl Policy for KfGreedy {
    fn reset(&mut self, _seed: u64) {}
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        let plan = self.plan(env);
        Self::write_decision(env, &plan, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baselines::test_support::served_users_meet_the_threshold;
    use crate::episode::run_episode;

    #[test]
    fn served_users_meet_the_threshold_and_the_planner_is_deterministic() {
        let params = SystemParams::default();
        let mut env = IsacEnv::new(params.clone()).unwrap();
        let mut policy = KfGreedy::default();
        let a = served_users_meet_the_threshold(&mut env, &mut policy, 100);
        let b = run_episode(&mut env, &mut KfGreedy::default(), 100, |_| {}).unwrap();
        assert_eq!(a, b);
    }
}
