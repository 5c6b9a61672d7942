//! KF-ROBUST (ours, not in the paper): a one-slot planner that knows the statistics of the
//! model's uncertainty, not its realisations (docs/MODEL.md, "KF-ROBUST"). It sees what
//! KF-GREEDY sees (the agent's observation plus g) and the stated uncertainty model (the Rician
//! K-factor, the Swerling case), and values a plan by its expected age reduction.
//!
//! Each slot, for each of KF-GREEDY's candidate moves and each sensing share it considers:
//! - the **sensing probability** of the share: 1 or 0 against SNR_th with a pointing margin at
//!   constant RCS, exp(−SNR_th / mean SNR_p) under Swerling I, where the share is chosen for
//!   one of a list of reliability targets;
//! - users added one by one while the plan's value grows; for each set three power
//!   splits of what the radar leaves (KF-GREEDY's minimum RZF shares scaled up, equal,
//!   channel-inverse), each user's **decoding probability** p_k under the stated fading
//!   (exact on line-of-sight channels; a planner-private Monte Carlo over the scattered parts
//!   otherwise, common to every candidate of the slot);
//! - the value Σ_k p_k h_k (h_k + 2) / 2 − c_miss (1 − P_sense): the expected drop of the
//!   Max-Weight Lyapunov function (Kadota et al., IEEE/ACM ToN 26(6), 2018), with users
//!   offered a place in the order of Whittle's index for unreliable links, and c_miss = K ×
//!   `miss_cost_per_user` age-slots for a missed measurement.
//!
//! The best plan is written as KF-GREEDY writes its own (`KfGreedy::write_decision`).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::kf_greedy::{full_power_snr_at, min_rzf_shares, KfGreedy, Plan, SINR_MARGIN};
use super::{Policy, STREAM_PLANNER};
use crate::env::links::UserLinks;
use crate::env::{Decision, IsacEnv};
use crate::error::{Error, Result};
use crate::params::{db_to_lin, Derived, SystemParams};
use crate::physics::channel::friis_gain;
use crate::physics::{Xy, C64};

/// The order in which users are offered a place in the slot's set (docs/MODEL.md,
/// "KF-ROBUST").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UserOrder {
    /// By Whittle's index for an unreliable link, W(h, p) = h (p h + 2 − p) / 2, with p the
    /// user's decoding probability when served alone (Kadota et al., 2018).
    Whittle,
    /// By age alone (KF-GREEDY's order).
    Age,
}

/// Whittle's index of a link whose delivery would lower the age by `h` slots and which
/// decodes with probability `p` (Kadota et al., 2018; derived in docs/MODEL.md).
pub fn whittle_index(h: f64, p: f64) -> f64 {
    0.5 * h * (p * h + 2.0 - p)
}

/// The Max-Weight value of a delivery that lowers the age by `h`: the drop h (h + 2) of the
/// Lyapunov function Σ_k h_k², halved to the scale of Whittle's index (h (h + 1) / 2 on a
/// reliable link). A plan's value is its expectation Σ_k p_k · this.
pub fn max_weight(h: f64) -> f64 {
    0.5 * h * (h + 2.0)
}

/// KF-ROBUST's settings; the defaults follow from the model (docs/MODEL.md, "KF-ROBUST").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobustConfig {
    /// The order in which users are offered a place in the set: `whittle` or `age`.
    pub order: UserOrder,
    /// Monte Carlo draws per slot for the decoding probabilities under Rician fading.
    pub samples: usize,
    /// Margin (dB) on SNR_th at the predicted target for the pointing loss toward the true
    /// target, which the KF's error puts off the beam (KF-GREEDY's default).
    pub pointing_margin_db: f64,
    /// Under Swerling I, the sensing reliabilities whose radar shares are tried.
    pub sensing_reliabilities: Vec<f64>,
    /// A missed measurement costs K × this many age-slots: every delivery of the next slot is
    /// one slot staler until that user's next delivery, and by Little's law deliveries per
    /// slot × slots between deliveries = K.
    pub miss_cost_per_user: f64,
}

impl Default for RobustConfig {
    fn default() -> Self {
        RobustConfig {
            order: UserOrder::Whittle,
            samples: 128,
            pointing_margin_db: super::kf_greedy::SENSING_MARGIN_DB,
            sensing_reliabilities: vec![0.5, 0.8, 0.9, 0.95, 0.98, 0.99, 0.995, 0.999],
            miss_cost_per_user: 5.0,
        }
    }
}

impl RobustConfig {
    /// Name, unit and meaning of every setting.
    pub const DOCS: &'static [(&'static str, &'static str, &'static str)] = &[
        (
            "order",
            "-",
            "order in which users are offered a place: whittle or age",
        ),
        (
            "samples",
            "-",
            "Monte Carlo draws per slot under Rician fading (1..=100000)",
        ),
        (
            "pointing_margin_db",
            "dB",
            "margin on SNR_th for the pointing loss toward the true target (0..=20)",
        ),
        (
            "sensing_reliabilities",
            "-",
            "under Swerling I, the sensing reliabilities tried, each in (0, 1)",
        ),
        (
            "miss_cost_per_user",
            "slots",
            "a missed measurement costs K × this many age-slots (>= 0)",
        ),
    ];

    /// Settings from YAML text (any subset of the keys; `origin` names it in errors), checked:
    /// an unknown key or a value out of range is an error naming it.
    pub fn from_yaml(text: &str, origin: &str) -> Result<Self> {
        let config: RobustConfig = crate::yaml::parse(text, origin)?;
        config.validate()?;
        Ok(config)
    }

    /// Refuses settings outside their ranges, naming the key and the valid range.
    pub fn validate(&self) -> Result<()> {
        if !(1..=100_000).contains(&self.samples) {
            return Err(Error::param(
                "kf-robust.samples",
                self.samples,
                "Monte Carlo draws per slot must be in 1..=100000",
            ));
        }
        if let Some(r) = self
            .sensing_reliabilities
            .iter()
            .find(|r| !(**r > 0.0 && **r < 1.0))
        {
            return Err(Error::param(
                "kf-robust.sensing_reliabilities",
                r,
                "each reliability target must be in the open interval (0, 1)",
            ));
        }
        if self.sensing_reliabilities.is_empty() {
            return Err(Error::param(
                "kf-robust.sensing_reliabilities",
                "[]",
                "give at least one reliability target in (0, 1)",
            ));
        }
        if !(0.0..=20.0).contains(&self.pointing_margin_db) {
            return Err(Error::param(
                "kf-robust.pointing_margin_db",
                self.pointing_margin_db,
                "must be in 0..=20 dB",
            ));
        }
        if !(0.0..=100.0).contains(&self.miss_cost_per_user) {
            return Err(Error::param(
                "kf-robust.miss_cost_per_user",
                self.miss_cost_per_user,
                "must be in 0..=100 age-slots per user",
            ));
        }
        Ok(())
    }
}

/// P(sense) at a mean SNR_p of `mean_snr`: the SNR gate of Eq. (Rcov) at constant RCS
/// (Swerling 0), exp(−SNR_th / mean SNR_p) when the slot's RCS is exponential (Swerling I).
pub fn sensing_probability(mean_snr: f64, snr_th: f64, swerling: u8) -> f64 {
    if swerling == 1 {
        (-snr_th / mean_snr).exp()
    } else if mean_snr >= snr_th {
        1.0
    } else {
        0.0
    }
}

/// Each scheduled user's probability of Γ_k ≥ `gamma` with the beams in `links.w`, into
/// `out` (0 for the others). On line-of-sight channels (no K-factor) it is 1 or 0, exactly.
/// Under Rician fading with K-factor κ, user k's channel is its mean `links.h` plus
/// √(β_k/(κ+1)) g, g ~ CN(0, I_M), as the slot draws it: `draws` holds S such g (re and im
/// standard normal, S × M), and p_k is the fraction of them that decode. Each p_k is a
/// marginal, so one set of draws serves every user.
pub fn decoding_probabilities(
    links: &UserLinks,
    dv: &Derived,
    scheduled: &[bool],
    gamma: f64,
    draws: &[C64],
    out: &mut [f64],
) {
    let m = dv.m_elems;
    let users: Vec<usize> = (0..scheduled.len()).filter(|&k| scheduled[k]).collect();
    out.iter_mut().for_each(|p| *p = 0.0);
    let beam = |j: usize| &links.w[j * m..(j + 1) * m];
    let mean: Vec<C64> = users
        .iter()
        .flat_map(|&k| {
            users.iter().map(move |&j| {
                crate::physics::geometry::inner(&links.h[k * m..(k + 1) * m], beam(j))
            })
        })
        .collect();
    let n = users.len();
    let Some(kappa) = dv.rician_k else {
        for (a, &k) in users.iter().enumerate() {
            let row = &mean[a * n..(a + 1) * n];
            let interference: f64 = (0..n).filter(|&b| b != a).map(|b| row[b].norm_sqr()).sum();
            let sinr = row[a].norm_sqr() / (interference + dv.noise_w);
            out[k] = if sinr >= gamma { 1.0 } else { 0.0 };
        }
        return;
    };
    let samples = draws.len() / m;
    let scale: Vec<f64> = users
        .iter()
        .map(|&k| {
            let beta = friis_gain(dv.g_elem, dv.g_user, dv.wavelength_m, links.geometry[k][0]);
            (beta / (kappa + 1.0) / 2.0).sqrt()
        })
        .collect();
    let mut hits = vec![0usize; n];
    let mut proj = vec![C64::new(0.0, 0.0); n];
    for g in draws.chunks_exact(m).take(samples) {
        for (b, &j) in users.iter().enumerate() {
            proj[b] = crate::physics::geometry::inner(g, beam(j));
        }
        for a in 0..n {
            let row = &mean[a * n..(a + 1) * n];
            let z = |b: usize| (row[b] + proj[b] * scale[a]).norm_sqr();
            let interference: f64 = (0..n).filter(|&b| b != a).map(z).sum();
            if z(a) >= gamma * (interference + dv.noise_w) {
                hits[a] += 1;
            }
        }
    }
    for (a, &k) in users.iter().enumerate() {
        out[k] = hits[a] as f64 / samples as f64;
    }
}

/// How the users share the power the radar leaves.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Split {
    /// KF-GREEDY's minimum RZF shares for Γ_th on the mean channels, scaled to the budget.
    MinShares,
    /// Equal shares.
    Equal,
    /// Shares ∝ 1/β_k: equal received power on a line-of-sight channel.
    ChannelInverse,
}

const SPLITS: [Split; 3] = [Split::MinShares, Split::Equal, Split::ChannelInverse];

/// A sensing option: the radar's share and the probability that it senses.
#[derive(Debug, Clone, Copy)]
struct Sensing {
    rho_target: f64,
    p_sense: f64,
}

/// A candidate plan and its expected value.
#[derive(Debug, Clone)]
struct Scored {
    plan: Plan,
    value: f64,
}

/// KF-ROBUST: its settings, its Monte Carlo stream and workspaces.
#[derive(Debug, Clone)]
pub struct KfRobust {
    /// The planner's settings.
    pub config: RobustConfig,
    rng: ChaCha8Rng,
    draws: Vec<C64>,
    links: Option<UserLinks>,
    scheduled: Vec<bool>,
    trial: Vec<f64>,
    gain: Vec<f64>,
    sinr: Vec<f64>,
    prob: Vec<f64>,
}

impl Default for KfRobust {
    fn default() -> Self {
        KfRobust::new(RobustConfig::default())
    }
}

impl KfRobust {
    /// The planner with `config` (validated by [`RobustConfig::validate`] where it is read).
    pub fn new(config: RobustConfig) -> Self {
        KfRobust {
            config,
            rng: ChaCha8Rng::seed_from_u64(0),
            draws: Vec::new(),
            links: None,
            scheduled: Vec::new(),
            trial: Vec::new(),
            gain: Vec::new(),
            sinr: Vec::new(),
            prob: Vec::new(),
        }
    }

    /// Each scheduled user's decoding probability (into `prob`) with the beams at shares `rho`
    /// over the directions in the links.
    fn decode_at(&mut self, dv: &Derived, rho: &[f64]) {
        let links = self.links.as_mut().expect("links are allocated in plan");
        links.beams_and_sinr(dv, rho, &mut self.sinr);
        decoding_probabilities(
            links,
            dv,
            &self.scheduled,
            dv.gamma_th,
            &self.draws,
            &mut self.prob,
        );
    }

    /// The sensing options at UAV position `uav` with the beam at `beam`: the shares that
    /// sense (with their probabilities) and not sensing at all.
    fn sensing_options(&self, p: &SystemParams, dv: &Derived, uav: Xy, beam: Xy) -> Vec<Sensing> {
        let snr_full =
            full_power_snr_at(p, dv, uav, beam) / db_to_lin(self.config.pointing_margin_db);
        let mut out = vec![Sensing {
            rho_target: 1e-9,
            p_sense: 0.0,
        }];
        if p.rcs_swerling == 1 {
            for &r in &self.config.sensing_reliabilities {
                // exp(−SNR_th / (ρ SNR_full)) = r.
                let rho = dv.snr_th / (snr_full * (1.0 / r).ln());
                if rho < 1.0 {
                    out.push(Sensing {
                        rho_target: rho,
                        p_sense: r,
                    });
                }
            }
        } else {
            let rho = dv.snr_th / snr_full;
            if rho < 1.0 {
                out.push(Sensing {
                    rho_target: rho,
                    p_sense: 1.0,
                });
            }
        }
        out
    }

    /// Shares of `split` for the scheduled users at total `budget` (the directions for this
    /// set are in the links) and the power the set needs: the sum of the minimum shares, or the
    /// budget for the other splits; None when the minimum shares do not fit.
    fn shares(
        &mut self,
        p: &SystemParams,
        dv: &Derived,
        split: Split,
        budget: f64,
    ) -> Option<(Vec<f64>, f64)> {
        let links = self.links.as_mut().expect("links are allocated in plan");
        let raw: Vec<f64> = match split {
            Split::MinShares => min_rzf_shares(
                links,
                p,
                dv,
                &self.scheduled,
                budget,
                dv.gamma_th * SINR_MARGIN,
                (&mut self.trial, &mut self.gain),
            )?,
            Split::Equal => self.scheduled.iter().map(|&s| s as u8 as f64).collect(),
            Split::ChannelInverse => self
                .scheduled
                .iter()
                .zip(&links.geometry)
                .map(|(&s, g)| {
                    if s {
                        1.0 / friis_gain(dv.g_elem, dv.g_user, dv.wavelength_m, g[0])
                    } else {
                        0.0
                    }
                })
                .collect(),
        };
        let total: f64 = raw.iter().sum();
        let need = if split == Split::MinShares {
            total
        } else {
            budget
        };
        (total > 0.0).then(|| (raw.iter().map(|r| r * budget / total).collect(), need))
    }

    /// The best split for the scheduled set at `budget`: the users' value, their shares and
    /// the power they need (the first split wins ties).
    fn best_split(
        &mut self,
        p: &SystemParams,
        dv: &Derived,
        reduction: &[u64],
        budget: f64,
    ) -> Option<(f64, Vec<f64>, f64)> {
        let n = self.scheduled.iter().filter(|&&s| s).count();
        {
            let links = self.links.as_mut().expect("links are allocated in plan");
            let trial: Vec<f64> = self
                .scheduled
                .iter()
                .map(|&s| if s { budget / n as f64 } else { 0.0 })
                .collect();
            links.directions(p, dv, &self.scheduled, n, &trial);
        }
        let mut best: Option<(f64, Vec<f64>, f64)> = None;
        // On line-of-sight channels a set decodes at some split exactly when it does at the
        // minimum shares, so the other splits cannot do better.
        let splits = if dv.rician_k.is_some() {
            &SPLITS[..]
        } else {
            &SPLITS[..1]
        };
        for &split in splits {
            let Some((rho, need)) = self.shares(p, dv, split, budget) else {
                continue;
            };
            self.decode_at(dv, &rho);
            let value: f64 = (0..rho.len())
                .filter(|&k| self.scheduled[k])
                .map(|k| self.prob[k] * max_weight(reduction[k] as f64))
                .sum();
            if best.as_ref().is_none_or(|b| value > b.0) {
                best = Some((value, rho, need));
            }
        }
        best
    }

    /// The best plan from UAV position `uav` with sensing option `s`.
    fn plan_with(
        &mut self,
        env: &IsacEnv,
        uav: Xy,
        s: Sensing,
        reduction: &[u64],
        order: &[usize],
    ) -> Scored {
        let (p, dv) = (env.params(), env.derived());
        let budget = 1.0 - s.rho_target;
        self.scheduled.iter_mut().for_each(|x| *x = false);
        let mut users_value = 0.0;
        let mut rho_users = vec![0.0; p.k_users];
        let mut need = 0.0;
        for &k in order {
            self.scheduled[k] = true;
            match self.best_split(p, dv, reduction, budget) {
                Some((v, rho, n)) if v > users_value + 1e-12 => {
                    users_value = v;
                    rho_users = rho;
                    need = n;
                }
                _ => self.scheduled[k] = false,
            }
        }
        let miss = self.config.miss_cost_per_user * p.k_users as f64 * (1.0 - s.p_sense);
        // What the served users would gain if they all decoded (the plan's value is the
        // expectation; this is the field's meaning in every planner's `Plan`).
        let aoi_reduction = (0..p.k_users)
            .filter(|&k| rho_users[k] > 0.0)
            .map(|k| reduction[k])
            .sum();
        Scored {
            plan: Plan {
                uav,
                senses: s.p_sense > 0.0,
                aoi_reduction,
                power_needed: s.rho_target + need,
                rho_target: s.rho_target,
                rho_users,
            },
            value: users_value - miss,
        }
    }

    /// Users who gain from a delivery, by the configured key (Whittle's index with each
    /// user's decoding probability when served alone at `budget`, or age), then nearest to
    /// `uav`; index breaks ties.
    fn order(
        &mut self,
        p: &SystemParams,
        dv: &Derived,
        users: &[Xy],
        uav: Xy,
        reduction: &[u64],
        budget: f64,
    ) -> Vec<usize> {
        let mut key = vec![0.0; reduction.len()];
        for k in (0..reduction.len()).filter(|&k| reduction[k] > 0) {
            let h = reduction[k] as f64;
            key[k] = match self.config.order {
                // Without fading a user who cannot decode alone is refused when offered, so
                // Whittle's order (p ∈ {0, 1}) comes to the age order.
                _ if dv.rician_k.is_none() => h,
                UserOrder::Age => h,
                UserOrder::Whittle => {
                    self.scheduled.iter_mut().for_each(|x| *x = false);
                    self.scheduled[k] = true;
                    let mut rho = vec![0.0; reduction.len()];
                    rho[k] = budget;
                    let links = self.links.as_mut().expect("links are allocated in plan");
                    links.directions(p, dv, &self.scheduled, 1, &rho);
                    self.decode_at(dv, &rho);
                    whittle_index(h, self.prob[k])
                }
            };
        }
        let d2 = |k: usize| (users[k][0] - uav[0]).powi(2) + (users[k][1] - uav[1]).powi(2);
        let mut order: Vec<usize> = (0..reduction.len()).filter(|&k| reduction[k] > 0).collect();
        order.sort_by(|&a, &b| {
            key[b]
                .total_cmp(&key[a])
                .then(d2(a).total_cmp(&d2(b)))
                .then(a.cmp(&b))
        });
        order
    }

    /// The planner's choice for the next slot.
    fn plan(&mut self, env: &IsacEnv) -> Plan {
        let (p, dv) = (env.params(), env.derived());
        let k_users = p.k_users;
        if self.scheduled.len() != k_users || self.links.is_none() {
            self.links = Some(UserLinks::new(k_users, dv.m_elems));
            self.scheduled = vec![false; k_users];
            self.sinr = vec![0.0; k_users];
            self.prob = vec![0.0; k_users];
        }
        // Common random numbers: one set of scattered-path draws for every candidate.
        self.draws.clear();
        if dv.rician_k.is_some() {
            let n = self.config.samples * dv.m_elems;
            for _ in 0..n {
                let (re, im): (f64, f64) = (
                    self.rng.sample(StandardNormal),
                    self.rng.sample(StandardNormal),
                );
                self.draws.push(C64::new(re, im));
            }
        }
        let reduction = KfGreedy::reductions(env);
        let beam = env.next_beam_position();
        let mut best: Option<Scored> = None;
        for q in KfGreedy::candidates(env.uav(), beam, dv.uav_step_max_m, p.area_m) {
            self.links
                .as_mut()
                .expect("links are allocated above")
                .channels(p, dv, env.users(), q);
            for s in self.sensing_options(p, dv, q, beam) {
                let order = self.order(p, dv, env.users(), q, &reduction, 1.0 - s.rho_target);
                let scored = self.plan_with(env, q, s, &reduction, &order);
                let better = best.as_ref().is_none_or(|b| {
                    scored.value > b.value
                        || (scored.value == b.value
                            && scored.plan.power_needed < b.plan.power_needed)
                });
                if better {
                    best = Some(scored);
                }
            }
        }
        best.expect("at least one candidate").plan
    }
}

impl Policy for KfRobust {
    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.rng.set_stream(STREAM_PLANNER);
    }
    fn decide(&mut self, env: &IsacEnv, out: &mut Decision) {
        let plan = self.plan(env);
        KfGreedy::write_decision(env, &plan, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baselines::test_support::served_users_meet_the_threshold;
    use crate::episode::run_episode;
    use crate::physics::geometry::aod_angles;
    use crate::physics::radar::{received_power_w, snr_p};

    fn params(rician_k_db: Option<f64>, swerling: u8) -> SystemParams {
        SystemParams {
            k_users: 4,
            n_slots: 30,
            rician_k_db,
            rcs_swerling: swerling,
            users_m: Some(vec![
                [600.0, 500.0],
                [700.0, 650.0],
                [450.0, 700.0],
                [900.0, 300.0],
            ]),
            ..SystemParams::default()
        }
    }

    /// 4-σ interval of a difference of two independent binomial fractions.
    fn within(a: f64, n_a: usize, b: f64, n_b: usize) -> bool {
        let p = 0.5 * (a + b);
        let sd = (p * (1.0 - p) * (1.0 / n_a as f64 + 1.0 / n_b as f64)).sqrt();
        (a - b).abs() <= 4.0 * sd.max(1e-9)
    }

    #[test]
    fn decoding_probabilities_match_the_simulators_fading() {
        let p = params(Some(3.0), 0);
        let env = IsacEnv::new(p.clone()).unwrap();
        let dv = env.derived();
        let mut links = UserLinks::new(p.k_users, dv.m_elems);
        links.channels(&p, dv, p.users_m.as_ref().unwrap(), [620.0, 560.0]);
        let scheduled = [true, true, false, true];
        let rho = [0.3, 0.2, 0.0, 0.45];
        links.directions(&p, dv, &scheduled, 3, &rho);
        let mut sinr = vec![0.0; 4];
        links.beams_and_sinr(dv, &rho, &mut sinr);
        // The planner's estimate from its own draws.
        let samples = 20_000;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let draws: Vec<C64> = (0..samples * dv.m_elems)
            .map(|_| C64::new(rng.sample(StandardNormal), rng.sample(StandardNormal)))
            .collect();
        let mut planned = vec![0.0; 4];
        decoding_probabilities(&links, dv, &scheduled, dv.gamma_th, &draws, &mut planned);
        // The simulator's fading, 10⁵ slots at the same position, set and split.
        let n = 100_000;
        let mut hits = [0usize; 4];
        let mut sim_rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..n {
            links.faded_sinr(dv, &mut sim_rng, &mut sinr);
            for k in 0..4 {
                hits[k] += (scheduled[k] && sinr[k] >= dv.gamma_th) as usize;
            }
        }
        let mut interior = 0;
        for k in 0..4 {
            let simulated = hits[k] as f64 / n as f64;
            assert!(
                within(planned[k], samples, simulated, n),
                "user {k}: planned {} simulated {simulated}",
                planned[k]
            );
            interior += (0.05..0.95).contains(&simulated) as usize;
        }
        // The check is not trivial: some user decodes neither surely nor never.
        assert!(interior >= 1, "{planned:?}");
        assert_eq!(planned[2], 0.0);
    }

    #[test]
    fn sensing_probability_matches_swerling_i_draws() {
        let p = params(None, 1);
        let mut env = IsacEnv::new(p.clone()).unwrap();
        let dv = env.derived().clone();
        let (mut expected, mut variance, mut sensed) = (0.0, 0.0, 0usize);
        let mut interior = 0;
        for seed in 0..40 {
            env.reset_episode(seed);
            while !env.done() {
                let mut d = Decision::new(p.k_users);
                // A small sensing share, so P(sense) is far from 0 and 1 in many slots.
                d.logit_target = -6.0;
                d.logits.iter_mut().for_each(|l| *l = 0.0);
                d.tau = 0.0;
                env.step_decision(&d).unwrap();
                let info = env.info();
                let (_, _, dist) = aod_angles(info.uav_m, p.altitude_m, info.target_m);
                let mean_snr = snr_p(
                    received_power_w(
                        info.rho_target * dv.p_max_w,
                        dv.g_elem,
                        info.g_af,
                        dv.wavelength_m,
                        p.rcs_m2,
                        dist,
                    ),
                    p.n_pulses,
                    dv.radar_noise_w,
                );
                let q = sensing_probability(mean_snr, dv.snr_th, 1);
                expected += q;
                variance += q * (1.0 - q);
                interior += (0.05..0.95).contains(&q) as usize;
                sensed += info.sensed as usize;
            }
        }
        assert!(interior > 100, "{interior} slots with an uncertain outcome");
        let z = (sensed as f64 - expected) / variance.sqrt();
        assert!(
            z.abs() < 4.0,
            "sensed {sensed}, expected {expected:.1} (z = {z:.2})"
        );
        assert_eq!(sensing_probability(2.0, 1.0, 0), 1.0);
        assert_eq!(sensing_probability(0.5, 1.0, 0), 0.0);
    }

    #[test]
    fn whittle_index_is_the_threshold_policys_indifference_price() {
        // On a reliable link W = h (h + 1) / 2; an unreliable link of the same age ranks lower.
        assert_eq!(whittle_index(3.0, 1.0), 6.0);
        assert_eq!(max_weight(3.0), 7.5);
        assert!(whittle_index(4.0, 0.5) < whittle_index(4.0, 1.0));
        // W(h, p) is the transmission price at which the thresholds h and h + 1 of one link
        // cost the same: average cost (Σ ages + price × attempts) / cycle length, with the
        // attempts from the threshold on geometric in p (docs/MODEL.md, "KF-ROBUST").
        let cost = |threshold: f64, p: f64, price: f64| {
            let a = threshold - 1.0;
            let len = a + 1.0 / p;
            let len2 = a * a + 2.0 * a / p + (2.0 - p) / (p * p);
            ((len2 + len) / 2.0 + price / p) / len
        };
        for (h, p) in [(1.0, 0.3), (4.0, 0.7), (9.0, 1.0)] {
            let w = whittle_index(h, p);
            let (lo, hi) = (cost(h, p, w), cost(h + 1.0, p, w));
            assert!((lo - hi).abs() < 1e-9, "h {h} p {p}: {lo} vs {hi}");
        }
    }

    #[test]
    fn bad_settings_are_refused_with_the_key_and_range() {
        let bad = |c: RobustConfig| c.validate().unwrap_err().to_string();
        let e = bad(RobustConfig {
            samples: 0,
            ..RobustConfig::default()
        });
        assert!(
            e.contains("kf-robust.samples") && e.contains("1..=100000"),
            "{e}"
        );
        let e = bad(RobustConfig {
            sensing_reliabilities: vec![0.9, 1.0],
            ..RobustConfig::default()
        });
        assert!(
            e.contains("sensing_reliabilities") && e.contains("(0, 1)"),
            "{e}"
        );
        RobustConfig::default().validate().unwrap();
    }

    #[test]
    fn deterministic_given_the_seed_and_served_users_decode_on_line_of_sight() {
        let p = params(None, 0);
        let mut env = IsacEnv::new(p).unwrap();
        let a = served_users_meet_the_threshold(&mut env, &mut KfRobust::default(), 100);
        let mut faded = IsacEnv::new(params(Some(0.0), 0)).unwrap();
        let b = run_episode(&mut faded, &mut KfRobust::default(), 100, |_| {}).unwrap();
        let c = run_episode(&mut faded, &mut KfRobust::default(), 100, |_| {}).unwrap();
        assert_eq!(b, c);
        assert!(a.mean_aoi < 2.0, "{}", a.mean_aoi);
    }
}
