//! Row-major single-precision matrix products on one thread (gemm's microkernels, AVX-512
//! where the CPU has it, chosen at run time).

use gemm::{gemm, Parallelism};

/// C (m×n) = A (m×k) · B (k×n), or C += A·B when `accumulate`.
pub fn matmul(a: &[f32], b: &[f32], c: &mut [f32], m: usize, k: usize, n: usize, accumulate: bool) {
    assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    // SAFETY: the asserted lengths cover every element the strides below address.
    unsafe {
        gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.as_ptr(),
            1,
            k as isize,
            b.as_ptr(),
            1,
            n as isize,
            if accumulate { 1.0 } else { 0.0 },
            1.0,
            false,
            false,
            false,
            Parallelism::None,
        )
    }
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
    // SAFETY: as above; Aᵀ is addressed with row stride 1 and column stride k.
    unsafe {
        gemm(
            k,
            n,
            m,
            c.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.as_ptr(),
            k as isize,
            1,
            b.as_ptr(),
            1,
            n as isize,
            if accumulate { 1.0 } else { 0.0 },
            1.0,
            false,
            false,
            false,
            Parallelism::None,
        )
    }
}

/// C (m×k) = A (m×n) · Bᵀ with B (k×n).
pub fn matmul_a_bt(a: &[f32], b: &[f32], c: &mut [f32], m: usize, n: usize, k: usize) {
    assert!(a.len() >= m * n && b.len() >= k * n && c.len() >= m * k);
    // SAFETY: as above; Bᵀ is addressed with row stride 1 and column stride n.
    unsafe {
        gemm(
            m,
            k,
            n,
            c.as_mut_ptr(),
            1,
            k as isize,
            false,
            a.as_ptr(),
            1,
            n as isize,
            b.as_ptr(),
            n as isize,
            1,
            0.0,
            1.0,
            false,
            false,
            false,
            Parallelism::None,
        )
    }
}
