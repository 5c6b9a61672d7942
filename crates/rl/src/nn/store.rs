//! Network parameters to and from safetensors files through candle tensors; each MLP layer is
//! stored as `<prefix>.<l>.weight` (out×in, PyTorch's layout) and `<prefix>.<l>.bias`.

use std::collections::HashMap;
use std::path::Path;

use candle_core::{Device, Tensor};

use super::Mlp;
use uav_isac_sim::error::{Error, Result};

/// Adds `mlp`'s layers to `tensors` under `prefix`.
pub fn mlp_tensors(
    prefix: &str,
    mlp: &Mlp,
    tensors: &mut HashMap<String, Tensor>,
) -> candle_core::Result<()> {
    for l in 0..mlp.n_layers() {
        let (i, o) = (mlp.sizes[l], mlp.sizes[l + 1]);
        let (w, b) = mlp.layer_ranges(l);
        // Our weight is in×out row-major; PyTorch stores out×in.
        let wt = Tensor::from_slice(&mlp.params[w], (i, o), &Device::Cpu)?
            .t()?
            .contiguous()?;
        tensors.insert(format!("{prefix}.{l}.weight"), wt);
        tensors.insert(
            format!("{prefix}.{l}.bias"),
            Tensor::from_slice(&mlp.params[b], o, &Device::Cpu)?,
        );
    }
    Ok(())
}

/// Rebuilds an MLP of the given sizes from `tensors` under `prefix`.
pub fn mlp_from_tensors(
    prefix: &str,
    sizes: &[usize],
    tensors: &HashMap<String, Tensor>,
    path: &Path,
) -> Result<Mlp> {
    let mut params = Vec::new();
    for l in 0..sizes.len() - 1 {
        let get = |name: String| {
            tensors
                .get(&name)
                .ok_or_else(|| Error::tensor(path, format!("missing tensor `{name}`")))
        };
        let w = get(format!("{prefix}.{l}.weight"))?;
        let b = get(format!("{prefix}.{l}.bias"))?;
        let shape_ok = w.dims() == [sizes[l + 1], sizes[l]] && b.dims() == [sizes[l + 1]];
        if !shape_ok {
            return Err(Error::tensor(
                path,
                format!(
                    "tensor `{prefix}.{l}` has shape {:?}, expected [{}, {}]",
                    w.dims(),
                    sizes[l + 1],
                    sizes[l]
                ),
            ));
        }
        let wt: Vec<f32> = w
            .t()
            .and_then(|t| t.contiguous())
            .and_then(|t| t.flatten_all())
            .and_then(|t| t.to_vec1())
            .map_err(|e| Error::tensor(path, e))?;
        params.extend(wt);
        params.extend(b.to_vec1::<f32>().map_err(|e| Error::tensor(path, e))?);
    }
    Mlp::from_params(sizes, params).ok_or_else(|| Error::tensor(path, "parameter count mismatch"))
}

/// Saves `tensors` to `path` atomically (temporary file, fsync, rename).
pub fn save(path: &Path, tensors: &HashMap<String, Tensor>) -> Result<()> {
    uav_isac_sim::io::write_atomic_path(path, |tmp| {
        candle_core::safetensors::save(tensors, tmp).map_err(|e| Error::tensor(path, e))
    })
}

/// Loads every tensor of a safetensors file.
pub fn load(path: &Path) -> Result<HashMap<String, Tensor>> {
    candle_core::safetensors::load(path, &Device::Cpu).map_err(|e| Error::tensor(path, e))
}
