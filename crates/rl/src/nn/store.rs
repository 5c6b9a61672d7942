//! Network parameters to and from safetensors files: each MLP layer is stored as
//! `<prefix>.<l>.weight` (out×in, PyTorch's layout) and `<prefix>.<l>.bias`, every tensor f32.
//! The safetensors crate writes the file (tensors sorted, no metadata), so the bytes are the
//! same as any other writer of the format gives for these tensors.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::Path;

use safetensors::tensor::{Dtype, SafeTensors, View};

use super::{Mlp, SetNet};
use crate::error::{Error, Result};

/// An f32 tensor of a policy file: its shape and its values in row-major order.
#[derive(Debug, Clone, PartialEq)]
pub struct F32Tensor {
    /// Its shape.
    pub shape: Vec<usize>,
    /// Its values, row-major.
    pub data: Vec<f32>,
}

impl F32Tensor {
    /// A vector of `data.len()` values.
    pub fn vector(data: &[f32]) -> Self {
        F32Tensor {
            shape: vec![data.len()],
            data: data.to_vec(),
        }
    }
}

impl View for &F32Tensor {
    fn dtype(&self) -> Dtype {
        Dtype::F32
    }
    fn shape(&self) -> &[usize] {
        &self.shape
    }
    fn data(&self) -> Cow<'_, [u8]> {
        Cow::Owned(self.data.iter().flat_map(|x| x.to_le_bytes()).collect())
    }
    fn data_len(&self) -> usize {
        self.data.len() * 4
    }
}

/// Named tensors of a policy file.
pub type Tensors = BTreeMap<String, F32Tensor>;

/// Adds `mlp`'s layers to `tensors` under `prefix`.
pub fn mlp_tensors(prefix: &str, mlp: &Mlp, tensors: &mut Tensors) {
    for l in 0..mlp.n_layers() {
        let (i, o) = (mlp.sizes[l], mlp.sizes[l + 1]);
        let (w, b) = mlp.layer_ranges(l);
        // Our weight is in×out row-major; PyTorch stores out×in.
        let w = &mlp.params[w];
        let wt = (0..o)
            .flat_map(|r| (0..i).map(move |c| w[c * o + r]))
            .collect();
        let weight = F32Tensor {
            shape: vec![o, i],
            data: wt,
        };
        tensors.insert(format!("{prefix}.{l}.weight"), weight);
        tensors.insert(
            format!("{prefix}.{l}.bias"),
            F32Tensor::vector(&mlp.params[b]),
        );
    }
}

/// Adds a set network's parts to `tensors` under `prefix.encoder`, `prefix.head` and
/// `prefix.row_head`.
pub fn set_net_tensors(prefix: &str, net: &SetNet, tensors: &mut Tensors) {
    for (part, mlp) in net.parts() {
        mlp_tensors(&format!("{prefix}.{part}"), &mlp, tensors);
    }
}

/// Rebuilds a set network shaped like `like` from `tensors` under `prefix`.
pub fn set_net_from_tensors(
    prefix: &str,
    like: &SetNet,
    tensors: &Tensors,
    path: &Path,
) -> Result<SetNet> {
    let parts = like
        .parts()
        .iter()
        .map(|(part, mlp)| mlp_from_tensors(&format!("{prefix}.{part}"), &mlp.sizes, tensors, path))
        .collect::<Result<Vec<_>>>()?;
    like.with_parts(&parts)
        .ok_or_else(|| Error::tensor(path, "set network shape mismatch"))
}

/// Rebuilds an MLP of the given sizes from `tensors` under `prefix`.
pub fn mlp_from_tensors(
    prefix: &str,
    sizes: &[usize],
    tensors: &Tensors,
    path: &Path,
) -> Result<Mlp> {
    let mut params = Vec::new();
    for l in 0..sizes.len() - 1 {
        let get = |name: String| {
            tensors
                .get(&name)
                .ok_or_else(|| Error::tensor(path, format!("missing tensor `{name}`")))
        };
        let (i, o) = (sizes[l], sizes[l + 1]);
        let w = get(format!("{prefix}.{l}.weight"))?;
        let b = get(format!("{prefix}.{l}.bias"))?;
        if w.shape != [o, i] || b.shape != [o] {
            return Err(Error::tensor(
                path,
                format!(
                    "tensor `{prefix}.{l}` has shape {:?}, expected [{o}, {i}]",
                    w.shape
                ),
            ));
        }
        params.extend((0..i).flat_map(|c| (0..o).map(move |r| w.data[r * i + c])));
        params.extend_from_slice(&b.data);
    }
    Mlp::from_params(sizes, params).ok_or_else(|| Error::tensor(path, "parameter count mismatch"))
}

/// Saves `tensors` to `path` atomically (temporary file, fsync, rename).
pub fn save(path: &Path, tensors: &Tensors) -> Result<()> {
    uav_isac_sim::io::write_atomic_path(path, |tmp| {
        safetensors::tensor::serialize_to_file(tensors, None, tmp)
            .map_err(|e| Error::tensor(path, e))
    })
}

/// Loads every tensor of a safetensors file; any dtype but f32 is an error naming the tensor.
pub fn load(path: &Path) -> Result<Tensors> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let st = SafeTensors::deserialize(&bytes).map_err(|e| Error::tensor(path, e))?;
    let mut out = Tensors::new();
    for (name, view) in st.tensors() {
        if view.dtype() != Dtype::F32 {
            let msg = format!("tensor `{name}` is {}, expected F32", view.dtype());
            return Err(Error::tensor(path, msg));
        }
        let data = view
            .data()
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        out.insert(
            name,
            F32Tensor {
                shape: view.shape().to_vec(),
                data,
            },
        );
    }
    Ok(out)
}
