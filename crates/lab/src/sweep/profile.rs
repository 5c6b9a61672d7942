//! Budget profiles: each learner's training episodes by name, the evaluation episodes, the
//! replicate seeds and the networks' widths and precision; the built-in smoke, quick and paper
//! profiles.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use uav_isac_rl::agents::Algo;
use uav_isac_rl::nn::Precision;
use uav_isac_sim::yaml;

/// Training and evaluation budget of a profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ProfileForm", into = "ProfileForm")]
pub struct Profile {
    /// Training episodes per job, by learner name. A learner the profile names none for takes
    /// what its algorithm derives (R-SAC: a tenth of SAC's, at least 1; it starts from the
    /// planner, and a step costs more), or its jobs are an error.
    pub episodes: BTreeMap<String, usize>,
    /// Evaluation episodes (seeds 100, 101, …).
    pub eval_episodes: usize,
    /// Replicate training seeds 0..seeds (overrides the file's `seeds` when given).
    pub seeds: Option<usize>,
    /// Hidden widths of every learner's networks (default: each algorithm's own).
    pub hidden: Option<Vec<usize>>,
    /// Precision of every learner's training products (default: each algorithm's own, f32).
    pub precision: Option<Precision>,
    /// At most this many held-out episodes per `holdout` job: caps a sweep file's
    /// `holdout_episodes` (smoke: 3, so a smoke sweep stays seconds; none elsewhere).
    pub holdout_episodes: Option<usize>,
}

/// The suffix of a learner's episodes key in a profile (`sac_episodes`).
const EPISODES_SUFFIX: &str = "_episodes";

/// A profile as written: each learner's episodes as `<name>_episodes` (the form of every
/// sweep file and table so far) or in one `episodes: {<name>: n}` map.
#[derive(Serialize, Deserialize)]
struct ProfileForm {
    #[serde(default, skip_serializing)]
    episodes: BTreeMap<String, usize>,
    /// `<name>_episodes` keys, in registry order when written (and, read, any other key:
    /// refused).
    #[serde(flatten)]
    keyed: yaml::Mapping,
    eval_episodes: usize,
    #[serde(default)]
    seeds: Option<usize>,
    #[serde(default)]
    hidden: Option<Vec<usize>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    precision: Option<Precision>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    holdout_episodes: Option<usize>,
}

impl TryFrom<ProfileForm> for Profile {
    type Error = String;
    fn try_from(f: ProfileForm) -> std::result::Result<Self, String> {
        if let Some(n) = f.holdout_episodes.filter(|n| !(1..=100_000).contains(n)) {
            return Err(format!("holdout_episodes: {n}: valid range 1..=100000"));
        }
        let mut episodes = f.episodes;
        for name in episodes.keys() {
            name.parse::<Algo>()
                .map_err(|e| format!("episodes.{name}: {e}"))?;
        }
        for (key, v) in f.keyed {
            let key = yaml::to_inline(&key);
            let learner = key
                .strip_suffix(EPISODES_SUFFIX)
                .filter(|n| n.parse::<Algo>().is_ok())
                .ok_or_else(|| {
                    let keyed: Vec<String> = Algo::all()
                        .iter()
                        .map(|a| format!("{}{EPISODES_SUFFIX}", a.name()))
                        .collect();
                    format!(
                        "unknown field `{key}`; valid fields: episodes, {}, eval_episodes, seeds, hidden, precision, holdout_episodes",
                        keyed.join(", ")
                    )
                })?;
            let n = yaml::from_value::<usize>(v).map_err(|e| format!("{key}: {e}"))?;
            if episodes.insert(learner.to_string(), n).is_some() {
                return Err(format!("{key}: also given in episodes.{learner}"));
            }
        }
        Ok(Profile {
            episodes,
            eval_episodes: f.eval_episodes,
            seeds: f.seeds,
            hidden: f.hidden,
            precision: f.precision,
            holdout_episodes: f.holdout_episodes,
        })
    }
}

impl From<Profile> for ProfileForm {
    fn from(p: Profile) -> Self {
        let mut keyed = yaml::Mapping::new();
        for algo in Algo::all() {
            if let Some(&n) = p.episodes.get(algo.name()) {
                keyed.insert(format!("{}{EPISODES_SUFFIX}", algo.name()).into(), n.into());
            }
        }
        ProfileForm {
            episodes: BTreeMap::new(),
            keyed,
            eval_episodes: p.eval_episodes,
            seeds: p.seeds,
            hidden: p.hidden,
            precision: p.precision,
            holdout_episodes: p.holdout_episodes,
        }
    }
}

impl Profile {
    /// Training episodes of `algo`'s jobs; an error naming the profile when it gives none.
    pub fn episodes(&self, algo: Algo, profile: &str) -> Result<usize> {
        algo.episodes(&self.episodes).ok_or_else(|| {
            Error::param(
                &format!("profiles.{profile}.{}{EPISODES_SUFFIX}", algo.name()),
                "none",
                "the profile names no training episodes for this learner",
            )
        })
    }
}

/// The built-in profiles; a sweep file may override them or add its own.
pub fn builtin_profiles() -> BTreeMap<String, Profile> {
    let p = |sac: usize, a2c: usize, eval, seeds, hidden: Option<Vec<usize>>| Profile {
        episodes: BTreeMap::from([
            (Algo::SAC.name().to_string(), sac),
            (Algo::A2C.name().to_string(), a2c),
        ]),
        eval_episodes: eval,
        seeds,
        hidden,
        precision: None,
        holdout_episodes: None,
    };
    // smoke: one seed and tiny networks, every code path in seconds. quick and paper use the
    // file's seeds.
    BTreeMap::from([
        (
            "smoke".to_string(),
            Profile {
                holdout_episodes: Some(3),
                ..p(4, 8, 3, Some(1), Some(vec![16, 16]))
            },
        ),
        ("quick".to_string(), p(5_000, 100_000, 100, None, None)),
        // quick with bf16 products, on the CPU's fastest bf16 path (docs/MODEL.md).
        (
            "quick-bf16".to_string(),
            Profile {
                precision: Some(Precision::Bf16),
                ..p(5_000, 100_000, 100, None, None)
            },
        ),
        ("paper".to_string(), p(10_000, 10_000, 100, None, None)),
        // The paper's budget with bf16 products, on the CPU's fastest bf16 path (`paper` is
        // the same protocol in f32).
        (
            "paper-bf16".to_string(),
            Profile {
                precision: Some(Precision::Bf16),
                ..p(10_000, 10_000, 100, None, None)
            },
        ),
    ])
}
