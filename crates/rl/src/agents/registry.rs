//! The learners' registry: the built-in learners, one line each, and those registered at run
//! time; names resolve to handles only here. It imports the learners it lists; they import
//! only [`super::algo`], never this list.

use std::sync::RwLock;

use serde::Deserialize;

use super::algo::Algo;
use super::{a2c, rsac, sac};
use crate::error::{Error, Result};

/// Every built-in learner, in the order of help texts: one line per learner.
pub const BUILTIN: [Algo; 3] = [sac::SAC, a2c::A2C, rsac::RSAC];

/// Learners registered at run time (outside this crate), after the built-in ones.
static REGISTERED: RwLock<Vec<Algo>> = RwLock::new(Vec::new());

/// Adds a learner defined outside this crate, so that files and the command line name it.
/// Registering a learner twice is a no-op; another learner under a taken name is an error.
pub fn register(algo: Algo) -> Result<()> {
    let mut extra = REGISTERED.write().unwrap_or_else(|e| e.into_inner());
    match Algo::all_in(&extra)
        .into_iter()
        .find(|a| a.name() == algo.name())
    {
        Some(a) if a.is_same(algo) => Ok(()),
        Some(_) => Err(Error::param(
            "algo",
            algo.name(),
            "another learner is registered under this name",
        )),
        None => {
            extra.push(algo);
            Ok(())
        }
    }
}

impl Algo {
    /// SAC (Algorithm 1).
    pub const SAC: Algo = sac::SAC;
    /// A2C (Section IV-A's second learned scheme).
    pub const A2C: Algo = a2c::A2C;
    /// R-SAC (the residual learner on the planner).
    pub const RSAC: Algo = rsac::RSAC;

    /// Every registered algorithm, the built-in ones first.
    pub fn all() -> Vec<Algo> {
        Self::all_in(&REGISTERED.read().unwrap_or_else(|e| e.into_inner()))
    }

    fn all_in(extra: &[Algo]) -> Vec<Algo> {
        BUILTIN.iter().chain(extra).copied().collect()
    }

    /// The names of every registered algorithm, for error messages.
    pub fn names() -> String {
        let names: Vec<_> = Self::all().iter().map(|a| a.name()).collect();
        names.join(", ")
    }
}

impl std::str::FromStr for Algo {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Algo::all()
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| Error::param("algo", s, format!("valid algorithms: {}", Algo::names())))
    }
}

impl<'de> Deserialize<'de> for Algo {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        name.parse().map_err(|_| {
            serde::de::Error::custom(format!(
                "unknown algorithm `{name}`; valid algorithms: {}",
                Algo::names()
            ))
        })
    }
}
