//! A network written with candle-nn that trains through the same SAC: a [`Net`] whose backward
//! pass is candle's autograd. A new architecture (attention over users, a graph network) is a
//! [`CandleModel`] — its parameters' shapes and a forward pass in candle ops — and needs no
//! hand-written gradient; once it pays, it is ported to the fast path ([`super::Mlp`],
//! [`super::SetNet`]). [`CandleMlp`] is the MLP written this way, with [`super::Mlp`]'s
//! parameter layout, so the two agree to rounding (`crates/rl/tests/rl/candle_net.rs`) and
//! `--hp network=candle-mlp` trains SAC through it; `uav-isac bench train` prints its update
//! rate beside the fast path's. Products in f32 on the CPU.

use std::fmt::Debug;
use std::ops::Range;

use candle_core::{Device, Tensor, Var};

use super::mlp::Mlp;
use super::net::{Net, NetCache};

/// A network as candle ops: the shape of each parameter tensor, in the order of the flat
/// buffer (each row-major), and the forward pass on candle tensors.
pub trait CandleModel: Clone + Debug + Send + Sync + 'static {
    /// Every parameter tensor's shape, in buffer order.
    fn shapes(&self) -> Vec<Vec<usize>>;
    /// Length of one input row.
    fn input_dim(&self) -> usize;
    /// The output (batch × out) of `input` (batch × in) under `params` (one tensor per shape).
    fn forward(&self, params: &[Tensor], input: &Tensor) -> candle_core::Result<Tensor>;
}

/// The MLP of [`super::Mlp`] (ReLU hidden layers, linear output) as `candle_nn::Linear` layers,
/// on [`super::Mlp`]'s buffer: per layer the weight in × out row-major, then the bias.
#[derive(Debug, Clone, PartialEq)]
pub struct CandleMlp {
    /// Layer sizes [input, hidden…, output].
    pub sizes: Vec<usize>,
}

impl CandleModel for CandleMlp {
    fn shapes(&self) -> Vec<Vec<usize>> {
        self.sizes
            .windows(2)
            .flat_map(|w| [vec![w[0], w[1]], vec![w[1]]])
            .collect()
    }
    fn input_dim(&self) -> usize {
        self.sizes[0]
    }
    fn forward(&self, params: &[Tensor], input: &Tensor) -> candle_core::Result<Tensor> {
        use candle_nn::Module;
        let layers = params.len() / 2;
        let mut h = input.clone();
        for (l, p) in params.chunks(2).enumerate() {
            // candle-nn's Linear holds its weight out × in; ours is in × out.
            let linear = candle_nn::Linear::new(p[0].t()?, Some(p[1].clone()));
            h = linear.forward(&h)?;
            if l + 1 < layers {
                h = h.relu()?;
            }
        }
        Ok(h)
    }
}

/// A [`CandleModel`] with its parameters in one flat buffer, as every [`Net`] has them (for
/// the optimisers, Polyak averaging and checkpoints).
#[derive(Debug, Clone)]
pub struct CandleNet<M: CandleModel> {
    /// The candle module (shapes and forward pass).
    pub model: M,
    /// Its parameters, in the order of the module's shapes.
    pub params: Vec<f32>,
    ranges: Vec<(Range<usize>, Vec<usize>)>,
}

impl<M: CandleModel> CandleNet<M> {
    /// The network with parameters `params` (their length must be the shapes' total).
    pub fn new(model: M, params: Vec<f32>) -> Self {
        let mut ranges = Vec::new();
        let mut at = 0;
        for shape in model.shapes() {
            let n: usize = shape.iter().product();
            ranges.push((at..at + n, shape));
            at += n;
        }
        assert_eq!(at, params.len(), "parameter buffer of the model's shapes");
        CandleNet {
            model,
            params,
            ranges,
        }
    }
}

impl CandleNet<CandleMlp> {
    /// The candle-nn MLP with `mlp`'s weights.
    pub fn from_mlp(mlp: &Mlp) -> Self {
        let model = CandleMlp {
            sizes: mlp.sizes.clone(),
        };
        Self::new(model, mlp.params.clone())
    }

    /// The fast-path MLP with these weights (for saving and evaluation).
    pub fn to_mlp(&self) -> Mlp {
        Mlp::from_params(&self.model.sizes, self.params.clone())
            .expect("a CandleMlp's buffer has its sizes' length")
    }
}

/// The graph of the last forward pass: the variables it read and its output.
#[derive(Debug, Clone)]
struct Graph {
    params: Vec<Var>,
    input: Var,
    output: Tensor,
}

/// A [`CandleNet`]'s forward cache: the output as a flat buffer and the graph for backward.
#[derive(Debug, Clone, Default)]
pub struct CandleCache {
    out: Vec<f32>,
    graph: Option<Graph>,
}

impl NetCache for CandleCache {
    fn output(&self) -> &[f32] {
        &self.out
    }
}

/// A candle error here is a shape that this module built wrong, not bad input.
fn built(r: candle_core::Result<Tensor>) -> Tensor {
    r.expect("candle graph of a CandleNet (shapes from its model)")
}

impl<M: CandleModel> Net for CandleNet<M> {
    type Cache = CandleCache;

    fn forward(&self, input: &[f32], batch: usize, cache: &mut CandleCache) {
        let dev = Device::Cpu;
        let params: Vec<Var> = self
            .ranges
            .iter()
            .map(|(r, shape)| {
                Var::from_slice(&self.params[r.clone()], shape.as_slice(), &dev)
                    .expect("parameter tensor of its shape")
            })
            .collect();
        let input = Var::from_slice(input, (batch, self.model.input_dim()), &dev)
            .expect("input of batch rows");
        let tensors: Vec<Tensor> = params.iter().map(|v| v.as_tensor().clone()).collect();
        let output = built(self.model.forward(&tensors, input.as_tensor()));
        cache.out = built(output.flatten_all()).to_vec1().expect("f32 output");
        cache.graph = Some(Graph {
            params,
            input,
            output,
        });
    }

    fn backward(
        &self,
        cache: &mut CandleCache,
        grad_output: &[f32],
        grad_params: Option<&mut [f32]>,
        grad_input: Option<&mut [f32]>,
    ) {
        let g = cache.graph.as_ref().expect("forward was called");
        let seed = built(Tensor::from_slice(
            grad_output,
            g.output.shape(),
            &Device::Cpu,
        ));
        // ∂/∂θ of Σ output ⊙ ∂L/∂output is the vector-Jacobian product the caller asks for.
        let loss = built(built(g.output.mul(&seed)).sum_all());
        let grads = loss
            .backward()
            .expect("candle autograd of the forward graph");
        let flat = |v: &Var| -> Option<Vec<f32>> {
            grads
                .get(v.as_tensor())
                .map(|t| built(t.flatten_all()).to_vec1().expect("f32 gradient"))
        };
        if let Some(gp) = grad_params {
            for (v, (r, _)) in g.params.iter().zip(&self.ranges) {
                if let Some(d) = flat(v) {
                    for (acc, x) in gp[r.clone()].iter_mut().zip(d) {
                        *acc += x;
                    }
                }
            }
        }
        if let Some(gi) = grad_input {
            match flat(&g.input) {
                Some(d) => gi.copy_from_slice(&d),
                None => gi.fill(0.0),
            }
        }
    }

    fn params(&self) -> &[f32] {
        &self.params
    }
    fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }
}
