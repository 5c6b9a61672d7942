//! Small neural-network kit for the agents: a multilayer perceptron with explicit forward and
//! backward passes over flat `f32` parameter buffers, and optimisers that update those buffers
//! in place. No autograd graph is built: each phase of an update computes exactly the gradients
//! it needs. Matrix products go through the `gemm` crate (the kernels candle uses on CPU), or
//! in bf16 through the AMX kernel of `amx.rs` or the AVX-512 BF16 one of `dpbf16.rs` when a
//! network's [`Precision`] asks for it.
//! Tensors are read and written with the `safetensors` crate (byte for byte as candle writes
//! them). candle is the reference the gradients are tested against
//! (`crates/rl/tests/rl/gradients.rs`) and, in `candle_net.rs`, the autograd of networks
//! written with candle-nn that train through the same agents (slower; for trying
//! architectures).

#[cfg(target_arch = "x86_64")]
pub mod amx;
pub mod candle_net;
#[cfg(target_arch = "x86_64")]
pub mod dpbf16;
pub mod kernels;
pub mod linalg;
pub mod mlp;
pub mod net;
pub mod norm;
pub mod optim;
pub mod precision;
pub mod product;
pub mod set_net;
pub mod store;

pub use candle_net::{CandleCache, CandleMlp, CandleModel, CandleNet};
pub use mlp::{Mlp, MlpCache};
pub use net::{Net, NetCache};
pub use optim::{Adam, GradClip, RmsProp};
pub use precision::Precision;
pub use set_net::{SetNet, SetNetCache, SetShape};
