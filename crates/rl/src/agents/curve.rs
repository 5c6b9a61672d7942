//! One row of a training curve per finished episode: its fields, how each is stored in a
//! checkpoint and which columns it fills in the curve table, and the window of update metrics a
//! row averages. The one place that lists the fields ([`CURVE_FIELDS`]).

use super::checkpoint::{Checkpoint, Persist};
use crate::error::Result;

/// One row of a training curve (its fields and columns: [`CURVE_FIELDS`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpisodeRecord {
    /// 0-based index of the episode in the run.
    pub episode: usize,
    /// Environment steps done when the episode ended.
    pub env_steps: usize,
    /// Sum of the episode's rewards.
    pub episode_return: f64,
    /// Steps of the episode.
    pub length: usize,
    /// Wall-clock seconds since the run started (over every resume).
    pub wall_s: f64,
    /// Core-seconds the run's thread had spent when the episode ended (validation included).
    pub cpu_s: f64,
    /// Mean return of the deterministic policy on the validation episodes, when this episode
    /// was followed by a validation (NaN otherwise).
    pub eval_return: f64,
    /// Means over the updates since the previous record (NaN when there were none).
    pub updates_mean: UpdateMeans,
    /// Updates since the previous record.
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
pub(crate) struct Window {
    sums: UpdateMeans,
    n: usize,
}

impl Window {
    pub(crate) fn add(&mut self, m: UpdateMeans) {
        let mut sums = self.sums.to_array();
        for (s, x) in sums.iter_mut().zip(m.to_array()) {
            *s += x;
        }
        self.sums = UpdateMeans::from_array(sums);
        self.n += 1;
    }
    /// The means (NaN when no update happened) and the number of updates; resets the window.
    pub(crate) fn take(&mut self) -> (UpdateMeans, usize) {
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
    /// Its name in checkpoints.
    pub name: &'static str,
    /// Reads it from a record.
    pub get: fn(&EpisodeRecord) -> f64,
    /// Writes it into a record.
    pub set: fn(&mut EpisodeRecord, f64),
    /// Its columns in the curve table.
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

pub(crate) fn save_records(ck: &mut Checkpoint, records: &[EpisodeRecord]) {
    for f in &CURVE_FIELDS {
        let col: Vec<f64> = records.iter().map(f.get).collect();
        ck.put_f64(&format!("records.{}", f.name), &col);
    }
}

pub(crate) fn load_records(ck: &Checkpoint) -> Result<Vec<EpisodeRecord>> {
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
