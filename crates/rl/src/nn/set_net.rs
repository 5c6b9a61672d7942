//! A network over a set of rows whose size does not depend on how many rows there are (Deep
//! Sets; Zaheer et al. 2017): one shared encoder φ embeds every present row, the embeddings are
//! pooled by mean and by max over the present rows, a head ρ maps the global features, the
//! extra inputs and the pooled context to the global outputs and a context vector, and a row
//! head ψ maps each row's embedding with that context to the row's own outputs. Permuting the
//! rows permutes the row outputs and leaves the global outputs unchanged; the same parameters
//! read any number of rows.
//!
//! An input of the batch is `[globals (G) | K rows of F | extra (X) | K row extras of Xr]`; K
//! follows from the input's length. Row extras (a critic's per-user actions) enter the encoder
//! with their row. A row whose first feature is 0 is padding: it takes no part in the pools
//! and its outputs are 0 (so batches mixing different numbers of users share one layout).
//!
//! The output of an entry is `groups` groups, each `[Og global outputs | K × Or row outputs]`
//! (SAC's actor: the group of means, then the group of log σ).

use rand::Rng;

use super::mlp::{Layers, Mlp, MlpCache};
use super::Precision;

/// The shape of a [`SetNet`]'s inputs and outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SetShape {
    /// G, global features before the rows.
    pub global_dim: usize,
    /// F, features of one row (the first is the presence flag).
    pub row_dim: usize,
    /// X, extra inputs after the rows.
    pub extra_dim: usize,
    /// Xr, extra inputs per row after the extra inputs.
    pub row_extra_dim: usize,
    /// Output groups.
    pub groups: usize,
    /// Og, global outputs per group.
    pub global_out: usize,
    /// Or, outputs per row and group (0: no row head).
    pub row_out: usize,
}

/// A Deep-Sets network: encoder φ, head ρ, row head ψ, parameters in one flat buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct SetNet {
    /// Its inputs' and outputs' widths.
    pub shape: SetShape,
    /// φ's sizes [F + Xr, hidden…, E].
    pub encoder_sizes: Vec<usize>,
    /// ρ's sizes [G + X + 2E, hidden…, groups·Og + C].
    pub head_sizes: Vec<usize>,
    /// ψ's sizes [E + C, hidden…, groups·Or] (empty without row outputs).
    pub row_head_sizes: Vec<usize>,
    offsets: [Vec<usize>; 3],
    /// Every part's weights and biases.
    pub params: Vec<f32>,
    /// Precision of the matrix products.
    pub precision: Precision,
}

/// Buffers of one forward pass, kept for the backward pass.
#[derive(Debug, Clone, Default)]
pub struct SetNetCache {
    batch: usize,
    rows: usize,
    row_in: Vec<f32>,
    present: Vec<bool>,
    count: Vec<f32>,
    encoder: MlpCache,
    /// Row index (within its entry) of each max-pooled component (batch × E).
    argmax: Vec<usize>,
    head_in: Vec<f32>,
    head: MlpCache,
    row_head_in: Vec<f32>,
    row_head: MlpCache,
    pub(crate) out: Vec<f32>,
    d_head_out: Vec<f32>,
    d_head_in: Vec<f32>,
    d_row_out: Vec<f32>,
    d_row_head_in: Vec<f32>,
    d_embed: Vec<f32>,
    d_row_in: Vec<f32>,
}

/// The three parts' layers.
#[derive(Clone, Copy)]
enum Part {
    Encoder = 0,
    Head = 1,
    RowHead = 2,
}

impl SetNet {
    /// A new network with PyTorch-style initialisation; every part has the hidden widths
    /// `hidden`, the embedding and the context are `embed` wide.
    pub fn new(shape: SetShape, hidden: &[usize], embed: usize, rng: &mut impl Rng) -> Self {
        let s = shape;
        let context = if s.row_out > 0 { embed } else { 0 };
        let sizes = |i: usize, o: usize| [vec![i], hidden.to_vec(), vec![o]].concat();
        let encoder_sizes = sizes(s.row_dim + s.row_extra_dim, embed);
        let head_sizes = sizes(
            s.global_dim + s.extra_dim + 2 * embed,
            s.groups * s.global_out + context,
        );
        let row_head_sizes = if s.row_out > 0 {
            sizes(embed + context, s.groups * s.row_out)
        } else {
            Vec::new()
        };
        let mut params = Mlp::new(&encoder_sizes, rng).params;
        params.extend(Mlp::new(&head_sizes, rng).params);
        if !row_head_sizes.is_empty() {
            params.extend(Mlp::new(&row_head_sizes, rng).params);
        }
        Self::from_params(shape, encoder_sizes, head_sizes, row_head_sizes, params)
            .expect("sizes match by construction")
    }

    /// A network of these sizes with `params` (None when they do not fit together).
    pub fn from_params(
        shape: SetShape,
        encoder_sizes: Vec<usize>,
        head_sizes: Vec<usize>,
        row_head_sizes: Vec<usize>,
        params: Vec<f32>,
    ) -> Option<Self> {
        let (enc, n1) = Mlp::offsets_from(&encoder_sizes, 0);
        let (head, n2) = Mlp::offsets_from(&head_sizes, n1);
        let (row, n3) = if row_head_sizes.is_empty() {
            (Vec::new(), n2)
        } else {
            Mlp::offsets_from(&row_head_sizes, n2)
        };
        let e = *encoder_sizes.last()?;
        let s = shape;
        let c = head_sizes.last()?.checked_sub(s.groups * s.global_out)?;
        let ok = n3 == params.len()
            && encoder_sizes[0] == s.row_dim + s.row_extra_dim
            && head_sizes[0] == s.global_dim + s.extra_dim + 2 * e
            && (s.row_out == 0) == row_head_sizes.is_empty()
            && (s.row_out == 0
                || (row_head_sizes[0] == e + c && *row_head_sizes.last()? == s.groups * s.row_out));
        ok.then_some(SetNet {
            shape,
            encoder_sizes,
            head_sizes,
            row_head_sizes,
            offsets: [enc, head, row],
            params,
            precision: Precision::F32,
        })
    }

    /// The same network computing its products at `precision`.
    pub fn with_precision(self, precision: Precision) -> Self {
        SetNet { precision, ..self }
    }

    /// E, the width of a row's embedding.
    pub fn embed_dim(&self) -> usize {
        *self.encoder_sizes.last().unwrap()
    }
    fn context_dim(&self) -> usize {
        self.head_sizes.last().unwrap() - self.shape.groups * self.shape.global_out
    }
    /// Output length of an entry with `rows` rows.
    pub fn output_dim(&self, rows: usize) -> usize {
        self.shape.groups * (self.shape.global_out + rows * self.shape.row_out)
    }

    /// The rows an input of `len` values per entry holds (None when it fits no whole number).
    pub fn rows_of(&self, len: usize) -> Option<usize> {
        let s = &self.shape;
        let fixed = s.global_dim + s.extra_dim;
        let per_row = s.row_dim + s.row_extra_dim;
        (len >= fixed && (len - fixed).is_multiple_of(per_row)).then(|| (len - fixed) / per_row)
    }

    fn layers(&self, part: Part) -> Layers<'_> {
        let sizes = match part {
            Part::Encoder => &self.encoder_sizes,
            Part::Head => &self.head_sizes,
            Part::RowHead => &self.row_head_sizes,
        };
        Layers {
            sizes,
            offsets: &self.offsets[part as usize],
            params: &self.params,
            precision: self.precision,
        }
    }

    /// The parts as MLPs of their own (for files in PyTorch's layout): encoder, head, and the
    /// row head when there is one.
    pub fn parts(&self) -> Vec<(&'static str, Mlp)> {
        let mut out = Vec::new();
        for (name, part, sizes) in [
            ("encoder", Part::Encoder, &self.encoder_sizes),
            ("head", Part::Head, &self.head_sizes),
            ("row_head", Part::RowHead, &self.row_head_sizes),
        ] {
            if sizes.is_empty() {
                continue;
            }
            let start = self.offsets[part as usize][0];
            let (_, end) = Mlp::offsets_from(sizes, start);
            let mlp = Mlp::from_params(sizes, self.params[start..end].to_vec())
                .expect("sizes match by construction");
            out.push((name, mlp));
        }
        out
    }

    /// A network shaped like `self` with the parameters of `parts` (as [`SetNet::parts`]
    /// gives them); None when a part's sizes differ.
    pub fn with_parts(&self, parts: &[Mlp]) -> Option<Self> {
        let mine = self.parts();
        if mine.len() != parts.len() || mine.iter().zip(parts).any(|((_, a), b)| a.sizes != b.sizes)
        {
            return None;
        }
        let params = parts
            .iter()
            .flat_map(|p| p.params.iter().copied())
            .collect();
        Some(SetNet {
            params,
            ..self.clone()
        })
    }

    /// Parameters of the encoder (the first in the buffer).
    pub fn encoder_params(&self) -> usize {
        self.offsets[Part::Head as usize][0]
    }

    /// Multiplies the last layer's weights and biases of output `j` of every group (`row`:
    /// the row head's outputs, else the head's global outputs) by `factor`, and sets their
    /// bias to `bias` when given. (0 with bias 0: R-SAC's zero residual.)
    pub fn init_outputs(&mut self, row: bool, group: usize, factor: f32, bias: Option<f32>) {
        let (part, sizes, width) = if row {
            (Part::RowHead, &self.row_head_sizes, self.shape.row_out)
        } else {
            (Part::Head, &self.head_sizes, self.shape.global_out)
        };
        if sizes.is_empty() {
            return;
        }
        let l = sizes.len() - 2;
        let (i, o) = (sizes[l], sizes[l + 1]);
        let w = self.offsets[part as usize][l];
        for c in group * width..(group + 1) * width {
            for r in 0..i {
                self.params[w + r * o + c] *= factor;
            }
            self.params[w + i * o + c] = match bias {
                Some(b) => b,
                None => self.params[w + i * o + c] * factor,
            };
        }
    }

    /// Forward pass on `batch` entries of `input`; the output is `cache.out`.
    pub fn forward(&self, input: &[f32], batch: usize, c: &mut SetNetCache) {
        let s = self.shape;
        let (g, f, x, xr) = (s.global_dim, s.row_dim, s.extra_dim, s.row_extra_dim);
        let (e, cd) = (self.embed_dim(), self.context_dim());
        let width = input.len() / batch.max(1);
        assert_eq!(input.len(), batch * width, "set input shape");
        let k = self.rows_of(width).expect("set input row width");
        let fr = f + xr;
        c.batch = batch;
        c.rows = k;
        c.row_in.resize(batch * k * fr, 0.0);
        c.present.resize(batch * k, false);
        c.count.resize(batch, 0.0);
        for b in 0..batch {
            let entry = &input[b * width..(b + 1) * width];
            let mut n = 0;
            for r in 0..k {
                let row = &mut c.row_in[(b * k + r) * fr..(b * k + r + 1) * fr];
                row[..f].copy_from_slice(&entry[g + r * f..g + (r + 1) * f]);
                let at = g + k * f + x + r * xr;
                row[f..].copy_from_slice(&entry[at..at + xr]);
                let p = entry[g + r * f] != 0.0;
                c.present[b * k + r] = p;
                n += p as usize;
            }
            c.count[b] = n.max(1) as f32;
        }
        self.layers(Part::Encoder)
            .forward(&c.row_in, batch * k, &mut c.encoder);
        let emb = c.encoder.output();
        let h = g + x + 2 * e;
        c.head_in.resize(batch * h, 0.0);
        c.argmax.resize(batch * e, 0);
        for b in 0..batch {
            let entry = &input[b * width..(b + 1) * width];
            let out = &mut c.head_in[b * h..(b + 1) * h];
            out[..g].copy_from_slice(&entry[..g]);
            out[g..g + x].copy_from_slice(&entry[g + k * f..g + k * f + x]);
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
                c.argmax[b * e..(b + 1) * e]
                    .iter_mut()
                    .for_each(|a| *a = usize::MAX);
            }
            mean.iter_mut().for_each(|m| *m /= c.count[b]);
        }
        self.layers(Part::Head)
            .forward(&c.head_in, batch, &mut c.head);
        let head_w = s.groups * s.global_out + cd;
        if s.row_out > 0 {
            let hr = e + cd;
            c.row_head_in.resize(batch * k * hr, 0.0);
            let head_out = c.head.output();
            for b in 0..batch {
                let ctx = &head_out[b * head_w + s.groups * s.global_out..(b + 1) * head_w];
                for r in 0..k {
                    let row = &mut c.row_head_in[(b * k + r) * hr..(b * k + r + 1) * hr];
                    row[..e].copy_from_slice(&emb[(b * k + r) * e..(b * k + r + 1) * e]);
                    row[e..].copy_from_slice(ctx);
                }
            }
            self.layers(Part::RowHead)
                .forward(&c.row_head_in, batch * k, &mut c.row_head);
        }
        let ow = self.output_dim(k);
        c.out.resize(batch * ow, 0.0);
        let (og, or) = (s.global_out, s.row_out);
        let head_out = c.head.output();
        for b in 0..batch {
            for q in 0..s.groups {
                let base = b * ow + q * (og + k * or);
                c.out[base..base + og]
                    .copy_from_slice(&head_out[b * head_w + q * og..b * head_w + (q + 1) * og]);
                for r in (0..k).filter(|_| or > 0) {
                    let dst = base + og + r * or;
                    if c.present[b * k + r] {
                        let src = (b * k + r) * s.groups * or + q * or;
                        c.out[dst..dst + or].copy_from_slice(&c.row_head.output()[src..src + or]);
                    } else {
                        c.out[dst..dst + or].iter_mut().for_each(|o| *o = 0.0);
                    }
                }
            }
        }
    }

    /// Backward pass of the last forward (see [`super::net::Net::backward`]).
    // Batch, row and feature indices address several flat buffers at once.
    #[allow(clippy::needless_range_loop)]
    pub fn backward(
        &self,
        c: &mut SetNetCache,
        grad_output: &[f32],
        mut grad_params: Option<&mut [f32]>,
        grad_input: Option<&mut [f32]>,
    ) {
        let s = self.shape;
        let (g, f, x, xr) = (s.global_dim, s.row_dim, s.extra_dim, s.row_extra_dim);
        let (e, cd) = (self.embed_dim(), self.context_dim());
        let (batch, k) = (c.batch, c.rows);
        let (og, or) = (s.global_out, s.row_out);
        let ow = self.output_dim(k);
        assert_eq!(grad_output.len(), batch * ow, "set grad_output shape");
        let head_w = s.groups * og + cd;
        c.d_head_out.clear();
        c.d_head_out.resize(batch * head_w, 0.0);
        c.d_embed.clear();
        c.d_embed.resize(batch * k * e, 0.0);
        for b in 0..batch {
            for q in 0..s.groups {
                let base = b * ow + q * (og + k * or);
                c.d_head_out[b * head_w + q * og..b * head_w + (q + 1) * og]
                    .copy_from_slice(&grad_output[base..base + og]);
            }
        }
        if or > 0 {
            self.backward_row_head(c, grad_output, grad_params.as_deref_mut());
        }
        let h = g + x + 2 * e;
        c.d_head_in.resize(batch * h, 0.0);
        self.layers(Part::Head).backward(
            &mut c.head,
            &c.d_head_out,
            grad_params.as_deref_mut(),
            Some(&mut c.d_head_in),
        );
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
        let fr = f + xr;
        if want_input {
            c.d_row_in.resize(batch * k * fr, 0.0);
        }
        let d_embed = std::mem::take(&mut c.d_embed);
        self.layers(Part::Encoder).backward(
            &mut c.encoder,
            &d_embed,
            grad_params,
            want_input.then_some(&mut c.d_row_in[..]),
        );
        c.d_embed = d_embed;
        if let Some(gi) = grad_input {
            let width = g + k * fr + x;
            for b in 0..batch {
                let out = &mut gi[b * width..(b + 1) * width];
                let dh = &c.d_head_in[b * h..(b + 1) * h];
                out[..g].copy_from_slice(&dh[..g]);
                out[g + k * f..g + k * f + x].copy_from_slice(&dh[g..g + x]);
                for r in 0..k {
                    let d = &c.d_row_in[(b * k + r) * fr..(b * k + r + 1) * fr];
                    out[g + r * f..g + (r + 1) * f].copy_from_slice(&d[..f]);
                    let at = g + k * f + x + r * xr;
                    out[at..at + xr].copy_from_slice(&d[f..]);
                }
            }
        }
    }

    /// The per-row head's part of [`SetNet::backward`]: its output gradients (present rows
    /// only) back through it, into the embeddings' and the pooled context's gradients.
    #[allow(clippy::needless_range_loop)]
    fn backward_row_head(
        &self,
        c: &mut SetNetCache,
        grad_output: &[f32],
        grad_params: Option<&mut [f32]>,
    ) {
        let s = self.shape;
        let (e, cd) = (self.embed_dim(), self.context_dim());
        let (batch, k) = (c.batch, c.rows);
        let (og, or) = (s.global_out, s.row_out);
        let ow = self.output_dim(k);
        let head_w = s.groups * og + cd;
        let ro = s.groups * or;
        c.d_row_out.clear();
        c.d_row_out.resize(batch * k * ro, 0.0);
        for b in 0..batch {
            for q in 0..s.groups {
                let base = b * ow + q * (og + k * or);
                for r in (0..k).filter(|&r| c.present[b * k + r]) {
                    let dst = (b * k + r) * ro + q * or;
                    let src = base + og + r * or;
                    c.d_row_out[dst..dst + or].copy_from_slice(&grad_output[src..src + or]);
                }
            }
        }
        let hr = e + cd;
        c.d_row_head_in.resize(batch * k * hr, 0.0);
        self.layers(Part::RowHead).backward(
            &mut c.row_head,
            &c.d_row_out,
            grad_params,
            Some(&mut c.d_row_head_in),
        );
        for b in 0..batch {
            for r in 0..k {
                let d = &c.d_row_head_in[(b * k + r) * hr..(b * k + r + 1) * hr];
                for j in 0..e {
                    c.d_embed[(b * k + r) * e + j] += d[j];
                }
                let ctx = &mut c.d_head_out[b * head_w + s.groups * og..(b + 1) * head_w];
                for (dc, v) in ctx.iter_mut().zip(&d[e..]) {
                    *dc += v;
                }
            }
        }
    }
}
