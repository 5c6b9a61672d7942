//! The precision of the training networks' matrix products: `f32` everywhere (the default,
//! bit-identical on any x86-64), or `bf16` operands with f32 sums on the CPU's AMX tile unit
//! (`crates/rl/src/nn/amx.rs`). Parameters, optimiser state, biases, activations, losses and the
//! temperature are f32 either way.

use serde::{Deserialize, Serialize};

/// The precision of the training updates' matrix products (parameters stay f32).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    #[default]
    /// f32 throughout (every CPU).
    F32,
    /// bf16 products with f32 accumulation, on AMX tiles.
    Bf16,
}

impl Precision {
    /// Whether this is f32.
    pub fn is_f32(&self) -> bool {
        *self == Precision::F32
    }

    /// Ok when this machine can compute at this precision; otherwise what it lacks.
    pub fn check(&self) -> Result<(), &'static str> {
        match self {
            Precision::F32 => Ok(()),
            #[cfg(target_arch = "x86_64")]
            Precision::Bf16 => super::amx::available(),
            #[cfg(not(target_arch = "x86_64"))]
            Precision::Bf16 => Err("bf16 products need an x86-64 CPU with AMX"),
        }
    }
}

impl std::fmt::Display for Precision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Precision::F32 => "f32",
            Precision::Bf16 => "bf16",
        })
    }
}
