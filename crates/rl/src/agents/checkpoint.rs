//! Training checkpoints: everything a run needs to continue exactly where it stopped —
//! networks, optimiser moments, temperature, replay buffer, RNG states, counters and the curve
//! so far — in one safetensors file, written by write-then-rename so a kill leaves either the
//! previous checkpoint or the new one, never half of one.
//!
//! A checkpoint is taken only where the run loop holds no environment state of its own (just
//! after an episode's reset: every environment is re-created from its episode seed), so the
//! environment needs no serialisation and a resumed run is bit-identical to an uninterrupted one.
//! The file carries the run's fingerprint (its resolved configuration); a checkpoint of another
//! run is refused, never silently continued.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use rand_chacha::ChaCha8Rng;
use safetensors::tensor::{Dtype, SafeTensors, View};

// Arrays are written as their in-memory bytes; safetensors is little-endian.
#[cfg(target_endian = "big")]
compile_error!("checkpoints assume a little-endian machine");

use crate::error::{Error, Result};
use crate::nn::{Adam, Mlp, RmsProp};

const FINGERPRINT_KEY: &str = "run_fingerprint";
const FORMAT_KEY: &str = "uav_isac_checkpoint";
const FORMAT_VERSION: &str = "1";

#[derive(Debug, Clone, PartialEq)]
enum Array {
    F32(Vec<f32>),
    F64(Vec<f64>),
    U64(Vec<u64>),
}

/// An array's bytes as safetensors writes them, borrowed (no copy of a large replay buffer).
struct Bytes<'a> {
    dtype: Dtype,
    shape: [usize; 1],
    data: &'a [u8],
}

impl View for Bytes<'_> {
    fn dtype(&self) -> Dtype {
        self.dtype
    }
    fn shape(&self) -> &[usize] {
        &self.shape
    }
    fn data(&self) -> Cow<'_, [u8]> {
        Cow::Borrowed(self.data)
    }
    fn data_len(&self) -> usize {
        self.data.len()
    }
}

impl Array {
    fn bytes(&self) -> Bytes<'_> {
        let (dtype, len, data): (Dtype, usize, &[u8]) = match self {
            Array::F32(x) => (Dtype::F32, x.len(), bytemuck::cast_slice(x)),
            Array::F64(x) => (Dtype::F64, x.len(), bytemuck::cast_slice(x)),
            Array::U64(x) => (Dtype::U64, x.len(), bytemuck::cast_slice(x)),
        };
        Bytes {
            dtype,
            shape: [len],
            data,
        }
    }
}

/// Named arrays of a checkpoint being written or read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Checkpoint {
    arrays: BTreeMap<String, Array>,
    /// The file it was read from (for error messages).
    source: PathBuf,
}

impl Checkpoint {
    /// An empty checkpoint.
    pub fn new() -> Self {
        Self::default()
    }

    /// Stores the f32 array `x` under `name`.
    pub fn put_f32(&mut self, name: &str, x: &[f32]) {
        self.arrays.insert(name.into(), Array::F32(x.to_vec()));
    }
    /// Stores the f64 array `x` under `name`.
    pub fn put_f64(&mut self, name: &str, x: &[f64]) {
        self.arrays.insert(name.into(), Array::F64(x.to_vec()));
    }
    /// Stores the u64 array `x` under `name`.
    pub fn put_u64s(&mut self, name: &str, x: &[u64]) {
        self.arrays.insert(name.into(), Array::U64(x.to_vec()));
    }
    /// Stores the number `x` under `name`.
    pub fn put_u64(&mut self, name: &str, x: u64) {
        self.put_u64s(name, &[x]);
    }

    /// An error about this checkpoint's contents, naming its file.
    pub fn error(&self, message: String) -> Error {
        Error::Checkpoint {
            path: self.source.clone(),
            message,
        }
    }

    /// Whether the checkpoint holds an array `name` (optional parts of a run's state).
    pub fn has(&self, name: &str) -> bool {
        self.arrays.contains_key(name)
    }

    fn get(&self, name: &str) -> Result<&Array> {
        self.arrays
            .get(name)
            .ok_or_else(|| self.error(format!("missing array `{name}`")))
    }

    fn check_len(&self, name: &str, got: usize, want: Option<usize>) -> Result<()> {
        match want {
            Some(w) if w != got => Err(self.error(format!(
                "array `{name}` has {got} values, this run needs {w}"
            ))),
            _ => Ok(()),
        }
    }

    /// The f32 array `name`, of length `len` when given.
    pub fn f32(&self, name: &str, len: Option<usize>) -> Result<&[f32]> {
        match self.get(name)? {
            Array::F32(x) => self.check_len(name, x.len(), len).map(|_| &x[..]),
            _ => Err(self.error(format!("array `{name}` is not f32"))),
        }
    }
    /// The f64 array `name` (of length `len` when given), else an error naming it.
    pub fn f64(&self, name: &str, len: Option<usize>) -> Result<&[f64]> {
        match self.get(name)? {
            Array::F64(x) => self.check_len(name, x.len(), len).map(|_| &x[..]),
            _ => Err(self.error(format!("array `{name}` is not f64"))),
        }
    }
    /// The u64 array `name` (of length `len` when given), else an error naming it.
    pub fn u64s(&self, name: &str, len: Option<usize>) -> Result<&[u64]> {
        match self.get(name)? {
            Array::U64(x) => self.check_len(name, x.len(), len).map(|_| &x[..]),
            _ => Err(self.error(format!("array `{name}` is not u64"))),
        }
    }
    /// The number `name`, else an error naming it.
    pub fn u64(&self, name: &str) -> Result<u64> {
        Ok(self.u64s(name, Some(1))?[0])
    }
    /// The number `name` as a count, else an error naming it.
    pub fn usize(&self, name: &str) -> Result<usize> {
        let v = self.u64(name)?;
        usize::try_from(v).map_err(|_| self.error(format!("`{name}` = {v} does not fit usize")))
    }

    /// Writes the checkpoint atomically, tagged with `fingerprint`, streaming the arrays to
    /// the file.
    pub fn save(&self, path: &Path, fingerprint: &str) -> Result<()> {
        let views = self
            .arrays
            .iter()
            .map(|(name, a)| (name.as_str(), a.bytes()));
        let meta = HashMap::from([
            (FINGERPRINT_KEY.to_string(), fingerprint.to_string()),
            (FORMAT_KEY.to_string(), FORMAT_VERSION.to_string()),
        ]);
        uav_isac_sim::io::write_atomic_path(path, |tmp| {
            safetensors::serialize_to_file(views, Some(meta), tmp).map_err(|e| Error::Checkpoint {
                path: path.into(),
                message: e.to_string(),
            })
        })
    }

    /// Reads a checkpoint, refusing one written for a different run.
    pub fn load(path: &Path, fingerprint: &str) -> Result<Self> {
        let err = |message: String| Error::Checkpoint {
            path: path.into(),
            message,
        };
        let data = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        let st = SafeTensors::deserialize(&data).map_err(|e| err(e.to_string()))?;
        let (_, meta) = SafeTensors::read_metadata(&data).map_err(|e| err(e.to_string()))?;
        let meta = meta.metadata().clone().unwrap_or_default();
        if meta.get(FORMAT_KEY).map(String::as_str) != Some(FORMAT_VERSION) {
            return Err(err(format!(
                "not a uav-isac checkpoint of format {FORMAT_VERSION}"
            )));
        }
        if meta.get(FINGERPRINT_KEY).map(String::as_str) != Some(fingerprint) {
            return Err(err(
                "written for a different run configuration; delete it to start this run afresh"
                    .into(),
            ));
        }
        let mut arrays = BTreeMap::new();
        for (name, view) in st.tensors() {
            let b = view.data();
            let a = match view.dtype() {
                // A copy, not a cast: the file's bytes need not be aligned.
                Dtype::F32 => Array::F32(bytemuck::pod_collect_to_vec(b)),
                Dtype::F64 => Array::F64(bytemuck::pod_collect_to_vec(b)),
                Dtype::U64 => Array::U64(bytemuck::pod_collect_to_vec(b)),
                other => return Err(err(format!("array `{name}` has unexpected dtype {other}"))),
            };
            arrays.insert(name, a);
        }
        Ok(Checkpoint {
            arrays,
            source: path.into(),
        })
    }
}

/// State that can be written into and restored from a [`Checkpoint`] under a name prefix.
pub trait Persist {
    /// Writes the state under names starting with `prefix`.
    fn save_to(&self, ck: &mut Checkpoint, prefix: &str);
    /// Reads back what [`Persist::save_to`] wrote under `prefix`.
    fn load_from(&mut self, ck: &Checkpoint, prefix: &str) -> Result<()>;
}

/// A network's checkpoint is its flat parameter buffer (its shape comes from the run's
/// configuration).
macro_rules! persist_net {
    ($($net:ty),*) => {$(
        impl Persist for $net {
            fn save_to(&self, ck: &mut Checkpoint, prefix: &str) {
                ck.put_f32(prefix, crate::nn::Net::params(self));
            }
            fn load_from(&mut self, ck: &Checkpoint, prefix: &str) -> Result<()> {
                let n = crate::nn::Net::n_params(self);
                let p = ck.f32(prefix, Some(n))?;
                crate::nn::Net::params_mut(self).copy_from_slice(p);
                Ok(())
            }
        }
    )*};
}
persist_net!(Mlp, crate::nn::SetNet);

impl<M: crate::nn::CandleModel> Persist for crate::nn::CandleNet<M> {
    fn save_to(&self, ck: &mut Checkpoint, prefix: &str) {
        ck.put_f32(prefix, &self.params);
    }
    fn load_from(&mut self, ck: &Checkpoint, prefix: &str) -> Result<()> {
        let p = ck.f32(prefix, Some(self.params.len()))?;
        self.params.copy_from_slice(p);
        Ok(())
    }
}

impl Persist for Adam {
    fn save_to(&self, ck: &mut Checkpoint, prefix: &str) {
        ck.put_f32(&format!("{prefix}.m"), &self.m);
        ck.put_f32(&format!("{prefix}.v"), &self.v);
        ck.put_u64(&format!("{prefix}.t"), self.t);
    }
    fn load_from(&mut self, ck: &Checkpoint, prefix: &str) -> Result<()> {
        let n = self.m.len();
        self.m
            .copy_from_slice(ck.f32(&format!("{prefix}.m"), Some(n))?);
        self.v
            .copy_from_slice(ck.f32(&format!("{prefix}.v"), Some(n))?);
        self.t = ck.u64(&format!("{prefix}.t"))?;
        Ok(())
    }
}

impl Persist for RmsProp {
    fn save_to(&self, ck: &mut Checkpoint, prefix: &str) {
        ck.put_f32(&format!("{prefix}.v"), &self.v);
    }
    fn load_from(&mut self, ck: &Checkpoint, prefix: &str) -> Result<()> {
        let n = self.v.len();
        self.v
            .copy_from_slice(ck.f32(&format!("{prefix}.v"), Some(n))?);
        Ok(())
    }
}

/// A ChaCha stream is fully described by its seed, stream number and word position.
impl Persist for ChaCha8Rng {
    fn save_to(&self, ck: &mut Checkpoint, prefix: &str) {
        let seed = self.get_seed();
        let pos = self.get_word_pos();
        let mut words: Vec<u64> = seed
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        words.extend([self.get_stream(), pos as u64, (pos >> 64) as u64]);
        ck.put_u64s(prefix, &words);
    }
    fn load_from(&mut self, ck: &Checkpoint, prefix: &str) -> Result<()> {
        use rand::SeedableRng;
        let w = ck.u64s(prefix, Some(7))?;
        let mut seed = [0u8; 32];
        for (chunk, word) in seed.chunks_exact_mut(8).zip(&w[..4]) {
            chunk.copy_from_slice(&word.to_le_bytes());
        }
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(w[4]);
        rng.set_word_pos(w[5] as u128 | ((w[6] as u128) << 64));
        *self = rng;
        Ok(())
    }
}

impl Persist for crate::nn::norm::RunningNorm {
    fn save_to(&self, ck: &mut Checkpoint, prefix: &str) {
        ck.put_f64(&format!("{prefix}.mean"), &self.mean);
        ck.put_f64(&format!("{prefix}.var"), &self.var);
        ck.put_f64(&format!("{prefix}.count"), &[self.count]);
    }
    fn load_from(&mut self, ck: &Checkpoint, prefix: &str) -> Result<()> {
        let n = self.mean.len();
        self.mean
            .copy_from_slice(ck.f64(&format!("{prefix}.mean"), Some(n))?);
        self.var
            .copy_from_slice(ck.f64(&format!("{prefix}.var"), Some(n))?);
        self.count = ck.f64(&format!("{prefix}.count"), Some(1))?[0];
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn rng_state_round_trips_mid_stream() {
        let mut a = ChaCha8Rng::seed_from_u64(9);
        a.set_stream(3);
        for _ in 0..1001 {
            let _: u32 = a.random();
        }
        let mut ck = Checkpoint::new();
        a.save_to(&mut ck, "rng");
        let mut b = ChaCha8Rng::seed_from_u64(0);
        b.load_from(&ck, "rng").unwrap();
        let xs: Vec<u64> = (0..50).map(|_| a.random()).collect();
        let ys: Vec<u64> = (0..50).map(|_| b.random()).collect();
        assert_eq!(xs, ys);
    }

    #[test]
    fn file_round_trip_and_fingerprint_guard() {
        let dir = std::env::temp_dir().join(format!("uav-isac-ck-{}", std::process::id()));
        let path = dir.join("c.safetensors");
        let mut ck = Checkpoint::new();
        ck.put_f32("a", &[1.5, f32::MIN_POSITIVE, -0.0]);
        ck.put_f64("b", &[f64::NAN, 1e300]);
        ck.put_u64("n", u64::MAX);
        ck.save(&path, "run-1").unwrap();
        let back = Checkpoint::load(&path, "run-1").unwrap();
        assert_eq!(
            back.f32("a", Some(3)).unwrap(),
            &[1.5, f32::MIN_POSITIVE, -0.0]
        );
        assert!(back.f64("b", None).unwrap()[0].is_nan());
        assert_eq!(back.u64("n").unwrap(), u64::MAX);
        assert!(back.f32("a", Some(4)).is_err());
        let e = Checkpoint::load(&path, "run-2").unwrap_err().to_string();
        assert!(e.contains("different run"), "{e}");
        assert!(e.contains("c.safetensors"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
