//! bf16 matrix products with f32 accumulation on AVX-512 BF16's dot-product instruction
//! (`vdpbf16ps`), the `precision: bf16` path of CPUs that have it without AMX tiles (AMD Zen 4
//! and later, Intel Cooper Lake).
//!
//! The operands are packed exactly as for the tiles (`amx.rs`: A in rows of bf16 k-pairs, B in
//! rows of k-pairs interleaved by column), and [`block`] computes the same 32 × 32 block of C
//! from them, so `amx::product` drives both. One `vdpbf16ps` adds, per f32 lane j, the two
//! products of a k-pair: a u32 of A (one row's pair, broadcast) against 16 columns' pairs of B.
//! [`block`] runs eight rows × 32 columns at a time (16 accumulators) and walks k in order, so
//! its sums have a fixed order: the same inputs give the same bits on every run on one CPU.
//!
//! The kernel is written once over [`Lanes`], the few vector operations it needs, with two
//! implementations: the instruction itself ([`Avx512`]) and a scalar emulation of it
//! ([`Emulated`], after the pseudo-code of Intel's SDM: the odd element's product first, each
//! a fused multiply-add rounded to nearest, subnormals flushed). The emulation lets the
//! kernel's indexing be tested on any CPU; on a CPU with the instruction the tests check the
//! instruction's products against the exact sum, not against the emulation bit for bit,
//! since vendors need not round its two steps alike.

use super::product::{Block, Start};

/// Ok when this CPU has the instructions of this path (AVX-512 F, BW and BF16); otherwise what
/// it lacks.
pub fn available() -> Result<(), &'static str> {
    use std::arch::is_x86_feature_detected as has;
    if !(has!("avx512f") && has!("avx512bw")) {
        return Err("the CPU has no AVX-512 F and BW");
    }
    if !has!("avx512bf16") {
        return Err("the CPU has no AVX-512 BF16 (vdpbf16ps)");
    }
    Ok(())
}

/// The vector operations of [`block`]: 16 f32 lanes (`F`) and 16 lanes of bf16 pairs (`P`).
pub trait Lanes {
    /// 16 f32.
    type F: Copy;
    /// 16 u32, each a pair of bf16 (the even k low, the odd k high).
    type P: Copy;
    /// All zero.
    ///
    /// # Safety
    /// The CPU has the implementation's instructions.
    unsafe fn zero() -> Self::F;
    /// 16 f32 from `p`.
    ///
    /// # Safety
    /// `p` addresses 16 readable f32; the CPU has the implementation's instructions.
    unsafe fn load(p: *const f32) -> Self::F;
    /// 16 f32 to `p`.
    ///
    /// # Safety
    /// `p` addresses 16 writable f32; the CPU has the implementation's instructions.
    unsafe fn store(p: *mut f32, v: Self::F);
    /// 16 pairs from `p`.
    ///
    /// # Safety
    /// `p` addresses 16 readable u32; the CPU has the implementation's instructions.
    unsafe fn pairs(p: *const u32) -> Self::P;
    /// One pair in every lane.
    ///
    /// # Safety
    /// The CPU has the implementation's instructions.
    unsafe fn splat(x: u32) -> Self::P;
    /// acc + a.odd·b.odd + a.even·b.even per lane (`vdpbf16ps acc, a, b`).
    ///
    /// # Safety
    /// The CPU has the implementation's instructions.
    unsafe fn dot(acc: Self::F, a: Self::P, b: Self::P) -> Self::F;
}

/// The instruction.
pub struct Avx512;

impl Lanes for Avx512 {
    type F = core::arch::x86_64::__m512;
    type P = core::arch::x86_64::__m512bh;
    #[inline(always)]
    unsafe fn zero() -> Self::F {
        core::arch::x86_64::_mm512_setzero_ps()
    }
    #[inline(always)]
    unsafe fn load(p: *const f32) -> Self::F {
        core::arch::x86_64::_mm512_loadu_ps(p)
    }
    #[inline(always)]
    unsafe fn store(p: *mut f32, v: Self::F) {
        core::arch::x86_64::_mm512_storeu_ps(p, v)
    }
    #[inline(always)]
    unsafe fn pairs(p: *const u32) -> Self::P {
        use core::arch::x86_64::*;
        core::mem::transmute::<__m512i, __m512bh>(_mm512_loadu_si512(p as *const _))
    }
    #[inline(always)]
    unsafe fn splat(x: u32) -> Self::P {
        use core::arch::x86_64::*;
        core::mem::transmute::<__m512i, __m512bh>(_mm512_set1_epi32(x as i32))
    }
    #[inline(always)]
    unsafe fn dot(acc: Self::F, a: Self::P, b: Self::P) -> Self::F {
        core::arch::x86_64::_mm512_dpbf16_ps(acc, a, b)
    }
}

/// The instruction in scalar code, for testing [`block`] on any CPU.
pub struct Emulated;

/// `x` with a subnormal flushed to zero (its sign kept), as the instruction treats its
/// inputs and results.
fn flush(x: f32) -> f32 {
    if x.is_subnormal() {
        0.0f32.copysign(x)
    } else {
        x
    }
}

impl Lanes for Emulated {
    type F = [f32; 16];
    type P = [u32; 16];
    unsafe fn zero() -> Self::F {
        [0.0; 16]
    }
    unsafe fn load(p: *const f32) -> Self::F {
        core::array::from_fn(|i| *p.add(i))
    }
    unsafe fn store(p: *mut f32, v: Self::F) {
        for (i, x) in v.into_iter().enumerate() {
            *p.add(i) = x;
        }
    }
    unsafe fn pairs(p: *const u32) -> Self::P {
        core::array::from_fn(|i| *p.add(i))
    }
    unsafe fn splat(x: u32) -> Self::P {
        [x; 16]
    }
    unsafe fn dot(acc: Self::F, a: Self::P, b: Self::P) -> Self::F {
        let (lo, hi) = (
            |w: u32| flush(f32::from_bits(w << 16)),
            |w: u32| flush(f32::from_bits(w & 0xffff_0000)),
        );
        core::array::from_fn(|j| {
            let t = flush(hi(a[j]).mul_add(hi(b[j]), flush(acc[j])));
            flush(lo(a[j]).mul_add(lo(b[j]), t))
        })
    }
}

/// Rows of C per pass of [`block`]: 8 rows × 2 vectors = 16 accumulators, with the two
/// vectors of B and a broadcast, within the 32 vector registers.
const ROWS: usize = 8;

/// `blk` on `L`: eight rows of C at a time, k in order.
///
/// # Safety
/// The promises of [`Block`]; the CPU has `L`'s instructions.
#[inline(always)]
pub unsafe fn block<L: Lanes>(blk: Block) {
    let (a, b, c) = (blk.a as *const u8, blk.b as *const u8, blk.c as *mut u8);
    let (lda, ldb, kb) = (blk.lda, blk.ldb, blk.kb);
    let row_of_c = |r: usize| c.add(r * blk.ldc) as *mut f32;
    for r0 in (0..32).step_by(ROWS) {
        let mut acc: [[L::F; 2]; ROWS] = [[L::zero(); 2]; ROWS];
        for (r, row) in acc.iter_mut().enumerate() {
            for (h, v) in row.iter_mut().enumerate() {
                *v = match blk.start {
                    Start::Zero => L::zero(),
                    Start::C => L::load(row_of_c(r0 + r).add(16 * h)),
                    Start::Bias(bias) => L::load(bias.add(16 * h)),
                };
            }
        }
        for p in 0..kb * 16 {
            let brow = b.add(p * ldb) as *const u32;
            let (b0, b1) = (L::pairs(brow), L::pairs(brow.add(16)));
            for (r, row) in acc.iter_mut().enumerate() {
                let x = L::splat(*(a.add((r0 + r) * lda + 4 * p) as *const u32));
                row[0] = L::dot(row[0], x, b0);
                row[1] = L::dot(row[1], x, b1);
            }
        }
        for (r, row) in acc.iter().enumerate() {
            for (h, v) in row.iter().enumerate() {
                L::store(row_of_c(r0 + r).add(16 * h), *v);
            }
        }
    }
}

/// [`block`] on the instruction, compiled for it.
///
/// # Safety
/// As [`block`]; [`available`] is Ok.
#[target_feature(enable = "avx512f,avx512bw,avx512bf16")]
pub unsafe fn block_avx512(blk: Block) {
    block::<Avx512>(blk)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::linalg::bf16_round;

    /// The bf16 bits of `x` rounded (the packers' rounding).
    fn bits(x: f32) -> u32 {
        bf16_round(x).to_bits() >> 16
    }

    /// [`block`] on the emulation, for every start, against the exact sum over the rounded
    /// operands, packed here as the packers of `amx.rs` pack them (with padded strides).
    #[test]
    fn the_block_kernel_computes_a_32_by_32_block_of_the_product() {
        let k = 64; // two 32-wide steps
        let f = |n: usize, s: f32, scale: f32| -> Vec<f32> {
            (0..n).map(|i| scale * (i as f32 * s).sin()).collect()
        };
        let (a, b) = (f(32 * k, 0.37, 1.0), f(k * 32, 0.71, 1e3));
        // A: 32 rows of k/2 pairs, row stride of 40 pairs; B: k/2 rows of 32 pairs, row stride
        // of 48 pairs (padding the kernel must not read as data).
        let (lda_w, ldb_w) = (40, 48);
        let mut pa = vec![u32::MAX; 32 * lda_w];
        for i in 0..32 {
            for p in 0..k / 2 {
                pa[i * lda_w + p] = bits(a[i * k + 2 * p]) | bits(a[i * k + 2 * p + 1]) << 16;
            }
        }
        let mut pb = vec![u32::MAX; k / 2 * ldb_w];
        for p in 0..k / 2 {
            for j in 0..32 {
                pb[p * ldb_w + j] = bits(b[2 * p * 32 + j]) | bits(b[(2 * p + 1) * 32 + j]) << 16;
            }
        }
        let bias = f(32, 0.29, 10.0);
        let ldc_f = 36;
        let c0 = f(32 * ldc_f, 0.13, 5.0);
        for start in ["zero", "c", "bias"] {
            let mut c = c0.clone();
            let s = match start {
                "zero" => Start::Zero,
                "c" => Start::C,
                _ => Start::Bias(bias.as_ptr()),
            };
            // SAFETY: the buffers hold the rows and strides the contract names; Emulated is
            // plain Rust.
            unsafe {
                block::<Emulated>(Block {
                    a: pa.as_ptr() as *const u16,
                    lda: lda_w * 4,
                    b: pb.as_ptr() as *const u16,
                    ldb: ldb_w * 4,
                    kb: k / 32,
                    c: c.as_mut_ptr(),
                    ldc: ldc_f * 4,
                    start: s,
                })
            };
            for i in 0..32 {
                for j in 0..ldc_f {
                    let got = c[i * ldc_f + j];
                    if j >= 32 {
                        assert_eq!(got, c0[i * ldc_f + j], "beyond the block is untouched");
                        continue;
                    }
                    let (mut want, mut abs) = (0.0f64, 0.0f64);
                    for p in 0..k {
                        let x = bf16_round(a[i * k + p]) as f64 * bf16_round(b[p * 32 + j]) as f64;
                        want += x;
                        abs += x.abs();
                    }
                    let first = match start {
                        "zero" => 0.0,
                        "c" => c0[i * ldc_f + j],
                        _ => bias[j],
                    } as f64;
                    want += first;
                    let bound = (k as f64 + 2.0) * f32::EPSILON as f64 * (abs + first.abs());
                    assert!(
                        (got as f64 - want).abs() <= bound,
                        "{start} ({i}, {j}): {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_emulated_instruction_adds_the_odd_product_first_and_flushes_subnormals() {
        let pair = |even: f32, odd: f32| bits(even) | bits(odd) << 16;
        // SAFETY: Emulated is plain Rust.
        let r = unsafe {
            Emulated::dot(
                [1.0; 16],
                [pair(2.0, 3.0); 16],
                [pair(5.0, f32::MIN_POSITIVE); 16],
            )
        };
        // 1 + 3·2⁻¹²⁶ rounds to 1; then + 2·5.
        assert_eq!(r[0], 11.0);
        // SAFETY: as above.
        let tiny =
            unsafe { Emulated::dot([0.0; 16], [pair(1e-20, 0.0); 16], [pair(1e-20, 0.0); 16]) };
        assert_eq!(tiny[3].to_bits(), 0, "1e-40 is subnormal: flushed");
    }
}
