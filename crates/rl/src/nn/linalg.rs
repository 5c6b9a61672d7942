//! Row-major matrix products on one thread: f32 through gemm's microkernels (AVX-512 where the
//! CPU has it, chosen at run time), or bf16 operands with f32 sums on AMX tiles.

use gemm::{gemm, Parallelism};

use super::product::Output;
use super::Precision;

/// The instruction-set level whose f32 micro-kernels gemm runs on this CPU: `x86-64-v4`
/// (AVX-512), `x86-64-v3` (AVX2 + FMA) or `baseline`. Training products round differently in
/// their last bits at different levels (docs/MODEL.md, "Bit-identity"), so a training's job
/// file records it and `verify` reruns a training only at the level it was made at.
pub fn f32_kernel_isa() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return "x86-64-v4";
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return "x86-64-v3";
        }
    }
    "baseline"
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
    #[cfg(target_arch = "x86_64")]
    if on_tiles(precision, rows, cols, inner) {
        let (la, lb) = (layout(sa), layout(sb));
        return super::amx::product(rows, cols, inner, c, a, la, b, lb, out);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = on_tiles(precision, rows, cols, inner);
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
