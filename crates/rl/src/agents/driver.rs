//! The one training driver (argmin's executor, Stable-Baselines3's `learn()`): a [`Learner`]
//! collects experience and updates in its own way; the driver owns everything around it — the
//! step budget, the curve, validation and the best-kept policy, checkpoints and resume, the
//! interruption flag, and the environment step attached to a non-finite error.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::checkpoint::{Checkpoint, Persist};
use super::curve::{load_records, save_records, EpisodeRecord, UpdateMeans, Window};
use super::policy::LearnedPolicy;
use super::validation::{CpuClock, Validation, VALIDATION_SEED_BASE};
use crate::error::{Error, Result, SimError};
use uav_isac_sim::env::Env;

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
    /// The agent the run returns: keep-best's snapshot in place when validation kept one.
    pub agent: A,
    /// The deterministic policy as training ended, whatever keep-best kept (so that the final
    /// and the kept policy can be judged side by side).
    pub final_policy: LearnedPolicy,
    /// One record per finished episode.
    pub records: Vec<EpisodeRecord>,
    /// Finished episodes at the checkpoint this run resumed from (None: a fresh start).
    pub resumed_at: Option<usize>,
}

/// Sees each validation point: the record (its `eval_return` set) and the policy the run would
/// return if it stopped there; returning `true` ends the run there (a budget reached, not an
/// error). The time it takes is not counted in the records' `cpu_s`.
pub type Probe<'a> = dyn FnMut(&EpisodeRecord, &mut LearnedPolicy) -> Result<bool> + 'a;

/// What an algorithm brings to the driver: how it collects and updates, what its checkpoint
/// holds besides the driver's own state, and the policy it would return.
pub trait Learner {
    /// What keep-best stores of the best-validated learner (an actor, or a whole agent when its
    /// policy needs more, such as observation statistics).
    type Snapshot: Persist + Clone;
    /// The trained agent the run returns.
    type Agent;
    /// Collects and updates up to the next point where the driver may validate, checkpoint or
    /// stop (an episode end, a rollout's update); reports finished episodes and update metrics
    /// to `feed`. An off-policy learner stops at `max_steps`; an on-policy one finishes its
    /// rollout (its budget is whole rollouts). Errors carry the environment step ([`at_step`]).
    fn advance(&mut self, max_steps: usize, feed: &mut Feed) -> Result<()>;
    /// Environment steps done so far.
    fn steps(&self) -> usize;
    /// Whether a checkpoint taken now resumes bit-identically (no environment mid-episode).
    fn at_rest(&self) -> bool;
    /// Its state besides the curve, the metrics window, the counters and the best snapshot.
    fn save_to(&self, ck: &mut Checkpoint);
    /// Restores what [`Learner::save_to`] wrote; `episodes` is the number of finished episodes.
    fn load_from(&mut self, ck: &Checkpoint, episodes: usize) -> Result<()>;
    /// What keep-best would keep of the learner as it is now.
    fn snapshot(&self) -> Self::Snapshot;
    /// The deterministic policy of the learner as it is now.
    fn policy(&self) -> LearnedPolicy;
    /// The deterministic policy of a snapshot.
    fn policy_of(&self, snapshot: &Self::Snapshot) -> LearnedPolicy;
    /// The trained agent, with `best` in place when keep-best found one.
    fn finish(self, best: Option<Self::Snapshot>) -> Self::Agent;
}

/// Where a learner reports while it collects: finished episodes become curve records (with the
/// driver's clocks and the update window), update metrics go into the window.
pub struct Feed<'a> {
    clocks: &'a Clocks,
    window: &'a mut Window,
    fresh: &'a mut Vec<EpisodeRecord>,
    episodes: usize,
}

impl Feed<'_> {
    /// An episode of `length` steps and return `ret` ended when `env_steps` steps were done.
    pub fn episode_done(&mut self, env_steps: usize, ret: f64, length: usize) {
        let (updates_mean, updates) = self.window.take();
        self.fresh.push(EpisodeRecord {
            episode: self.episodes,
            env_steps,
            episode_return: ret,
            length,
            wall_s: self.clocks.wall.elapsed().as_secs_f64(),
            cpu_s: self.clocks.cpu.elapsed_s(),
            eval_return: f64::NAN,
            updates_mean,
            updates,
        });
        self.episodes += 1;
    }
    /// One update's metrics.
    pub fn updated(&mut self, m: UpdateMeans) {
        self.window.add(m);
    }
    /// Finished episodes so far, this call's included.
    pub fn episodes(&self) -> usize {
        self.episodes
    }
}

/// Adds the environment step to a non-finite error's location.
pub fn at_step(e: impl Into<Error>, step: usize) -> Error {
    match e.into() {
        Error::Sim(SimError::NonFinite { quantity, location }) => {
            Error::non_finite(quantity, format!("{location} (environment step {step})"))
        }
        other => other,
    }
}

/// The clocks of a run: wall time and core-seconds, both continuing a resumed run's records.
struct Clocks {
    wall: Instant,
    cpu: CpuClock,
}

impl Clocks {
    fn resumed(records: &[EpisodeRecord]) -> Self {
        let done = Duration::from_secs_f64(records.last().map_or(0.0, |r| r.wall_s.max(0.0)));
        Clocks {
            wall: Instant::now()
                .checked_sub(done)
                .unwrap_or_else(Instant::now),
            cpu: CpuClock::resumed_at(records.last().map_or(0.0, |r| r.cpu_s)),
        }
    }
}

/// The best-validated snapshot so far and its validation return.
struct Best<T> {
    eval_return: f64,
    snapshot: T,
}

/// What the driver itself carries from one advance to the next (and checkpoints).
struct State<T> {
    window: Window,
    records: Vec<EpisodeRecord>,
    best: Option<Best<T>>,
}

impl<T: Persist + Clone> State<T> {
    fn save<L: Learner<Snapshot = T>>(&self, learner: &L, c: &Checkpointing) -> Result<()> {
        let mut ck = Checkpoint::new();
        learner.save_to(&mut ck);
        self.window.save_to(&mut ck, "window");
        save_records(&mut ck, &self.records);
        if let Some(b) = &self.best {
            ck.put_f64("best.eval_return", &[b.eval_return]);
            b.snapshot.save_to(&mut ck, "best.snapshot");
        }
        ck.put_u64("step", learner.steps() as u64);
        ck.put_u64("episode", self.records.len() as u64);
        ck.save(&c.path, &c.fingerprint)
    }

    fn load<L: Learner<Snapshot = T>>(learner: &mut L, c: &Checkpointing) -> Result<Self> {
        let ck = Checkpoint::load(&c.path, &c.fingerprint)?;
        let records = load_records(&ck)?;
        learner.load_from(&ck, records.len())?;
        let mut window = Window::default();
        window.load_from(&ck, "window")?;
        let best = if ck.has("best.eval_return") {
            let mut snapshot = learner.snapshot();
            snapshot.load_from(&ck, "best.snapshot")?;
            Some(Best {
                eval_return: ck.f64("best.eval_return", Some(1))?[0],
                snapshot,
            })
        } else {
            None
        };
        Ok(State {
            window,
            records,
            best,
        })
    }
}

/// The run's hooks: every finished episode, every validation point, and checkpointing.
pub struct Hooks<'a, 'p> {
    /// Sees every finished episode's record.
    pub on_episode: &'a mut dyn FnMut(&EpisodeRecord),
    /// Where and how often the run checkpoints (None: never).
    pub checkpointing: Option<&'a Checkpointing>,
    /// Sees each validation point (None: nothing does).
    pub probe: Option<&'a mut Probe<'p>>,
}

/// Runs `learner` for `max_steps` environment steps. After an advance in which another
/// `validation.every_episodes` episodes finished (and after the last), the latest record gets
/// the validation return of the current policy on `val_env`, keep-best offers it, and the
/// probe sees the policy the run would return; `on_episode` then sees the advance's records.
/// Same seed → bit-identical agent and records; a run resumed from its checkpoint is
/// bit-identical to an uninterrupted one.
pub fn drive<L: Learner, E: Env>(
    mut learner: L,
    mut val_env: E,
    validation: &Validation,
    max_steps: usize,
    hooks: Hooks,
) -> Result<Trained<L::Agent>> {
    let Hooks {
        on_episode,
        checkpointing,
        mut probe,
    } = hooks;
    let resume = checkpointing.filter(|c| c.path.exists());
    let mut s = match resume {
        Some(c) => State::load(&mut learner, c)?,
        None => State {
            window: Window::default(),
            records: Vec::new(),
            best: None,
        },
    };
    let resumed_at = resume.map(|_| s.records.len());
    let mut clocks = Clocks::resumed(&s.records);
    let every = validation.every_episodes.max(1);
    let mut val_blocks = s.records.len() / every;
    let mut last_save = Instant::now();
    let mut fresh = Vec::new();
    while learner.steps() < max_steps {
        let mut feed = Feed {
            clocks: &clocks,
            window: &mut s.window,
            fresh: &mut fresh,
            episodes: s.records.len(),
        };
        learner.advance(max_steps, &mut feed)?;
        let first_new = s.records.len();
        s.records.append(&mut fresh);
        let blocks = s.records.len() / every;
        let is_last = learner.steps() >= max_steps && !s.records.is_empty();
        let mut stop = false;
        if validation.enabled() && (blocks > val_blocks || is_last) {
            val_blocks = blocks;
            stop = validation_point(
                &mut val_env,
                validation,
                &learner,
                &mut s,
                &mut clocks,
                &mut probe,
            )?;
        }
        s.records[first_new..].iter().for_each(&mut *on_episode);
        if stop {
            break;
        }
        if let Some(c) = checkpointing
            .filter(|c| learner.at_rest() && learner.steps() < max_steps && c.due(&last_save))
        {
            s.save(&learner, c)?;
            last_save = Instant::now();
            if c.stopping() {
                return Err(c.interrupted(s.records.len()));
            }
        }
    }
    Ok(Trained {
        final_policy: learner.policy(),
        agent: learner.finish(s.best.map(|b| b.snapshot)),
        records: s.records,
        resumed_at,
    })
}

/// One validation point: scores the current policy on the validation episodes into the latest
/// record (with the core-seconds so far), offers its snapshot as the best when `keep_best`, and
/// shows the probe the policy the run would return from here, outside the counted
/// core-seconds. Returns whether the probe ends the run.
fn validation_point<L: Learner, E: Env>(
    val_env: &mut E,
    v: &Validation,
    learner: &L,
    s: &mut State<L::Snapshot>,
    clocks: &mut Clocks,
    probe: &mut Option<&mut Probe>,
) -> Result<bool> {
    let mut current = learner.policy();
    let returns = evaluate_returns(val_env, v.episodes, VALIDATION_SEED_BASE, |o, a| {
        current.act(o, a)
    })?;
    let eval_return = uav_isac_sim::stats::mean(&returns);
    if v.keep_best && s.best.as_ref().is_none_or(|b| eval_return > b.eval_return) {
        s.best = Some(Best {
            eval_return,
            snapshot: learner.snapshot(),
        });
    }
    let Some(record) = s.records.last_mut() else {
        return Ok(false);
    };
    record.eval_return = eval_return;
    record.cpu_s = clocks.cpu.elapsed_s();
    let Some(probe) = probe.as_deref_mut() else {
        return Ok(false);
    };
    let mut returned = match &s.best {
        Some(b) => learner.policy_of(&b.snapshot),
        None => current,
    };
    let record = *record;
    clocks.cpu.exclude(|| probe(&record, &mut returned))
}

/// Returns of `episodes` episodes of a deterministic policy (`act(obs, action)`), seeds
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
