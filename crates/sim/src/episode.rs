//! The evaluation protocol of Section IV-A at the level of one policy: every scheme runs the
//! same episodes (layout and target-path seeds 100, 101, …), and each episode yields the
//! statistics the result tables report.

use rayon::prelude::*;

use crate::baselines::Policy;
use crate::env::{Decision, IsacEnv};
use crate::error::{Error, Result};
use crate::params::{lin_to_db, SystemParams};
use crate::stats::{ci95_half_width, mean};

/// First evaluation seed; episode e of an evaluation uses seed 100 + e.
pub const EVAL_SEED_BASE: u64 = 100;

/// The evaluation seeds 100, 101, …, 100 + episodes − 1.
pub fn eval_seeds(episodes: usize) -> Vec<u64> {
    (0..episodes as u64).map(|e| EVAL_SEED_BASE + e).collect()
}

/// What one episode yields for the result tables.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeStats {
    /// The episode's seed.
    pub seed: u64,
    /// Δ̄, the time-averaged AoI over users and slots.
    pub mean_aoi: f64,
    /// 10 log10 of the linear mean of Γ_k over all users and slots.
    pub mean_sinr_db: f64,
    /// 10 log10 of the linear mean of SNR_p over the slots.
    pub mean_snr_p_db: f64,
    /// Fraction of slots with SNR_p ≥ SNR_th.
    pub frac_sensed: f64,
    /// Fraction of user-slots with Γ_k ≥ Γ_th.
    pub frac_sinr_ok: f64,
    /// Σ_n r[n].
    pub episode_return: f64,
}

/// Runs episode `seed` of `policy` to the end; `on_slot` sees the environment after each slot.
pub fn run_episode(
    env: &mut IsacEnv,
    policy: &mut dyn Policy,
    seed: u64,
    on_slot: impl FnMut(&IsacEnv),
) -> Result<EpisodeStats> {
    policy.reset(seed);
    run_episode_with(
        env,
        seed,
        &mut |env, d| {
            policy.decide(env, d);
            Ok(())
        },
        on_slot,
    )
}

/// Runs episode `seed` with decisions from `decide` (which may fail: a policy outside Rust,
/// such as a Python callable) and returns its statistics; `on_slot` sees the environment after
/// each slot. The one definition of what an evaluation episode reports.
pub fn run_episode_with(
    env: &mut IsacEnv,
    seed: u64,
    decide: &mut dyn FnMut(&IsacEnv, &mut Decision) -> Result<()>,
    mut on_slot: impl FnMut(&IsacEnv),
) -> Result<EpisodeStats> {
    env.reset_episode(seed);
    let k = env.params().k_users;
    let gamma_th = env.derived().gamma_th;
    let mut d = Decision::new(k);
    let (mut sinr_sum, mut snr_sum, mut sensed, mut ok, mut ret) = (0.0, 0.0, 0usize, 0usize, 0.0);
    while !env.done() {
        decide(env, &mut d)?;
        let out = env.step_decision(&d)?;
        let info = env.info();
        if !out.reward.is_finite() {
            return Err(Error::NonFinite {
                quantity: "reward".into(),
                location: format!("seed {seed} slot {}", info.slot),
            });
        }
        sinr_sum += info.sinr.iter().sum::<f64>();
        ok += info.sinr.iter().filter(|&&g| g >= gamma_th).count();
        snr_sum += info.snr_p;
        sensed += info.sensed as usize;
        ret += out.reward;
        on_slot(env);
    }
    let n = env.slots_done() as f64;
    Ok(EpisodeStats {
        seed,
        mean_aoi: env.time_average_aoi(),
        mean_sinr_db: lin_to_db(sinr_sum / (n * k as f64)),
        mean_snr_p_db: lin_to_db(snr_sum / n),
        frac_sensed: sensed as f64 / n,
        frac_sinr_ok: ok as f64 / (n * k as f64),
        episode_return: ret,
    })
}

/// Runs `make_policy()` on every seed, in parallel over the current rayon pool; the result is
/// in seed order and does not depend on the number of threads.
pub fn evaluate(
    params: &SystemParams,
    seeds: &[u64],
    make_policy: impl Fn() -> Box<dyn Policy> + Sync + Send,
) -> Result<Vec<EpisodeStats>> {
    let env = IsacEnv::new(params.clone())?;
    seeds
        .par_iter()
        .map_init(
            || (env.clone(), make_policy()),
            |(env, policy), &seed| run_episode(env, policy.as_mut(), seed, |_| {}),
        )
        .collect()
}

/// Mean AoI and its 95 % confidence half-width over episodes.
pub fn summarize(stats: &[EpisodeStats]) -> (f64, f64) {
    let aoi: Vec<f64> = stats.iter().map(|s| s.mean_aoi).collect();
    (mean(&aoi), ci95_half_width(&aoi))
}

/// A 64-bit FNV-1a digest of numbers' exact bits: golden episodes and trainings are committed
/// as digests, so any change in the last bit of what a scheme decides or realises shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Digest(pub u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    /// Adds a 64-bit word.
    pub fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Adds a number's bits.
    pub fn f(&mut self, x: f64) {
        self.word(x.to_bits());
    }

    /// Adds episode `seed` with `policy` deciding: every slot's decision (move, sensing logit,
    /// user logits, threshold) and what it realised (SINRs, radar SNR, sensing, every AoI, the
    /// UAV's position and the filter's state).
    pub fn episode(&mut self, env: &mut IsacEnv, policy: &mut dyn Policy, seed: u64) -> Result<()> {
        policy.reset(seed);
        let mut decisions = Vec::new();
        run_episode_with(
            env,
            seed,
            &mut |e, dec| {
                policy.decide(e, dec);
                decisions.push(dec.clone());
                Ok(())
            },
            |e| {
                let info = e.info();
                info.sinr.iter().for_each(|&s| self.f(s));
                self.f(info.snr_p);
                self.word(info.sensed as u64);
                info.aoi.iter().for_each(|&a| self.word(a as u64));
                info.uav_m
                    .iter()
                    .chain(&info.kf_state)
                    .for_each(|&x| self.f(x));
            },
        )?;
        for dec in decisions {
            dec.dp_m.iter().for_each(|&x| self.f(x));
            self.f(dec.logit_target);
            dec.logits.iter().for_each(|&x| self.f(x));
            self.f(dec.tau);
        }
        Ok(())
    }
}
