//! The precision of the training networks' matrix products: `f32` everywhere (the default,
//! bit-identical on any x86-64 at one kernel level), or `bf16`: operands rounded to bf16 with
//! f32 sums, on the CPU's AMX tile unit (`crates/rl/src/nn/amx.rs`) where it has one, else on
//! AVX-512 BF16's dot products (`dpbf16.rs`), otherwise as f32 FMA products of the
//! bf16-rounded operands (`linalg`), which any CPU runs. The recipe is the same; the paths sum
//! in different orders (docs/MODEL.md, "Precision of the training products"). Parameters,
//! optimiser state, biases, activations, losses and the temperature are f32 either way.

use std::sync::atomic::{AtomicU8, Ordering};

use serde::{Deserialize, Serialize};

/// The precision of the training updates' matrix products (parameters stay f32).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    #[default]
    /// f32 throughout (every CPU).
    F32,
    /// bf16 products with f32 accumulation: AMX tiles, AVX-512 BF16, or FMA on bf16-rounded
    /// operands.
    Bf16,
}

/// How this CPU computes the bf16 products.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bf16Path {
    /// Intel AMX tiles (`tdpbf16ps`).
    Amx,
    /// AVX-512 BF16's dot products (`vdpbf16ps`) on the tiles' packed operands.
    Avx512Bf16,
    /// f32 FMA (gemm's kernels at the CPU's level) on operands rounded to bf16: every product
    /// of two bf16 numbers is exact in f32, so only the order of the f32 sums differs from AMX.
    Fma,
}

/// The path set for the process ([`Bf16Path::set`]): 0 the best the CPU has, else 1 + the
/// index in [`Bf16Path::ALL`].
static FORCED: AtomicU8 = AtomicU8::new(0);

impl Bf16Path {
    /// Every path, fastest first.
    pub const ALL: [Bf16Path; 3] = [Bf16Path::Amx, Bf16Path::Avx512Bf16, Bf16Path::Fma];

    /// The path of this process: the one set by [`Bf16Path::set`], else the fastest this CPU
    /// has (AMX unless disabled by `UAV_ISAC_DISABLE_AMX`, then AVX-512 BF16, then FMA).
    pub fn detect() -> Self {
        match FORCED.load(Ordering::Relaxed) {
            0 => Self::ALL
                .into_iter()
                .find(|p| p.available().is_ok())
                .unwrap_or(Bf16Path::Fma),
            i => Self::ALL[i as usize - 1],
        }
    }

    /// The kernel of `amx::product` that computes this path's blocks (None for FMA, which
    /// goes through gemm).
    #[cfg(target_arch = "x86_64")]
    pub fn kernel(self) -> Option<super::amx::Kernel> {
        match self {
            Bf16Path::Amx => Some(super::amx::Kernel::Tiles),
            Bf16Path::Avx512Bf16 => Some(super::amx::Kernel::Dot),
            Bf16Path::Fma => None,
        }
    }

    /// Ok when this CPU can run the path; otherwise what it lacks.
    pub fn available(self) -> Result<(), &'static str> {
        #[cfg(target_arch = "x86_64")]
        return self.kernel().map_or(Ok(()), |k| k.available());
        #[cfg(not(target_arch = "x86_64"))]
        match self {
            Bf16Path::Fma => Ok(()),
            _ => Err("it is an x86-64 path"),
        }
    }

    /// Its name in a training's recorded kernel level (`trained_isa`).
    pub fn name(self) -> &'static str {
        match self {
            Bf16Path::Amx => "amx",
            Bf16Path::Avx512Bf16 => "avx512-bf16",
            Bf16Path::Fma => "bf16-fma",
        }
    }

    /// Sets the path of every later bf16 product of the process: `auto` (the fastest the CPU
    /// has) or a path's [`name`](Self::name). Refused, naming what the CPU lacks or the valid
    /// names, when the CPU cannot run it or the name is unknown.
    pub fn set(name: &str) -> Result<(), String> {
        if name == "auto" {
            FORCED.store(0, Ordering::Relaxed);
            return Ok(());
        }
        let Some(i) = Self::ALL.iter().position(|p| p.name() == name) else {
            let names: Vec<&str> = Self::ALL.iter().map(|p| p.name()).collect();
            return Err(format!(
                "unknown bf16 path {name:?} (valid: auto, {})",
                names.join(", ")
            ));
        };
        Self::ALL[i]
            .available()
            .map_err(|why| format!("this CPU cannot run the {name} path: {why}"))?;
        FORCED.store(i as u8 + 1, Ordering::Relaxed);
        Ok(())
    }

    /// The name [`Bf16Path::set`] takes to restore the present setting.
    pub fn setting() -> &'static str {
        match FORCED.load(Ordering::Relaxed) {
            0 => "auto",
            i => Self::ALL[i as usize - 1].name(),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Unknown names and paths the CPU lacks are refused, naming why, and change nothing
    /// (available paths are not set here: the setting is the process's, and other tests run
    /// bf16 products beside this one).
    #[test]
    fn a_path_is_refused_when_unknown_or_missing_from_the_cpu() {
        let before = Bf16Path::detect();
        let err = Bf16Path::set("bf32").unwrap_err();
        assert!(
            err.contains("\"bf32\"") && err.contains("auto, amx, avx512-bf16, bf16-fma"),
            "{err}"
        );
        for path in Bf16Path::ALL {
            if let Err(why) = path.available() {
                let err = Bf16Path::set(path.name()).unwrap_err();
                assert!(err.contains(path.name()) && err.contains(why), "{err}");
            }
        }
        assert_eq!(Bf16Path::detect(), before);
        assert!(
            Bf16Path::Fma.available().is_ok(),
            "every CPU has the FMA path"
        );
        assert_eq!(Bf16Path::setting(), "auto");
    }
}
