//! Run loops: seeding, step budgets, warm-up, update schedule, per-episode records and error
//! context. The algorithms ([`Sac`], [`A2c`]) only know how to update on a batch.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::a2c::{A2c, A2cConfig, A2cMetrics, Rollout};
use super::checkpoint::{Checkpoint, Persist};
use super::policy::{a2c_policy, LearnedPolicy};
use super::replay::{Batch, NStep, ReplayBuffer};
use super::sac::{Sac, SacConfig, SacMetrics};
use super::validation::{CpuClock, Validation, VALIDATION_SEED_BASE};
use super::Algo;
use crate::env::Env;
use crate::error::{Error, Result};
use crate::nn::Mlp;

/// Training episode seeds start here, far from the evaluation seeds 100…199.
pub const TRAIN_SEED_BASE: u64 = 1 << 40;

/// Seed of training episode `episode` of run `run_seed`: a fresh layout every episode.
pub fn train_episode_seed(run_seed: u64, episode: u64) -> u64 {
    TRAIN_SEED_BASE + (run_seed << 24) + episode
}

/// Where and how often a run checkpoints itself, and the flag that asks it to stop.
#[derive(Debug, Clone)]
pub struct Checkpointing {
    /// The checkpoint file; when it exists the run resumes from it.
    pub path: PathBuf,
    /// Least time between two checkpoints (zero: at every episode boundary).
    pub every: Duration,
    /// Set (by a signal handler) to ask the run to checkpoint at the next boundary and stop
    /// with [`Error::Interrupted`].
    pub stop: Arc<AtomicBool>,
    /// Identifies the run (its resolved configuration); another run's checkpoint is refused.
    pub fingerprint: String,
}

impl Checkpointing {
    fn due(&self, last: &Instant) -> bool {
        self.stopping() || last.elapsed() >= self.every
    }
    fn stopping(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
    fn interrupted(&self, episode: usize) -> Error {
        Error::Interrupted {
            checkpoint: self.path.clone(),
            episode,
        }
    }
}

/// A finished training run.
#[derive(Debug, Clone)]
pub struct Trained<A> {
    pub agent: A,
    pub records: Vec<EpisodeRecord>,
    /// Finished episodes at the checkpoint this run resumed from (None: a fresh start).
    pub resumed_at: Option<usize>,
}

/// Sees each validation point: the record (its `eval_return` set) and the policy the run would
/// return if it stopped there; returning `true` ends the run there (a budget reached, not an
/// error). The time it takes is not counted in the records' `cpu_s`.
pub type Probe<'a> = dyn FnMut(&EpisodeRecord, &mut LearnedPolicy) -> Result<bool> + 'a;

/// One row of a training curve (its fields and columns: [`CURVE_FIELDS`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpisodeRecord {
    pub episode: usize,
    /// Environment steps done when the episode ended.
    pub env_steps: usize,
    pub episode_return: f64,
    pub length: usize,
    pub wall_s: f64,
    /// Core-seconds the run's thread had spent when the episode ended (validation included).
    pub cpu_s: f64,
    /// Mean return of the deterministic policy on the validation episodes, when this episode
    /// was followed by a validation (NaN otherwise).
    pub eval_return: f64,
    /// Means over the updates since the previous record (NaN when there were none).
    pub updates_mean: UpdateMeans,
    pub updates: usize,
}

/// The update metrics a record averages, by name.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateMeans {
    /// SAC: L_Q; A2C: value loss.
    pub critic_loss: f64,
    /// SAC: L_π; A2C: policy loss.
    pub actor_loss: f64,
    /// SAC: L_κ; A2C: NaN.
    pub temperature_loss: f64,
    /// SAC: κ; A2C: NaN.
    pub temperature: f64,
    /// SAC: −E log π; A2C: Gaussian entropy.
    pub entropy: f64,
}

impl UpdateMeans {
    /// In the order of the checkpoint's `window.sums`.
    fn to_array(self) -> [f64; 5] {
        [
            self.critic_loss,
            self.actor_loss,
            self.temperature_loss,
            self.temperature,
            self.entropy,
        ]
    }
    fn from_array(a: [f64; 5]) -> Self {
        let [critic_loss, actor_loss, temperature_loss, temperature, entropy] = a;
        UpdateMeans {
            critic_loss,
            actor_loss,
            temperature_loss,
            temperature,
            entropy,
        }
    }
}

/// Sums of the update metrics since the last record.
#[derive(Default)]
struct Window {
    sums: UpdateMeans,
    n: usize,
}

impl Window {
    fn add(&mut self, m: UpdateMeans) {
        let mut sums = self.sums.to_array();
        for (s, x) in sums.iter_mut().zip(m.to_array()) {
            *s += x;
        }
        self.sums = UpdateMeans::from_array(sums);
        self.n += 1;
    }
    /// The means (NaN when no update happened) and the number of updates; resets the window.
    fn take(&mut self) -> (UpdateMeans, usize) {
        let n = self.n;
        let out = self
            .sums
            .to_array()
            .map(|s| if n == 0 { f64::NAN } else { s / n as f64 });
        *self = Window::default();
        (UpdateMeans::from_array(out), n)
    }
}

impl Persist for Window {
    fn save_to(&self, ck: &mut Checkpoint, prefix: &str) {
        ck.put_f64(&format!("{prefix}.sums"), &self.sums.to_array());
        ck.put_u64(&format!("{prefix}.n"), self.n as u64);
    }
    fn load_from(&mut self, ck: &Checkpoint, prefix: &str) -> Result<()> {
        let mut sums = [0.0; 5];
        sums.copy_from_slice(ck.f64(&format!("{prefix}.sums"), Some(5))?);
        self.sums = UpdateMeans::from_array(sums);
        self.n = ck.usize(&format!("{prefix}.n"))?;
        Ok(())
    }
}

/// How a curve field appears in the curve table.
#[derive(Debug, Clone, Copy)]
pub enum CurveColumn {
    /// An integer column of this name.
    Int(&'static str),
    /// A float column of this name.
    Float(&'static str),
    /// A return as the mean AoI per slot, −value / N, in a float column of this name.
    AoiOfReturn(&'static str),
}

/// One field of [`EpisodeRecord`]: its name in checkpoints (`records.<name>`), how to read and
/// write it, and its columns in the curve table (`curve.parquet`, the sweeps' `_curves`).
pub struct CurveField {
    pub name: &'static str,
    pub get: fn(&EpisodeRecord) -> f64,
    pub set: fn(&mut EpisodeRecord, f64),
    pub columns: &'static [CurveColumn],
}

/// Every field of a training record, in the curve table's column order. The one place that
/// lists them: the checkpoint and the curve table both follow it (integers are exact in f64
/// far beyond any budget).
pub const CURVE_FIELDS: [CurveField; 13] = {
    use CurveColumn::*;
    [
        CurveField {
            name: "episode",
            get: |r| r.episode as f64,
            set: |r, v| r.episode = v as usize,
            columns: &[Int("episode")],
        },
        CurveField {
            name: "env_steps",
            get: |r| r.env_steps as f64,
            set: |r, v| r.env_steps = v as usize,
            columns: &[Int("env_steps")],
        },
        CurveField {
            name: "return",
            get: |r| r.episode_return,
            set: |r, v| r.episode_return = v,
            columns: &[Float("return"), AoiOfReturn("mean_aoi")],
        },
        CurveField {
            name: "wall_s",
            get: |r| r.wall_s,
            set: |r, v| r.wall_s = v,
            columns: &[Float("wall_s")],
        },
        CurveField {
            name: "critic_loss",
            get: |r| r.updates_mean.critic_loss,
            set: |r, v| r.updates_mean.critic_loss = v,
            columns: &[Float("critic_loss")],
        },
        CurveField {
            name: "actor_loss",
            get: |r| r.updates_mean.actor_loss,
            set: |r, v| r.updates_mean.actor_loss = v,
            columns: &[Float("actor_loss")],
        },
        CurveField {
            name: "temperature_loss",
            get: |r| r.updates_mean.temperature_loss,
            set: |r, v| r.updates_mean.temperature_loss = v,
            columns: &[Float("temperature_loss")],
        },
        CurveField {
            name: "temperature",
            get: |r| r.updates_mean.temperature,
            set: |r, v| r.updates_mean.temperature = v,
            columns: &[Float("temperature")],
        },
        CurveField {
            name: "entropy",
            get: |r| r.updates_mean.entropy,
            set: |r, v| r.updates_mean.entropy = v,
            columns: &[Float("entropy")],
        },
        CurveField {
            name: "updates",
            get: |r| r.updates as f64,
            set: |r, v| r.updates = v as usize,
            columns: &[Int("updates")],
        },
        CurveField {
            name: "cpu_s",
            get: |r| r.cpu_s,
            set: |r, v| r.cpu_s = v,
            columns: &[Float("cpu_s")],
        },
        CurveField {
            name: "eval_return",
            get: |r| r.eval_return,
            set: |r, v| r.eval_return = v,
            columns: &[AoiOfReturn("eval_mean_aoi")],
        },
        CurveField {
            name: "length",
            get: |r| r.length as f64,
            set: |r, v| r.length = v as usize,
            columns: &[],
        },
    ]
};

fn save_records(ck: &mut Checkpoint, records: &[EpisodeRecord]) {
    for f in &CURVE_FIELDS {
        let col: Vec<f64> = records.iter().map(f.get).collect();
        ck.put_f64(&format!("records.{}", f.name), &col);
    }
}

fn load_records(ck: &Checkpoint) -> Result<Vec<EpisodeRecord>> {
    let n = ck.usize("episode")?;
    let mut records = vec![EpisodeRecord::default(); n];
    for f in &CURVE_FIELDS {
        for (r, &v) in records
            .iter_mut()
            .zip(ck.f64(&format!("records.{}", f.name), Some(n))?)
        {
            (f.set)(r, v);
        }
    }
    Ok(records)
}

/// A clock that continues the wall time of the records a run resumed with.
fn resumed_clock(records: &[EpisodeRecord]) -> Instant {
    let done = Duration::from_secs_f64(records.last().map_or(0.0, |r| r.wall_s.max(0.0)));
    Instant::now()
        .checked_sub(done)
        .unwrap_or_else(Instant::now)
}

/// The clocks of a run: wall time and core-seconds, both continuing a resumed run's records.
struct Clocks {
    wall: Instant,
    cpu: CpuClock,
}

impl Clocks {
    fn resumed(records: &[EpisodeRecord]) -> Self {
        Clocks {
            wall: resumed_clock(records),
            cpu: CpuClock::resumed_at(records.last().map_or(0.0, |r| r.cpu_s)),
        }
    }
}

fn record(
    episode: usize,
    env_steps: usize,
    ret: f64,
    length: usize,
    clocks: &Clocks,
    w: &mut Window,
) -> EpisodeRecord {
    let (updates_mean, updates) = w.take();
    EpisodeRecord {
        episode,
        env_steps,
        episode_return: ret,
        length,
        wall_s: clocks.wall.elapsed().as_secs_f64(),
        cpu_s: clocks.cpu.elapsed_s(),
        eval_return: f64::NAN,
        updates_mean,
        updates,
    }
}

/// Adds the environment step to a non-finite error's location.
fn at_step(e: Error, step: usize) -> Error {
    match e {
        Error::NonFinite { quantity, location } => Error::NonFinite {
            quantity,
            location: format!("{location} (environment step {step})"),
        },
        other => other,
    }
}

/// The best-validated policy so far: its validation return and what it takes to rebuild it.
#[derive(Debug, Clone)]
struct Best<T> {
    eval_return: f64,
    snapshot: T,
}

impl<T: Persist> Best<T> {
    /// Replaces the snapshot when `eval_return` is higher (the first validation always wins).
    fn offer(best: &mut Option<Self>, eval_return: f64, snapshot: impl FnOnce() -> T) {
        if best.as_ref().is_none_or(|b| eval_return > b.eval_return) {
            *best = Some(Best {
                eval_return,
                snapshot: snapshot(),
            });
        }
    }
    fn save(best: &Option<Self>, ck: &mut Checkpoint) {
        if let Some(b) = best {
            ck.put_f64("best.eval_return", &[b.eval_return]);
            b.snapshot.save_to(ck, "best.snapshot");
        }
    }
    /// Loads the checkpoint's best snapshot, if it has one, into a copy of `template`.
    fn load(ck: &Checkpoint, template: &T) -> Result<Option<Self>>
    where
        T: Clone,
    {
        if !ck.has("best.eval_return") {
            return Ok(None);
        }
        let mut snapshot = template.clone();
        snapshot.load_from(ck, "best.snapshot")?;
        Ok(Some(Best {
            eval_return: ck.f64("best.eval_return", Some(1))?[0],
            snapshot,
        }))
    }
}

/// Mean return of `policy` on the validation episodes.
fn validation_return<E: Env>(
    env: &mut E,
    v: &Validation,
    policy: &mut LearnedPolicy,
) -> Result<f64> {
    let returns = evaluate_returns(env, v.episodes, VALIDATION_SEED_BASE, |o, a| {
        policy.act(o, a)
    })?;
    Ok(crate::stats::mean(&returns))
}

/// One validation point of either run loop: scores `current` on the validation episodes into
/// `record` (with the core-seconds so far), offers the snapshot as the best when `keep_best`,
/// and shows the probe the policy the run would return from here (`policy_of` the best
/// snapshot, else `current`), outside the counted core-seconds. Returns whether the probe
/// ends the run.
fn validation_point<E: Env, T: Persist>(
    val_env: &mut E,
    v: &Validation,
    mut current: LearnedPolicy,
    (best, snapshot, policy_of): (
        &mut Option<Best<T>>,
        impl FnOnce() -> T,
        impl Fn(&T) -> LearnedPolicy,
    ),
    clocks: &mut Clocks,
    probe: Option<&mut Probe>,
    record: &mut EpisodeRecord,
) -> Result<bool> {
    record.eval_return = validation_return(val_env, v, &mut current)?;
    if v.keep_best {
        Best::offer(best, record.eval_return, snapshot);
    }
    record.cpu_s = clocks.cpu.elapsed_s();
    let Some(probe) = probe else {
        return Ok(false);
    };
    let mut returned = match best {
        Some(b) => policy_of(&b.snapshot),
        None => current,
    };
    clocks.cpu.exclude(|| probe(record, &mut returned))
}

/// What the SAC run loop carries from episode to episode besides the agent: exactly what its
/// checkpoint holds (with the agent and the next step).
struct SacProgress {
    buffer: ReplayBuffer,
    explore: ChaCha8Rng,
    replay_rng: ChaCha8Rng,
    window: Window,
    records: Vec<EpisodeRecord>,
    /// The best-validated actor (with `validation.keep_best`).
    best: Option<Best<Mlp>>,
}

impl SacProgress {
    fn save(&self, agent: &Sac, next_step: usize, c: &Checkpointing) -> Result<()> {
        let mut ck = Checkpoint::new();
        agent.save_to(&mut ck, "sac");
        self.buffer.save_to(&mut ck, "replay");
        self.explore.save_to(&mut ck, "explore_rng");
        self.replay_rng.save_to(&mut ck, "replay_rng");
        self.window.save_to(&mut ck, "window");
        save_records(&mut ck, &self.records);
        Best::save(&self.best, &mut ck);
        ck.put_u64("step", next_step as u64);
        ck.put_u64("episode", self.records.len() as u64);
        ck.save(&c.path, &c.fingerprint)
    }

    /// Restores agent and progress; returns the next step.
    fn load(&mut self, agent: &mut Sac, c: &Checkpointing) -> Result<usize> {
        let ck = Checkpoint::load(&c.path, &c.fingerprint)?;
        agent.load_from(&ck, "sac")?;
        self.buffer.load_from(&ck, "replay")?;
        self.explore.load_from(&ck, "explore_rng")?;
        self.replay_rng.load_from(&ck, "replay_rng")?;
        self.window.load_from(&ck, "window")?;
        self.records = load_records(&ck)?;
        self.best = Best::load(&ck, &agent.actor)?;
        ck.usize("step")
    }
}

/// Trains SAC for `max_steps` environment steps (Algorithm 1, with the documented options of
/// [`SacConfig`]). `on_episode` sees every finished episode, `probe` every validation point.
/// Same seed → bit-identical agent and records. With `validation.keep_best` the returned
/// agent's actor is the best-validated one.
///
/// Longer than a screen on purpose: the loop is Algorithm 1's, step by step (act, store,
/// update, record, validate, checkpoint), and cutting it would scatter the state it threads
/// through every phase; each phase's work is a call into `Sac`, `ReplayBuffer` or a helper.
pub fn train_sac<E: Env + Clone>(
    env: &mut E,
    cfg: SacConfig,
    max_steps: usize,
    seed: u64,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
    checkpointing: Option<&Checkpointing>,
    mut probe: Option<&mut Probe>,
) -> Result<Trained<Sac>> {
    let (od, ad) = (env.obs_dim(), env.act_dim());
    let mut agent = Sac::new(cfg, od, ad, seed)?;
    let cfg = agent.cfg.clone();
    let stream = |s: u64| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(s);
        rng
    };
    let mut p = SacProgress {
        buffer: ReplayBuffer::new(cfg.buffer_size.min(max_steps.max(cfg.batch_size)), od, ad),
        explore: stream(2),
        replay_rng: stream(3),
        window: Window::default(),
        records: Vec::new(),
        best: None,
    };
    let mut n_step = NStep::new(cfg.n_step, cfg.gamma);
    let mut val_env = env.clone();
    let mut batch = Batch::new(cfg.batch_size, od, ad);
    let (mut obs, mut next_obs, mut action) = (vec![0f32; od], vec![0f32; od], vec![0f32; ad]);
    let (mut first_step, mut ep_ret, mut ep_len) = (0usize, 0.0, 0usize);
    let mut resumed_at = None;
    if let Some(c) = checkpointing.filter(|c| c.path.exists()) {
        first_step = p.load(&mut agent, c)?;
        resumed_at = Some(p.records.len());
    }
    let mut episode = p.records.len();
    let mut clocks = Clocks::resumed(&p.records);
    let mut last_save = Instant::now();
    let mut stop = false;
    // Episode boundaries are the checkpoints: the environment is rebuilt from its seed here.
    env.reset(train_episode_seed(seed, episode as u64), &mut obs);
    for step in first_step..max_steps {
        if step < cfg.learning_starts {
            action
                .iter_mut()
                .for_each(|a| *a = p.explore.random_range(-1.0..=1.0));
        } else {
            agent.act(&obs, false, &mut action);
        }
        let out = env
            .step(&action, &mut next_obs)
            .map_err(|e| at_step(e, step))?;
        let episode_end = out.terminated || out.truncated;
        n_step.push(
            &mut p.buffer,
            &obs,
            &action,
            out.reward * cfg.reward_scale,
            &next_obs,
            out.terminated,
            episode_end,
        );
        ep_ret += out.reward;
        ep_len += 1;
        if step >= cfg.learning_starts
            && (step + 1) % cfg.update_every == 0
            && p.buffer.len() >= cfg.batch_size
        {
            for _ in 0..cfg.gradient_steps {
                p.buffer.sample(&mut p.replay_rng, &mut batch);
                let m: SacMetrics = agent.update(&batch).map_err(|e| at_step(e, step))?;
                p.window.add(UpdateMeans {
                    critic_loss: m.critic_loss,
                    actor_loss: m.actor_loss,
                    temperature_loss: m.temperature_loss,
                    temperature: m.temperature,
                    entropy: m.entropy,
                });
            }
        }
        if episode_end {
            let mut r = record(episode, step + 1, ep_ret, ep_len, &clocks, &mut p.window);
            let v = &cfg.validation;
            if v.due(episode + 1, step + 1 >= max_steps) {
                let sac_policy = |actor: &Mlp| LearnedPolicy::new(Algo::Sac, actor.clone(), ad);
                stop = validation_point(
                    &mut val_env,
                    v,
                    sac_policy(&agent.actor),
                    (&mut p.best, || agent.actor.clone(), sac_policy),
                    &mut clocks,
                    probe.as_deref_mut(),
                    &mut r,
                )?;
            }
            on_episode(&r);
            p.records.push(r);
            if stop {
                break;
            }
            episode += 1;
            ep_ret = 0.0;
            ep_len = 0;
            env.reset(train_episode_seed(seed, episode as u64), &mut obs);
            if let Some(c) = checkpointing.filter(|c| step + 1 < max_steps && c.due(&last_save)) {
                p.save(&agent, step + 1, c)?;
                last_save = Instant::now();
                if c.stopping() {
                    return Err(c.interrupted(episode));
                }
            }
        } else {
            std::mem::swap(&mut obs, &mut next_obs);
        }
    }
    if let Some(b) = p.best {
        agent.actor = b.snapshot;
    }
    Ok(Trained {
        agent,
        records: p.records,
        resumed_at,
    })
}

/// What the A2C run loop carries across rollouts besides the agent: exactly what its
/// checkpoint holds.
struct A2cProgress {
    reward_norm: Option<crate::nn::norm::RunningNorm>,
    /// Discounted returns of the running episodes (reward normalisation).
    disc_ret: Vec<f64>,
    /// The episode seed each environment is on (a checkpoint rebuilds the environments).
    env_seed: Vec<u64>,
    next_seed: u64,
    window: Window,
    records: Vec<EpisodeRecord>,
    steps: usize,
    /// The best-validated agent (with `validation.keep_best`).
    best: Option<Best<A2c>>,
}

impl A2cProgress {
    fn save(&self, agent: &A2c, c: &Checkpointing) -> Result<()> {
        let mut ck = Checkpoint::new();
        agent.save_to(&mut ck, "a2c");
        if let Some(rn) = &self.reward_norm {
            rn.save_to(&mut ck, "reward_norm");
        }
        ck.put_f64("discounted_return", &self.disc_ret);
        ck.put_u64s("env_seed", &self.env_seed);
        ck.put_u64("next_seed", self.next_seed);
        self.window.save_to(&mut ck, "window");
        save_records(&mut ck, &self.records);
        Best::save(&self.best, &mut ck);
        ck.put_u64("step", self.steps as u64);
        ck.put_u64("episode", self.records.len() as u64);
        ck.save(&c.path, &c.fingerprint)
    }

    fn load(&mut self, agent: &mut A2c, c: &Checkpointing) -> Result<()> {
        let ck = Checkpoint::load(&c.path, &c.fingerprint)?;
        let ne = self.env_seed.len();
        agent.load_from(&ck, "a2c")?;
        if let Some(rn) = self.reward_norm.as_mut() {
            rn.load_from(&ck, "reward_norm")?;
        }
        self.disc_ret
            .copy_from_slice(ck.f64("discounted_return", Some(ne))?);
        self.env_seed
            .copy_from_slice(ck.u64s("env_seed", Some(ne))?);
        self.next_seed = ck.u64("next_seed")?;
        self.window.load_from(&ck, "window")?;
        self.records = load_records(&ck)?;
        self.best = Best::load(&ck, agent)?;
        self.steps = ck.usize("step")?;
        Ok(())
    }
}

/// Generalised advantage estimation over a rollout of `ns` steps × `ne` environments (rows
/// t·ne + e), bootstrapping from `last_values`; writes advantages and returns.
#[allow(clippy::too_many_arguments)]
fn compute_gae(
    rewards: &[f32],
    dones: &[f32],
    values: &[f32],
    last_values: &[f32],
    (ne, ns): (usize, usize),
    gamma: f32,
    lambda: f32,
    rollout: &mut Rollout,
) {
    for (e, &last) in last_values.iter().enumerate().take(ne) {
        let mut gae = 0.0f32;
        for t in (0..ns).rev() {
            let i = t * ne + e;
            let not_done = 1.0 - dones[i];
            let next_value = if t + 1 == ns { last } else { values[i + ne] };
            let delta = rewards[i] + gamma * next_value * not_done - values[i];
            gae = delta + gamma * lambda * not_done * gae;
            rollout.advantages[i] = gae;
            rollout.returns[i] = gae + values[i];
        }
    }
}

/// Trains A2C for at least `max_steps` environment steps (whole rollouts of
/// n_steps × n_envs), with `n_envs` clones of `env` stepping in lockstep. Validation (and
/// `probe`) run after the first update at which another `validation.every_episodes` episodes
/// have finished; the validation return is stored in the latest record.
///
/// Longer than a screen on purpose, like [`train_sac`]: one synchronous-rollout loop (collect
/// n_steps × n_envs with normalisation, anneal, update, record, validate, checkpoint) whose
/// state every phase shares.
pub fn train_a2c<E: Env + Clone>(
    env: &E,
    cfg: A2cConfig,
    max_steps: usize,
    seed: u64,
    on_episode: &mut dyn FnMut(&EpisodeRecord),
    checkpointing: Option<&Checkpointing>,
    mut probe: Option<&mut Probe>,
) -> Result<Trained<A2c>> {
    let (od, ad) = (env.obs_dim(), env.act_dim());
    let mut agent = A2c::new(cfg, od, ad, seed)?;
    let cfg = agent.cfg.clone();
    let (ne, ns) = (cfg.n_envs, cfg.n_steps);
    let mut envs: Vec<E> = (0..ne).map(|_| env.clone()).collect();
    let mut obs = vec![0f32; ne * od];
    let gamma = cfg.gamma as f32;
    let lambda = cfg.gae_lambda as f32;
    let n = ns * ne;
    let mut rollout = Rollout {
        size: n,
        obs: vec![0.0; n * od],
        actions: vec![0.0; n * ad],
        returns: vec![0.0; n],
        advantages: vec![0.0; n],
    };
    let (mut rewards, mut dones, mut values) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
    let (mut actions, mut clipped, mut next_obs) =
        (vec![0f32; ne * ad], vec![0f32; ad], vec![0f32; od]);
    let mut v_one = [0f32];
    let (mut net_obs, mut net_one) = (vec![0f32; ne * od], vec![0f32; od]);
    let mut last_values = vec![0f32; ne];
    let (mut ep_ret, mut ep_len) = (vec![0.0; ne], vec![0usize; ne]);
    let mut p = A2cProgress {
        reward_norm: cfg
            .normalize_reward
            .then(|| crate::nn::norm::RunningNorm::new(1)),
        disc_ret: vec![0.0; ne],
        env_seed: (0..ne as u64).collect(),
        next_seed: ne as u64,
        window: Window::default(),
        records: Vec::new(),
        steps: 0,
        best: None,
    };
    let mut val_env = env.clone();
    let mut resumed_at = None;
    if let Some(c) = checkpointing.filter(|c| c.path.exists()) {
        p.load(&mut agent, c)?;
        resumed_at = Some(p.records.len());
    }
    let mut episode = p.records.len();
    for (e, env) in envs.iter_mut().enumerate() {
        env.reset(
            train_episode_seed(seed, p.env_seed[e]),
            &mut obs[e * od..(e + 1) * od],
        );
    }
    let mut clocks = Clocks::resumed(&p.records);
    let v = cfg.validation.clone();
    // Validation blocks done; a checkpoint is taken after the block check of its rollout.
    let mut val_blocks = p.records.len() / v.every_episodes.max(1);
    let mut last_save = Instant::now();
    while p.steps < max_steps {
        for t in 0..ns {
            let rows = t * ne..(t + 1) * ne;
            if let Some(n) = agent.obs_norm.as_mut() {
                n.update(&obs, ne);
            }
            agent.prepare(&obs, &mut net_obs);
            rollout.obs[rows.start * od..rows.end * od].copy_from_slice(&net_obs);
            agent.values(&net_obs, ne, &mut values[rows.clone()]);
            agent.act(&net_obs, ne, false, &mut actions);
            rollout.actions[rows.start * ad..rows.end * ad].copy_from_slice(&actions);
            for (e, env) in envs.iter_mut().enumerate() {
                for (c, a) in clipped.iter_mut().zip(&actions[e * ad..(e + 1) * ad]) {
                    *c = a.clamp(-1.0, 1.0);
                }
                let out = env
                    .step(&clipped, &mut next_obs)
                    .map_err(|err| at_step(err, p.steps))?;
                p.steps += 1;
                let mut r = out.reward as f32;
                ep_ret[e] += out.reward;
                ep_len[e] += 1;
                let done = out.terminated || out.truncated;
                if let Some(rn) = p.reward_norm.as_mut() {
                    p.disc_ret[e] = p.disc_ret[e] * gamma as f64 + out.reward;
                    rn.update(&[p.disc_ret[e] as f32], 1);
                    r = rn.scale(r, 0);
                    if done {
                        p.disc_ret[e] = 0.0;
                    }
                }
                if out.truncated && !out.terminated {
                    // Bootstrap through a time limit: r + γ V(s_final).
                    agent.prepare(&next_obs, &mut net_one);
                    agent.values(&net_one, 1, &mut v_one);
                    r += gamma * v_one[0];
                }
                rewards[t * ne + e] = r;
                dones[t * ne + e] = done as u8 as f32;
                if done {
                    let w = &mut p.window;
                    let rec = record(episode, p.steps, ep_ret[e], ep_len[e], &clocks, w);
                    on_episode(&rec);
                    p.records.push(rec);
                    episode += 1;
                    ep_ret[e] = 0.0;
                    ep_len[e] = 0;
                    p.env_seed[e] = p.next_seed;
                    p.next_seed += 1;
                    env.reset(
                        train_episode_seed(seed, p.env_seed[e]),
                        &mut obs[e * od..(e + 1) * od],
                    );
                } else {
                    obs[e * od..(e + 1) * od].copy_from_slice(&next_obs);
                }
            }
        }
        agent.prepare(&obs, &mut net_obs);
        agent.values(&net_obs, ne, &mut last_values);
        compute_gae(
            &rewards,
            &dones,
            &values,
            &last_values,
            (ne, ns),
            gamma,
            lambda,
            &mut rollout,
        );
        if cfg.lr_anneal {
            // The fraction left at the rollout's start, so the first update uses `lr`.
            let start = p.steps - n;
            agent.set_lr_fraction(1.0 - start as f64 / max_steps as f64);
        }
        let m: A2cMetrics = agent.update(&rollout).map_err(|e| at_step(e, p.steps))?;
        p.window.add(UpdateMeans {
            critic_loss: m.value_loss,
            actor_loss: m.policy_loss,
            temperature_loss: f64::NAN,
            temperature: f64::NAN,
            entropy: m.entropy,
        });
        let blocks = p.records.len() / v.every_episodes.max(1);
        let is_last = p.steps >= max_steps && !p.records.is_empty();
        if v.enabled() && (blocks > val_blocks || is_last) {
            val_blocks = blocks;
            if let Some(r) = p.records.last_mut() {
                let stop = validation_point(
                    &mut val_env,
                    &v,
                    a2c_policy(&agent),
                    (&mut p.best, || agent.clone(), a2c_policy),
                    &mut clocks,
                    probe.as_deref_mut(),
                    r,
                )?;
                if stop {
                    break;
                }
            }
        }
        // A checkpoint needs every environment at an episode start (fixed-length episodes in
        // lockstep get there every lcm(n_steps, episode length) steps).
        let quiescent = ep_len.iter().all(|&l| l == 0);
        if let Some(c) =
            checkpointing.filter(|c| quiescent && p.steps < max_steps && c.due(&last_save))
        {
            p.save(&agent, c)?;
            last_save = Instant::now();
            if c.stopping() {
                return Err(c.interrupted(episode));
            }
        }
    }
    if let Some(b) = p.best {
        agent = b.snapshot;
    }
    Ok(Trained {
        agent,
        records: p.records,
        resumed_at,
    })
}

/// Mean return of `episodes` episodes of a deterministic policy (`act(obs, action)`), seeds
/// `seed0`, `seed0 + 1`, …
pub fn evaluate_returns<E: Env>(
    env: &mut E,
    episodes: usize,
    seed0: u64,
    mut act: impl FnMut(&[f32], &mut [f32]),
) -> Result<Vec<f64>> {
    let (mut obs, mut next, mut action) = (
        vec![0f32; env.obs_dim()],
        vec![0f32; env.obs_dim()],
        vec![0f32; env.act_dim()],
    );
    let mut returns = Vec::with_capacity(episodes);
    for i in 0..episodes {
        env.reset(seed0 + i as u64, &mut obs);
        let mut ret = 0.0;
        loop {
            act(&obs, &mut action);
            action.iter_mut().for_each(|a| *a = a.clamp(-1.0, 1.0));
            let out = env.step(&action, &mut next)?;
            ret += out.reward;
            std::mem::swap(&mut obs, &mut next);
            if out.terminated || out.truncated {
                break;
            }
        }
        returns.push(ret);
    }
    Ok(returns)
}
