//! Uniform experience replay (Section III-D, "Replay Buffer"): a ring of transitions
//! (s, a, r, s′, terminated, γ^m) and sampling into a preallocated batch, and the n-step
//! accumulator that turns m ≤ n consecutive slots into one transition.

use std::collections::VecDeque;

use rand::Rng;

/// A mini-batch of transitions, row-major.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    /// Rows.
    pub size: usize,
    /// s, row-major.
    pub obs: Vec<f32>,
    /// a, row-major.
    pub act: Vec<f32>,
    /// r, one per row.
    pub reward: Vec<f32>,
    /// s′, row-major.
    pub next_obs: Vec<f32>,
    /// 1 for a terminal s′ (no bootstrap), 0 otherwise — truncation is not terminal.
    pub done: Vec<f32>,
    /// γ^m, the discount of the bootstrap term of a transition spanning m steps.
    pub discount: Vec<f32>,
}

impl Batch {
    /// A zeroed batch of `size` rows.
    pub fn new(size: usize, obs_dim: usize, act_dim: usize) -> Self {
        Batch {
            size,
            obs: vec![0.0; size * obs_dim],
            act: vec![0.0; size * act_dim],
            reward: vec![0.0; size],
            next_obs: vec![0.0; size * obs_dim],
            done: vec![0.0; size],
            discount: vec![0.0; size],
        }
    }
}

/// A ring buffer of transitions (FIFO once full), sampled uniformly.
#[derive(Debug, Clone)]
pub struct ReplayBuffer {
    obs_dim: usize,
    act_dim: usize,
    capacity: usize,
    len: usize,
    pos: usize,
    obs: Vec<f32>,
    act: Vec<f32>,
    reward: Vec<f32>,
    next_obs: Vec<f32>,
    done: Vec<f32>,
    discount: Vec<f32>,
}

impl ReplayBuffer {
    /// An empty buffer of `capacity` transitions.
    pub fn new(capacity: usize, obs_dim: usize, act_dim: usize) -> Self {
        ReplayBuffer {
            obs_dim,
            act_dim,
            capacity,
            len: 0,
            pos: 0,
            obs: vec![0.0; capacity * obs_dim],
            act: vec![0.0; capacity * act_dim],
            reward: vec![0.0; capacity],
            next_obs: vec![0.0; capacity * obs_dim],
            done: vec![0.0; capacity],
            discount: vec![0.0; capacity],
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Stores one transition whose bootstrap term is discounted by `discount` (γ for a
    /// one-step transition, γ^m for m steps).
    pub fn push(
        &mut self,
        obs: &[f32],
        act: &[f32],
        reward: f64,
        next_obs: &[f32],
        terminated: bool,
        discount: f32,
    ) {
        let (o, a, i) = (self.obs_dim, self.act_dim, self.pos);
        self.discount[i] = discount;
        self.obs[i * o..(i + 1) * o].copy_from_slice(obs);
        self.act[i * a..(i + 1) * a].copy_from_slice(act);
        self.reward[i] = reward as f32;
        self.next_obs[i * o..(i + 1) * o].copy_from_slice(next_obs);
        self.done[i] = terminated as u8 as f32;
        self.pos = (self.pos + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Fills `batch` with `batch.size` transitions drawn uniformly with replacement.
    pub fn sample(&self, rng: &mut impl Rng, batch: &mut Batch) {
        let (o, a) = (self.obs_dim, self.act_dim);
        for b in 0..batch.size {
            let i = rng.random_range(0..self.len);
            batch.obs[b * o..(b + 1) * o].copy_from_slice(&self.obs[i * o..(i + 1) * o]);
            batch.act[b * a..(b + 1) * a].copy_from_slice(&self.act[i * a..(i + 1) * a]);
            batch.reward[b] = self.reward[i];
            batch.next_obs[b * o..(b + 1) * o].copy_from_slice(&self.next_obs[i * o..(i + 1) * o]);
            batch.done[b] = self.done[i];
            batch.discount[b] = self.discount[i];
        }
    }
}

/// Only the filled rows are stored: a checkpoint early in a run stays small.
impl super::checkpoint::Persist for ReplayBuffer {
    fn save_to(&self, ck: &mut super::checkpoint::Checkpoint, prefix: &str) {
        let (n, o, a) = (self.len, self.obs_dim, self.act_dim);
        ck.put_f32(&format!("{prefix}.obs"), &self.obs[..n * o]);
        ck.put_f32(&format!("{prefix}.act"), &self.act[..n * a]);
        ck.put_f32(&format!("{prefix}.reward"), &self.reward[..n]);
        ck.put_f32(&format!("{prefix}.next_obs"), &self.next_obs[..n * o]);
        ck.put_f32(&format!("{prefix}.done"), &self.done[..n]);
        ck.put_f32(&format!("{prefix}.discount"), &self.discount[..n]);
        ck.put_u64s(
            &format!("{prefix}.len_pos_capacity"),
            &[n as u64, self.pos as u64, self.capacity as u64],
        );
    }
    fn load_from(
        &mut self,
        ck: &super::checkpoint::Checkpoint,
        prefix: &str,
    ) -> crate::error::Result<()> {
        let lpc = ck.u64s(&format!("{prefix}.len_pos_capacity"), Some(3))?;
        let (n, pos, cap) = (lpc[0] as usize, lpc[1] as usize, lpc[2] as usize);
        if cap != self.capacity || n > cap || pos >= cap.max(1) {
            return Err(ck.error(format!(
                "replay buffer of capacity {cap} (len {n}, pos {pos}); this run needs capacity {}",
                self.capacity
            )));
        }
        let (o, a) = (self.obs_dim, self.act_dim);
        self.obs[..n * o].copy_from_slice(ck.f32(&format!("{prefix}.obs"), Some(n * o))?);
        self.act[..n * a].copy_from_slice(ck.f32(&format!("{prefix}.act"), Some(n * a))?);
        self.reward[..n].copy_from_slice(ck.f32(&format!("{prefix}.reward"), Some(n))?);
        self.next_obs[..n * o].copy_from_slice(ck.f32(&format!("{prefix}.next_obs"), Some(n * o))?);
        self.done[..n].copy_from_slice(ck.f32(&format!("{prefix}.done"), Some(n))?);
        self.discount[..n].copy_from_slice(ck.f32(&format!("{prefix}.discount"), Some(n))?);
        self.len = n;
        self.pos = pos;
        Ok(())
    }
}

/// Turns consecutive steps of one episode into n-step transitions
/// (s_t, a_t, Σ_{j<m} γ^j r_{t+j}, s_{t+m}, terminated_{t+m−1}, γ^m) with m = n, or fewer at
/// the episode's end (every step still starts one transition). With n = 1 it passes each
/// step through unchanged, with discount γ.
#[derive(Debug, Clone)]
pub struct NStep {
    n: usize,
    gamma: f64,
    /// (s, a, r) of the steps whose transition is not yet complete, oldest first.
    pending: VecDeque<(Vec<f32>, Vec<f32>, f64)>,
    /// Spare (s, a) buffers, so a step allocates nothing once the window is full.
    spare: Vec<(Vec<f32>, Vec<f32>)>,
}

impl NStep {
    /// An n-step window with discount `gamma`.
    pub fn new(n: usize, gamma: f64) -> Self {
        NStep {
            n: n.max(1),
            gamma,
            pending: VecDeque::with_capacity(n + 1),
            spare: Vec::new(),
        }
    }

    /// Steps waiting for their transition (zero at every episode boundary).
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// Adds one step; pushes every transition it completes into `buffer`. `episode_end`
    /// (terminated or truncated) flushes the window with shorter transitions.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        buffer: &mut ReplayBuffer,
        obs: &[f32],
        act: &[f32],
        reward: f64,
        next_obs: &[f32],
        terminated: bool,
        episode_end: bool,
    ) {
        let (mut o, mut a) = self.spare.pop().unwrap_or_default();
        o.clear();
        o.extend_from_slice(obs);
        a.clear();
        a.extend_from_slice(act);
        self.pending.push_back((o, a, reward));
        while self.pending.len() == self.n || (episode_end && !self.pending.is_empty()) {
            let (mut ret, mut discount) = (0.0f64, 1.0f64);
            for (_, _, r) in &self.pending {
                ret += discount * r;
                discount *= self.gamma;
            }
            let (o, a, _) = self.pending.pop_front().expect("non-empty window");
            // For m = 1 this is exactly r and γ: the one-step target bit for bit.
            buffer.push(&o, &a, ret, next_obs, terminated, discount as f32);
            self.spare.push((o, a));
        }
    }
}
