//! A network over a set of rows whose size does not depend on how many rows there are (Deep
//! Sets; Zaheer et al. 2017): one shared encoder φ embeds every present row, the embeddings are
//! pooled by mean and by max over the present rows, and a head ρ maps the global features, the
//! extra inputs and the pooled context to the output. Permuting the rows leaves the output
//! unchanged; the same parameters read any number of rows.
//!
//! An input row of the batch is `[globals (G) | K rows of F features | extra (X)]`; K follows
//! from the input's length. A row whose first feature is 0 is padding and takes no part in the
//! pools (so batches mixing different numbers of users share one layout). The critic of R-SAC
//! passes its action as the extra inputs.

use rand::Rng;

use super::mlp::{Layers, Mlp, MlpCache};
use super::Precision;

/// A Deep-Sets network: encoder φ then head ρ, parameters in one flat buffer (φ's, then ρ's).
#[derive(Debug, Clone, PartialEq)]
pub struct SetNet {
    /// G, global features before the rows.
    pub global_dim: usize,
    /// F, features of one row (the first is the presence flag).
    pub row_dim: usize,
    /// X, extra inputs after the rows.
    pub extra_dim: usize,
    /// φ's sizes [F, hidden…, E].
    pub encoder_sizes: Vec<usize>,
    /// ρ's sizes [G + X + 2E, hidden…, output].
    pub head_sizes: Vec<usize>,
    encoder_offsets: Vec<usize>,
    head_offsets: Vec<usize>,
    pub params: Vec<f32>,
    pub precision: Precision,
}

/// Buffers of one forward pass, kept for the backward pass.
#[derive(Debug, Clone, Default)]
pub struct SetNetCache {
    batch: usize,
    rows: usize,
    /// Every row of every batch entry (batch·K × F).
    row_in: Vec<f32>,
    present: Vec<bool>,
    /// Present rows per batch entry (at least 1 in the divisor).
    count: Vec<f32>,
    encoder: MlpCache,
    /// Row index (within its entry) of each max-pooled component (batch × E).
    argmax: Vec<usize>,
    head_in: Vec<f32>,
    pub(crate) head: MlpCache,
    d_head_in: Vec<f32>,
    d_embed: Vec<f32>,
    d_row_in: Vec<f32>,
}

impl SetNet {
    /// A new network with PyTorch-style initialisation: φ = [F, hidden…, embed],
    /// ρ = [G + X + 2·embed, hidden…, output].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        global_dim: usize,
        row_dim: usize,
        extra_dim: usize,
        hidden: &[usize],
        embed: usize,
        output: usize,
        rng: &mut impl Rng,
    ) -> Self {
        let encoder_sizes = [vec![row_dim], hidden.to_vec(), vec![embed]].concat();
        let head_sizes = [
            vec![global_dim + extra_dim + 2 * embed],
            hidden.to_vec(),
            vec![output],
        ]
        .concat();
        let encoder = Mlp::new(&encoder_sizes, rng);
        let head = Mlp::new(&head_sizes, rng);
        let params = [encoder.params, head.params].concat();
        Self::from_params(global_dim, row_dim, extra_dim, encoder_sizes, head_sizes, params)
            .expect("sizes match by construction")
    }

    /// A network of these sizes with `params` (None when the length does not match).
    pub fn from_params(
        global_dim: usize,
        row_dim: usize,
        extra_dim: usize,
        encoder_sizes: Vec<usize>,
        head_sizes: Vec<usize>,
        params: Vec<f32>,
    ) -> Option<Self> {
        let (encoder_offsets, n_enc) = Mlp::offsets_from(&encoder_sizes, 0);
        let (head_offsets, n) = Mlp::offsets_from(&head_sizes, n_enc);
        let embed = *encoder_sizes.last()?;
        let ok = n == params.len()
            && encoder_sizes[0] == row_dim
            && head_sizes[0] == global_dim + extra_dim + 2 * embed;
        ok.then_some(SetNet {
            global_dim,
            row_dim,
            extra_dim,
            encoder_sizes,
            head_sizes,
            encoder_offsets,
            head_offsets,
            params,
            precision: Precision::F32,
        })
    }

    /// The same network computing its products at `precision`.
    pub fn with_precision(self, precision: Precision) -> Self {
        SetNet { precision, ..self }
    }

    pub fn embed_dim(&self) -> usize {
        *self.encoder_sizes.last().unwrap()
    }
    pub fn output_dim(&self) -> usize {
        *self.head_sizes.last().unwrap()
    }
    /// Parameters of φ (the rest are ρ's).
    pub fn encoder_params(&self) -> usize {
        self.head_offsets[0]
    }

    /// The rows an input of `len` values per entry holds (None when it fits no whole number).
    pub fn rows_of(&self, len: usize) -> Option<usize> {
        let fixed = self.global_dim + self.extra_dim;
        (len >= fixed && (len - fixed).is_multiple_of(self.row_dim))
            .then(|| (len - fixed) / self.row_dim)
    }

    /// Multiplies the last layer's weights and biases of outputs `outputs` by `factor` (0: the
    /// untrained outputs are the biases' — R-SAC's zero residual).
    pub fn scale_outputs(&mut self, outputs: std::ops::Range<usize>, factor: f32) {
        let l = self.head_sizes.len() - 2;
        let (i, o) = (self.head_sizes[l], self.head_sizes[l + 1]);
        let w = self.head_offsets[l];
        for r in 0..i {
            for c in outputs.clone() {
                self.params[w + r * o + c] *= factor;
            }
        }
        for c in outputs {
            self.params[w + i * o + c] *= factor;
        }
    }

    /// Sets the last layer's biases of outputs `outputs` to `value`.
    pub fn set_output_bias(&mut self, outputs: std::ops::Range<usize>, value: f32) {
        let l = self.head_sizes.len() - 2;
        let (i, o) = (self.head_sizes[l], self.head_sizes[l + 1]);
        let b = self.head_offsets[l] + i * o;
        for c in outputs {
            self.params[b + c] = value;
        }
    }

    /// The encoder and the head as MLPs of their own (for files in PyTorch's layout).
    pub fn parts(&self) -> (Mlp, Mlp) {
        let n = self.encoder_params();
        let part = |sizes: &[usize], p: &[f32]| {
            Mlp::from_params(sizes, p.to_vec()).expect("sizes match by construction")
        };
        (
            part(&self.encoder_sizes, &self.params[..n]),
            part(&self.head_sizes, &self.params[n..]),
        )
    }

    /// A network shaped like `self` with the parameters of `encoder` and `head` (None when
    /// their sizes differ from `self`'s).
    pub fn with_parts(&self, encoder: &Mlp, head: &Mlp) -> Option<Self> {
        if encoder.sizes != self.encoder_sizes || head.sizes != self.head_sizes {
            return None;
        }
        let params = [encoder.params.clone(), head.params.clone()].concat();
        Some(SetNet {
            params,
            ..self.clone()
        })
    }

    fn encoder(&self) -> Layers<'_> {
        Layers {
            sizes: &self.encoder_sizes,
            offsets: &self.encoder_offsets,
            params: &self.params,
            precision: self.precision,
        }
    }

    fn head(&self) -> Layers<'_> {
        Layers {
            sizes: &self.head_sizes,
            offsets: &self.head_offsets,
            params: &self.params,
            precision: self.precision,
        }
    }

    /// Forward pass on `batch` entries of `input`; the output is `cache.head.output()`.
    pub fn forward(&self, input: &[f32], batch: usize, c: &mut SetNetCache) {
        let (g, f, x, e) = (self.global_dim, self.row_dim, self.extra_dim, self.embed_dim());
        let width = input.len() / batch.max(1);
        assert_eq!(input.len(), batch * width, "set input shape");
        let k = self.rows_of(width).expect("set input row width");
        c.batch = batch;
        c.rows = k;
        c.row_in.resize(batch * k * f, 0.0);
        c.present.resize(batch * k, false);
        c.count.resize(batch, 0.0);
        for b in 0..batch {
            let entry = &input[b * width..(b + 1) * width];
            c.row_in[b * k * f..(b + 1) * k * f].copy_from_slice(&entry[g..g + k * f]);
            let mut n = 0;
            for r in 0..k {
                let p = entry[g + r * f] != 0.0;
                c.present[b * k + r] = p;
                n += p as usize;
            }
            c.count[b] = n.max(1) as f32;
        }
        self.encoder().forward(&c.row_in, batch * k, &mut c.encoder);
        let emb = c.encoder.output();
        let h = g + x + 2 * e;
        c.head_in.resize(batch * h, 0.0);
        c.argmax.resize(batch * e, 0);
        for b in 0..batch {
            let entry = &input[b * width..(b + 1) * width];
            let out = &mut c.head_in[b * h..(b + 1) * h];
            out[..g].copy_from_slice(&entry[..g]);
            out[g..g + x].copy_from_slice(&entry[g + k * f..]);
            let (mean, max) = out[g + x..].split_at_mut(e);
            mean.iter_mut().for_each(|m| *m = 0.0);
            max.iter_mut().for_each(|m| *m = 0.0);
            let mut first = true;
            for r in (0..k).filter(|&r| c.present[b * k + r]) {
                let row = &emb[(b * k + r) * e..(b * k + r + 1) * e];
                for j in 0..e {
                    mean[j] += row[j];
                    if first || row[j] > max[j] {
                        max[j] = row[j];
                        c.argmax[b * e + j] = r;
                    }
                }
                first = false;
            }
            if first {
                // No present row: an empty set pools to zeros and sends no gradient.
                c.argmax[b * e..(b + 1) * e].iter_mut().for_each(|a| *a = usize::MAX);
            }
            mean.iter_mut().for_each(|m| *m /= c.count[b]);
        }
        self.head().forward(&c.head_in, batch, &mut c.head);
    }

    /// Backward pass of the last forward (see [`super::net::Net::backward`]).
    pub fn backward(
        &self,
        c: &mut SetNetCache,
        grad_output: &[f32],
        mut grad_params: Option<&mut [f32]>,
        grad_input: Option<&mut [f32]>,
    ) {
        let (g, f, x, e) = (self.global_dim, self.row_dim, self.extra_dim, self.embed_dim());
        let (batch, k) = (c.batch, c.rows);
        let h = g + x + 2 * e;
        c.d_head_in.resize(batch * h, 0.0);
        self.head().backward(
            &mut c.head,
            grad_output,
            grad_params.as_deref_mut(),
            Some(&mut c.d_head_in),
        );
        c.d_embed.clear();
        c.d_embed.resize(batch * k * e, 0.0);
        for b in 0..batch {
            let d = &c.d_head_in[b * h + g + x..(b + 1) * h];
            let (d_mean, d_max) = d.split_at(e);
            for r in (0..k).filter(|&r| c.present[b * k + r]) {
                let row = &mut c.d_embed[(b * k + r) * e..(b * k + r + 1) * e];
                for j in 0..e {
                    row[j] += d_mean[j] / c.count[b];
                }
            }
            for j in 0..e {
                let r = c.argmax[b * e + j];
                if r != usize::MAX {
                    c.d_embed[(b * k + r) * e + j] += d_max[j];
                }
            }
        }
        let want_input = grad_input.is_some();
        if want_input {
            c.d_row_in.resize(batch * k * f, 0.0);
        }
        let d_embed = std::mem::take(&mut c.d_embed);
        self.encoder().backward(
            &mut c.encoder,
            &d_embed,
            grad_params,
            want_input.then_some(&mut c.d_row_in[..]),
        );
        c.d_embed = d_embed;
        if let Some(gi) = grad_input {
            let width = g + k * f + x;
            for b in 0..batch {
                let out = &mut gi[b * width..(b + 1) * width];
                let dh = &c.d_head_in[b * h..(b + 1) * h];
                out[..g].copy_from_slice(&dh[..g]);
                out[g + k * f..].copy_from_slice(&dh[g..g + x]);
                out[g..g + k * f].copy_from_slice(&c.d_row_in[b * k * f..(b + 1) * k * f]);
            }
        }
    }
}
