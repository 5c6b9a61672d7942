//! Row-major single-precision matrix products on one thread (gemm's microkernels, AVX-512
//! where the CPU has it, chosen at run time).

use gemm::{gemm, Parallelism};

/// How a row-major operand is walked: its column stride and row stride (a transpose swaps
/// them).
#[derive(Clone, Copy)]
struct Strides {
    col: isize,
    row: isize,
}

/// C (rows×cols, row-major) = A·B over `inner`, or C += A·B when `accumulate`.
///
/// # Safety
/// A must hold every element `rows`×`inner` addresses with its strides, B every element of
/// `inner`×`cols`, and C `rows`×`cols` elements; the public wrappers assert these lengths.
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
    accumulate: bool,
) {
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

/// C (m×n) = A (m×k) · B (k×n), or C += A·B when `accumulate`.
pub fn matmul(a: &[f32], b: &[f32], c: &mut [f32], m: usize, k: usize, n: usize, accumulate: bool) {
    assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    let (sa, sb) = (
        Strides {
            col: 1,
            row: k as isize,
        },
        Strides {
            col: 1,
            row: n as isize,
        },
    );
    // SAFETY: the asserted lengths cover every element these strides address.
    unsafe { product(m, n, k, c, a, sa, b, sb, accumulate) }
}

/// C (k×n) = Aᵀ · B with A (m×k) and B (m×n), or C += Aᵀ·B when `accumulate`.
pub fn matmul_at_b(
    a: &[f32],
    b: &[f32],
    c: &mut [f32],
    m: usize,
    k: usize,
    n: usize,
    accumulate: bool,
) {
    assert!(a.len() >= m * k && b.len() >= m * n && c.len() >= k * n);
    // Aᵀ is addressed with column stride k and row stride 1.
    let (sa, sb) = (
        Strides {
            col: k as isize,
            row: 1,
        },
        Strides {
            col: 1,
            row: n as isize,
        },
    );
    // SAFETY: as above.
    unsafe { product(k, n, m, c, a, sa, b, sb, accumulate) }
}

/// C (m×k) = A (m×n) · Bᵀ with B (k×n).
pub fn matmul_a_bt(a: &[f32], b: &[f32], c: &mut [f32], m: usize, n: usize, k: usize) {
    assert!(a.len() >= m * n && b.len() >= k * n && c.len() >= m * k);
    // Bᵀ is addressed with column stride n and row stride 1.
    let (sa, sb) = (
        Strides {
            col: 1,
            row: n as isize,
        },
        Strides {
            col: n as isize,
            row: 1,
        },
    );
    // SAFETY: as above.
    unsafe { product(m, k, n, c, a, sa, b, sb, false) }
}
