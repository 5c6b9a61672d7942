//! bf16 matrix products with f32 accumulation on the CPU's matrix unit (Intel AMX), for the
//! `precision: bf16` option of the agents. The packing and the driver ([`product`]) also serve
//! AVX-512 BF16's dot-product kernel ([`Kernel::Dot`], `dpbf16.rs`) on CPUs without tiles.
//!
//! C = A·B is computed in 32×32 blocks of C held in four tiles (tmm0–3), stepping through k 32
//! at a time with two 16-row slices of A (tmm4–5) and two 16-column slices of B (tmm6–7), one
//! `tdpbf16ps` per pair. Both operands are first rounded to bf16 (nearest-even, AVX-512 BF16's
//! `vcvtne2ps2bf16`) and packed: A as rows of k, B as rows of k-pairs (the tile unit's layout,
//! element (2p, j) beside (2p+1, j)); transposed operands are packed through a 16×16 transpose
//! in registers, so every product reads memory in order. Padding to multiples of 32 is zero,
//! so it adds nothing to C. The accumulation order is fixed by the kernel: the same inputs give
//! the same bits on every run (on CPUs with the same tile unit).
//!
//! Stable Rust has no tile intrinsics, so the tile instructions are `asm!`; the compiler neither
//! uses nor knows the tile registers, which therefore keep their values between `asm!` blocks
//! of one [`product`] call (configured at its start, released at its end). Of the crates with
//! AMX kernels, tract-linalg's sits inside an inference engine's packing framework and
//! hydroplane is a new one-author crate; neither gives the three row-major/transposed products
//! of a training step, so the kernel is ours and small.

use std::cell::RefCell;
use std::sync::OnceLock;

use super::product::{Block, Output, Start};

/// Linux's `arch_prctl` request for permission to use an extended state component, and AMX's
/// tile-data component number (arch/x86/include/uapi/asm/prctl.h, asm/fpu/types.h).
const ARCH_REQ_XCOMP_PERM: libc::c_long = 0x1023;
const XFEATURE_XTILEDATA: libc::c_long = 18;

/// Ok when this process may run the bf16 products; otherwise what the machine lacks. The
/// first call asks Linux for the tile state (without that permission the first tile
/// instruction faults).
pub fn available() -> Result<(), &'static str> {
    static STATE: OnceLock<Result<(), &'static str>> = OnceLock::new();
    *STATE.get_or_init(detect)
}

fn detect() -> Result<(), &'static str> {
    use std::arch::is_x86_feature_detected as has;
    if std::env::var_os("UAV_ISAC_DISABLE_AMX").is_some() {
        return Err("disabled by the environment variable UAV_ISAC_DISABLE_AMX");
    }
    #[allow(unused_unsafe)]
    // SAFETY: CPUID leaf 7 exists on every CPU that reports AVX-512 (checked first).
    let leaf7 = has!("avx512f").then(|| unsafe { core::arch::x86_64::__cpuid_count(7, 0) });
    let edx = leaf7.map_or(0, |l| l.edx);
    if (edx >> 24) & 1 == 0 {
        return Err("the CPU has no AMX tile unit (AMX-TILE, CPUID.(EAX=7,ECX=0):EDX[24])");
    }
    if (edx >> 22) & 1 == 0 {
        return Err("the CPU has no AMX-BF16 (CPUID.(EAX=7,ECX=0):EDX[22])");
    }
    if !(has!("avx512bw") && has!("avx512bf16")) {
        return Err("the CPU lacks AVX512-BW or AVX512-BF16, which pack the bf16 operands");
    }
    // SAFETY: arch_prctl with two integer arguments reads and writes no user memory.
    let r = unsafe {
        libc::syscall(
            libc::SYS_arch_prctl,
            ARCH_REQ_XCOMP_PERM,
            XFEATURE_XTILEDATA,
        )
    };
    if r != 0 {
        return Err("Linux refused the AMX tile state (arch_prctl ARCH_REQ_XCOMP_PERM)");
    }
    Ok(())
}

/// An operand in memory: `Rows(s)` is row-major with row stride `s`; `Cols(s)` is the
/// transpose of a row-major matrix with row stride `s` (element (r, c) at `c * s + r`).
#[derive(Clone, Copy)]
pub enum Layout {
    /// Row-major, with this row stride.
    Rows(usize),
    /// The transpose of a row-major matrix with this row stride.
    Cols(usize),
}

/// The tile palette: 8 tiles of 16 rows × 64 bytes. tmm0–3 accumulate a 32×32 f32 block of C,
/// tmm4–5 hold two 16-row slices of A, tmm6–7 two 16-column slices of B.
#[repr(C, align(64))]
struct TileConfig {
    palette: u8,
    start_row: u8,
    reserved: [u8; 14],
    colsb: [u16; 16],
    rows: [u8; 16],
}

const CONFIG: TileConfig = TileConfig {
    palette: 1,
    start_row: 0,
    reserved: [0; 14],
    colsb: [64, 64, 64, 64, 64, 64, 64, 64, 0, 0, 0, 0, 0, 0, 0, 0],
    rows: [16, 16, 16, 16, 16, 16, 16, 16, 0, 0, 0, 0, 0, 0, 0, 0],
};

/// A u32 buffer starting on a 64-byte boundary: a tile row that straddles two cache lines
/// costs two loads, which made the products three times slower.
#[derive(Default)]
struct Aligned(Vec<Line>);

#[repr(C, align(64))]
#[derive(Clone, Copy)]
struct Line([u32; 16]);

impl Aligned {
    fn resize(&mut self, n: usize) {
        self.0.resize(n.div_ceil(16), Line([0; 16]));
    }
}

impl std::ops::Deref for Aligned {
    type Target = [u32];
    fn deref(&self) -> &[u32] {
        // SAFETY: Line is 16 u32 with no padding (size 64 = its alignment).
        unsafe { std::slice::from_raw_parts(self.0.as_ptr() as *const u32, self.0.len() * 16) }
    }
}
impl std::ops::DerefMut for Aligned {
    fn deref_mut(&mut self) -> &mut [u32] {
        // SAFETY: as above.
        unsafe {
            std::slice::from_raw_parts_mut(self.0.as_mut_ptr() as *mut u32, self.0.len() * 16)
        }
    }
}

/// A thread's packing buffers, kept between products so that an update allocates nothing.
#[derive(Default)]
struct Packed {
    /// A in bf16 rows of k.
    a: Aligned,
    /// B in rows of bf16 k-pairs.
    b: Aligned,
    /// A transposed operand on its way to `a` or `b`.
    tmp: Aligned,
    /// One 32×32 f32 block for the edges of C.
    edge: Box<Edge>,
    /// The bias of an `Output::Bias` product (the accumulator tiles start from it, so a
    /// layer's forward pass writes C once), zero-padded to whole blocks.
    bias: Vec<f32>,
}

#[repr(C, align(64))]
struct Edge([f32; 32 * 32]);

impl Default for Edge {
    fn default() -> Self {
        Edge([0.0; 32 * 32])
    }
}

thread_local! {
    static PACKED: RefCell<Packed> = RefCell::new(Packed::default());
}

fn round_up(x: usize, to: usize) -> usize {
    x.div_ceil(to) * to
}

/// 16 f32 from `p` (only the first `n` ≤ 16; zeros after).
///
/// # Safety
/// `p` addresses min(n, 16) readable f32, 1 ≤ n; the CPU has AVX-512F.
#[inline(always)]
unsafe fn load16(p: *const f32, n: usize) -> core::arch::x86_64::__m512 {
    use core::arch::x86_64::*;
    if n >= 16 {
        _mm512_loadu_ps(p)
    } else {
        _mm512_maskz_loadu_ps(((1u32 << n) - 1) as u16, p)
    }
}

/// `rows` × `cols` f32 of `data`, row r at `data[r * stride..]`: the source of a conversion.
#[derive(Clone, Copy)]
struct Strided<'a> {
    data: &'a [f32],
    stride: usize,
    rows: usize,
    cols: usize,
}

/// The rows of `src` as bf16, two per u32, into `out` of `out_rows` × `out_cols`/2 u32 (zeros
/// beyond). `out_cols` is a multiple of 32.
#[target_feature(enable = "avx512f,avx512bw,avx512bf16")]
unsafe fn convert_rows(src: Strided, out: &mut [u32], out_rows: usize, out_cols: usize) {
    use core::arch::x86_64::*;
    let (stride, rows, cols) = (src.stride, src.rows, src.cols);
    let src = src.data;
    let w = out_cols / 2;
    assert!(out.len() >= out_rows * w && out_cols.is_multiple_of(32) && cols <= out_cols);
    assert!(rows == 0 || src.len() >= (rows - 1) * stride + cols);
    for r in 0..out_rows {
        let dst = out[r * w..].as_mut_ptr() as *mut __m512i;
        for blk in 0..out_cols / 32 {
            let c0 = blk * 32;
            let v = if r < rows && c0 < cols {
                let p = src.as_ptr().add(r * stride + c0);
                let lo = load16(p, cols - c0);
                let hi = if c0 + 16 < cols {
                    load16(p.add(16), cols - c0 - 16)
                } else {
                    _mm512_setzero_ps()
                };
                core::mem::transmute::<__m512bh, __m512i>(_mm512_cvtne2ps_pbh(hi, lo))
            } else {
                _mm512_setzero_si512()
            };
            _mm512_storeu_si512(dst.add(blk), v);
        }
    }
}

/// Row pairs (2p, 2p+1) of `src` interleaved: u32 (p, j) holds bf16 (2p, j) low and
/// (2p+1, j) high; `out` is `out_rows`/2 × `out_cols`, `out_cols` a multiple of 16.
#[target_feature(enable = "avx512f,avx512bw,avx512bf16")]
unsafe fn convert_pairs(src: Strided, out: &mut [u32], out_rows: usize, out_cols: usize) {
    use core::arch::x86_64::*;
    let (stride, rows, cols) = (src.stride, src.rows, src.cols);
    let src = src.data;
    assert!(
        out.len() >= out_rows / 2 * out_cols && out_cols.is_multiple_of(16) && cols <= out_cols
    );
    assert!(rows == 0 || src.len() >= (rows - 1) * stride + cols);
    // Lane i of the result takes bf16 i/2 of the low half (row 2p) for even i, of the high
    // half (row 2p+1) for odd i.
    let idx: [u16; 32] = core::array::from_fn(|i| (i / 2 + 16 * (i % 2)) as u16);
    let idx = _mm512_loadu_si512(idx.as_ptr() as *const _);
    for p in 0..out_rows / 2 {
        let (r0, r1) = (2 * p, 2 * p + 1);
        let dst = out[p * out_cols..].as_mut_ptr() as *mut __m512i;
        for blk in 0..out_cols / 16 {
            let c0 = blk * 16;
            let v = if r0 < rows && c0 < cols {
                let x0 = load16(src.as_ptr().add(r0 * stride + c0), cols - c0);
                let x1 = if r1 < rows {
                    load16(src.as_ptr().add(r1 * stride + c0), cols - c0)
                } else {
                    _mm512_setzero_ps()
                };
                let both = core::mem::transmute::<__m512bh, __m512i>(_mm512_cvtne2ps_pbh(x1, x0));
                _mm512_permutexvar_epi16(idx, both)
            } else {
                _mm512_setzero_si512()
            };
            _mm512_storeu_si512(dst.add(blk), v);
        }
    }
}

/// out (cols × rows) = inᵀ (rows × cols), u32, both dimensions multiples of 16.
#[target_feature(enable = "avx512f")]
unsafe fn transpose(src: &[u32], rows: usize, cols: usize, out: &mut [u32]) {
    use core::arch::x86_64::*;
    assert!(
        rows.is_multiple_of(16)
            && cols.is_multiple_of(16)
            && src.len() >= rows * cols
            && out.len() >= rows * cols
    );
    for i0 in (0..rows).step_by(16) {
        for j0 in (0..cols).step_by(16) {
            let r: [__m512i; 16] = core::array::from_fn(|i| {
                _mm512_loadu_si512(src[(i0 + i) * cols + j0..].as_ptr() as *const _)
            });
            let t: [__m512i; 16] = core::array::from_fn(|i| {
                let (a, b) = (r[i & !1], r[i | 1]);
                if i % 2 == 0 {
                    _mm512_unpacklo_epi32(a, b)
                } else {
                    _mm512_unpackhi_epi32(a, b)
                }
            });
            // u[4g + e] holds, in 128-bit lane L, rows 4g..4g+4 of column 4L + e.
            let u: [__m512i; 16] = core::array::from_fn(|i| {
                let (g, e) = (i / 4, i % 4);
                let (a, b) = (t[4 * g + (e / 2)], t[4 * g + 2 + (e / 2)]);
                if e % 2 == 0 {
                    _mm512_unpacklo_epi64(a, b)
                } else {
                    _mm512_unpackhi_epi64(a, b)
                }
            });
            for e in 0..4 {
                let v0 = _mm512_shuffle_i32x4::<0x88>(u[e], u[4 + e]);
                let v1 = _mm512_shuffle_i32x4::<0xDD>(u[e], u[4 + e]);
                let w0 = _mm512_shuffle_i32x4::<0x88>(u[8 + e], u[12 + e]);
                let w1 = _mm512_shuffle_i32x4::<0xDD>(u[8 + e], u[12 + e]);
                let rows_out = [
                    _mm512_shuffle_i32x4::<0x88>(v0, w0),
                    _mm512_shuffle_i32x4::<0x88>(v1, w1),
                    _mm512_shuffle_i32x4::<0xDD>(v0, w0),
                    _mm512_shuffle_i32x4::<0xDD>(v1, w1),
                ];
                for (l, row) in rows_out.iter().enumerate() {
                    let c = 4 * l + e;
                    _mm512_storeu_si512(out[(j0 + c) * rows + i0..].as_mut_ptr() as *mut _, *row);
                }
            }
        }
    }
}

/// A (m×k) → u32 rows of `kp`/2 bf16 pairs, `mp` rows.
// The operand, its layout and the padded shape, as the tile kernel needs them.
#[allow(clippy::too_many_arguments)]
unsafe fn pack_a(
    a: &[f32],
    layout: Layout,
    m: usize,
    k: usize,
    mp: usize,
    kp: usize,
    out: &mut Aligned,
    tmp: &mut Aligned,
) {
    out.resize(mp * kp / 2);
    match layout {
        Layout::Rows(s) => convert_rows(
            Strided {
                data: a,
                stride: s,
                rows: m,
                cols: k,
            },
            out,
            mp,
            kp,
        ),
        Layout::Cols(s) => {
            // A = Xᵀ with X (k×m) row-major: X's row pairs interleaved are Aᵀ's u32 columns.
            tmp.resize(kp / 2 * mp);
            convert_pairs(
                Strided {
                    data: a,
                    stride: s,
                    rows: k,
                    cols: m,
                },
                tmp,
                kp,
                mp,
            );
            transpose(tmp, kp / 2, mp, out);
        }
    }
}

/// B (k×n) → `kp`/2 rows of `np` u32 (bf16 pairs of consecutive k).
// The operand, its layout and the padded shape, as the tile kernel needs them.
#[allow(clippy::too_many_arguments)]
unsafe fn pack_b(
    b: &[f32],
    layout: Layout,
    k: usize,
    n: usize,
    kp: usize,
    np: usize,
    out: &mut Aligned,
    tmp: &mut Aligned,
) {
    out.resize(kp / 2 * np);
    match layout {
        Layout::Rows(s) => convert_pairs(
            Strided {
                data: b,
                stride: s,
                rows: k,
                cols: n,
            },
            out,
            kp,
            np,
        ),
        Layout::Cols(s) => {
            // B = Wᵀ with W (n×k) row-major: W's rows as bf16 pairs are B's u32 columns.
            tmp.resize(np * kp / 2);
            convert_rows(
                Strided {
                    data: b,
                    stride: s,
                    rows: n,
                    cols: k,
                },
                tmp,
                np,
                kp,
            );
            transpose(tmp, np, kp / 2, out);
        }
    }
}

/// `blk` on tiles.
///
/// # Safety
/// Tiles configured with [`CONFIG`] on this thread; the promises of [`Block`].
#[inline(always)]
unsafe fn block(blk: Block) {
    use core::arch::asm;
    let Block {
        a,
        lda,
        b,
        ldb,
        kb,
        c,
        ldc,
        start,
    } = blk;
    let c16 = (c as *mut u8).add(16 * ldc);
    if let Start::Bias(bias) = start {
        asm!(
            "tileloadd tmm0, [{b} + {zero}*1]",
            "tileloadd tmm1, [{b} + {zero}*1 + 64]",
            "tileloadd tmm2, [{b} + {zero}*1]",
            "tileloadd tmm3, [{b} + {zero}*1 + 64]",
            b = in(reg) bias, zero = in(reg) 0usize,
            options(nostack, readonly),
        );
    } else if let Start::C = start {
        asm!(
            "tileloadd tmm0, [{c} + {ldc}*1]",
            "tileloadd tmm1, [{c} + {ldc}*1 + 64]",
            "tileloadd tmm2, [{c16} + {ldc}*1]",
            "tileloadd tmm3, [{c16} + {ldc}*1 + 64]",
            c = in(reg) c, c16 = in(reg) c16, ldc = in(reg) ldc,
            options(nostack, readonly),
        );
    } else {
        asm!(
            "tilezero tmm0",
            "tilezero tmm1",
            "tilezero tmm2",
            "tilezero tmm3",
            options(nostack, nomem)
        );
    }
    let (mut a0, mut a16, mut bp) = (
        a as *const u8,
        (a as *const u8).add(16 * lda),
        b as *const u8,
    );
    for _ in 0..kb {
        asm!(
            "tileloadd tmm4, [{a0} + {lda}*1]",
            "tileloadd tmm5, [{a16} + {lda}*1]",
            "tileloadd tmm6, [{b} + {ldb}*1]",
            "tileloadd tmm7, [{b} + {ldb}*1 + 64]",
            "tdpbf16ps tmm0, tmm4, tmm6",
            "tdpbf16ps tmm1, tmm4, tmm7",
            "tdpbf16ps tmm2, tmm5, tmm6",
            "tdpbf16ps tmm3, tmm5, tmm7",
            a0 = in(reg) a0, a16 = in(reg) a16, b = in(reg) bp, lda = in(reg) lda, ldb = in(reg) ldb,
            options(nostack, readonly),
        );
        a0 = a0.add(64);
        a16 = a16.add(64);
        bp = bp.add(16 * ldb);
    }
    asm!(
        "tilestored [{c} + {ldc}*1], tmm0",
        "tilestored [{c} + {ldc}*1 + 64], tmm1",
        "tilestored [{c16} + {ldc}*1], tmm2",
        "tilestored [{c16} + {ldc}*1 + 64], tmm3",
        c = in(reg) c, c16 = in(reg) c16, ldc = in(reg) ldc,
        options(nostack),
    );
}

/// Which instructions compute the blocks of C from the packed operands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// The AMX tiles (`tdpbf16ps`; [`available`]).
    Tiles,
    /// AVX-512 BF16's `vdpbf16ps` (`dpbf16`; [`super::dpbf16::available`]).
    Dot,
}

impl Kernel {
    /// Ok when this process may run the kernel; otherwise what the machine lacks.
    pub fn available(self) -> Result<(), &'static str> {
        match self {
            Kernel::Tiles => available(),
            Kernel::Dot => super::dpbf16::available(),
        }
    }

    /// `blk` on this kernel.
    ///
    /// # Safety
    /// The promises of [`Block`]; the kernel is available, and for the tiles they are
    /// configured on this thread.
    #[inline(always)]
    unsafe fn block(self, blk: Block) {
        match self {
            Kernel::Tiles => block(blk),
            Kernel::Dot => super::dpbf16::block_avx512(blk),
        }
    }
}

/// C (m×n, row-major, row stride n) from A·B as `out` says, on `kernel`; A is m×k, B is k×n,
/// each rounded to bf16, the sums in f32. Panics unless the kernel is available (the agents
/// choose the path once, `precision::Bf16Path`).
#[allow(clippy::too_many_arguments)]
pub fn product(
    kernel: Kernel,
    m: usize,
    n: usize,
    k: usize,
    c: &mut [f32],
    a: &[f32],
    la: Layout,
    b: &[f32],
    lb: Layout,
    out: Output,
) {
    if let Err(why) = kernel.available() {
        panic!("bf16 product on {kernel:?} without its instructions: {why}");
    }
    assert!(c.len() >= m * n);
    if let Output::Bias(bias) = out {
        assert!(bias.len() >= n);
    }
    if m == 0 || n == 0 {
        return;
    }
    let accumulate = matches!(out, Output::Accumulate);
    let (mp, np, kp) = (round_up(m, 32), round_up(n, 32), round_up(k.max(1), 32));
    PACKED.with(|p| {
        let p = &mut *p.borrow_mut();
        if let Output::Bias(bias) = out {
            // Padded to whole blocks, so the last block's tile load stays in bounds.
            p.bias.clear();
            p.bias.extend_from_slice(&bias[..n]);
            p.bias.resize(np, 0.0);
        }
        // SAFETY: both kernels' availability includes AVX-512 BW/BF16, which pack.
        unsafe {
            pack_a(a, la, m, k, mp, kp, &mut p.a, &mut p.tmp);
            pack_b(b, lb, k, n, kp, np, &mut p.b, &mut p.tmp);
        }
        let (lda, ldb, ldc) = (kp * 2, np * 4, n * 4);
        let kb = kp / 32;
        let tiles = kernel == Kernel::Tiles;
        if tiles {
            // SAFETY: `available` granted the tile state; CONFIG is a valid palette-1 layout.
            unsafe {
                core::arch::asm!("ldtilecfg [{}]", in(reg) &CONFIG, options(nostack, readonly))
            };
        }
        for i0 in (0..m).step_by(32) {
            for j0 in (0..n).step_by(32) {
                let ap = p.a[i0 * kp / 2..].as_ptr() as *const u16;
                let bp = p.b[j0..].as_ptr() as *const u16;
                let (rm, rn) = ((m - i0).min(32), (n - j0).min(32));
                let (cb, e) = (&mut c[i0 * n + j0..], &mut p.edge.0);
                let start = match out {
                    Output::Overwrite => Start::Zero,
                    Output::Accumulate => Start::C,
                    Output::Bias(_) => Start::Bias(p.bias[j0..].as_ptr()),
                };
                let blk = Block {
                    a: ap,
                    lda,
                    b: bp,
                    ldb,
                    kb,
                    c: cb.as_mut_ptr(),
                    ldc,
                    start,
                };
                if rm == 32 && rn == 32 {
                    // SAFETY: packed A has 32 rows of kp from i0, packed B kp/2 rows of np
                    // pairs with 32 columns from j0, C 32 rows of n with 32 columns from j0,
                    // and the padded bias np values.
                    unsafe { kernel.block(blk) };
                } else {
                    e.fill(0.0);
                    if accumulate {
                        for r in 0..rm {
                            e[r * 32..r * 32 + rn].copy_from_slice(&cb[r * n..r * n + rn]);
                        }
                    }
                    // SAFETY: as above, with the 32×32 edge block as C.
                    unsafe {
                        kernel.block(Block {
                            c: e.as_mut_ptr(),
                            ldc: 128,
                            ..blk
                        })
                    };
                    for r in 0..rm {
                        cb[r * n..r * n + rn].copy_from_slice(&e[r * 32..r * 32 + rn]);
                    }
                }
            }
        }
        if tiles {
            // SAFETY: releases the tile state this function configured.
            unsafe { core::arch::asm!("tilerelease", options(nostack, nomem)) };
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar rounding the packers must agree with (away from subnormals, which
    /// `vcvtne2ps2bf16` flushes to zero).
    fn bf16_round(x: f32) -> f32 {
        let b = x.to_bits();
        f32::from_bits(b.wrapping_add(0x7fff + ((b >> 16) & 1)) & 0xffff_0000)
    }

    /// The kernels this CPU has (each test says which it skipped, and why).
    fn kernels() -> Vec<Kernel> {
        [Kernel::Tiles, Kernel::Dot]
            .into_iter()
            .filter(|k| match k.available() {
                Ok(()) => true,
                Err(why) => {
                    eprintln!("skipped {k:?}: {why}");
                    false
                }
            })
            .collect()
    }

    #[test]
    fn packing_rounds_to_nearest_even_and_keeps_nan_and_infinity() {
        // The packers need AVX-512 BF16, which either kernel's availability includes.
        if kernels().is_empty() {
            return;
        }
        // 1 + 2^-8 is a tie between 1 and 1 + 2^-7: even is 1. 1 + 3·2^-8 is a tie: even is
        // 1 + 2^-6. 1 + 2^-8 + 2^-20 is above the tie.
        let xs = [
            1.0 + 2f32.powi(-8),
            1.0 + 3.0 * 2f32.powi(-8),
            1.0 + 2f32.powi(-8) + 2f32.powi(-20),
            -2.5,
            f32::INFINITY,
            f32::NAN,
            f32::MAX,
        ];
        let mut out = vec![0u32; 16];
        // SAFETY: a kernel is available, so AVX-512 BW and BF16 are.
        let src = Strided {
            data: &xs,
            stride: xs.len(),
            rows: 1,
            cols: xs.len(),
        };
        unsafe { convert_rows(src, &mut out, 1, 32) };
        let got: Vec<f32> = (0..xs.len())
            .map(|i| f32::from_bits((out[i / 2] >> (16 * (i % 2))) << 16))
            .collect();
        assert_eq!(got[0], 1.0);
        assert_eq!(got[1], 1.0 + 2f32.powi(-6));
        assert_eq!(got[2], 1.0 + 2f32.powi(-7));
        assert_eq!(got[3], -2.5);
        assert_eq!(got[4], f32::INFINITY);
        assert!(got[5].is_nan());
        assert_eq!(
            got[6],
            f32::INFINITY,
            "f32::MAX rounds up past bf16's largest"
        );
        assert!(out[4..].iter().all(|&w| w == 0), "padding is zero");
    }

    /// Every layout pair, shapes with ragged edges, overwrite and accumulate, on each kernel
    /// this CPU has: the result equals the f64 sum over the bf16-rounded operands to f32
    /// summation accuracy.
    #[test]
    fn products_match_a_reference_on_rounded_operands() {
        for kernel in kernels() {
            products_match_on(kernel);
        }
    }

    fn products_match_on(kernel: Kernel) {
        let f = |n: usize, s: f32| -> Vec<f32> { (0..n).map(|i| (i as f32 * s).sin()).collect() };
        for (m, n, k) in [
            (32, 32, 32),
            (37, 45, 70),
            (256, 20, 256),
            (16, 100, 1),
            (70, 33, 200),
        ] {
            let (a, b) = (f(m * k, 0.37), f(k * n, 0.71));
            let at: Vec<f32> = (0..k * m).map(|i| a[(i % m) * k + i / m]).collect();
            let bt: Vec<f32> = (0..n * k).map(|i| b[(i % k) * n + i / k]).collect();
            let c0 = f(m * n, 0.13);
            let want = |acc: bool| -> Vec<f64> {
                (0..m * n)
                    .map(|ij| {
                        let (i, j) = (ij / n, ij % n);
                        let dot: f64 = (0..k)
                            .map(|p| {
                                bf16_round(a[i * k + p]) as f64 * bf16_round(b[p * n + j]) as f64
                            })
                            .sum();
                        dot + if acc { c0[ij] as f64 } else { 0.0 }
                    })
                    .collect()
            };
            let operands = [
                (&a, Layout::Rows(k), &b, Layout::Rows(n)),
                (&at, Layout::Cols(m), &b, Layout::Rows(n)),
                (&a, Layout::Rows(k), &bt, Layout::Cols(k)),
                (&at, Layout::Cols(m), &bt, Layout::Cols(k)),
            ];
            let mut first: Option<Vec<f32>> = None;
            for acc in [false, true] {
                let want = want(acc);
                for (x, lx, y, ly) in operands {
                    let mut c = c0.clone();
                    let out = if acc {
                        Output::Accumulate
                    } else {
                        Output::Overwrite
                    };
                    product(kernel, m, n, k, &mut c, x, lx, y, ly, out);
                    for (got, w) in c.iter().zip(&want) {
                        let tol = 1e-5 * (k as f64).sqrt() * (1.0 + w.abs());
                        assert!(
                            (*got as f64 - w).abs() <= tol,
                            "{kernel:?} {m}x{n}x{k}: {got} vs {w}"
                        );
                    }
                    if !acc && matches!(lx, Layout::Rows(_)) {
                        // The accumulators started from a bias: the same sums, plus the bias.
                        let bias = f(n, 0.29);
                        let mut cb = c0.clone();
                        product(kernel, m, n, k, &mut cb, x, lx, y, ly, Output::Bias(&bias));
                        for (ij, got) in cb.iter().enumerate() {
                            let w = want[ij] + bias[ij % n] as f64;
                            let tol = 1e-5 * (k as f64).sqrt() * (1.0 + w.abs());
                            assert!(
                                (*got as f64 - w).abs() <= tol,
                                "{kernel:?} bias {m}x{n}x{k}"
                            );
                        }
                    }
                    if !acc {
                        // Packing transposed operands changes nothing: same bits.
                        match &first {
                            Some(f) => assert_eq!(f, &c, "{kernel:?} {m}x{n}x{k}"),
                            None => first = Some(c),
                        }
                    }
                }
            }
        }
    }
}
