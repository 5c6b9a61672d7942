//! What a matrix product does with its output C, shared by the f32 path (`linalg`) and the
//! tile path (`amx`).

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
