//! Row-major matrix products on one thread: f32 through gemm's microkernels (AVX-512 where the
//! CPU has it, chosen at run time), or bf16 operands with f32 sums: on AMX tiles, or without
//! them as gemm's f32 products of the operands rounded to bf16 (`Bf16Path`).

use gemm::{gemm, Parallelism};

use std::cell::RefCell;

use super::precision::Bf16Path;
use super::product::Output;
use super::Precision;

/// The nearest bf16 to `x` (ties to even), as an f32 whose low 16 bits are zero. NaN stays NaN
/// and subnormals flush to zero with their sign, as AVX-512 BF16's `vcvtne2ps2bf16` rounds the
/// operands of the tile path, so both paths multiply the same numbers.
pub fn bf16_round(x: f32) -> f32 {
    let b = x.to_bits();
    if x.is_nan() {
        return f32::from_bits(b | 0x0040_0000);
    }
    if b & 0x7f80_0000 == 0 {
        return f32::from_bits(b & 0x8000_0000);
    }
    f32::from_bits(b.wrapping_add(0x7fff + ((b >> 16) & 1)) & 0xffff_0000)
}

thread_local! {
    /// The bf16-rounded copies of A and B of the FMA path, reused between products.
    static ROUNDED: RefCell<(Vec<f32>, Vec<f32>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// A row-major copy (`rows`×`cols`) of the operand at `x` with strides `s`, each element
/// rounded to bf16.
///
/// # Safety
/// `x` must hold every element the strides address for `rows`×`cols`.
unsafe fn rounded_copy(x: &[f32], s: Strides, rows: usize, cols: usize, out: &mut Vec<f32>) {
    out.clear();
    out.reserve(rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            let i = r as isize * s.row + c as isize * s.col;
            out.push(bf16_round(x[i as usize]));
        }
    }
}

/// The instruction-set level whose f32 micro-kernels gemm runs on this CPU: `x86-64-v4`
/// (AVX-512), `x86-64-v3` (AVX2 + FMA) or `baseline`. Training products round differently in
/// their last bits at different levels (docs/MODEL.md, "Bit-identity"), so a training's job
/// file records it and `verify` reruns a training only at the level it was made at.
pub fn f32_kernel_isa() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if gemm_common::x86_v4_allowed() && std::arch::is_x86_feature_detected!("avx512f") {
            return "x86-64-v4";
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return "x86-64-v3";
        }
    }
    "baseline"
}

/// The f32 kernel levels [`set_f32_kernel_level`] takes.
pub const F32_KERNEL_LEVELS: [&str; 3] = ["auto", "x86-64-v3", "x86-64-v4"];

/// The f32 kernel level set for the process: `auto` (the widest the CPU has) or `x86-64-v3`.
pub fn f32_kernel_level() -> &'static str {
    if gemm_common::x86_v4_allowed() {
        "auto"
    } else {
        "x86-64-v3"
    }
}

/// Sets the level of gemm's f32 kernels for every later product of the process: `auto` the
/// widest the CPU has, `x86-64-v3` the AVX2/FMA kernels even on an AVX-512 CPU (so a record
/// trained with them reruns bit for bit there), `x86-64-v4` the AVX-512 ones. Refused, naming
/// what the CPU has, when the CPU lacks the level, or when the name is none of
/// [`F32_KERNEL_LEVELS`].
pub fn set_f32_kernel_level(level: &str) -> Result<(), String> {
    let has = |f: &str| -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            match f {
                "v4" => std::arch::is_x86_feature_detected!("avx512f"),
                _ => {
                    std::arch::is_x86_feature_detected!("avx2")
                        && std::arch::is_x86_feature_detected!("fma")
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = f;
            false
        }
    };
    let widest = if has("v4") {
        "x86-64-v4"
    } else if has("v3") {
        "x86-64-v3"
    } else {
        "baseline"
    };
    let lacks = |l: &str| format!("this CPU has no {l} kernels (its widest level is {widest})");
    match level {
        "auto" => gemm_common::set_x86_v4_allowed(true),
        "x86-64-v3" if has("v3") => gemm_common::set_x86_v4_allowed(false),
        "x86-64-v4" if has("v4") => gemm_common::set_x86_v4_allowed(true),
        "x86-64-v3" | "x86-64-v4" => return Err(lacks(level)),
        other => {
            return Err(format!(
                "unknown f32 kernel level {other:?} (valid: {})",
                F32_KERNEL_LEVELS.join(", ")
            ))
        }
    }
    Ok(())
}

/// Below this size in any dimension a product stays f32 even at `Precision::Bf16`: the tile
/// unit pads every dimension to 32, so a thin product (a critic's one output) costs more in
/// bf16 than gemm takes in f32, and gains nothing.
const BF16_MIN_DIM: usize = 16;

/// C += A·B when `accumulate`, else C = A·B.
fn sum_into(accumulate: bool) -> Output<'static> {
    if accumulate {
        Output::Accumulate
    } else {
        Output::Overwrite
    }
}

/// Whether this product goes to the tile unit.
fn on_tiles(precision: Precision, rows: usize, cols: usize, inner: usize) -> bool {
    precision == Precision::Bf16 && rows.min(cols).min(inner) >= BF16_MIN_DIM
}

/// The same operands for the tile kernel.
#[cfg(target_arch = "x86_64")]
fn layout(s: Strides) -> super::amx::Layout {
    if s.col == 1 {
        super::amx::Layout::Rows(s.row as usize)
    } else {
        super::amx::Layout::Cols(s.col as usize)
    }
}

/// The bf16 recipe without tiles: A and B rounded to bf16 (row-major copies), then gemm's f32
/// product of the copies. Products of two bf16 numbers are exact in f32, so this differs from
/// the tile path only in the order of the f32 sums.
///
/// # Safety
/// As [`product`].
#[allow(clippy::too_many_arguments)]
unsafe fn bf16_fma_product(
    rows: usize,
    cols: usize,
    inner: usize,
    c: &mut [f32],
    a: &[f32],
    sa: Strides,
    b: &[f32],
    sb: Strides,
    out: Output,
) {
    ROUNDED.with(|r| {
        let (ra, rb) = &mut *r.borrow_mut();
        // SAFETY: the caller's contract covers what the strides address; the copies are
        // row-major with exactly the elements the new strides address.
        unsafe {
            rounded_copy(a, sa, rows, inner, ra);
            rounded_copy(b, sb, inner, cols, rb);
            product(
                rows,
                cols,
                inner,
                c,
                ra,
                Strides::rows(inner),
                rb,
                Strides::rows(cols),
                out,
                Precision::F32,
            )
        }
    })
}

/// How a row-major operand is walked: its column stride and row stride (a transpose swaps
/// them).
#[derive(Clone, Copy)]
struct Strides {
    col: isize,
    row: isize,
}

impl Strides {
    /// A row-major matrix with rows of `n`.
    fn rows(n: usize) -> Self {
        Strides {
            col: 1,
            row: n as isize,
        }
    }
    /// The transpose of a row-major matrix with rows of `n`.
    fn transposed(n: usize) -> Self {
        Strides {
            col: n as isize,
            row: 1,
        }
    }
}

/// C (rows×cols, row-major) from A·B over `inner` as `out` says. f32 computes a bias as C
/// filled with it and gemm accumulating onto it; on tiles the accumulators start from it.
///
/// # Safety
/// A must hold every element `rows`×`inner` addresses with its strides, B every element of
/// `inner`×`cols`, and C `rows`×`cols` elements; the public wrappers assert these lengths.
/// One of each operand's strides is 1.
#[allow(clippy::too_many_arguments)]
unsafe fn product(
    rows: usize,
    cols: usize,
    inner: usize,
    c: &mut [f32],
    a: &[f32],
    sa: Strides,
    b: &[f32],
    sb: Strides,
    out: Output,
    precision: Precision,
) {
    if on_tiles(precision, rows, cols, inner) {
        #[cfg(target_arch = "x86_64")]
        if let Some(kernel) = Bf16Path::detect().kernel() {
            let (la, lb) = (layout(sa), layout(sb));
            return super::amx::product(kernel, rows, cols, inner, c, a, la, b, lb, out);
        }
        // SAFETY: the caller's contract is this function's.
        return unsafe { bf16_fma_product(rows, cols, inner, c, a, sa, b, sb, out) };
    }
    let accumulate = match out {
        Output::Overwrite => false,
        Output::Accumulate => true,
        Output::Bias(bias) => {
            super::kernels::fill_rows(&mut c[..rows * cols], bias);
            true
        }
    };
    gemm(
        rows,
        cols,
        inner,
        c.as_mut_ptr(),
        1,
        cols as isize,
        accumulate,
        a.as_ptr(),
        sa.col,
        sa.row,
        b.as_ptr(),
        sb.col,
        sb.row,
        if accumulate { 1.0 } else { 0.0 },
        1.0,
        false,
        false,
        false,
        Parallelism::None,
    )
}

/// C (k×n) = Aᵀ · B with A (m×k) and B (m×n), or C += Aᵀ·B when `accumulate`.
#[allow(clippy::too_many_arguments)]
pub fn matmul_at_b(
    a: &[f32],
    b: &[f32],
    c: &mut [f32],
    m: usize,
    k: usize,
    n: usize,
    accumulate: bool,
    precision: Precision,
) {
    assert!(a.len() >= m * k && b.len() >= m * n && c.len() >= k * n);
    let (sa, sb) = (Strides::transposed(k), Strides::rows(n));
    // SAFETY: the asserted lengths cover every element these strides address.
    unsafe { product(k, n, m, c, a, sa, b, sb, sum_into(accumulate), precision) }
}

/// C (m×k) = A (m×n) · Bᵀ with B (k×n).
#[allow(clippy::too_many_arguments)]
pub fn matmul_a_bt(
    a: &[f32],
    b: &[f32],
    c: &mut [f32],
    m: usize,
    n: usize,
    k: usize,
    precision: Precision,
) {
    assert!(a.len() >= m * n && b.len() >= k * n && c.len() >= m * k);
    let (sa, sb) = (Strides::rows(n), Strides::transposed(n));
    // SAFETY: as above.
    unsafe { product(m, k, n, c, a, sa, b, sb, Output::Overwrite, precision) }
}

/// One dense layer's forward pass: Y (m×n) = X (m×k) · W (k×n) + bias, then ReLU when `relu`.
#[allow(clippy::too_many_arguments)]
pub fn dense_forward(
    x: &[f32],
    w: &[f32],
    bias: &[f32],
    y: &mut [f32],
    m: usize,
    k: usize,
    n: usize,
    relu: bool,
    precision: Precision,
) {
    assert!(x.len() >= m * k && w.len() >= k * n && y.len() >= m * n && bias.len() == n);
    let (sx, sw) = (Strides::rows(k), Strides::rows(n));
    // SAFETY: the asserted lengths cover every element these strides address.
    unsafe { product(m, n, k, y, x, sx, w, sw, Output::Bias(bias), precision) };
    if relu {
        super::kernels::relu(&mut y[..m * n]);
    }
}

/// The kernel level a training at `precision` runs on this CPU, as its job file records it
/// (`trained_isa`): gemm's f32 level, and at bf16 the bf16 path after a `+`
/// (`x86-64-v3+bf16-fma`, `x86-64-v4+avx512-bf16`, `x86-64-v4+amx`).
pub fn kernel_isa(precision: Precision) -> String {
    let f32_level = f32_kernel_isa();
    match precision {
        Precision::F32 => f32_level.to_string(),
        Precision::Bf16 => format!("{f32_level}+{}", Bf16Path::detect().name()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn bf16_rounding_is_nearest_even_and_flushes_subnormals() {
        // 1 + 2^-8 is a tie between 1 and 1 + 2^-7 (even: 1); 1 + 3·2^-8 a tie (even: 1 + 2^-6).
        assert_eq!(bf16_round(1.0 + 2f32.powi(-8)), 1.0);
        assert_eq!(bf16_round(1.0 + 3.0 * 2f32.powi(-8)), 1.0 + 2f32.powi(-6));
        assert_eq!(
            bf16_round(1.0 + 2f32.powi(-8) + 2f32.powi(-20)),
            1.0 + 2f32.powi(-7)
        );
        assert_eq!(bf16_round(-2.5), -2.5);
        assert!(bf16_round(f32::NAN).is_nan());
        assert_eq!(bf16_round(f32::INFINITY), f32::INFINITY);
        assert_eq!(bf16_round(f32::MAX), f32::INFINITY);
        assert_eq!(bf16_round(1e-40).to_bits(), 0);
        assert_eq!(bf16_round(-1e-40).to_bits(), 0x8000_0000);
    }

    /// A random m×n matrix whose rows have magnitudes from 1e-18 to 1e18 (their products stay
    /// normal f32 numbers) beside order-one ones.
    fn matrix(rng: &mut impl Rng, m: usize, n: usize) -> Vec<f32> {
        (0..m * n)
            .map(|i| {
                let scale = match (i / n) % 4 {
                    0 => 1e-18,
                    1 => 1e18,
                    _ => 1.0,
                };
                scale * (rng.random::<f32>() * 2.0 - 1.0)
            })
            .collect()
    }

    /// Σ_k r(a) r(b) in f64 and the f32 rounding bound of a k-term sum of those products.
    fn reference(a: &[f32], b: &[f32], m: usize, k: usize, n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut c = vec![0.0; m * n];
        let mut bound = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                let (mut s, mut abs) = (0.0f64, 0.0f64);
                for p in 0..k {
                    let x = bf16_round(a[i * k + p]) as f64 * bf16_round(b[p * n + j]) as f64;
                    s += x;
                    abs += x.abs();
                }
                c[i * n + j] = s;
                bound[i * n + j] = (k as f64 + 2.0) * f32::EPSILON as f64 * abs;
            }
        }
        (c, bound)
    }

    #[test]
    fn the_fma_path_is_the_bf16_recipe_within_the_f32_sum_bound() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for (m, k, n) in [(17, 16, 16), (40, 256, 33), (256, 256, 256)] {
            let (a, b) = (matrix(&mut rng, m, k), matrix(&mut rng, k, n));
            let mut c = vec![0.0f32; m * n];
            // SAFETY: a, b and c are exactly m×k, k×n and m×n row-major.
            unsafe {
                bf16_fma_product(
                    m,
                    n,
                    k,
                    &mut c,
                    &a,
                    Strides::rows(k),
                    &b,
                    Strides::rows(n),
                    Output::Overwrite,
                )
            };
            let (want, bound) = reference(&a, &b, m, k, n);
            for i in 0..m * n {
                let err = (c[i] as f64 - want[i]).abs();
                assert!(
                    err <= bound[i],
                    "{m}x{k}x{n} [{i}]: {} vs {} (bound {})",
                    c[i],
                    want[i],
                    bound[i]
                );
            }
            // The product is not f32's: rounding the operands changed the result.
            let mut exact = vec![0.0f32; m * n];
            dense_forward(
                &a,
                &b,
                &vec![0.0; n],
                &mut exact,
                m,
                k,
                n,
                false,
                Precision::F32,
            );
            assert_ne!(exact, c);
            // On a CPU with AMX or AVX-512 BF16 those paths compute the same recipe within
            // the same bound (the paths sum in different orders, so they need not agree bit
            // for bit; how many differ is printed).
            #[cfg(target_arch = "x86_64")]
            for kernel in [
                super::super::amx::Kernel::Tiles,
                super::super::amx::Kernel::Dot,
            ] {
                if let Err(why) = kernel.available() {
                    eprintln!("{kernel:?} skipped: {why}");
                    continue;
                }
                let mut t = vec![0.0f32; m * n];
                super::super::amx::product(
                    kernel,
                    m,
                    n,
                    k,
                    &mut t,
                    &a,
                    super::super::amx::Layout::Rows(k),
                    &b,
                    super::super::amx::Layout::Rows(n),
                    Output::Overwrite,
                );
                for i in 0..m * n {
                    assert!(
                        (t[i] as f64 - want[i]).abs() <= bound[i],
                        "{kernel:?} [{i}]"
                    );
                }
                let differ = t.iter().zip(&c).filter(|(x, y)| x != y).count();
                eprintln!(
                    "{m}x{k}x{n}: {kernel:?} and FMA differ in {differ} of {} entries",
                    m * n
                );
            }
        }
    }
}
