//! What a matrix product does with its output C, shared by the f32 path (`linalg`) and the
//! bf16 paths (`amx`, `dpbf16`), and the 32 × 32 block of C that the two bf16 kernels compute.

/// What a product does with C.
#[derive(Clone, Copy)]
pub enum Output<'a> {
    /// C = A·B.
    Overwrite,
    /// C += A·B.
    Accumulate,
    /// C = A·B + bias (one value per column of C).
    Bias(&'a [f32]),
}

/// What the accumulators of a block of C start from (the tiles', and `dpbf16`'s).
#[derive(Clone, Copy)]
pub enum Start {
    /// Zero.
    Zero,
    /// The block of C itself (C += A·B).
    C,
    /// 32 bias values, the same for every row: a tile load with row stride 0 repeats them.
    Bias(*const f32),
}

/// One 32×32 block of C from the packed operands: C = start + A[32×k] · B[k×32] (the tiles'
/// and `dpbf16`'s kernels take the same).
///
/// Its users promise: `a` addresses 32 rows of `lda` bytes with `kb`·64 readable bytes each;
/// `b` addresses `kb`·16 rows of `ldb` bytes with 128 readable bytes each; `c` addresses 32
/// rows of `ldc` bytes with 128 readable and writable bytes each; a `Start::Bias` pointer has
/// 32 readable f32.
#[derive(Clone, Copy)]
pub struct Block {
    /// A's first row (bf16 pairs).
    pub a: *const u16,
    /// A's row stride in bytes.
    pub lda: usize,
    /// B's first row of pairs.
    pub b: *const u16,
    /// B's row stride in bytes.
    pub ldb: usize,
    /// The 32-wide steps of k.
    pub kb: usize,
    /// C's first row.
    pub c: *mut f32,
    /// C's row stride in bytes.
    pub ldc: usize,
    /// What the accumulators start from.
    pub start: Start,
}
