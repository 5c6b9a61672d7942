//! The schemes that can act on the ISAC environment, by the names used on the command line, in
//! sweep files and in result tables.

use std::fmt;
use std::str::FromStr;

use crate::baselines::{kf_follow::KfFollow, kf_rand::KfRand, sags::Sags, Policy};
use crate::error::Error;

/// A non-learning scheme (the learned ones are added by the agents).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Scheme {
    Sags,
    KfRand,
    KfFollow,
}

impl Scheme {
    pub const ALL: [Scheme; 3] = [Scheme::Sags, Scheme::KfRand, Scheme::KfFollow];

    pub fn name(self) -> &'static str {
        match self {
            Scheme::Sags => "sags",
            Scheme::KfRand => "kf-rand",
            Scheme::KfFollow => "kf-follow",
        }
    }

    /// A fresh policy of this scheme.
    pub fn policy(self) -> Box<dyn Policy> {
        match self {
            Scheme::Sags => Box::new(Sags),
            Scheme::KfRand => Box::new(KfRand::default()),
            Scheme::KfFollow => Box::new(KfFollow),
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scheme {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Scheme::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| {
                Error::param(
                    "scheme",
                    s,
                    format!(
                        "valid schemes: {}",
                        Scheme::ALL.map(|x| x.name()).join(", ")
                    ),
                )
            })
    }
}
