//! The precision of the training networks' matrix products: `f32` everywhere (the default,
//! bit-identical on any x86-64 at one kernel level), or `bf16`: operands rounded to bf16 with
//! f32 sums, on the CPU's AMX tile unit (`crates/rl/src/nn/amx.rs`) where it has one, otherwise
//! as f32 FMA products of the bf16-rounded operands (`linalg`), which any CPU runs. The recipe
//! is the same; the two paths sum in different orders (docs/MODEL.md, "Precision of the
//! training products"). Parameters, optimiser state, biases, activations, losses and the
//! temperature are f32 either way.

use serde::{Deserialize, Serialize};

/// The precision of the training updates' matrix products (parameters stay f32).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    #[default]
    /// f32 throughout (every CPU).
    F32,
    /// bf16 products with f32 accumulation: AMX tiles, or FMA on bf16-rounded operands.
    Bf16,
}

/// How this CPU computes the bf16 products.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bf16Path {
    /// Intel AMX tiles (`tdpbf16ps`).
    Amx,
    /// f32 FMA (gemm's kernels at the CPU's level) on operands rounded to bf16: every product
    /// of two bf16 numbers is exact in f32, so only the order of the f32 sums differs from AMX.
    Fma,
}

impl Bf16Path {
    /// The path of this process: AMX when the CPU has it and it is not disabled
    /// (`UAV_ISAC_DISABLE_AMX`), else FMA.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        if super::amx::available().is_ok() {
            return Bf16Path::Amx;
        }
        Bf16Path::Fma
    }

    /// Its name in a training's recorded kernel level (`trained_isa`).
    pub fn name(self) -> &'static str {
        match self {
            Bf16Path::Amx => "amx",
            Bf16Path::Fma => "bf16-fma",
        }
    }
}

impl Precision {
    /// Whether this is f32.
    pub fn is_f32(&self) -> bool {
        *self == Precision::F32
    }

    /// Ok when this machine can compute at this precision; otherwise what it lacks. Every CPU
    /// can: bf16 falls back to FMA on bf16-rounded operands without AMX.
    pub fn check(&self) -> Result<(), &'static str> {
        Ok(())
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
