//! Small neural-network kit for the agents: a multilayer perceptron with explicit forward and
//! backward passes over flat `f32` parameter buffers, and optimisers that update those buffers
//! in place. No autograd graph is built: each phase of an update computes exactly the gradients
//! it needs. Matrix products go through the `gemm` crate (the kernels candle uses on CPU);
//! candle is the tensor and serialisation layer (safetensors) and the reference the gradients
//! are tested against.

pub mod kernels;
pub mod linalg;
pub mod mlp;
pub mod norm;
pub mod optim;
pub mod store;

pub use mlp::{Mlp, MlpCache};
pub use optim::{Adam, GradClip, RmsProp};
