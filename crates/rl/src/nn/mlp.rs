//! Multilayer perceptron: ReLU hidden layers, linear output, parameters in one flat buffer
//! (per layer: weight in×out row-major, then bias), initialised like PyTorch's `nn.Linear`
//! (U(±1/√fan_in) for weights and biases).

use rand::Rng;

use super::kernels;
use super::linalg::{dense_forward, matmul_a_bt, matmul_at_b};
use super::Precision;

/// An MLP with layer sizes `sizes` = [input, hidden…, output].
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    /// Layer sizes [input, hidden…, output].
    pub sizes: Vec<usize>,
    /// All weights and biases, layer after layer.
    pub params: Vec<f32>,
    /// Offset of each layer's weight in `params` (its bias follows the weight).
    offsets: Vec<usize>,
    /// Precision of the matrix products (parameters stay f32).
    pub precision: Precision,
}

/// Activations of one forward pass, kept for the backward pass; reused across calls.
#[derive(Debug, Clone, Default)]
pub struct MlpCache {
    /// Rows of the last forward pass.
    pub batch: usize,
    /// acts[0] is the input, acts[l+1] the output of layer l (after ReLU for hidden layers).
    pub acts: Vec<Vec<f32>>,
    delta: Vec<f32>,
    delta_prev: Vec<f32>,
}

impl MlpCache {
    /// The last forward pass's output (batch × output).
    pub fn output(&self) -> &[f32] {
        let last = self.acts.last().expect("forward was called");
        &last[..]
    }
}

impl Mlp {
    /// A new MLP with PyTorch-style initialisation from `rng`.
    pub fn new(sizes: &[usize], rng: &mut impl Rng) -> Self {
        assert!(sizes.len() >= 2 && sizes.iter().all(|&s| s > 0));
        let mut offsets = Vec::new();
        let mut params = Vec::new();
        for w in sizes.windows(2) {
            let (fan_in, fan_out) = (w[0], w[1]);
            offsets.push(params.len());
            let bound = 1.0 / (fan_in as f32).sqrt();
            params.extend((0..fan_in * fan_out + fan_out).map(|_| rng.random_range(-bound..bound)));
        }
        Mlp {
            sizes: sizes.to_vec(),
            params,
            offsets,
            precision: Precision::F32,
        }
    }

    /// An MLP with the given sizes and parameters (length must match).
    pub fn from_params(sizes: &[usize], params: Vec<f32>) -> Option<Self> {
        let mut offsets = Vec::new();
        let mut n = 0;
        for w in sizes.windows(2) {
            offsets.push(n);
            n += w[0] * w[1] + w[1];
        }
        (n == params.len()).then(|| Mlp {
            sizes: sizes.to_vec(),
            params,
            offsets,
            precision: Precision::F32,
        })
    }

    /// The same network computing its products at `precision`.
    pub fn with_precision(self, precision: Precision) -> Self {
        Mlp { precision, ..self }
    }

    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.params.len()
    }
    /// Number of layers (weight matrices).
    pub fn n_layers(&self) -> usize {
        self.sizes.len() - 1
    }
    /// Length of an input row.
    pub fn input_dim(&self) -> usize {
        self.sizes[0]
    }
    /// Length of an output row.
    pub fn output_dim(&self) -> usize {
        *self.sizes.last().unwrap()
    }

    /// (weight, bias) ranges of layer l in the flat buffer.
    pub fn layer_ranges(&self, l: usize) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        layer_ranges(&self.sizes, &self.offsets, l)
    }

    /// Scales the last layer's weights and biases (small initial outputs for policy heads).
    pub fn scale_last_layer(&mut self, factor: f32) {
        let (w, b) = self.layer_ranges(self.n_layers() - 1);
        self.params[w.start..b.end]
            .iter_mut()
            .for_each(|p| *p *= factor);
    }

    /// Forward pass on `batch` rows of `input` (batch × input_dim); the output is
    /// `cache.output()`.
    pub fn forward(&self, input: &[f32], batch: usize, cache: &mut MlpCache) {
        self.layers().forward(input, batch, cache);
    }

    /// Backward pass for the last forward: `grad_output` is ∂L/∂output (batch × output).
    /// Accumulates ∂L/∂θ into `grad_params` when given (same layout as `params`); writes
    /// ∂L/∂input into `grad_input` when given. Skipping the parameter gradients (a critic seen
    /// by the actor's loss) saves a third of the work.
    pub fn backward(
        &self,
        cache: &mut MlpCache,
        grad_output: &[f32],
        grad_params: Option<&mut [f32]>,
        grad_input: Option<&mut [f32]>,
    ) {
        self.layers()
            .backward(cache, grad_output, grad_params, grad_input);
    }

    /// Layer sizes and weight offsets of an MLP whose parameters start at `start` of a larger
    /// buffer (a network made of several MLPs keeps one flat buffer).
    pub fn offsets_from(sizes: &[usize], start: usize) -> (Vec<usize>, usize) {
        let mut offsets = Vec::new();
        let mut n = start;
        for w in sizes.windows(2) {
            offsets.push(n);
            n += w[0] * w[1] + w[1];
        }
        (offsets, n)
    }

    fn layers(&self) -> Layers<'_> {
        Layers {
            sizes: &self.sizes,
            offsets: &self.offsets,
            params: &self.params,
            precision: self.precision,
        }
    }

    /// Polyak averaging, Eq. (soft): θ̄ ← η θ + (1 − η) θ̄ (self is θ̄).
    pub fn soft_update_from(&mut self, online: &Mlp, eta: f32) {
        kernels::polyak(&mut self.params, &online.params, eta);
    }
}

/// (weight, bias) ranges of layer l of an MLP with these sizes and weight offsets.
fn layer_ranges(
    sizes: &[usize],
    offsets: &[usize],
    l: usize,
) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
    let (i, o) = (sizes[l], sizes[l + 1]);
    let w = offsets[l];
    (w..w + i * o, w + i * o..w + i * o + o)
}

/// An MLP's layers inside a parameter buffer that may hold more than this MLP.
#[derive(Clone, Copy)]
pub struct Layers<'a> {
    /// Layer sizes [input, hidden…, output].
    pub sizes: &'a [usize],
    /// Offset of each layer's weight in `params`.
    pub offsets: &'a [usize],
    /// The buffer holding the layers.
    pub params: &'a [f32],
    /// Precision of the matrix products.
    pub precision: Precision,
}

impl Layers<'_> {
    /// Forward pass on `batch` rows of `input` (batch × input_dim); the output is
    /// `cache.output()`.
    pub fn forward(&self, input: &[f32], batch: usize, cache: &mut MlpCache) {
        let layers = self.sizes.len() - 1;
        assert_eq!(input.len(), batch * self.sizes[0], "MLP input shape");
        cache.batch = batch;
        cache.acts.resize_with(layers + 1, Vec::new);
        for (l, size) in self.sizes.iter().enumerate() {
            cache.acts[l].resize(batch * size, 0.0);
        }
        cache.acts[0].copy_from_slice(input);
        for l in 0..layers {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            let (wr, br) = layer_ranges(self.sizes, self.offsets, l);
            let (head, tail) = cache.acts.split_at_mut(l + 1);
            let (x, y) = (&head[l], &mut tail[0]);
            let relu = l + 1 < layers;
            let (w, b) = (&self.params[wr], &self.params[br]);
            dense_forward(x, w, b, y, batch, i, o, relu, self.precision);
        }
    }

    /// Backward pass for the last forward: `grad_output` is ∂L/∂output (batch × output).
    /// Accumulates ∂L/∂θ into `grad_params` when given (same layout as `params`); writes
    /// ∂L/∂input into `grad_input` when given. Skipping the parameter gradients (a critic seen
    /// by the actor's loss) saves a third of the work.
    pub fn backward(
        &self,
        cache: &mut MlpCache,
        grad_output: &[f32],
        mut grad_params: Option<&mut [f32]>,
        grad_input: Option<&mut [f32]>,
    ) {
        let layers = self.sizes.len() - 1;
        let batch = cache.batch;
        assert_eq!(
            grad_output.len(),
            batch * *self.sizes.last().unwrap(),
            "MLP grad_output shape"
        );
        let mut delta = std::mem::take(&mut cache.delta);
        let mut prev = std::mem::take(&mut cache.delta_prev);
        delta.clear();
        delta.extend_from_slice(grad_output);
        let want_input = grad_input.is_some();
        for l in (0..layers).rev() {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            let (wr, br) = layer_ranges(self.sizes, self.offsets, l);
            if let Some(g) = grad_params.as_deref_mut() {
                matmul_at_b(
                    &cache.acts[l],
                    &delta,
                    &mut g[wr.clone()],
                    batch,
                    i,
                    o,
                    true,
                    self.precision,
                );
                kernels::add_row_sums(&mut g[br], &delta);
            }
            if l == 0 && !want_input {
                break;
            }
            prev.resize(batch * i, 0.0);
            matmul_a_bt(
                &delta,
                &self.params[wr],
                &mut prev,
                batch,
                o,
                i,
                self.precision,
            );
            if l > 0 {
                // ReLU': the layer's input is the previous layer's post-activation output.
                kernels::relu_mask(&mut prev, &cache.acts[l]);
            }
            std::mem::swap(&mut delta, &mut prev);
        }
        if let Some(gi) = grad_input {
            gi.copy_from_slice(&delta[..batch * self.sizes[0]]);
        }
        cache.delta = delta;
        cache.delta_prev = prev;
    }
}
