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

use super::Policy;
use crate::env::links::UserLinks;
use crate::env::{Decision, IsacEnv};
use crate::params::{db_to_lin, Derived, SystemParams};
use crate::physics::radar::{received_power_w, snr_p};
use crate::physics::Xy;

/// Margin on SNR_th at the predicted target, dB: covers the array-gain and range loss toward
/// the true target, which is off the prediction by the KF's error.
pub const SENSING_MARGIN_DB: f64 = 3.0;
/// Relative margin on Γ_th for the served users (the SINR itself is exact; this is rounding).
const SINR_MARGIN: f64 = 1.0 + 1e-6;
/// Fixed-point iterations of the minimum-power computation before a set counts as infeasible.
const POWER_ITERS: usize = 200;
/// Ring radii of the candidate moves, as fractions of v_max δt, and directions per ring.
const RINGS: [f64; 2] = [1.0, 0.5];
const DIRECTIONS: usize = 8;

/// What a candidate move achieves.
#[derive(Debug, Clone)]
struct Plan {
    uav: Xy,
    senses: bool,
    aoi_reduction: u64,
    /// ρ_T needed (radar) plus the users' minimum shares; less is an easier slot.
    power_needed: f64,
    rho_target: f64,
    /// Minimum shares of the served users (0 for the others).
    rho_users: Vec<f64>,
}

#[derive(Debug, Clone, Default)]
pub struct KfGreedy {
    links: Option<UserLinks>,
    /// Scratch: the scheduled set, shares, gains and SINR of the set being tried.
    scheduled: Vec<bool>,
    trial: Vec<f64>,
    gain: Vec<f64>,
}

impl KfGreedy {
    /// The candidate UAV positions: stay, the move toward the predicted target, and two rings
    /// of eight directions; clipped to the area as the environment clips them.
    fn candidates(uav: Xy, target: Xy, step_m: f64, area_m: f64) -> Vec<Xy> {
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
        let k_users = self.scheduled.len();
        let n = self.scheduled.iter().filter(|&&s| s).count();
        // The directions depend on the total user power through α: the final shares sum to
        // `budget`, so the regulariser is the one the slot will use.
        for (t, &s) in self.trial.iter_mut().zip(&self.scheduled) {
            *t = if s { budget / n as f64 } else { 0.0 };
        }
        links.directions(p, dv, &self.scheduled, n, &self.trial);
        // gain[k][j] = |h_kᴴ v_j|² P_max: user k's power from beam j at share 1.
        let m = dv.m_elems;
        self.gain.resize(k_users * k_users, 0.0);
        for k in 0..k_users {
            for j in 0..k_users {
                self.gain[k * k_users + j] = if self.scheduled[k] && self.scheduled[j] {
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
        let target = dv.gamma_th * SINR_MARGIN;
        let mut rho = vec![0.0; k_users];
        let mut next = vec![0.0; k_users];
        for _ in 0..POWER_ITERS {
            let mut change = 0.0f64;
            for k in (0..k_users).filter(|&k| self.scheduled[k]) {
                let g = &self.gain[k * k_users..(k + 1) * k_users];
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

    /// The best set of users to serve from the channels in `links`, and its plan.
    fn plan_at(&mut self, env: &IsacEnv, uav: Xy, reduction: &[u64], order: &[usize]) -> Plan {
        let (p, dv) = (env.params(), env.derived());
        let t = env.next_beam_position();
        let (dx, dy) = (t[0] - uav[0], t[1] - uav[1]);
        let dist = (dx * dx + dy * dy + p.altitude_m * p.altitude_m).sqrt();
        // The beam v_T = a/√M is steered at the prediction, so G_AF = |aᴴa|²/M = M toward it.
        let g_af = dv.m_elems as f64;
        let snr_full = snr_p(
            received_power_w(dv.p_max_w, dv.g_elem, g_af, dv.wavelength_m, p.rcs_m2, dist),
            p.n_pulses,
            dv.radar_noise_w,
        );
        let rho_needed = dv.snr_th * db_to_lin(SENSING_MARGIN_DB) / snr_full;
        let senses = rho_needed < 1.0;
        // Without sensing the radar gets a vanishing share: all power to the users.
        let rho_target = if senses { rho_needed } else { 1e-9 };
        let budget = 1.0 - rho_target;
        self.links
            .as_mut()
            .expect("links are allocated in decide")
            .channels(p, dv, env.users(), uav);
        self.scheduled.iter_mut().for_each(|s| *s = false);
        let mut best: Vec<f64> = vec![0.0; reduction.len()];
        let mut gained = 0;
        for &k in order.iter().filter(|&&k| reduction[k] > 0) {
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

/// Does `a` beat `b`: sensing first, then AoI reduction, then less power (earlier wins ties).
fn better(a: &Plan, b: &Plan) -> bool {
    (a.senses, a.aoi_reduction) > (b.senses, b.aoi_reduction)
        || ((a.senses, a.aoi_reduction) == (b.senses, b.aoi_reduction)
            && a.power_needed < b.power_needed)
}

impl Policy for KfGreedy {
    fn reset(&mut self, _seed: u64) {}
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        let (p, dv) = (env.params(), env.derived());
        let k_users = p.k_users;
        if self.links.is_none() {
            self.links = Some(UserLinks::new(k_users, dv.m_elems));
            self.scheduled = vec![false; k_users];
            self.trial = vec![0.0; k_users];
        }
        // Serving user k in slot n gives Δ_k = n − g[n−1] instead of Δ_k + 1 (Eq. aoi_update);
        // in slot 1 every AoI is 1 whatever happens.
        let n = env.slots_done() + 1;
        let fresh = n.saturating_sub(env.generation()) as u64;
        let reduction: Vec<u64> = env
            .aoi()
            .iter()
            .map(|&a| {
                if n == 1 {
                    0
                } else {
                    (a as u64 + 1).saturating_sub(fresh)
                }
            })
            .collect();
        let uav = env.uav();
        let candidates =
            Self::candidates(uav, env.next_beam_position(), dv.uav_step_max_m, p.area_m);
        let mut chosen: Option<Plan> = None;
        for q in candidates {
            // Users by reduction, then nearest first (cheaper to serve); index breaks ties.
            let mut order: Vec<usize> = (0..k_users).collect();
            let users = env.users();
            let d2 = |k: usize| (users[k][0] - q[0]).powi(2) + (users[k][1] - q[1]).powi(2);
            order.sort_by(|&a, &b| {
                reduction[b]
                    .cmp(&reduction[a])
                    .then(d2(a).total_cmp(&d2(b)))
                    .then(a.cmp(&b))
            });
            let plan = self.plan_at(env, q, &reduction, &order);
            if chosen.as_ref().is_none_or(|c| better(&plan, c)) {
                chosen = Some(plan);
            }
        }
        let plan = chosen.expect("at least one candidate");
        out.dp_m = [plan.uav[0] - uav[0], plan.uav[1] - uav[1]];
        // Shares as logits (softmax of ln ρ is ρ): the users take all the power the radar leaves,
        // in the proportions of their minimum shares, so every served user keeps Γ_k ≥ Γ_th.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::run_episode;

    #[test]
    fn served_users_meet_the_threshold_and_the_planner_is_deterministic() {
        let params = SystemParams::default();
        let mut env = IsacEnv::new(params.clone()).unwrap();
        let mut policy = KfGreedy::default();
        let gamma_th = env.derived().gamma_th;
        let mut served = 0;
        let a = run_episode(&mut env, &mut policy, 100, |e| {
            let info = e.info();
            for k in 0..info.scheduled.len() {
                if info.scheduled[k] && info.rho_users[k] > 1e-6 {
                    served += 1;
                    assert!(info.sinr[k] >= gamma_th, "slot {} user {k}", info.slot);
                }
            }
        })
        .unwrap();
        assert!(served > 0);
        let b = run_episode(&mut env, &mut KfGreedy::default(), 100, |_| {}).unwrap();
        assert_eq!(a, b);
    }
}
