//! What an agent needs of a network: a forward pass on a batch, a backward pass for the
//! parameters and/or the input, one flat parameter buffer (for the optimisers and Polyak
//! averaging). [`Mlp`] and [`SetNet`] are the two networks; SAC is written against this trait.

use std::fmt::Debug;

use super::kernels;
use super::mlp::{Mlp, MlpCache};
use super::set_net::{SetNet, SetNetCache};

/// A network's forward-pass cache.
pub trait NetCache: Default + Clone + Debug + Send {
    /// The last forward pass's output (batch × output).
    fn output(&self) -> &[f32];
}

/// A differentiable network with its parameters in one flat buffer.
pub trait Net: Clone + Debug + Send {
    /// The activations a forward pass keeps for the backward pass.
    type Cache: NetCache;
    /// The outputs for `batch` rows of `input` into `cache`.
    fn forward(&self, input: &[f32], batch: usize, cache: &mut Self::Cache);
    /// ∂L/∂θ accumulated into `grad_params`, ∂L/∂input written into `grad_input` (each when
    /// given) from ∂L/∂output of the last forward.
    fn backward(
        &self,
        cache: &mut Self::Cache,
        grad_output: &[f32],
        grad_params: Option<&mut [f32]>,
        grad_input: Option<&mut [f32]>,
    );
    /// The parameters.
    fn params(&self) -> &[f32];
    /// The parameters, to change.
    fn params_mut(&mut self) -> &mut [f32];
    /// Number of parameters.
    fn n_params(&self) -> usize {
        self.params().len()
    }
    /// Polyak averaging, Eq. (soft): θ̄ ← η θ + (1 − η) θ̄ (self is θ̄).
    fn soft_update_from(&mut self, online: &Self, eta: f32) {
        kernels::polyak(self.params_mut(), online.params(), eta);
    }
}

impl NetCache for MlpCache {
    fn output(&self) -> &[f32] {
        MlpCache::output(self)
    }
}

impl Net for Mlp {
    type Cache = MlpCache;
    fn forward(&self, input: &[f32], batch: usize, cache: &mut MlpCache) {
        Mlp::forward(self, input, batch, cache)
    }
    fn backward(
        &self,
        cache: &mut MlpCache,
        grad_output: &[f32],
        grad_params: Option<&mut [f32]>,
        grad_input: Option<&mut [f32]>,
    ) {
        Mlp::backward(self, cache, grad_output, grad_params, grad_input)
    }
    fn params(&self) -> &[f32] {
        &self.params
    }
    fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }
}

impl NetCache for SetNetCache {
    fn output(&self) -> &[f32] {
        &self.out
    }
}

impl Net for SetNet {
    type Cache = SetNetCache;
    fn forward(&self, input: &[f32], batch: usize, cache: &mut SetNetCache) {
        SetNet::forward(self, input, batch, cache)
    }
    fn backward(
        &self,
        cache: &mut SetNetCache,
        grad_output: &[f32],
        grad_params: Option<&mut [f32]>,
        grad_input: Option<&mut [f32]>,
    ) {
        SetNet::backward(self, cache, grad_output, grad_params, grad_input)
    }
    fn params(&self) -> &[f32] {
        &self.params
    }
    fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }
}
